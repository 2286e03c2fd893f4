//! Loading a tableau into the dense workspace: the damped normal matrix and its
//! factors, the unconstrained minimiser and the rows in normalised `>=` form.

use super::DenseSolver;
use super::factor::{Block, axpy, cholesky, dot, gram_into, inverse_upper};
use crate::optimizer::damping_for_trace;
use crate::optimizer::tableau::Tableau;

impl DenseSolver {
    /// Builds `H`, `J = L^{-T}`, the unconstrained minimum and the normalised rows.
    /// Returns `false` if the Cholesky factorisation fails.
    pub(super) fn load(&mut self, t: &Tableau) -> bool {
        let (n, ns, nv) = (self.dims.n, self.dims.ns(), self.dims.variables());
        self.h.fill(0.0);
        gram_into(&mut self.h, nv, 0, t.cx.as_slice(), t.cx.nrows(), n);
        gram_into(&mut self.h, nv, n, t.cs.as_slice(), t.cs.nrows(), ns);
        let trace: f64 = (0..nv).map(|i| self.h[i * nv + i]).sum();
        let lambda = damping_for_trace(trace, nv);
        for i in 0..nv {
            self.h[i * nv + i] += lambda;
        }
        // H = diag(Cx'Cx, Cs'Cs) + lambda I: joints and slacks factorise apart,
        // and J starts block diagonal too.
        let blocks = [(0, n), (n, ns)].map(|(at, size)| Block { ld: nv, at, size });
        for b in blocks {
            if !cholesky(&mut self.h, b, &mut self.inv_diag) {
                return false;
            }
        }
        self.active.j.fill(0.0);
        for b in blocks {
            inverse_upper(&self.h, b, &self.inv_diag, &mut self.active.j);
        }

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
}
