//! The controller: the fixture set, the command queue and the control cycle.

mod command;
mod controller;
mod report;

pub use command::{Command, CommandSender};
pub use controller::{Controller, ControllerError, FixtureId, Mode, OnInfeasible};
pub use report::FixtureReport;
