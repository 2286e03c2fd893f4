//! The `clarabel` backend: the same damped problem through the Clarabel
//! interior-point solver, the reference the dense backend is checked against and
//! a fallback.
//!
//! With `z = (x, s)` it passes Clarabel
//!
//! ```text
//! min 1/2 z'Pz + q'z,   P = 2 (C'C + lambda I),  q = -2 C'd
//! s.t. [Ex Es] z + r = f,                 r in {0}
//!      [Ax As; -I_s; I_s] z + r = [b; -Ls; Us],   r >= 0   (finite limits only)
//! ```
//!
//! One solver object persists, with presolve off and dense sparsity patterns, and
//! its data is overwritten with `update_P/q/A/b` while the structure (sizes and
//! which slack limits are finite) is unchanged.

use super::backend::Backend;
use super::damping;
use super::status::{Infeasibility, Row, Solution, Status};
use super::tableau::{Dims, Tableau};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
    ZeroConeT,
};

/// The persistent Clarabel backend.
#[derive(Default)]
pub struct ClarabelSolver {
    dims: Dims,
    /// Finite-ness of `Ls` then `Us` the solver was built for.
    bounds: Vec<bool>,
    solver: Option<DefaultSolver<f64>>,
    /// The solver holds the relaxed retry; the next solve builds a tight one.
    relaxed: bool,
    p_pattern: Option<CscMatrix<f64>>,
    a_pattern: Option<CscMatrix<f64>>,
    /// Value buffers in the patterns' order, reused every solve.
    p_values: Vec<f64>,
    a_values: Vec<f64>,
    q: Vec<f64>,
    b: Vec<f64>,
    /// For each bound row of `A`: the slack it limits and whether it is an upper limit.
    bound_rows: Vec<(usize, bool)>,
}

impl std::fmt::Debug for ClarabelSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClarabelSolver")
            .field("dims", &self.dims)
            .field("built", &self.solver.is_some())
            .finish()
    }
}

/// Settings tried in turn until one converges: tight tolerances for the
/// reference answer; then, for degenerate problems whose residuals stall, a
/// relative gap of 1e-7 and residuals of 1e-8; then Clarabel's defaults with equilibration, which some
/// rank-deficient problems need. After a retry the next cycle starts tight again.
fn settings(attempt: usize) -> DefaultSettings<f64> {
    let base = DefaultSettings {
        verbose: false,
        presolve_enable: false,
        input_sparse_dropzeros: false,
        ..DefaultSettings::default()
    };
    match attempt {
        0 | 1 => DefaultSettings {
            // Objectives of 1e-4 are common (a few mm squared), so the absolute gap
            // must be far below Clarabel's default of 1e-8.
            tol_gap_abs: if attempt == 0 { 1e-12 } else { 1e-8 },
            tol_gap_rel: if attempt == 0 { 1e-10 } else { 1e-7 },
            tol_feas: if attempt == 0 { 1e-10 } else { 1e-8 },
            max_iter: 500,
            // Equilibration computed for one cycle is reused for every update, and
            // on some rank-deficient problems it stalled the method.
            equilibrate_enable: false,
            ..base
        },
        _ => base,
    }
}

/// Every variable's lower bound (joints, then slacks), then every upper bound.
fn bounds(t: &Tableau) -> impl Iterator<Item = f64> + '_ {
    let lower = t.lx.iter().chain(t.ls.iter());
    let upper = t.ux.iter().chain(t.us.iter());
    lower.chain(upper).copied()
}

/// How many settings [`settings`] offers.
const ATTEMPTS: usize = 3;

impl ClarabelSolver {
    fn same_structure(&self, t: &Tableau) -> bool {
        self.solver.is_some()
            && !self.relaxed
            && self.dims == t.dims()
            && bounds(t)
                .zip(&self.bounds)
                .all(|(v, &finite)| v.is_finite() == finite)
    }

