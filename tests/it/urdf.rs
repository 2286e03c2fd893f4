//! Kinematics from the project's URDFs (`fixtures/robots/`, written from the
//! robots' published parameters): Jacobians against finite differences of
//! forward kinematics, poses against those parameters, clear errors.

use nalgebra::{DMatrix, Vector3};
use std::path::PathBuf;
use vfc::alloc_counter::allocations;
use vfc::model::{Chain, ModelError};
use vfc::state::Frame;

fn robot(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/robots")
        .join(name)
}

fn fd_jacobian(chain: &mut Chain, q: &[f64]) -> DMatrix<f64> {
    let h = 1e-7;
    let mut j = DMatrix::zeros(6, q.len());
    for c in 0..q.len() {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[c] += h;
        qm[c] -= h;
        let (tp, tm) = (chain.pose(&qp), chain.pose(&qm));
        let v = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
        let w = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
        for r in 0..3 {
            j[(r, c)] = v[r];
            j[(3 + r, c)] = w[r];
        }
    }
    j
}

#[test]
fn jacobians_match_finite_differences_on_the_project_robots() {
    let mut rng = crate::common::rng::Rng::new(3);
    for (file, dofs) in [("panda.urdf", 7), ("ur5.urdf", 6), ("lbr7.urdf", 7)] {
        let mut chain = Chain::from_urdf_file(&robot(file), None, None).unwrap();
        assert_eq!(
            chain.dofs(),
            dofs,
            "{file}: chain {} -> {}",
            chain.base,
            chain.tip
        );
        for _ in 0..5 {
            let q: Vec<f64> = chain
                .joints
                .iter()
                .map(|j| {
                    let (lo, hi) = (j.lower.max(-3.0), j.upper.min(3.0));
                    rng.uniform(lo, hi)
                })
                .collect();
            let mut frame = Frame::new(dofs);
            chain.update(&q, &[], &mut frame);
            let fd = fd_jacobian(&mut chain, &q);
            let err = (&frame.jacobian - &fd).amax();
            assert!(err < 1e-6, "{file}: |J - FD| = {err:e}");
        }
    }
}

#[test]
fn panda_flange_at_zero_is_where_its_published_parameters_put_it() {
    // Franka's published parameters: d1 = 0.333, d3 = 0.316, a4 = 0.0825,
    // d5 = 0.384, a7 = 0.088, flange 0.107 below link 7 (all in m). At q = 0 the
    // a4 offsets cancel: the flange is at (a7, 0, d1 + d3 + d5 - 0.107).
    let mut chain = Chain::from_urdf_file(
        &robot("panda.urdf"),
        Some("panda_link0"),
        Some("panda_link8"),
    )
    .unwrap();
    let p = chain.pose(&[0.0; 7]).translation.vector;
    assert!((p - Vector3::new(0.088, 0.0, 0.926)).norm() < 1e-9, "{p}");
    // With joint 4 at -pi/2 the forearm turns to +x: x = a4 + d5 - 0.107 and
    // z = d1 + d3 + a4 - a7.
    let mut q = [0.0; 7];
    q[3] = -std::f64::consts::FRAC_PI_2;
    let p = chain.pose(&q).translation.vector;
    let want = Vector3::new(0.0825 + 0.384 - 0.107, 0.0, 0.333 + 0.316 + 0.0825 - 0.088);
    assert!((p - want).norm() < 1e-9, "{p}");
}

#[test]
fn ur5_tool_at_zero_is_where_its_published_parameters_put_it() {
    // UR5 DH parameters: d1 = 0.089159, a2 = -0.425, a3 = -0.39225, d4 = 0.10915,
    // d5 = 0.09465, d6 = 0.0823. At q = 0 in base_link (x pointing away from the
    // arm), tool0 is at (-(a2 + a3), d4 + d6, d1 - d5).
    let mut chain =
        Chain::from_urdf_file(&robot("ur5.urdf"), Some("base_link"), Some("tool0")).unwrap();
    let p = chain.pose(&[0.0; 6]).translation.vector;
    let want = Vector3::new(0.425 + 0.39225, 0.10915 + 0.0823, 0.089159 - 0.09465);
    assert!((p - want).norm() < 1e-8, "{p}");
}

