//! The geometric fixtures' rows against finite differences of the quantity each
//! keeps non-negative, computed here from the arm's kinematics; and the
//! behaviour they promise on the 7-joint arm.

use crate::common;

use common::chain::{self, N, fill_one, run, tip_pos};
use nalgebra::{DVector, Isometry3, Unit, UnitQuaternion, Vector3};
use vfc::fixture::{
    BoxRegion, Compliance, Cone, Cylinder, Fixture, JointLimits, LimitMode, Posture, Rcm, Side,
    Softness, Sphere,
};
use vfc::optimizer::{BackendKind, Tableau};
use vfc::runtime::Controller;
use vfc::state::{Registry, SensorKind};

const Q0: [f64; N] = [0.1, 0.5, -0.2, -1.2, 0.3, 1.0, 0.2];

/// Row `r` must be `-(dg/dq) dq <= g` for the function `g`.
fn check_rows(t: &Tableau, g: impl Fn(&[f64], usize) -> f64) {
    let mut rng = crate::common::rng::Rng::new(17);
    for r in 0..t.b.len() {
        assert!(
            (t.b[r] - g(&Q0, r)).abs() < 1e-12,
            "row {r}: b {} g {}",
            t.b[r],
            g(&Q0, r)
        );
        for _ in 0..3 {
            let dq = DVector::from_fn(N, |_, _| rng.uniform(-1.0, 1.0));
            let h = 1e-6;
            let qp: Vec<f64> = Q0.iter().zip(dq.iter()).map(|(q, d)| q + h * d).collect();
            let qm: Vec<f64> = Q0.iter().zip(dq.iter()).map(|(q, d)| q - h * d).collect();
            let fd = (g(&qp, r) - g(&qm, r)) / (2.0 * h);
            let row = -(t.ax.row(r) * &dq)[0];
            assert!((fd - row).abs() < 1e-6, "row {r}: fd {fd} row {row}");
        }
    }
}

fn arm() -> (Registry, vfc::state::FrameId) {
    let (mut reg, arm, tip, _) = chain::registry();
    chain::set_q(&mut reg, arm, tip, &Q0);
    (reg, tip)
}

#[test]
fn sphere_rows() {
    let (reg, tip) = arm();
    let center = tip_pos(&Q0) + Vector3::new(0.05, -0.02, 0.03);
    for (side, sign) in [(Side::Inside, -1.0), (Side::Outside, 1.0)] {
        let s = Sphere {
            frame: tip,
            center,
            radius: 0.1,
            side,
            softness: Softness::Hard,
        };
        check_rows(&fill_one(&s, &reg), |q, _| {
            sign * ((tip_pos(q) - center).norm() - 0.1)
        });
    }
}

#[test]
fn cylinder_rows() {
    let (reg, tip) = arm();
    let axis = Unit::new_normalize(Vector3::new(0.3, 1.0, 0.2));
    let point = tip_pos(&Q0) + Vector3::new(0.1, 0.0, 0.02);
    let c = Cylinder {
        frame: tip,
        point,
        axis,
        radius: 0.04,
        side: Side::Outside,
        softness: Softness::Hard,
    };
    check_rows(&fill_one(&c, &reg), |q, _| {
        let rel = tip_pos(q) - point;
        (rel - rel.dot(&axis) * axis.into_inner()).norm() - 0.04
    });
}

#[test]
fn cone_rows() {
    let (reg, tip) = arm();
    let direction = Unit::new_normalize(Vector3::new(0.2, 0.1, -1.0));
    let c = Cone {
        frame: tip,
        tool_axis: Vector3::z_axis(),
        direction,
        angle: 0.6,
        softness: Softness::Hard,
    };
    check_rows(&fill_one(&c, &reg), |q, _| {
        let cos = (chain::kinematics(q).0.rotation * Vector3::z()).dot(&direction);
        0.6 - cos.clamp(-1.0, 1.0).acos()
    });
}

