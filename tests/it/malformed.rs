//! Malformed input names the block and row and never panics.

use crate::common;

use proptest::prelude::*;
use vfc::optimizer::problem::{self, ProblemError};
use vfc::optimizer::{BackendKind, Block, Defect, Status};

/// The report of every backend, which must be the same: the dense backend
/// checks the entries in its own pass over them, the optimizer before
/// Clarabel.
fn malformed(t: &vfc::optimizer::Tableau) -> vfc::optimizer::Malformed {
    let mut reports = BackendKind::ALL.iter().map(|&kind| {
        let sol = common::solve(t, kind);
        let Status::Malformed(m) = sol.status else {
            panic!("{kind}: expected malformed, got {:?}", sol.status);
        };
        assert!(sol.x.iter().all(|v| *v == 0.0) && sol.conflict.is_empty());
        m
    });
    let first = reports.next().unwrap();
    for other in reports {
        assert_eq!(other, first);
    }
    first
}

/// A bad entry is reported before anything else wrong with the tableau
/// (crossed joint bounds, crossed slack limits), and in a solve level by
/// level as in a single one.
#[test]
fn a_bad_entry_is_reported_first() {
    let mut t = common::anchor();
    t.ax[(0, 1)] = f64::NAN;
    t.lx[0] = 1.0;
    t.ux[0] = 0.0;
    let m = malformed(&t);
    assert_eq!((m.block, m.row, m.column), (Block::Ax, 0, Some(1)));
    t.ls[0] = 2.0;
    t.us[0] = 1.0;
    assert_eq!(malformed(&t).block, Block::Ax);

    let mut t = common::anchor();
    t.d[1] = f64::INFINITY;
    let mut opt = vfc::optimizer::ControlOptimizer::new(t.n(), BackendKind::Dense);
    opt.load(&t).unwrap();
    let by_levels = opt.solve_by_levels().clone();
    let single = opt.solve().clone();
    for s in [by_levels, single] {
        let Status::Malformed(m) = s.status else {
            panic!("expected malformed, got {:?}", s.status);
        };
        assert_eq!((m.block, m.row, m.defect), (Block::D, 1, Defect::Infinite));
    }
}

#[test]
fn nan_and_inf_entries_name_block_row_and_column() {
    let mut t = common::anchor();
    t.cx[(1, 0)] = f64::NAN;
    let m = malformed(&t);
    assert_eq!(
        (m.block, m.row, m.column, m.defect),
        (Block::Cx, 1, Some(0), Defect::NaN)
    );
    assert_eq!(
        m.to_string(),
        "Cx row 1 column 0: NaN; every entry must be a finite number"
    );

    let mut t = common::anchor();
    t.b[1] = f64::INFINITY;
    let m = malformed(&t);
    assert_eq!((m.block, m.row, m.defect), (Block::B, 1, Defect::Infinite));

    let mut t = common::anchor();
    t.es[(0, 0)] = f64::NEG_INFINITY;
    assert_eq!(malformed(&t).block, Block::Es);
}

#[test]
fn entries_whose_squares_overflow_are_malformed() {
    let mut t = common::anchor();
    t.ax[(1, 1)] = -1e200;
    let m = malformed(&t);
    assert_eq!(
        (m.block, m.row, m.column, m.defect),
        (Block::Ax, 1, Some(1), Defect::TooLarge)
    );
    let mut t = common::anchor();
    t.d[0] = 1e151;
    assert_eq!(malformed(&t).defect, Defect::TooLarge);
    // Large but representable slack limits are fine.
    let mut t = common::anchor();
    t.us[0] = 1e300;
    assert!(common::solve(&t, BackendKind::Dense).status.is_optimal());
}

#[test]
fn crossed_slack_limits_are_malformed() {
    let mut t = common::anchor();
    t.ls[0] = 2.0;
    t.us[0] = 1.0;
    let m = malformed(&t);
    assert_eq!(m.block, Block::Ls);
    assert!(matches!(
        m.defect,
        Defect::BoundsCrossed {
            lower: 2.0,
            upper: 1.0
        }
    ));
}

fn parse_err(text: &str) -> ProblemError {
    problem::parse(text).expect_err("should be malformed")
}

#[test]
fn json_errors_name_the_block_and_row() {
    let e = parse_err(r#"{"n": 2, "ns": 0, "Cx": [[1, 0], [0, 1, 2]], "d": [1, 2]}"#);
    assert_eq!((e.block.as_deref(), e.row), (Some("Cx"), Some(1)));
    assert!(e.to_string().contains("expected 2 entries"), "{e}");

    let e = parse_err(r#"{"n": 1, "ns": 0, "Ax": [[1]], "b": [null]}"#);
    assert_eq!((e.block.as_deref(), e.row), (Some("b"), Some(0)));

    let e = parse_err(r#"{"n": 1, "ns": 0, "Ax": [[1], [2]], "b": [1]}"#);
    assert_eq!(e.block.as_deref(), Some("b"));

    let e = parse_err(r#"{"ns": 0}"#);
    assert_eq!(e.block.as_deref(), Some("n"));

    let e = parse_err(r#"{"n": 1, "ns": 0, "cx": [[1]]}"#);
    assert_eq!(e.block.as_deref(), Some("cx"));
    assert!(e.to_string().contains("unknown key"));

    let e = parse_err(r#"{"n": 1, "ns": 1, "Us": [1, 2]}"#);
    assert_eq!(e.block.as_deref(), Some("Us"));

    let e = parse_err(r#"{"n": -1, "ns": 0}"#);
    assert_eq!(e.block.as_deref(), Some("n"));

    let e = parse_err("{\"n\": 1,");
    assert!(e.to_string().contains("line 1"), "{e}");

    let e = parse_err(r#"{"n": 100000000, "ns": 0}"#);
    assert!(e.to_string().contains("exceeds"), "{e}");
}

proptest! {
    #[test]
    fn random_entries_never_panic(vals in proptest::collection::vec(prop_oneof![Just(f64::NAN), Just(f64::INFINITY), -1e6f64..1e6], 11)) {
        let mut t = common::anchor();
        t.cx[(0, 1)] = vals[0]; t.d[0] = vals[1]; t.cs[(0, 0)] = vals[2];
        t.ax[(1, 0)] = vals[3]; t.as_[(0, 0)] = vals[4]; t.b[0] = vals[5];
        t.ex[(0, 0)] = vals[6]; t.es[(0, 0)] = vals[7]; t.f[0] = vals[8];
        t.ls[0] = vals[9]; t.us[0] = vals[10];
        for kind in BackendKind::ALL {
            let sol = common::solve(&t, kind);
            if !sol.status.is_optimal() {
                prop_assert!(sol.x.iter().chain(sol.s.iter()).all(|v| *v == 0.0));
            }
        }
    }
}
