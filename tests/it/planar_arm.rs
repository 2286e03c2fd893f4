//! A planar 3-link arm under the controller: follow converges to its goal,
//! joint limits hold, a tracked surface plane is respected, and commands sent
//! from another thread while cycles run are applied between cycles.

use crate::common;

use common::chain;
use nalgebra::{DMatrix, Isometry3, UnitQuaternion, Vector3};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use vfc::fixture::{FramePlane, JointLimits, LimitMode, Softness};
use vfc::optimizer::BackendKind;
use vfc::runtime::{Command, Controller};
use vfc::state::{FrameId, JointState, JointsId, Registry};

const LINKS: [f64; 3] = [0.4, 0.3, 0.2];

/// Tip position and Jacobian of the planar arm (joints about z, links along x).
fn planar(q: &[f64]) -> (Vector3<f64>, DMatrix<f64>) {
    let mut p = Vector3::zeros();
    let mut angle = 0.0;
    let mut joints = [Vector3::zeros(); 3];
    for i in 0..3 {
        joints[i] = p;
        angle += q[i];
        p += LINKS[i] * Vector3::new(angle.cos(), angle.sin(), 0.0);
    }
    let mut j = DMatrix::zeros(6, 3);
    for i in 0..3 {
        let v = Vector3::z().cross(&(p - joints[i]));
        j[(0, i)] = v.x;
        j[(1, i)] = v.y;
        j[(5, i)] = 1.0;
    }
    (p, j)
}

fn setup() -> (Registry, JointsId, FrameId, FrameId) {
    let mut reg = Registry::new();
    let mut joints = JointState::new(["shoulder", "elbow", "wrist"]);
    for i in 0..3 {
        joints.set_limits(i, -2.0, 2.0, 1.0).unwrap();
    }
    let arm = reg.add_joints("arm", joints).unwrap();
    let tip = reg.add_frame("tip", arm).unwrap();
    let goal = reg.add_frame("goal", arm).unwrap();
    (reg, arm, tip, goal)
}

fn set(reg: &mut Registry, arm: JointsId, tip: FrameId, q: &[f64]) {
    reg.joints_mut(arm).position.copy_from_slice(q);
    let (p, j) = planar(q);
    let f = reg.frame_mut(tip);
    f.pose = Isometry3::translation(p.x, p.y, p.z);
    f.jacobian.copy_from(&j);
}

#[test]
fn follow_converges_within_the_joint_limits() {
    let (mut reg, arm, tip, goal) = setup();
    let mut q = vec![0.3, 0.6, -0.4];
    reg.frame_mut(goal).pose = Isometry3::translation(0.2, 0.6, 0.0);
    let mut ctl = Controller::new(3, BackendKind::Dense);
    ctl.add("follow", chain::follow(tip, goal, 0.3), true)
        .unwrap();
    ctl.add(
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
    ctl.add(
        "speed",
        Box::new(JointLimits {
            joints: arm,
            only: None,
            mode: LimitMode::Velocity {
                dt: 0.01,
                scale: 1.0,
            },
            softness: Softness::Hard,
        }),
        true,
    )
    .unwrap();
    for _ in 0..400 {
        set(&mut reg, arm, tip, &q);
        let sol = ctl.cycle(&reg).unwrap();
        assert!(sol.status.is_optimal());
        for (qi, dq) in q.iter_mut().zip(sol.x.iter()) {
            *qi += dq;
        }
        assert!(q.iter().all(|v| v.abs() <= 2.0 + 1e-12), "q = {q:?}");
    }
    let (p, _) = planar(&q);
    assert!(
        (p - Vector3::new(0.2, 0.6, 0.0)).norm() < 1e-6,
        "tip at {p}"
    );
}

#[test]
fn a_tracked_surface_plane_is_respected() {
    let (mut reg, arm, tip, goal) = setup();
    let surface = reg.add_frame("wall", arm).unwrap();
    // A wall x >= 0.5 carried by a frame whose z axis points along +x.
    let rot = UnitQuaternion::rotation_between(&Vector3::z(), &Vector3::x()).unwrap();
    reg.frame_mut(surface).pose = Isometry3::from_parts(Vector3::new(0.5, 0.0, 0.0).into(), rot);
    reg.frame_mut(goal).pose = Isometry3::translation(0.2, 0.5, 0.0);
    let mut q = vec![0.2, 0.3, 0.2];
    assert!(planar(&q).0.x > 0.5);
    let mut ctl = Controller::new(3, BackendKind::Dense);
    ctl.add("follow", chain::follow(tip, goal, 0.3), true)
        .unwrap();
    ctl.add(
        "wall",
        Box::new(FramePlane {
            frame: tip,
            surface,
            softness: Softness::Hard,
        }),
        true,
    )
    .unwrap();
    ctl.add(
        "speed",
        Box::new(JointLimits {
            joints: arm,
            only: None,
            mode: LimitMode::Velocity {
                dt: 0.01,
                scale: 1.0,
            },
            softness: Softness::Hard,
        }),
        true,
    )
    .unwrap();
    let mut lowest = f64::INFINITY;
    for _ in 0..300 {
        set(&mut reg, arm, tip, &q);
        let sol = ctl.cycle(&reg).unwrap();
        for (qi, dq) in q.iter_mut().zip(sol.x.iter()) {
            *qi += dq;
        }
        lowest = lowest.min(planar(&q).0.x);
    }
    assert!(lowest >= 0.5 - 1e-4, "crossed the wall to x = {lowest}");
    assert!((lowest - 0.5).abs() < 1e-3, "pressed against it");
}

#[test]
fn commands_sent_while_cycles_run_take_effect_between_cycles() {
    let (mut reg, arm, tip, goal) = setup();
    let q = vec![0.3, 0.6, -0.4];
    set(&mut reg, arm, tip, &q);
    reg.frame_mut(goal).pose = Isometry3::translation(0.2, 0.6, 0.0);
    let mut ctl = Controller::new(3, BackendKind::Dense);
    let follow = ctl
        .add("follow", chain::follow(tip, goal, 0.3), true)
        .unwrap();
    ctl.add(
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
    let sender = ctl.sender();
    let done = Arc::new(AtomicBool::new(false));
    let flag = done.clone();
    let worker = std::thread::spawn(move || {
        let send = |mut c: Command| {
            while let Err(back) = sender.send(c) {
                c = back.into_command();
                std::thread::yield_now();
            }
        };
        for k in 0..200 {
            send(if k % 2 == 0 {
                Command::Deactivate(follow)
            } else {
                Command::Activate(follow)
            });
            std::thread::yield_now();
        }
        send(Command::Deactivate(follow));
        flag.store(true, Ordering::SeqCst);
    });
    let mut cycles = 0;
    while !done.load(Ordering::SeqCst) || cycles < 50 {
        let moving = ctl.cycle(&reg).unwrap().x.amax() > 0.0;
        assert!(ctl.optimizer().solution().status.is_optimal());
        // Every cycle sees the fixture either on or off, never half applied.
        assert_eq!(moving, ctl.is_active(follow) == Some(true));
        cycles += 1;
    }
    worker.join().unwrap();
    ctl.cycle(&reg).unwrap();
    assert_eq!(ctl.is_active(follow), Some(false), "the last command wins");
    assert_eq!(ctl.cycle(&reg).unwrap().x.amax(), 0.0);
}
