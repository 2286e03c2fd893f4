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
//! Every constraint has one index in the solver's numbering (`RowIndex`):
//!
//! ```text
//! 0 .. me            equality rows      Ex x + Es s = f   (entered from either side)
//! me .. md           inequality rows    Ax x + As s <= b   (md = me + mi)
//! md .. md + N       lower bounds z_v >= (Lx, Ls)_v         (N = n + ns variables)
//! md + N .. rows     upper bounds z_v <= (Ux, Us)_v         (rows = md + 2 N)
//! ```
//!
//! The first `md` are the dense rows, with normals; the bounds (joints first,
//! then slacks) are unit rows: their product with `z` is an entry, their `J'n`
//! a row of `J`, so an active bound costs no row product. [`DenseSolver`]'s `row_of` maps an index back to
//! the tableau's [`Row`].
//!
//! Equalities enter first and never leave. Entering them *is* their null-space
//! elimination: after `me` entries the first `me` columns of `J` span the
//! equalities' normals and every later step `J_2 J_2' n` stays on them, so the
//! inequalities are solved in the equalities' null space from then on. An
//! explicit elimination up front (one Householder update per equality, then
//! `z = z0 + J_1 R_E^{-T} (f - E z0)` once, as DAQP reduces equalities) was
//! measured against it: callgrind instructions per cycle 18.6k -> 18.7k on
//! `cisst7-eq` (one equality), 64.2k -> 63.9k on `medium` (three), 1.079M ->
//! 1.081M on `large` (six). It saves per equality only the ratio test and dual
//! step over the rows before it, which are empty, so it was not kept.
//!
//! When the tableau's structure is that of
//! the previous solve, the previous optimal working set is entered in one step
//! (see `warm.rs`) and kept when it is dual feasible; while such warm starts keep
//! succeeding, it is also offered first to the selection of violated rows.

// First, for its `wide_twin!` macro.
#[macro_use]
pub(super) mod simd;

mod active_set;
mod entry;
mod factor;
mod held;
mod load;
mod selection;
mod warm;

use super::backend::Backend;
use super::status::{Infeasibility, Multipliers, Row, Solution, Status};
use super::storage::refill;
use super::tableau::{Dims, Tableau};
use active_set::ActiveSet;
use factor::{Objective, dot_ld, gemv_t};
use load::Rows;
use selection::Pricing;
use warm::{Warm, WarmStart};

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
/// Some 500 times the rounding of one product (`eps = 2.2e-16`), so that
/// rounding left by the updates never counts as a component. At 1e-10,
/// joints steered by the damping alone (which the metric weighs 1e9 times a
/// slack with a unit cost) hid a slack entry of 2e-6, and two rows that
/// meet only through it were called contradictory.
const DEPENDENT: f64 = 1e-13;

/// Relative size of a miss that counts as rounding when a row depends on the
/// active ones (see `enter`).
const DEGENERATE: f64 = 1e-9;

/// The largest miss, relative to the terms a row sums, that a row set aside
/// at a degenerate vertex may have at an optimal end (see
/// `set_aside_rows_hold`): the neighbouring vertex the method may stop at
/// misses a dependent row by about 1e-7.
const SET_ASIDE: f64 = 1e-6;

/// A constraint's index in the solver's numbering (see the module docs):
/// equalities, then inequalities, then slack lower and upper bounds.
pub(super) type RowIndex = usize;

/// The dense dual active-set backend. Its state falls into a few parts, each
/// documented with when its contents are valid; all are sized by `resize` for
/// the tableau's dimensions and reuse their memory after that.
#[derive(Debug, Clone, Default)]
pub struct DenseSolver {
    settings: DenseSettings,
    dims: Dims,
    /// The objective's factor and unconstrained minimiser (`factor/mod.rs`).
    objective: Objective,
    /// The constraint rows in normalised `>=` form (`load.rs`).
    rows: Rows,
    /// Which violated row enters next (`selection.rs`).
    pricing: Pricing,
    /// The working set and its factors (`active_set.rs`).
    active: ActiveSet,
    /// What the warm start keeps between solves (`warm.rs`).
    warm: WarmStart,
    /// The iterate and the vectors of one step.
    iterate: Iterate,
}

