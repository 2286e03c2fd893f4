//! The warm trial with its bounds held.
//!
//! When the previous working set `A` holds bound rows, its minimiser has
//! those variables `B` at their bounds, `z_v = beta_v`. The free variables
//! `P` then solve the reduced problem
//!
//! ```text
//! min  1/2 z_P' H_PP z_P - (c_P - H_PB beta)' z_P
//! s.t. n_kP' z_P = b_k - n_kB' beta        (k in G, the dense rows of A)
//! ```
//!
//! with `c = C'd`: the trial of `warm.rs` on the Cholesky factor of `H_PP`
//! (`|P|` rows), where the whitened trial solved `R' d = n` for every
//! bound's unit normal and orthogonalised the results against each other.
//! A bound's multiplier then follows from the stationarity of its variable,
//!
//! ```text
//! sigma_k u_k = (H z - c)_v - sum_{g in G} u_g n_gv
//! ```
//!
//! (`sigma_k = +1` for a lower bound, `-1` for an upper one). The trial
//! reads `H` itself, not its factor `R`, so `load` leaves the factorisation
//! for later (`Factor::Pending`): when the trial is accepted and the sweep
//! after it finds no violated row, the usual case along a trajectory, the
//! solve never factorises `H` at all.
//!
//! Along a trajectory whose working set is mostly joint bounds
//! (`cisst7-traj`: 2.8 bounds and 0.4 rows on average), callgrind counted
//! 9.16k -> 7.56k instructions per cycle: a 4 x 4 factor instead of the
//! 7 x 7 one, three whitened columns and their Gram-Schmidt passes.

use super::factor::solve_upper_t_cols;
use super::factor::{Block, SHORT, cholesky, dot, gradient, solve_upper, solve_upper_t};
use super::warm::Warm;
use super::{DEPENDENT, DenseSolver, bound_of};

