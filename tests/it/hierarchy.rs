//! Priority levels: random hierarchies, feasible and not, solved level by level
//! with both backends. Each stage satisfies its KKT conditions; the top level's
//! violation is the least-squares minimum computed independently; dense and
//! Clarabel agree level by level; and on a single-level feasible tableau the
//! level-by-level solve is the single solve.

use crate::common;

use common::rng::Rng;
use common::{Shape, kkt, random_feasible};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use vfc::optimizer::{
    BackendKind, ControlOptimizer, OnConflict, Pass, Priority, Reservation, Solution, Status,
    Tableau,
};

/// One random piece: its size, levels and whether its bounds may conflict.
#[derive(Debug, Clone, Copy)]
struct PieceSpec {
    size: Reservation,
    priority: Priority,
}

fn pieces() -> impl Strategy<Value = Vec<PieceSpec>> {
    let piece = (0..4usize, 0..5usize, 0..2usize, 0..2usize, 1..4u8, 1..4u8).prop_map(
        |(objective, inequality, equality, slacks, constraints, costs)| PieceSpec {
            size: Reservation::new(objective, inequality, equality, slacks),
            priority: Priority { constraints, costs },
        },
    );
    proptest::collection::vec(piece, 1..5)
}

/// A tableau of the given pieces with random rows, under a joint box
/// `|x_i| <= 1` at level 1 (as hardware limits: it keeps every level's answer
/// of the size of a control step). Inequality bounds are random around 0, a
/// third of them negative enough to conflict.
fn random_hierarchy(n: usize, specs: &[PieceSpec], seed: u64) -> ControlOptimizer {
    let mut rng = Rng::new(seed);
    let mut u = |lo: f64, hi: f64| rng.uniform(lo, hi);
    let mut opt = ControlOptimizer::new(n, BackendKind::Dense);
    let boxed = Reservation::new(0, 2 * n, 0, 0);
    opt.reset_indices();
    opt.reserve_with(boxed, Priority::level(1));
    for p in specs {
        opt.reserve_with(p.size, p.priority);
    }
    opt.allocate();
    opt.reset_indices();
    let mut p = opt.piece(boxed).unwrap();
    for i in 0..n {
        p.ax()[(2 * i, i)] = 1.0;
        p.ax()[(2 * i + 1, i)] = -1.0;
    }
    p.b().fill(1.0);
    for p in specs {
        let mut piece = opt.piece(p.size).unwrap();
        let own = piece.offsets.slacks();
        piece.cx().iter_mut().for_each(|v| *v = u(-1.0, 1.0));
        piece.d().iter_mut().for_each(|v| *v = u(-2.0, 2.0));
        piece.ax().iter_mut().for_each(|v| *v = u(-1.0, 1.0));
        piece.b().iter_mut().for_each(|v| *v = u(-0.6, 1.0));
        piece.ex().iter_mut().for_each(|v| *v = u(-1.0, 1.0));
        piece.f().iter_mut().for_each(|v| *v = u(-1.0, 1.0));
        for (k, j) in own.enumerate() {
            piece.cs()[(k, j)] = u(0.5, 2.0);
            for i in 0..p.size.inequality {
                piece.as_()[(i, j)] = -u(0.0, 1.0);
            }
            piece.ls()[k] = 0.0;
            piece.us()[k] = u(0.0, 0.3);
        }
    }
    opt
}

/// Per level: the squared violation of its hard rows and its cost at `(x, s)`.
fn level_values(t: &Tableau, x: &DVector<f64>, s: &DVector<f64>) -> Vec<(u8, f64, f64)> {
    let levels = t.levels();
    let ineq = &t.ax * x + &t.as_ * s - &t.b;
    let eq = &t.ex * x + &t.es * s - &t.f;
    let task = &t.cx * x - &t.d;
    let slack = &t.cs * s;
    levels
        .distinct
        .iter()
        .map(|&l| {
            let v: f64 = (0..ineq.len())
                .filter(|&i| levels.inequality[i] == l)
                .map(|i| ineq[i].max(0.0).powi(2))
                .chain(
                    (0..eq.len())
                        .filter(|&i| levels.equality[i] == l)
                        .map(|i| eq[i].powi(2)),
                )
                .sum();
            let c: f64 = (0..task.len())
                .filter(|&i| levels.objective[i] == l)
                .map(|i| task[i].powi(2))
                .chain(
                    (0..slack.len())
                        .filter(|&i| levels.slack_cost[i] == l)
                        .map(|i| slack[i].powi(2)),
                )
                .sum();
            (l, v, c)
        })
        .collect()
}

