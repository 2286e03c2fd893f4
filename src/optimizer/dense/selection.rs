//! Choosing the next row to enter. A sweep computes the slacks of all rows
//! (`rows x N` multiply-adds) and the most violated one enters. Until the next
//! sweep the solver takes:
//!
//! - on large problems, *partial pricing*: the `CANDIDATES` rows that were most
//!   violated at the sweep, refreshed exactly (`N` each); the most violated of
//!   them enters. The sweep's one scan both ranks the candidates and finds the
//!   most violated row, which heads them;
//! - on the others, a fresh sweep. A test for rows violated for certain
//!   without a sweep (`slack + distance travelled < -tol`, since `|n_k| = 1`)
//!   was tried: it never found a row on `cisst7` (1000 instances) or `large`,
//!   and found too few on `medium` to pay for itself; without it (and its
//!   distance, a dot product per step) `medium` took 8% fewer instructions
//!   per cycle and `cisst7` 5%.
//!
//! Any violated row is a valid choice for the dual method; only the iteration
//! count depends on the choice. The optimum is declared only after a sweep finds
//! no violated row. On `large` partial pricing cut the median from 148 to 128 µs
//! (and the iterations from 73 to 67); on problems of fewer than `PRICING_MIN`
//! multiply-adds per sweep it measured slower, so it is off there.

use super::DenseSolver;
use super::RowIndex;
use super::factor::gemv_cols;

/// What the choice of the next row knows. `margin` is valid at the last sweep
/// unless `stale`; the candidates are that sweep's. Reset at the start of
/// every solve.
#[derive(Debug, Clone, Default)]
pub(super) struct Pricing {
    /// The margin `m_k = |n_k| (s_k + tol_k)` of every dense row at the last
    /// sweep, with `s_k = n_k'z - b_k` its slack in normalised form: negative
    /// exactly when the row is violated (`s_k < -tol_k`). A sweep gets it
    /// as one sum of the unscaled row, started at `|n_k| tol_k - b'_k`
    /// (`Rows::margin_start`), instead of scaling every sum after it; the
    /// slack is scaled out only for the few violated rows that are ranked.
    /// Bounds' slacks are read off `z` (`DenseSolver::slack`).
    pub(super) margin: Vec<f64>,
    /// Whether `z` has moved since the last sweep.
    pub(super) stale: bool,
    /// The most violated open rows at the last sweep, most violated first.
    pub(super) candidates: Vec<RowIndex>,
    /// Their slacks then.
    pub(super) candidate_slack: Vec<f64>,
    /// Rows met to rounding at a degenerate vertex, skipped until the next drop.
    pub(super) deferred: Vec<bool>,
    /// Whether some row is deferred (so that clearing is needed).
    pub(super) any_deferred: bool,
}

/// How many of a sweep's most violated rows are kept as candidates.
pub(super) const CANDIDATES: usize = 8;

/// Sweeps of fewer multiply-adds than this (rows x variables) are cheaper than
/// keeping candidates.
const PRICING_MIN: usize = 1024;

impl DenseSolver {
    /// The margins of every dense row at the current iterate, in one sweep
    /// (see [`Pricing::margin`]). A bound's slack is one subtraction, so it is
    /// never stored: it is read off `z` where it is needed
    /// ([`slack`](Self::slack)).
    pub(super) fn all_margins(&mut self) {
        let (nv, ld) = (self.dims.variables(), self.rows.ld);
        let m = &mut self.pricing.margin[..ld];
        m.copy_from_slice(&self.rows.margin_start[..ld]);
        gemv_cols(&self.rows.unscaled_t, ld, 0..nv, &self.iterate.z, m);
        self.pricing.stale = false;
        self.pricing.candidates.clear();
    }

    /// Dense row `k`'s slack `s_k` from its margin `m` (see [`Pricing::margin`]).
    fn slack_of_margin(&self, k: usize, m: f64) -> f64 {
        m * self.rows.inv_norm[k] - self.rows.tol[k]
    }

    /// Row `k`'s slack: a dense row's at the last sweep, a bound's at the
    /// current iterate (the same point right after a sweep).
    fn slack(&self, k: usize) -> f64 {
        if k < self.dense_rows() {
            self.slack_of_margin(k, self.pricing.margin[k])
        } else {
            let (var, s) = self.bound_of(k);
            s * self.iterate.z[var] - self.rows.rhs[k]
        }
    }

    /// Calls `visit(k, slack)` for every violated bound, lower and upper bound
    /// of each variable in turn. An infinite bound has an infinite slack and
    /// is never visited, so no list of the finite ones is needed, only the
    /// blocks that have none are skipped (`Rows::bounded`).
    fn violated_bounds(&self, mut visit: impl FnMut(usize, f64)) {
        let (md, nv) = (self.dense_rows(), self.dims.variables());
        let (first, end) = (self.rows.bounded.start, self.rows.bounded.end);
        let z = &self.iterate.z[first..end];
        let below = &self.rows.limit[first..end];
        let above = &self.rows.limit[nv + first..nv + end];
        for (i, ((&zv, &lo), &up)) in z.iter().zip(below).zip(above).enumerate() {
            let v = first + i;
            if zv < lo {
                visit(md + v, self.slack(md + v));
            }
            if zv > up {
                visit(md + nv + v, self.slack(md + nv + v));
            }
        }
    }

