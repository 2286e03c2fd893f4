//! Commands to the controller, sent from any thread and applied at the start of
//! the next cycle. The queue is a bounded channel: sending never blocks the
//! cycle, and the cycle only drains what is there without waiting.

use super::controller::FixtureId;
use crate::fixture::Fixture;
use std::sync::mpsc::{Receiver, SyncSender, TrySendError};

/// A change to the fixture set.
#[derive(Debug)]
pub enum Command {
    /// Adds a fixture at the end of the order, active or not.
    Add {
        /// Its name, unique in the set.
        name: String,
        /// The bound fixture.
        fixture: Box<dyn Fixture>,
        /// Whether it takes part from the next cycle on.
        active: bool,
    },
    /// Removes a fixture.
    Remove(FixtureId),
    /// Lets a fixture take part.
    Activate(FixtureId),
    /// Leaves a fixture out without removing it.
    Deactivate(FixtureId),
    /// Replaces a fixture's parameters (the same kind, rebound).
    Update(FixtureId, Box<dyn Fixture>),
    /// Replaces the whole set, in the given order.
    Replace(Vec<(String, Box<dyn Fixture>, bool)>),
    /// Several commands applied together, before the same cycle (a runtime
    /// parameter change that rebuilds several fixtures).
    Batch(Vec<Command>),
}

/// The sending side of a controller's command queue; cheap to clone and `Send`.
#[derive(Debug, Clone)]
pub struct CommandSender(pub(super) SyncSender<Command>);

impl CommandSender {
    /// Queues a command for the next cycle. Fails, returning the command, when
    /// the queue is full or the controller is gone.
    #[allow(clippy::result_large_err)]
    pub fn send(&self, command: Command) -> Result<(), Command> {
        self.0.try_send(command).map_err(|e| match e {
            TrySendError::Full(c) | TrySendError::Disconnected(c) => c,
        })
    }
}

pub(super) type CommandQueue = Receiver<Command>;
