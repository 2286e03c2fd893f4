//! Warm start: enter the previous cycle's working set in one step.
//!
//! For a working set `A`, the minimiser of `1/2 z'Hz - c'z` on `n_k'z = b_k,
//! k in A`, and its multipliers are
//!
//! ```text
//! z = z0 + H^{-1} N_A u,   (N_A' H^{-1} N_A) u = b_A - N_A' z0,
//! ```
//!
//! where `z0` is the unconstrained minimiser. If every inequality multiplier is
//! non-negative the pair is dual feasible, which is all the dual active-set method
//! needs to continue from it; otherwise the set is abandoned for a cold start.
//! There are two ways to get there:
//!
//! - the *trial*, when there are no equalities: in the whitened variables
//!   `w = R z` (`H = R'R`) the objective is `|w - g|^2 / 2` with
//!   `g = R^{-T} C'd`, and row `k` reads `d_k'w >= b_k` with `d_k = R^{-T} n_k`
//!   (one triangular solve per row). With the thin QR factorisation
//!   `D = Q R_D`, `N_A' H^{-1} N_A = R_D' R_D`, so `y = R_D^{-T} (b_A - D'g)`,
//!   `w = g + Q y` and `u = R_D^{-1} y`. Neither `J`, nor the working set's
//!   factor, nor even `z0` is formed. If the sweep that follows finds
//!   no violated row, which is the usual case along a trajectory, the solve is
//!   over; otherwise the rows are entered into the factorisation first
//!   ([`ensure_factors`](DenseSolver::ensure_factors)), keeping `z` and `u`.
//!   With bounds among the rows (and at most 8 variables) the trial holds
//!   them instead (`held.rs`): those variables are fixed, the rest solve the
//!   reduced problem on `H` itself, whose factorisation then waits.
//! - by *updates* otherwise (active equalities, or rows that depend on each
//!   other): one Householder update of `J' N_A = [R; 0]` per row, no step lengths
//!   and no sweeps between them, then `z = z0 + J_1 y` with `R' y = b_A - N_A' z0`
//!   and `u = R^{-1} y`.

use super::RowIndex;
use super::factor::{Block, Factor, SHORT, axpy, dot, dot_if, gemv_cols, gemv_cols_set};
use super::factor::{solve_upper, solve_upper_t, solve_upper_t_cols};
use super::{DEPENDENT, DenseSolver};
use crate::optimizer::storage::refill;

/// What the warm start keeps from one solve to the next: the last optimal
/// working set (valid while the tableau's structure, `generation`, is the
/// same), when to try it again, and the scratch of a trial.
#[derive(Debug, Clone, Default)]
pub(super) struct WarmStart {
    /// The last optimal working set's rows, in factor order.
    pub(super) rows: Vec<RowIndex>,
    /// The tableau structure (`Tableau::generation`) they belong to.
    pub(super) generation: Option<u64>,

    /// When the warm start is tried.
    pub(super) retry: Retry,
    /// The trial's workspace (whitened rows, `R_D`, multipliers).
    pub(super) trial: Trial,
    /// `J` as it was before a warm start was tried, to restore on failure.
    pub(super) j_saved: Vec<f64>,
}

/// When the warm start is tried: every cycle while it keeps succeeding; after
/// two misses in a row only on retries, the first 16 cycles later, each failed
/// retry doubling the gap up to 256 cycles and a success resetting it.
///
/// Unrelated cycles (`large`, `medium`) rarely share a working set, and a
/// failed retry by updates enters every old row before it is rejected: with a
/// fixed gap of 16 that was 1-4% of a `large` solve (two interleaved runs
/// against never retrying). A trajectory that settles again warm-starts
/// within 16 to 256 cycles.
#[derive(Debug, Clone, Default)]
pub struct Retry {
    misses: u32,
    solves: u64,
    next: u64,
    gap: u64,
}

impl Retry {
    /// Gap after the second miss in a row.
    pub const FIRST_GAP: u64 = 16;
    /// Longest gap between retries.
    pub const MAX_GAP: u64 = 256;

