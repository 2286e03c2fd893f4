//! The named registry of robot state: joint states, frames and sensors.
//!
//! Names are resolved once, at registration or lookup, into typed handles; every
//! access in the control cycle goes through a handle (an index), never a string.
//! The robot application writes new values in place every cycle and then calls
//! [`Registry::update_derived`], which recomputes offset frames and sensors.
//!
//! A handle indexes the registry that issued it; it is not checked against
//! another registry (giving one registry's handle to another is a programming
//! error, caught by the index bound).

use super::error::{Field, Part, StateError};
use super::frame::Frame;
use super::joints::JointState;
use super::sensor::{Sensor, SensorKind};
use crate::geometry::Body;
use nalgebra::Isometry3;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;

/// Handle of a registered joint state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct JointsId(u32);

/// Handle of a registered frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FrameId(u32);

/// Handle of a registered sensor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SensorId(u32);

#[derive(Debug, Clone)]
enum Source<Id> {
    Input,
    Offset { base: Id, offset: Isometry3<f64> },
}

/// A joint state with each joint's name qualified by the owner's,
/// `owner.joint`, for the safety check's errors.
#[derive(Debug, Clone)]
struct JointsEntry {
    name: Arc<str>,
    joints: JointState,
    qualified: Vec<Arc<str>>,
}

#[derive(Debug, Clone)]
struct FrameEntry {
    name: Arc<str>,
    joints: JointsId,
    frame: Frame,
    source: Source<FrameId>,
    /// Collision bodies the frame carries (a URDF link's).
    bodies: Vec<Body>,
}

#[derive(Debug, Clone)]
struct SensorEntry {
    name: Arc<str>,
    sensor: Sensor,
    source: Source<SensorId>,
}

/// What a name refers to, for the language checker.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Entry {
    /// A joint state with its joint names.
    Joints(Vec<String>),
    /// A frame over `dofs` joints.
    Frame {
        /// Columns of its Jacobian.
        dofs: usize,
    },
    /// A sensor of a kind.
    Sensor(SensorKind),
}

/// Where a schema's names come from, so that a message can say where a
/// missing one is added.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Origin {
    /// Registered by the application (`Registry::add_frame`, ...).
    #[default]
    Application,
    /// A TOML manifest.
    Manifest(PathBuf),
    /// A URDF: its chain's joints, its links as frames and the tip as `tip`.
    Urdf(PathBuf),
    /// A `vfc run` scenario: its URDF's, plus its static frames, goal and
    /// force sensor.
    Scenario(PathBuf),
}

impl Origin {
    /// Where a missing frame or sensor (`what`) called `name` is added.
    pub fn where_to_add(&self, what: &str, name: &str) -> String {
        match self {
            Origin::Application => format!(
                "register the {what} in the application before loading the file (`Registry::add_{what}(\"{name}\", ..)`)"
            ),
            Origin::Manifest(p) => format!(
                "if the application provides it, add `\"{name}\"` to `{what}s` in the manifest `{}`",
                p.display()
            ),
            Origin::Urdf(p) => {
                let flag = if what == "sensor" {
                    format!("--sensor {name}:KIND")
                } else {
                    format!("--{what} {name}")
                };
                format!(
                    "the URDF `{}` gives its links as frames and the tip as `tip`; name one of them, or add `{name}` as the application does (`vfc check {flag}`, or a manifest or scenario that adds it)",
                    p.display()
                )
            }
            Origin::Scenario(p) if what == "frame" => format!(
                "add a static frame `[frames.{name}]` to the scenario `{}`, or use a link of its URDF",
                p.display()
            ),
            Origin::Scenario(p) => format!(
                "the scenario `{}` provides one wrench sensor, named by `sensor` under `[force]`",
                p.display()
            ),
        }
    }
}

