//! The control cycle (the seed's Figure 2):
//!
//! 1. apply queued commands;
//! 2. safety check of the robot state;
//! 3. reset the indices; every used slack group, then every active fixture in the
//!    order added, reserves its rows at its priority levels;
//! 4. allocate (only when sizes changed);
//! 5. reset the indices; every group and fixture fills its piece;
//! 6. solve, giving `dq` and the slack values;
//! 7. record which fixtures were violated or relaxed (see `explain.rs`).
//!
//! A refused cycle (bad state), a malformed problem or a numerical failure gives
//! the hold-still command `dq = 0`. When hard constraints cannot all hold, the
//! default ([`OnConflict::Recover`]) is the recovery step of the priority
//! levels: hardware limits on top, then the other hard constraints, then the
//! objectives, each level as well as the ones above allow.

use super::command::{Command, CommandQueue, CommandSender, Retired};
use super::explain::{Violation, ViolationLog};
use super::parameters::Parameters;
use super::report::FixtureReport;
use crate::fixture::{BoundUse, Context, Fixture, SlackGroup, SlackGroupId};
pub use crate::optimizer::OnConflict;
use crate::optimizer::clarabel::ClarabelSolver;
use crate::optimizer::{
    BackendKind, ControlOptimizer, PieceOffsets, Priority, Row, Solution, Tableau, problem,
};
use crate::state::{Registry, StateError};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::mpsc::{SyncSender, sync_channel};
use std::sync::{Arc, Mutex};

/// Stable handle of a fixture in a controller's set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct FixtureId(pub(super) u32);

/// What the optimizer's variables are.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub enum Mode {
    /// Joint increments of this cycle, `x = dq` (rad or m).
    #[default]
    Position,
    /// Joint velocities, `x = dq / dt` (rad/s or m/s); fixtures' rows, written for
    /// increments, get their joint columns scaled by `dt` (and the joint
    /// bounds divided by it).
    Velocity {
        /// Cycle time, s.
        dt: f64,
    },
}

impl Mode {
    /// The factor from the optimizer's `x` to joint increments: `dt` in
    /// velocity mode, 1 in position mode.
    fn step(self) -> f64 {
        match self {
            Mode::Position => 1.0,
            Mode::Velocity { dt } => dt,
        }
    }
}

/// What a cycle whose solve gives no step (infeasible under
/// [`OnConflict::HoldStill`], an iteration cap, a numerical failure) does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum OnInfeasible {
    /// Hold still: `x = 0` (the status says why).
    #[default]
    HoldStill,
    /// Solve the same tableau with Clarabel once more, then hold still if that
    /// also fails (useful when the default backend reports an iteration cap).
    Fallback,
}

/// Why a cycle was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControllerError {
    /// The robot state failed the safety check; the command is hold-still.
    #[error("safety check refused the cycle: {0}")]
    State(#[from] StateError),
    /// A fixture couples into a slack group this controller does not have.
    #[error("fixture `{0}` uses a slack group that is not registered with this controller")]
    UnknownGroup(Arc<str>),
    /// A fixture filled more rows than it reserved.
    #[error("fixture `{0}` asked for a piece beyond what it reserved")]
    Piece(Arc<str>),
    /// A fixture name that is already in the set.
    #[error("a fixture named `{0}` is already in the set; fixture names are unique")]
    DuplicateName(Arc<str>),
    /// A slack group (by index) asked for more than it reserved.
    #[error("slack group {0} asked for a piece beyond what it reserved")]
    GroupPiece(usize),
}

#[derive(Debug)]
pub(super) struct Slot {
    pub(super) id: FixtureId,
    /// Shared, so that the cycle's errors name it without allocating.
    pub(super) name: Arc<str>,
    pub(super) fixture: Box<dyn Fixture>,
    pub(super) active: bool,
    pub(super) offsets: PieceOffsets,
    /// The smallest room of the joint bounds it wrote this cycle
    /// ([`Piece::bound_room`](crate::optimizer::Piece::bound_room)).
    pub(super) bound_room: f64,
    /// The level given by the user (`priority N`), if any.
    pub(super) level: Option<u8>,
    /// The levels its rows are reserved at.
    pub(super) priority: Priority,
    /// Where it is written (`file:line:column`), for loaded fixtures.
    pub(super) source: Option<Arc<str>>,
    /// When it was violated or relaxed.
    pub(super) log: ViolationLog,
}

