//! Joint bounds `Lx <= x <= Ux` in the tableau: the dense answer satisfies the
//! KKT conditions with bound multipliers and agrees with Clarabel on random
//! problems mixing rows and bounds (degenerate vertices included), a bound is
//! the row it replaces, crossed bounds are an infeasibility naming both, and
//! the JSON form reads and writes `Lx`/`Ux`.

use crate::common;

use common::{Blocks, Shape, kkt, random_bounded, relative_gap, solve, tableau};
use proptest::prelude::*;
use vfc::optimizer::problem::{Problem, parse};
use vfc::optimizer::{BackendKind, Block, ControlOptimizer, Row, Status};

fn shapes() -> impl Strategy<Value = Shape> {
    (1..9usize, 0..4usize, 0..12usize, 0..16usize, 0..3usize).prop_map(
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

    /// A third of the bounds pass through the point every row also holds at,
    /// so bounds and rows meet at degenerate vertices.
    #[test]
    fn rows_and_bounds_satisfy_kkt_and_match_clarabel(shape in shapes(), seed in any::<u64>()) {
        let t = random_bounded(shape, seed, 0.3);
        let dense = solve(&t, BackendKind::Dense);
        if dense.status == Status::Empty {
            // No rows and, as drawn, no finite bound or slack limit.
            prop_assert_eq!(shape.objective + shape.inequality + shape.equality, 0);
            let finite = t.lx.iter().chain(t.ux.iter()).chain(t.ls.iter()).chain(t.us.iter());
            prop_assert!(finite.copied().all(f64::is_infinite));
            return Ok(());
        }
        prop_assert!(dense.status.is_optimal(), "dense {:?} on {:?}", dense.status, shape);
        let k = kkt(&t, &dense);
        prop_assert!(k.worst() < 1e-8, "{:?} on {:?}", k, shape);
        let clarabel = solve(&t, BackendKind::Clarabel);
        if clarabel.status.is_optimal() {
            let worse = relative_gap(&t, dense.objective.max(clarabel.objective), clarabel.objective);
            prop_assert!(worse < 1e-6, "dense {} clarabel {} on {:?}", dense.objective, clarabel.objective, shape);
            let kc = kkt(&t, &clarabel);
            prop_assert!(kc.primal < 1e-6 && kc.stationarity < 1e-4, "clarabel {:?}", kc);
        }
    }
}

/// `min (x0 - 2)^2 + (x1 + 1)^2` under `x0 <= 1` and `x1 >= 0`, written once as
/// bounds and once as rows: the same answer, and each bound's multiplier is
/// the row's (`2 (2 - 1) = 2` and `2 (0 + 1) = 2`).
#[test]
fn a_bound_is_the_row_it_replaces() {
    let rows = tableau(Blocks {
        n: 2,
        ns: 0,
        cx: &[&[1.0, 0.0], &[0.0, 1.0]],
        d: &[2.0, -1.0],
        cs: &[],
        ax: &[&[1.0, 0.0], &[0.0, -1.0]],
        as_: &[],
        b: &[1.0, 0.0],
        ex: &[],
        es: &[],
        f: &[],
        ls: &[],
        us: &[],
    });
    let mut bounds = tableau(Blocks {
        ax: &[],
        b: &[],
        ..blocks_of_objective()
    });
    bounds.ux[0] = 1.0;
    bounds.lx[1] = 0.0;
    for kind in [BackendKind::Dense, BackendKind::Clarabel] {
        let (r, b) = (solve(&rows, kind), solve(&bounds, kind));
        assert!(r.status.is_optimal() && b.status.is_optimal(), "{kind:?}");
        assert!((&r.x - &b.x).amax() < 1e-7, "{kind:?}: {} vs {}", r.x, b.x);
        assert!(
            (b.x[0] - 1.0).abs() < 1e-7 && b.x[1].abs() < 1e-7,
            "{}",
            b.x
        );
        let m = &b.multipliers;
        assert!((m.upper[0] - r.multipliers.inequality[0]).abs() < 1e-6);
        assert!((m.lower[1] - r.multipliers.inequality[1]).abs() < 1e-6);
        assert!((m.upper[0] - 2.0).abs() < 1e-6 && (m.lower[1] - 2.0).abs() < 1e-6);
        assert!(m.lower[0].abs() < 1e-9 && m.upper[1].abs() < 1e-9);
        assert!(kkt(&bounds, &b).worst() < 1e-6);
    }
}

fn blocks_of_objective() -> Blocks<'static> {
    Blocks {
        n: 2,
        ns: 0,
        cx: &[&[1.0, 0.0], &[0.0, 1.0]],
        d: &[2.0, -1.0],
        cs: &[],
        ax: &[],
        as_: &[],
        b: &[],
        ex: &[],
        es: &[],
        f: &[],
        ls: &[],
        us: &[],
    }
}

/// Bounds alone (no rows) are a problem to solve, not an empty tableau.
#[test]
fn bounds_alone_are_solved() {
    let mut t = tableau(Blocks {
        d: &[],
        cx: &[],
        ..blocks_of_objective()
    });
    t.lx[0] = 0.5;
    let s = solve(&t, BackendKind::Dense);
    assert!(s.status.is_optimal(), "{:?}", s.status);
    assert!((s.x[0] - 0.5).abs() < 1e-12);
}

#[test]
fn crossed_bounds_are_an_infeasibility_naming_both() {
    let mut t = tableau(blocks_of_objective());
    t.lx[1] = 0.2;
    t.ux[1] = 0.1;
    for kind in [BackendKind::Dense, BackendKind::Clarabel] {
        let s = solve(&t, kind);
        assert!(matches!(s.status, Status::Infeasible(_)), "{:?}", s.status);
        assert_eq!(s.conflict, [Row::Lower(1), Row::Upper(1)]);
        assert!(s.x.iter().all(|v| *v == 0.0));
    }
}

