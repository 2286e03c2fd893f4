//! Loading a tableau into the dense workspace: the damped normal matrix and its
//! factor, the unconstrained minimiser and the rows in normalised `>=` form.

use super::DenseSolver;
use super::factor::{
    Block, Factor, SHORT, cholesky, gram_and_dots, gram_into, inverse_upper, solve_upper,
    solve_upper_t,
};
use super::simd;
use crate::optimizer::damping_for_trace;
use crate::optimizer::status::Status;
use crate::optimizer::tableau::Tableau;
use crate::optimizer::validate::{self, MAX_ENTRY, sum_of_squares};

/// The constraint rows in the solver's numbering (`RowIndex`):
/// set by `load` at the start of every solve, valid for the whole solve.
/// Normals are gathered per row on first use (`normal_ready`).
#[derive(Debug, Clone, Default)]
pub(super) struct Rows {
    /// Normals of the equality and inequality rows, normalised, one column of
    /// `active.ld` entries each (the padding zero); row `k`'s is valid when
    /// `normal_ready[k]`.
    pub(super) normals: Vec<f64>,
    /// Whether row `k`'s normal has been gathered in this solve.
    pub(super) normal_ready: Vec<bool>,
    /// The equality and inequality rows, not normalised, as a `rows x N`
    /// column-major matrix, for the slacks `N'z` of a sweep.
    pub(super) unscaled_t: Vec<f64>,
    /// Entries per column of `unscaled_t`, `pricing.margin` and
    /// `margin_start`: the `md` rows, rounded up to whole 4-entry lanes when
    /// the sweep runs on the 256-bit kernels (16 rows or more), the rows
    /// between zero. The sweep's passes then have no scalar tail (`medium`,
    /// 43 rows: 3 of them in every pass).
    pub(super) ld: usize,
    /// `1 / |n_k|` of every equality and inequality row (1 for a zero row).
    pub(super) inv_norm: Vec<f64>,
    /// Right-hand side `b_k` of every row in normalised `n_k'z >= b_k` form.
    pub(super) rhs: Vec<f64>,
    /// `|n_k|` of every equality and inequality row as written; 0 marks a row
    /// that can never bind (a bound never binds when its `b_k` is infinite,
    /// see `DenseSolver::void`).
    pub(super) norm: Vec<f64>,
    /// Whether some `norm` is 0 (then `solve` looks at those rows).
    pub(super) any_zero: bool,
    /// Feasibility tolerance `feasibility (1 + |b_k|)` of every equality and
    /// inequality row (a bound's is computed where needed, see `tolerance`).
    pub(super) tol: Vec<f64>,
    /// `|n_k| tol_k - b'_k` of every equality and inequality row, with `b'_k`
    /// its right-hand side as written (not normalised): a sweep starts row
    /// `k`'s sum `n'_k z` of the unscaled row here (see `Pricing::margin`).
    pub(super) margin_start: Vec<f64>,
    /// Where each bound counts as violated, as a value of its variable: a
    /// lower bound below `lo - tol`, an upper one above `up + tol` (bound row
    /// `md + i` at `i`; infinite for no bound). One comparison per bound.
    pub(super) limit: Vec<f64>,
    /// The joints, the slacks, both or neither: the variables whose bounds
    /// the scans visit, those of the blocks with a finite bound (`medium`
    /// bounds its 3 slacks only, of 10 variables).
    pub(super) bounded: std::ops::Range<usize>,
}

