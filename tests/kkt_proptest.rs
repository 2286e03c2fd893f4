//! Random feasible problems of many shapes: the dense answer satisfies the KKT
//! conditions of the seed's problem, and both backends reach the same objective.

mod common;

use common::{Shape, kkt, random_feasible, relative_gap, solve};
use proptest::prelude::*;
use vfc::optimizer::BackendKind;

fn shapes() -> impl Strategy<Value = Shape> {
    (1usize..9, 0usize..4, 0usize..12, 0usize..20, 0usize..4).prop_map(
        |(n, ns, objective, inequality, equality)| Shape {
            n,
            ns,
            objective,
            inequality,
            equality: equality.min(n + ns),
        },
    )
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
        prop_assert!(clarabel.status.is_optimal(), "clarabel {:?} on {:?}", clarabel.status, shape);
        // The exact method is never worse than the reference by more than 1e-6,
        // and the interior-point reference, which stops slightly inside the
        // feasible set, is within 1e-4 of it (its accuracy drops when the objective
        // leaves joints to the damping alone).
        let gap = relative_gap(&t, dense.objective, clarabel.objective);
        let worse = relative_gap(&t, dense.objective.max(clarabel.objective), clarabel.objective);
        prop_assert!(worse < 1e-6, "dense worse by {worse:e}: {} vs {} on {:?}", dense.objective, clarabel.objective, shape);
        prop_assert!(gap < 1e-4, "gap {gap:e}: dense {} clarabel {} on {:?}", dense.objective, clarabel.objective, shape);
    }
}

#[test]
fn rank_deficient_seven_joint_problems_are_never_called_infeasible() {
    // The anchor reports about 12% of these as "inequalities contradictory".
    let suite = vfc::cli::bench::scenarios::cisst7("cisst7", 2000, false, false, 42);
    let mut opt = vfc::optimizer::ControlOptimizer::new(7, BackendKind::Dense);
    for inst in &suite.instances {
        inst.fill(&mut opt);
        let sol = opt.solve().clone();
        assert!(sol.status.is_optimal(), "{:?}", sol.status);
        assert!(kkt(opt.tableau(), &sol).worst() < 1e-8);
    }
}
