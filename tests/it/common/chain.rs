//! A 7-joint spatial arm for tests: forward kinematics and its geometric
//! Jacobian, computed here independently of the library.
#![allow(dead_code)]

use nalgebra::{DMatrix, Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use vfc::fixture::{Context, Fixture, Follow, FollowRows};
use vfc::optimizer::{BackendKind, ControlOptimizer, Tableau};
use vfc::runtime::Controller;
use vfc::state::{FrameId, JointState, JointsId, Registry};

pub const N: usize = 7;

fn axis(i: usize) -> Vector3<f64> {
    if i.is_multiple_of(2) {
        Vector3::z()
    } else {
        Vector3::y()
    }
}

fn link(i: usize) -> Vector3<f64> {
    [
        Vector3::new(0.0, 0.0, 0.33),
        Vector3::new(0.0, 0.0, 0.3),
        Vector3::new(0.08, 0.0, 0.0),
        Vector3::new(-0.08, 0.0, 0.38),
        Vector3::new(0.0, 0.0, 0.0),
        Vector3::new(0.09, 0.0, 0.0),
        Vector3::new(0.0, 0.0, 0.1),
    ][i]
}

/// Tip pose and `6 x 7` Jacobian (rows [v; w] in base coordinates) at `q`.
pub fn kinematics(q: &[f64]) -> (Isometry3<f64>, DMatrix<f64>) {
    let mut t = Isometry3::identity();
    let mut origins = Vec::new();
    let mut zs = Vec::new();
    for (i, &qi) in q.iter().enumerate().take(N) {
        origins.push(t.translation.vector);
        zs.push(t.rotation * axis(i));
        let rot = UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis(i)), qi);
        let l = link(i);
        t = t
            * Isometry3::from_parts(Translation3::identity(), rot)
            * Isometry3::translation(l.x, l.y, l.z);
    }
    let p = t.translation.vector;
    let mut j = DMatrix::zeros(6, N);
    for i in 0..N {
        let v = zs[i].cross(&(p - origins[i]));
        for r in 0..3 {
            j[(r, i)] = v[r];
            j[(3 + r, i)] = zs[i][r];
        }
    }
    (t, j)
}

/// A registry with the arm's joints (limits +-2.5 rad, 2 rad/s), its tip frame
/// and a goal frame.
pub fn registry() -> (Registry, JointsId, FrameId, FrameId) {
    let mut reg = Registry::new();
    let mut joints = JointState::new((0..N).map(|i| format!("j{}", i + 1)));
    for i in 0..N {
        joints.set_limits(i, -2.5, 2.5, 2.0).unwrap();
    }
    let arm = reg.add_joints("arm", joints).unwrap();
    let tip = reg.add_frame("tip", arm).unwrap();
    let goal = reg.add_frame("goal", arm).unwrap();
    (reg, arm, tip, goal)
}

/// The registry the example fixture sets (`fixtures/vf`) load into: the arm
/// with `tip`, `goal`, `table` and `workspace` frames and a `wrench` sensor,
/// at a start `q` with the goal 3 cm ahead, 1 cm aside and 2 cm below the tip.
pub fn examples_registry() -> (Registry, JointsId, FrameId, Vec<f64>) {
    let (mut reg, arm, tip, goal) = registry();
    reg.add_frame("table", arm).unwrap();
    reg.add_frame("workspace", arm).unwrap();
    reg.add_sensor("wrench", vfc::state::SensorKind::Wrench)
        .unwrap();
    let q = vec![0.1, 0.5, -0.2, -1.2, 0.3, 1.0, 0.2];
    set_q(&mut reg, arm, tip, &q);
    let mut goal_pose = reg.frame(tip).pose;
    goal_pose.translation.vector += nalgebra::Vector3::new(0.03, 0.01, -0.02);
    reg.frame_mut(goal).pose = goal_pose;
    (reg, arm, tip, q)
}

/// Writes `q` and the tip's kinematics into the registry.
pub fn set_q(reg: &mut Registry, arm: JointsId, tip: FrameId, q: &[f64]) {
    reg.joints_mut(arm).position.copy_from_slice(q);
    let (pose, jac) = kinematics(q);
    let f = reg.frame_mut(tip);
    f.pose = pose;
    f.jacobian.copy_from(&jac);
}

/// The arm's tip position at `q`.
pub fn tip_pos(q: &[f64]) -> Vector3<f64> {
    kinematics(q).0.translation.vector
}

/// The tableau one fixture fills on its own, for the arm's `N` joints.
pub fn fill_one(fixture: &dyn Fixture, reg: &Registry) -> Tableau {
    let ctx = Context {
        state: reg,
        groups: &[],
        group_sizes: &[],
        bounds: vfc::fixture::BoundUse::None,
    };
    let size = fixture.reservation(&ctx);
    let mut opt = ControlOptimizer::new(N, BackendKind::Dense);
    opt.reset_indices();
    opt.reserve(size);
    opt.allocate();
    opt.reset_indices();
    let mut piece = opt.piece(size).unwrap();
    fixture.fill(&ctx, &mut piece);
    opt.tableau().clone()
}

/// Runs `cycles` cycles of `ctl` on the arm from its registered joint positions,
/// integrating each optimal `dq`; calls `each` after every cycle.
pub fn run(
    ctl: &mut Controller,
    reg: &mut Registry,
    cycles: usize,
    mut each: impl FnMut(&Registry),
) {
    let (arm, tip) = (reg.joints_id("arm").unwrap(), reg.frame_id("tip").unwrap());
    let mut q = reg.joints(arm).position.clone();
    for _ in 0..cycles {
        set_q(reg, arm, tip, q.as_slice());
        let sol = ctl.cycle(reg).expect("cycle").clone();
        assert!(sol.status.is_optimal(), "{:?}", sol.status);
        q += &sol.x;
        set_q(reg, arm, tip, q.as_slice());
        each(reg);
    }
}

/// A translation-only follow of `goal` by `current` with weight 1.
pub fn follow(current: FrameId, goal: FrameId, gain: f64) -> Box<dyn Fixture> {
    Box::new(Follow {
        current,
        goal,
        rows: FollowRows::Translation,
        gain,
        weight: 1.0,
    })
}