impl DenseSolver {
    /// Builds `H` and its factor, the whitened unconstrained minimum `g` and the
    /// normalised rows (`J` follows on demand, [`factor_j`](Self::factor_j)).
    /// With `defer`, `H` and `C'd` are left as they are for the held trial
    /// (`held.rs`), factorised later by
    /// [`factor_objective`](Self::factor_objective) when needed.
    ///
    /// It checks the entries on the way ([`Backend::checks_entries`]): the
    /// trace of `C'C`, the rows' squared norms and the right-hand sides'
    /// squares add up to the sum of every entry's square. The status to hold
    /// still with when that finds a bad entry, or when the factorisation
    /// fails.
    ///
    /// [`Backend::checks_entries`]: crate::optimizer::backend::Backend::checks_entries
    pub(super) fn load(&mut self, t: &Tableau, defer: bool) -> Result<(), Status> {
        let (n, ns, nv) = (self.dims.n, self.dims.ns(), self.dims.variables());
        // Only the diagonal blocks' upper triangles are ever written (here
        // and by the factorisation) or read, so the rest stays as `resize`
        // zeroed it.
        // The unconstrained minimiser is z0 = H^{-1} C'd = R^{-1} g with
        // g = R^{-T} C'd; C'd, and so g and z0, has no slack part. Only g is
        // formed here: a warm start that is accepted works on g alone.
        let (cx, cs, d) = (t.cx.as_slice(), t.cs.as_slice(), t.d.as_slice());
        self.objective.g.fill(0.0);
        let (h, cd) = (&mut self.objective.chol, &mut self.objective.g[..n]);
        gram_and_dots(h, nv, cx, (t.cx.nrows(), n), d, cd);
        gram_into(h, nv, n, cs, (t.cs.nrows(), ns));
        let trace: f64 = (0..nv).map(|i| self.objective.chol[i * nv + i]).sum();

        // Rows in ">=" form: equality e'z = f as is, inequality g'z <= b as -g'z >= -b,
        // copied variable by variable with their squared norms accumulated alongside
        // (in `pricing.margin`, free until the first sweep).
        let (me, md) = (self.me(), self.dense_rows());
        let norms = &mut self.pricing.margin[..md];
        norms.fill(0.0);
        let (rows, ld) = (&mut self.rows.unscaled_t, self.rows.ld);
        if !(simd::worth(md) && simd::copy_rows(t, me, (rows, ld), norms)) {
            copy_rows(t, me, (rows, ld), norms);
        }
        let rhs_e = t.f.as_slice().iter();
        let rhs_i = t.b.as_slice().iter().map(|b| -b);
        let eps = self.settings.feasibility;
        let mut squares = trace + sum_of_squares(&[d, t.b.as_slice(), t.f.as_slice()]);
        let mut smallest = f64::INFINITY;
        for (k, rhs) in rhs_e.copied().chain(rhs_i).enumerate() {
            let norm2 = self.pricing.margin[k];
            squares += norm2;
            smallest = smallest.min(norm2);
            let norm = norm2.sqrt();
            self.rows.norm[k] = norm;
            // Zero rows keep their raw right-hand side; `solve` decides on them.
            let inv = if norm > 0.0 { 1.0 / norm } else { 1.0 };
            self.rows.inv_norm[k] = inv;
            self.rows.rhs[k] = rhs * inv;
            let tol = eps * (1.0 + (rhs * inv).abs());
            self.rows.tol[k] = tol;
            self.rows.margin_start[k] = norm * tol - rhs;
        }
        // Not a number, or too large: there may be a bad entry (or many near
        // the limit, which the search accepts).
        if squares.is_nan() || squares > MAX_ENTRY * MAX_ENTRY {
            validate::entries(t).map_err(Status::Malformed)?;
        }
        self.rows.any_zero = smallest == 0.0;
        // `rows_t` stays unscaled: a sweep's sums are margins (`Pricing`),
        // which need no scaling pass. Contiguous, normalised copies of single
        // rows are made on first use (`normal`).
        self.rows.normal_ready.fill(false);
        // Bound rows: `z_v >= lo` as is, `z_v <= up` as `-z_v >= -up`.
        self.load_bounds(md, t.lx.as_slice(), 1.0);
        self.load_bounds(md + n, t.ls.as_slice(), 1.0);
        self.load_bounds(md + nv, t.ux.as_slice(), -1.0);
        self.load_bounds(md + nv + n, t.us.as_slice(), -1.0);
        let any = |a: &[f64], b: &[f64]| a.iter().chain(b).any(|v| v.is_finite());
        let joints = any(t.lx.as_slice(), t.ux.as_slice());
        let slacks = any(t.ls.as_slice(), t.us.as_slice());
        self.rows.bounded = match (joints, slacks) {
            (true, true) => 0..nv,
            (true, false) => 0..n,
            (false, true) => n..nv,
            (false, false) => 0..0,
        };

        let lambda = damping_for_trace(trace, nv);
        for i in 0..nv {
            self.objective.chol[i * nv + i] += lambda;
        }
        // H = diag(Cx'Cx, Cs'Cs) + lambda I: joints and slacks factorise apart.
        self.objective.factor = Factor::Pending;
        if !defer && !self.factor_objective() {
            return Err(Status::NumericalFailure);
        }
        Ok(())
    }