/// Owns the fixture set, the slack groups, the command queue and the optimizer.
#[derive(Debug)]
pub struct Controller {
    optimizer: ControlOptimizer,
    pub(super) fixtures: Vec<Slot>,
    pub(super) groups: Vec<SlackGroup>,
    /// Names of the slack groups (empty for unnamed ones).
    pub(super) group_names: Vec<String>,
    /// Runtime parameters of loaded files.
    pub(super) parameters: Parameters,
    group_first: Vec<usize>,
    group_sizes: Vec<usize>,
    group_used: Vec<bool>,
    queue: CommandQueue,
    sender: CommandSender,
    /// Where applied commands hand back what they take out (see `command.rs`).
    retire: SyncSender<Retired>,
    /// The next fixture id, shared with the senders ([`CommandSender::add`]).
    next_id: Arc<AtomicU32>,
    refused_commands: usize,
    fallback: Option<ClarabelSolver>,
    /// Tolerance of the safety check on joint limits (rad or m).
    pub limit_tolerance: f64,
    /// Position or velocity mode.
    pub mode: Mode,
    /// What a cycle whose solve gives no step does.
    pub on_infeasible: OnInfeasible,
    /// What a cycle whose hard constraints cannot all hold does: the recovery
    /// step (default) or hold still.
    pub on_conflict: OnConflict,
    /// A constraint counts as violated when its room is below minus this, in
    /// its rows' unit (m, rad).
    pub violation_tolerance: f64,
    /// Cycles run (refused ones included).
    pub(super) cycles: u64,
    group_cost: Vec<u8>,
}

/// Commands that can wait in the queue at once.
const QUEUE: usize = 256;

/// Retired items that can wait to be dropped; beyond that (no command sent for
/// a long time after many) the cycle drops them itself.
const RETIRED: usize = 4 * QUEUE;

/// Fixtures a controller holds without reallocating its set (commands that add
/// beyond it allocate once on the control thread).
const FIXTURES: usize = 64;

impl Controller {
    /// A controller over `n` joints solving with `backend`.
    pub fn new(n: usize, backend: BackendKind) -> Self {
        let (tx, rx) = sync_channel(QUEUE);
        let (retire, retired) = sync_channel(RETIRED);
        let next_id = Arc::new(AtomicU32::new(0));
        let sender = CommandSender {
            queue: tx,
            retired: Arc::new(Mutex::new(retired)),
            ids: next_id.clone(),
        };
        Self {
            optimizer: ControlOptimizer::new(n, backend),
            fixtures: Vec::with_capacity(FIXTURES),
            groups: Vec::new(),
            group_names: Vec::new(),
            parameters: Parameters::new(sender.clone()),
            group_first: Vec::new(),
            group_sizes: Vec::new(),
            group_used: Vec::new(),
            queue: rx,
            sender,
            retire,
            next_id,
            refused_commands: 0,
            fallback: None,
            limit_tolerance: 1e-9,
            mode: Mode::default(),
            on_infeasible: OnInfeasible::default(),
            on_conflict: OnConflict::Recover,
            violation_tolerance: 1e-6,
            cycles: 0,
            group_cost: Vec::new(),
        }
    }

    /// A handle for sending commands, from any thread.
    pub fn sender(&self) -> CommandSender {
        self.sender.clone()
    }

    /// Registers a slack group that fixtures may share.
    pub fn add_slack_group(&mut self, group: SlackGroup) -> SlackGroupId {
        self.group_names.push(String::new());
        self.group_sizes.push(group.size);
        self.groups.push(group);
        self.group_first.push(0);
        self.group_used.push(false);
        self.group_cost.push(Priority::OBJECTIVES);
        SlackGroupId(self.groups.len() - 1)
    }