/// The least-squares violation of the hard rows at `level`, alone, subject to
/// the slack limits: `min ||w||^2` over `A z - w <= b`, `E z - w = f`, built
/// here independently of the hierarchy and solved by Clarabel.
fn least_violation(t: &Tableau, level: u8) -> f64 {
    let levels = t.levels();
    let rows_i: Vec<usize> = (0..t.b.len())
        .filter(|&i| levels.inequality[i] == level)
        .collect();
    let rows_e: Vec<usize> = (0..t.f.len())
        .filter(|&i| levels.equality[i] == level)
        .collect();
    let (n, ns, m) = (t.n(), t.dims().ns(), rows_i.len() + rows_e.len());
    let size = Reservation::new(0, rows_i.len(), rows_e.len(), ns + m);
    let mut p = Tableau::new(n);
    p.reserve(size);
    p.allocate();
    p.reset_indices();
    let mut piece = p.piece(size).unwrap();
    for (r, &i) in rows_i.iter().enumerate() {
        piece.ax().row_mut(r).copy_from(&t.ax.row(i));
        piece
            .as_()
            .view_mut((r, 0), (1, ns))
            .copy_from(&t.as_.row(i));
        piece.as_()[(r, ns + r)] = -1.0;
        piece.b()[r] = t.b[i];
    }
    for (r, &i) in rows_e.iter().enumerate() {
        piece.ex().row_mut(r).copy_from(&t.ex.row(i));
        piece.es().view_mut((r, 0), (1, ns)).copy_from(&t.es.row(i));
        piece.es()[(r, ns + rows_i.len() + r)] = -1.0;
        piece.f()[r] = t.f[i];
    }
    for j in 0..ns {
        piece.ls()[j] = t.ls[j];
        piece.us()[j] = t.us[j];
    }
    for k in 0..m {
        piece.cs()[(ns + k, ns + k)] = 1.0;
    }
    let sol = common::solve(&p, BackendKind::Clarabel);
    assert!(sol.status.is_optimal(), "{:?}", sol.status);
    sol.s.rows(ns, m).norm_squared()
}

/// One stage that ran: which, its problem, its KKT residuals (infinite when it
/// did not end optimal) and its objective.
struct StageRecord {
    pass: Pass,
    level: u8,
    tableau: Tableau,
    kkt: common::Kkt,
    objective: f64,
}

/// The solution of the hierarchy with `kind`, and the stages that ran.
fn hierarchy_solve(opt: &ControlOptimizer, kind: BackendKind) -> (Solution, Vec<StageRecord>) {
    let mut other = ControlOptimizer::new(opt.tableau().n(), kind);
    other.on_conflict = OnConflict::Recover;
    other.load(opt.tableau()).unwrap();
    let sol = other.solve_by_levels().clone();
    let stages = other
        .stages()
        .map(|s| {
            let mut kkt = kkt(s.tableau, s.solution);
            if !s.solution.status.is_optimal() {
                kkt.primal = f64::INFINITY;
            }
            let mut r = DVector::zeros(0);
            let objective = vfc::optimizer::validate::objective(
                s.tableau,
                &s.solution.x,
                &s.solution.s,
                &mut r,
            );
            StageRecord {
                pass: s.pass,
                level: s.level,
                tableau: s.tableau.clone(),
                kkt,
                objective,
            }
        })
        .collect();
    (sol, stages)
}

