//! Simulation for scripted tests and `vfc run`: a simulated robot that feeds the
//! registry, simulated sensors and goal paths, the TOML scenario, and the loop
//! that runs a controller against them and logs every cycle.

mod path;
mod rig;
mod robot;
mod run;
mod scenario;
mod sensors;

pub use path::{Goal, Path};
pub use rig::Rig;
pub use robot::{SimError, SimRobot};
pub use run::{Record, RunError, RunLog, ViolationRecord, simulate};
pub use scenario::{ForceSpec, GoalSpec, ParamSet, RobotSpec, Scenario, ScenarioError};
pub use sensors::{SpringContact, WrenchProfile};