/// Names, kinds and dimensions of everything registered, in registration order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Schema {
    /// `(name, entry)` pairs.
    pub entries: Vec<(String, Entry)>,
    /// Where they come from.
    pub origin: Origin,
    /// Frames whose pose the robot file fixes (a scenario's static frames),
    /// in base coordinates: the checker decides the geometry carried by them.
    pub fixed: Vec<(String, Isometry3<f64>)>,
    /// How many collision bodies each frame that has any carries.
    pub bodies: Vec<(String, usize)>,
    /// The pairs of frames whose bodies may touch (links not adjacent in the
    /// robot's tree, see [`Registry::set_self_pairs`]).
    pub self_pairs: Vec<(String, String)>,
}

impl Schema {
    /// The entry called `name`.
    pub fn get(&self, name: &str) -> Option<&Entry> {
        self.entries.iter().find(|(n, _)| n == name).map(|(_, e)| e)
    }
}

/// All named robot state of one controller.
#[derive(Debug, Clone, Default)]
pub struct Registry {
    joints: Vec<JointsEntry>,
    frames: Vec<FrameEntry>,
    sensors: Vec<SensorEntry>,
    names: HashMap<String, Entry>,
    frame_ids: HashMap<String, FrameId>,
    sensor_ids: HashMap<String, SensorId>,
    origin: Origin,
    self_pairs: Vec<(FrameId, FrameId)>,
}

impl Registry {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    fn claim(&mut self, name: &str, entry: Entry) -> Result<(), StateError> {
        if self.names.contains_key(name) {
            return Err(StateError::Duplicate(name.to_string()));
        }
        self.names.insert(name.to_string(), entry);
        Ok(())
    }

    /// Registers a joint state.
    pub fn add_joints(&mut self, name: &str, joints: JointState) -> Result<JointsId, StateError> {
        self.claim(name, Entry::Joints(joints.names().to_vec()))?;
        let qualified = joints
            .names()
            .iter()
            .map(|j| Arc::from(format!("{name}.{j}")))
            .collect();
        self.joints.push(JointsEntry {
            name: name.into(),
            joints,
            qualified,
        });
        Ok(JointsId(self.joints.len() as u32 - 1))
    }

    /// Registers a frame whose values the application writes, over the joints of
    /// `joints` (its Jacobian has one column per joint).
    pub fn add_frame(&mut self, name: &str, joints: JointsId) -> Result<FrameId, StateError> {
        let dofs = self.joints(joints).len();
        self.claim(name, Entry::Frame { dofs })?;
        self.frames.push(FrameEntry {
            name: name.into(),
            joints,
            frame: Frame::new(dofs),
            source: Source::Input,
            bodies: Vec::new(),
        });
        let id = FrameId(self.frames.len() as u32 - 1);
        self.frame_ids.insert(name.to_string(), id);
        Ok(id)
    }

    /// Registers a frame rigidly attached to `base` at `offset` (in `base`'s axes),
    /// recomputed by [`Registry::update_derived`].
    pub fn add_offset_frame(
        &mut self,
        name: &str,
        base: FrameId,
        offset: Isometry3<f64>,
    ) -> Result<FrameId, StateError> {
        let joints = self.frames[base.0 as usize].joints;
        let id = self.add_frame(name, joints)?;
        self.frames[id.0 as usize].source = Source::Offset { base, offset };
        self.update_derived();
        Ok(id)
    }

    /// Registers a sensor whose values the application writes.
    pub fn add_sensor(&mut self, name: &str, kind: SensorKind) -> Result<SensorId, StateError> {
        self.claim(name, Entry::Sensor(kind))?;
        self.sensors.push(SensorEntry {
            name: name.into(),
            sensor: Sensor::new(kind),
            source: Source::Input,
        });
        let id = SensorId(self.sensors.len() as u32 - 1);
        self.sensor_ids.insert(name.to_string(), id);
        Ok(id)
    }