#[test]
fn limits_come_from_the_file() {
    let chain = Chain::from_urdf_file(&robot("panda.urdf"), None, Some("panda_link8")).unwrap();
    let j1 = &chain.joints[0];
    assert_eq!(j1.name, "panda_joint1");
    assert!((j1.upper - 2.8973).abs() < 1e-9 && (j1.lower + 2.8973).abs() < 1e-9);
    assert!((j1.velocity - 2.175).abs() < 1e-9);
    let js = chain.joint_state().unwrap();
    assert_eq!(js.len(), 7);
}

#[test]
fn bad_chains_and_files_give_clear_errors() {
    let err = Chain::from_urdf_file(&robot("panda.urdf"), None, Some("panda_nose")).unwrap_err();
    assert!(
        matches!(&err, ModelError::UnknownLink { name, known } if name == "panda_nose" && known.contains("panda_link3")),
        "{err}"
    );
    let err = Chain::from_urdf_file(
        &robot("panda.urdf"),
        Some("panda_link5"),
        Some("panda_link2"),
    )
    .unwrap_err();
    assert!(matches!(err, ModelError::NotBelow { .. }), "{err}");
    assert!(matches!(
        Chain::from_urdf_str("<robot name='x'><link", None, None),
        Err(ModelError::Urdf(_))
    ));
    assert!(matches!(
        Chain::from_urdf_file(&robot("missing.urdf"), None, None),
        Err(ModelError::Urdf(_))
    ));
    let cycle = r#"<robot name="c"><link name="a"/><link name="b"/>
        <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="j2" type="revolute"><parent link="b"/><child link="a"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;
    assert!(
        Chain::from_urdf_str(cycle, Some("a"), Some("b")).is_ok()
            || Chain::from_urdf_str(cycle, None, None).is_err()
    );
}

#[test]
fn updating_the_frame_allocates_nothing() {
    let mut chain = Chain::from_urdf_file(&robot("panda.urdf"), None, None).unwrap();
    let mut frame = Frame::new(7);
    chain.update(&[0.1; 7], &[0.0; 7], &mut frame);
    let before = allocations();
    for k in 0..100 {
        let q = [0.01 * k as f64; 7];
        chain.update(&q, &[0.1; 7], &mut frame);
    }
    assert_eq!(allocations() - before, 0);
    let twist = &frame.jacobian * nalgebra::DVector::from_element(7, 0.1);
    assert!((frame.linear_velocity - Vector3::new(twist[0], twist[1], twist[2])).norm() < 1e-12);
}

#[test]
fn the_examples_robot_matches_its_published_parameters_and_finite_differences() {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures/robots/lbr7.urdf");
    let mut chain = Chain::from_urdf_file(&file, None, None).unwrap();
    assert_eq!(
        (chain.base.as_str(), chain.tip.as_str(), chain.dofs()),
        ("base", "tool", 7)
    );
    // Straight up: 0.340 + 0.400 + 0.400 + 0.126 m to the flange, plus the 10 cm tool.
    let zero = chain.pose(&[0.0; 7]);
    assert!((zero.translation.vector - Vector3::new(0.0, 0.0, 1.366)).norm() < 1e-12);
    // The examples' start: shoulder 40 deg, elbow -80 deg (about -y), wrist 60 deg, so
    // the upper arm leans 40 deg, the forearm 120 deg and the tool 180 deg from vertical.
    let d = std::f64::consts::PI / 180.0;
    let q0 = [0.0, 40.0 * d, 0.0, -80.0 * d, 0.0, 60.0 * d, 0.0];
    let p = chain.pose(&q0);
    let lean = |a: f64| Vector3::new((a * d).sin(), 0.0, (a * d).cos());
    let want =
        Vector3::new(0.0, 0.0, 0.34) + lean(40.0) * 0.4 + lean(120.0) * 0.4 + lean(180.0) * 0.226;
    assert!(
        (p.translation.vector - want).norm() < 1e-9,
        "{:?} vs {want:?}",
        p.translation.vector
    );
    assert!(
        (p.rotation * Vector3::z() + Vector3::z()).norm() < 1e-9,
        "the tool points down"
    );
    let limits: Vec<f64> = chain.joints.iter().map(|j| (j.upper / d).round()).collect();
    assert_eq!(limits, [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0]);
    let mut frame = Frame::new(7);
    chain.update(&q0, &[], &mut frame);
    assert!((&frame.jacobian - fd_jacobian(&mut chain, &q0)).amax() < 1e-6);
}

