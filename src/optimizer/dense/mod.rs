//! The `dense` backend: an exact dual active-set method (Goldfarb & Idnani, 1983)
//! on the damped least-squares problem, with all workspace sized once per
//! structure so that a solve allocates nothing.
//!
//! With `z = (x, s)`, `C = diag(Cx, Cs)` and the damping `lambda` of
//! [`damping`](crate::optimizer::damping), it solves
//!
//! ```text
//! min_z  1/2 z'Hz - (C'd)'z,   H = C'C + lambda I
//! s.t.   n_k' z >= b_k          (every row in ">=" form, normalised to |n_k| = 1)
//! ```
//!
//! which has the same minimisers as `||C z - d||^2 + lambda ||z||^2` under the
//! tableau's constraints. The method starts at the unconstrained minimum, which is
//! dual feasible, and adds violated constraints one at a time, dropping those whose
//! multiplier would turn negative; every iterate stays dual feasible and the
//! objective rises monotonically, so it ends in finitely many steps at the optimum
//! or with a Farkas certificate: a violated row that is a non-negative combination
//! of active rows, which are then the conflicting rows.
//!
//! Equalities enter first and never leave. When the tableau's structure is that of
//! the previous solve, the previous optimal working set is entered in one step
//! (see `warm.rs`) and kept when it is dual feasible; while such warm starts keep
//! succeeding, it is also offered first to the selection of violated rows.

mod active_set;
mod entry;
mod factor;
mod load;
mod selection;
mod simd;
mod warm;

use super::backend::Backend;
use super::status::{Infeasibility, Multipliers, Row, Solution, Status};
use super::storage::refill;
use super::tableau::{Dims, Tableau};
use active_set::ActiveSet;
use factor::{dot_if, gemv_t};
use warm::{Retry, Trial, Warm};

/// Options of the dense backend. Start from [`DenseSettings::default`] and
/// change what you need with the `with_` methods; more options may be added.
///
/// ```
/// use vfc::optimizer::dense::DenseSettings;
/// let s = DenseSettings::default().with_warm_start(false).with_max_iterations(Some(50));
/// assert!(!s.warm_start);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct DenseSettings {
    /// Cap on working-set changes per solve; `None` picks `3 (rows + N) + 30`.
    /// Reaching it gives [`Status::IterationLimit`] and the hold-still command.
    pub max_iterations: Option<usize>,
    /// Offer the previous cycle's working set first when the structure is unchanged.
    pub warm_start: bool,
    /// Feasibility tolerance on normalised rows: a row counts as violated when it
    /// misses by more than `feasibility * (1 + |b_k|)`.
    pub feasibility: f64,
}

impl Default for DenseSettings {
    fn default() -> Self {
        Self {
            max_iterations: None,
            warm_start: true,
            feasibility: 1e-10,
        }
    }
}

impl DenseSettings {
    /// With this cap on working-set changes per solve (`None`: automatic).
    #[must_use]
    pub fn with_max_iterations(mut self, cap: Option<usize>) -> Self {
        self.max_iterations = cap;
        self
    }

    /// With or without warm starts.
    #[must_use]
    pub fn with_warm_start(mut self, on: bool) -> Self {
        self.warm_start = on;
        self
    }

    /// With this feasibility tolerance on normalised rows.
    #[must_use]
    pub fn with_feasibility(mut self, tolerance: f64) -> Self {
        self.feasibility = tolerance;
        self
    }
}

/// A normal counts as dependent on the active ones when its component in their
/// null space is below this fraction of its norm (in the `H^{-1}` metric).
const DEPENDENT: f64 = 1e-10;

/// Relative size of a miss that counts as rounding when a row depends on the
/// active ones (see `enter`).
const DEGENERATE: f64 = 1e-9;