    /// Counts one solve; whether the warm start is due in it.
    pub fn due(&mut self) -> bool {
        self.solves += 1;
        self.succeeding() || self.solves >= self.next
    }

    /// Records whether a try entered the previous working set.
    pub fn record(&mut self, entered: bool) {
        if entered {
            self.misses = 0;
            self.gap = Self::FIRST_GAP;
            return;
        }
        self.misses = self.misses.saturating_add(1);
        if !self.succeeding() {
            let gap = self.gap.clamp(Self::FIRST_GAP, Self::MAX_GAP);
            self.next = self.solves + gap;
            self.gap = (2 * gap).min(Self::MAX_GAP);
        }
    }

    /// Fewer than two misses in a row: the old rows are then also offered
    /// first to the choice of violated rows.
    pub fn succeeding(&self) -> bool {
        self.misses < 2
    }
}

/// How a warm start ended.
pub enum Warm {
    /// This many rows entered; the iterate is their minimiser.
    Entered(usize),
    /// The previous working set is not dual feasible here: start cold.
    Rejected,
    /// The trial cannot decide (no rows, or rows that depend on each other).
    Undecided,
}

/// Workspace of the trial: the rows tried, `D = R^{-T} N_A = Q R_D` and the
/// multipliers.
#[derive(Debug, Clone, Default)]
pub struct Trial {
    pub(super) rows: Vec<usize>,
    /// Entries per column of `q`: the `N` variables, then zero padding up to
    /// the solver's `active.ld`.
    pub(super) ld: usize,
    /// `D`, then in place `Q`, column-major `ld x |A|`.
    pub(super) q: Vec<f64>,
    /// `R_D`, upper triangular, column-major `|A| x |A|`.
    pub(super) r: Vec<f64>,
    /// `1 / R_D[i][i]`.
    pub(super) inv_diag: Vec<f64>,
    /// `b_A - D'g`, then `y`, then the multipliers `u`.
    pub(super) u: Vec<f64>,
    /// Whether `z` is the trial's minimiser and its rows are not yet factorised.
    pub pending: bool,
}

impl Trial {
    /// Sizes the trial workspace for `dim` variables in columns of `ld`
    /// entries (at most `dim` rows are tried), reusing its storage.
    pub fn resize(&mut self, dim: usize, ld: usize) {
        self.rows.clear();
        self.rows.reserve(dim);
        self.ld = ld;
        refill(&mut self.q, ld * dim, 0.0);
        refill(&mut self.r, dim * dim, 0.0);
        refill(&mut self.inv_diag, dim, 0.0);
        refill(&mut self.u, dim, 0.0);
        self.pending = false;
    }

    /// `D = Q R_D` by Gram-Schmidt with a second pass per column, which keeps
    /// `Q` orthonormal to rounding (`N'z = b_A` then holds as closely as after
    /// Householder updates; solved through the normal equations `D'D`, a
    /// trajectory's answer missed a bound by 1.8e-9). `false` when a column
    /// depends on the ones before it: its orthogonal part is below `DEPENDENT`
    /// of its norm, the test the updates make.
    pub(super) fn orthonormalise(&mut self, p: usize) -> bool {
        if self.ld == SHORT {
            return self.orthonormalise_short(p);
        }
        let ld = self.ld;
        self.r[..p * p].fill(0.0);
        for i in 0..p {
            let (done, rest) = self.q.split_at_mut(i * ld);
            let col = &mut rest[..ld];
            let norm2 = dot(col, col);
            for _ in 0..2 {
                for j in 0..i {
                    let qj = &done[j * ld..(j + 1) * ld];
                    let c = dot(qj, col);
                    axpy(-c, qj, col);
                    self.r[i * p + j] += c;
                }
            }
            let rest2 = dot(col, col);
            if !finish_column(&mut self.r, &mut self.inv_diag, (i, p), col, (norm2, rest2)) {
                return false;
            }
        }
        true
    }

