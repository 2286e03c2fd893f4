//! Shared test helpers: building tableaux, random feasible problems, and an
//! independent KKT check that uses only the tableau, the answer and its multipliers.
#![allow(dead_code)]

pub mod chain;
// The benchmark's generator, so that a seed draws the same numbers in both.
#[path = "../../../cli/src/bench/rng.rs"]
pub mod rng;

use nalgebra::{DMatrix, DVector};
use rng::Rng;
use vfc::optimizer::{BackendKind, ControlOptimizer, Reservation, Solution, Tableau};

/// A tableau with the given blocks (rows as slices; empty slices for no rows).
#[derive(Default)]
pub struct Blocks<'a> {
    pub n: usize,
    pub ns: usize,
    pub cx: &'a [&'a [f64]],
    pub d: &'a [f64],
    pub cs: &'a [&'a [f64]],
    pub ax: &'a [&'a [f64]],
    pub as_: &'a [&'a [f64]],
    pub b: &'a [f64],
    pub ex: &'a [&'a [f64]],
    pub es: &'a [&'a [f64]],
    pub f: &'a [f64],
    pub ls: &'a [f64],
    pub us: &'a [f64],
}

fn put(dst: &mut nalgebra::DMatrixViewMut<f64>, rows: &[&[f64]]) {
    for (i, r) in rows.iter().enumerate() {
        for (j, v) in r.iter().enumerate() {
            dst[(i, j)] = *v;
        }
    }
}

pub fn tableau(b: Blocks) -> Tableau {
    let size = Reservation {
        objective: b.d.len(),
        inequality: b.b.len(),
        equality: b.f.len(),
        slacks: b.ns,
        slack_cost: b.cs.len(),
    };
    let mut t = Tableau::new(b.n);
    t.reserve(size);
    t.allocate();
    t.reset_indices();
    let mut p = t.piece(size).unwrap();
    put(&mut p.cx(), b.cx);
    put(&mut p.cs(), b.cs);
    put(&mut p.ax(), b.ax);
    put(&mut p.as_(), b.as_);
    put(&mut p.ex(), b.ex);
    put(&mut p.es(), b.es);
    p.d().copy_from_slice(b.d);
    p.b().copy_from_slice(b.b);
    p.f().copy_from_slice(b.f);
    if !b.ls.is_empty() {
        p.ls().copy_from_slice(b.ls);
    }
    if !b.us.is_empty() {
        p.us().copy_from_slice(b.us);
    }
    t
}

/// Solves `t` with `kind`, returning a copy of the solution.
pub fn solve(t: &Tableau, kind: BackendKind) -> Solution {
    let mut opt = ControlOptimizer::new(t.n(), kind);
    opt.load(t).unwrap();
    opt.solve().clone()
}

/// The seed's known-answer problem in `<=` form.
pub fn anchor() -> Tableau {
    tableau(Blocks {
        n: 2,
        ns: 1,
        cx: &[&[1.0, 0.0], &[0.0, 1.0]],
        d: &[1.0, 2.0],
        cs: &[&[2.0]],
        ax: &[&[1.0, 1.0], &[0.0, -1.0]],
        as_: &[&[-1.0], &[0.0]],
        b: &[0.5, 0.0],
        ex: &[&[0.0, 1.0]],
        es: &[&[0.0]],
        f: &[2.0],
        ls: &[f64::NEG_INFINITY],
        us: &[1.0],
    })
}

/// Sizes of a random problem.
#[derive(Debug, Clone, Copy)]
pub struct Shape {
    pub n: usize,
    pub ns: usize,
    pub objective: usize,
    pub inequality: usize,
    pub equality: usize,
}

/// A random problem of `shape` that is feasible by construction: a point `z0`
/// satisfies every inequality with margin and every equality; the objective
/// target lies away from `z0` so that rows bind. Some slack limits are infinite.
pub fn random_feasible(shape: Shape, seed: u64) -> Tableau {
    random_feasible_with(shape, seed, 0.0)
}

/// As [`random_feasible`], with a fraction `tight` of the inequalities passing
/// exactly through `z0`: degenerate vertices where more rows meet than there are
/// variables.
pub fn random_feasible_with(shape: Shape, seed: u64, tight: f64) -> Tableau {
    generate(shape, seed, tight, false, false)
}

/// As [`random_feasible_with`], with each slack's row entries scaled by
/// `10^-u`, `u` uniform in `0..5`, and a fraction `tight` of the slack
/// limits through `s0` as well: slacks that move their rows only a little,
/// so that at a vertex they depend on the working set with weights up to
/// 1e5 (ill-conditioned degenerate vertices).
pub fn random_badly_scaled(shape: Shape, seed: u64, tight: f64) -> Tableau {
    generate(shape, seed, tight, false, true)
}

