//! What a scenario puts in the registry, built once for `vfc run` and for
//! `vfc check --robot SCENARIO.toml`, so that both see the same robot: the
//! URDF chain's joint set `joints`, every link of the chain under its URDF
//! name, the tip again as `tip`, the static frames, the goal frame and the
//! force sensor.

use super::scenario::Scenario;
use super::{Goal, RunError, SimRobot};
use crate::model::Chain;
use crate::state::{FrameId, JointsId, Origin, Registry, Schema, SensorId, SensorKind};

/// A scenario's simulated robot and the registry it feeds.
#[derive(Debug, Clone)]
pub struct Rig {
    /// The simulated robot, at `q0`.
    pub robot: SimRobot,
    /// Everything the scenario registers, its state written for `q0`.
    pub registry: Registry,
    /// The joint set.
    pub joints: JointsId,
    /// The tip frame (`tip`).
    pub tip: FrameId,
    /// The goal frame and its motion.
    pub goal: Option<(FrameId, Goal)>,
    /// The force sensor.
    pub sensor: Option<SensorId>,
}

fn setup<E: std::fmt::Display>(what: &str) -> impl Fn(E) -> RunError + '_ {
    move |e| RunError::Setup(format!("{what}: {e}"))
}

impl Rig {
    /// Builds the robot at `q0` and registers everything the scenario names.
    pub fn new(s: &Scenario) -> Result<Self, RunError> {
        let chain = s.chain().map_err(setup("robot"))?;
        let links: Vec<String> = chain.links.iter().map(|l| l.name.clone()).collect();
        let mut robot = SimRobot::new(chain, &s.q0, 1.0 / s.rate)
            .map_err(setup("`q0` (joint positions, SI)"))?;
        let mut registry = Registry::new();
        registry.set_origin(Origin::Scenario(s.file.clone()));
        let (joints, tip) = robot
            .register(&mut registry, Chain::JOINT_SET, Chain::TIP)
            .map_err(setup("registry"))?;
        let taken = |name: &str, what: &str| {
            RunError::Setup(format!(
                "{what} `{name}`: the robot already has a frame of that name (its links are {}, and `tip`); rename it",
                links.join(", ")
            ))
        };
        for (name, pose) in &s.frames {
            let f = registry
                .add_frame(name, joints)
                .map_err(|_| taken(name, "static frame"))?;
            registry.frame_mut(f).pose = *pose;
        }
        let start = registry.frame(tip).pose;
        let goal = match &s.goal {
            Some(g) => {
                let id = registry
                    .add_frame(&g.frame, joints)
                    .map_err(|_| taken(&g.frame, "goal frame"))?;
                let moving = Goal {
                    path: g.path.clone(),
                    orientation: g.orientation.unwrap_or(start.rotation),
                };
                registry.frame_mut(id).pose = moving.pose(0.0);
                Some((id, moving))
            }
            None => None,
        };
        let sensor = match &s.force {
            Some(f) => Some(
                registry
                    .add_sensor(&f.sensor, SensorKind::Wrench)
                    .map_err(|_| taken(&f.sensor, "force sensor"))?,
            ),
            None => None,
        };
        Ok(Self {
            robot,
            registry,
            joints,
            tip,
            goal,
            sensor,
        })
    }
}

impl Scenario {
    /// Exactly what the scenario registers, for checking `.vf` files against.
    pub fn schema(&self) -> Result<Schema, RunError> {
        Rig::new(self).map(|r| Schema {
            fixed: self.frames.clone(),
            ..r.registry.schema()
        })
    }
}