/// The objective of `stage` at the tableau point `(x, s)` when that point is
/// feasible for it to `1e-9 (1 + |b|)`. A relax stage's violations (its
/// slacks after the tableau's `s`) are the point's least ones: `max(0, r)` of
/// its inequality rows, `r` of its equality rows.
fn stage_objective_at(stage: &Tableau, x: &DVector<f64>, s: &DVector<f64>) -> Option<f64> {
    let ns = s.len();
    let mut z = DVector::zeros(stage.dims().ns());
    z.rows_mut(0, ns).copy_from(s);
    let residual = |a: &DMatrix<f64>, e: &DMatrix<f64>, b: f64, r: usize| {
        (a.row(r) * x)[0] + (e.view((r, 0), (1, ns)) * s)[0] - b
    };
    for j in ns..z.len() {
        let ineq = (0..stage.b.len()).find(|&r| stage.as_[(r, j)] == -1.0);
        let eq = (0..stage.f.len()).find(|&r| stage.es[(r, j)] == -1.0);
        z[j] = match (ineq, eq) {
            (Some(r), _) => residual(&stage.ax, &stage.as_, stage.b[r], r).max(0.0),
            (None, Some(r)) => residual(&stage.ex, &stage.es, stage.f[r], r),
            (None, None) => 0.0,
        };
    }
    let tol = |b: f64| 1e-9 * (1.0 + b.abs());
    let ineq = &stage.ax * x + &stage.as_ * &z - &stage.b;
    let eq = &stage.ex * x + &stage.es * &z - &stage.f;
    let rows = (0..ineq.len()).all(|r| ineq[r] <= tol(stage.b[r]))
        && (0..eq.len()).all(|r| eq[r].abs() <= tol(stage.f[r]));
    let within = |v: &DVector<f64>, l: &DVector<f64>, u: &DVector<f64>| {
        (0..v.len()).all(|i| v[i] >= l[i] - tol(l[i]) && v[i] <= u[i] + tol(u[i]))
    };
    let limits = within(x, &stage.lx, &stage.ux) && within(&z, &stage.ls, &stage.us);
    (rows && limits).then(|| {
        let mut r = DVector::zeros(0);
        vfc::optimizer::validate::objective(stage, x, &z, &mut r)
    })
}

/// The stages a dense hierarchical solve runs, for messages.
fn stage_list(opt: &ControlOptimizer) -> Vec<String> {
    let mut other = ControlOptimizer::new(opt.tableau().n(), BackendKind::Dense);
    other.on_conflict = OnConflict::Recover;
    other.load(opt.tableau()).unwrap();
    other.solve_by_levels();
    other
        .stages()
        .map(|s| {
            format!(
                "{:?} {} {:?} {:?}",
                s.pass, s.level, s.solution.status, s.solution.conflict
            )
        })
        .collect()
}

