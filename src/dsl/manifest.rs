//! Robot manifests: a TOML file naming a robot's joints (with limits), frames and
//! sensors, which `vfc check` checks `.vf` files against.
//!
//! The joints may instead come from a URDF's chain: `urdf = "arm.urdf"` (relative
//! to the manifest) and optionally `tip = "link"`; the chain's links are then
//! frames too. [`robot_schema`] reads either, or a URDF on its own.
//!
//! ```toml
//! name = "arm7"                  # the joint set's registry name
//! frames = ["tip", "goal"]
//!
//! [[joints]]
//! name = "j1"
//! lower = -2.9                   # rad (m for prismatic joints)
//! upper = 2.9
//! velocity = 2.0                 # rad/s
//!
//! [[sensors]]
//! name = "wrench"
//! kind = "wrench"                # wrench, force, torque, scalar, vector[k]
//! ```

use crate::model::{Chain, ModelError};
use crate::state::{Entry, JointState, Origin, Schema, SensorKind};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A robot manifest.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The joint set's registry name.
    pub name: String,
    /// A URDF (relative to the manifest) whose chain gives the joints, instead
    /// of `joints`.
    pub urdf: Option<String>,
    /// The chain's tip link in that URDF (default: as `vfc robot` chooses).
    pub tip: Option<String>,
    /// The joints in order.
    #[serde(default)]
    pub joints: Vec<JointSpec>,
    /// Frame names (each over all joints).
    #[serde(default)]
    pub frames: Vec<String>,
    /// Sensors.
    #[serde(default)]
    pub sensors: Vec<SensorSpec>,
}

/// One joint of a manifest.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Its name.
    pub name: String,
    /// Lower position limit (rad or m; none: unlimited).
    pub lower: Option<f64>,
    /// Upper position limit.
    pub upper: Option<f64>,
    /// Velocity limit (rad/s or m/s; none: unlimited).
    pub velocity: Option<f64>,
}

/// One sensor of a manifest.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorSpec {
    /// Its name.
    pub name: String,
    /// `wrench`, `force`, `torque`, `scalar` or `vector[k]`.
    pub kind: String,
}

/// Why a manifest is not valid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ManifestError {
    /// Not valid TOML, or fields of the wrong type.
    #[error("{0}")]
    Toml(String),
    /// A sensor kind that does not exist.
    #[error(
        "sensor `{name}` has kind `{kind}`; kinds are wrench, force, torque, scalar and vector[k]"
    )]
    SensorKind {
        /// The sensor.
        name: String,
        /// The kind as written.
        kind: String,
    },
    /// Limits that are crossed or not numbers.
    #[error("joint `{0}` has crossed or non-numeric limits")]
    Limits(String),
    /// A name used twice.
    #[error("`{0}` is named twice in the manifest")]
    Duplicate(String),
}

/// Why a robot file gives no schema.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RobotError {
    /// The file cannot be read.
    #[error("cannot read `{}`", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The manifest is not valid.
    #[error("`{}` is not a valid robot manifest", path.display())]
    Manifest {
        /// The manifest.
        path: PathBuf,
        /// Why.
        #[source]
        source: ManifestError,
    },
    /// The URDF (given directly or named by a manifest) gives no chain.
    #[error("`{}` gives no kinematic chain", path.display())]
    Urdf {
        /// The URDF.
        path: PathBuf,
        /// Why.
        #[source]
        source: ModelError,
    },
}