/// The iterate and one step's vectors. `z` is valid from the start of a solve
/// (the unconstrained minimiser, then each step's result); the others are
/// scratch, valid within one entry or drop. `z` and `step` have `active.ld`
/// entries, the padding zero.
#[derive(Debug, Clone, Default)]
struct Iterate {
    /// The iterate `z = (x, s)`.
    z: Vec<f64>,
    /// The primal step `J_2 J_2' n` of the entering row.
    step: Vec<f64>,
    /// `J' n` of the entering row.
    jn: Vec<f64>,
    /// `R^{-1} J_1' n`: the dual step of the working set's members.
    r_inv_jn: Vec<f64>,
}

/// [`DenseSolver::bound_of`] for `md` dense rows and `nv` variables, for
/// code that holds parts of the solver mutably.
fn bound_of(k: usize, md: usize, nv: usize) -> (usize, f64) {
    if k < md + nv {
        (k - md, 1.0)
    } else {
        (k - md - nv, -1.0)
    }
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
        self.dense_rows() + 2 * self.dims.variables()
    }

    /// The variable of bound row `k >= md` and the sign of its unit normal:
    /// `+1` for a lower bound `z_v >= lo`, `-1` for an upper `-z_v >= -up`.
    fn bound_of(&self, k: usize) -> (usize, f64) {
        bound_of(k, self.dense_rows(), self.dims.variables())
    }

    fn row_of(&self, k: usize) -> Row {
        let (me, md, n) = (self.me(), self.dense_rows(), self.dims.n);
        if k < me {
            return Row::Equality(k);
        } else if k < md {
            return Row::Inequality(k - me);
        }
        match self.bound_of(k) {
            (v, s) if v < n && s > 0.0 => Row::Lower(v),
            (v, _) if v < n => Row::Upper(v),
            (v, s) if s > 0.0 => Row::SlackLower(v - n),
            (v, _) => Row::SlackUpper(v - n),
        }
    }

    /// The normalised normal of dense row `k` as a contiguous slice, gathered from
    /// `rows_t` the first time it is needed in a solve.
    fn normal(&mut self, k: usize) -> &[f64] {
        let (nv, ld, md) = (self.dims.variables(), self.active.ld, self.dense_rows());
        if k >= md {
            return &[];
        }
        if !self.rows.normal_ready[k] {
            // Entries nv..ld are padding and stay zero.
            let col = &mut self.rows.normals[k * ld..k * ld + nv];
            let inv = self.rows.inv_norm[k];
            for (c, v) in col.iter_mut().enumerate() {
                *v = self.rows.unscaled_t[c * self.rows.ld + k] * inv;
            }
            self.rows.normal_ready[k] = true;
        }
        &self.rows.normals[k * ld..(k + 1) * ld]
    }

    /// `n_k' z` at the current iterate for constraint `k` (before any equality
    /// sign flip).
    fn normal_dot(&mut self, k: usize) -> f64 {
        self.normal(k);
        self.normal_dot_at(k, &self.iterate.z)
    }

    /// `n_k' v`; a dense row's normal must have been gathered (`normal`).
    fn normal_dot_at(&self, k: usize, v: &[f64]) -> f64 {
        let (md, ld) = (self.dense_rows(), self.active.ld);
        if k < md {
            dot_ld(
                self.active.wide,
                ld,
                &self.rows.normals[k * ld..(k + 1) * ld],
                v,
            )
        } else {
            let (var, s) = self.bound_of(k);
            s * v[var]
        }
    }

    /// `d = J' (sign n_k)`.
    fn load_d(&mut self, k: usize, sign: f64) {
        let (nv, ld, md) = (self.dims.variables(), self.active.ld, self.dense_rows());
        if k < md {
            self.normal(k);
            let nk = &self.rows.normals[k * ld..(k + 1) * ld];
            gemv_t(&self.active.j, ld, nv, nk, &mut self.iterate.jn);
            if sign < 0.0 {
                self.iterate.jn.iter_mut().for_each(|v| *v = -*v);
            }
        } else {
            let (var, s) = self.bound_of(k);
            let s = s * sign;
            let j = &self.active.j;
            for (c, dc) in self.iterate.jn.iter_mut().enumerate() {
                *dc = s * j[c * ld + var];
            }
        }
    }

    /// Row `k`'s feasibility tolerance, `feasibility (1 + |b_k|)`.
    fn tolerance(&self, k: usize) -> f64 {
        if k < self.dense_rows() {
            self.rows.tol[k]
        } else {
            self.settings.feasibility * (1.0 + self.rows.rhs[k].abs())
        }
    }

    /// Whether row `k` can never bind: a zero dense row or an infinite bound.
    fn void(&self, k: usize) -> bool {
        if k < self.dense_rows() {
            self.rows.norm[k] == 0.0
        } else {
            !self.rows.rhs[k].is_finite()
        }
    }

    fn finish_optimal(&mut self, t: &Tableau, iterations: usize, out: &mut Solution) {
        let (n, me) = (self.dims.n, self.me());
        out.status = Status::Optimal;
        out.iterations = iterations;
        out.x.as_mut_slice().copy_from_slice(&self.iterate.z[..n]);
        out.s
            .as_mut_slice()
            .copy_from_slice(&self.iterate.z[n..self.dims.variables()]);
        let m = &mut out.multipliers;
        m.clear();
        if self.warm.trial.pending {
            // The trial's rows are all inequalities or slack bounds, entered as is.
            self.warm.trial.pending = false;
            for (k, u) in self.warm.trial.members() {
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
            self.warm.rows.clear();
            self.warm
                .rows
                .extend(self.active.members.iter().copied().filter(|&k| k >= me));
        }
        self.warm.generation = Some(t.generation());
    }

    /// Writes the multiplier `u` of member `k` (entered with `sign`), converted
    /// from the normalised half-objective to the seed's convention.
    fn record_multiplier(&self, k: usize, u: f64, sign: f64, m: &mut Multipliers) {
        let (md, me) = (self.dense_rows(), self.me());
        let w = 2.0 * u;
        if k < me {
            m.equality[k] = -sign * w / self.rows.norm[k];
        } else if k < md {
            m.inequality[k - me] = w / self.rows.norm[k];
        } else {
            match self.row_of(k) {
                Row::Lower(i) => m.lower[i] = w,
                Row::Upper(i) => m.upper[i] = w,
                Row::SlackLower(j) => m.slack_lower[j] = w,
                Row::SlackUpper(j) => m.slack_upper[j] = w,
                Row::Equality(_) | Row::Inequality(_) => {}
            }
        }
    }
}