/// A tool 0.2 rad outside its cone is reported as 0.2 rad deep, in rad, by
/// the fixture's name and line (the room is the angle, not a cosine margin).
#[test]
fn a_cone_violation_is_an_angle_in_rad() {
    let (reg, _) = arm();
    let z = chain::kinematics(&Q0).0.rotation * Vector3::z();
    // A direction at 0.5 rad from the tool axis, in the plane of z and x.
    let side = (Vector3::x() - z * z.x).normalize();
    let a = z * 0.5f64.cos() + side * 0.5f64.sin();
    let text = format!(
        "uses frame tip;\nconstraint down {{ cone tip axis ({}, {}, {}) angle 0.3 rad; }}\n",
        a.x, a.y, a.z
    );
    let mut c = Controller::new(N, BackendKind::Dense);
    c.load_str("cone.vf", &text, &reg).unwrap();
    c.cycle(&reg).unwrap();
    let v: Vec<_> = c.violations().collect();
    assert_eq!(v.len(), 1);
    assert_eq!(
        (v[0].name, v[0].source, v[0].unit),
        ("down", Some("cone.vf:2:12"), "rad")
    );
    assert!(
        (v[0].worst_depth - 0.2).abs() < 1e-9,
        "{}",
        v[0].worst_depth
    );
}

#[test]
fn box_rows() {
    let (mut reg, tip) = arm();
    let arm_id = reg.joints_id("arm").unwrap();
    let frame = reg.add_frame("box", arm_id).unwrap();
    let center = tip_pos(&Q0) + Vector3::new(0.01, 0.02, -0.01);
    let rot = UnitQuaternion::from_euler_angles(0.2, -0.1, 0.4);
    reg.frame_mut(frame).pose = Isometry3::from_parts(center.into(), rot);
    let h = Vector3::new(0.1, 0.2, 0.15);
    let b = BoxRegion {
        frame: tip,
        box_frame: frame,
        half_extents: h,
        softness: Softness::Hard,
    };
    check_rows(&fill_one(&b, &reg), |q, r| {
        let along = (rot * Vector3::ith(r / 2, 1.0)).dot(&(tip_pos(q) - center));
        if r % 2 == 0 {
            h[r / 2] - along
        } else {
            h[r / 2] + along
        }
    });
}

#[test]
fn rcm_rows() {
    let (reg, tip) = arm();
    let pose0 = chain::kinematics(&Q0).0;
    let z0 = pose0.rotation * Vector3::z();
    let point = pose0.translation.vector + 0.06 * z0 + 0.0004 * (pose0.rotation * Vector3::x());
    let rcm = Rcm {
        frame: tip,
        point,
        tolerance: 0.001,
        sides: 8,
        softness: Softness::Hard,
    };
    let eps = 0.001 * (std::f64::consts::PI / 8.0).cos();
    check_rows(&fill_one(&rcm, &reg), |q, r| {
        // The side's direction is held fixed at q0, as the row is.
        let theta = std::f64::consts::TAU * r as f64 / 8.0;
        let u = theta.cos() * (pose0.rotation * Vector3::x())
            + theta.sin() * (pose0.rotation * Vector3::y());
        let pose = chain::kinematics(q).0;
        let z = pose.rotation * Vector3::z();
        let rel = point - pose.translation.vector;
        let e = rel - rel.dot(&z) * z;
        eps - u.dot(&e)
    });
}

#[test]
fn compliance_and_posture_rows() {
    let (mut reg, tip) = arm();
    let ft = reg.add_sensor("ft", SensorKind::Wrench).unwrap();
    reg.sensor_mut(ft)
        .values
        .copy_from_slice(&[1.0, -2.0, 4.0, 0.1, 0.0, -0.2]);
    let c = Compliance {
        frame: tip,
        sensor: ft,
        sensor_axes: None,
        force_gain: 0.001,
        torque_gain: 0.01,
        weight: 4.0,
    };
    let t = fill_one(&c, &reg);
    let (_, jac) = chain::kinematics(&Q0);
    assert!((&t.cx - 2.0 * &jac).amax() < 1e-15);
    assert!((t.d[2] - 2.0 * 0.001 * 4.0).abs() < 1e-15);
    assert!((t.d[5] - 2.0 * 0.01 * -0.2).abs() < 1e-15);

    let arm_id = reg.joints_id("arm").unwrap();
    let p = Posture {
        joints: arm_id,
        only: None,
        reference: DVector::zeros(N),
        gain: 0.5,
        weight: 1.0,
    };
    let t = fill_one(&p, &reg);
    assert_eq!(t.cx[(3, 3)], 1.0);
    assert!((t.d[3] - 0.5 * (0.0 - Q0[3])).abs() < 1e-15);
}

fn step_limits(reg: &Registry, dt: f64) -> Box<dyn Fixture> {
    let arm = reg.joints_id("arm").unwrap();
    Box::new(JointLimits {
        joints: arm,
        only: None,
        mode: LimitMode::Velocity { dt, scale: 1.0 },
        softness: Softness::Hard,
    })
}

