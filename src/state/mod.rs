//! Robot state: joint states, frames (pose, twist, Jacobian), sensors, and the
//! named registry that hands out typed handles to them.
//!
//! Conventions (DESIGN.md): poses in the robot's base frame; a frame's Jacobian is
//! `6 x n` with rows `[linear velocity of the origin; angular velocity]`, both in
//! base coordinates; SI units.
//!
//! ```
//! use nalgebra::{Isometry3, Vector3};
//! use vfc::state::{JointState, Registry, SensorKind};
//!
//! let mut reg = Registry::new();
//! let arm = reg.add_joints("arm", JointState::new(["j1", "j2"])).unwrap();
//! let flange = reg.add_frame("flange", arm).unwrap();
//! let tip = reg.add_offset_frame("tip", flange, Isometry3::translation(0.0, 0.0, 0.1)).unwrap();
//! let wrench = reg.add_sensor("ft", SensorKind::Wrench).unwrap();
//!
//! // Every cycle: write the measured values in place, then derive the offsets.
//! reg.frame_mut(flange).pose = Isometry3::translation(0.3, 0.0, 0.5);
//! reg.sensor_mut(wrench).values[2] = -5.0;
//! reg.update_derived();
//! assert!((reg.frame(tip).pose.translation.vector - Vector3::new(0.3, 0.0, 0.6)).norm() < 1e-12);
//! assert!(reg.check(0.0).is_ok());
//! ```

mod error;
mod frame;
mod joints;
mod registry;
mod sensor;

pub use error::{Field, Part, StateError};
pub use frame::Frame;
pub use joints::JointState;
pub use registry::{Entry, FrameId, JointsId, Origin, Registry, Schema, SensorId};
pub use sensor::{Sensor, SensorKind};
