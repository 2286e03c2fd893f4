//! Loading `.vf` text into a controller: the compiled fixtures give exactly the
//! tableau of the same fixtures built by hand; errors change nothing; runtime
//! parameters are checked and reach the next cycle; a loaded plane holds.

use crate::common;

use common::chain::{self, N};
use nalgebra::{DVector, Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use vfc::dsl::value::Val;
use vfc::fixture::{
    Approach, BoxRegion, CartesianLimits, Compliance, Cone, Cylinder, Follow, FollowRows,
    JointLimits, LimitMode, Plane, Posture, Rcm, Side, SlackGroup, Softness, Sphere,
};
use vfc::optimizer::BackendKind;
use vfc::runtime::{Controller, ParameterError};
use vfc::state::{Registry, SensorKind};

const Q0: [f64; N] = [0.1, 0.5, -0.2, -1.2, 0.3, 1.0, 0.2];

/// The test arm with a goal, a workspace frame and two sensors, at `Q0`.
fn registry() -> Registry {
    let (mut reg, arm, tip, goal) = chain::registry();
    let ws = reg.add_frame("workspace", arm).unwrap();
    reg.add_sensor("wrench", SensorKind::Wrench).unwrap();
    chain::set_q(&mut reg, arm, tip, &Q0);
    let p = reg.frame(tip).pose;
    reg.frame_mut(goal).pose = Isometry3::from_parts(
        Translation3::from(p.translation.vector + Vector3::new(0.05, -0.02, -0.03)),
        UnitQuaternion::from_euler_angles(0.1, 0.0, 0.2) * p.rotation,
    );
    reg.frame_mut(ws).pose = Isometry3::translation(0.3, 0.0, 0.4);
    let s = reg.sensor_id("wrench").unwrap();
    reg.sensor_mut(s).values = DVector::from_vec(vec![2.0, -1.0, 0.5, 0.1, 0.0, -0.2]);
    reg
}

const FILE: &str = r#"
uses frame tip, goal, workspace;
uses sensor wrench: wrench;
param reach = 40 cm;
param comply_on = true;
slack margin[1] cost 100 limits 0 .. 2 mm;

objective follow_goal { follow tip -> goal; gain 0.8; weight 10; }
objective comply { admittance tip wrench gain 1 mm/N torque_gain 0.01 rad/(N m); active comply_on; }
objective home { posture [j1, j3] reference (10, -5) deg gain 0.2; weight 0.01; }
constraint limits { joint_limits all absolute; }
constraint steps { joint_limits [0, 1] step lower -1 deg upper 2 deg; soft cost 10 limit 1 deg; }
constraint floor { plane tip normal (0, 0, 2) through (0, 0, 2 cm); soft margin; approach 0.5; }
constraint ball { sphere tip center (0.4, 0, 0.4) m radius reach; }
constraint pillar { cylinder tip through (0.9, 0, 0) m axis (0, 0, 1) radius 5 cm; }
constraint cone { cone tip axis (0, 0, 1) angle 170 deg; }
constraint box { box tip in workspace half_extents (50, 50, 50) cm; }
constraint port { rcm tip through (0.45, 0, 0.35) m tolerance 50 cm sides 6; }
constraint cart { cartesian_limits tip linear 2 cm angular 5 deg; }
"#;

fn by_hand(reg: &Registry, reach: f64) -> Controller {
    let deg = std::f64::consts::PI / 180.0;
    let (arm, tip, goal) = (
        reg.joints_id("arm").unwrap(),
        reg.frame_id("tip").unwrap(),
        reg.frame_id("goal").unwrap(),
    );
    let ws = reg.frame_id("workspace").unwrap();
    let mut c = Controller::new(N, BackendKind::Dense);
    let margin = c.add_slack_group(SlackGroup {
        size: 1,
        cost: 100.0,
        lower: 0.0,
        upper: 0.002,
    });
    c.add(
        "follow_goal",
        Box::new(Follow {
            current: tip,
            goal,
            rows: FollowRows::Both,
            gain: 0.8,
            weight: 10.0,
        }),
        true,
    )
    .unwrap();
    let comply = Compliance {
        frame: tip,
        sensor: reg.sensor_id("wrench").unwrap(),
        sensor_axes: None,
        force_gain: 1e-3,
        torque_gain: 0.01,
        weight: 1.0,
    };
    c.add("comply", Box::new(comply), true).unwrap();
    let home = Posture {
        joints: arm,
        only: Some(vec![0, 2]),
        reference: DVector::from_vec(vec![10.0 * deg, -5.0 * deg]),
        gain: 0.2,
        weight: 0.01,
    };
    c.add("home", Box::new(home), true).unwrap();
    c.add(
        "limits",
        Box::new(JointLimits {
            joints: arm,
            only: None,
            mode: LimitMode::Absolute { margin: 0.0 },
            softness: Softness::Hard,
        }),
        true,
    )
    .unwrap();
    let steps = JointLimits {
        joints: arm,
        only: Some(vec![0, 1]),
        mode: LimitMode::Step {
            lower: -deg,
            upper: 2.0 * deg,
        },
        softness: Softness::Own {
            cost: 10.0,
            limit: deg,
        },
    };
    c.add("steps", Box::new(steps), true).unwrap();
    let floor = Plane {
        frame: tip,
        normal: Unit::new_normalize(Vector3::z()),
        point: Vector3::new(0.0, 0.0, 0.02),
        softness: Softness::Group(margin),
    };
    c.add(
        "floor",
        Box::new(Approach {
            inner: Box::new(floor),
            gain: 0.5,
        }),
        true,
    )
    .unwrap();
    let ball = Sphere {
        frame: tip,
        center: Vector3::new(0.4, 0.0, 0.4),
        radius: reach,
        side: Side::Inside,
        softness: Softness::Hard,
    };
    c.add("ball", Box::new(ball), true).unwrap();
    let pillar = Cylinder {
        frame: tip,
        point: Vector3::new(0.9, 0.0, 0.0),
        axis: Unit::new_normalize(Vector3::z()),
        radius: 0.05,
        side: Side::Outside,
        softness: Softness::Hard,
    };
    c.add("pillar", Box::new(pillar), true).unwrap();
    let cone = Cone {
        frame: tip,
        tool_axis: Unit::new_normalize(Vector3::z()),
        direction: Unit::new_normalize(Vector3::z()),
        angle: 170.0 * deg,
        softness: Softness::Hard,
    };
    c.add("cone", Box::new(cone), true).unwrap();
    c.add(
        "box",
        Box::new(BoxRegion {
            frame: tip,
            box_frame: ws,
            half_extents: Vector3::new(0.5, 0.5, 0.5),
            softness: Softness::Hard,
        }),
        true,
    )
    .unwrap();
    c.add(
        "port",
        Box::new(Rcm {
            frame: tip,
            point: Vector3::new(0.45, 0.0, 0.35),
            tolerance: 0.5,
            sides: 6,
            softness: Softness::Hard,
        }),
        true,
    )
    .unwrap();
    c.add(
        "cart",
        Box::new(CartesianLimits::cap(tip, 0.02, 5.0 * deg)),
        true,
    )
    .unwrap();
    c
}

fn tableau_after_cycle(c: &mut Controller, reg: &Registry) -> serde_json::Value {
    c.cycle(reg).expect("cycle");
    c.dump().to_json()
}

fn close(a: &serde_json::Value, b: &serde_json::Value) -> bool {
    match (a, b) {
        (serde_json::Value::Number(x), serde_json::Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            (x - y).abs() <= 1e-15 * x.abs().max(y.abs()).max(1.0)
        }
        (serde_json::Value::Array(x), serde_json::Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(x, y)| close(x, y))
        }
        (serde_json::Value::Object(x), serde_json::Value::Object(y)) => {
            x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| close(v, w)))
        }
        _ => a == b,
    }
}

