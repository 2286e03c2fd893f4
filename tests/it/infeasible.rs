//! Each kind of infeasibility gives its status, the hold-still command and the
//! rows in conflict.

use crate::common;

use common::{Blocks, solve, tableau};
use vfc::optimizer::{BackendKind, Infeasibility, Row, Status};

fn check(t: &vfc::optimizer::Tableau, kind_expected: Infeasibility, rows: &[Row]) {
    for kind in BackendKind::ALL {
        let sol = solve(t, kind);
        assert_eq!(
            sol.status,
            Status::Infeasible(kind_expected),
            "{kind}: {:?}",
            sol.conflict
        );
        assert!(
            sol.x.iter().chain(sol.s.iter()).all(|v| *v == 0.0),
            "{kind}: hold still"
        );
        for r in rows {
            assert!(
                sol.conflict.contains(r),
                "{kind}: {r:?} missing from {:?}",
                sol.conflict
            );
        }
    }
}

#[test]
fn contradictory_equalities() {
    let t = tableau(Blocks {
        n: 2,
        cx: &[&[1.0, 0.0]],
        d: &[1.0],
        ex: &[&[1.0, 1.0], &[2.0, 2.0], &[0.0, 1.0]],
        f: &[1.0, 3.0, 0.0],
        ..Blocks::default()
    });
    check(
        &t,
        Infeasibility::Equality,
        &[Row::Equality(0), Row::Equality(1)],
    );
}

#[test]
fn contradictory_inequalities() {
    // x0 <= -1 and x0 >= 1, plus an unrelated row.
    let t = tableau(Blocks {
        n: 2,
        cx: &[&[1.0, 0.0], &[0.0, 1.0]],
        d: &[0.0, 0.0],
        ax: &[&[0.0, 1.0], &[1.0, 0.0], &[-1.0, 0.0]],
        b: &[5.0, -1.0, -1.0],
        ..Blocks::default()
    });
    check(
        &t,
        Infeasibility::Inequality,
        &[Row::Inequality(1), Row::Inequality(2)],
    );
}

#[test]
fn equalities_against_inequalities() {
    // x0 = 2 but x0 <= 1.
    let t = tableau(Blocks {
        n: 2,
        cx: &[&[1.0, 0.0]],
        d: &[0.0],
        ax: &[&[1.0, 0.0]],
        b: &[1.0],
        ex: &[&[1.0, 0.0]],
        f: &[2.0],
        ..Blocks::default()
    });
    check(
        &t,
        Infeasibility::Both,
        &[Row::Equality(0), Row::Inequality(0)],
    );
}

#[test]
fn slack_limit_too_small_for_a_soft_constraint() {
    // x0 - s <= -1 with x0 >= 0 and 0 <= s <= 0.5: needs s >= 1.
    let t = tableau(Blocks {
        n: 1,
        ns: 1,
        cx: &[&[1.0]],
        d: &[0.0],
        cs: &[&[1.0]],
        ax: &[&[1.0], &[-1.0]],
        as_: &[&[-1.0], &[0.0]],
        b: &[-1.0, 0.0],
        ls: &[0.0],
        us: &[0.5],
        ..Blocks::default()
    });
    check(
        &t,
        Infeasibility::Inequality,
        &[Row::Inequality(0), Row::SlackUpper(0)],
    );
}
