//! Bringing one row into the working set: the Goldfarb-Idnani primal and dual
//! steps, with drops of rows whose multiplier reaches zero, and the certificate
//! when no step exists.

use super::factor::{axpy_if, dot_if, gemv_cols_set};
use super::{DEGENERATE, DEPENDENT, DenseSolver, Entry};
use crate::optimizer::status::Solution;

impl DenseSolver {
    /// Brings constraint `k` into the working set (Goldfarb-Idnani steps 2a-2c).
    pub(super) fn enter(
        &mut self,
        k: usize,
        equality: bool,
        iterations: &mut usize,
        cap: usize,
    ) -> Entry {
        self.ensure_factors();
        let (nv, ld) = (self.dims.variables(), self.active.ld);
        let mut slack = self.normal_dot(k) - self.rows.rhs[k];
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
                // |d|^2 = |d_1|^2 + |d_2|^2: each entry squared once.
                let (d1, d2) = self.iterate.jn.split_at(q);
                null2 = dot_if(self.active.wide, d2, d2);
                full2 = dot_if(self.active.wide, d1, d1) + null2;
                gemv_cols_set(
                    &self.active.j,
                    ld,
                    q..nv,
                    &self.iterate.jn,
                    &mut self.iterate.step,
                );
                fresh = false;
            }
            self.active
                .solve_r(&self.iterate.jn, &mut self.iterate.r_inv_jn);
            // Partial (dual) step: the first inequality member whose multiplier hits 0.
            let mut t1 = f64::INFINITY;
            let mut leave = None;
            // Equalities enter first and never leave: they are the members
            // before the first inequality, and take no part in the test.
            let me = self.me();
            let first = self.active.members[..q].partition_point(|&m| m < me);
            let u = &self.active.u[first..q];
            for (pos, (&u, &r)) in (first..).zip(u.iter().zip(&self.iterate.r_inv_jn[first..q])) {
                // A select, not a branch: the sign of r is a coin flip per member,
                // and the mispredicted branch cost 5% of a `large` solve.
                // A multiplier rounded below 0 leaves at once (a step of 0),
                // never by a step backwards.
                let ratio = std::hint::select_unpredictable(r > 0.0, u.max(0.0) / r, f64::INFINITY);
                if ratio < t1 {
                    t1 = ratio;
                    leave = Some(pos);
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
                    .map(|pos| {
                        (self.iterate.r_inv_jn[pos] * self.rows.rhs[self.active.members[pos]]).abs()
                    })
                    .sum::<f64>()
                    + self.rows.rhs[k].abs();
                if slack.abs() <= self.tolerance(k).max(DEGENERATE * (1.0 + terms)) {
                    self.pricing.deferred[k] = true;
                    self.pricing.any_deferred = true;
                    return Entry::Redundant;
                }
                return Entry::Infeasible;
            }
            let r = &self.iterate.r_inv_jn[..q];
            for (u, r) in self.active.u[..q].iter_mut().zip(r) {
                *u -= t * r;
            }
            up += t;
            if !dependent {
                axpy_if(self.active.wide, t, &self.iterate.step, &mut self.iterate.z);
                self.pricing.stale = true;
                slack += t * null2;
            }
            if t2 <= t1 {
                self.active.add(
                    k,
                    sign,
                    up,
                    &mut self.iterate.jn,
                    &mut self.iterate.step,
                    null2,
                );
                self.active.in_set[k] = true;
                return Entry::Added;
            }
            let Some(pos) = leave else {
                return Entry::Infeasible;
            };
            self.active.in_set[self.active.members[pos]] = false;
            self.active.drop_at(pos, &mut self.iterate.jn);
            // With fewer members the iterate may move; deferred rows count again.
            self.clear_deferred();
            // Column q - 1 of J joins the null space.
            let c = q - 1;
            let dc = self.iterate.jn[c];
            null2 += dc * dc;
            axpy_if(
                self.active.wide,
                dc,
                &self.active.j[c * ld..(c + 1) * ld],
                &mut self.iterate.step,
            );
        }
    }

    /// Records the conflicting rows: `k` and every member with a non-zero weight in
    /// the certificate `n_k = N_A r`.
    pub(super) fn record_conflict(&self, k: usize, out: &mut Solution) {
        out.conflict.clear();
        out.conflict.push(self.row_of(k));
        let q = self.active.len();
        let big = self.iterate.r_inv_jn[..q]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        for pos in 0..q {
            if self.iterate.r_inv_jn[pos].abs() > 1e-9 * big.max(1e-300) {
                out.conflict.push(self.row_of(self.active.members[pos]));
            }
        }
    }
}
