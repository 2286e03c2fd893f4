//! The seed's own unit test, in our `<=` form: x = (-1, 2), s = 0.5, objective 5.

use crate::common;

use vfc::optimizer::{BackendKind, problem};

#[test]
fn anchor_problem_on_both_backends() {
    let t = common::anchor();
    for kind in BackendKind::ALL {
        let sol = common::solve(&t, kind);
        assert!(sol.status.is_optimal(), "{kind}: {:?}", sol.status);
        assert!((sol.x[0] + 1.0).abs() < 1e-7, "{kind}: x = {}", sol.x);
        assert!((sol.x[1] - 2.0).abs() < 1e-7, "{kind}: x = {}", sol.x);
        assert!((sol.s[0] - 0.5).abs() < 1e-7, "{kind}: s = {}", sol.s);
        assert!(
            (sol.objective - 5.0).abs() < 1e-7,
            "{kind}: {}",
            sol.objective
        );
        assert!(
            common::kkt(&t, &sol).worst() < 1e-8,
            "{kind}: {:?}",
            common::kkt(&t, &sol)
        );
    }
}

#[test]
fn anchor_problem_from_json_matches_the_library_tableau() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/fixtures/problems/anchor.json"
    ))
    .unwrap();
    let parsed = problem::parse(&text).unwrap();
    let built = common::anchor();
    assert_eq!(parsed.cx, built.cx);
    assert_eq!(parsed.as_, built.as_);
    assert_eq!(parsed.es, built.es);
    assert_eq!(parsed.ls[0], f64::NEG_INFINITY);
    assert_eq!(parsed.us[0], 1.0);
    // The dump form parses back to the same tableau.
    let again = problem::parse(&problem::Problem::of(&parsed).to_string()).unwrap();
    assert_eq!(again.b, parsed.b);
    assert_eq!(again.ls[0], f64::NEG_INFINITY);
}