#[test]
fn the_simulated_robot_steps_within_its_limits_and_writes_the_registry_without_allocating() {
    use vfc::sim::{SimError, SimRobot};
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures/robots/lbr7.urdf");
    let chain = Chain::from_urdf_file(&file, None, None).unwrap();
    assert!(matches!(
        SimRobot::new(chain.clone(), &[0.0; 3], 0.002),
        Err(SimError::Size {
            expected: 7,
            found: 3
        })
    ));
    assert!(matches!(
        SimRobot::new(chain.clone(), &[0.0; 7], 0.0),
        Err(SimError::Rate(_))
    ));
    assert!(matches!(
        SimRobot::new(chain.clone(), &[f64::NAN; 7], 0.002),
        Err(SimError::OutOfRange { .. })
    ));
    let mut robot =
        SimRobot::new(chain.clone(), &[0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0], 0.002).unwrap();
    let mut reg = vfc::state::Registry::new();
    let (joints, tip) = robot.register(&mut reg, "joints", "tip").unwrap();
    let dq = nalgebra::DVector::from_vec(vec![0.01, 0.2, f64::NAN, 0.0, 0.0, 0.0, -0.01]);
    let before = allocations();
    let clamped = robot.step(&dq);
    robot.write(&mut reg);
    assert_eq!(allocations() - before, 0);
    assert_eq!(clamped, 1, "a2 stops at its upper limit");
    let upper = chain.joints[1].upper;
    assert_eq!(reg.joints(joints).position[1], upper);
    assert_eq!(
        reg.joints(joints).position[2],
        0.0,
        "a NaN increment is not applied"
    );
    assert!(
        (reg.joints(joints).velocity[0] - 5.0).abs() < 1e-9,
        "0.01 rad in 2 ms"
    );
    let mut chain = chain;
    let pose = chain.pose(robot.q.as_slice());
    assert!((reg.frame(tip).pose.translation.vector - pose.translation.vector).norm() < 1e-15);
}

/// Every link of the chain is written in the same pass as the tip: its pose
/// and Jacobian equal those of the chain cut at that link (the tip path that
/// existed before), which the finite differences above check; columns of the
/// joints after the link are zero.
#[test]
fn every_link_matches_the_chain_cut_at_it_and_finite_differences() {
    let mut rng = crate::common::rng::Rng::new(11);
    for file in ["panda.urdf", "ur5.urdf", "lbr7.urdf"] {
        let text = std::fs::read_to_string(robot(file)).unwrap();
        let mut chain = Chain::from_urdf_str(&text, None, None).unwrap();
        let n = chain.dofs();
        assert_eq!(chain.links.first().unwrap().name, chain.base);
        assert_eq!(chain.links.last().unwrap().name, chain.tip);
        for _ in 0..3 {
            let q: Vec<f64> = chain
                .joints
                .iter()
                .map(|j| rng.uniform(j.lower.max(-3.0), j.upper.min(3.0)))
                .collect();
            let qd: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            chain.move_to(&q);
            for (k, link) in chain.links.clone().iter().enumerate() {
                let mut frame = Frame::new(n);
                chain.write_link(k, &qd, &mut frame);
                let mut cut = Chain::from_urdf_str(&text, None, Some(&link.name)).unwrap();
                let m = cut.dofs();
                assert_eq!(m, link.after, "{file} {}", link.name);
                let mut reference = Frame::new(m);
                cut.update(&q[..m], &qd[..m], &mut reference);
                let dp = (frame.pose.translation.vector - reference.pose.translation.vector).norm();
                let dr = frame.pose.rotation.angle_to(&reference.pose.rotation);
                assert!(dp < 1e-12 && dr < 1e-12, "{file} {}: pose", link.name);
                let left = frame.jacobian.columns(0, m);
                assert!(
                    (left - &reference.jacobian).amax() < 1e-12,
                    "{file} {}",
                    link.name
                );
                assert_eq!(frame.jacobian.columns(m, n - m).amax(), 0.0);
                if m > 0 {
                    let fd = fd_jacobian(&mut cut, &q[..m]);
                    assert!(
                        (&reference.jacobian - fd).amax() < 1e-6,
                        "{file} {}",
                        link.name
                    );
                }
                let twist = &frame.jacobian * nalgebra::DVector::from_column_slice(&qd);
                assert!((frame.linear_velocity - twist.fixed_rows::<3>(0)).norm() < 1e-12);
                assert!((frame.angular_velocity - twist.fixed_rows::<3>(3)).norm() < 1e-12);
            }
        }
    }
}