#[test]
fn a_loaded_file_gives_the_tableau_of_the_same_fixtures_built_by_hand() {
    let reg = registry();
    let mut loaded = Controller::new(N, BackendKind::Dense);
    let report = loaded
        .load_str("equivalence.vf", FILE, &reg)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(report.added.len(), 12);
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    let mut hand = by_hand(&reg, 0.4);
    let (a, b) = (
        tableau_after_cycle(&mut loaded, &reg),
        tableau_after_cycle(&mut hand, &reg),
    );
    // Units convert through one multiplication (1 deg = pi/180 rad), as by hand;
    // the only difference allowed is the last bit of such products.
    assert!(close(&a, &b), "loaded:\n{a}\nby hand:\n{b}");
    assert_eq!(
        loaded.optimizer().solution().x,
        hand.optimizer().solution().x
    );
}

#[test]
fn a_file_with_errors_changes_nothing_and_says_where() {
    let reg = registry();
    let mut c = Controller::new(N, BackendKind::Dense);
    c.load_str(
        "good.vf",
        "uses frame tip;\nconstraint floor { plane tip normal (0, 0, 1) through (0, 0, 0); }\n",
        &reg,
    )
    .unwrap();
    let before = tableau_after_cycle(&mut c, &reg);
    let bad = "uses frame tip, nowhere;\n\
               constraint floor { plane tip normal (0, 0, 1) through (0, 0, 1 m); }\n\
               constraint extra { sphere nowhere center (0, 0, 0) radius 1 cm; }\n";
    let err = c.load_str("bad.vf", bad, &reg).unwrap_err();
    let codes: Vec<_> = err.diagnostics.iter().map(|d| d.code.as_str()).collect();
    assert_eq!(codes, ["E0101"], "{err}");
    assert_eq!(
        err.sources.line_column(
            err.diagnostics[0].primary.file,
            err.diagnostics[0].primary.span.start
        ),
        (1, 17)
    );
    assert!(
        err.to_string().contains("the robot has no frame `nowhere`"),
        "{err}"
    );
    assert_eq!(tableau_after_cycle(&mut c, &reg), before);
    assert!(c.id("extra").is_none());
}