/// As [`random_feasible_with`], plus joint bounds `Lx <= x <= Ux` on about
/// half the joints' sides, a fraction `tight` of them through `x0` as well.
pub fn random_bounded(shape: Shape, seed: u64, tight: f64) -> Tableau {
    generate(shape, seed, tight, true, false)
}

fn generate(shape: Shape, seed: u64, tight: f64, bounded: bool, scaled: bool) -> Tableau {
    let mut rng = Rng::new(seed);
    let Shape {
        n,
        ns,
        objective,
        inequality,
        equality,
    } = shape;
    let mut u = |lo: f64, hi: f64| rng.uniform(lo, hi);
    let x0 = DVector::from_fn(n, |_, _| u(-1.0, 1.0));
    let s0 = DVector::from_fn(ns, |_, _| u(-0.5, 0.5));
    let target = DVector::from_fn(n, |_, _| u(-4.0, 4.0));
    let cx = DMatrix::from_fn(objective, n, |_, _| u(-1.0, 1.0));
    let d = &cx * &target;
    let cs = DMatrix::from_fn(ns, ns, |i, j| if i == j { u(0.2, 2.0) } else { 0.0 });
    let ax = DMatrix::from_fn(inequality, n, |_, _| u(-1.0, 1.0));
    let mut as_ = DMatrix::from_fn(inequality, ns, |_, _| {
        if u(0.0, 1.0) < 0.5 { u(-1.0, 1.0) } else { 0.0 }
    });
    if scaled {
        for mut column in as_.column_iter_mut() {
            column *= 10f64.powf(-u(0.0, 5.0));
        }
    }
    let margin = DVector::from_fn(inequality, |_, _| {
        if u(0.0, 1.0) < tight {
            0.0
        } else {
            u(0.01, 1.0)
        }
    });
    let b = &ax * &x0 + &as_ * &s0 + margin;
    let ex = DMatrix::from_fn(equality, n, |_, _| u(-1.0, 1.0));
    let es = DMatrix::from_fn(equality, ns, |_, _| u(-1.0, 1.0));
    let f = &ex * &x0 + &es * &s0;
    // A limit's distance from `s0`: through it for a fraction `tight` of
    // the badly scaled problems' limits (drawn only for those, so that the
    // others stay as they were).
    let gap = |u: &mut dyn FnMut(f64, f64) -> f64| {
        if scaled && u(0.0, 1.0) < tight {
            0.0
        } else {
            u(0.0, 1.0)
        }
    };
    let ls = DVector::from_fn(ns, |j, _| {
        if u(0.0, 1.0) < 0.3 {
            f64::NEG_INFINITY
        } else {
            s0[j] - gap(&mut u)
        }
    });
    let us = DVector::from_fn(ns, |j, _| {
        if u(0.0, 1.0) < 0.3 {
            f64::INFINITY
        } else {
            s0[j] + gap(&mut u)
        }
    });
    let size = Reservation::new(objective, inequality, equality, ns);
    let mut t = Tableau::new(n);
    t.reserve(size);
    t.allocate();
    t.reset_indices();
    let mut p = t.piece(size).unwrap();
    p.cx().copy_from(&cx);
    p.d().copy_from(&d);
    p.cs().copy_from(&cs);
    p.ax().copy_from(&ax);
    p.as_().copy_from(&as_);
    p.b().copy_from(&b);
    p.ex().copy_from(&ex);
    p.es().copy_from(&es);
    p.f().copy_from(&f);
    p.ls().copy_from(&ls);
    p.us().copy_from(&us);
    // Drawn last, so that the problems without bounds stay as they were.
    if bounded {
        for i in 0..n {
            let mut side = |sign: f64| {
                if u(0.0, 1.0) < 0.5 {
                    return sign * f64::INFINITY;
                }
                let gap = if u(0.0, 1.0) < tight {
                    0.0
                } else {
                    u(0.0, 0.5)
                };
                x0[i] + sign * gap
            };
            let (lo, up) = (side(-1.0), side(1.0));
            p.lx()[i] = lo;
            p.ux()[i] = up;
        }
    }
    t
}