    /// [`orthonormalise`](Self::orthonormalise) on columns of 8 entries (5
    /// to 8 variables): every product is straight-line code on arrays, where
    /// the general loops spent more on their set-up than on the 7 products
    /// (`cisst7-traj` 12.2k -> 11.5k instructions per cycle).
    fn orthonormalise_short(&mut self, p: usize) -> bool {
        fn dot8(a: &[f64; SHORT], b: &[f64; SHORT]) -> f64 {
            let mut s = [0.0; SHORT];
            for l in 0..SHORT {
                s[l] = a[l] * b[l];
            }
            ((s[0] + s[4]) + (s[1] + s[5])) + ((s[2] + s[6]) + (s[3] + s[7]))
        }
        self.r[..p * p].fill(0.0);
        let (cols, _) = self.q.as_chunks_mut::<SHORT>();
        for i in 0..p {
            let (done, rest) = cols.split_at_mut(i);
            let col = &mut rest[0];
            let norm2 = dot8(col, col);
            for _ in 0..2 {
                for (j, qj) in done.iter().enumerate() {
                    let c = dot8(qj, col);
                    for (v, q) in col.iter_mut().zip(qj) {
                        *v -= c * q;
                    }
                    self.r[i * p + j] += c;
                }
            }
            let rest2 = dot8(col, col);
            if !finish_column(&mut self.r, &mut self.inv_diag, (i, p), col, (norm2, rest2)) {
                return false;
            }
        }
        true
    }

    /// The minimiser on the first `p` rows in whitened variables, given
    /// their whitened normals `D` in `q`, their misses `b - D'g` in `u` and
    /// `w = g`: `D = Q R_D`, `y = R_D^{-T} (b - D'g)`, `w += Q y`, and the
    /// multipliers `u = R_D^{-1} y`. `None` when the rows depend on each
    /// other, else whether every multiplier is non-negative.
    pub(super) fn minimise(&mut self, p: usize, w: &mut [f64]) -> Option<bool> {
        if !self.orthonormalise(p) {
            return None;
        }
        let rd = Block {
            ld: p,
            at: 0,
            size: p,
        };
        solve_upper_t(&self.r, rd, &self.inv_diag, &mut self.u);
        gemv_cols(&self.q, self.ld, 0..p, &self.u, w);
        solve_upper(&self.r, rd, &self.inv_diag, &mut self.u);
        Some(self.u[..p].iter().all(|&u| u >= 0.0))
    }

    /// The rows tried and their multipliers.
    pub fn members(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.rows.iter().copied().zip(self.u.iter().copied())
    }
}

/// Ends column `i` of `D = Q R_D` once its projections are removed: `false`
/// when the squared norm left, `rest2`, is below `DEPENDENT^2` of the
/// column's own `norm2` (or not a number); else `R_D[i][i]`, its inverse and
/// the column of `Q`.
fn finish_column(
    r: &mut [f64],
    inv_diag: &mut [f64],
    (i, p): (usize, usize),
    col: &mut [f64],
    (norm2, rest2): (f64, f64),
) -> bool {
    let independent = rest2 > DEPENDENT * DEPENDENT * norm2;
    if !independent {
        return false;
    }
    let rii = rest2.sqrt();
    r[i * p + i] = rii;
    inv_diag[i] = 1.0 / rii;
    col.iter_mut().for_each(|v| *v *= inv_diag[i]);
    true
}