    /// Loads the bound rows `at..at + values.len()` as `sign z_v >= sign value`,
    /// with the value where each counts as violated. An infinite one has an
    /// infinite slack and limit, so no scan ever picks it.
    fn load_bounds(&mut self, at: usize, values: &[f64], sign: f64) {
        let (eps, md) = (self.settings.feasibility, self.dense_rows());
        let end = at + values.len();
        let rhs = &mut self.rows.rhs[at..end];
        let limit = &mut self.rows.limit[at - md..end - md];
        for ((b, l), &v) in rhs.iter_mut().zip(limit).zip(values) {
            *b = sign * v;
            *l = v - sign * eps * (1.0 + v.abs());
        }
    }

    /// Factorises `H = R'R` in place and whitens `g = R^{-T} C'd`, once per
    /// solve: at `load`, or deferred to the first need after a held trial.
    /// `false` when the factorisation fails (in this or an earlier call).
    #[inline]
    pub(super) fn factor_objective(&mut self) -> bool {
        match self.objective.factor {
            Factor::Done => true,
            Factor::Failed => false,
            Factor::Pending => self.factorise_objective(),
        }
    }

    /// [`factor_objective`](Self::factor_objective)'s work, apart so that
    /// the test of every later call stays inline.
    #[inline(never)]
    fn factorise_objective(&mut self) -> bool {
        for b in self.blocks() {
            if !cholesky(&mut self.objective.chol, b, &mut self.objective.inv_diag) {
                self.objective.factor = Factor::Failed;
                return false;
            }
        }
        self.active.j_ready = false;
        solve_upper_t(
            &self.objective.chol,
            self.blocks()[0],
            &self.objective.inv_diag,
            &mut self.objective.g,
        );
        self.objective.z0_ready = false;
        self.objective.factor = Factor::Done;
        true
    }

    /// Makes `z0 = R^{-1} g` current and starts the iterate there.
    pub(super) fn start_at_minimum(&mut self) {
        self.ensure_z0();
        self.iterate.z.copy_from_slice(&self.objective.z0);
    }

    /// Forms the unconstrained minimiser `z0 = R^{-1} g` once per solve.
    pub(super) fn ensure_z0(&mut self) {
        debug_assert!(matches!(self.objective.factor, Factor::Done));
        if !self.objective.z0_ready {
            self.objective.z0[..self.objective.g.len()].copy_from_slice(&self.objective.g);
            solve_upper(
                &self.objective.chol,
                self.blocks()[0],
                &self.objective.inv_diag,
                &mut self.objective.z0,
            );
            self.objective.z0_ready = true;
        }
    }

    /// The diagonal blocks of `H`: joints, then slacks.
    pub(super) fn blocks(&self) -> [Block; 2] {
        let (n, ns, nv) = (self.dims.n, self.dims.ns(), self.dims.variables());
        [(0, n), (n, ns)].map(|(at, size)| Block { ld: nv, at, size })
    }

    /// Forms `J = L^{-T}` from the factor, once per solve and only when rows enter
    /// through the factor updates: a warm start that proves optimal at once never
    /// needs it (see `warm.rs`).
    pub(super) fn factor_j(&mut self) {
        debug_assert!(matches!(self.objective.factor, Factor::Done));
        if self.active.j_ready {
            return;
        }
        // Columns of 8 rows are written whole (see `inverse_short`); other
        // forms write only their blocks' triangles onto zeros.
        if self.active.ld != SHORT {
            self.active.j.fill(0.0);
        }
        for b in self.blocks() {
            inverse_upper(
                &self.objective.chol,
                b,
                &self.objective.inv_diag,
                &mut self.active.j,
                self.active.ld,
            );
        }
        self.active.j_ready = true;
    }
}

/// Copies the equality and inequality rows of `t` into `rows`, a column-major
/// matrix of `norms.len()` rows (equalities first, then the inequalities
/// negated into `>=` form), and adds each entry's square to its row's
/// `norms`. Column by column, as `t` stores them. Inlined into both of its
/// builds: the portable one, and the one compiled for AVX2 for 16 rows or
/// more (`simd::copy_rows`, four entries per instruction instead of two:
/// 33k -> 15k instructions of a `large` cycle, and `medium` 53.7k -> 52.4k).
/// Decided once per load: a test per column cost `cisst7` 90 instructions.
#[inline(always)]
pub(super) fn copy_rows(
    t: &Tableau,
    me: usize,
    (rows, ld): (&mut [f64], usize),
    norms: &mut [f64],
) {
    let md = norms.len();
    let (norm_e, norm_i) = norms.split_at_mut(me.min(md));
    let (joints, slacks) = rows.split_at_mut((t.dims().n * ld).min(rows.len()));
    // Block by block, so that a problem without equalities pays nothing per
    // column for them; joints apart from slacks, since chaining their
    // columns cost a test per column (`cisst7`: 100 instructions per cycle).
    copy_block(t.ex.as_slice(), 1.0, joints, (ld, 0), norm_e);
    copy_block(t.es.as_slice(), 1.0, slacks, (ld, 0), norm_e);
    copy_block(t.ax.as_slice(), -1.0, joints, (ld, me), norm_i);
    copy_block(t.as_.as_slice(), -1.0, slacks, (ld, me), norm_i);
}

