//! Warm start: enter the previous cycle's working set in one step.
//!
//! With the working set `A` (the equalities plus the previous optimal inequality
//! members) factorised as `J' N_A = [R; 0]`, the minimiser on `n_k'z = b_k, k in A`
//! and its multipliers are
//!
//! ```text
//! z = z0 + J_1 y,   R' y = b_A - N_A' z0,   u = R^{-1} y
//! ```
//!
//! where `z0` is the unconstrained minimiser. If every inequality multiplier is
//! non-negative the pair is dual feasible, which is all the dual active-set method
//! needs to continue from it; otherwise the set is abandoned for a cold start.
//! Entering `|A|` rows this way costs their factor updates only: no step lengths,
//! no violation sweeps between them.

use super::factor::{dot, gemv_cols, gemv_cols_set};
use super::{DEPENDENT, DenseSolver};

impl DenseSolver {
    /// Tries the previous working set; returns how many rows entered (0, with the
    /// state unchanged, if it is not dual feasible for this cycle's data).
    pub(super) fn warm_start(&mut self) -> usize {
        let nv = self.dims.variables();
        let first = self.active.len();
        if self.warm.is_empty() {
            return 0;
        }
        self.j_saved.copy_from_slice(&self.active.j);
        for i in 0..self.warm.len() {
            let k = self.warm[i];
            if self.in_set[k] || self.scale[k] == 0.0 {
                continue;
            }
            self.load_d(k, 1.0);
            let q = self.active.len();
            let null2 = dot(&self.d[q..], &self.d[q..]);
            if null2 <= DEPENDENT * DEPENDENT * dot(&self.d, &self.d) {
                continue;
            }
            gemv_cols_set(&self.active.j, nv, q..nv, &self.d, &mut self.step);
            self.active
                .add(k, 1.0, 0.0, &mut self.d, &mut self.step, null2);
            self.in_set[k] = true;
        }
        let q = self.active.len();
        if q == first {
            return 0;
        }
        self.working_set_minimiser();
        let me = self.me();
        let dual_feasible = (0..q).all(|pos| self.active.members[pos] < me || self.rv[pos] >= 0.0);
        if !dual_feasible {
            for pos in first..q {
                self.in_set[self.active.members[pos]] = false;
            }
            self.active.truncate(first);
            self.active.j.copy_from_slice(&self.j_saved);
            return 0;
        }
        self.active.u.copy_from_slice(&self.rv[..q]);
        self.z.copy_from_slice(&self.step);
        q - first
    }

    /// The minimiser on the working set, straight from `z0`: `step <- z0 + J_1 y`
    /// with `R' y = b_A - N_A' z0`, and `rv <- u = R^{-1} y`. Every row must have
    /// its normal gathered.
    pub(super) fn working_set_minimiser(&mut self) {
        let nv = self.dims.variables();
        let q = self.active.len();
        for pos in 0..q {
            let (k, sign) = (self.active.members[pos], self.active.sign[pos]);
            let mut v = sign * (self.rhs[k] - self.normal_dot_at(k, &self.z0));
            let col = &self.active.r[pos * nv..pos * nv + pos + 1];
            v -= dot(&col[..pos], &self.rv[..pos]);
            self.rv[pos] = v / col[pos];
        }
        self.step.copy_from_slice(&self.z0);
        gemv_cols(&self.active.j, nv, 0..q, &self.rv, &mut self.step);
        self.d[..q].copy_from_slice(&self.rv[..q]);
        self.active.solve_r(&self.d, &mut self.rv);
    }
}