#[test]
fn rcm_keeps_the_shaft_within_a_millimetre_while_following() {
    let (mut reg, tip) = arm();
    let arm_id = reg.joints_id("arm").unwrap();
    let goal = reg.add_frame("target", arm_id).unwrap();
    let pose0 = chain::kinematics(&Q0).0;
    let z0 = pose0.rotation * Vector3::z();
    let port = pose0.translation.vector - 0.08 * z0;
    // The tip moves 3 cm sideways: the shaft must pivot about the port.
    let side = pose0.rotation * Vector3::x();
    reg.frame_mut(goal).pose = Isometry3::translation(0.0, 0.0, 0.0)
        * Isometry3::from_parts(
            (pose0.translation.vector + 0.03 * side).into(),
            pose0.rotation,
        );
    let mut ctl = Controller::new(N, BackendKind::Dense);
    ctl.add("follow", chain::follow(tip, goal, 0.1), true)
        .unwrap();
    ctl.add(
        "rcm",
        Box::new(Rcm {
            frame: tip,
            point: port,
            tolerance: 0.001,
            sides: 8,
            softness: Softness::Hard,
        }),
        true,
    )
    .unwrap();
    ctl.add("steps", step_limits(&reg, 0.005), true).unwrap();
    let mut worst: f64 = 0.0;
    run(&mut ctl, &mut reg, 300, |reg| {
        let f = reg.frame(tip);
        let z = f.pose.rotation * Vector3::z();
        let rel = port - f.pose.translation.vector;
        worst = worst.max((rel - rel.dot(&z) * z).norm());
    });
    // The octagon's corners touch the 1 mm circle; the step's second-order term is ~1e-12 m.
    assert!(worst <= 0.001 + 1e-9, "shaft missed the port by {worst} m");
    let reached =
        (reg.frame(tip).pose.translation.vector - reg.frame(goal).pose.translation.vector).norm();
    assert!(reached < 0.005, "tip still {reached} m from the goal");
}

#[test]
fn compliance_moves_along_the_applied_force() {
    let (mut reg, tip) = arm();
    let ft = reg.add_sensor("ft", SensorKind::Force).unwrap();
    let force = Vector3::new(3.0, -1.0, 2.0);
    reg.sensor_mut(ft).values.copy_from_slice(force.as_slice());
    let mut ctl = Controller::new(N, BackendKind::Dense);
    ctl.add(
        "comply",
        Box::new(Compliance {
            frame: tip,
            sensor: ft,
            sensor_axes: None,
            force_gain: 0.0005,
            torque_gain: 0.0,
            weight: 1.0,
        }),
        true,
    )
    .unwrap();
    ctl.add("steps", step_limits(&reg, 0.01), true).unwrap();
    let start = tip_pos(&Q0);
    run(&mut ctl, &mut reg, 20, |_| {});
    let moved = reg.frame(tip).pose.translation.vector - start;
    let along = moved.dot(&force.normalize());
    assert!(along > 0.01, "moved {along} m along the force");
    assert!(
        (moved - along * force.normalize()).norm() < 0.05 * along,
        "moved {moved}"
    );
}

#[test]
fn the_tip_stays_inside_a_spherical_workspace() {
    let (mut reg, tip) = arm();
    let arm_id = reg.joints_id("arm").unwrap();
    let goal = reg.add_frame("target", arm_id).unwrap();
    let start = tip_pos(&Q0);
    reg.frame_mut(goal).pose = Isometry3::translation(start.x + 0.3, start.y, start.z);
    let center = start;
    let mut ctl = Controller::new(N, BackendKind::Dense);
    ctl.add("follow", chain::follow(tip, goal, 0.2), true)
        .unwrap();
    ctl.add(
        "ball",
        Box::new(Sphere {
            frame: tip,
            center,
            radius: 0.1,
            side: Side::Inside,
            softness: Softness::Hard,
        }),
        true,
    )
    .unwrap();
    ctl.add("steps", step_limits(&reg, 0.01), true).unwrap();
    let mut farthest: f64 = 0.0;
    run(&mut ctl, &mut reg, 200, |reg| {
        farthest = farthest.max((reg.frame(tip).pose.translation.vector - center).norm())
    });
    assert!(farthest <= 0.1 + 1e-4, "left the ball: {farthest}");
    assert!(farthest > 0.099, "reached the boundary: {farthest}");
}