/// The dense dual active-set backend.
#[derive(Debug, Clone, Default)]
pub struct DenseSolver {
    settings: DenseSettings,
    dims: Dims,
    /// `H` then, in place, its Cholesky factor `R` (`H = R'R`, `L = R'`).
    h: Vec<f64>,
    /// Objective columns padded to a fixed length for the Gram products.
    pad: Vec<[f64; factor::SHORT]>,
    /// `1 / R[i][i]` of the Cholesky factor `H = R'R`.
    inv_diag: Vec<f64>,
    /// Normals of the equality and inequality rows, normalised, one column of
    /// `active.ld` entries each (the padding zero); filled per row on first use
    /// in a solve (`normal_ready`).
    normals: Vec<f64>,
    normal_ready: Vec<bool>,
    /// The same rows, not yet normalised, as a `rows x N` column-major matrix,
    /// for violations `N'z`.
    rows_t: Vec<f64>,
    /// `1 / |n_k|` of every dense row (1 for a zero row).
    inv_scale: Vec<f64>,
    /// Slack `n_k'z - b_k` of every row at the last sweep, and the distance `z`
    /// has travelled since. Since `|n_k| = 1`, a row's slack has changed by at
    /// most `moved`, so a row with `slack + moved < 0` is violated for certain
    /// and may enter without a sweep.
    viol: Vec<f64>,
    moved: f64,
    /// The most violated open rows at the last sweep, most violated first, and
    /// their slacks then.
    candidates: Vec<usize>,
    candidate_viol: Vec<f64>,
    /// Whether some row is deferred (so that clearing is needed).
    any_deferred: bool,
    /// Right-hand side of every constraint in normalised `>=` form.
    rhs: Vec<f64>,
    /// Row norm of every constraint; 0 marks a row that can never bind.
    scale: Vec<f64>,
    /// Feasibility tolerance of every constraint, `feasibility (1 + |b_k|)`.
    tol: Vec<f64>,
    active: ActiveSet,
    /// Whether `active.j` holds this solve's `L^{-T}` (formed on first need).
    j_ready: bool,
    trial: Trial,
    in_set: Vec<bool>,
    /// Rows met to rounding at a degenerate vertex, skipped until the next drop.
    deferred: Vec<bool>,
    warm: Vec<usize>,
    warm_generation: Option<u64>,
    /// When the warm start is tried.
    retry: Retry,
    /// `g = R^{-T} C'd`, the unconstrained minimiser in whitened variables
    /// `R z` (the objective is `|R z - g|^2 / 2` plus a constant).
    g: Vec<f64>,
    /// Whether `z0` holds this solve's `R^{-1} g` (formed on first need).
    z0_ready: bool,
    /// The iterate `z`, the unconstrained minimiser `z0`, the step (these three
    /// with `active.ld` entries, the padding zero), `J' n`, `R^{-1} J_1' n`,
    /// and `J` as it was before a warm start was tried.
    z: Vec<f64>,
    z0: Vec<f64>,
    j_saved: Vec<f64>,
    step: Vec<f64>,
    d: Vec<f64>,
    rv: Vec<f64>,
}

/// How one constraint's entry into the working set ended.
enum Entry {
    Added,
    Redundant,
    Infeasible,
    Capped,
}

impl DenseSolver {
    /// A dense solver with the given settings (workspace is sized on first use).
    pub fn new(settings: DenseSettings) -> Self {
        Self {
            settings,
            ..Self::default()
        }
    }

    fn me(&self) -> usize {
        self.dims.rows.equality
    }
    fn dense_rows(&self) -> usize {
        self.dims.rows.equality + self.dims.rows.inequality
    }
    fn rows(&self) -> usize {
        self.dense_rows() + 2 * self.dims.ns()
    }

    fn row_of(&self, k: usize) -> Row {
        let (me, md, ns) = (self.me(), self.dense_rows(), self.dims.ns());
        if k < me {
            Row::Equality(k)
        } else if k < md {
            Row::Inequality(k - me)
        } else if k < md + ns {
            Row::SlackLower(k - md)
        } else {
            Row::SlackUpper(k - md - ns)
        }
    }

    /// The normalised normal of dense row `k` as a contiguous slice, gathered from
    /// `rows_t` the first time it is needed in a solve.
    fn normal(&mut self, k: usize) -> &[f64] {
        let (nv, ld, md) = (self.dims.variables(), self.active.ld, self.dense_rows());
        if k >= md {
            return &[];
        }
        if !self.normal_ready[k] {
            // Entries nv..ld are padding and stay zero.
            let col = &mut self.normals[k * ld..k * ld + nv];
            let inv = self.inv_scale[k];
            for (c, v) in col.iter_mut().enumerate() {
                *v = self.rows_t[c * md + k] * inv;
            }
            self.normal_ready[k] = true;
        }
        &self.normals[k * ld..(k + 1) * ld]
    }

    /// `n_k' z` at the current iterate for constraint `k` (before any equality
    /// sign flip).
    fn normal_dot(&mut self, k: usize) -> f64 {
        self.normal(k);
        self.normal_dot_at(k, &self.z)
    }

    /// `n_k' v`; a dense row's normal must have been gathered (`normal`).
    fn normal_dot_at(&self, k: usize, v: &[f64]) -> f64 {
        let (md, ns, n, ld) = (
            self.dense_rows(),
            self.dims.ns(),
            self.dims.n,
            self.active.ld,
        );
        if k < md {
            dot_if(self.active.wide, &self.normals[k * ld..(k + 1) * ld], v)
        } else if k < md + ns {
            v[n + k - md]
        } else {
            -v[n + k - md - ns]
        }
    }