/// The largest KKT residual of `sol`, each relative to the size of the terms it
/// compares: stationarity, primal feasibility, complementarity and multiplier
/// signs. The problem is the seed's plus the documented damping
/// `lambda ||(x, s)||^2` (`vfc::optimizer::damping`), which both backends solve.
#[derive(Debug, Clone, Copy)]
pub struct Kkt {
    pub stationarity: f64,
    pub primal: f64,
    pub complementarity: f64,
    pub sign: f64,
}

impl Kkt {
    pub fn worst(&self) -> f64 {
        self.stationarity
            .max(self.primal)
            .max(self.complementarity)
            .max(self.sign)
    }
}

pub fn kkt(t: &Tableau, sol: &Solution) -> Kkt {
    let (x, s) = (&sol.x, &sol.s);
    let m = &sol.multipliers;
    let lambda = vfc::optimizer::damping(t);
    let task = 2.0 * t.cx.transpose() * (&t.cx * x - &t.d) + 2.0 * lambda * x;
    let cost = 2.0 * t.cs.transpose() * (&t.cs * s) + 2.0 * lambda * s;
    let gx = &task + t.ax.transpose() * &m.inequality + t.ex.transpose() * &m.equality - &m.lower
        + &m.upper;
    let gs = &cost + t.as_.transpose() * &m.inequality + t.es.transpose() * &m.equality
        - &m.slack_lower
        + &m.slack_upper;
    let scale = 1.0
        + task.amax().max(cost.amax())
        + (t.ax.transpose() * &m.inequality).amax()
        + (t.ex.transpose() * &m.equality).amax()
        + m.slack_lower.amax()
        + m.slack_upper.amax()
        + m.lower.amax()
        + m.upper.amax();
    let stationarity = gx.amax().max(gs.amax()) / scale;

    let ineq = &t.ax * x + &t.as_ * s - &t.b;
    let eq = &t.ex * x + &t.es * s - &t.f;
    // Each row's residual relative to the size of the terms it sums,
    // 1 + |b_i| + sum_j |a_ij z_j| (the scale rounding acts on).
    let terms = |a: nalgebra::DVectorView<f64>, b: nalgebra::DVectorView<f64>, rhs: f64| {
        1.0 + rhs.abs()
            + a.iter()
                .zip(x.iter())
                .map(|(a, x)| (a * x).abs())
                .sum::<f64>()
            + b.iter()
                .zip(s.iter())
                .map(|(a, s)| (a * s).abs())
                .sum::<f64>()
    };
    let mut primal: f64 = 0.0;
    for i in 0..ineq.len() {
        let scale = terms(
            t.ax.row(i).transpose().as_view(),
            t.as_.row(i).transpose().as_view(),
            t.b[i],
        );
        primal = primal.max(ineq[i] / scale);
    }
    for i in 0..eq.len() {
        let scale = terms(
            t.ex.row(i).transpose().as_view(),
            t.es.row(i).transpose().as_view(),
            t.f[i],
        );
        primal = primal.max(eq[i].abs() / scale);
    }
    for j in 0..s.len() {
        primal = primal.max(t.ls[j] - s[j]).max(s[j] - t.us[j]);
    }
    for i in 0..x.len() {
        primal = primal.max(t.lx[i] - x[i]).max(x[i] - t.ux[i]);
    }

    let mut comp: f64 = 0.0;
    for i in 0..ineq.len() {
        comp = comp.max((m.inequality[i] * ineq[i]).abs() / scale);
    }
    for j in 0..s.len() {
        if t.ls[j].is_finite() {
            comp = comp.max((m.slack_lower[j] * (s[j] - t.ls[j])).abs() / scale);
        }
        if t.us[j].is_finite() {
            comp = comp.max((m.slack_upper[j] * (t.us[j] - s[j])).abs() / scale);
        }
    }
    for i in 0..x.len() {
        if t.lx[i].is_finite() {
            comp = comp.max((m.lower[i] * (x[i] - t.lx[i])).abs() / scale);
        }
        if t.ux[i].is_finite() {
            comp = comp.max((m.upper[i] * (t.ux[i] - x[i])).abs() / scale);
        }
    }
    let sign = m
        .inequality
        .iter()
        .chain(m.slack_lower.iter())
        .chain(m.slack_upper.iter())
        .chain(m.lower.iter())
        .chain(m.upper.iter())
        .fold(0.0f64, |w, &v| w.max(-v))
        / scale;
    Kkt {
        stationarity,
        primal,
        complementarity: comp,
        sign,
    }
}

/// `|a - b| / max(|a|, |b|, ||d||^2, 1e-6)`, as `vfc bench` reports it.
pub fn relative_gap(t: &Tableau, a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(t.d.norm_squared()).max(1e-6)
}