#[test]
fn a_nan_bound_is_malformed_at_its_block_and_joint() {
    let mut t = tableau(blocks_of_objective());
    t.ux[1] = f64::NAN;
    let s = solve(&t, BackendKind::Dense);
    match s.status {
        Status::Malformed(m) => assert_eq!((m.block, m.row), (Block::Ux, 1)),
        other => panic!("{other:?}"),
    }
}

/// `Lx`/`Ux` in the JSON form: read with `null` as infinite, written back the
/// same, left out when every joint is unbounded (old files and dumps keep
/// their form), and a wrong length names `n`.
#[test]
fn the_json_form_reads_and_writes_joint_bounds() {
    let text = r#"{"n": 2, "ns": 0, "Cx": [[1, 0], [0, 1]], "d": [2, -1],
                   "Lx": [null, 0], "Ux": [1, null]}"#;
    let t = parse(text).unwrap();
    assert_eq!((t.lx[0], t.lx[1]), (f64::NEG_INFINITY, 0.0));
    assert_eq!((t.ux[0], t.ux[1]), (1.0, f64::INFINITY));
    let json = Problem::of(&t).to_json();
    assert_eq!(json["Lx"], serde_json::json!([null, 0.0]));
    assert_eq!(json["Ux"], serde_json::json!([1.0, null]));
    assert_eq!(parse(&json.to_string()).unwrap().lx, t.lx);
    let s = solve(&t, BackendKind::Dense);
    assert!((s.x[0] - 1.0).abs() < 1e-9 && s.x[1].abs() < 1e-9);

    let plain = parse(r#"{"n": 2, "ns": 0, "Cx": [[1, 0], [0, 1]], "d": [2, -1]}"#).unwrap();
    assert!(plain.lx.iter().all(|v| *v == f64::NEG_INFINITY));
    let json = Problem::of(&plain).to_json();
    assert!(json.get("Lx").is_none() && json.get("Ux").is_none());

    let err = parse(r#"{"n": 2, "ns": 0, "Lx": [0]}"#).unwrap_err();
    assert_eq!(err.block.as_deref(), Some("Lx"));
    assert!(err.message.contains("(n = 2)"), "{}", err.message);
}

/// A sequence of nearby problems whose answers sit on bounds: each warm solve
/// gives the cold answer and needs no more working-set changes than it.
#[test]
fn warm_starts_keep_the_bound_set() {
    let mut warm = ControlOptimizer::new(7, BackendKind::Dense);
    for k in 0..20 {
        let shape = Shape {
            n: 7,
            ns: 0,
            objective: 7,
            inequality: 6,
            equality: 0,
        };
        let mut t = random_bounded(shape, 11, 0.0);
        // The same structure and bounds, a moving target.
        for v in t.d.iter_mut() {
            *v += 0.01 * k as f64;
        }
        warm.load(&t).unwrap();
        let w = warm.solve().clone();
        let cold = solve(&t, BackendKind::Dense);
        assert!(w.status.is_optimal() && cold.status.is_optimal());
        assert!((&w.x - &cold.x).amax() < 1e-9, "cycle {k}");
        assert!(
            w.iterations <= cold.iterations,
            "cycle {k}: {} > {}",
            w.iterations,
            cold.iterations
        );
        let active = (0..7).filter(|&i| w.multipliers.lower[i] + w.multipliers.upper[i] > 0.0);
        assert!(active.count() > 0, "cycle {k}: no bound active");
    }
}

/// The scans for violated bounds visit only the blocks that have finite
/// bounds: bounded slacks beside free joints, and bounded joints beside free
/// slacks, both still bind. `min (x0 - 2)^2 + (x1 - 2)^2 + s^2` with the row
/// `x0 + x1 - s <= 1`: at the free optimum `x0 = x1 = s = 1`; the slack is
/// capped at `0.5`, or the joint `x0` at `0.25`.
#[test]
fn bounds_of_one_block_bind_beside_an_unbounded_block() {
    let t = |ls: f64, us: f64| {
        tableau(Blocks {
            n: 2,
            ns: 1,
            cx: &[&[1.0, 0.0], &[0.0, 1.0]],
            d: &[2.0, 2.0],
            cs: &[&[1.0]],
            ax: &[&[1.0, 1.0]],
            as_: &[&[-1.0]],
            b: &[1.0],
            ex: &[],
            es: &[],
            f: &[],
            ls: &[ls],
            us: &[us],
        })
    };
    let slack_capped = t(0.0, 0.5);
    let mut joint_capped = t(f64::NEG_INFINITY, f64::INFINITY);
    joint_capped.ux[0] = 0.25;
    for kind in [BackendKind::Dense, BackendKind::Clarabel] {
        let s = solve(&slack_capped, kind);
        assert!(s.status.is_optimal(), "{kind}: {:?}", s.status);
        assert!((s.s[0] - 0.5).abs() < 1e-6, "{kind}: s = {}", s.s[0]);
        assert!(s.multipliers.slack_upper[0] > 0.0, "{kind}");
        let s = solve(&joint_capped, kind);
        assert!(s.status.is_optimal(), "{kind}: {:?}", s.status);
        assert!((s.x[0] - 0.25).abs() < 1e-6, "{kind}: x0 = {}", s.x[0]);
        assert!(s.multipliers.upper[0] > 0.0, "{kind}");
    }
}
