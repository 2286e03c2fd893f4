//! Kinematic models: serial chains read from URDF files, and a simulated robot
//! with simulated sensors and goal paths that feed the registry.

mod chain;
mod path;
mod sensors;
mod sim;

pub use chain::{Chain, ChainJoint, JointKind, ModelError};
pub use path::{Goal, Path};
pub use sensors::{SpringContact, WrenchProfile};
pub use sim::{SimError, SimRobot};
