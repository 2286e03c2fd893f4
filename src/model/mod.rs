//! Kinematic models: serial chains read from URDF files, their joint limits,
//! the pose and Jacobian of the tip and of every link, and the links'
//! collision bodies; several robots joined into one model.

mod chain;
pub mod collision;
mod mount;

pub use chain::{Chain, ChainJoint, ChainLink, JointKind, ModelError};
pub use mount::{Mount, WORLD};