    /// Registers the slack group `name`, or updates its size, cost and limits
    /// when it exists.
    pub fn set_slack_group(&mut self, name: &str, group: SlackGroup) -> SlackGroupId {
        match self.slack_group_id(name) {
            Some(id) => {
                self.group_sizes[id.0] = group.size;
                self.groups[id.0] = group;
                id
            }
            None => {
                let id = self.add_slack_group(group);
                self.group_names[id.0] = name.to_string();
                id
            }
        }
    }

    /// The handle of the slack group called `name`.
    pub fn slack_group_id(&self, name: &str) -> Option<SlackGroupId> {
        (!name.is_empty())
            .then(|| self.group_names.iter().position(|n| n == name))
            .flatten()
            .map(SlackGroupId)
    }

    /// The runtime parameters of the loaded files: set them by name from any
    /// thread; the change reaches the fixtures at the start of the next cycle.
    pub fn parameters(&self) -> Parameters {
        self.parameters.clone()
    }

    /// Adds a fixture at the end of the order (outside the cycle; from another
    /// thread use [`Command::Add`]). Names are unique: a name already in the
    /// set is [`ControllerError::DuplicateName`], and nothing changes.
    pub fn add(
        &mut self,
        name: &str,
        fixture: Box<dyn Fixture>,
        active: bool,
    ) -> Result<FixtureId, ControllerError> {
        if self.id(name).is_some() {
            return Err(ControllerError::DuplicateName(name.into()));
        }
        Ok(self.push(name.into(), fixture, active))
    }

    /// Commands refused when applied since the controller was made: a
    /// [`Command::Add`] whose name is already in the set, or a
    /// [`Command::Replace`] that names a fixture twice. A refused command
    /// changes nothing; its fixtures go back to the senders to be dropped.
    pub fn refused_commands(&self) -> usize {
        self.refused_commands
    }

    pub(super) fn push(
        &mut self,
        name: Arc<str>,
        fixture: Box<dyn Fixture>,
        active: bool,
    ) -> FixtureId {
        let id = FixtureId(self.next_id.fetch_add(1, Ordering::Relaxed));
        self.insert(id, name, fixture, active);
        id
    }

    fn insert(&mut self, id: FixtureId, name: Arc<str>, fixture: Box<dyn Fixture>, active: bool) {
        let priority = Priority::default_for(fixture.is_hardware_limit());
        self.fixtures.push(Slot {
            id,
            name,
            fixture,
            active,
            offsets: PieceOffsets::default(),
            bound_room: f64::INFINITY,
            level: None,
            priority,
            source: None,
            log: ViolationLog::default(),
        });
    }

    /// Puts every row of fixture `id` at priority `level` (smaller is more
    /// important), or back at the default levels with `None`: hardware limits
    /// at [`Priority::HARDWARE`], other constraints at
    /// [`Priority::CONSTRAINTS`], objectives and slack costs at
    /// [`Priority::OBJECTIVES`]. Level 0 is refused (it is kept for rows that
    /// must always hold). Returns whether `id` is in the set.
    pub fn set_priority(&mut self, id: FixtureId, level: Option<u8>) -> bool {
        let Some(i) = self.slot(id) else {
            return false;
        };
        let slot = &mut self.fixtures[i];
        slot.level = level.filter(|&l| l > 0);
        slot.priority = match slot.level {
            Some(l) => Priority::level(l),
            None => Priority::default_for(slot.fixture.is_hardware_limit()),
        };
        true
    }

    /// The levels fixture `id`'s rows are reserved at.
    pub fn priority(&self, id: FixtureId) -> Option<Priority> {
        self.slot(id).map(|i| self.fixtures[i].priority)
    }

    /// Records where fixture `id` is written (`file:line:column`), for the
    /// explanations of [`Controller::violations`]; loading a `.vf` file does it.
    pub fn set_source(&mut self, id: FixtureId, source: &str) -> bool {
        let Some(i) = self.slot(id) else {
            return false;
        };
        self.fixtures[i].source = Some(source.into());
        true
    }

