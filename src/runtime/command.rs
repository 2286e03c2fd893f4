//! Commands to the controller, sent from any thread and applied at the start of
//! the next cycle. The queue is a bounded channel: sending never blocks the
//! cycle, and the cycle only drains what is there without waiting.
//!
//! What a command takes out of the fixture set (a replaced or removed fixture,
//! its name, the emptied vectors of a batch) goes back through a second bounded
//! channel and is dropped by the next [`CommandSender::send`], on the sender's
//! thread: the control thread frees nothing, since a free takes the allocator's
//! locks as an allocation does.

use super::controller::FixtureId;
use crate::fixture::Fixture;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError};
use std::sync::{Arc, Mutex, TryLockError};

/// A change to the fixture set.
#[derive(Debug)]
#[non_exhaustive]
pub enum Command {
    /// Adds a fixture at the end of the order, active or not. Made by
    /// [`CommandSender::add`] or [`CommandSender::prepare_add`], which give the
    /// fixture's id in advance.
    #[non_exhaustive]
    Add {
        /// The id it will have ([`CommandSender::add`] reserved it).
        id: FixtureId,
        /// Its name, unique in the set (shared, so that the cycle allocates
        /// nothing for it). A name already in the set refuses the command
        /// ([`Controller::refused_commands`](super::Controller::refused_commands)).
        name: Arc<str>,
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
    /// Replaces the whole set, in the given order. A set that names a fixture
    /// twice is refused, and the old set stays.
    Replace(Vec<(Arc<str>, Box<dyn Fixture>, bool)>),
    /// Several commands applied together, before the same cycle (a runtime
    /// parameter change that rebuilds several fixtures).
    Batch(Vec<Command>),
}

/// Why a command was not queued; it comes back unapplied.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SendError {
    /// The queue holds as many commands as it can; the controller has not run a
    /// cycle since. Send again after the next cycle.
    #[error("the controller's command queue is full; send again after its next cycle")]
    Full(Command),
    /// The controller is gone.
    #[error("the controller this sender belongs to no longer exists")]
    Disconnected(Command),
}

impl SendError {
    /// The command that was not sent.
    pub fn into_command(self) -> Command {
        match self {
            SendError::Full(c) | SendError::Disconnected(c) => c,
        }
    }
}

/// What a cycle took out of the fixture set, on its way back to be dropped
/// off the control thread.
#[derive(Debug)]
#[allow(
    dead_code,
    reason = "the items are only held, to be dropped by a sender"
)]
pub(super) enum Retired {
    Fixture(Box<dyn Fixture>),
    Name(Arc<str>),
    Commands(Vec<Command>),
    Set(Vec<(Arc<str>, Box<dyn Fixture>, bool)>),
}

/// The sending side of a controller's command queue; cheap to clone and `Send`.
#[derive(Debug, Clone)]
pub struct CommandSender {
    pub(super) queue: SyncSender<Command>,
    /// Retired items, shared by the clones; only senders lock it.
    pub(super) retired: Arc<Mutex<Receiver<Retired>>>,
    /// The next fixture id, shared with the controller.
    pub(super) ids: Arc<AtomicU32>,
}

impl CommandSender {
    /// Queues a command for the next cycle. Fails, returning the command, when
    /// the queue is full or the controller is gone. First drops what earlier
    /// commands took out of the fixture set.
    #[allow(clippy::result_large_err)]
    pub fn send(&self, command: Command) -> Result<(), SendError> {
        self.reclaim();
        self.queue.try_send(command).map_err(|e| match e {
            TrySendError::Full(c) => SendError::Full(c),
            TrySendError::Disconnected(c) => SendError::Disconnected(c),
        })
    }

    /// Queues the addition of fixture `name` (see [`Command::Add`]) and returns
    /// the id it will have, so that later commands can name it.
    #[allow(clippy::result_large_err)]
    pub fn add(
        &self,
        name: &str,
        fixture: Box<dyn Fixture>,
        active: bool,
    ) -> Result<FixtureId, SendError> {
        let (id, command) = self.prepare_add(name, fixture, active);
        self.send(command)?;
        Ok(id)
    }

    /// A [`Command::Add`] with its fixture id reserved, to send later or as part
    /// of a [`Command::Batch`].
    pub fn prepare_add(
        &self,
        name: &str,
        fixture: Box<dyn Fixture>,
        active: bool,
    ) -> (FixtureId, Command) {
        let id = FixtureId(self.ids.fetch_add(1, Ordering::Relaxed));
        let command = Command::Add {
            id,
            name: name.into(),
            fixture,
            active,
        };
        (id, command)
    }

    /// Drops the items the cycles have handed back so far (another sender
    /// doing the same is left to it).
    pub fn reclaim(&self) {
        let retired = match self.retired.try_lock() {
            Ok(retired) => retired,
            // A fixture's `drop` panicked in an earlier reclaim; the queue is fine.
            Err(TryLockError::Poisoned(e)) => e.into_inner(),
            Err(TryLockError::WouldBlock) => return,
        };
        while retired.try_recv().is_ok() {}
    }
}

pub(super) type CommandQueue = Receiver<Command>;
