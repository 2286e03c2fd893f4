//! `priority N` in `.vf`: each bad value gives one diagnostic with its code
//! and span; loaded priorities reach the controller; the default levels put
//! joint limits on top; a conflict with the joint limits is a recovery step
//! that keeps them, named by fixture and source.

use crate::common;

use common::chain::{self, N};
use vfc::dsl::check::{CheckOptions, check_source};
use vfc::optimizer::{BackendKind, Priority, Status};
use vfc::runtime::{Controller, OnConflict};

/// The codes of checking `body` as the body of one objective, and the text
/// each primary span covers.
fn diagnose(clause: &str) -> Vec<(String, String)> {
    let text = format!(
        "uses frame tip, goal;\nconst TOP = 2;\nparam level = 3;\nobjective follow_goal {{\n    follow tip -> goal;\n    {clause}\n}}\n"
    );
    let checked = check_source("p.vf", &text, &CheckOptions::default());
    checked
        .diagnostics
        .iter()
        .filter(|d| d.code.as_str() != "W0002")
        .map(|d| {
            let s = d.primary.span;
            (
                d.code.as_str().to_string(),
                text[s.start..s.end].to_string(),
            )
        })
        .collect()
}

#[test]
fn each_bad_priority_gives_one_diagnostic_at_its_value() {
    let cases: [(&str, &[(&str, &str)]); 8] = [
        ("priority 4;", &[]),
        ("priority TOP;", &[]),
        ("priority 2.5;", &[("E0407", "2.5")]),
        ("priority 0;", &[("E0407", "0")]),
        ("priority 300;", &[("E0407", "300")]),
        ("priority 2 mm;", &[("E0407", "2 mm")]),
        ("priority level;", &[("E0407", "level")]),
        ("priority;", &[("E0202", "priority")]),
    ];
    for (clause, want) in cases {
        let got = diagnose(clause);
        let want: Vec<(String, String)> = want
            .iter()
            .map(|(c, s)| (c.to_string(), s.to_string()))
            .collect();
        assert_eq!(got, want, "{clause}");
    }
    let twice = diagnose("priority 3;\n    priority 4;");
    assert_eq!(twice.len(), 1, "{twice:?}");
    assert_eq!(twice[0].0, "E0203");
    let extra = diagnose("priority 3 4;");
    assert_eq!(extra, [("E0407".to_string(), "4".to_string())]);
}

#[test]
fn priorities_reach_the_controller_and_joint_limits_default_to_the_top() {
    let (reg, ..) = chain::registry();
    let mut c = Controller::new(N, BackendKind::Dense);
    let text = "uses frame tip, goal;\n\
                objective follow_goal { follow tip -> goal; priority 4; }\n\
                constraint floor { plane tip normal (0, 0, 1) through (0, 0, 0); }\n\
                constraint limits { joint_limits all velocity dt 1 ms; }\n";
    c.load_str("levels.vf", text, &reg).unwrap();
    let level = |c: &Controller, name: &str| c.priority(c.id(name).unwrap()).unwrap();
    assert_eq!(level(&c, "follow_goal"), Priority::level(4));
    assert_eq!(level(&c, "floor"), Priority::default_for(false));
    assert_eq!(level(&c, "limits").constraints, Priority::HARDWARE);
    // Loading again without the clause puts it back at the default levels.
    let again = text.replace(" priority 4;", "");
    c.load_str("levels.vf", &again, &reg).unwrap();
    assert_eq!(level(&c, "follow_goal").costs, Priority::OBJECTIVES);
}

/// A floor 30 cm above the tip under speed limits of 1 mrad per joint: the
/// floor cannot hold this cycle. The step moves up as far as the limits let
/// it (every joint limit holds, to rounding), the status says recovering and
/// names the floor with its source; hold-still gives zero and names both.
#[test]
fn a_conflict_with_the_speed_limits_moves_as_far_as_they_allow() {
    let (mut reg, arm, tip, _) = chain::registry();
    chain::set_q(&mut reg, arm, tip, &[0.1, 0.5, -0.2, -1.2, 0.3, 1.0, 0.2]);
    let z = reg.frame(tip).pose.translation.vector.z;
    let text = format!(
        "uses frame tip;\n\
         constraint floor {{ plane tip normal (0, 0, 1) through (0, 0, {}); }}\n\
         constraint limits {{ joint_limits all step lower -1 mrad upper 1 mrad; }}\n",
        z + 0.3
    );
    let mut c = Controller::new(N, BackendKind::Dense);
    c.load_str("conflict.vf", &text, &reg).unwrap();
    let sol = c.cycle(&reg).unwrap().clone();
    assert_eq!(sol.status, Status::Recovering);
    assert!(sol.x.iter().all(|v| v.abs() <= 1e-3 + 1e-12), "{}", sol.x);
    let (_, jac) = chain::kinematics(&[0.1, 0.5, -0.2, -1.2, 0.3, 1.0, 0.2]);
    let rise: f64 = (0..N).map(|j| jac[(2, j)] * sol.x[j]).sum();
    let best: f64 = (0..N).map(|j| jac[(2, j)].abs() * 1e-3).sum();
    assert!((rise - best).abs() < 1e-9, "rises {rise}, at most {best}");
    assert_eq!(c.conflicting_fixtures().collect::<Vec<_>>(), ["floor"]);
    let v: Vec<_> = c.violations().collect();
    assert_eq!(v.len(), 1);
    assert_eq!(
        (v[0].name, v[0].source),
        ("floor", Some("conflict.vf:2:12"))
    );
    assert!((v[0].worst_depth - 0.3).abs() < 1e-12 && v[0].relaxed_cycles == 1);

    c.on_conflict = OnConflict::HoldStill;
    let held = c.cycle(&reg).unwrap();
    assert!(matches!(held.status, Status::Infeasible(_)));
    assert!(held.x.iter().all(|v| *v == 0.0));
    let mut names: Vec<_> = c.conflicting_fixtures().collect();
    names.sort();
    assert_eq!(names, ["floor", "limits"]);
}
