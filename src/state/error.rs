//! Errors of the robot-state registry. Each names the frame, sensor or joint at fault.

/// What went wrong with a registration, a lookup or the state's values.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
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
    /// A NaN or infinite entry.
    #[error("`{name}`: {field} is not finite (NaN or infinite); the cycle holds still")]
    NotFinite {
        /// The frame, sensor or joint.
        name: String,
        /// Which value: `"position"`, `"Jacobian row 4 column 1"`, `"value 3"`, ...
        field: String,
    },
    /// A joint position outside its limits.
    #[error("`{name}` = {value} is outside its limits [{lower}, {upper}]")]
    OutOfRange {
        /// The joint.
        name: String,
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
