//! The solver interface shared by every backend, and the choice between them.

use super::status::Solution;
use super::tableau::{Dims, Tableau};
use std::fmt;
use std::str::FromStr;

/// A solver for the tableau's problem.
///
/// [`ControlOptimizer`](super::ControlOptimizer) validates the tableau before calling
/// [`Backend::solve`], so a backend sees only finite data with consistent slack
/// limits and at least one variable; the matrices' and right-hand sides'
/// entries are left to a backend that [checks them](Backend::checks_entries).
pub trait Backend: Send {
    /// The backend's name, as given to `--backend`.
    fn name(&self) -> &'static str;

    /// Sizes the workspace for a tableau of `dims`; called from `allocate()` when a
    /// size changed. After it, [`Backend::solve`] on tableaux of these sizes should
    /// not need to allocate.
    fn resize(&mut self, dims: Dims);

    /// Solves the problem in `tableau`, writing status, `x`, `s`, iterations,
    /// multipliers and (when infeasible) the conflicting rows into `out`, which is
    /// sized for the tableau. On any status but optimal, `x = 0` and `s = 0`.
    fn solve(&mut self, tableau: &Tableau, out: &mut Solution);

    /// A new solver of the same kind and settings, for the stages of a
    /// priority hierarchy (each keeps its own warm start).
    fn spawn(&self) -> Box<dyn Backend>;

    /// Whether [`solve`](Backend::solve) checks the entries of the matrices
    /// and right-hand sides itself, as its first step: that the sum of their
    /// squares is at most `MAX_ENTRY^2` (so each is a number of at most
    /// [`MAX_ENTRY`](super::validate::MAX_ENTRY)), and if not, that
    /// [`validate::entries`](super::validate::entries) finds none bad,
    /// holding still with its [`Status::Malformed`](super::Status::Malformed)
    /// otherwise. The optimizer then skips its own pass over them on a
    /// single solve. A backend that reads every entry anyway gets this check
    /// almost free.
    fn checks_entries(&self) -> bool {
        false
    }
}

/// The available backends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum BackendKind {
    /// The exact dense dual active-set method (default).
    #[default]
    Dense,
    /// The Clarabel interior-point solver (reference and fallback).
    Clarabel,
}

impl BackendKind {
    /// Both backends, in the order `vfc bench` reports them.
    pub const ALL: [BackendKind; 2] = [BackendKind::Dense, BackendKind::Clarabel];

    /// A new solver of this kind with default settings.
    pub fn build(self) -> Box<dyn Backend> {
        match self {
            BackendKind::Dense => Box::new(super::dense::DenseSolver::default()),
            BackendKind::Clarabel => Box::new(super::clarabel::ClarabelSolver::default()),
        }
    }

    /// `"dense"` or `"clarabel"`.
    pub fn name(self) -> &'static str {
        match self {
            BackendKind::Dense => "dense",
            BackendKind::Clarabel => "clarabel",
        }
    }
}

impl fmt::Display for BackendKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A text that names no backend.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown backend `{0}`; expected `dense` or `clarabel`")]
pub struct UnknownBackend(pub String);

impl FromStr for BackendKind {
    type Err = UnknownBackend;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        BackendKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownBackend(s.to_string()))
    }
}
