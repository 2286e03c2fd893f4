//! Kinematic models: serial chains read from URDF files.

mod chain;

pub use chain::{Chain, ChainJoint, JointKind, ModelError};