/// `vfc check --robot ROBOT.urdf` and `vfc run` with that URDF see the same
/// frames: every link by its URDF name, and the tip as `tip`; the simulated
/// robot writes them all without allocating.
#[test]
fn the_urdf_schema_is_what_the_simulated_robot_registers() {
    use vfc::sim::SimRobot;
    let file = robot("lbr7.urdf");
    let schema = vfc::dsl::manifest::robot_schema(&file).unwrap();
    let chain = Chain::from_urdf_file(&file, None, None).unwrap();
    let mut sim = SimRobot::new(chain, &[0.3; 7], 0.002).unwrap();
    let mut reg = vfc::state::Registry::new();
    sim.register(&mut reg, Chain::JOINT_SET, Chain::TIP)
        .unwrap();
    let names =
        |s: &vfc::state::Schema| s.entries.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(&schema), names(&reg.schema()));
    for link in ["base", "link4", "flange", "tool", "tip"] {
        assert!(schema.get(link).is_some(), "{link}");
    }
    let dq = nalgebra::DVector::from_element(7, 0.01);
    let before = allocations();
    sim.step(&dq);
    sim.write(&mut reg);
    assert_eq!(allocations() - before, 0);
    let (tool, tip) = (reg.frame_id("tool").unwrap(), reg.frame_id("tip").unwrap());
    assert_eq!(reg.frame(tool).pose, reg.frame(tip).pose);
    assert_eq!(reg.frame(tool).jacobian, reg.frame(tip).jacobian);
    let link4 = reg.frame(reg.frame_id("link4").unwrap());
    assert_eq!(
        link4.jacobian.columns(4, 3).amax(),
        0.0,
        "joints past link4 do not move it"
    );
    assert!(link4.jacobian.columns(0, 4).amax() > 0.0);
}

const BODIES_URDF: &str = r#"<?xml version="1.0"?>
<robot name="two">
 <link name="base"/>
 <joint name="j1" type="revolute">
  <parent link="base"/><child link="l1"/>
  <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
  <limit lower="-3" upper="3" velocity="1" effort="1"/>
 </joint>
 <link name="l1">
  <collision><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><sphere radius="0.07"/></geometry></collision>
  <collision><geometry><mesh filename="l1.stl"/></geometry></collision>
 </link>
 <joint name="j2" type="revolute">
  <parent link="l1"/><child link="l2"/>
  <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 1 0"/>
  <limit lower="-3" upper="3" velocity="1" effort="1"/>
 </joint>
 <link name="l2">
  <collision><origin xyz="0.15 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></collision>
 </link>
 <joint name="tool_joint" type="fixed">
  <parent link="l2"/><child link="tool"/>
  <origin xyz="0.3 0 0" rpy="0 0 0"/>
 </joint>
 <link name="tool">
  <collision><geometry><box size="0.02 0.08 0.04"/></geometry></collision>
 </link>
</robot>"#;

/// Collision primitives become capsules on their links: a sphere exactly, a
/// cylinder as the capsule around its axis, a box as the capsule along its
/// longest side that holds every corner; meshes are left out.
#[test]
fn urdf_collision_primitives_become_capsules_on_their_links() {
    let chain = Chain::from_urdf_str(BODIES_URDF, None, Some("tool")).unwrap();
    let names: Vec<&str> = chain
        .bodies
        .iter()
        .map(|(k, _)| chain.links[*k].name.as_str())
        .collect();
    assert_eq!(names, ["l1", "l2", "tool"], "the mesh is not a body");
    let (_, sphere) = chain.bodies[0];
    assert_eq!(sphere.a, Vector3::new(0.0, 0.0, 0.05));
    assert_eq!(sphere.a, sphere.b);
    assert_eq!(sphere.radius, 0.07);
    // The cylinder's axis is turned onto x by the pitch of 90 degrees.
    let (_, cyl) = chain.bodies[1];
    assert!(
        (cyl.a - Vector3::new(0.0, 0.0, 0.0)).norm() < 1e-12,
        "{}",
        cyl.a
    );
    assert!(
        (cyl.b - Vector3::new(0.3, 0.0, 0.0)).norm() < 1e-12,
        "{}",
        cyl.b
    );
    assert_eq!(cyl.radius, 0.04);
    // The box, 2 x 8 x 4 cm: along y, radius the half-diagonal of 2 x 4.
    let (_, b) = chain.bodies[2];
    assert!(((b.b - b.a).norm() - 0.08).abs() < 1e-12);
    assert!((b.radius - (0.01f64.powi(2) + 0.02f64.powi(2)).sqrt()).abs() < 1e-12);
    for corner in 0..8 {
        let c = Vector3::new(
            if corner & 1 == 0 { -0.01 } else { 0.01 },
            if corner & 2 == 0 { -0.04 } else { 0.04 },
            if corner & 4 == 0 { -0.02 } else { 0.02 },
        );
        let t = vfc::geometry::closest_to_point(&c, &b.a, &b.b);
        let d = (c - (b.a + (b.b - b.a) * t)).norm();
        assert!(d <= b.radius + 1e-12, "corner {c} outside the capsule");
    }
    // A negative size is refused, naming the link.
    let bad = BODIES_URDF.replace("radius=\"0.07\"", "radius=\"-0.07\"");
    match Chain::from_urdf_str(&bad, None, Some("tool")) {
        Err(ModelError::Urdf(m)) => assert!(m.contains("`l1`") && m.contains("-0.07"), "{m}"),
        other => panic!("{other:?}"),
    }
}

