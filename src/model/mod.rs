//! Kinematic models: serial chains read from URDF files, their joint limits,
//! the pose and Jacobian of the tip and of every link, and the links'
//! collision bodies.

mod chain;
pub mod collision;

pub use chain::{Chain, ChainJoint, ChainLink, JointKind, ModelError};