impl DenseSolver {
    /// The trial (no equalities, `z` not yet started): on acceptance `z` is the
    /// minimiser on the previous working set, whose rows count as members.
    pub(super) fn trial(&mut self) -> Warm {
        let (nv, md) = (self.dims.variables(), self.dense_rows());
        let [joints, slacks] = self.blocks();
        self.warm.trial.rows.clear();
        for i in 0..self.warm.rows.len() {
            let k = self.warm.rows[i];
            if !self.void(k) {
                self.warm.trial.rows.push(k);
            }
        }
        let p = self.warm.trial.rows.len();
        if p == 0 {
            return Warm::Undecided;
        }
        let pending = self.objective.factor == Factor::Pending;
        if pending && nv <= SHORT && self.warm.trial.rows.iter().any(|&k| k >= md) {
            return self.trial_held();
        }
        if !self.factor_objective() {
            // `solve` finds the failure again and holds still.
            return Warm::Undecided;
        }
        let ld = self.warm.trial.ld;
        for i in 0..p {
            let k = self.warm.trial.rows[i];
            let bound = (k >= md).then(|| self.bound_of(k));
            // Entries nv..ld are padding, zeroed so that no earlier solve's
            // rounding stays there.
            let (col, padding) = self.warm.trial.q[i * ld..(i + 1) * ld].split_at_mut(nv);
            padding.fill(0.0);
            if k < md {
                let inv = self.rows.inv_norm[k];
                for (c, v) in col.iter_mut().enumerate() {
                    *v = self.rows.unscaled_t[c * self.rows.ld + k] * inv;
                }
            } else {
                // A bound's normal is +-e_v.
                col.fill(0.0);
                if let Some((v, sign)) = bound {
                    col[v] = sign;
                }
            }
        }
        let normals = &mut self.warm.trial.q[..p * ld];
        for b in [joints, slacks] {
            solve_upper_t_cols(
                &self.objective.chol,
                b,
                &self.objective.inv_diag,
                normals,
                ld,
            );
        }
        for (i, &k) in self.warm.trial.rows.iter().enumerate() {
            // n_k'z = d_k'(R z): the row's miss at the unconstrained minimum.
            let col = &self.warm.trial.q[i * ld..i * ld + nv];
            self.warm.trial.u[i] = self.rows.rhs[k] - dot(col, &self.objective.g);
        }
        let t = &mut self.warm.trial;
        // R z = g + Q y.
        self.iterate.z[..nv].copy_from_slice(&self.objective.g);
        match t.minimise(p, &mut self.iterate.z) {
            None => return Warm::Undecided,
            Some(false) => return Warm::Rejected,
            Some(true) => {}
        }
        for b in [joints, slacks] {
            solve_upper(
                &self.objective.chol,
                b,
                &self.objective.inv_diag,
                &mut self.iterate.z,
            );
        }
        for &k in &t.rows {
            self.active.in_set[k] = true;
        }
        t.pending = true;
        Warm::Entered(p)
    }

    /// Makes `J` and the working set's factor current: before the first row that
    /// enters by updates, a pending trial's rows are factorised (each one
    /// Householder update; `z` and the multipliers are already those of the set).
    pub(super) fn ensure_factors(&mut self) {
        self.factor_j();
        if !self.warm.trial.pending {
            return;
        }
        self.warm.trial.pending = false;
        for i in 0..self.warm.trial.rows.len() {
            let (k, u) = (self.warm.trial.rows[i], self.warm.trial.u[i]);
            // The trial found the rows independent; a row refused here at the
            // rounding edge leaves the set and is picked again if violated.
            if !self.add_by_update(k, u) {
                self.active.in_set[k] = false;
            }
        }
    }

    /// Enters row `k` (as is) with multiplier `u` by one Householder update of
    /// the factors; `false`, with nothing changed, when its normal depends on the
    /// members'.
    fn add_by_update(&mut self, k: usize, u: f64) -> bool {
        let (nv, ld) = (self.dims.variables(), self.active.ld);
        self.load_d(k, 1.0);
        let q = self.active.len();
        let wide = self.active.wide;
        let (d1, d2) = self.iterate.jn.split_at(q);
        let null2 = dot_if(wide, d2, d2);
        if null2 <= DEPENDENT * DEPENDENT * (dot_if(wide, d1, d1) + null2) {
            return false;
        }
        gemv_cols_set(
            &self.active.j,
            ld,
            q..nv,
            &self.iterate.jn,
            &mut self.iterate.step,
        );
        self.active.add(
            k,
            1.0,
            u,
            &mut self.iterate.jn,
            &mut self.iterate.step,
            null2,
        );
        self.active.in_set[k] = true;
        true
    }

