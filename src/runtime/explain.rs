//! Explanations in the user's terms: which constraint fixtures were violated
//! or relaxed, where they are written, when, and by how much in their rows'
//! physical unit.
//!
//! A constraint row `a' dq <= b` stands for a room `g` left in the row's unit
//! (m for distances, rad for angles and joint ranges): `b = k g`, with `k` the
//! fixture's [room scale](crate::fixture::Fixture::room_scale) (its approach
//! gain). The depth of a fixture in a cycle is how far the robot is outside it
//! at the start of the cycle:
//!
//! ```text
//! depth = max( max_i -b_i / k ,  max_j |f_j| / k )     over its inequality rows i, equality rows j
//! ```
//!
//! A cycle counts for a fixture when its depth exceeds the controller's
//! tolerance (hard or soft rows alike) or when the solve relaxed one of its rows
//! ([`Status::Recovering`](crate::optimizer::Status::Recovering)).
//!
//! An *overshoot* is a cycle that finds a hard row deeper than the step
//! before allowed: that step kept the fixture's rows (it was taken and did not
//! relax them), which ask the depth `d` to shrink to `(1 - k) d`, so
//!
//! ```text
//! depth_t > (1 - k) depth_{t-1} + tolerance
//! ```
//!
//! means the motion left what the linearised rows kept: a curved boundary
//! at this step size (the rows are its tangents), the robot not following the
//! command, or the region itself moving.

use crate::optimizer::{PieceOffsets, Priority, Tableau};

/// What the controller records of one fixture, without allocating.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct ViolationLog {
    pub(super) first: u64,
    pub(super) last: u64,
    pub(super) cycles: u64,
    pub(super) relaxed: u64,
    pub(super) worst: f64,
    pub(super) worst_cycle: u64,
    pub(super) soft: bool,
    pub(super) depth: f64,
    pub(super) overshoots: u64,
    /// The last cycle observed, and whether its step kept the rows.
    pub(super) seen: u64,
    pub(super) kept: bool,
}

impl ViolationLog {
    /// Records cycle `cycle` of the piece at `o` in `t`; `stepped` when the
    /// cycle's solve gave a step (optimal or recovering).
    pub(super) fn observe(
        &mut self,
        cycle: u64,
        t: &Tableau,
        (o, bound_room): (PieceOffsets, f64),
        scale: f64,
        (relaxed, stepped): (bool, bool),
        tolerance: f64,
    ) {
        let scale = if scale > 0.0 { scale } else { 1.0 };
        let allowed = (self.kept && self.seen + 1 == cycle)
            .then(|| (1.0 - scale).max(0.0) * self.depth + tolerance);
        (self.seen, self.kept) = (cycle, stepped && !relaxed);
        // The deepest row without a division per row: the smallest `b`, the
        // largest `|f|`; most cycles stop at the comparison below.
        let rows = o.inequality..o.inequality + o.size.inequality;
        let (low, at) = rows.fold((f64::INFINITY, usize::MAX), |(v, at), i| {
            if t.b[i] < v { (t.b[i], i) } else { (v, at) }
        });
        let eqs = o.equality..o.equality + o.size.equality;
        let (high, eq_at) = eqs.fold((0.0_f64, usize::MAX), |(v, at), j| {
            let a = t.f[j].abs();
            if a > v { (a, j) } else { (v, at) }
        });
        // Joint bounds are hard; their room is in joint increments.
        let (mut depth, mut soft) = (0.0_f64, false);
        if -bound_room > tolerance * scale || relaxed {
            depth = depth.max(-bound_room / scale);
        }
        if -low > tolerance * scale || high > tolerance * scale || relaxed {
            if at != usize::MAX && -low / scale > depth {
                depth = -low / scale;
                soft = t.as_.row(at).iter().any(|v| *v != 0.0);
            }
            if eq_at != usize::MAX && high / scale > depth {
                depth = high / scale;
                soft = t.es.row(eq_at).iter().any(|v| *v != 0.0);
            }
        }
        if depth <= tolerance && !relaxed {
            self.depth = 0.0;
            return;
        }
        if allowed.is_some_and(|a| !soft && depth > a) {
            self.overshoots += 1;
        }
        if self.cycles == 0 {
            self.first = cycle;
        }
        self.last = cycle;
        self.cycles += 1;
        self.relaxed += u64::from(relaxed);
        self.depth = depth;
        if depth > self.worst {
            (self.worst, self.worst_cycle, self.soft) = (depth, cycle, soft);
        }
    }
}