    /// `d = J' (sign n_k)`.
    fn load_d(&mut self, k: usize, sign: f64) {
        let (nv, ld, md, ns, n) = (
            self.dims.variables(),
            self.active.ld,
            self.dense_rows(),
            self.dims.ns(),
            self.dims.n,
        );
        if k < md {
            self.normal(k);
            let nk = &self.normals[k * ld..(k + 1) * ld];
            gemv_t(&self.active.j, ld, nv, nk, &mut self.d);
            if sign < 0.0 {
                self.d.iter_mut().for_each(|v| *v = -*v);
            }
        } else {
            let (var, s) = if k < md + ns {
                (n + k - md, sign)
            } else {
                (n + k - md - ns, -sign)
            };
            let j = &self.active.j;
            for (c, dc) in self.d.iter_mut().enumerate() {
                *dc = s * j[c * ld + var];
            }
        }
    }

    fn tolerance(&self, k: usize) -> f64 {
        self.tol[k]
    }

    fn finish_optimal(&mut self, t: &Tableau, iterations: usize, out: &mut Solution) {
        let (n, me) = (self.dims.n, self.me());
        out.status = Status::Optimal;
        out.iterations = iterations;
        out.x.as_mut_slice().copy_from_slice(&self.z[..n]);
        out.s
            .as_mut_slice()
            .copy_from_slice(&self.z[n..self.dims.variables()]);
        let m = &mut out.multipliers;
        m.inequality.fill(0.0);
        m.equality.fill(0.0);
        m.slack_lower.fill(0.0);
        m.slack_upper.fill(0.0);
        if self.trial.pending {
            // The trial's rows are all inequalities or slack bounds, entered as is.
            self.trial.pending = false;
            for (k, u) in self.trial.members() {
                self.record_multiplier(k, u, 1.0, m);
            }
        } else {
            for pos in 0..self.active.len() {
                let (k, u, sign) = (
                    self.active.members[pos],
                    self.active.u[pos],
                    self.active.sign[pos],
                );
                self.record_multiplier(k, u, sign, m);
            }
            self.warm.clear();
            self.warm
                .extend(self.active.members.iter().copied().filter(|&k| k >= me));
        }
        self.warm_generation = Some(t.generation());
    }

    /// Writes the multiplier `u` of member `k` (entered with `sign`), converted
    /// from the normalised half-objective to the seed's convention.
    fn record_multiplier(&self, k: usize, u: f64, sign: f64, m: &mut Multipliers) {
        let (md, ns, me) = (self.dense_rows(), self.dims.ns(), self.me());
        let w = 2.0 * u;
        if k < me {
            m.equality[k] = -sign * w / self.scale[k];
        } else if k < md {
            m.inequality[k - me] = w / self.scale[k];
        } else if k < md + ns {
            m.slack_lower[k - md] = w;
        } else {
            m.slack_upper[k - md - ns] = w;
        }
    }
}