    /// Builds the dense patterns for the tableau's structure.
    fn build_patterns(&mut self, t: &Tableau) {
        let dims = t.dims();
        let nv = dims.variables();
        let md = dims.rows.equality + dims.rows.inequality;
        self.dims = dims;
        self.relaxed = false;
        self.bounds = bounds(t).map(|v| v.is_finite()).collect();
        self.bound_rows.clear();
        for (v, &finite) in self.bounds.iter().enumerate() {
            if finite {
                self.bound_rows.push((v % nv, v >= nv));
            }
        }
        // P: full upper triangle.
        let mut colptr = vec![0];
        let mut rowval = Vec::new();
        for c in 0..nv {
            rowval.extend(0..=c);
            colptr.push(rowval.len());
        }
        let nnz = rowval.len();
        self.p_pattern = Some(CscMatrix::new(nv, nv, colptr, rowval, vec![0.0; nnz]));
        // A: all dense rows in every column, bound rows in their variable's column.
        let mut colptr = vec![0];
        let mut rowval = Vec::new();
        for c in 0..nv {
            rowval.extend(0..md);
            for (r, &(v, _)) in self.bound_rows.iter().enumerate() {
                if c == v {
                    rowval.push(md + r);
                }
            }
            colptr.push(rowval.len());
        }
        let nnz = rowval.len();
        let rows = md + self.bound_rows.len();
        self.a_pattern = Some(CscMatrix::new(rows, nv, colptr, rowval, vec![0.0; nnz]));
        self.p_values = vec![0.0; self.p_pattern.as_ref().map_or(0, |p| p.nzval.len())];
        self.a_values = vec![0.0; nnz];
        self.q = vec![0.0; nv];
        self.b = vec![0.0; rows];
    }

    /// Writes the tableau's values in pattern order.
    fn fill_values(&mut self, t: &Tableau) {
        let (n, nv) = (self.dims.n, self.dims.variables());
        let lambda = damping(t);
        let mut k = 0;
        for c in 0..nv {
            for r in 0..=c {
                let h = if c < n {
                    t.cx.column(r).dot(&t.cx.column(c))
                } else if r >= n {
                    t.cs.column(r - n).dot(&t.cs.column(c - n))
                } else {
                    0.0
                };
                self.p_values[k] = 2.0 * (h + if r == c { lambda } else { 0.0 });
                k += 1;
            }
        }
        for c in 0..n {
            self.q[c] = -2.0 * t.cx.column(c).dot(&t.d);
        }
        self.q[n..].fill(0.0);
        let (me, mi) = (t.ex.nrows(), t.ax.nrows());
        let mut k = 0;
        for c in 0..nv {
            for r in 0..me {
                self.a_values[k] = if c < n {
                    t.ex[(r, c)]
                } else {
                    t.es[(r, c - n)]
                };
                k += 1;
            }
            for r in 0..mi {
                self.a_values[k] = if c < n {
                    t.ax[(r, c)]
                } else {
                    t.as_[(r, c - n)]
                };
                k += 1;
            }
            for &(v, upper) in &self.bound_rows {
                if c == v {
                    self.a_values[k] = if upper { 1.0 } else { -1.0 };
                    k += 1;
                }
            }
        }
        self.b[..me].copy_from_slice(t.f.as_slice());
        self.b[me..me + mi].copy_from_slice(t.b.as_slice());
        for (r, &(v, upper)) in self.bound_rows.iter().enumerate() {
            self.b[me + mi + r] = match (v < n, upper) {
                (true, false) => -t.lx[v],
                (true, true) => t.ux[v],
                (false, false) => -t.ls[v - n],
                (false, true) => t.us[v - n],
            };
        }
    }

    /// Creates a fresh solver for the current values.
    fn rebuild(&mut self, attempt: usize) -> bool {
        let (Some(p), Some(a)) = (self.p_pattern.as_mut(), self.a_pattern.as_mut()) else {
            return false;
        };
        p.nzval.copy_from_slice(&self.p_values);
        a.nzval.copy_from_slice(&self.a_values);
        let me = self.dims.rows.equality;
        let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
        if me > 0 {
            cones.push(ZeroConeT(me));
        }
        if self.b.len() > me {
            cones.push(NonnegativeConeT(self.b.len() - me));
        }
        self.solver = DefaultSolver::new(p, &self.q, a, &self.b, &cones, settings(attempt)).ok();
        self.solver.is_some()
    }

