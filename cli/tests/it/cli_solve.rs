//! `vfc solve` end to end: output shape and exit codes.

use proptest::prelude::*;
use vfc::optimizer::BackendKind;

/// `vfc args...`, in-process unless it reads standard input; the printed JSON.
fn vfc(args: &[&str], stdin: Option<&str>) -> (i32, serde_json::Value, String) {
    let (code, out, err) = match stdin {
        Some(_) => crate::cli::vfc_process(args, stdin),
        None => crate::cli::vfc(args),
    };
    let value = serde_json::from_str(&out).unwrap_or(serde_json::Value::Null);
    (code, value, err)
}

const ANCHOR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../fixtures/problems/anchor.json"
);

#[test]
fn solves_the_anchor_problem_with_both_backends() {
    for backend in ["dense", "clarabel"] {
        let (code, v, _) = vfc(&["solve", ANCHOR, "--backend", backend], None);
        assert_eq!(code, 0);
        assert_eq!(v["status"], "optimal");
        let x: Vec<f64> = serde_json::from_value(v["x"].clone()).unwrap();
        assert!((x[0] + 1.0).abs() < 1e-7 && (x[1] - 2.0).abs() < 1e-7);
        assert!((v["s"][0].as_f64().unwrap() - 0.5).abs() < 1e-7);
        assert!((v["objective"].as_f64().unwrap() - 5.0).abs() < 1e-7);
        assert!(v["iterations"].as_u64().is_some());
    }
}

#[test]
fn infeasible_is_exit_zero_with_detail() {
    let text = r#"{"n": 1, "ns": 0, "Ex": [[1], [1]], "f": [1, 2]}"#;
    let (code, v, _) = vfc(&["solve", "-"], Some(text));
    assert_eq!(code, 0);
    assert_eq!(v["status"], "infeasible");
    assert_eq!(v["infeasible"], "equality");
    assert_eq!(v["x"][0], 0.0);
}

#[test]
fn malformed_is_exit_one_and_io_error_exit_two() {
    let (code, v, _) = vfc(
        &["solve", "-"],
        Some(r#"{"n": 2, "ns": 0, "Cx": [[1]], "d": [1]}"#),
    );
    assert_eq!(code, 1);
    assert_eq!(v["status"], "malformed");
    assert_eq!(v["block"], "Cx");
    assert!(v["error"].as_str().unwrap().contains("expected 2 entries"));

    let (code, _, err) = vfc(&["solve", "/nonexistent/problem.json"], None);
    assert_eq!(code, 2);
    assert!(err.contains("cannot read"));

    let (code, _, _) = vfc(&["solve", ANCHOR, "--backend", "lapack"], None);
    assert_eq!(code, 2);
}

#[test]
fn bench_json_has_the_documented_keys() {
    let (code, out, _) = crate::cli::vfc(&[
        "bench",
        "--json",
        "--instances",
        "20",
        "--cycles",
        "20",
        "--only",
        "cisst7-eq",
    ]);
    assert_eq!(code, 0);
    let rows: Vec<serde_json::Value> = serde_json::from_str(&out).unwrap();
    assert_eq!(rows.len(), 2);
    for r in rows {
        for key in [
            "scenario",
            "backend",
            "median_us",
            "p99_us",
            "optimal_rate",
            "max_objective_gap",
            "allocs_per_cycle",
        ] {
            assert!(r.get(key).is_some(), "missing {key}");
        }
        assert_eq!(r["optimal_rate"], 1.0);
        if r["backend"] == "dense" {
            assert_eq!(r["allocs_per_cycle"], 0.0);
        }
    }
}

#[test]
fn robot_prints_the_chain_pose_and_jacobian() {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../fixtures/robots/panda.urdf");
    let (code, v, _) = vfc(&["robot", urdf, "--tip", "panda_link8", "--json"], None);
    assert_eq!(code, 0);
    let joints = v["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 7);
    assert_eq!(joints[0]["name"], "panda_joint1");
    assert_eq!(joints[0]["type"], "revolute");
    for key in ["lower", "upper", "velocity"] {
        assert!(joints[0][key].is_number(), "{key}");
    }
    let t: Vec<f64> = serde_json::from_value(v["pose"]["translation"].clone()).unwrap();
    assert!(
        (t[0] - 0.088).abs() < 1e-9 && (t[2] - 0.926).abs() < 1e-9,
        "{t:?}"
    );
    assert_eq!(v["pose"]["rotation"].as_array().unwrap().len(), 3);
    let jac = v["jacobian"].as_array().unwrap();
    assert_eq!(jac.len(), 6);
    assert_eq!(jac[0].as_array().unwrap().len(), 7);

    let (code, v, _) = vfc(
        &[
            "robot",
            urdf,
            "--tip",
            "panda_link8",
            "--q",
            "0,0,0,-1.5708,0,1.5708,0",
            "--json",
        ],
        None,
    );
    assert_eq!(code, 0);
    assert!((v["pose"]["translation"][0].as_f64().unwrap() - 0.5545).abs() < 1e-3);

    let (code, _, err) = vfc(&["robot", urdf, "--q", "1,2"], None);
    assert_eq!(code, 2);
    assert!(err.contains("7 joints"), "{err}");
    let (code, _, err) = vfc(&["robot", urdf, "--tip", "nowhere"], None);
    assert_eq!(code, 1);
    assert!(err.contains("no link named `nowhere`"), "{err}");
    let (code, _, _) = vfc(&["robot", "/nonexistent.urdf"], None);
    assert_eq!(code, 2);
}

#[test]
fn crossed_limits_from_json_are_reported_by_the_solve() {
    let text = r#"{"n": 1, "ns": 1, "Cx": [[1]], "d": [1], "Ls": [2], "Us": [1]}"#;
    let (value, code) = vfc_cli::solve::solve_text(text, BackendKind::Dense);
    assert_eq!(code, 1);
    assert_eq!(value["status"], "malformed");
    assert_eq!(value["block"], "Ls");
    assert_eq!(value["row"], 0);
}

proptest! {
    #[test]
    fn mutated_problem_text_never_panics(cut in 0usize..200, byte in any::<u8>(), at in 0usize..200) {
        let base = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../fixtures/problems/anchor.json")).unwrap();
        let mut bytes = base.into_bytes();
        let at = at % bytes.len();
        bytes[at] = byte;
        bytes.truncate(bytes.len() - cut.min(bytes.len()));
        let text = String::from_utf8_lossy(&bytes);
        for kind in BackendKind::ALL {
            let (value, code) = vfc_cli::solve::solve_text(&text, kind);
            prop_assert!(code <= 1);
            prop_assert!(value["status"].is_string());
        }
    }
}