/// Each stage is optimal: feasible (to 1e-6, as the degenerate problems of
/// `degenerate.rs`: the kept bands make stages degenerate), with its KKT
/// conditions met to 1e-7, or, at a degenerate vertex where the multipliers
/// are not determined (1e17 of opposite signs were seen), with the objective
/// Clarabel finds for the same stage problem (to 1e-6).
fn check_stages(stages: &[StageRecord]) -> Result<(), String> {
    for (i, stage) in stages.iter().enumerate() {
        let (t, k, objective) = (&stage.tableau, &stage.kkt, &stage.objective);
        if k.primal > 1e-6 || k.sign > 1e-9 {
            return Err(format!("stage {i}: {k:?}"));
        }
        if k.stationarity.max(k.complementarity) < 1e-7 {
            continue;
        }
        let reference = common::solve(t, BackendKind::Clarabel);
        if !reference.status.is_optimal() {
            return Err(format!(
                "stage {i}: {k:?}, and Clarabel gives {:?}",
                reference.status
            ));
        }
        let gap = common::relative_gap(t, *objective, reference.objective);
        if gap > 1e-6 {
            return Err(format!(
                "stage {i}: {k:?}, objective {objective} vs Clarabel {}",
                reference.objective
            ));
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, .. ProptestConfig::default() })]

    #[test]
    fn random_hierarchies_are_solved_level_by_level(n in 2..7usize, specs in pieces(), seed in any::<u64>()) {
        let opt = random_hierarchy(n, &specs, seed);
        let (dense, stages) = hierarchy_solve(&opt, BackendKind::Dense);
        if dense.status == Status::Empty {
            return Ok(());
        }
        prop_assert!(dense.status.has_step(), "dense {:?} on {:?}: {:?}", dense.status, specs, stage_list(&opt));
        if let Err(e) = check_stages(&stages) {
            return Err(TestCaseError::fail(format!("{e} on {specs:?}")));
        }
        let t = opt.tableau();
        let values = level_values(t, &dense.x, &dense.s);
        // Recovering when some hard row is violated (beyond the relax stage's
        // damping, 1e-7), optimal when none is.
        let worst = values.iter().fold(0.0f64, |w, v| w.max(v.1.sqrt()));
        if dense.status == Status::Recovering {
            prop_assert!(worst > 1e-8, "recovering without a violation: {values:?}");
        } else {
            prop_assert!(worst < 1e-6, "optimal with violations: {values:?}");
        }
        // The most important level, when it has hard rows, is as feasible as it
        // can be (below it, the levels above restrict what it can reach).
        if let Some(&(top, v, _)) = values.first().filter(|(l, ..)| t.levels().has_hard(*l)) {
            let least = least_violation(t, top);
            // (Clarabel's own value is a little above the least when that is 0.)
            prop_assert!(v - least <= 1e-6 * (1.0 + least), "level {top}: {v} vs least {least}");
        }
        // Clarabel's hierarchy agrees level by level, in norms of violations
        // and costs. Its interior-point optimum of a level is a little off
        // (1e-5 in `z` for a 1e-10 gap), which costs that level only to second
        // order but may gain the next to first order: so dense may be worse
        // than Clarabel below a level by up to 1e-4; where dense is better
        // (by 1e-8), the levels below are not compared. Where it is worse by
        // more, Clarabel's answer must lie outside dense's stage for that
        // level (a nearly singular kept cost turns Clarabel's 1e-8 off at one
        // level into 4e-4 at the next); inside, dense's stage would not be
        // optimal.
        let (clarabel, _) = hierarchy_solve(&opt, BackendKind::Clarabel);
        if !clarabel.status.has_step() {
            return Ok(());
        }
        let other = level_values(t, &clarabel.x, &clarabel.s);
        // Norms, not squares: a residual of 3e-6 at a level above (9e-12
        // squared) lets the level below gain 3e-6 too.
        let sequence = |v: &[(u8, f64, f64)]| v.iter().flat_map(|l| [l.1.sqrt(), l.2.sqrt()]).collect::<Vec<_>>();
        let (a, b) = (sequence(&values), sequence(&other));
        for i in 0..a.len() {
            let scale = 1.0 + a[i].abs().max(b[i].abs());
            if a[i] < b[i] - 1e-8 * scale {
                break;
            }
            if a[i] - b[i] <= 1e-4 * scale {
                continue;
            }
            let (level, pass) = (values[i / 2].0, [Pass::Relax, Pass::Optimise][i % 2]);
            let stage = stages.iter().find(|s| s.level == level && s.pass == pass);
            let theirs = stage.and_then(|s| stage_objective_at(&s.tableau, &clarabel.x, &clarabel.s));
            prop_assert!(
                theirs.is_none(),
                "level {level} {pass:?}: dense {} clarabel {}, in dense's stage {:?} against {:?}\n{a:?}\n{b:?}",
                a[i], b[i], stage.map(|s| s.objective), theirs
            );
            break;
        }
    }

    #[test]
    fn one_level_feasible_by_levels_is_the_single_solve(n in 1..8usize, ns in 0..3usize, objective in 0..10usize, inequality in 0..16usize, equality in 0..3usize, seed in any::<u64>()) {
        let shape = Shape { n, ns, objective, inequality, equality: equality.min(n + ns) };
        let t = random_feasible(shape, seed);
        let mut opt = ControlOptimizer::new(n, BackendKind::Dense);
        opt.load(&t).unwrap();
        let single = opt.solve().clone();
        if !single.status.is_optimal() {
            return Ok(());
        }
        let levels = opt.solve_by_levels().clone();
        prop_assert!(levels.status.is_optimal(), "{:?}", levels.status);
        let gap = (&levels.x - &single.x).amax().max((&levels.s - &single.s).amax());
        prop_assert!(gap <= 1e-12 * (1.0 + single.x.amax()), "gap {gap:e} on {shape:?}");
    }
}

/// Two levels that cannot both hold: a joint box on top, a bound below that
/// asks for more. The lower level is relaxed by exactly what the box leaves,
/// and the objective below it is optimised within that.
#[test]
fn a_lower_level_gives_way_by_its_least_squares_violation() {
    let mut opt = ControlOptimizer::new(2, BackendKind::Dense);
    opt.on_conflict = OnConflict::Recover;
    let boxed = Reservation::new(0, 4, 0, 0);
    let wish = Reservation::new(0, 1, 0, 0);
    let task = Reservation::new(1, 0, 0, 0);
    opt.reset_indices();
    opt.reserve_with(boxed, Priority::level(1));
    opt.reserve_with(wish, Priority::level(2));
    opt.reserve_with(task, Priority::level(3));
    opt.allocate();
    opt.reset_indices();
    let mut p = opt.piece(boxed).unwrap();
    // |x_i| <= 0.1
    p.ax().copy_from(&DMatrix::from_row_slice(
        4,
        2,
        &[1., 0., -1., 0., 0., 1., 0., -1.],
    ));
    p.b().fill(0.1);
    // -x0 <= -0.5: x0 >= 0.5, out of the box's reach.
    let mut p = opt.piece(wish).unwrap();
    p.ax()[(0, 0)] = -1.0;
    p.b()[0] = -0.5;
    // min (x1 - 1)^2: pulls x1 to the box's edge.
    let mut p = opt.piece(task).unwrap();
    p.cx()[(0, 1)] = 1.0;
    p.d()[0] = 1.0;
    let sol = opt.solve().clone();
    assert_eq!(sol.status, Status::Recovering);
    assert!((sol.x[0] - 0.1).abs() < 1e-9, "{}", sol.x);
    assert!((sol.x[1] - 0.1).abs() < 1e-9, "{}", sol.x);
    assert_eq!(sol.conflict, vec![vfc::optimizer::Row::Inequality(4)]);
    // Hold-still gives the old answer: infeasible, zero.
    opt.on_conflict = OnConflict::HoldStill;
    let held = opt.solve();
    assert!(matches!(held.status, Status::Infeasible(_)));
    assert!(held.x.iter().all(|v| *v == 0.0));
}