/// Copies `sign` times the column-major block `src` of `norm.len()` rows to
/// rows `at..` of the columns of `dst`, each of `ld` entries, adding each
/// entry's square to its row's `norm`.
#[inline(always)]
fn copy_block(src: &[f64], sign: f64, dst: &mut [f64], (ld, at): (usize, usize), norm: &mut [f64]) {
    let rows = norm.len();
    if rows == 0 {
        return;
    }
    for (col, from) in dst.chunks_exact_mut(ld).zip(src.chunks_exact(rows)) {
        copy_column(from, sign, &mut col[at..at + rows], norm);
    }
}

/// `dst = sign src`, and each entry's square added to `norm2`: apart, as a
/// function of three slices that cannot overlap, the loop took `medium` from
/// 56.3k to 55.8k instructions per cycle (2.6k of them had been this copy).
fn copy_column(src: &[f64], sign: f64, dst: &mut [f64], norm2: &mut [f64]) {
    let n = dst.len().min(src.len()).min(norm2.len());
    let (dst, src, norm2) = (&mut dst[..n], &src[..n], &mut norm2[..n]);
    for i in 0..n {
        dst[i] = sign * src[i];
        norm2[i] += src[i] * src[i];
    }
}

#[cfg(test)]
mod tests {
    use super::{copy_rows, simd};
    use crate::optimizer::{Reservation, Tableau};

    /// The rows land equalities first, inequalities negated, column by
    /// column (padded columns keep their padding zero), with each row's
    /// squared norm; the AVX2 build of the copy
    /// (where the CPU has it) writes the same bits.
    #[test]
    fn rows_are_copied_into_ge_form_with_their_norms_by_both_builds() {
        let (n, ns, mi, me) = (5, 2, 17, 3);
        let mut t = Tableau::new(n);
        let size = Reservation::new(0, mi, me, ns);
        t.reserve(size);
        t.allocate();
        t.reset_indices();
        let value = |r: usize, c: usize| ((r * 31 + c * 17) % 23) as f64 / 4.0 - 2.5;
        {
            let mut p = t.piece(size).unwrap();
            for c in 0..n {
                (0..mi).for_each(|r| p.ax()[(r, c)] = value(r, c));
                (0..me).for_each(|r| p.ex()[(r, c)] = value(r + mi, c));
            }
            for c in 0..ns {
                (0..mi).for_each(|r| p.as_()[(r, c)] = value(r, c + n));
                (0..me).for_each(|r| p.es()[(r, c)] = value(r + mi, c + n));
            }
        }
        // Columns of `ld` entries, the rows past `md` padding that stays zero.
        let (md, ld) = (me + mi, me + mi + 3);
        let (mut rows, mut norms) = (vec![0.0; ld * (n + ns)], vec![0.0; md]);
        copy_rows(&t, me, (&mut rows, ld), &mut norms);
        for k in 0..md {
            let entry = |c: usize| {
                if k < me {
                    value(k + mi, c)
                } else {
                    -value(k - me, c)
                }
            };
            for c in 0..n + ns {
                assert_eq!(rows[c * ld + k], entry(c), "row {k} column {c}");
                assert!(rows[c * ld + md..(c + 1) * ld].iter().all(|&v| v == 0.0));
            }
            let norm2: f64 = (0..n + ns).map(|c| entry(c) * entry(c)).sum();
            assert!((norms[k] - norm2).abs() < 1e-12, "row {k}");
        }
        let (mut wide_rows, mut wide_norms) = (vec![0.0; ld * (n + ns)], vec![0.0; md]);
        if simd::copy_rows(&t, me, (&mut wide_rows, ld), &mut wide_norms) {
            assert_eq!((wide_rows, wide_norms), (rows, norms));
        }
    }
}
