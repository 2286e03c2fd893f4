//! The controller: the fixture set, the command queue and the control cycle.

mod command;
mod controller;

pub use command::{Command, CommandSender};
pub use controller::{Controller, ControllerError, FixtureId};
