//! Kinematic models: serial chains read from URDF files, their joint limits,
//! and the pose and Jacobian of the tip.

mod chain;

pub use chain::{Chain, ChainJoint, ChainLink, JointKind, ModelError};
