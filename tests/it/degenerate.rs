//! Degenerate problems: duplicated and redundant rows, zero rows, badly scaled
//! rows, and problems with only some of the blocks.

use crate::common;

use common::{Blocks, kkt, solve, tableau};
use vfc::optimizer::{BackendKind, Infeasibility, Row, Status};

fn both_optimal(t: &vfc::optimizer::Tableau) -> [vfc::optimizer::Solution; 2] {
    BackendKind::ALL.map(|kind| {
        let sol = solve(t, kind);
        assert!(sol.status.is_optimal(), "{kind}: {:?}", sol.status);
        if kind == BackendKind::Dense {
            assert!(kkt(t, &sol).worst() < 1e-8, "{:?}", kkt(t, &sol));
        }
        sol
    })
}

/// min |x - (2, 2)|^2 s.t. x0 + x1 <= 1 (optimum (0.5, 0.5), objective 4.5).
fn base(ax: &[&[f64]], b: &[f64]) -> vfc::optimizer::Tableau {
    tableau(Blocks {
        n: 2,
        cx: &[&[1.0, 0.0], &[0.0, 1.0]],
        d: &[2.0, 2.0],
        ax,
        b,
        ..Blocks::default()
    })
}

fn assert_half(sol: &vfc::optimizer::Solution) {
    assert!(
        (sol.x[0] - 0.5).abs() < 1e-7 && (sol.x[1] - 0.5).abs() < 1e-7,
        "x = {}",
        sol.x
    );
    assert!(
        (sol.objective - 4.5).abs() < 1e-6,
        "objective {}",
        sol.objective
    );
}

#[test]
fn duplicated_rows() {
    let t = base(&[&[1.0, 1.0], &[1.0, 1.0], &[1.0, 1.0]], &[1.0, 1.0, 1.0]);
    both_optimal(&t).iter().for_each(assert_half);
}

#[test]
fn redundant_but_consistent_equalities() {
    let t = tableau(Blocks {
        n: 3,
        cx: &[&[1.0, 0.0, 0.0], &[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0]],
        d: &[1.0, 1.0, 1.0],
        ex: &[&[1.0, 1.0, 0.0], &[2.0, 2.0, 0.0], &[1.0, 1.0, 0.0]],
        f: &[0.0, 0.0, 0.0],
        ..Blocks::default()
    });
    for sol in both_optimal(&t) {
        assert!((sol.x[0] + sol.x[1]).abs() < 1e-8);
        assert!((sol.x[2] - 1.0).abs() < 1e-7);
    }
}

#[test]
fn zero_row_with_nonnegative_bound_is_ignored() {
    let t = base(&[&[1.0, 1.0], &[0.0, 0.0]], &[1.0, 0.0]);
    both_optimal(&t).iter().for_each(assert_half);
}

#[test]
fn zero_row_with_negative_bound_is_infeasible() {
    let t = base(&[&[1.0, 1.0], &[0.0, 0.0]], &[1.0, -0.5]);
    for kind in BackendKind::ALL {
        let sol = solve(&t, kind);
        assert_eq!(
            sol.status,
            Status::Infeasible(Infeasibility::Inequality),
            "{kind}"
        );
        assert!(sol.x.iter().all(|v| *v == 0.0), "{kind}: hold still");
        assert!(
            sol.conflict.contains(&Row::Inequality(1)),
            "{kind}: {:?}",
            sol.conflict
        );
    }
}

#[test]
fn rows_scaled_by_1e4_and_1e_minus_4() {
    for scale in [1e4, 1e-4] {
        let t = base(&[&[scale, scale], &[-scale, 0.0]], &[scale, 10.0 * scale]);
        both_optimal(&t).iter().for_each(assert_half);
        // The objective scaled too: same minimiser.
        let t = tableau(Blocks {
            n: 2,
            cx: &[&[scale, 0.0], &[0.0, scale]],
            d: &[2.0 * scale, 2.0 * scale],
            ax: &[&[1.0, 1.0]],
            b: &[1.0],
            ..Blocks::default()
        });
        // Clarabel's tolerances are partly absolute, so an objective of 1e-8 is
        // solved less precisely by it; the dense method is scale invariant.
        let [dense, clarabel] = both_optimal(&t);
        assert!(
            (dense.x[0] - 0.5).abs() < 1e-7,
            "scale {scale}: x = {}",
            dense.x
        );
        assert!(
            (clarabel.x[0] - 0.5).abs() < 1e-4,
            "scale {scale}: x = {}",
            clarabel.x
        );
    }
}

