//! Joint-space rows, Cartesian limits, staying on an axis, fixed orientation and
//! meshes: rows against finite differences, behaviour on the 7-joint arm.

use crate::common;

use common::chain::{self, N, fill_one, run, tip_pos};
use nalgebra::{DMatrix, DVector, Isometry3, Unit, Vector3};
use vfc::fixture::{
    CartesianLimits, FixOrientation, Fixture, JointLimits, JointSpace, JointSpaceOf, LimitMode,
    Mesh, Softness, StayOnAxis,
};
use vfc::geometry::closest_on_triangle;
use vfc::optimizer::BackendKind;
use vfc::runtime::Controller;
use vfc::state::Registry;

const Q0: [f64; N] = [0.1, 0.5, -0.2, -1.2, 0.3, 1.0, 0.2];

fn arm() -> (Registry, vfc::state::JointsId, vfc::state::FrameId) {
    let (mut reg, arm, tip, _) = chain::registry();
    chain::set_q(&mut reg, arm, tip, &Q0);
    (reg, arm, tip)
}

fn step(q: &[f64], dq: &DVector<f64>, h: f64) -> Vec<f64> {
    q.iter().zip(dq.iter()).map(|(q, d)| q + h * d).collect()
}

#[test]
fn joint_space_rows_on_positions_and_velocities() {
    let (reg, arm, _) = arm();
    let c = DMatrix::from_fn(2, N, |i, j| (i + j) as f64 * 0.1);
    let a = DMatrix::from_fn(1, N, |_, j| j as f64);
    let js = JointSpace {
        joints: arm,
        of: JointSpaceOf::Position,
        c: c.clone(),
        d: DVector::from_vec(vec![1.0, 2.0]),
        a: a.clone(),
        b: DVector::from_vec(vec![3.0]),
        e: DMatrix::zeros(0, N),
        f: DVector::zeros(0),
    };
    let t = fill_one(&js, &reg);
    let q = DVector::from_column_slice(&Q0);
    assert_eq!(t.cx, c);
    assert!((t.d[1] - (2.0 - (c.row(1) * &q)[0])).abs() < 1e-15);
    assert!((t.b[0] - (3.0 - (a.row(0) * &q)[0])).abs() < 1e-15);
    let t = fill_one(
        &JointSpace {
            of: JointSpaceOf::Velocity { dt: 0.01 },
            ..js
        },
        &reg,
    );
    assert!((&t.cx - &c * 100.0).amax() < 1e-12);
    assert_eq!(t.b[0], 3.0);
}

#[test]
fn cartesian_limits_rows_bound_the_twist() {
    let (reg, _, tip) = arm();
    let lim = CartesianLimits::cap(tip, 0.002, f64::INFINITY);
    let t = fill_one(&lim, &reg);
    let (_, jac) = chain::kinematics(&Q0);
    assert_eq!(t.b.len(), 6, "angular rows unlimited");
    for r in 0..3 {
        assert!((t.ax.row(r) - jac.row(r)).amax() < 1e-15);
        assert!((t.ax.row(3 + r) + jac.row(r)).amax() < 1e-15);
        assert_eq!((t.b[r], t.b[3 + r]), (0.002, 0.002));
    }
}

#[test]
fn stay_on_axis_rows_are_the_change_of_the_offset() {
    let (reg, _, tip) = arm();
    let axis = Unit::new_normalize(Vector3::new(1.0, 0.2, -0.3));
    let point = tip_pos(&Q0) + Vector3::new(0.0, 0.01, 0.02);
    let t = fill_one(
        &StayOnAxis {
            frame: tip,
            point,
            axis,
        },
        &reg,
    );
    // Each row is u_k' Jp for a unit u_k normal to the axis (recovered through Jp's
    // pseudo-inverse), with right-hand side -u_k'(p - a); applied to dq it is the
    // first-order change of u_k'p.
    let (_, jac) = chain::kinematics(&Q0);
    let jp_pinv = jac.rows(0, 3).transpose().pseudo_inverse(1e-12).unwrap();
    let dq = DVector::from_fn(N, |i, _| 0.3 - 0.1 * i as f64);
    let h = 1e-6;
    let d_tip = (tip_pos(&step(&Q0, &dq, h)) - tip_pos(&step(&Q0, &dq, -h))) / (2.0 * h);
    let off = tip_pos(&Q0) - point;
    for r in 0..2 {
        let u = &jp_pinv * t.ex.row(r).transpose();
        let u = Vector3::new(u[0], u[1], u[2]);
        assert!((u.norm() - 1.0).abs() < 1e-9 && u.dot(&axis).abs() < 1e-9);
        assert!((t.f[r] + u.dot(&off)).abs() < 1e-12);
        assert!(((t.ex.row(r) * &dq)[0] - u.dot(&d_tip)).abs() < 1e-6);
    }
}

/// An equality fixture's rooms in the report are minus its distances: the
/// tool 2 cm off its axis gives a smallest room of -2 cm (the depth its
/// violation reports), not an infinite room for having no inequality rows.
#[test]
fn an_axis_off_by_two_centimetres_has_a_room_of_minus_two() {
    let (reg, _, tip) = arm();
    let mut ctl = Controller::new(N, BackendKind::Dense);
    let axis = Vector3::z_axis();
    ctl.add(
        "axis",
        Box::new(StayOnAxis {
            frame: tip,
            point: tip_pos(&Q0) + Vector3::new(0.02, 0.0, 0.0),
            axis,
        }),
        true,
    )
    .unwrap();
    ctl.cycle(&reg).unwrap();
    let report = ctl.report().find(|r| r.name == "axis").unwrap();
    let rooms: Vec<f64> = report.rooms().collect();
    assert_eq!(rooms.len(), 2);
    let worst = rooms.iter().copied().fold(f64::INFINITY, f64::min);
    assert!((worst + 0.02).abs() < 1e-12, "{rooms:?}");
    assert!(rooms.iter().all(|r| *r <= 0.0));
    let v = ctl.violations().next().unwrap();
    assert!((v.worst_depth + worst).abs() < 1e-12);
}

