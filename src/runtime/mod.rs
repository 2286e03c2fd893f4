//! The controller: the fixture set, the command queue and the control cycle.

mod command;
mod controller;
mod explain;
mod load;
mod parameters;
mod report;

pub use command::{Command, CommandSender, SendError};
pub use controller::{Controller, ControllerError, FixtureId, Mode, OnConflict, OnInfeasible};
pub use explain::{OVERSHOOT_HELP, Violation, depth_text};
pub use load::{LoadError, Loaded};
pub use parameters::{ParameterError, Parameters};
pub use report::FixtureReport;