/// One fixture's violations since it was added.
///
/// Its depth in a cycle is how far the robot is outside it at the start of the
/// cycle, in its rows' physical unit, not scaled by the approach gain `k`:
/// `max(max_i -b_i / k, max_j |f_j| / k)` over its inequality rows `i` and
/// equality rows `j`. A cycle counts when the depth exceeds the controller's
/// `violation_tolerance` (hard and soft rows alike) or when the solve relaxed
/// one of its rows.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct Violation<'a> {
    /// The fixture's name.
    pub name: &'a str,
    /// Where it is written, `file:line:column`, for fixtures loaded from `.vf`.
    pub source: Option<&'a str>,
    /// The levels of its rows.
    pub priority: Priority,
    /// The first cycle it was violated or relaxed in (cycles count from 1).
    pub first_cycle: u64,
    /// The last such cycle.
    pub last_cycle: u64,
    /// How many cycles it was violated or relaxed in.
    pub cycles: u64,
    /// In how many of them the solve relaxed its rows (recovery).
    pub relaxed_cycles: u64,
    /// The largest depth, in [`Violation::unit`].
    pub worst_depth: f64,
    /// The unit of the depths: `"m"`, `"rad"` or `"1"` (a plain number).
    pub unit: &'static str,
    /// The cycle of the largest depth.
    pub worst_cycle: u64,
    /// Whether that depth was on a soft row (one with a slack).
    pub soft: bool,
    /// The depth in the last cycle it was observed (0 when it then held).
    pub depth: f64,
    /// Cycles that found a hard row deeper than the step before allowed,
    /// `depth > (1 - k) depth_before + tolerance` after a step that kept the
    /// rows: the motion left what the linearised rows kept (a curved boundary
    /// at this step size, the robot not following the command, or the region
    /// moving). Lower the gain or `approach`, or cap the step
    /// (`cartesian_limits`).
    pub overshoots: u64,
}

impl<'a> Violation<'a> {
    pub(super) fn of(
        name: &'a str,
        source: Option<&'a str>,
        priority: Priority,
        unit: &'static str,
        log: &ViolationLog,
    ) -> Self {
        Self {
            unit,
            name,
            source,
            priority,
            first_cycle: log.first,
            last_cycle: log.last,
            cycles: log.cycles,
            relaxed_cycles: log.relaxed,
            worst_depth: log.worst,
            worst_cycle: log.worst_cycle,
            soft: log.soft,
            depth: log.depth,
            overshoots: log.overshoots,
        }
    }
}

impl Violation<'_> {
    /// The worst depth with its unit, readably: mm for m, mrad for rad.
    pub fn worst_text(&self) -> String {
        depth_text(self.worst_depth, self.unit)
    }
}

/// A depth in `unit` as text: mm for m, mrad for rad.
pub fn depth_text(depth: f64, unit: &str) -> String {
    match unit {
        "m" => format!("{:.3} mm", depth * 1e3),
        "rad" => format!("{:.3} mrad", depth * 1e3),
        _ => format!("{depth:.3e}"),
    }
}

impl std::fmt::Display for Violation<'_> {
    /// `table (scene.vf:14:12): cycles 3..=57 (55, 40 relaxed), worst 30.000
    /// mm (hard row) in cycle 3`, and when there were overshoots `; 2 cycles
    /// deeper than the step before allowed: ...`
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.name)?;
        if let Some(at) = self.source {
            write!(f, " ({at})")?;
        }
        write!(
            f,
            ": cycles {}..={} ({}, {} relaxed), worst {} ({} row) in cycle {}",
            self.first_cycle,
            self.last_cycle,
            self.cycles,
            self.relaxed_cycles,
            self.worst_text(),
            if self.soft { "soft" } else { "hard" },
            self.worst_cycle
        )?;
        if self.overshoots > 0 {
            write!(
                f,
                "; {} {} deeper than the step before allowed: {OVERSHOOT_HELP}",
                self.overshoots,
                if self.overshoots == 1 {
                    "cycle"
                } else {
                    "cycles"
                }
            )?;
        }
        Ok(())
    }
}

/// What an overshoot means and what to do, for reports.
pub const OVERSHOOT_HELP: &str = "the motion left what its linearised rows kept; lower the gain or `approach`, or cap the step (`cartesian_limits`, `joint_limits ... velocity`)";