    /// Every fixture in the set, active or not, in order: its id and name.
    pub fn fixtures(&self) -> impl Iterator<Item = (FixtureId, &str)> {
        self.fixtures.iter().map(|s| (s.id, &*s.name))
    }

    /// The id of the fixture called `name`.
    pub fn id(&self, name: &str) -> Option<FixtureId> {
        self.fixtures
            .iter()
            .find(|s| &*s.name == name)
            .map(|s| s.id)
    }

    /// Whether fixture `id` takes part in cycles.
    pub fn is_active(&self, id: FixtureId) -> Option<bool> {
        self.slot(id).map(|s| self.fixtures[s].active)
    }

    fn slot(&self, id: FixtureId) -> Option<usize> {
        self.fixtures.iter().position(|s| s.id == id)
    }

    /// Applies one command on the control thread; what it takes out of the set
    /// is handed back to the senders' side (`retire`), not dropped here.
    pub(super) fn apply(&mut self, command: Command) {
        match command {
            Command::Add {
                id,
                name,
                fixture,
                active,
            } => {
                if self.id(&name).is_some() {
                    self.refused_commands += 1;
                    retire(&self.retire, Retired::Name(name));
                    retire(&self.retire, Retired::Fixture(fixture));
                } else {
                    self.insert(id, name, fixture, active);
                }
            }
            Command::Remove(id) => {
                if let Some(i) = self.slot(id) {
                    let slot = self.fixtures.remove(i);
                    retire(&self.retire, Retired::Name(slot.name));
                    retire(&self.retire, Retired::Fixture(slot.fixture));
                }
            }
            Command::Activate(id) | Command::Deactivate(id) => {
                let on = matches!(command, Command::Activate(_));
                if let Some(i) = self.slot(id) {
                    self.fixtures[i].active = on;
                }
            }
            Command::Update(id, fixture) => {
                let old = match self.slot(id) {
                    Some(i) => {
                        let old = std::mem::replace(&mut self.fixtures[i].fixture, fixture);
                        // Its region moved (a parameter was set): a deeper
                        // next cycle is not the step's overshoot.
                        self.fixtures[i].log.kept = false;
                        let level = self.fixtures[i].level;
                        self.set_priority(id, level);
                        old
                    }
                    None => fixture,
                };
                retire(&self.retire, Retired::Fixture(old));
            }
            Command::Replace(set)
                if set
                    .iter()
                    .enumerate()
                    .any(|(i, (a, ..))| set[..i].iter().any(|(b, ..)| a == b)) =>
            {
                self.refused_commands += 1;
                retire(&self.retire, Retired::Set(set));
            }
            Command::Replace(mut set) => {
                for slot in self.fixtures.drain(..) {
                    retire(&self.retire, Retired::Name(slot.name));
                    retire(&self.retire, Retired::Fixture(slot.fixture));
                }
                for (name, fixture, active) in set.drain(..) {
                    self.push(name, fixture, active);
                }
                retire(&self.retire, Retired::Set(set));
            }
            Command::Batch(mut commands) => {
                for c in commands.drain(..) {
                    self.apply(c);
                }
                retire(&self.retire, Retired::Commands(commands));
            }
        }
    }

