//! Warm start changes no answer, and the iteration cap has a defined outcome.

use crate::common;

use vfc::optimizer::dense::{DenseSettings, DenseSolver};
use vfc::optimizer::{ControlOptimizer, Status};
use vfc_cli::bench::scenarios;

fn optimizer(n: usize, settings: DenseSettings) -> ControlOptimizer {
    ControlOptimizer::with_backend(n, Box::new(DenseSolver::new(settings)))
}

#[test]
fn warm_start_gives_the_cold_answer_along_a_trajectory() {
    let traj = scenarios::cisst7_traj("t", 300, true, 3);
    let mut warm = optimizer(7, DenseSettings::default());
    let mut cold = optimizer(7, DenseSettings::default().with_warm_start(false));
    let (mut warm_iters, mut cold_iters) = (0, 0);
    for inst in &traj.instances {
        inst.fill(&mut warm);
        inst.fill(&mut cold);
        let (a, b) = (warm.solve().clone(), cold.solve().clone());
        assert!(a.status.is_optimal() && b.status.is_optimal());
        assert!((&a.x - &b.x).amax() < 1e-9, "warm {} cold {}", a.x, b.x);
        warm_iters += a.iterations;
        cold_iters += b.iterations;
    }
    assert!(
        warm_iters <= cold_iters,
        "warm {warm_iters} > cold {cold_iters}"
    );
}

#[test]
fn warm_start_gives_the_cold_answer_on_unrelated_cycles() {
    // Here the previous working set is rarely dual feasible: the warm start must
    // abandon it and leave no trace.
    for scenario in [
        scenarios::cisst7("r", 400, (true, false, true), 4),
        scenarios::random(
            "m",
            scenarios::Shape {
                n: 7,
                ns: 3,
                objective: 12,
                inequality: 40,
                equality: 3,
            },
            200,
            5,
        ),
    ] {
        let mut warm = optimizer(scenario.n, DenseSettings::default());
        let mut cold = optimizer(scenario.n, DenseSettings::default().with_warm_start(false));
        for inst in &scenario.instances {
            inst.fill(&mut warm);
            inst.fill(&mut cold);
            let (a, b) = (warm.solve().clone(), cold.solve().clone());
            assert!(a.status.is_optimal() && b.status.is_optimal());
            assert!((&a.x - &b.x).amax() < 1e-8, "warm {} cold {}", a.x, b.x);
            assert!((&a.s - &b.s).amax() < 1e-8);
        }
    }
}

#[test]
fn warm_start_survives_rows_that_became_dependent() {
    // Both bounds bind in the first cycle; in the second the second row turns into
    // a copy of the first, so the previous working set is no longer independent.
    let cycle = |second: &[f64]| {
        common::tableau(common::Blocks {
            n: 2,
            cx: &[&[1.0, 0.0], &[0.0, 1.0]],
            d: &[3.0, 3.0],
            ax: &[&[1.0, 0.0], second],
            b: &[1.0, 1.0],
            ..Default::default()
        })
    };
    let mut warm = optimizer(2, DenseSettings::default());
    warm.load(&cycle(&[0.0, 1.0])).unwrap();
    let first = warm.solve().clone();
    assert!((first.x[0] - 1.0).abs() < 1e-6 && (first.x[1] - 1.0).abs() < 1e-6);
    warm.load(&cycle(&[1.0, 0.0])).unwrap();
    let second = warm.solve().clone();
    let cold = common::solve(&cycle(&[1.0, 0.0]), vfc::optimizer::BackendKind::Dense);
    assert!(second.status.is_optimal(), "{:?}", second.status);
    assert!((second.x[0] - 1.0).abs() < 1e-6, "{}", second.x);
    assert!((second.x[1] - 3.0).abs() < 1e-5, "{}", second.x);
    assert!((&second.x - &cold.x).amax() < 1e-9);
}

#[test]
fn iteration_cap_holds_still() {
    let t = common::random_feasible(
        common::Shape {
            n: 6,
            ns: 0,
            objective: 6,
            inequality: 30,
            equality: 0,
        },
        5,
    );
    let mut opt = optimizer(6, DenseSettings::default().with_max_iterations(Some(1)));
    opt.load(&t).unwrap();
    let sol = opt.solve();
    assert_eq!(sol.status, Status::IterationLimit);
    assert!(sol.x.iter().all(|v| *v == 0.0));
    let mut opt = optimizer(6, DenseSettings::default());
    opt.load(&t).unwrap();
    assert!(opt.solve().status.is_optimal());
}

#[test]
fn rank_deficient_seven_joint_problems_are_never_called_infeasible() {
    // The anchor reports about 12% of these as "inequalities contradictory".
    let suite = scenarios::cisst7("cisst7", 2000, (false, false, true), 42);
    let mut opt = vfc::optimizer::ControlOptimizer::new(7, vfc::optimizer::BackendKind::Dense);
    for inst in &suite.instances {
        inst.fill(&mut opt);
        let sol = opt.solve().clone();
        assert!(sol.status.is_optimal(), "{:?}", sol.status);
        assert!(common::kkt(opt.tableau(), &sol).worst() < 1e-8);
    }
}