    fn row_of(&self, r: usize) -> Row {
        let (me, mi) = (self.dims.rows.equality, self.dims.rows.inequality);
        if r < me {
            Row::Equality(r)
        } else if r < me + mi {
            Row::Inequality(r - me)
        } else {
            let n = self.dims.n;
            match self.bound_rows[r - me - mi] {
                (v, false) if v < n => Row::Lower(v),
                (v, true) if v < n => Row::Upper(v),
                (v, true) => Row::SlackUpper(v - n),
                (v, false) => Row::SlackLower(v - n),
            }
        }
    }
}

impl Backend for ClarabelSolver {
    fn name(&self) -> &'static str {
        "clarabel"
    }

    fn spawn(&self) -> Box<dyn Backend> {
        Box::new(ClarabelSolver::default())
    }

    fn resize(&mut self, dims: Dims) {
        if dims != self.dims {
            self.solver = None;
        }
    }

    fn solve(&mut self, t: &Tableau, out: &mut Solution) {
        let updated = if self.same_structure(t) {
            self.fill_values(t);
            let p = &self.p_values;
            let a = &self.a_values;
            self.solver.as_mut().is_some_and(|s| {
                s.update_P(p).is_ok()
                    && s.update_q(&self.q).is_ok()
                    && s.update_A(a).is_ok()
                    && s.update_b(&self.b).is_ok()
            })
        } else {
            false
        };
        if !updated {
            self.build_patterns(t);
            self.fill_values(t);
            if !self.rebuild(0) {
                out.hold_still(Status::NumericalFailure);
                return;
            }
        }
        let Some(solver) = self.solver.as_mut() else {
            out.hold_still(Status::NumericalFailure);
            return;
        };
        solver.solve();
        for attempt in 1..ATTEMPTS {
            let settled = self.solver.as_ref().is_some_and(|s| {
                matches!(
                    s.solution.status,
                    SolverStatus::Solved
                        | SolverStatus::AlmostSolved
                        | SolverStatus::PrimalInfeasible
                        | SolverStatus::AlmostPrimalInfeasible
                )
            });
            if settled {
                break;
            }
            self.relaxed = true;
            if self.rebuild(attempt)
                && let Some(s) = self.solver.as_mut()
            {
                s.solve();
            }
        }
        let Some(solver) = self.solver.as_ref() else {
            out.hold_still(Status::NumericalFailure);
            return;
        };
        let sol = &solver.solution;
        out.iterations = sol.iterations as usize;
        let (n, me, mi) = (
            self.dims.n,
            self.dims.rows.equality,
            self.dims.rows.inequality,
        );
        match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                out.status = Status::Optimal;
                out.x.as_mut_slice().copy_from_slice(&sol.x[..n]);
                out.s.as_mut_slice().copy_from_slice(&sol.x[n..]);
                let m = &mut out.multipliers;
                m.equality.as_mut_slice().copy_from_slice(&sol.z[..me]);
                m.inequality
                    .as_mut_slice()
                    .copy_from_slice(&sol.z[me..me + mi]);
                m.slack_lower.fill(0.0);
                m.slack_upper.fill(0.0);
                m.lower.fill(0.0);
                m.upper.fill(0.0);
                for r in 0..self.bound_rows.len() {
                    let v = sol.z[me + mi + r];
                    match self.row_of(me + mi + r) {
                        Row::Lower(i) => m.lower[i] = v,
                        Row::Upper(i) => m.upper[i] = v,
                        Row::SlackLower(j) => m.slack_lower[j] = v,
                        Row::SlackUpper(j) => m.slack_upper[j] = v,
                        Row::Equality(_) | Row::Inequality(_) => {}
                    }
                }
            }
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                // The certificate y (A'y = 0, b'y < 0) weighs exactly the rows in conflict.
                let big = sol.z.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let iterations = out.iterations;
                out.conflict.clear();
                for (r, &y) in sol.z.iter().enumerate() {
                    if y.abs() > 1e-6 * big {
                        out.conflict.push(self.row_of(r));
                    }
                }
                let kind = Infeasibility::of_rows(&out.conflict);
                out.hold_still(Status::Infeasible(kind));
                out.iterations = iterations;
            }
            SolverStatus::MaxIterations | SolverStatus::MaxTime => {
                out.hold_still(Status::IterationLimit)
            }
            _ => out.hold_still(Status::NumericalFailure),
        }
    }
}
