//! The built-in benchmark problems. Each cycle fills the tableau through the index
//! protocol, the way fixtures do, so the timing covers fill plus solve.

use super::rng::Rng;
use nalgebra::{DMatrix, DVector};
use vfc::optimizer::{ControlOptimizer, Reservation, Tableau};

/// A benchmark problem family: instances and how to fill one into the tableau.
pub struct Scenario {
    /// Name as printed (`cisst7`, `medium`, ...).
    pub name: &'static str,
    /// Number of joint variables.
    pub n: usize,
    /// The instances cycled through, in order.
    pub instances: Vec<Instance>,
}

/// One cycle's data.
pub enum Instance {
    /// The anchor's 7-joint problem: task Jacobian, task step, tip position.
    Cisst7 {
        /// 6 x 7 Jacobian.
        jacobian: DMatrix<f64>,
        /// Desired task step.
        dx: DVector<f64>,
        /// Tip position.
        tip: [f64; 3],
        /// One slack on the plane (cost 1, limit 0.01).
        slack: bool,
        /// The equality `dq7 = 0`.
        equality: bool,
        /// The joint box as the tableau's joint bounds (`false`: as `2n`
        /// rows, the anchor's form).
        bounds: bool,
    },
    /// A random problem held as a whole tableau, copied in as one piece.
    Dense(Box<Tableau>),
}

/// `|dq_i| <= 0.05` in the anchor's problem.
const JOINT_STEP: f64 = 0.05;
/// The plane keeps the tip at `z >= PLANE_Z`.
const PLANE_Z: f64 = -0.02;
const SLACK_LIMIT: f64 = 0.01;

impl Instance {
    /// Runs the protocol's two passes for this instance.
    pub fn fill(&self, opt: &mut ControlOptimizer) {
        match self {
            Instance::Dense(t) => {
                // `load` is exactly reset / reserve / allocate / reset / piece.
                let _ = opt.load(t);
            }
            Instance::Cisst7 {
                jacobian,
                dx,
                tip,
                slack,
                equality,
                bounds,
            } => {
                let n = jacobian.ncols();
                let follow = Reservation::new(6, 0, 0, 0);
                let box_rows = if *bounds { 0 } else { 2 * n };
                let limits = Reservation::new(0, box_rows, 0, 0);
                let plane = Reservation::new(0, 1, 0, usize::from(*slack));
                let lock = Reservation::new(0, 0, usize::from(*equality), 0);
                opt.reset_indices();
                for r in [follow, limits, plane, lock] {
                    opt.reserve(r);
                }
                opt.allocate();
                opt.reset_indices();
                if let Ok(mut p) = opt.piece(follow) {
                    p.cx().copy_from(jacobian);
                    p.d().copy_from(dx);
                }
                if let Ok(mut p) = opt.piece(limits) {
                    for i in 0..n {
                        if *bounds {
                            p.bound_below(i, -JOINT_STEP);
                            p.bound_above(i, JOINT_STEP);
                        } else {
                            p.ax()[(i, i)] = 1.0;
                            p.b()[i] = JOINT_STEP;
                            p.ax()[(n + i, i)] = -1.0;
                            p.b()[n + i] = JOINT_STEP;
                        }
                    }
                }
                if let Ok(mut p) = opt.piece(plane) {
                    // n'(p + Jp dq) >= z0 with n = +z:  -Jz dq (- s) <= p_z - z0.
                    for c in 0..n {
                        p.ax()[(0, c)] = -jacobian[(2, c)];
                    }
                    p.b()[0] = tip[2] - PLANE_Z;
                    if *slack {
                        let s = p.offsets.slack(0);
                        p.as_()[(0, s)] = -1.0;
                        p.cs()[(0, s)] = 1.0;
                        p.ls()[0] = 0.0;
                        p.us()[0] = SLACK_LIMIT;
                    }
                }
                if let Ok(mut p) = opt.piece(lock)
                    && *equality
                {
                    p.ex()[(0, n - 1)] = 1.0;
                }
            }
        }
    }
}

/// The anchor's "cisst7": J uniform(-1, 1), dx uniform(-0.1, 0.1), tip
/// uniform(-0.05, 0.05)^3, the joint box `|dq_i| <= 0.05` as joint bounds or
/// (`-rows`) as the anchor's `2n` rows. Instances the box and plane make infeasible are drawn
/// again, so every instance has a solution.
pub fn cisst7(
    name: &'static str,
    count: usize,
    (slack, equality, bounds): (bool, bool, bool),
    seed: u64,
) -> Scenario {
    let mut rng = Rng::new(seed);
    let mut instances = Vec::with_capacity(count);
    while instances.len() < count {
        let jacobian = DMatrix::from_fn(6, 7, |_, _| rng.uniform(-1.0, 1.0));
        let dx = DVector::from_fn(6, |_, _| rng.uniform(-0.1, 0.1));
        let tip = [0; 3].map(|_| rng.uniform(-0.05, 0.05));
        if !plane_reachable(&jacobian, tip[2], slack, equality) {
            continue;
        }
        instances.push(Instance::Cisst7 {
            jacobian,
            dx,
            tip,
            slack,
            equality,
            bounds,
        });
    }
    Scenario {
        name,
        n: 7,
        instances,
    }
}

/// Whether some `|dq_i| <= 0.05` (with `dq7 = 0` if locked) lifts the tip onto the
/// plane: the largest reachable `Jz dq` is `0.05 sum |Jz_i|`.
fn plane_reachable(j: &DMatrix<f64>, tip_z: f64, slack: bool, equality: bool) -> bool {
    let cols = if equality { j.ncols() - 1 } else { j.ncols() };
    let reach: f64 = (0..cols).map(|c| j[(2, c)].abs()).sum::<f64>() * JOINT_STEP;
    let need = PLANE_Z - tip_z - if slack { SLACK_LIMIT } else { 0.0 };
    reach > need + 1e-6
}

