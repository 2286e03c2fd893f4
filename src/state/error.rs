//! Errors of the robot-state registry. Each names the frame, sensor or joint at fault.
//!
//! The errors of the per-cycle safety check ([`Registry::check`](super::Registry::check))
//! are built without allocating: names are shared [`Arc<str>`]s made at
//! registration and the faulty value is a [`Field`], so that a refused cycle
//! allocates nothing, as a good one does.

use super::SensorKind;
use std::fmt;
use std::sync::Arc;

/// What went wrong with a registration, a lookup or the state's values.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StateError {
    /// A second entry with a name already taken.
    #[error(
        "`{0}` is already registered; names of frames, sensors and joint states must be unique"
    )]
    Duplicate(String),
    /// A name that is not registered.
    #[error("no {kind} named `{name}` is registered")]
    Unknown {
        /// `"frame"`, `"sensor"` or `"joint state"`.
        kind: &'static str,
        /// The name looked up.
        name: String,
    },
    /// A value of the wrong size.
    #[error("{what}: expected {expected}, found {found}")]
    Size {
        /// What has the wrong size.
        what: String,
        /// The size required.
        expected: usize,
        /// The size given.
        found: usize,
    },
    /// A Jacobian, a sensor's values or a joint vector of the wrong size, found
    /// by the safety check.
    #[error("{part} `{name}`: expected {expected} entries, found {found}")]
    Shape {
        /// What has the wrong size.
        part: Part,
        /// The frame, sensor or joint state.
        name: Arc<str>,
        /// The number of entries required.
        expected: usize,
        /// The number found.
        found: usize,
    },
    /// A NaN or infinite entry.
    #[error("`{name}`: {field} is not finite (NaN or infinite); the cycle holds still")]
    NotFinite {
        /// The frame, sensor or joint (`owner.joint`).
        name: Arc<str>,
        /// Which value.
        field: Field,
    },
    /// A joint position outside its limits.
    #[error("`{name}` = {value} is outside its limits [{lower}, {upper}]")]
    OutOfRange {
        /// The joint, as `owner.joint`.
        name: Arc<str>,
        /// Its position.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// Limits that leave no room or are not numbers.
    #[error(
        "joint `{joint}`: limits [{lower}, {upper}] with velocity limit {velocity} are invalid (need lower <= upper, velocity >= 0)"
    )]
    BadLimits {
        /// The joint.
        joint: String,
        /// Lower position limit.
        lower: f64,
        /// Upper position limit.
        upper: f64,
        /// Velocity limit.
        velocity: f64,
    },
    /// An offset sensor on a sensor that is not a wrench.
    #[error("offset sensor `{name}` needs a wrench sensor as its base, `{base}` is a {kind}")]
    NotAWrench {
        /// The offset sensor.
        name: String,
        /// Its base.
        base: String,
        /// The base's kind.
        kind: String,
    },
}

/// The value of a joint, frame or sensor that is not finite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Field {
    /// A joint position.
    Position,
    /// A joint velocity.
    Velocity,
    /// A frame's pose.
    Pose,
    /// A frame's linear velocity.
    LinearVelocity,
    /// A frame's angular velocity.
    AngularVelocity,
    /// An entry of a frame's Jacobian.
    Jacobian {
        /// Row, 0-5 (linear then angular).
        row: usize,
        /// Column: the joint.
        column: usize,
    },
    /// Entry `i` of a sensor's values.
    Value(usize),
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Field::Position => f.write_str("position"),
            Field::Velocity => f.write_str("velocity"),
            Field::Pose => f.write_str("pose"),
            Field::LinearVelocity => f.write_str("linear velocity"),
            Field::AngularVelocity => f.write_str("angular velocity"),
            Field::Jacobian { row, column } => write!(f, "Jacobian row {row} column {column}"),
            Field::Value(i) => write!(f, "value {i}"),
        }
    }
}

/// What has the wrong size in a [`StateError::Shape`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Part {
    /// A frame's Jacobian, which must be `6 x joints`.
    Jacobian,
    /// The values of a sensor of this kind.
    SensorValues(SensorKind),
    /// A joint state's positions, velocities or limits (one entry per joint).
    JointValues,
}

impl fmt::Display for Part {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Part::Jacobian => f.write_str("Jacobian (6 x joints) of frame"),
            Part::SensorValues(kind) => write!(f, "values of {kind} sensor"),
            Part::JointValues => f.write_str("positions, velocities or limits of joint state"),
        }
    }
}
