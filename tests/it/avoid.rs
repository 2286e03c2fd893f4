//! Collision avoidance rows: the velocity damper's row is the distance's
//! gradient through the arm's kinematics (checked against finite differences
//! of the distance over joint positions), pairs beyond the influence distance
//! give no row, a moving obstacle's Jacobian enters with the opposite sign, and
//! a cycle allocates nothing.

use nalgebra::{DVector, Vector3};
use std::path::PathBuf;
use vfc::alloc_counter::allocations;
use vfc::fixture::{Avoid, Obstacle, Pair, Softness};
use vfc::geometry::{Body, Shape, between, distance};
use vfc::model::Chain;
use vfc::optimizer::BackendKind;
use vfc::runtime::Controller;
use vfc::sim::SimRobot;
use vfc::state::Registry;

const Q: [f64; 7] = [0.2, 0.7, -0.1, -1.3, 0.2, 0.9, 0.1];

fn arm() -> (SimRobot, Registry, Chain) {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures/robots/lbr7.urdf");
    let chain = Chain::from_urdf_file(&file, None, None).unwrap();
    let mut robot = SimRobot::new(chain.clone(), &Q, 0.002).unwrap();
    let mut reg = Registry::new();
    robot
        .register(&mut reg, Chain::JOINT_SET, Chain::TIP)
        .unwrap();
    (robot, reg, chain)
}

fn link_pose(chain: &mut Chain, name: &str, q: &[f64]) -> nalgebra::Isometry3<f64> {
    let k = chain.links.iter().position(|l| l.name == name).unwrap();
    chain.move_to(q);
    let mut f = vfc::state::Frame::new(7);
    chain.write_link(k, &[], &mut f);
    f.pose
}

const FOREARM: Body = Body {
    a: Vector3::new(0.0, 0.0, 0.0),
    b: Vector3::new(0.0, 0.0, 0.25),
    radius: 0.05,
};

fn table() -> Shape {
    Shape::HalfSpace {
        normal: Vector3::z_axis(),
        point: Vector3::new(0.0, 0.0, 0.25),
    }
}