    /// The warm start by factor updates, after the equalities have entered.
    pub(super) fn warm_by_updates(&mut self) -> Warm {
        self.factor_j();
        let first = self.active.len();
        self.warm.j_saved.copy_from_slice(&self.active.j);
        for i in 0..self.warm.rows.len() {
            let k = self.warm.rows[i];
            if !self.active.in_set[k] && !self.void(k) {
                // A dependent row is left out; the multipliers follow below.
                self.add_by_update(k, 0.0);
            }
        }
        let q = self.active.len();
        if q == first {
            return Warm::Rejected;
        }
        self.working_set_minimiser();
        let me = self.me();
        let dual_feasible =
            (0..q).all(|pos| self.active.members[pos] < me || self.iterate.r_inv_jn[pos] >= 0.0);
        if !dual_feasible {
            for pos in first..q {
                self.active.in_set[self.active.members[pos]] = false;
            }
            self.active.truncate(first);
            self.active.j.copy_from_slice(&self.warm.j_saved);
            return Warm::Rejected;
        }
        self.active.u.copy_from_slice(&self.iterate.r_inv_jn[..q]);
        self.iterate.z.copy_from_slice(&self.iterate.step);
        Warm::Entered(q - first)
    }

    /// The minimiser on the working set, straight from `z0`: `step <- z0 + J_1 y`
    /// with `R' y = b_A - N_A' z0`, and `rv <- u = R^{-1} y`. Every row must have
    /// its normal gathered.
    pub(super) fn working_set_minimiser(&mut self) {
        self.ensure_z0();
        let q = self.active.len();
        let mut y = std::mem::take(&mut self.iterate.r_inv_jn);
        self.working_set_residuals(&self.objective.z0, &mut y);
        self.iterate.step.copy_from_slice(&self.objective.z0);
        gemv_cols(
            &self.active.j,
            self.active.ld,
            0..q,
            &y,
            &mut self.iterate.step,
        );
        self.iterate.jn[..q].copy_from_slice(&y[..q]);
        self.iterate.r_inv_jn = y;
        self.active
            .solve_r(&self.iterate.jn, &mut self.iterate.r_inv_jn);
    }

    /// One step of iterative refinement after [`working_set_minimiser`]
    /// (whose `y` is still in `jn`), once `z` holds its minimiser:
    /// `R' y' = b_A - N_A' z`, then `z <- z + J_1 y'` and `u = R^{-1} (y + y')`
    /// into `rv`.
    ///
    /// The minimiser misses its rows by the rounding of `z0 + J_1 y`, about
    /// `cond(N_A) eps`; a row that depends on them with weights `r` (a
    /// degenerate vertex) is then missed by `r'` those misses. With weights of
    /// 1e5 (a slack entering one row with a coefficient of 4e-5) that was a
    /// slack bound broken by 1.7e-6 at an "optimal" end; the residuals
    /// computed at `z` itself are exact to rounding, so one step brings the
    /// misses down to that.
    ///
    /// [`working_set_minimiser`]: Self::working_set_minimiser
    pub(super) fn refine_on_working_set(&mut self) {
        let q = self.active.len();
        let mut y = std::mem::take(&mut self.iterate.step);
        self.working_set_residuals(&self.iterate.z, &mut y);
        gemv_cols(
            &self.active.j,
            self.active.ld,
            0..q,
            &y,
            &mut self.iterate.z,
        );
        for (total, dy) in self.iterate.jn[..q].iter_mut().zip(&y) {
            *total += dy;
        }
        self.iterate.step = y;
        self.active
            .solve_r(&self.iterate.jn, &mut self.iterate.r_inv_jn);
    }