#[test]
fn objective_only() {
    let t = tableau(Blocks {
        n: 3,
        cx: &[&[1.0, 2.0, 0.0], &[0.0, 1.0, 1.0]],
        d: &[3.0, 2.0],
        ..Blocks::default()
    });
    for sol in both_optimal(&t) {
        assert!(
            sol.objective < 1e-12,
            "rank-deficient target is reachable exactly"
        );
        // Minimum norm among the minimisers: x is orthogonal to the null space (2, -1, 1).
        let along = 2.0 * sol.x[0] - sol.x[1] + sol.x[2];
        assert!(along.abs() < 1e-6, "x = {}", sol.x);
    }
}

#[test]
fn equalities_only_and_no_objective_rows() {
    let t = tableau(Blocks {
        n: 2,
        ex: &[&[1.0, 1.0]],
        f: &[2.0],
        ..Blocks::default()
    });
    for sol in both_optimal(&t) {
        // The damping alone picks the minimum-norm point of the line.
        assert!(
            (sol.x[0] - 1.0).abs() < 1e-7 && (sol.x[1] - 1.0).abs() < 1e-7,
            "x = {}",
            sol.x
        );
    }
    let t = tableau(Blocks {
        n: 2,
        ax: &[&[-1.0, 0.0]],
        b: &[-3.0],
        ..Blocks::default()
    });
    for sol in both_optimal(&t) {
        assert!(
            (sol.x[0] - 3.0).abs() < 1e-7 && sol.x[1].abs() < 1e-7,
            "x = {}",
            sol.x
        );
    }
}

#[test]
fn empty_tableau_holds_still() {
    let t = tableau(Blocks {
        n: 3,
        ..Blocks::default()
    });
    for kind in BackendKind::ALL {
        let sol = solve(&t, kind);
        assert_eq!(sol.status, Status::Empty);
        assert!(sol.x.iter().all(|v| *v == 0.0));
    }
}

/// A problem without objective rows but with slack costs, solved twice on the
/// same solver: `H` is built afresh (a stale buffer of the slack costs once
/// entered the joints' block, and the second answer came out wrong).
#[test]
fn a_solver_reused_without_objective_rows_builds_h_afresh() {
    use vfc::optimizer::{Reservation, Solution};
    let build = || {
        let size = Reservation::new(0, 1, 1, 2);
        let mut t = vfc::optimizer::Tableau::new(3);
        t.reserve(size);
        t.allocate();
        t.reset_indices();
        let mut p = t.piece(size).unwrap();
        p.cs()[(0, 0)] = 3.0;
        p.cs()[(1, 1)] = 0.5;
        p.ax()[(0, 1)] = 1.0;
        p.as_()[(0, 0)] = -1.0;
        p.b()[0] = -1.0;
        p.ex()[(0, 2)] = 1.0;
        p.es()[(0, 1)] = 1.0;
        p.f()[0] = 0.5;
        t
    };
    let (first, second) = (build(), build());
    let mut reused = BackendKind::Dense.build();
    let mut out = Solution::new(3, 2, 1, 1);
    reused.resize(first.dims());
    reused.solve(&first, &mut out);
    reused.resize(second.dims());
    reused.solve(&second, &mut out);
    let fresh = common::solve(&second, BackendKind::Dense);
    assert!(out.status.is_optimal() && fresh.status.is_optimal());
    assert!(
        (&out.x - &fresh.x).amax() < 1e-12,
        "{} vs {}",
        out.x,
        fresh.x
    );
    assert!(
        (&out.multipliers.inequality - &fresh.multipliers.inequality).amax() < 1e-12,
        "{:?} vs {:?}",
        out.multipliers,
        fresh.multipliers
    );
    assert!(common::kkt(&second, &fresh).worst() < 1e-9);
}

/// A degenerate vertex where a slack bound depends on the working set with
/// weights of about 1e5 (the slack enters one row with a coefficient of
/// 4.4e-5): the bound is met to rounding there and set aside, and the
/// iterate recomputed from the working set missed its equalities by 1e-11,
/// which those weights turned into the slack bound broken by 1.7e-6 at an
/// "optimal" end. (An optimise stage of a random hierarchy, kept in
/// `fixtures/problems/degenerate_slack_bound.json`.) One step of iterative
/// refinement on the working set brings the misses to rounding.
#[test]
fn a_slack_bound_met_at_an_ill_conditioned_vertex_holds_at_the_end() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/fixtures/problems/degenerate_slack_bound.json"
    ))
    .unwrap();
    let t = vfc::optimizer::problem::parse(&text).unwrap();
    let sol = solve(&t, BackendKind::Dense);
    assert!(sol.status.is_optimal(), "{:?}", sol.status);
    let over = sol.s[0] - t.us[0];
    assert!(over < 1e-10, "s = {} is {over:e} above its limit", sol.s[0]);
    let k = kkt(&t, &sol);
    assert!(k.worst() < 1e-9, "{k:?}");
}