#[test]
fn loading_again_replaces_fixtures_in_place() {
    let reg = registry();
    let mut c = Controller::new(N, BackendKind::Dense);
    let first = "uses frame tip;\nconstraint floor { plane tip normal (0, 0, 1) through (0, 0, 0); }\nconstraint limits { joint_limits all absolute; }\n";
    c.load_str("a.vf", first, &reg).unwrap();
    let id = c.id("floor").unwrap();
    let second = "uses frame tip;\nconstraint floor { plane tip normal (0, 0, 1) through (0, 0, 10 cm); inactive; }\n";
    let report = c.load_str("b.vf", second, &reg).unwrap();
    assert_eq!(report.replaced, ["floor"]);
    assert_eq!(c.id("floor"), Some(id));
    assert_eq!(c.is_active(id), Some(false));
    assert!(c.id("limits").is_some());
}

#[test]
fn binding_rechecks_the_live_registry() {
    let reg = registry();
    let mut c = Controller::new(N, BackendKind::Dense);
    let err = c
        .load_str("s.vf", "uses frame tip;\nuses sensor wrench: force;\nobjective comply { admittance tip wrench gain 1 mm/N; }\n", &reg)
        .unwrap_err();
    assert_eq!(err.diagnostics[0].code.as_str(), "E0304", "{err}");
    let err = c
        .load_str(
            "j.vf",
            "constraint l { joint_limits [j1, j9] absolute; }\n",
            &reg,
        )
        .unwrap_err();
    assert_eq!(err.diagnostics[0].code.as_str(), "E0107", "{err}");
}