    /// Registers a wrench sensor that re-expresses the wrench sensor `base` in a
    /// frame at `offset` from it, recomputed by [`Registry::update_derived`].
    pub fn add_offset_sensor(
        &mut self,
        name: &str,
        base: SensorId,
        offset: Isometry3<f64>,
    ) -> Result<SensorId, StateError> {
        let b = &self.sensors[base.0 as usize];
        if b.sensor.kind() != SensorKind::Wrench {
            return Err(StateError::NotAWrench {
                name: name.to_string(),
                base: b.name.to_string(),
                kind: b.sensor.kind().to_string(),
            });
        }
        let id = self.add_sensor(name, SensorKind::Wrench)?;
        self.sensors[id.0 as usize].source = Source::Offset { base, offset };
        self.update_derived();
        Ok(id)
    }

    /// The handle of the frame called `name`.
    pub fn frame_id(&self, name: &str) -> Result<FrameId, StateError> {
        self.frame_ids
            .get(name)
            .copied()
            .ok_or_else(|| StateError::Unknown {
                kind: "frame",
                name: name.to_string(),
            })
    }

    /// The handle of the sensor called `name`.
    pub fn sensor_id(&self, name: &str) -> Result<SensorId, StateError> {
        self.sensor_ids
            .get(name)
            .copied()
            .ok_or_else(|| StateError::Unknown {
                kind: "sensor",
                name: name.to_string(),
            })
    }

    /// The handle of the joint state called `name`.
    pub fn joints_id(&self, name: &str) -> Result<JointsId, StateError> {
        self.joints
            .iter()
            .position(|e| &*e.name == name)
            .map(|i| JointsId(i as u32))
            .ok_or_else(|| StateError::Unknown {
                kind: "joint state",
                name: name.to_string(),
            })
    }

    /// A joint state.
    pub fn joints(&self, id: JointsId) -> &JointState {
        &self.joints[id.0 as usize].joints
    }

    /// A joint state, to write this cycle's values.
    pub fn joints_mut(&mut self, id: JointsId) -> &mut JointState {
        &mut self.joints[id.0 as usize].joints
    }

    /// A frame.
    pub fn frame(&self, id: FrameId) -> &Frame {
        &self.frames[id.0 as usize].frame
    }

    /// Gives frame `id` the collision bodies it carries (in its own axes),
    /// replacing any it had.
    pub fn set_bodies(&mut self, id: FrameId, bodies: Vec<Body>) {
        self.frames[id.0 as usize].bodies = bodies;
    }

    /// The collision bodies frame `id` carries.
    pub fn bodies(&self, id: FrameId) -> &[Body] {
        &self.frames[id.0 as usize].bodies
    }

    /// Says which pairs of frames carry bodies that may touch: for a robot
    /// model, the links that are not adjacent in its tree
    /// ([`Chain::self_pairs`](crate::model::Chain::self_pairs)). The
    /// `self_collision` kind keeps each such pair's bodies apart.
    pub fn set_self_pairs(&mut self, pairs: Vec<(FrameId, FrameId)>) {
        self.self_pairs = pairs;
    }

    /// The pairs of frames whose bodies may touch.
    pub fn self_pairs(&self) -> &[(FrameId, FrameId)] {
        &self.self_pairs
    }

    /// A frame, to write this cycle's values (offset frames are overwritten by
    /// [`Registry::update_derived`]).
    pub fn frame_mut(&mut self, id: FrameId) -> &mut Frame {
        &mut self.frames[id.0 as usize].frame
    }

    /// The joint state a frame depends on.
    pub fn frame_joints(&self, id: FrameId) -> JointsId {
        self.frames[id.0 as usize].joints
    }

    /// A frame's name.
    pub fn frame_name(&self, id: FrameId) -> &str {
        &self.frames[id.0 as usize].name
    }

    /// A sensor.
    pub fn sensor(&self, id: SensorId) -> &Sensor {
        &self.sensors[id.0 as usize].sensor
    }