/// The schema of a robot file: a URDF (by its `.urdf` extension) or a TOML
/// manifest, whose joints may come from the URDF it names. (`vfc check
/// --robot` also takes a `vfc run` scenario: [`crate::sim::Scenario::schema`].)
///
/// A URDF gives the joint set `joints`, every link from the base to the tip
/// as a frame under its link name, and the tip again as `tip`, as `vfc run`
/// registers them; a manifest naming a URDF adds its own frames and sensors.
pub fn robot_schema(path: &Path) -> Result<Schema, RobotError> {
    let urdf = |file: &Path, tip: Option<&str>| {
        Chain::from_urdf_file(file, None, tip).map_err(|source| RobotError::Urdf {
            path: file.to_path_buf(),
            source,
        })
    };
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf"))
    {
        return urdf(path, None).map(|c| Schema {
            origin: Origin::Urdf(path.to_path_buf()),
            ..c.schema()
        });
    }
    let text = std::fs::read_to_string(path).map_err(|source| RobotError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut m = Manifest::parse(&text).map_err(|source| RobotError::Manifest {
        path: path.to_path_buf(),
        source,
    })?;
    let mut links = Vec::new();
    let (mut bodies, mut self_pairs) = (Vec::new(), Vec::new());
    if let Some(file) = &m.urdf {
        let file = path.parent().unwrap_or(Path::new("")).join(file);
        let chain = urdf(&file, m.tip.as_deref())?;
        m.joints = chain
            .joints
            .iter()
            .map(|j| JointSpec {
                name: j.name.clone(),
                lower: Some(j.lower),
                upper: Some(j.upper),
                velocity: Some(j.velocity),
            })
            .collect();
        links = chain.frame_names().map(str::to_string).collect();
        let robot = chain.schema();
        (bodies, self_pairs) = (robot.bodies, robot.self_pairs);
    }
    let mut schema = m.schema();
    let dofs = m.joints.len();
    let fresh: Vec<_> = links
        .into_iter()
        .filter(|l| schema.get(l).is_none())
        .map(|l| (l, Entry::Frame { dofs }))
        .collect();
    schema.entries.splice(1..1, fresh);
    schema.origin = Origin::Manifest(path.to_path_buf());
    schema.bodies = bodies;
    schema.self_pairs = self_pairs;
    Ok(schema)
}

/// Reads `wrench`, `force`, `torque`, `scalar`, `vector[k]`.
pub fn sensor_kind(text: &str) -> Option<SensorKind> {
    Some(match text.trim() {
        "wrench" => SensorKind::Wrench,
        "force" => SensorKind::Force,
        "torque" => SensorKind::Torque,
        "scalar" => SensorKind::Scalar,
        t => {
            let k = t
                .strip_prefix("vector[")?
                .strip_suffix(']')?
                .trim()
                .parse()
                .ok()?;
            (k > 0).then_some(SensorKind::Vector(k))?
        }
    })
}

impl Manifest {
    /// Parses and checks a manifest.
    pub fn parse(text: &str) -> Result<Self, ManifestError> {
        let m: Manifest = toml::from_str(text).map_err(|e| ManifestError::Toml(e.to_string()))?;
        let mut names: Vec<&str> = vec![&m.name];
        for n in m
            .joints
            .iter()
            .map(|j| &j.name)
            .chain(&m.frames)
            .chain(m.sensors.iter().map(|s| &s.name))
        {
            if names.contains(&n.as_str()) {
                return Err(ManifestError::Duplicate(n.clone()));
            }
            names.push(n);
        }
        if m.urdf.is_some() && !m.joints.is_empty() {
            return Err(ManifestError::Toml(
                "give either `urdf` or `joints`, not both".into(),
            ));
        }
        for s in &m.sensors {
            if sensor_kind(&s.kind).is_none() {
                return Err(ManifestError::SensorKind {
                    name: s.name.clone(),
                    kind: s.kind.clone(),
                });
            }
        }
        for j in &m.joints {
            let (l, u) = (
                j.lower.unwrap_or(f64::NEG_INFINITY),
                j.upper.unwrap_or(f64::INFINITY),
            );
            if l.is_nan()
                || u.is_nan()
                || l > u
                || j.velocity.is_some_and(|v| v.is_nan() || v < 0.0)
            {
                return Err(ManifestError::Limits(j.name.clone()));
            }
        }
        Ok(m)
    }

    /// The joint state the manifest describes, limits set.
    pub fn joint_state(&self) -> JointState {
        let mut j = JointState::new(self.joints.iter().map(|j| j.name.clone()));
        for (i, spec) in self.joints.iter().enumerate() {
            j.lower[i] = spec.lower.unwrap_or(f64::NEG_INFINITY);
            j.upper[i] = spec.upper.unwrap_or(f64::INFINITY);
            j.velocity_limit[i] = spec.velocity.unwrap_or(f64::INFINITY);
        }
        j
    }

    /// The schema: the joint set, then frames (over all joints), then sensors.
    pub fn schema(&self) -> Schema {
        let dofs = self.joints.len();
        let joints = (
            self.name.clone(),
            Entry::Joints(self.joints.iter().map(|j| j.name.clone()).collect()),
        );
        let frames = self
            .frames
            .iter()
            .map(|f| (f.clone(), Entry::Frame { dofs }));
        let sensors = self
            .sensors
            .iter()
            .filter_map(|s| Some((s.name.clone(), Entry::Sensor(sensor_kind(&s.kind)?))));
        Schema {
            entries: std::iter::once(joints)
                .chain(frames)
                .chain(sensors)
                .collect(),
            ..Schema::default()
        }
    }
}