/// Strict priority between objectives: the level-2 objective is met exactly,
/// the level-3 one only in its null space (a weighted sum would trade them).
#[test]
fn objectives_at_two_levels_are_strictly_ordered() {
    let mut opt = ControlOptimizer::new(2, BackendKind::Dense);
    let first = Reservation::new(1, 0, 0, 0);
    let second = Reservation::new(2, 0, 0, 0);
    opt.reset_indices();
    opt.reserve_with(first, Priority::level(2));
    opt.reserve_with(second, Priority::level(3));
    opt.allocate();
    opt.reset_indices();
    // x0 + x1 = 1 first; then x = (3, -1) as well as possible.
    let mut p = opt.piece(first).unwrap();
    p.cx()[(0, 0)] = 1.0;
    p.cx()[(0, 1)] = 1.0;
    p.d()[0] = 1.0;
    let mut p = opt.piece(second).unwrap();
    p.cx()[(0, 0)] = 100.0;
    p.cx()[(1, 1)] = 100.0;
    p.d()[0] = 300.0;
    p.d()[1] = -100.0;
    let sol = opt.solve().clone();
    assert!(sol.status.is_optimal(), "{:?}", sol.status);
    // Kept to within its band, 1e-7 (1 + |v|).
    assert!((sol.x[0] + sol.x[1] - 1.0).abs() < 1e-6, "{}", sol.x);
    // On x0 + x1 = 1 the closest point to (3, -1) is (2.5, -1.5).
    assert!(
        (sol.x[0] - 2.5).abs() < 1e-6 && (sol.x[1] + 1.5).abs() < 1e-6,
        "{}",
        sol.x
    );
    assert_eq!(opt.stages().count(), 2);
    for s in opt.stages() {
        assert!(kkt(s.tableau, s.solution).worst() < 1e-9);
    }
}

/// The examples' fixture sets, cycle after cycle on the test arm: where every
/// level can hold, solving level by level gives the single solve's `dq` (the
/// controller's answer) to 1e-12. Both are cold solves of the cycle's
/// tableau: the controller's own warm-started solve may differ from a cold one
/// at a degenerate vertex (6e-8 was seen on `workspace.vf`).
#[test]
fn the_examples_by_levels_give_the_single_solve() {
    use common::chain;
    use vfc::runtime::Controller;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/vf");
    for file in [
        "teleop.vf",
        "cooperative.vf",
        "rcm.vf",
        "workspace.vf",
        "shared_slack.vf",
    ] {
        let (mut reg, arm, tip, mut q) = chain::examples_registry();
        let mut ctl = Controller::new(chain::N, BackendKind::Dense);
        ctl.load_file(dir.join(file), &reg)
            .unwrap_or_else(|e| panic!("{e}"));
        let mut compared = 0;
        for k in 0..60 {
            let sol = ctl.cycle(&reg).unwrap().clone();
            if sol.status.is_optimal() {
                let mut alone = ControlOptimizer::new(chain::N, BackendKind::Dense);
                alone.load(ctl.optimizer().tableau()).unwrap();
                let single = alone.solve().clone();
                let by_levels = alone.solve_by_levels();
                assert!(
                    by_levels.status.is_optimal(),
                    "{file} cycle {k}: {:?}",
                    by_levels.status
                );
                let gap = (&by_levels.x - &single.x).amax();
                assert!(
                    gap <= 1e-12 * (1.0 + single.x.amax()),
                    "{file} cycle {k}: {gap:e}"
                );
                compared += 1;
            }
            for (qi, dq) in q.iter_mut().zip(sol.x.iter()) {
                *qi += dq;
            }
            chain::set_q(&mut reg, arm, tip, &q);
        }
        assert!(compared >= 50, "{file}: {compared} optimal cycles");
    }
}