    /// A sensor, to write this cycle's values.
    pub fn sensor_mut(&mut self, id: SensorId) -> &mut Sensor {
        &mut self.sensors[id.0 as usize].sensor
    }

    /// A sensor's name.
    pub fn sensor_name(&self, id: SensorId) -> &str {
        &self.sensors[id.0 as usize].name
    }

    /// Recomputes every offset frame and offset sensor from its base, in
    /// registration order (a base is always registered first). Allocates nothing.
    pub fn update_derived(&mut self) {
        for i in 0..self.frames.len() {
            if let Source::Offset { base, offset } = self.frames[i].source {
                let (done, rest) = self.frames.split_at_mut(i);
                done[base.0 as usize]
                    .frame
                    .offset_into(&offset, &mut rest[0].frame);
            }
        }
        for i in 0..self.sensors.len() {
            if let Source::Offset { base, offset } = self.sensors[i].source {
                let (done, rest) = self.sensors.split_at_mut(i);
                done[base.0 as usize]
                    .sensor
                    .offset_wrench_into(&offset, &mut rest[0].sensor);
            }
        }
    }

    /// The safety check: every joint position and velocity, frame and sensor value
    /// finite, joint positions within their limits (plus `slack`), and every
    /// Jacobian and sensor of its registered size. The error names the first entry
    /// at fault.
    pub fn check(&self, slack: f64) -> Result<(), StateError> {
        for e in &self.joints {
            e.joints.check(&e.name, &e.qualified, slack)?;
        }
        for e in &self.frames {
            let dofs = self.joints(e.joints).len();
            if e.frame.jacobian.shape() != (6, dofs) {
                return Err(StateError::Shape {
                    part: Part::Jacobian,
                    name: e.name.clone(),
                    expected: 6 * dofs,
                    found: e.frame.jacobian.len(),
                });
            }
            if let Some(field) = e.frame.first_non_finite() {
                return Err(StateError::NotFinite {
                    name: e.name.clone(),
                    field,
                });
            }
        }
        for e in &self.sensors {
            let dim = e.sensor.kind().dim();
            if e.sensor.values.len() != dim {
                return Err(StateError::Shape {
                    part: Part::SensorValues(e.sensor.kind()),
                    name: e.name.clone(),
                    expected: dim,
                    found: e.sensor.values.len(),
                });
            }
            if let Some(index) = e.sensor.values.iter().position(|v| !v.is_finite()) {
                return Err(StateError::NotFinite {
                    name: e.name.clone(),
                    field: Field::Value(index),
                });
            }
        }
        Ok(())
    }

    /// Names, kinds and dimensions of everything registered.
    pub fn schema(&self) -> Schema {
        let joints = self
            .joints
            .iter()
            .map(|e| (e.name.to_string(), Entry::Joints(e.joints.names().to_vec())));
        let frames = self.frames.iter().map(|e| {
            (
                e.name.to_string(),
                Entry::Frame {
                    dofs: e.frame.dofs(),
                },
            )
        });
        let sensors = self
            .sensors
            .iter()
            .map(|e| (e.name.to_string(), Entry::Sensor(e.sensor.kind())));
        Schema {
            entries: joints.chain(frames).chain(sensors).collect(),
            origin: self.origin.clone(),
            fixed: Vec::new(),
            bodies: self
                .frames
                .iter()
                .filter(|e| !e.bodies.is_empty())
                .map(|e| (e.name.to_string(), e.bodies.len()))
                .collect(),
            self_pairs: self
                .self_pairs
                .iter()
                .map(|&(a, b)| (self.frame_name(a).into(), self.frame_name(b).into()))
                .collect(),
        }
    }

    /// Says where the registered names come from (default
    /// [`Origin::Application`]), for the messages of files checked against it.
    pub fn set_origin(&mut self, origin: Origin) {
        self.origin = origin;
    }
}