    /// Runs one cycle on `state`. On `Err` the command is hold-still (`dq = 0`, and
    /// the optimizer's solution says [`Status::Refused`](crate::optimizer::Status));
    /// on `Ok` the solution's status says whether `x` is an optimum or the
    /// hold-still command of an infeasible problem.
    pub fn cycle(&mut self, state: &Registry) -> Result<&Solution, ControllerError> {
        while let Ok(command) = self.queue.try_recv() {
            self.apply(command);
        }
        self.cycles += 1;
        if let Err(e) = state.check(self.limit_tolerance) {
            self.optimizer.refuse();
            return Err(e.into());
        }

        self.group_used.fill(false);
        self.group_cost.fill(u8::MAX);
        for slot in self.fixtures.iter().filter(|s| s.active) {
            for g in slot.fixture.groups() {
                let Some(used) = self.group_used.get_mut(g.0) else {
                    self.optimizer.refuse();
                    return Err(ControllerError::UnknownGroup(slot.name.clone()));
                };
                *used = true;
                // A shared slack costs at the most important level among its users.
                let cost = &mut self.group_cost[g.0];
                *cost = (*cost).min(slot.priority.costs);
            }
        }
        // Hard joint limits go in as joint bounds; when two bounds cross (a
        // joint outside its position limit by more than a step can mend) the
        // cycle is filled again with the position limits as rows, so that the
        // recovery step moves the joint back as fast as the speed bounds allow.
        self.fill(state, BoundUse::All)?;
        let crossed = crate::optimizer::validate::crossed_bound(self.optimizer.tableau());
        if crossed.is_some() && self.on_conflict == OnConflict::Recover {
            self.fill(state, BoundUse::Rates)?;
        }
        let opt = &mut self.optimizer;
        if let Mode::Velocity { dt } = self.mode {
            opt.scale_joint_columns(dt);
        }
        let step = opt.solve().status.has_step();
        if !step && self.on_infeasible == OnInfeasible::Fallback {
            let fallback = self.fallback.get_or_insert_with(ClarabelSolver::default);
            opt.solve_with(fallback);
        }
        self.record_violations();
        Ok(self.optimizer.solution())
    }

    /// Reserves, allocates and fills this cycle's tableau: the slack groups,
    /// then every active fixture in order. `bounds`: which hard joint limits
    /// at the most important level are written as joint bounds.
    fn fill(&mut self, state: &Registry, bounds: BoundUse) -> Result<(), ControllerError> {
        let ctx = Context {
            state,
            groups: &self.group_first,
            group_sizes: &self.group_sizes,
            bounds: BoundUse::None,
        };
        let opt = &mut self.optimizer;
        opt.on_conflict = self.on_conflict;
        opt.reset_indices();
        for (g, group) in self.groups.iter().enumerate() {
            if self.group_used[g] {
                opt.reserve_with(group.reservation(), Priority::level(self.group_cost[g]));
            }
        }
        // Bounds hold at every level: only fixtures at the most important
        // level of hard rows write them (hardware limits, by default).
        let active = self.fixtures.iter().filter(|s| s.active);
        let first = active.map(|s| s.priority.constraints).min().unwrap_or(0);
        let top = move |slot: &Slot| {
            if slot.priority.constraints <= first {
                bounds
            } else {
                BoundUse::None
            }
        };
        for slot in self.fixtures.iter_mut().filter(|s| s.active) {
            let ctx = Context {
                bounds: top(slot),
                ..ctx
            };
            slot.offsets.size = slot.fixture.reservation(&ctx);
            opt.reserve_with(slot.offsets.size, slot.priority);
        }
        opt.allocate();

        opt.reset_indices();
        for (g, group) in self.groups.iter().enumerate() {
            if self.group_used[g] {
                let Ok(mut piece) = opt.piece(group.reservation()) else {
                    opt.refuse();
                    return Err(ControllerError::GroupPiece(g));
                };
                group.fill(&mut piece);
                self.group_first[g] = piece.offsets.slacks;
            }
        }
        let ctx = Context {
            state,
            groups: &self.group_first,
            group_sizes: &self.group_sizes,
            bounds: BoundUse::None,
        };
        for slot in self.fixtures.iter_mut().filter(|s| s.active) {
            let Ok(mut piece) = opt.piece(slot.offsets.size) else {
                opt.refuse();
                return Err(ControllerError::Piece(slot.name.clone()));
            };
            let ctx = Context {
                bounds: top(slot),
                ..ctx
            };
            slot.fixture.fill(&ctx, &mut piece);
            (slot.offsets, slot.bound_room) = (piece.offsets, piece.bound_room());
        }
        Ok(())
    }