    /// `y[..q]` with `R' y = sign (b_A - N_A' p)`: forward substitution with the
    /// working set's factor, the members' misses at `p` on the right.
    fn working_set_residuals(&self, p: &[f64], y: &mut [f64]) {
        let nv = self.dims.variables();
        for pos in 0..self.active.len() {
            let (k, sign) = (self.active.members[pos], self.active.sign[pos]);
            let mut v = sign * (self.rows.rhs[k] - self.normal_dot_at(k, p));
            let col = &self.active.r[pos * nv..pos * nv + pos + 1];
            v -= dot(&col[..pos], &y[..pos]);
            y[pos] = v / col[pos];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Retry, SHORT, Trial};

    /// A trial workspace holding the columns `d` (7 entries each) in columns of `ld`.
    fn trial_of(d: &[[f64; 7]], ld: usize) -> Trial {
        let mut t = Trial::default();
        t.resize(7, ld);
        for (i, col) in d.iter().enumerate() {
            t.q[i * ld..i * ld + 7].copy_from_slice(col);
        }
        t
    }

    /// Both Gram-Schmidt paths (8-entry arrays, general loops) give an
    /// orthonormal `Q` with `Q R_D = D`, the same factors, and refuse a
    /// column that depends on the ones before it.
    #[test]
    fn both_orthonormalisations_factor_the_trial_rows() {
        let d = [
            [1.0, 2.0, 0.0, -1.0, 0.5, 3.0, 1.0],
            [0.0, 1.0, 1.0, 2.0, -2.0, 0.0, 1.5],
            [2.0, -1.0, 0.5, 0.0, 1.0, 1.0, -1.0],
        ];
        let (p, short, general) = (3, trial_of(&d, SHORT), trial_of(&d, 7));
        for (mut t, ld) in [(short, SHORT), (general, 7)] {
            assert!(t.orthonormalise(p));
            let q = |i: usize, r: usize| t.q[i * ld + r];
            for (i, di) in d.iter().enumerate() {
                for j in 0..p {
                    let qq: f64 = (0..7).map(|r| q(i, r) * q(j, r)).sum();
                    assert!((qq - f64::from(u8::from(i == j))).abs() < 1e-12);
                }
                for (r, &want) in di.iter().enumerate() {
                    // Column i of Q R_D: sum over j <= i of Q[:, j] R_D[j][i].
                    let qr: f64 = (0..=i).map(|j| q(j, r) * t.r[i * p + j]).sum();
                    assert!((qr - want).abs() < 1e-12, "ld {ld} ({r}, {i})");
                }
                assert!((t.inv_diag[i] * t.r[i * p + i] - 1.0).abs() < 1e-12);
            }
            assert!(t.q[7..ld].iter().all(|&v| v == 0.0), "padding stays zero");
        }
        let mut dependent = d;
        for (r, v) in dependent[2].iter_mut().enumerate() {
            *v = 2.0 * d[0][r] - 0.5 * d[1][r];
        }
        for ld in [SHORT, 7] {
            assert!(!trial_of(&dependent, ld).orthonormalise(p), "ld {ld}");
        }
    }

    /// The solves (numbered from 1) in which a warm start that always misses
    /// is tried, up to `last`.
    fn tries(retry: &mut Retry, first: u64, last: u64) -> Vec<u64> {
        (first..=last)
            .filter(|_| {
                let due = retry.due();
                if due {
                    retry.record(false);
                }
                due
            })
            .collect()
    }

    #[test]
    fn retries_back_off_while_missing_and_resume_after_a_success() {
        let mut retry = Retry::default();
        // Two misses in a row, then gaps of 16, 32, 64, 128 and at most 256.
        assert_eq!(
            tries(&mut retry, 1, 760),
            [1, 2, 18, 50, 114, 242, 498, 754]
        );
        assert!(!retry.succeeding());
        // A success: tried every cycle again, and the gaps start at 16 again.
        retry.record(true);
        assert!(retry.succeeding());
        assert_eq!(tries(&mut retry, 761, 800), [761, 762, 778]);
    }
}