#[test]
fn runtime_parameters_are_checked_and_reach_the_next_cycle() {
    let reg = registry();
    let mut loaded = Controller::new(N, BackendKind::Dense);
    loaded.load_str("p.vf", FILE, &reg).unwrap();
    let params = loaded.parameters();
    assert_eq!(params.names(), ["reach", "comply_on"]);
    params.set("reach", "25 cm").unwrap();
    assert_eq!(
        params.get("reach"),
        Some(Val::Number {
            value: 0.25,
            dim: vfc::dsl::units::Dimension::LENGTH
        })
    );
    let a = tableau_after_cycle(&mut loaded, &reg);
    let b = tableau_after_cycle(&mut by_hand(&reg, 0.25), &reg);
    assert!(close(&a, &b), "the sphere was rebuilt with the new radius");

    assert!(matches!(
        params.set("reach", "5 deg"),
        Err(ParameterError::Type { .. })
    ));
    assert!(matches!(
        params.set("reach", "(1, 2, 3) m"),
        Err(ParameterError::Type { .. })
    ));
    match params.set("reach", "-3 cm") {
        Err(ParameterError::Rejected { fixture, code, .. }) => {
            assert_eq!((fixture.as_str(), code.as_str()), ("ball", "E0404"))
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        params.set("raech", "1 m"),
        Err(ParameterError::Unknown { .. })
    ));
    assert!(matches!(
        params.set("reach", "1 m ;"),
        Err(ParameterError::Syntax { .. })
    ));
    assert_eq!(
        params.get("reach").and_then(|v| v.as_number()),
        Some(0.25),
        "failed sets change nothing"
    );

    let comply = loaded.id("comply").unwrap();
    params.set("comply_on", "false").unwrap();
    loaded.cycle(&reg).unwrap();
    assert_eq!(loaded.is_active(comply), Some(false));
    // From another thread, as a teleoperation UI would.
    let p = params.clone();
    std::thread::spawn(move || p.set("comply_on", "true").unwrap())
        .join()
        .unwrap();
    loaded.cycle(&reg).unwrap();
    assert_eq!(loaded.is_active(comply), Some(true));
}

#[test]
fn a_loaded_plane_keeps_the_tip_above_it_while_following_a_goal_below() {
    let (mut reg, arm, tip, goal) = chain::registry();
    chain::set_q(&mut reg, arm, tip, &Q0);
    let start = chain::tip_pos(&Q0);
    let floor = start.z - 0.05;
    reg.frame_mut(goal).pose = Isometry3::translation(start.x + 0.05, start.y, floor - 0.1);
    let text = format!(
        "uses frame tip, goal;\n\
         objective follow_goal {{ follow tip -> goal; rows translation; gain 0.5; }}\n\
         constraint floor {{ plane tip normal (0, 0, 1) through (0, 0, {} mm); }}\n\
         constraint limits {{ joint_limits all absolute; }}\n\
         constraint speed {{ joint_limits all velocity dt 10 ms; }}\n",
        floor * 1e3
    );
    let mut c = Controller::new(N, BackendKind::Dense);
    c.load_str("teleop.vf", &text, &reg)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut lowest = f64::INFINITY;
    chain::run(&mut c, &mut reg, 200, |r| {
        lowest = lowest.min(r.frame(tip).pose.translation.z)
    });
    assert!(
        lowest >= floor - 1e-4,
        "tip went to {lowest}, floor at {floor}"
    );
    assert!(
        lowest <= floor + 1e-3,
        "the tip reached the floor: {lowest} vs {floor}"
    );
}

/// The tableau after one cycle of a controller loaded from `text`.
fn tableau_of(reg: &Registry, text: &str) -> serde_json::Value {
    let mut c = Controller::new(N, BackendKind::Dense);
    c.load_str("t.vf", text, reg)
        .unwrap_or_else(|e| panic!("{e}"));
    tableau_after_cycle(&mut c, reg)
}

