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
//! (see `warm.rs`) and kept when it is dual feasible; it is also offered first to
//! the selection of violated rows.

mod active_set;
mod factor;
mod warm;

use super::backend::Backend;
use super::damping_for_trace;
use super::status::{Infeasibility, Row, Solution, Status};
use super::tableau::{Dims, Tableau};
use active_set::ActiveSet;
use factor::{axpy, cholesky, dot, gemv_cols, gemv_t, gram_into, inverse_upper};

/// Options of the dense backend.
#[derive(Debug, Clone, Copy, PartialEq)]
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

/// A normal counts as dependent on the active ones when its component in their
/// null space is below this fraction of its norm (in the `H^{-1}` metric).
const DEPENDENT: f64 = 1e-10;

/// Relative size of a miss that counts as rounding when a row depends on the
/// active ones (see `enter`).
const DEGENERATE: f64 = 1e-9;

/// Below this many entries in the dense rows, recomputing every slack with one
/// vectorised sweep is cheaper than screening rows one by one.
const SWEEP: usize = 1024;

/// The dense dual active-set backend.
#[derive(Debug, Clone, Default)]
pub struct DenseSolver {
    settings: DenseSettings,
    dims: Dims,
    /// `H` then, in place, its Cholesky factor `L`.
    h: Vec<f64>,
    /// Normals of the equality and inequality rows, one column each, normalised;
    /// filled per row on first use in a solve (`normal_ready`).
    normals: Vec<f64>,
    normal_ready: Vec<bool>,
    /// The same rows as a `rows x N` column-major matrix, for violations `N'z`.
    rows_t: Vec<f64>,
    /// Slack `n_k'z - b_k` of every row when last computed, and the path length
    /// `moved` had then. Since `|n_k| = 1`, a row's slack changes by at most the
    /// distance `z` travelled, so rows with `slack > moved - moved_at` are skipped
    /// without a product (safe screening).
    viol: Vec<f64>,
    moved_at: Vec<f64>,
    moved: f64,
    /// Right-hand side of every constraint in normalised `>=` form.
    rhs: Vec<f64>,
    /// Row norm of every constraint; 0 marks a row that can never bind.
    scale: Vec<f64>,
    /// Feasibility tolerance of every constraint, `feasibility (1 + |b_k|)`.
    tol: Vec<f64>,
    active: ActiveSet,
    in_set: Vec<bool>,
    /// Rows met to rounding at a degenerate vertex, skipped until the next drop.
    deferred: Vec<bool>,
    warm: Vec<usize>,
    warm_generation: Option<u64>,
    /// Consecutive cycles whose previous working set was not dual feasible.
    warm_misses: u32,
    solves: u64,
    /// The iterate `z`, the unconstrained minimiser `z0`, the step, `J' n`,
    /// `R^{-1} J_1' n`, and `J` as it was before a warm start was tried.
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
        let (nv, md) = (self.dims.variables(), self.dense_rows());
        if k >= md {
            return &[];
        }
        if !self.normal_ready[k] {
            let col = &mut self.normals[k * nv..(k + 1) * nv];
            for (c, v) in col.iter_mut().enumerate() {
                *v = self.rows_t[c * md + k];
            }
            self.normal_ready[k] = true;
        }
        &self.normals[k * nv..(k + 1) * nv]
    }

    /// `n_k' z` at the current iterate for constraint `k` (before any equality
    /// sign flip).
    fn normal_dot(&mut self, k: usize) -> f64 {
        self.normal(k);
        self.normal_dot_at(k, &self.z)
    }

    /// `n_k' v`; a dense row's normal must have been gathered (`normal`).
    fn normal_dot_at(&self, k: usize, v: &[f64]) -> f64 {
        let (md, ns, n, nv) = (
            self.dense_rows(),
            self.dims.ns(),
            self.dims.n,
            self.dims.variables(),
        );
        if k < md {
            dot(&self.normals[k * nv..(k + 1) * nv], v)
        } else if k < md + ns {
            v[n + k - md]
        } else {
            -v[n + k - md - ns]
        }
    }

    /// `d = J' (sign n_k)`.
    fn load_d(&mut self, k: usize, sign: f64) {
        let (nv, md, ns, n) = (
            self.dims.variables(),
            self.dense_rows(),
            self.dims.ns(),
            self.dims.n,
        );
        if k < md {
            self.normal(k);
            let nk = &self.normals[k * nv..(k + 1) * nv];
            gemv_t(&self.active.j, nv, nk, &mut self.d);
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
                *dc = s * j[c * nv + var];
            }
        }
    }

    fn tolerance(&self, k: usize) -> f64 {
        self.tol[k]
    }

    /// Builds `H`, `J = L^{-T}`, the unconstrained minimum and the normalised rows.
    /// Returns `false` if the Cholesky factorisation fails.
    fn load(&mut self, t: &Tableau) -> bool {
        let (n, ns, nv) = (self.dims.n, self.dims.ns(), self.dims.variables());
        self.h.fill(0.0);
        gram_into(&mut self.h, nv, 0, t.cx.as_slice(), t.cx.nrows(), n);
        gram_into(&mut self.h, nv, n, t.cs.as_slice(), t.cs.nrows(), ns);
        let trace: f64 = (0..nv).map(|i| self.h[i * nv + i]).sum();
        let lambda = damping_for_trace(trace, nv);
        for i in 0..nv {
            self.h[i * nv + i] += lambda;
        }
        if !cholesky(&mut self.h, nv) {
            return false;
        }
        inverse_upper(&self.h, &mut self.active.j, nv);

        // z0 = H^{-1} C'd = J (J' C'd); C'd has no slack part.
        let (cx, d) = (t.cx.as_slice(), t.d.as_slice());
        let mc = t.cx.nrows();
        self.step.fill(0.0);
        for c in 0..n {
            self.step[c] = dot(&cx[c * mc..(c + 1) * mc], d);
        }
        // J is still upper triangular: column c has rows 0..=c only.
        let j = &self.active.j;
        self.z.fill(0.0);
        for c in 0..nv {
            let jc = &j[c * nv..c * nv + c + 1];
            let dc = dot(jc, &self.step[..=c]);
            axpy(dc, jc, &mut self.z[..=c]);
        }
        self.z0.copy_from_slice(&self.z);

        // Rows in ">=" form: equality e'z = f as is, inequality g'z <= b as -g'z >= -b,
        // copied variable by variable with their squared norms accumulated alongside.
        let (me, md) = (self.me(), self.dense_rows());
        let mi = md - me;
        self.viol[..md].fill(0.0);
        for c in 0..nv {
            let col = &mut self.rows_t[c * md..(c + 1) * md];
            let (eq, ineq) = col.split_at_mut(me);
            let (src_e, src_i) = if c < n {
                (
                    &t.ex.as_slice()[c * me..(c + 1) * me],
                    &t.ax.as_slice()[c * mi..(c + 1) * mi],
                )
            } else {
                let c = c - n;
                (
                    &t.es.as_slice()[c * me..(c + 1) * me],
                    &t.as_.as_slice()[c * mi..(c + 1) * mi],
                )
            };
            let (norm_e, norm_i) = self.viol[..md].split_at_mut(me);
            for ((v, s), acc) in eq.iter_mut().zip(src_e).zip(norm_e) {
                *v = *s;
                *acc += s * s;
            }
            for ((v, s), acc) in ineq.iter_mut().zip(src_i).zip(norm_i) {
                *v = -s;
                *acc += s * s;
            }
        }
        let rhs_e = t.f.as_slice().iter();
        let rhs_i = t.b.as_slice().iter().map(|b| -b);
        for (k, rhs) in rhs_e.copied().chain(rhs_i).enumerate() {
            let norm = self.viol[k].sqrt();
            self.scale[k] = norm;
            // Zero rows keep their raw right-hand side; `solve` decides on them.
            let inv = if norm > 0.0 { 1.0 / norm } else { 1.0 };
            self.viol[k] = inv;
            self.rhs[k] = rhs * inv;
        }
        for c in 0..nv {
            let col = &mut self.rows_t[c * md..(c + 1) * md];
            col.iter_mut()
                .zip(&self.viol[..md])
                .for_each(|(v, inv)| *v *= inv);
        }
        // Contiguous copies of single rows are made on first use (`normal`).
        self.normal_ready.fill(false);
        for j in 0..ns {
            let (lo, up) = (t.ls[j], t.us[j]);
            self.rhs[md + j] = lo;
            self.scale[md + j] = if lo.is_finite() { 1.0 } else { 0.0 };
            self.rhs[md + ns + j] = -up;
            self.scale[md + ns + j] = if up.is_finite() { 1.0 } else { 0.0 };
        }
        let eps = self.settings.feasibility;
        for (tol, rhs) in self.tol.iter_mut().zip(&self.rhs) {
            *tol = eps * (1.0 + rhs.abs());
        }
        true
    }

    /// Slacks `n_k'z - b_k` of every row at the current iterate, in one sweep.
    fn all_slacks(&mut self) {
        let (nv, md) = (self.dims.variables(), self.dense_rows());
        let v = &mut self.viol[..md];
        v.iter_mut().zip(&self.rhs[..md]).for_each(|(v, b)| *v = -b);
        gemv_cols(&self.rows_t, md, 0..nv, &self.z, v);
        for k in md..self.rows() {
            self.viol[k] = self.normal_dot(k) - self.rhs[k];
        }
        self.moved = 0.0;
        self.moved_at.fill(0.0);
    }

    /// The slack of row `k` if it may be violated, refreshed; `None` when the
    /// screening bound or the refreshed value shows it holds.
    fn violation(&mut self, k: usize) -> Option<f64> {
        if self.in_set[k] || self.deferred[k] || self.scale[k] == 0.0 {
            return None;
        }
        let tol = self.tolerance(k);
        let drift = self.moved - self.moved_at[k];
        if self.viol[k] - drift >= -tol {
            return None;
        }
        if drift == 0.0 {
            return Some(self.viol[k]);
        }
        let s = self.normal_dot(k) - self.rhs[k];
        self.viol[k] = s;
        self.moved_at[k] = self.moved;
        (s < -tol).then_some(s)
    }

    /// The constraint to add next: a warm-start member if one is violated, else the
    /// most violated inequality.
    fn pick(&mut self, warm: bool) -> Option<usize> {
        if let Some(k) = self.pick_certain() {
            return Some(k);
        }
        if self.dense_rows() * self.dims.variables() <= SWEEP {
            self.all_slacks();
            return self.pick_fresh(warm);
        }
        if warm {
            for i in 0..self.warm.len() {
                let k = self.warm[i];
                if self.violation(k).is_some() {
                    return Some(k);
                }
            }
        }
        let mut best: Option<(usize, f64)> = None;
        for k in self.me()..self.rows() {
            if let Some(s) = self.violation(k) {
                if best.is_none_or(|(_, b)| s < b) {
                    best = Some((k, s));
                }
            }
        }
        best.map(|(k, _)| k)
    }

    /// A row that is violated for certain without computing anything: its slack
    /// when last computed plus the distance travelled since is still below
    /// `-tol`. The one with the most negative such bound is taken; `None` when no
    /// row is certainly violated and the slacks must be refreshed.
    fn pick_certain(&self) -> Option<usize> {
        let mut best = None;
        let mut worst = 0.0;
        for k in self.me()..self.rows() {
            let bound = self.viol[k] + (self.moved - self.moved_at[k]);
            if bound < -self.tol[k]
                && bound < worst
                && !self.in_set[k]
                && !self.deferred[k]
                && self.scale[k] != 0.0
            {
                worst = bound;
                best = Some(k);
            }
        }
        best
    }

    /// `pick` right after `all_slacks`: every slack is current, so one tight scan.
    fn pick_fresh(&self, warm: bool) -> Option<usize> {
        let open = |k: usize| !self.in_set[k] && !self.deferred[k] && self.scale[k] != 0.0;
        if warm {
            if let Some(&k) = self
                .warm
                .iter()
                .find(|&&k| open(k) && self.viol[k] < -self.tol[k])
            {
                return Some(k);
            }
        }
        let mut best = None;
        let mut worst = 0.0;
        for k in self.me()..self.rows() {
            let v = self.viol[k];
            if v < -self.tol[k] && v < worst && open(k) {
                worst = v;
                best = Some(k);
            }
        }
        best
    }

    /// Brings constraint `k` into the working set (Goldfarb-Idnani steps 2a-2c).
    fn enter(&mut self, k: usize, equality: bool, iterations: &mut usize, cap: usize) -> Entry {
        let nv = self.dims.variables();
        let mut slack = self.normal_dot(k) - self.rhs[k];
        let sign = if equality && slack > 0.0 { -1.0 } else { 1.0 };
        slack *= sign;
        let mut up = 0.0;
        // After a drop, `d` and the step are updated by the drop's rotations
        // (O(N)) instead of being recomputed (O(N^2)).
        let mut fresh = true;
        let (mut null2, mut full2) = (0.0, 0.0);
        loop {
            *iterations += 1;
            if *iterations > cap {
                return Entry::Capped;
            }
            let q = self.active.len();
            if fresh {
                self.load_d(k, sign);
                // Primal step direction z = J_2 d_2 and its length along n_k.
                self.step.fill(0.0);
                full2 = dot(&self.d, &self.d);
                null2 = dot(&self.d[q..], &self.d[q..]);
                gemv_cols(&self.active.j, nv, q..nv, &self.d, &mut self.step);
                fresh = false;
            }
            self.active.solve_r(&self.d, &mut self.rv);
            // Partial (dual) step: the first inequality member whose multiplier hits 0.
            let mut t1 = f64::INFINITY;
            let mut leave = None;
            for pos in 0..q {
                let member = self.active.members[pos];
                if member >= self.me() && self.rv[pos] > 0.0 {
                    let ratio = self.active.u[pos] / self.rv[pos];
                    if ratio < t1 {
                        t1 = ratio;
                        leave = Some(pos);
                    }
                }
            }
            let dependent = null2 <= DEPENDENT * DEPENDENT * full2;
            let t2 = if dependent {
                f64::INFINITY
            } else {
                -slack / null2
            };
            let t = t1.min(t2);
            if t == f64::INFINITY {
                // n_k = N_A r, so the miss equals the certificate's b_k - r'b_A; one of
                // the size of the rounding in that combination is a degenerate vertex
                // (more rows meet than there are variables), not a contradiction.
                let terms: f64 = (0..q)
                    .map(|pos| (self.rv[pos] * self.rhs[self.active.members[pos]]).abs())
                    .sum::<f64>()
                    + self.rhs[k].abs();
                if slack.abs() <= self.tolerance(k).max(DEGENERATE * (1.0 + terms)) {
                    self.deferred[k] = true;
                    return Entry::Redundant;
                }
                return Entry::Infeasible;
            }
            for pos in 0..q {
                self.active.u[pos] -= t * self.rv[pos];
            }
            up += t;
            if !dependent {
                axpy(t, &self.step, &mut self.z);
                self.moved += t * dot(&self.step, &self.step).sqrt();
                slack += t * null2;
            }
            if t2 <= t1 {
                self.active
                    .add(k, sign, up, &mut self.d, &mut self.step, null2);
                self.in_set[k] = true;
                return Entry::Added;
            }
            let Some(pos) = leave else {
                return Entry::Infeasible;
            };
            self.in_set[self.active.members[pos]] = false;
            self.active.drop_at(pos, &mut self.d);
            // With fewer members the iterate may move; deferred rows count again.
            self.deferred.fill(false);
            // Column q - 1 of J joins the null space.
            let c = q - 1;
            let dc = self.d[c];
            null2 += dc * dc;
            axpy(dc, &self.active.j[c * nv..(c + 1) * nv], &mut self.step);
        }
    }

    /// Records the conflicting rows: `k` and every member with a non-zero weight in
    /// the certificate `n_k = N_A r`.
    fn record_conflict(&self, k: usize, out: &mut Solution) {
        out.conflict.clear();
        out.conflict.push(self.row_of(k));
        let q = self.active.len();
        let big = self.rv[..q].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for pos in 0..q {
            if self.rv[pos].abs() > 1e-9 * big.max(1e-300) {
                out.conflict.push(self.row_of(self.active.members[pos]));
            }
        }
    }

    fn finish_optimal(&mut self, t: &Tableau, iterations: usize, out: &mut Solution) {
        let n = self.dims.n;
        let (md, ns, me) = (self.dense_rows(), self.dims.ns(), self.me());
        out.status = Status::Optimal;
        out.iterations = iterations;
        out.x.as_mut_slice().copy_from_slice(&self.z[..n]);
        out.s.as_mut_slice().copy_from_slice(&self.z[n..]);
        let m = &mut out.multipliers;
        m.inequality.fill(0.0);
        m.equality.fill(0.0);
        m.slack_lower.fill(0.0);
        m.slack_upper.fill(0.0);
        // Convert from the normalised half-objective to the seed's convention.
        for pos in 0..self.active.len() {
            let (k, u, sign) = (
                self.active.members[pos],
                self.active.u[pos],
                self.active.sign[pos],
            );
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
        self.warm.clear();
        self.warm
            .extend(self.active.members.iter().copied().filter(|&k| k >= me));
        self.warm_generation = Some(t.generation());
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
        let rows = self.rows();
        self.h = vec![0.0; nv * nv];
        self.normals = vec![0.0; self.dense_rows() * nv];
        self.rows_t = vec![0.0; self.dense_rows() * nv];
        self.normal_ready = vec![false; self.dense_rows()];
        self.viol = vec![0.0; rows];
        self.moved_at = vec![0.0; rows];
        self.rhs = vec![0.0; rows];
        self.scale = vec![0.0; rows];
        self.tol = vec![0.0; rows];
        self.active = ActiveSet::new(nv);
        self.in_set = vec![false; rows];
        self.deferred = vec![false; rows];
        self.warm = Vec::with_capacity(nv);
        self.warm_generation = None;
        self.z = vec![0.0; nv];
        self.z0 = vec![0.0; nv];
        self.j_saved = vec![0.0; nv * nv];
        self.step = vec![0.0; nv];
        self.d = vec![0.0; nv];
        self.rv = vec![0.0; nv];
    }

    fn solve(&mut self, t: &Tableau, out: &mut Solution) {
        self.resize(t.dims());
        out.conflict.clear();
        if !self.load(t) {
            out.hold_still(Status::NumericalFailure);
            return;
        }
        self.active.clear();
        self.in_set.fill(false);
        self.deferred.fill(false);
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
        let warm = self.settings.warm_start && self.warm_generation == Some(t.generation());
        // Random, unrelated cycles rarely share a working set; after two misses in
        // a row the direct warm start is only retried every 16th cycle, and the
        // old set is then just offered first to `pick`.
        self.solves = self.solves.wrapping_add(1);
        if warm && (self.warm_misses < 2 || self.solves % 16 == 0) {
            let entered = self.warm_start();
            iterations += entered;
            self.warm_misses = if entered > 0 {
                0
            } else {
                self.warm_misses.saturating_add(1)
            };
        }
        self.all_slacks();
        let mut polished = false;
        loop {
            while let Some(k) = self.pick(warm) {
                match self.enter(k, false, &mut iterations, cap) {
                    Entry::Added | Entry::Redundant => {}
                    Entry::Infeasible => return self.fail_infeasible(k, iterations, out),
                    Entry::Capped => return self.fail_capped(iterations, out),
                }
            }
            if polished || !self.deferred.iter().any(|&d| d) {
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
            self.deferred.fill(false);
            self.all_slacks();
            polished = true;
        }
        self.finish_optimal(t, iterations, out);
    }
}

impl DenseSolver {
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