impl Backend for DenseSolver {
    fn name(&self) -> &'static str {
        "dense"
    }

    fn spawn(&self) -> Box<dyn Backend> {
        Box::new(DenseSolver::new(self.settings))
    }

    /// `load` sums every entry's square on its way through the tableau.
    fn checks_entries(&self) -> bool {
        true
    }

    fn resize(&mut self, dims: Dims) {
        if dims == self.dims && !self.objective.chol.is_empty() {
            return;
        }
        self.dims = dims;
        let nv = dims.variables();
        let (rows, dense_rows) = (self.rows(), self.dense_rows());
        refill(&mut self.objective.chol, nv * nv, 0.0);
        refill(&mut self.objective.inv_diag, nv, 0.0);
        self.active.resize(nv, rows);
        let ld = self.active.ld;
        refill(&mut self.rows.normals, dense_rows * ld, 0.0);
        self.rows.ld = if simd::worth(dense_rows) {
            dense_rows.next_multiple_of(4)
        } else {
            dense_rows
        };
        let row_ld = self.rows.ld;
        refill(&mut self.rows.unscaled_t, row_ld * nv, 0.0);
        refill(&mut self.rows.inv_norm, dense_rows, 1.0);
        refill(&mut self.rows.normal_ready, dense_rows, false);
        refill(&mut self.pricing.margin, row_ld, 0.0);
        refill(&mut self.rows.rhs, rows, 0.0);
        refill(&mut self.rows.norm, dense_rows, 0.0);
        refill(&mut self.rows.tol, dense_rows, 0.0);
        refill(&mut self.rows.margin_start, row_ld, 0.0);
        refill(&mut self.rows.limit, 2 * nv, 0.0);
        self.warm.trial.resize(nv, ld);
        self.pricing.candidates.clear();
        self.pricing.candidates.reserve(selection::CANDIDATES);
        self.pricing.candidate_slack.clear();
        self.pricing.candidate_slack.reserve(selection::CANDIDATES);
        refill(&mut self.pricing.deferred, rows, false);
        self.warm.rows.clear();
        self.warm.rows.reserve(nv);
        self.warm.generation = None;
        // Primal vectors have `ld` entries, the padding zero (see `ActiveSet::ld`).
        refill(&mut self.iterate.z, ld, 0.0);
        refill(&mut self.objective.z0, ld, 0.0);
        refill(&mut self.objective.g, nv, 0.0);
        self.objective.z0_ready = false;
        refill(&mut self.warm.j_saved, ld * nv, 0.0);
        refill(&mut self.iterate.step, ld, 0.0);
        refill(&mut self.iterate.jn, nv, 0.0);
        refill(&mut self.iterate.r_inv_jn, nv, 0.0);
    }

    fn solve(&mut self, t: &Tableau, out: &mut Solution) {
        self.resize(t.dims());
        out.conflict.clear();
        let warm = self.settings.warm_start && self.warm.generation == Some(t.generation());
        // Random, unrelated cycles rarely share a working set; after two misses in
        // a row the direct warm start is only retried now and then (`Retry`).
        // Offering the old rows first to `pick` also stops then: on unrelated
        // cycles they are poor choices that must be dropped again (measured: 20%
        // more working-set changes on `medium`, 10% on `large`).
        let due = self.warm.retry.due();
        let try_warm = warm && due;
        // Without equalities the previous working set is tried first, as a
        // trial; with bounds among its rows, the trial holds them and works
        // on `H` itself, whose factorisation waits until it is needed.
        let trial = try_warm && self.me() == 0;
        let md = self.dense_rows();
        let nv_short = self.dims.variables() <= factor::SHORT;
        let held = trial && nv_short && self.warm.rows.iter().any(|&k| k >= md);
        if let Err(status) = self.load(t, held) {
            out.hold_still(status);
            return;
        }
        self.active.clear();
        self.warm.trial.pending = false;
        self.active.in_set.fill(false);
        self.clear_deferred();
        let cap = self
            .settings
            .max_iterations
            .unwrap_or(3 * (self.rows() + self.dims.variables()) + 30);
        let mut iterations = 0;

        // Rows with a zero normal bind nothing, or contradict themselves.
        for k in 0..self.dense_rows() * usize::from(self.rows.any_zero) {
            if self.rows.norm[k] == 0.0 {
                let miss = if k < self.me() {
                    self.rows.rhs[k].abs()
                } else {
                    self.rows.rhs[k]
                };
                if miss > self.settings.feasibility {
                    let row = self.row_of(k);
                    out.hold_still(Status::Infeasible(Infeasibility::of_rows(&[row])));
                    out.conflict.push(row);
                    return;
                }
            }
        }

        // When the trial is accepted the iterate never starts at z0.
        let mut outcome = if trial { self.trial() } else { Warm::Undecided };
        if !matches!(outcome, Warm::Entered(_)) {
            if !self.factor_objective() {
                out.hold_still(Status::NumericalFailure);
                return;
            }
            self.start_at_minimum();
            for k in 0..self.me() {
                if self.rows.norm[k] == 0.0 {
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
            self.warm.retry.record(matches!(outcome, Warm::Entered(_)));
        }
        let offer = warm && self.warm.retry.succeeding();
        self.all_margins();
        let mut polished = false;
        loop {
            while let Some(k) = self.pick(offer) {
                // After a held trial the factor is formed for the first entry.
                if !self.factor_objective() {
                    out.hold_still(Status::NumericalFailure);
                    return;
                }
                match self.enter(k, false, &mut iterations, cap) {
                    Entry::Added | Entry::Redundant => {}
                    Entry::Infeasible => return self.fail_infeasible(k, iterations, out),
                    Entry::Capped => return self.fail_capped(iterations, out),
                }
            }
            if polished || !self.pricing.any_deferred {
                break;
            }
            if !self.factor_objective() {
                out.hold_still(Status::NumericalFailure);
                return;
            }
            // Rows were set aside at a degenerate vertex as met to rounding. The
            // iterate, grown by many steps, is recomputed once from the working
            // set; rows it still misses then enter as usual.
            self.working_set_minimiser();
            self.iterate.z.copy_from_slice(&self.iterate.step);
            self.refine_on_working_set();
            let me = self.me();
            for pos in 0..self.active.len() {
                let u = self.iterate.r_inv_jn[pos];
                self.active.u[pos] = if self.active.members[pos] < me {
                    u
                } else {
                    u.max(0.0)
                };
            }
            self.clear_deferred();
            self.all_margins();
            polished = true;
        }
        if self.pricing.any_deferred && !self.set_aside_rows_hold() {
            out.hold_still(Status::NumericalFailure);
            out.iterations = iterations;
            self.warm.generation = None;
            return;
        }
        self.finish_optimal(t, iterations, out);
    }
}

impl DenseSolver {
    /// Whether every row set aside at a degenerate vertex holds at the end to
    /// [`SET_ASIDE`] of the terms it sums, `1 + |b_k| + sum_j |n_kj z_j|`.
    /// A row is set aside when its miss is within the rounding of the
    /// certificate `n_k = N_A r`, which grows with the weights `r`; with an
    /// unlimited slack entering rows with coefficients of about 1e-4, rows
    /// missed by 0.7 passed that test. Such an end is a numerical failure,
    /// not an optimum.
    fn set_aside_rows_hold(&mut self) -> bool {
        for k in 0..self.rows() {
            if !self.pricing.deferred[k] {
                continue;
            }
            let mut miss = self.rows.rhs[k] - self.normal_dot(k);
            if k < self.me() {
                // An equality misses on either side.
                miss = miss.abs();
            }
            if miss <= self.tolerance(k) {
                continue;
            }
            let terms = if k < self.dense_rows() {
                let ld = self.active.ld;
                let n = &self.rows.normals[k * ld..(k + 1) * ld];
                n.iter()
                    .zip(&self.iterate.z)
                    .map(|(a, v)| (a * v).abs())
                    .sum::<f64>()
            } else {
                self.iterate.z[self.bound_of(k).0].abs()
            };
            if miss > SET_ASIDE * (1.0 + self.rows.rhs[k].abs() + terms) {
                return false;
            }
        }
        true
    }

    fn clear_deferred(&mut self) {
        if self.pricing.any_deferred {
            self.pricing.deferred.fill(false);
            self.pricing.any_deferred = false;
        }
    }

    fn fail_infeasible(&mut self, k: usize, iterations: usize, out: &mut Solution) {
        self.record_conflict(k, out);
        let kind = Infeasibility::of_rows(&out.conflict);
        out.hold_still(Status::Infeasible(kind));
        out.iterations = iterations;
        self.warm.generation = None;
    }

    fn fail_capped(&mut self, iterations: usize, out: &mut Solution) {
        out.hold_still(Status::IterationLimit);
        out.iterations = iterations;
        self.warm.generation = None;
    }
}