impl DenseSolver {
    /// The trial on the working set in `warm.trial.rows`, at least one of
    /// them a bound, with those bounds held (module docs), for at most
    /// [`SHORT`] variables: its workspace is a few arrays on the stack.
    /// Needs `H` and `C'd` as `load` left them when it deferred the
    /// factorisation (`Factor::Pending`). Ends as
    /// [`trial`](Self::trial) does: on acceptance `z` is the set's minimiser
    /// and the rows are members with their multipliers, factorised later if
    /// needed.
    pub(super) fn trial_held(&mut self) -> Warm {
        let (nv, md, ld) = (self.dims.variables(), self.dense_rows(), self.warm.trial.ld);
        let t = &mut self.warm.trial;
        let p = t.rows.len();
        if nv > SHORT || ld > SHORT || p > nv {
            return Warm::Undecided;
        }
        let mut beta = [0.0; SHORT];
        let mut held = [false; SHORT];
        // Positions of the dense rows among the trial's rows.
        let mut general = [0; SHORT];
        let mut pg = 0;
        for (pos, &k) in t.rows.iter().enumerate() {
            if k < md {
                general[pg] = pos;
                pg += 1;
                continue;
            }
            let (v, sign) = bound_of(k, md, nv);
            if held[v] {
                // Both bounds of one variable: they depend on each other.
                return Warm::Undecided;
            }
            held[v] = true;
            beta[v] = sign * self.rows.rhs[k];
        }
        let mut free = [0; SHORT];
        let mut f = 0;
        for (v, &is_held) in held[..nv].iter().enumerate() {
            if !is_held {
                free[f] = v;
                f += 1;
            }
        }
        if f < pg {
            return Warm::Undecided;
        }

        // H_PP = R_P' R_P and g_P = R_P^{-T} (c - H beta)_P.
        let (h, c) = (&self.objective.chol[..nv * nv], &self.objective.g);
        let mut chol = [0.0; SHORT * SHORT];
        for b in 0..f {
            let column = &h[free[b] * nv..];
            for a in 0..=b {
                chol[b * f + a] = column[free[a]];
            }
        }
        let rp = Block {
            ld: f,
            at: 0,
            size: f,
        };
        let mut inv_diag = [0.0; SHORT];
        if f > 0 && !cholesky(&mut chol, rp, &mut inv_diag) {
            return Warm::Undecided;
        }
        let mut gradient_at = [0.0; SHORT];
        gradient(h, nv, c, &beta, &mut gradient_at);
        let mut g = [0.0; SHORT];
        for a in 0..f {
            g[a] = -gradient_at[free[a]];
        }
        solve_upper_t(&chol, rp, &inv_diag, &mut g);

        // The dense rows on the free variables, whitened: D = R_P^{-T} N_GP,
        // and their misses b_k - n_kB' beta - d_k' g_P.
        for (i, &pos) in general[..pg].iter().enumerate() {
            let k = t.rows[pos];
            let inv = self.rows.inv_norm[k];
            let entry = |v: usize| self.rows.unscaled_t[v * self.rows.ld + k] * inv;
            let mut miss = self.rows.rhs[k];
            for (v, (&is_held, &b)) in held[..nv].iter().zip(&beta).enumerate() {
                if is_held {
                    miss -= entry(v) * b;
                }
            }
            let col = &mut t.q[i * ld..(i + 1) * ld];
            col.fill(0.0);
            for a in 0..f {
                col[a] = entry(free[a]);
            }
            // The row is normalised: a free part this small is rounding of
            // a row that depends on the held bounds.
            if dot(&col[..f], &col[..f]) <= DEPENDENT * DEPENDENT {
                return Warm::Undecided;
            }
            t.u[i] = miss;
        }
        if pg > 0 {
            solve_upper_t_cols(&chol, rp, &inv_diag, &mut t.q[..pg * ld], ld);
            for i in 0..pg {
                t.u[i] -= dot(&t.q[i * ld..i * ld + f], &g[..f]);
            }
            // w = g_P + Q y, u_G = R_D^{-1} y.
            match t.minimise(pg, &mut g[..ld]) {
                None => return Warm::Undecided,
                Some(false) => return Warm::Rejected,
                Some(true) => {}
            }
        }
        solve_upper(&chol, rp, &inv_diag, &mut g);
        let z = &mut self.iterate.z[..nv];
        z.copy_from_slice(&beta[..nv]);
        for a in 0..f {
            z[free[a]] = g[a];
        }

        // The bounds' multipliers from their variables' stationarity; the
        // rows' from the trial, in the rows' order.
        let mut u = [0.0; SHORT];
        for i in 0..pg {
            u[general[i]] = t.u[i];
        }
        gradient(h, nv, c, z, &mut gradient_at);
        for (pos, &k) in t.rows.iter().enumerate() {
            if k < md {
                continue;
            }
            let (v, sign) = bound_of(k, md, nv);
            let mut e = gradient_at[v];
            for (&g, &ug) in general[..pg].iter().zip(&t.u) {
                let kg = t.rows[g];
                e -= ug * self.rows.unscaled_t[v * self.rows.ld + kg] * self.rows.inv_norm[kg];
            }
            u[pos] = sign * e;
            if u[pos].is_nan() || u[pos] < 0.0 {
                return Warm::Rejected;
            }
        }
        t.u[..p].copy_from_slice(&u[..p]);
        for &k in &t.rows {
            self.active.in_set[k] = true;
        }
        t.pending = true;
        Warm::Entered(p)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{DenseSettings, DenseSolver, Warm};
    use crate::optimizer::backend::Backend;
    use crate::optimizer::status::Solution;
    use crate::optimizer::{Reservation, Tableau};

    /// A 7-joint task (6 rows, so `H` leans on its damping) with three
    /// random rows, one of them softened by a slack in `[0, 0.01]`, and the
    /// joint box `|x_i| <= 0.05`.
    fn problem(seed: u64) -> Tableau {
        let mut state = seed;
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let n = 7;
        let mut t = Tableau::new(n);
        let (task, rows) = (Reservation::new(6, 0, 0, 0), Reservation::new(0, 3, 0, 1));
        t.reserve(task);
        t.reserve(rows);
        t.allocate();
        t.reset_indices();
        let mut p = t.piece(task).unwrap();
        for r in 0..6 {
            (0..n).for_each(|c| p.cx()[(r, c)] = next());
            p.d()[r] = 0.2 * next();
        }
        let mut p = t.piece(rows).unwrap();
        for i in 0..n {
            p.bound_below(i, -0.05);
            p.bound_above(i, 0.05);
        }
        for r in 0..3 {
            (0..n).for_each(|c| p.ax()[(r, c)] = next());
            p.b()[r] = 0.02 * next();
        }
        let s = p.offsets.slack(0);
        p.as_()[(0, s)] = -1.0;
        p.cs()[(0, s)] = 1.0;
        p.ls()[0] = 0.0;
        p.us()[0] = 0.01;
        t
    }

    /// How a trial ended, its iterate and its rows' multipliers.
    type Outcome = (&'static str, Vec<f64>, Vec<(usize, f64)>);

    /// The trial of `rows` on `t`, held (factorisation deferred) or
    /// whitened (factorised first).
    fn trial(s: &mut DenseSolver, t: &Tableau, rows: &[usize], held: bool) -> Outcome {
        s.warm.rows.clear();
        s.warm.rows.extend_from_slice(rows);
        assert!(s.load(t, held).is_ok());
        s.active.in_set.fill(false);
        let outcome = match s.trial() {
            Warm::Entered(_) => "entered",
            Warm::Rejected => "rejected",
            Warm::Undecided => "undecided",
        };
        assert_eq!(
            s.objective.factor == super::super::factor::Factor::Pending,
            held
        );
        let nv = s.dims.variables();
        (
            outcome,
            s.iterate.z[..nv].to_vec(),
            s.warm.trial.members().collect(),
        )
    }

    /// Holding the bounds and whitening their normals reach the same
    /// minimiser and multipliers on the optimal working set of a cold
    /// solve (bounds, rows and slack bounds mixed), and that minimiser is
    /// the cold answer; on another problem's set both accept or both reject.
    #[test]
    fn the_held_trial_agrees_with_the_whitened_one_and_the_cold_answer() {
        let (mut mixed, mut rejected) = (0, 0);
        for seed in 0..300 {
            let t = problem(seed);
            let mut s = DenseSolver::new(DenseSettings::default());
            let mut cold = Solution::new(7, 1, 3, 0);
            s.solve(&t, &mut cold);
            if !cold.status.is_optimal() {
                continue;
            }
            let md = s.dense_rows();
            let rows = s.warm.rows.clone();
            if !rows.iter().any(|&k| k >= md) {
                continue;
            }
            mixed += usize::from(rows.iter().any(|&k| k < md));
            let held = trial(&mut s, &t, &rows, true);
            let whitened = trial(&mut s, &t, &rows, false);
            assert_eq!((held.0, whitened.0), ("entered", "entered"), "seed {seed}");
            for (v, (a, b)) in held.1.iter().zip(&whitened.1).enumerate() {
                assert!((a - b).abs() < 1e-12, "seed {seed} z[{v}]: {a} vs {b}");
            }
            let answer: Vec<f64> = cold.x.iter().chain(cold.s.iter()).copied().collect();
            for (v, (a, b)) in held.1.iter().zip(&answer).enumerate() {
                assert!((a - b).abs() < 1e-9, "seed {seed} z[{v}]: {a} vs cold {b}");
            }
            assert_eq!(held.2.len(), whitened.2.len());
            for ((k, a), (l, b)) in held.2.iter().zip(&whitened.2) {
                assert_eq!(k, l);
                assert!(
                    (a - b).abs() < 1e-10 * (1.0 + b.abs()),
                    "seed {seed} row {k}"
                );
            }

            let other = problem(seed + 1000);
            let held = trial(&mut s, &other, &rows, true);
            let whitened = trial(&mut s, &other, &rows, false);
            assert_eq!(held.0, whitened.0, "seed {seed} on another problem");
            rejected += usize::from(held.0 == "rejected");
        }
        assert!(
            mixed >= 20 && rejected >= 20,
            "{mixed} mixed, {rejected} rejected"
        );
    }

    /// Both bounds of one variable depend on each other: the held trial
    /// cannot decide, as the whitened one cannot.
    #[test]
    fn both_bounds_of_one_variable_leave_the_trial_undecided() {
        let t = problem(7);
        let mut s = DenseSolver::new(DenseSettings::default());
        s.resize(t.dims());
        let (md, nv) = (s.dense_rows(), s.dims.variables());
        let rows = [md + 2, md + nv + 2];
        assert_eq!(trial(&mut s, &t, &rows, true).0, "undecided");
        assert_eq!(trial(&mut s, &t, &rows, false).0, "undecided");
    }
}
