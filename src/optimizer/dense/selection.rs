//! Choosing the next row to enter: rows that are certainly violated without any
//! refresh (their slack when last computed plus the distance travelled since is
//! still negative), else the slacks of all rows in one sweep.

use super::DenseSolver;
use super::factor::gemv_cols;

impl DenseSolver {
    /// Slacks `n_k'z - b_k` of every row at the current iterate, in one sweep.
    pub(super) fn all_slacks(&mut self) {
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

    /// The constraint to add next: a warm-start member if one is violated, else the
    /// most violated inequality.
    pub(super) fn pick(&mut self, warm: bool) -> Option<usize> {
        if let Some(k) = self.pick_certain() {
            return Some(k);
        }
        // A full sweep is one blocked product over all rows, which measured
        // faster than refreshing rows one at a time even when most could be
        // screened out (large: 155 against 215 µs). `moved` is 0 exactly when
        // the iterate has not moved since the last sweep.
        if self.moved != 0.0 {
            self.all_slacks();
        }
        self.pick_fresh(warm)
    }

    /// A row that is violated for certain without computing anything: its slack
    /// when last computed plus the distance travelled since is still below
    /// `-tol`. The one with the most negative such bound is taken; `None` when no
    /// row is certainly violated and the slacks must be refreshed.
    pub(super) fn pick_certain(&self) -> Option<usize> {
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
    pub(super) fn pick_fresh(&self, warm: bool) -> Option<usize> {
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
}