#[test]
fn closest_point_on_a_triangle_matches_dense_sampling() {
    let (a, b, c) = (
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(0.2, 0.8, 0.1),
    );
    let mut rng = crate::common::rng::Rng::new(5);
    for _ in 0..50 {
        let p = Vector3::from_fn(|_, _| rng.uniform(-1.0, 2.0));
        let x = closest_on_triangle(&p, &a, &b, &c);
        let mut best = f64::INFINITY;
        for i in 0..=200 {
            for j in 0..=(200 - i) {
                let (u, v) = (i as f64 / 200.0, j as f64 / 200.0);
                best = best.min((a + (b - a) * u + (c - a) * v - p).norm());
            }
        }
        assert!(
            (x - p).norm() <= best + 1e-12 && (x - p).norm() >= best - 0.01,
            "{} vs {best}",
            (x - p).norm()
        );
    }
}

fn steps(arm: vfc::state::JointsId) -> Box<dyn Fixture> {
    Box::new(JointLimits {
        joints: arm,
        only: None,
        mode: LimitMode::Velocity {
            dt: 0.005,
            scale: 1.0,
        },
        softness: Softness::Hard,
    })
}

#[test]
fn the_tip_slides_along_an_axis_with_a_fixed_orientation_and_a_speed_cap() {
    let (mut reg, arm, tip) = arm();
    let goal = reg.add_frame("target", arm).unwrap();
    let start = chain::kinematics(&Q0).0;
    let axis = Unit::new_normalize(Vector3::new(0.0, 1.0, 0.0));
    reg.frame_mut(goal).pose = Isometry3::translation(
        start.translation.x + 0.05,
        start.translation.y + 0.05,
        start.translation.z,
    );
    let mut ctl = Controller::new(N, BackendKind::Dense);
    ctl.add("follow", chain::follow(tip, goal, 0.2), true)
        .unwrap();
    ctl.add(
        "axis",
        Box::new(StayOnAxis {
            frame: tip,
            point: start.translation.vector,
            axis,
        }),
        true,
    )
    .unwrap();
    ctl.add(
        "orientation",
        Box::new(FixOrientation {
            frame: tip,
            orientation: start.rotation,
            gain: 1.0,
        }),
        true,
    )
    .unwrap();
    ctl.add(
        "speed",
        Box::new(CartesianLimits::cap(tip, 0.001, f64::INFINITY)),
        true,
    )
    .unwrap();
    ctl.add("steps", steps(arm), true).unwrap();
    let mut last = start.translation.vector;
    let (mut off_axis, mut turned, mut fastest): (f64, f64, f64) = (0.0, 0.0, 0.0);
    run(&mut ctl, &mut reg, 150, |reg| {
        let f = reg.frame(tip);
        let rel = f.pose.translation.vector - start.translation.vector;
        off_axis = off_axis.max((rel - rel.dot(&axis) * axis.into_inner()).norm());
        turned = turned.max(f.pose.rotation.angle_to(&start.rotation));
        fastest = fastest.max((f.pose.translation.vector - last).amax());
        last = f.pose.translation.vector;
    });
    assert!(off_axis < 1e-4, "left the axis by {off_axis}");
    assert!(turned < 1e-4, "turned by {turned}");
    assert!(fastest <= 0.001 + 1e-5, "step {fastest}");
    let along = (reg.frame(tip).pose.translation.vector - start.translation.vector).dot(&axis);
    assert!(
        (along - 0.05).abs() < 2e-3,
        "reached {along} of 0.05 along the axis"
    );
}

#[test]
fn the_tip_does_not_enter_a_mesh() {
    let (mut reg, arm, tip) = arm();
    let goal = reg.add_frame("target", arm).unwrap();
    let p0 = tip_pos(&Q0);
    // A square slab face 3 cm below the tip, two triangles; the goal is beneath it.
    let z = p0.z - 0.03;
    let v = |x: f64, y: f64| Vector3::new(p0.x + x, p0.y + y, z);
    let mesh = Mesh {
        frame: tip,
        vertices: vec![v(-0.2, -0.2), v(0.2, -0.2), v(0.2, 0.2), v(-0.2, 0.2)],
        faces: vec![[0, 1, 2], [0, 2, 3]],
        influence: 0.05,
        clearance: 0.005,
        softness: Softness::Hard,
    };
    reg.frame_mut(goal).pose = Isometry3::translation(p0.x + 0.02, p0.y, p0.z - 0.1);
    let mut ctl = Controller::new(N, BackendKind::Dense);
    ctl.add("follow", chain::follow(tip, goal, 0.2), true)
        .unwrap();
    ctl.add("mesh", Box::new(mesh), true).unwrap();
    ctl.add("steps", steps(arm), true).unwrap();
    let mut lowest = f64::INFINITY;
    run(&mut ctl, &mut reg, 200, |reg| {
        lowest = lowest.min(reg.frame(tip).pose.translation.vector.z)
    });
    assert!(
        lowest >= z + 0.005 - 1e-4,
        "came within {} of the face",
        lowest - z
    );
    assert!(
        lowest <= z + 0.006,
        "rests on the clearance: {}",
        lowest - z
    );
}