/// "cisst7-traj": the cisst7 problem along a smooth 1000-step trajectory; J, dx
/// and the tip drift slowly and the tip dips through the plane and back.
pub fn cisst7_traj(name: &'static str, count: usize, bounds: bool, seed: u64) -> Scenario {
    let mut rng = Rng::new(seed);
    let j0 = DMatrix::from_fn(6, 7, |_, _| rng.uniform(-1.0, 1.0));
    let phase = DMatrix::from_fn(6, 7, |_, _| rng.uniform(0.0, std::f64::consts::TAU));
    let dx_phase = DVector::from_fn(6, |_, _| rng.uniform(0.0, std::f64::consts::TAU));
    let instances = (0..count)
        .map(|k| {
            let t = k as f64 / count as f64 * std::f64::consts::TAU;
            let jacobian =
                DMatrix::from_fn(6, 7, |r, c| j0[(r, c)] + 0.2 * (t + phase[(r, c)]).sin());
            let dx = DVector::from_fn(6, |r, _| 0.08 * (2.0 * t + dx_phase[r]).sin());
            let tip = [
                0.03 * t.cos(),
                0.03 * t.sin(),
                -0.01 + 0.03 * (3.0 * t).sin(),
            ];
            Instance::Cisst7 {
                jacobian,
                dx,
                tip,
                slack: false,
                equality: false,
                bounds,
            }
        })
        .collect();
    Scenario {
        name,
        n: 7,
        instances,
    }
}

/// Sizes of a random dense problem.
#[derive(Debug, Clone, Copy)]
pub struct Shape {
    /// Joint variables.
    pub n: usize,
    /// Slack variables.
    pub ns: usize,
    /// Objective rows.
    pub objective: usize,
    /// Inequality rows.
    pub inequality: usize,
    /// Equality rows.
    pub equality: usize,
}

/// A random problem of `shape` that is feasible by construction: the rows are
/// drawn around a point `z0` that satisfies every inequality with margin and every
/// equality exactly, and the objective pulls away from `z0` so that rows bind.
pub fn random_tableau(shape: Shape, rng: &mut Rng) -> Tableau {
    let Shape {
        n,
        ns,
        objective,
        inequality,
        equality,
    } = shape;
    let x0 = DVector::from_fn(n, |_, _| rng.uniform(-0.5, 0.5));
    let s0 = DVector::from_fn(ns, |_, _| rng.uniform(0.0, 0.5));
    let target = DVector::from_fn(n, |_, _| rng.uniform(-3.0, 3.0));
    let size = Reservation::new(objective, inequality, equality, ns);
    let mut t = Tableau::new(n);
    t.reserve(size);
    t.allocate();
    t.reset_indices();
    let Ok(mut p) = t.piece(size) else {
        return t;
    };
    p.cx().copy_from(&DMatrix::from_fn(objective, n, |_, _| {
        rng.uniform(-1.0, 1.0)
    }));
    let d = &p.cx() * &target;
    p.d().copy_from(&d);
    for j in 0..ns {
        p.cs()[(j, j)] = rng.uniform(0.5, 2.0);
        p.ls()[j] = s0[j] - rng.uniform(0.1, 1.0);
        p.us()[j] = s0[j] + rng.uniform(0.1, 1.0);
    }
    p.ax().copy_from(&DMatrix::from_fn(inequality, n, |_, _| {
        rng.uniform(-1.0, 1.0)
    }));
    p.as_().copy_from(&DMatrix::from_fn(inequality, ns, |_, _| {
        rng.uniform(-1.0, 0.0)
    }));
    let b =
        &p.ax() * &x0 + &p.as_() * &s0 + DVector::from_fn(inequality, |_, _| rng.uniform(0.0, 0.5));
    p.b().copy_from(&b);
    p.ex().copy_from(&DMatrix::from_fn(equality, n, |_, _| {
        rng.uniform(-1.0, 1.0)
    }));
    p.es().copy_from(&DMatrix::from_fn(equality, ns, |_, _| {
        rng.uniform(-1.0, 1.0)
    }));
    let f = &p.ex() * &x0 + &p.es() * &s0;
    p.f().copy_from(&f);
    t
}

/// A scenario of `count` random instances of `shape`.
pub fn random(name: &'static str, shape: Shape, count: usize, seed: u64) -> Scenario {
    let mut rng = Rng::new(seed);
    Scenario {
        name,
        n: shape.n,
        instances: (0..count)
            .map(|_| Instance::Dense(Box::new(random_tableau(shape, &mut rng))))
            .collect(),
    }
}

/// The whole suite, `count` instances each.
pub fn suite(count: usize) -> Vec<Scenario> {
    vec![
        cisst7("cisst7", count, (false, false, true), 7),
        cisst7("cisst7-rows", count, (false, false, false), 7),
        cisst7("cisst7-slack", count, (true, false, true), 8),
        cisst7("cisst7-eq", count, (false, true, true), 9),
        cisst7_traj("cisst7-traj", count, true, 10),
        cisst7_traj("cisst7-traj-rows", count, false, 10),
        random(
            "medium",
            Shape {
                n: 7,
                ns: 3,
                objective: 12,
                inequality: 40,
                equality: 3,
            },
            count,
            11,
        ),
        random(
            "large",
            Shape {
                n: 40,
                ns: 6,
                objective: 40,
                inequality: 120,
                equality: 6,
            },
            count,
            12,
        ),
    ]
}