/// Two arms on one torso as one tree: 14 joints in one joint set; every
/// link's Jacobian matches finite differences of its own pose, its columns
/// of the other arm's joints are zero, and each arm's links are those of the
/// arm read as a chain on its own.
#[test]
fn a_tree_of_two_arms_gives_every_link_its_own_columns() {
    let text = std::fs::read_to_string(robot("bimanual.urdf")).unwrap();
    let mut tree = Chain::from_urdf_tree(&text, None, &["left_tool", "right_tool"]).unwrap();
    assert_eq!(tree.dofs(), 14);
    assert_eq!(tree.tip, "left_tool");
    assert_eq!(tree.joints[7].name, "right_a1");
    assert_eq!(
        tree.joints[7].parent, None,
        "the right arm starts at the torso"
    );
    let mut rng = crate::common::rng::Rng::new(21);
    let q: Vec<f64> = (0..14).map(|_| rng.uniform(-1.5, 1.5)).collect();
    let qd: Vec<f64> = (0..14).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let pose_of = |tree: &mut Chain, k: usize, q: &[f64]| {
        tree.move_to(q);
        let mut f = Frame::new(14);
        tree.write_link(k, &[], &mut f);
        f.pose
    };
    for side in ["left", "right"] {
        let mut arm = Chain::from_urdf_str(&text, None, Some(&format!("{side}_tool"))).unwrap();
        let cols = if side == "left" { 0..7 } else { 7..14 };
        let others = if side == "left" { 7..14 } else { 0..7 };
        for (k, link) in tree.links.clone().iter().enumerate() {
            if !link.name.starts_with(side) {
                continue;
            }
            tree.move_to(&q);
            let mut f = Frame::new(14);
            tree.write_link(k, &qd, &mut f);
            for c in others.clone() {
                assert!(
                    f.jacobian.column(c).iter().all(|x| *x == 0.0),
                    "{}",
                    link.name
                );
            }
            // The arm alone, at its own joints' positions.
            let a = arm.links.iter().position(|l| l.name == link.name).unwrap();
            arm.move_to(&q[cols.clone()]);
            let mut g = Frame::new(7);
            arm.write_link(a, &qd[cols.clone()], &mut g);
            assert!((f.pose.translation.vector - g.pose.translation.vector).norm() < 1e-12);
            assert!((f.jacobian.columns(cols.start, 7) - &g.jacobian).amax() < 1e-12);
            // Finite differences of the link's own pose.
            let h = 1e-7;
            for c in cols.clone() {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[c] += h;
                qm[c] -= h;
                let (tp, tm) = (pose_of(&mut tree, k, &qp), pose_of(&mut tree, k, &qm));
                let v = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
                let w = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
                for r in 0..3 {
                    assert!(
                        (f.jacobian[(r, c)] - v[r]).abs() < 1e-6,
                        "{} col {c}",
                        link.name
                    );
                    assert!(
                        (f.jacobian[(3 + r, c)] - w[r]).abs() < 1e-6,
                        "{} col {c}",
                        link.name
                    );
                }
            }
        }
    }
    // Every link of both arms is a frame.
    let names: Vec<&str> = tree.frame_names().collect();
    for link in [
        "torso",
        "left_link4",
        "right_link4",
        "left_tool",
        "right_tool",
        "tip",
    ] {
        assert!(names.contains(&link), "{link}");
    }
}