    /// The last cycle's report, one entry per active fixture, in order.
    pub fn report(&self) -> impl Iterator<Item = FixtureReport<'_>> {
        let (t, sol) = (self.optimizer.tableau(), self.optimizer.solution());
        self.fixtures.iter().filter(|s| s.active).map(move |s| {
            let room = (s.fixture.room_scale(), s.fixture.room_unit());
            let bounds = (s.bound_room, self.mode.step());
            FixtureReport::new(&s.name, s.offsets, room, bounds, t, sol)
        })
    }

    /// The named slack groups that took part in the last cycle, with their slack
    /// values in the last solution.
    pub fn slack_group_values(&self) -> impl Iterator<Item = (&str, &[f64])> {
        let s = self.optimizer.solution().s.as_slice();
        (0..self.groups.len())
            .filter(move |&g| self.group_used[g] && !self.group_names[g].is_empty())
            .filter_map(move |g| {
                let first = self.group_first[g];
                let values = s.get(first..first + self.group_sizes[g])?;
                Some((self.group_names[g].as_str(), values))
            })
    }

    /// The last cycle's tableau in the JSON form `vfc solve` reads.
    pub fn dump(&self) -> problem::Problem {
        problem::Problem::of(self.optimizer.tableau())
    }

    /// The optimizer, with the last cycle's tableau and solution.
    pub fn optimizer(&self) -> &ControlOptimizer {
        &self.optimizer
    }

    /// Names of the active fixtures owning a row of the last solution's
    /// conflict: the rows that cannot hold together when infeasible, the rows
    /// relaxed when recovering.
    pub fn conflicting_fixtures(&self) -> impl Iterator<Item = &str> {
        let (t, conflict) = (
            self.optimizer.tableau(),
            &self.optimizer.solution().conflict,
        );
        self.fixtures
            .iter()
            .filter(|s| s.active)
            .filter(move |s| owns_conflict(s.offsets, t, conflict))
            .map(|s| &*s.name)
    }

    /// Every fixture that has been violated or relaxed since it was added (or
    /// since [`Controller::clear_violations`]): by name and source location,
    /// with its first and last cycle and its worst depth in its rows' unit.
    pub fn violations(&self) -> impl Iterator<Item = Violation<'_>> {
        self.fixtures.iter().filter(|s| s.log.cycles > 0).map(|s| {
            let unit = s.fixture.room_unit();
            Violation::of(&s.name, s.source.as_deref(), s.priority, unit, &s.log)
        })
    }

    /// Forgets the violations recorded so far.
    pub fn clear_violations(&mut self) {
        self.fixtures
            .iter_mut()
            .for_each(|s| s.log = ViolationLog::default());
    }

    /// Cycles run so far, refused ones included; the cycle numbers of
    /// [`Violation`] count from 1.
    pub fn cycles(&self) -> u64 {
        self.cycles
    }

    fn record_violations(&mut self) {
        let (t, sol) = (self.optimizer.tableau(), self.optimizer.solution());
        let tolerance = self.violation_tolerance;
        let stepped = sol.status.has_step();
        for s in self.fixtures.iter_mut().filter(|s| s.active) {
            let relaxed = matches!(sol.status, crate::optimizer::Status::Recovering)
                && owns_conflict(s.offsets, t, &sol.conflict);
            s.log.observe(
                self.cycles,
                t,
                (s.offsets, s.bound_room),
                s.fixture.room_scale(),
                (relaxed, stepped),
                tolerance,
            );
        }
    }
}

/// Whether a row of `conflict` is one of the piece's: in its blocks, or a
/// joint bound that it wrote (the tightest on its joint).
fn owns_conflict(o: PieceOffsets, t: &Tableau, conflict: &[Row]) -> bool {
    conflict.iter().any(|row| match *row {
        Row::Inequality(i) => (o.inequality..o.inequality + o.size.inequality).contains(&i),
        Row::Equality(i) => (o.equality..o.equality + o.size.equality).contains(&i),
        Row::SlackLower(j) | Row::SlackUpper(j) => o.slacks().contains(&j),
        Row::Lower(_) | Row::Upper(_) => t.bound_owner(*row) == Some(o.piece),
    })
}

/// Hands `item` back to the senders' side; when that queue is full the item is
/// dropped here after all.
fn retire(to: &SyncSender<Retired>, item: Retired) {
    let _ = to.try_send(item);
}
