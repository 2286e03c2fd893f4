//! Random feasible problems of many shapes: the dense answer satisfies the KKT
//! conditions of the seed's problem, and both backends reach the same objective.

use crate::common;

use common::{Shape, kkt, random_feasible, relative_gap, solve};
use proptest::prelude::*;
use vfc::optimizer::BackendKind;

use std::ops::Range;

/// Shapes with sizes drawn from the given ranges (at most `n + ns` equalities).
fn shapes_within(
    n: Range<usize>,
    ns: Range<usize>,
    objective: Range<usize>,
    inequality: Range<usize>,
    equality: Range<usize>,
) -> impl Strategy<Value = Shape> {
    (n, ns, objective, inequality, equality).prop_map(|(n, ns, objective, inequality, equality)| {
        Shape {
            n,
            ns,
            objective,
            inequality,
            equality: equality.min(n + ns),
        }
    })
}

fn shapes() -> impl Strategy<Value = Shape> {
    shapes_within(1..9, 0..4, 0..12, 0..20, 0..4)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, .. ProptestConfig::default() })]

    #[test]
    fn dense_answer_satisfies_kkt_and_matches_clarabel(shape in shapes(), seed in any::<u64>()) {
        let t = random_feasible(shape, seed);
        let dense = solve(&t, BackendKind::Dense);
        if dense.status == vfc::optimizer::Status::Empty {
            // Nothing to solve: no rows and no slack limits; the command is zero.
            prop_assert_eq!(shape.objective + shape.inequality + shape.equality, 0);
            prop_assert!(dense.x.iter().all(|v| *v == 0.0));
            return Ok(());
        }
        prop_assert!(dense.status.is_optimal(), "dense {:?} on {:?}", dense.status, shape);
        let k = kkt(&t, &dense);
        prop_assert!(k.worst() < 1e-8, "{:?} on {:?}", k, shape);

        let clarabel = solve(&t, BackendKind::Clarabel);
        if !clarabel.status.is_optimal() {
            // About one problem in 50 000 defeats the interior-point reference even
            // after its retries; `reference_solves_almost_all` bounds that rate.
            prop_assert!(!matches!(clarabel.status, vfc::optimizer::Status::Infeasible(_)), "clarabel calls a feasible problem infeasible");
            return Ok(());
        }
        // The exact method is never worse than the reference by more than 1e-6.
        let worse = relative_gap(&t, dense.objective.max(clarabel.objective), clarabel.objective);
        prop_assert!(worse < 1e-6, "dense worse by {worse:e}: {} vs {} on {:?}", dense.objective, clarabel.objective, shape);
        // The interior-point reference, which stops slightly inside the feasible set,
        // is within 1e-4 of it. Without objective rows but with slack costs, the
        // joints are steered by the damping alone (1e-9 of the slack cost), below
        // Clarabel's own static regularisation (1e-8), so there the reference
        // solves a visibly different problem and only the check above applies.
        if shape.objective > 0 || shape.ns == 0 {
            let gap = relative_gap(&t, dense.objective, clarabel.objective);
            prop_assert!(gap < 1e-4, "gap {gap:e}: dense {} clarabel {} on {:?}", dense.objective, clarabel.objective, shape);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, .. ProptestConfig::default() })]

    /// Degenerate vertices (a fifth of the rows through one point) are solved to
    /// a looser 1e-6: where several nearly dependent rows meet, the vertex is only
    /// known to the conditioning of the rows that define it (multipliers of 1e5
    /// occur), and the method may stop at a neighbouring vertex that misses a
    /// dependent row by about 1e-7. The answer is never worse than the reference
    /// by more than 1e-6.
    #[test]
    fn degenerate_vertices_are_solved_to_1e_6(shape in shapes(), seed in any::<u64>()) {
        let t = common::random_feasible_with(shape, seed, 0.2);
        let dense = solve(&t, BackendKind::Dense);
        if dense.status == vfc::optimizer::Status::Empty {
            return Ok(());
        }
        prop_assert!(dense.status.is_optimal(), "dense {:?} on {:?}", dense.status, shape);
        let k = kkt(&t, &dense);
        prop_assert!(k.worst() < 1e-6, "{:?} on {:?}", k, shape);
        let clarabel = solve(&t, BackendKind::Clarabel);
        if clarabel.status.is_optimal() {
            let worse = relative_gap(&t, dense.objective.max(clarabel.objective), clarabel.objective);
            prop_assert!(worse < 1e-6, "dense worse by {worse:e} on {:?}", shape);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, .. ProptestConfig::default() })]

    /// Slacks whose row entries are scaled down by up to 1e-5, at degenerate
    /// vertices with some slack limits through the feasible point: a limit
    /// then depends on the working set with weights up to 1e5, and the
    /// iterate's rounding, times those weights, must not break it (it once
    /// broke one by 1.7e-6: `fixtures/problems/degenerate_slack_bound.json`).
    /// What a controller relies on is checked: at an optimal end every slack
    /// limit holds to `1e-9 (1 + |limit|)` and every row to 1e-6.
    ///
    /// Over 400 000 of these problems, one ends in `NumericalFailure` (rows
    /// set aside at a degenerate vertex were missed, see
    /// `set_aside_rows_hold`: `(n, ns, objective rows, inequalities)` =
    /// `(2, 3, 9, 14)`, seed 13733374104614831464 of
    /// `common::random_badly_scaled(shape, seed, 0.3)`), and that end holds
    /// still. With the dependence threshold at 1e-10 instead of 1e-13, 15
    /// were called infeasible (`(1, 2, 0, 16)`, 9907056451231002692) and 6
    /// ended with multipliers off by more than 1e-5, all with joints steered
    /// by the damping alone. Clarabel is no reference here: its rows are met
    /// to about 1e-8, which weights of 1e5 turn into room that it takes.
    #[test]
    fn badly_scaled_slacks_keep_their_limits(shape in shapes_within(1..9, 1..4, 0..12, 0..20, 0..4), seed in any::<u64>()) {
        let t = common::random_badly_scaled(shape, seed, 0.3);
        let dense = solve(&t, BackendKind::Dense);
        if !dense.status.is_optimal() {
            return Ok(());
        }
        for (j, &s) in dense.s.iter().enumerate() {
            let (lo, up) = (t.ls[j], t.us[j]);
            prop_assert!(s >= lo - 1e-9 * (1.0 + lo.abs()), "s{j} = {s} below {lo} on {:?}", shape);
            prop_assert!(s <= up + 1e-9 * (1.0 + up.abs()), "s{j} = {s} above {up} on {:?}", shape);
        }
        let k = kkt(&t, &dense);
        prop_assert!(k.primal < 1e-6, "{:?} on {:?}", k, shape);
    }
}

