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
        self.most_violated(self.moved)
    }

    /// The open inequality with the most negative `slack + drift` below `-tol`.
    fn most_violated(&self, drift: f64) -> Option<usize> {
        let (lo, hi) = (self.me(), self.rows());
        let mut best = None;
        let mut worst = 0.0;
        let rows = self.viol[lo..hi].iter().zip(&self.tol[lo..hi]);
        for (i, (&v, &tol)) in rows.enumerate() {
            let bound = v + drift;
            // The cheap test first: most rows are not violated at all.
            if bound < -tol && bound < worst && self.open(lo + i) {
                worst = bound;
                best = Some(lo + i);
            }
        }
        best
    }

    /// Whether row `k` may enter: not in the working set, not deferred, not void.
    fn open(&self, k: usize) -> bool {
        !self.in_set[k] && !self.deferred[k] && self.scale[k] != 0.0
    }

    /// `pick` right after `all_slacks`: every slack is current, so one tight scan.
    pub(super) fn pick_fresh(&self, warm: bool) -> Option<usize> {
        if warm {
            if let Some(&k) = self
                .warm
                .iter()
                .find(|&&k| self.viol[k] < -self.tol[k] && self.open(k))
            {
                return Some(k);
            }
        }
        self.most_violated(0.0)
    }
}