impl Backend for DenseSolver {
    fn name(&self) -> &'static str {
        "dense"
    }

    fn resize(&mut self, dims: Dims) {
        if dims == self.dims && !self.h.is_empty() {
            return;
        }
        self.dims = dims;
        let nv = dims.variables();
        let (rows, dense_rows) = (self.rows(), self.dense_rows());
        refill(&mut self.h, nv * nv, 0.0);
        refill(&mut self.pad, nv, [0.0; factor::SHORT]);
        refill(&mut self.inv_diag, nv, 0.0);
        self.active.resize(nv);
        let ld = self.active.ld;
        refill(&mut self.normals, dense_rows * ld, 0.0);
        refill(&mut self.rows_t, dense_rows * nv, 0.0);
        refill(&mut self.inv_scale, dense_rows, 1.0);
        refill(&mut self.normal_ready, dense_rows, false);
        refill(&mut self.viol, rows, 0.0);
        refill(&mut self.rhs, rows, 0.0);
        refill(&mut self.scale, rows, 0.0);
        refill(&mut self.tol, rows, 0.0);
        self.j_ready = false;
        self.trial.resize(nv);
        refill(&mut self.in_set, rows, false);
        self.candidates.clear();
        self.candidates.reserve(selection::CANDIDATES);
        self.candidate_viol.clear();
        self.candidate_viol.reserve(selection::CANDIDATES);
        refill(&mut self.deferred, rows, false);
        self.warm.clear();
        self.warm.reserve(nv);
        self.warm_generation = None;
        // Primal vectors have `ld` entries, the padding zero (see `ActiveSet::ld`).
        refill(&mut self.z, ld, 0.0);
        refill(&mut self.z0, ld, 0.0);
        refill(&mut self.g, nv, 0.0);
        self.z0_ready = false;
        refill(&mut self.j_saved, ld * nv, 0.0);
        refill(&mut self.step, ld, 0.0);
        refill(&mut self.d, nv, 0.0);
        refill(&mut self.rv, nv, 0.0);
    }

    fn solve(&mut self, t: &Tableau, out: &mut Solution) {
        self.resize(t.dims());
        out.conflict.clear();
        if !self.load(t) {
            out.hold_still(Status::NumericalFailure);
            return;
        }
        self.active.clear();
        self.trial.pending = false;
        self.in_set.fill(false);
        self.clear_deferred();
        let cap = self
            .settings
            .max_iterations
            .unwrap_or(3 * (self.rows() + self.dims.variables()) + 30);
        let mut iterations = 0;

        // Rows with a zero normal bind nothing, or contradict themselves.
        for k in 0..self.dense_rows() {
            if self.scale[k] == 0.0 {
                let miss = if k < self.me() {
                    self.rhs[k].abs()
                } else {
                    self.rhs[k]
                };
                if miss > self.settings.feasibility {
                    let row = self.row_of(k);
                    out.hold_still(Status::Infeasible(Infeasibility::of_rows(&[row])));
                    out.conflict.push(row);
                    return;
                }
            }
        }

        let warm = self.settings.warm_start && self.warm_generation == Some(t.generation());
        // Random, unrelated cycles rarely share a working set; after two misses in
        // a row the direct warm start is only retried now and then (`Retry`).
        // Offering the old rows first to `pick` also stops then: on unrelated
        // cycles they are poor choices that must be dropped again (measured: 20%
        // more working-set changes on `medium`, 10% on `large`).
        let due = self.retry.due();
        let try_warm = warm && due;
        // Without equalities the previous working set is tried first, as a
        // trial; when it is accepted the iterate never starts at z0.
        let mut outcome = if try_warm && self.me() == 0 {
            self.trial()
        } else {
            Warm::Undecided
        };
        if !matches!(outcome, Warm::Entered(_)) {
            self.start_at_minimum();
            for k in 0..self.me() {
                if self.scale[k] == 0.0 {
                    continue;
                }
                match self.enter(k, true, &mut iterations, cap) {
                    Entry::Added | Entry::Redundant => {}
                    Entry::Infeasible => return self.fail_infeasible(k, iterations, out),
                    Entry::Capped => return self.fail_capped(iterations, out),
                }
            }
            if try_warm && matches!(outcome, Warm::Undecided) {
                outcome = self.warm_by_updates();
            }
        }
        if try_warm {
            if let Warm::Entered(entered) = outcome {
                iterations += entered;
            }
            self.retry.record(matches!(outcome, Warm::Entered(_)));
        }
        let offer = warm && self.retry.succeeding();
        self.all_slacks();
        let mut polished = false;
        loop {
            while let Some(k) = self.pick(offer) {
                match self.enter(k, false, &mut iterations, cap) {
                    Entry::Added | Entry::Redundant => {}
                    Entry::Infeasible => return self.fail_infeasible(k, iterations, out),
                    Entry::Capped => return self.fail_capped(iterations, out),
                }
            }
            if polished || !self.any_deferred {
                break;
            }
            // Rows were set aside at a degenerate vertex as met to rounding. The
            // iterate, grown by many steps, is recomputed once from the working
            // set; rows it still misses then enter as usual.
            self.working_set_minimiser();
            self.z.copy_from_slice(&self.step);
            let me = self.me();
            for pos in 0..self.active.len() {
                let u = self.rv[pos];
                self.active.u[pos] = if self.active.members[pos] < me {
                    u
                } else {
                    u.max(0.0)
                };
            }
            self.clear_deferred();
            self.all_slacks();
            polished = true;
        }
        self.finish_optimal(t, iterations, out);
    }
}

impl DenseSolver {
    fn clear_deferred(&mut self) {
        if self.any_deferred {
            self.deferred.fill(false);
            self.any_deferred = false;
        }
    }

    fn fail_infeasible(&mut self, k: usize, iterations: usize, out: &mut Solution) {
        self.record_conflict(k, out);
        let kind = Infeasibility::of_rows(&out.conflict);
        out.hold_still(Status::Infeasible(kind));
        out.iterations = iterations;
        self.warm_generation = None;
    }

    fn fail_capped(&mut self, iterations: usize, out: &mut Solution) {
        out.hold_still(Status::IterationLimit);
        out.iterations = iterations;
        self.warm_generation = None;
    }
}