/// The first cycle's tableau of a controller with `fixture` alone.
fn rows_of(reg: &Registry, fixture: Avoid) -> (Vec<Vec<f64>>, Vec<f64>) {
    let mut c = Controller::new(7, BackendKind::Dense);
    c.add("avoid", Box::new(fixture), true).unwrap();
    c.cycle(reg).unwrap();
    let t = c.dump();
    let j = t.to_json();
    let rows = |k: &str| -> Vec<Vec<f64>> {
        j[k].as_array()
            .unwrap()
            .iter()
            .map(|r| {
                r.as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            })
            .collect()
    };
    let b = j["b"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    (rows("Ax"), b)
}

#[test]
fn the_damper_row_is_the_distance_gradient_through_the_arm() {
    let (_, reg, mut chain) = arm();
    let link = reg.frame_id("link4").unwrap();
    let d0 = distance(&FOREARM, &link_pose(&mut chain, "link4", &Q), &table()).distance;
    assert!(d0 > 0.0 && d0 < 0.3, "the forearm is near the table: {d0}");
    let (safety, influence, gain) = (0.02, 0.3, 0.004);
    let fixture = Avoid::new(
        vec![Pair {
            frame: link,
            body: FOREARM,
            obstacle: Obstacle::Shape(table()),
        }],
        safety,
        influence,
        gain,
        Softness::Hard,
    );
    let (ax, b) = rows_of(&reg, fixture);
    assert_eq!(ax.len(), 1);
    assert!((b[0] - gain * (d0 - safety) / (influence - safety)).abs() < 1e-15);
    let h = 1e-7;
    for c in 0..7 {
        let (mut qp, mut qm) = (Q, Q);
        qp[c] += h;
        qm[c] -= h;
        let dp = distance(&FOREARM, &link_pose(&mut chain, "link4", &qp), &table()).distance;
        let dm = distance(&FOREARM, &link_pose(&mut chain, "link4", &qm), &table()).distance;
        let fd = (dp - dm) / (2.0 * h);
        assert!(
            (ax[0][c] + fd).abs() < 1e-6,
            "joint {c}: {} vs {}",
            ax[0][c],
            -fd
        );
    }
    // Joints past link4 do not move it.
    assert!(ax[0][4..].iter().all(|x| *x == 0.0));
}

#[test]
fn pairs_beyond_the_influence_distance_give_no_row() {
    let (_, reg, mut chain) = arm();
    let link = reg.frame_id("link4").unwrap();
    let d0 = distance(&FOREARM, &link_pose(&mut chain, "link4", &Q), &table()).distance;
    let with = |influence: f64| {
        rows_of(
            &reg,
            Avoid::new(
                vec![Pair {
                    frame: link,
                    body: FOREARM,
                    obstacle: Obstacle::Shape(table()),
                }],
                0.0,
                influence,
                0.004,
                Softness::Hard,
            ),
        )
        .0
        .len()
    };
    assert_eq!(with(d0 * 0.99), 0);
    assert_eq!(with(d0 * 1.01), 1);
}

#[test]
fn two_moving_bodies_enter_with_opposite_signs() {
    let (_, reg, mut chain) = arm();
    let (l2, l7) = (
        reg.frame_id("link2").unwrap(),
        reg.frame_id("link7").unwrap(),
    );
    let upper = Body::capsule(Vector3::zeros(), Vector3::new(0.0, 0.0, 0.3), 0.06);
    let hand = Body::sphere(Vector3::zeros(), 0.05);
    let dist = |q: &[f64], chain: &mut Chain| {
        let (a, b) = (link_pose(chain, "link2", q), link_pose(chain, "link7", q));
        between(&upper, &a, &hand, &b).0.distance
    };
    let d0 = dist(&Q, &mut chain);
    let (ax, b) = rows_of(
        &reg,
        Avoid::new(
            vec![Pair {
                frame: l2,
                body: upper,
                obstacle: Obstacle::Body(l7, hand),
            }],
            0.01,
            d0 + 0.1,
            0.004,
            Softness::Hard,
        ),
    );
    assert_eq!(ax.len(), 1, "d0 = {d0}");
    assert!((b[0] - 0.004 * (d0 - 0.01) / (d0 + 0.1 - 0.01)).abs() < 1e-15);
    let h = 1e-7;
    for c in 0..7 {
        let (mut qp, mut qm) = (Q, Q);
        qp[c] += h;
        qm[c] -= h;
        let fd = (dist(&qp, &mut chain) - dist(&qm, &mut chain)) / (2.0 * h);
        assert!(
            (ax[0][c] + fd).abs() < 1e-6,
            "joint {c}: {} vs {}",
            ax[0][c],
            -fd
        );
    }
}

#[test]
fn an_avoidance_cycle_allocates_nothing() {
    let (mut robot, mut reg, _) = arm();
    let link = reg.frame_id("link4").unwrap();
    let pairs = (0..10)
        .map(|k| Pair {
            frame: link,
            body: FOREARM,
            obstacle: Obstacle::Shape(Shape::Sphere {
                center: Vector3::new(0.3 + 0.05 * k as f64, 0.0, 0.5),
                radius: 0.05,
            }),
        })
        .collect();
    let mut c = Controller::new(7, BackendKind::Dense);
    c.add(
        "avoid",
        Box::new(Avoid::new(
            pairs,
            0.01,
            0.15,
            0.004,
            Softness::Own {
                cost: 100.0,
                limit: 0.01,
            },
        )),
        true,
    )
    .unwrap();
    // Back and forth, so that pairs come into and out of influence: the first
    // sweep meets every row count once, the second must not allocate.
    let mut rows = std::collections::BTreeSet::new();
    let (up, down) = (
        DVector::from_element(7, 0.004),
        DVector::from_element(7, -0.004),
    );
    let mut sweep = |c: &mut Controller, robot: &mut SimRobot, reg: &mut Registry| {
        for k in 0..200 {
            robot.write(reg);
            c.cycle(reg).unwrap();
            rows.insert(c.optimizer().tableau().dims().rows.inequality);
            robot.step(if (k / 50) % 2 == 0 { &up } else { &down });
        }
    };
    sweep(&mut c, &mut robot, &mut reg);
    let before = allocations();
    sweep(&mut c, &mut robot, &mut reg);
    assert_eq!(allocations() - before, 0);
    assert!(rows.len() > 3, "the row count changed: {rows:?}");
}

/// `avoid ... from body other FRAME` in a `.vf` file is the Rust fixture
/// between two moving bodies, row for row.
#[test]
fn a_loaded_body_pair_is_the_fixture_built_by_hand() {
    let (_, reg, _) = arm();
    let (l2, l7) = (
        reg.frame_id("link2").unwrap(),
        reg.frame_id("link7").unwrap(),
    );
    let text = "uses frame link2, link7;\n\
        constraint hand_clear {\n\
            avoid link7 radius 5 cm;\n\
            from body;\n\
            other link2;\n\
            other_capsule ((0, 0, 0), (0, 0, 30)) cm;\n\
            size 6 cm;\n\
            safety 1 cm;\n\
            influence 2 m;\n\
        }\n";
    let mut c = Controller::new(7, BackendKind::Dense);
    c.load_str("hand.vf", text, &reg)
        .unwrap_or_else(|e| panic!("{e}"));
    c.cycle(&reg).unwrap();
    let loaded = c.dump().to_json();
    let by_hand = Avoid::new(
        vec![Pair {
            frame: l7,
            body: Body::sphere(Vector3::zeros(), 0.05),
            obstacle: Obstacle::Body(
                l2,
                Body::capsule(Vector3::zeros(), Vector3::new(0.0, 0.0, 0.3), 0.06),
            ),
        }],
        0.01,
        2.0,
        0.001,
        Softness::Hard,
    );
    let mut h = Controller::new(7, BackendKind::Dense);
    h.add("hand_clear", Box::new(by_hand), true).unwrap();
    h.cycle(&reg).unwrap();
    assert_eq!(loaded, h.dump().to_json());
    assert_eq!(loaded["b"].as_array().unwrap().len(), 1);
}

/// The lbr7 URDF with its collision bodies taken off, and one collision
/// cylinder on `link4`, written to a file.
fn urdf_with_a_forearm() -> PathBuf {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures/robots/lbr7.urdf");
    let text = std::fs::read_to_string(file).unwrap();
    let bare = without_collisions(&text);
    let text = bare.replace(
        "<link name=\"link4\"/>",
        "<link name=\"link4\"><collision><origin xyz=\"0 0 0.1\" rpy=\"0 0 0\"/>\
         <geometry><cylinder radius=\"0.06\" length=\"0.2\"/></geometry></collision></link>",
    );
    let out = std::env::temp_dir().join("vfc-lbr7-forearm.urdf");
    std::fs::write(&out, text).unwrap();
    out
}

/// `text` with every `<link NAME>...</link>` that holds collision elements
/// written back as the empty `<link NAME/>`.
fn without_collisions(text: &str) -> String {
    text.lines()
        .map(
            |line| match (line.find("<link name="), line.find("><collision>")) {
                (Some(start), Some(end)) => format!("{}/>", &line[..end.max(start)]),
                _ => line.to_string(),
            },
        )
        .collect::<Vec<_>>()
        .join("\n")
}

/// `body urdf` takes the link's collision bodies: checked against the URDF
/// (a link without any is E0202) and, loaded, the same rows as the capsule
/// written by hand.
#[test]
fn body_urdf_uses_the_links_collision_bodies() {
    use vfc::dsl::check::{CheckOptions, check_source};
    let urdf = urdf_with_a_forearm();
    let schema = vfc::dsl::manifest::robot_schema(&urdf).unwrap();
    assert_eq!(schema.bodies, [("link4".to_string(), 1)]);
    let text = |link: &str| {
        format!(
            "uses frame {link};\n\
             constraint forearm_clear {{\n\
                 avoid {link} body urdf;\n\
                 from plane;\n\
                 normal (0, 0, 1);\n\
                 through (0, 0, 25 cm);\n\
                 influence 2 m;\n\
             }}\n"
        )
    };
    let options = CheckOptions {
        robot: Some(schema),
        ..CheckOptions::default()
    };
    let d = check_source("f.vf", &text("link4"), &options).diagnostics;
    assert!(d.is_empty(), "{d:?}");
    let d = check_source("f.vf", &text("link3"), &options).diagnostics;
    assert_eq!(
        d.iter().map(|d| d.code.as_str()).collect::<Vec<_>>(),
        ["E0202"]
    );
    assert!(d[0].message.contains("`link3`"), "{}", d[0].message);

    let chain = Chain::from_urdf_file(&urdf, None, None).unwrap();
    let mut robot = SimRobot::new(chain, &Q, 0.002).unwrap();
    let mut reg = Registry::new();
    robot
        .register(&mut reg, Chain::JOINT_SET, Chain::TIP)
        .unwrap();
    let mut c = Controller::new(7, BackendKind::Dense);
    c.load_str("f.vf", &text("link4"), &reg)
        .unwrap_or_else(|e| panic!("{e}"));
    c.cycle(&reg).unwrap();
    let by_hand = Avoid::new(
        vec![Pair {
            frame: reg.frame_id("link4").unwrap(),
            body: Body::capsule(Vector3::zeros(), Vector3::new(0.0, 0.0, 0.2), 0.06),
            obstacle: Obstacle::Shape(Shape::HalfSpace {
                normal: Vector3::z_axis(),
                point: Vector3::new(0.0, 0.0, 0.25),
            }),
        }],
        0.0,
        2.0,
        0.001,
        Softness::Hard,
    );
    let mut h = Controller::new(7, BackendKind::Dense);
    h.add("forearm_clear", Box::new(by_hand), true).unwrap();
    h.cycle(&reg).unwrap();
    assert_eq!(c.dump().to_json(), h.dump().to_json());
    // On a registry whose link has no bodies (the shipped lbr7 gives link7
    // none), loading says so.
    let (_, plain, _) = arm();
    let mut c = Controller::new(7, BackendKind::Dense);
    let err = c.load_str("f.vf", &text("link7"), &plain).unwrap_err();
    assert!(err.to_string().contains("E0202"), "{err}");
}