    /// The constraint to add next: a candidate or a certainly violated row while
    /// the slacks are stale, else, after a sweep, a violated warm-start member or
    /// the most violated row. `None` means that no row is violated.
    pub(super) fn pick(&mut self, warm: bool) -> Option<usize> {
        let pricing = self.dense_rows() * self.dims.variables() >= PRICING_MIN;
        if self.pricing.stale {
            if pricing && let Some(k) = self.pick_candidate() {
                return Some(k);
            }
            self.all_margins();
        }
        if !pricing {
            return self.pick_fresh(warm);
        }
        // The candidates come out of the same scan as the most violated row,
        // which heads them.
        self.collect_candidates();
        self.warm_offer(warm)
            .or(self.pricing.candidates.first().copied())
    }

    /// The most violated of the rows that were most violated at the last sweep,
    /// each refreshed exactly with one dot product.
    fn pick_candidate(&mut self) -> Option<usize> {
        let mut best = None;
        let mut worst = 0.0;
        for i in 0..self.pricing.candidates.len() {
            let k = self.pricing.candidates[i];
            if !self.open(k) {
                continue;
            }
            let v = self.normal_dot(k) - self.rows.rhs[k];
            if k < self.dense_rows() {
                self.pricing.margin[k] = (v + self.rows.tol[k]) * self.rows.norm[k];
            }
            if v < -self.tolerance(k) && v < worst {
                worst = v;
                best = Some(k);
            }
        }
        best
    }

    /// Keeps the `CANDIDATES` most violated open rows of a fresh sweep.
    fn collect_candidates(&mut self) {
        let (lo, md) = (self.me(), self.dense_rows());
        self.pricing.candidates.clear();
        self.pricing.candidate_slack.clear();
        let keep = |pricing: &mut Pricing, k: usize, v: f64| {
            let full = pricing.candidates.len() == CANDIDATES;
            if full && v >= pricing.candidate_slack[CANDIDATES - 1] {
                return;
            }
            let at = pricing.candidate_slack.partition_point(|&w| w <= v);
            if full {
                pricing.candidates.pop();
                pricing.candidate_slack.pop();
            }
            pricing.candidates.insert(at, k);
            pricing.candidate_slack.insert(at, v);
        };
        // Taken out while the scan reads the rows through `self` and fills
        // the candidates; `take` leaves empty vectors, so nothing allocates.
        let mut pricing = std::mem::take(&mut self.pricing);
        for k in lo..md {
            let m = pricing.margin[k];
            if m < 0.0 && self.open_in(&pricing, k) {
                keep(&mut pricing, k, self.slack_of_margin(k, m));
            }
        }
        self.violated_bounds(|k, v| {
            if self.open_in(&pricing, k) {
                keep(&mut pricing, k, v);
            }
        });
        self.pricing = pricing;
    }

    /// The open inequality with the most negative slack below `-tol`.
    fn most_violated(&self) -> Option<usize> {
        let (lo, md) = (self.me(), self.dense_rows());
        let mut best = None;
        let mut worst = 0.0;
        for (i, &m) in self.pricing.margin[lo..md].iter().enumerate() {
            // The cheap test first: most rows are not violated at all.
            if m < 0.0 {
                let v = self.slack_of_margin(lo + i, m);
                if v < worst && self.open(lo + i) {
                    worst = v;
                    best = Some(lo + i);
                }
            }
        }
        self.violated_bounds(|k, v| {
            if v < worst && self.open(k) {
                worst = v;
                best = Some(k);
            }
        });
        best
    }

    /// Whether row `k` may enter: not in the working set, not deferred, not void.
    fn open(&self, k: usize) -> bool {
        self.open_in(&self.pricing, k)
    }

    /// [`open`](Self::open) with the deferred rows of `pricing`.
    fn open_in(&self, pricing: &Pricing, k: usize) -> bool {
        !self.active.in_set[k] && !pricing.deferred[k] && !self.void(k)
    }

    /// `pick` right after `all_margins`: every slack is current, so one tight scan.
    pub(super) fn pick_fresh(&self, warm: bool) -> Option<usize> {
        self.warm_offer(warm).or_else(|| self.most_violated())
    }

    /// The first violated open row of the previous working set, when it is offered.
    fn warm_offer(&self, warm: bool) -> Option<usize> {
        if !warm {
            return None;
        }
        self.warm
            .rows
            .iter()
            .copied()
            .find(|&k| self.slack(k) < -self.tolerance(k) && self.open(k))
    }
}