/// Shapes up to the `large` benchmark's, where a violation sweep is expensive and
/// the solver prices a short candidate list between sweeps.
fn large_shapes() -> impl Strategy<Value = Shape> {
    shapes_within(16..48, 0..7, 10..48, 40..140, 0..8)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, .. ProptestConfig::default() })]

    #[test]
    fn large_problems_satisfy_kkt_and_match_clarabel(shape in large_shapes(), seed in any::<u64>()) {
        let t = random_feasible(shape, seed);
        let dense = solve(&t, BackendKind::Dense);
        prop_assert!(dense.status.is_optimal(), "dense {:?} on {:?}", dense.status, shape);
        let k = kkt(&t, &dense);
        prop_assert!(k.worst() < 1e-8, "{:?} on {:?}", k, shape);
        let clarabel = solve(&t, BackendKind::Clarabel);
        if clarabel.status.is_optimal() {
            let gap = relative_gap(&t, dense.objective, clarabel.objective);
            prop_assert!(gap < 1e-6, "gap {gap:e}: dense {} clarabel {} on {:?}", dense.objective, clarabel.objective, shape);
        }
    }
}

#[test]
fn reference_solves_almost_all() {
    let mut solved = 0;
    let total = 2000;
    for k in 0..total {
        let shape = Shape {
            n: 1 + k % 8,
            ns: k % 4,
            objective: k % 11,
            inequality: (k * 7) % 19,
            equality: (k % 4).min(1 + k % 8),
        };
        let t = random_feasible(shape, 1000 + k as u64);
        let sol = solve(&t, BackendKind::Clarabel);
        // A shape with no rows at all is `Empty`, which is the right answer.
        solved +=
            usize::from(sol.status.is_optimal() || sol.status == vfc::optimizer::Status::Empty);
        if sol.status.is_optimal() {
            let dense = solve(&t, BackendKind::Dense);
            assert!(dense.status.is_optimal());
            assert!(relative_gap(&t, dense.objective.max(sol.objective), sol.objective) < 1e-6);
        }
    }
    assert!(
        solved as f64 >= 0.999 * total as f64,
        "clarabel solved {solved} of {total}"
    );
}

/// The badly scaled problems that the dependence threshold of 1e-10 called
/// infeasible (`badly_scaled_slacks_keep_their_limits`), and the one whose
/// rows set aside at a degenerate vertex were missed by 0.7 at an "optimal"
/// end until such ends became `NumericalFailure`.
#[test]
fn badly_scaled_problems_found_by_the_proptest() {
    let solved = |(n, ns, objective, inequality): (usize, usize, usize, usize), seed: u64| {
        let shape = Shape {
            n,
            ns,
            objective,
            inequality,
            equality: 0,
        };
        let t = common::random_badly_scaled(shape, seed, 0.3);
        let dense = solve(&t, BackendKind::Dense);
        (dense.status, kkt(&t, &dense))
    };
    for (shape, seed) in [
        ((1, 2, 0, 16), 9907056451231002692),
        ((4, 1, 1, 15), 11013741720763214991),
    ] {
        let (status, k) = solved(shape, seed);
        assert!(status.is_optimal(), "{status:?} on {shape:?}");
        assert!(k.worst() < 1e-6, "{k:?} on {shape:?}");
    }
    let (status, _) = solved((2, 3, 9, 14), 13733374104614831464);
    assert_eq!(status, vfc::optimizer::Status::NumericalFailure);
}