#[test]
fn a_number_parameter_inside_a_vector_moves_the_fixture_at_run_time() {
    let reg = registry();
    let file = "uses frame tip;\nparam height = 2 cm;\n\
                constraint floor { plane tip normal (0, 0, 1) through (0.1, 0, height); }\n";
    let at = |h: &str| {
        tableau_of(
            &reg,
            &format!(
                "uses frame tip;\nconstraint floor {{ plane tip normal (0, 0, 1) through (0.1, 0, {h}); }}\n"
            ),
        )
    };
    let mut c = Controller::new(N, BackendKind::Dense);
    c.load_str("p.vf", file, &reg)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(close(&tableau_after_cycle(&mut c, &reg), &at("2 cm")));
    assert!(
        !close(&at("2 cm"), &at("-5 cm")),
        "the height changes the rows"
    );

    c.parameters().set("height", "-5 cm").unwrap();
    assert!(
        close(&tableau_after_cycle(&mut c, &reg), &at("-5 cm")),
        "the plane was rebuilt through the new point"
    );
    assert!(matches!(
        c.parameters().set("height", "(1, 2, 3) m"),
        Err(ParameterError::Type { .. })
    ));
}

#[test]
fn a_component_parameter_is_checked_with_the_whole_vector() {
    let reg = registry();
    let file = "uses frame tip;\nparam tilt = 0;\n\
                constraint floor { plane tip normal (tilt, 0, 1) through (0, 0, 0); }\n\
                constraint wall { plane tip normal (tilt, 0, 0) through (1, 0, 0) m; }\n";
    let err = Controller::new(N, BackendKind::Dense)
        .load_str("zero.vf", file, &reg)
        .unwrap_err();
    let codes: Vec<_> = err.diagnostics.iter().map(|d| d.code.as_str()).collect();
    assert_eq!(
        codes,
        ["E0403"],
        "the wall's normal is zero at tilt 0: {err}"
    );

    let file = "uses frame tip;\nparam tilt = 1;\n\
                constraint wall { plane tip normal (tilt, 0, 0) through (1, 0, 0) m; }\n";
    let mut c = Controller::new(N, BackendKind::Dense);
    c.load_str("wall.vf", file, &reg).unwrap();
    let before = tableau_after_cycle(&mut c, &reg);
    match c.parameters().set("tilt", "0") {
        Err(ParameterError::Rejected { fixture, code, .. }) => {
            assert_eq!((fixture.as_str(), code.as_str()), ("wall", "E0403"))
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(tableau_after_cycle(&mut c, &reg), before, "nothing changed");
    assert_eq!(
        c.parameters().get("tilt").and_then(|v| v.as_number()),
        Some(1.0)
    );
}

#[test]
fn only_number_parameters_go_inside_vectors() {
    let reg = registry();
    let file = "uses frame tip;\nparam on = true;\n\
                constraint floor { plane tip normal (0, 0, 1) through (0, on, 0); }\n";
    let err = Controller::new(N, BackendKind::Dense)
        .load_str("flag.vf", file, &reg)
        .unwrap_err();
    assert_eq!(err.diagnostics[0].code.as_str(), "E0301", "{err}");
    assert!(
        err.to_string()
            .contains("a runtime parameter inside a vector must be a number, not true or false"),
        "{err}"
    );
}

#[test]
fn a_number_parameter_given_for_a_vector_can_be_set() {
    // `posture` takes one reference per joint: a number for one joint is a
    // 1-vector, and stays one when the parameter is set.
    let reg = registry();
    let file = "param bend = 10 deg;\nobjective home { posture [j1] reference bend gain 0.2; }\n";
    let mut c = Controller::new(N, BackendKind::Dense);
    c.load_str("p.vf", file, &reg)
        .unwrap_or_else(|e| panic!("{e}"));
    c.parameters().set("bend", "20 deg").unwrap();
    let want = tableau_of(
        &reg,
        "objective home { posture [j1] reference (20) deg gain 0.2; }\n",
    );
    assert!(close(&tableau_after_cycle(&mut c, &reg), &want));
}

#[test]
fn a_parameter_inside_a_list_of_points_moves_that_vertex() {
    let reg = registry();
    let mesh = |x: &str| {
        format!(
            "uses frame tip;\nparam reach = 60 cm;\n\
             constraint m {{ mesh tip vertices ((0.6, -1, -1), (0.6, 1, -1), ({x}, 0, 1)) m faces ((0, 1, 2)) influence 2 m; }}\n"
        )
    };
    let mut c = Controller::new(N, BackendKind::Dense);
    c.load_str("m.vf", &mesh("reach"), &reg)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(close(
        &tableau_after_cycle(&mut c, &reg),
        &tableau_of(&reg, &mesh("0.6"))
    ));
    c.parameters().set("reach", "90 cm").unwrap();
    let want = tableau_of(&reg, &mesh("0.9"));
    assert!(
        !close(&want, &tableau_of(&reg, &mesh("0.6"))),
        "the vertex changes the rows"
    );
    assert!(close(&tableau_after_cycle(&mut c, &reg), &want));
}

/// `margin` keeps the bounds that far inside the position limits, `scale`
/// takes that fraction of the rated speeds: the bounds (written as the
/// tableau's `Ux`, `Lx`, as rows `dq <= Ux`, `-dq <= -Lx` would be) are the
/// plain limits' minus the margin, and half the speed bounds.
#[test]
fn joint_limits_take_a_margin_and_a_speed_scale() {
    let reg = registry();
    let b = |text: &str| -> Vec<f64> {
        let t = tableau_of(&reg, text);
        assert_eq!(t["b"].as_array().map(Vec::len), Some(0), "no rows: bounds");
        let side = |key: &str, sign: f64| -> Vec<f64> {
            let values = t[key].as_array().unwrap().iter();
            values.map(|v| sign * v.as_f64().unwrap()).collect()
        };
        [side("Ux", 1.0), side("Lx", -1.0)].concat()
    };
    let plain = b("constraint l { joint_limits all absolute; }\n");
    let inside = b("constraint l { joint_limits all absolute margin 5 deg; }\n");
    assert_eq!(plain.len(), 2 * N);
    for (p, i) in plain.iter().zip(&inside) {
        assert!((p - i - 5f64.to_radians()).abs() < 1e-12, "{p} {i}");
    }
    let rated = b("constraint v { joint_limits all velocity dt 2 ms; }\n");
    let half = b("constraint v { joint_limits all velocity dt 2 ms scale 0.5; }\n");
    for (r, h) in rated.iter().zip(&half) {
        assert!((0.5 * r - h).abs() < 1e-15, "{r} {h}");
    }
    let checked = vfc::dsl::check::check_source(
        "x.vf",
        "constraint v { joint_limits all velocity dt 2 ms margin 1 deg; }\n",
        &vfc::dsl::check::CheckOptions::default(),
    );
    let codes: Vec<_> = checked
        .diagnostics
        .iter()
        .map(|d| d.code.as_str())
        .collect();
    assert_eq!(codes, ["E0405"], "{:?}", checked.diagnostics);
}

/// `joint_rows`' right-hand side takes the joints' units: `(2) deg` moves the
/// row's bound (`rhs - A q`, on positions) by 2° in rad.
#[test]
fn joint_rows_take_their_right_hand_side_in_degrees() {
    let reg = registry();
    let rows = |rhs: &str| {
        tableau_of(
            &reg,
            &format!(
                "constraint r {{ joint_rows all matrix ((1, -1, 0, 0, 0, 0, 0)) rhs {rhs}; }}\n"
            ),
        )["b"][0]
            .as_f64()
            .unwrap()
    };
    let zero = rows("(0)");
    assert!((rows("(2) deg") - zero - 2f64.to_radians()).abs() < 1e-15);
    assert!((rows("(0.5)") - zero - 0.5).abs() < 1e-15);
}
