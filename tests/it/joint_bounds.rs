//! Hard joint limits written as the tableau's joint bounds by the controller:
//! the same step as the rows they replace, scaled for velocity mode, several
//! limits combined to the tightest, conflicts and violations named by fixture,
//! and a joint outside its limit by more than a step brought back.

use crate::common::{
    self,
    chain::{self, N},
};
use nalgebra::{Unit, Vector3};
use vfc::fixture::{JointLimits, LimitMode, Plane, Softness};
use vfc::optimizer::{BackendKind, ControlOptimizer, Reservation, Status, Tableau};
use vfc::runtime::{Controller, Mode, OnConflict};
use vfc::state::{FrameId, JointsId, Registry};

fn limits(joints: JointsId, mode: LimitMode) -> Box<JointLimits> {
    Box::new(JointLimits {
        joints,
        only: None,
        mode,
        softness: Softness::Hard,
    })
}

/// Follow a goal 20 cm below, under position limits and 2 rad/s over 10 ms,
/// with the tip kept above a hard plane `plane` m above its start (none for
/// `None`).
fn controller(plane: Option<f64>) -> (Controller, Registry, JointsId, FrameId) {
    let (mut reg, arm, tip, goal) = chain::registry();
    let q = [0.1, 0.5, -0.2, -1.2, 0.3, 1.0, 0.2];
    chain::set_q(&mut reg, arm, tip, &q);
    let start = reg.frame(tip).pose.translation.vector;
    reg.frame_mut(goal).pose =
        nalgebra::Isometry3::translation(start.x + 0.05, start.y, start.z - 0.2);
    let mut ctl = Controller::new(N, BackendKind::Dense);
    ctl.add("follow", chain::follow(tip, goal, 0.2), true)
        .unwrap();
    let absolute = LimitMode::Absolute { margin: 0.0 };
    ctl.add("limits", limits(arm, absolute), true).unwrap();
    let velocity = LimitMode::Velocity {
        dt: 0.01,
        scale: 1.0,
    };
    ctl.add("velocity", limits(arm, velocity), true).unwrap();
    if let Some(height) = plane {
        let floor = Plane {
            frame: tip,
            normal: Unit::new_normalize(Vector3::z()),
            point: Vector3::new(0.0, 0.0, start.z + height),
            softness: Softness::Hard,
        };
        ctl.add("floor", Box::new(floor), true).unwrap();
    }
    (ctl, reg, arm, tip)
}

/// `t` with its joint bounds written as rows `x_i <= Ux_i`, `-x_i <= -Lx_i`
/// after its own inequality rows, and no bounds.
fn as_rows(t: &Tableau) -> Tableau {
    let (n, r) = (t.n(), t.dims().rows);
    let upper: Vec<usize> = (0..n).filter(|&i| t.ux[i].is_finite()).collect();
    let lower: Vec<usize> = (0..n).filter(|&i| t.lx[i].is_finite()).collect();
    let extra = upper.len() + lower.len();
    let mut opt = ControlOptimizer::new(n, BackendKind::Dense);
    let size = Reservation {
        inequality: r.inequality + extra,
        ..r
    };
    opt.reset_indices();
    opt.reserve(size);
    opt.allocate();
    opt.reset_indices();
    let mut p = opt.piece(size).unwrap();
    p.cx().copy_from(&t.cx);
    p.d().copy_from(&t.d);
    p.cs().copy_from(&t.cs);
    p.ax().rows_mut(0, r.inequality).copy_from(&t.ax);
    p.as_().rows_mut(0, r.inequality).copy_from(&t.as_);
    p.b().rows_mut(0, r.inequality).copy_from(&t.b);
    p.ex().copy_from(&t.ex);
    p.es().copy_from(&t.es);
    p.f().copy_from(&t.f);
    p.ls().copy_from(&t.ls);
    p.us().copy_from(&t.us);
    let rows = upper.iter().map(|&i| (i, 1.0, t.ux[i]));
    let rows = rows.chain(lower.iter().map(|&i| (i, -1.0, -t.lx[i])));
    for (k, (i, sign, b)) in rows.enumerate() {
        p.ax()[(r.inequality + k, i)] = sign;
        p.b()[r.inequality + k] = b;
    }
    opt.tableau().clone()
}

#[test]
fn hard_joint_limits_are_bounds_and_give_the_step_of_their_rows() {
    let (mut ctl, mut reg, arm, tip) = controller(Some(-0.05));
    let mut q = reg.joints(arm).position.clone();
    let mut bound_active = 0;
    for _ in 0..150 {
        chain::set_q(&mut reg, arm, tip, q.as_slice());
        let sol = ctl.cycle(&reg).unwrap().clone();
        assert!(sol.status.is_optimal(), "{:?}", sol.status);
        let t = ctl.optimizer().tableau();
        assert_eq!(t.dims().rows.inequality, 1, "only the floor is a row");
        let j = reg.joints(arm);
        for i in 0..N {
            // The tightest of position and speed limits on each side.
            let up = (j.upper[i] - j.position[i]).min(0.02);
            let lo = (j.lower[i] - j.position[i]).max(-0.02);
            assert!((t.ux[i] - up).abs() < 1e-15 && (t.lx[i] - lo).abs() < 1e-15);
            assert!(sol.x[i] <= t.ux[i] + 1e-12 && sol.x[i] >= t.lx[i] - 1e-12);
            bound_active += usize::from(t.ux[i] - sol.x[i] < 1e-9 || sol.x[i] - t.lx[i] < 1e-9);
        }
        let reference = common::solve(&as_rows(t), BackendKind::Dense);
        assert!(reference.status.is_optimal());
        // The same problem: the same objective, and the same steps to within
        // what the damping (`1e-9 trace(C'C)`) fixes in the 4 directions the
        // 3 follow rows leave free.
        let gap = (&sol.x - &reference.x).amax();
        assert!(gap < 1e-6, "bounds and rows differ by {gap}");
        let scale = 1.0 + reference.objective.abs();
        assert!((sol.objective - reference.objective).abs() < 1e-10 * scale);
        q += &sol.x;
    }
    assert!(bound_active > 0, "some speed limit binds on the way");
}

#[test]
fn in_velocity_mode_the_bounds_are_speeds() {
    let (mut ctl, mut reg, arm, tip) = controller(Some(-0.05));
    let dt = 0.01;
    ctl.mode = Mode::Velocity { dt };
    let mut q = reg.joints(arm).position.clone();
    let mut fastest = 0.0_f64;
    for _ in 0..100 {
        chain::set_q(&mut reg, arm, tip, q.as_slice());
        let sol = ctl.cycle(&reg).unwrap().clone();
        assert!(sol.status.is_optimal(), "{:?}", sol.status);
        let t = ctl.optimizer().tableau();
        assert!(t.ux.iter().all(|u| *u <= 2.0 + 1e-12), "2 rad/s at most");
        fastest = fastest.max(sol.x.amax());
        assert!(sol.x.amax() <= 2.0 + 1e-9, "{}", sol.x.amax());
        q += &sol.x * dt;
    }
    assert!(fastest > 1.99, "the speed limit binds: {fastest}");
}

/// A plane out of reach under the speed limits, holding still: the conflict
/// names the floor and the limit that binds, through the bound it wrote.
#[test]
fn a_conflict_through_a_bound_names_its_fixture() {
    let (mut ctl, reg, ..) = controller(Some(0.5));
    let names = holds_still(&mut ctl, &reg);
    assert!(
        names.contains(&"floor") && names.contains(&"velocity"),
        "{names:?}"
    );
    assert!(!names.contains(&"follow"), "{names:?}");
}

/// One cycle holding still on conflicts: infeasible, `dq = 0`; the fixtures
/// in conflict.
fn holds_still<'a>(ctl: &'a mut Controller, reg: &Registry) -> Vec<&'a str> {
    ctl.on_conflict = OnConflict::HoldStill;
    let sol = ctl.cycle(reg).unwrap().clone();
    assert!(
        matches!(sol.status, Status::Infeasible(_)),
        "{:?}",
        sol.status
    );
    assert!(sol.x.iter().all(|v| *v == 0.0));
    ctl.conflicting_fixtures().collect()
}

/// Joint 1 starts 0.1 rad beyond its upper limit, five steps of 0.02 rad:
/// position and speed bounds cross. Recovering, the position limits become
/// rows for that cycle and the levels' recovery moves the joint back at its
/// full speed, no faster; holding still, it is an infeasibility naming both
/// limits. The report shows the limit's room.
#[test]
fn a_joint_beyond_its_limit_by_more_than_a_step_is_brought_back() {
    let (mut ctl, mut reg, arm, tip) = controller(None);
    let mut q = reg.joints(arm).position.clone();
    q[0] = 2.6;
    chain::set_q(&mut reg, arm, tip, q.as_slice());
    ctl.limit_tolerance = 1.0;
    let sol = ctl.cycle(&reg).unwrap().clone();
    assert_eq!(sol.status, Status::Recovering);
    assert!(
        (sol.x[0] + 0.02).abs() < 1e-9,
        "joint 1 moves back at 2 rad/s: {}",
        sol.x[0]
    );
    assert!(sol.x.amax() <= 0.02 + 1e-12, "no joint beyond its speed");
    let t = ctl.optimizer().tableau();
    assert_eq!(
        t.dims().rows.inequality,
        2 * N,
        "the position limits as rows"
    );
    let names: Vec<&str> = ctl.conflicting_fixtures().collect();
    assert_eq!(names, ["limits"], "the position limit gives way");
    let room = ctl.report().find(|r| r.name == "limits").unwrap();
    let worst = room.rooms().fold(f64::INFINITY, f64::min);
    assert!((worst + 0.1).abs() < 1e-12, "0.1 rad outside: {worst}");
    let violated: Vec<_> = ctl.violations().map(|v| v.name.to_string()).collect();
    assert!(violated.contains(&"limits".to_string()), "{violated:?}");

    let names = holds_still(&mut ctl, &reg);
    assert!(
        names.contains(&"limits") && names.contains(&"velocity"),
        "{names:?}"
    );
}

/// Softened, or put below the top level, joint limits stay rows.
#[test]
fn soft_or_lower_priority_limits_stay_rows() {
    let (mut ctl, reg, ..) = controller(Some(-0.05));
    let velocity = ctl.id("velocity").unwrap();
    ctl.set_priority(velocity, Some(2));
    ctl.cycle(&reg).unwrap();
    let t = ctl.optimizer().tableau();
    assert_eq!(
        t.dims().rows.inequality,
        1 + 2 * N,
        "floor and 14 speed rows"
    );
    assert!(t.ux.iter().all(|u| *u > 0.02), "only the position bounds");
}

/// `joint_rows` rows with one non-zero entry are bounds (`2 q2 <= 1` and
/// `-q3 <= 0.4` on positions after the step), the others stay rows; the
/// step is the one of the same rows all written as rows.
#[test]
fn joint_rows_of_one_joint_are_bounds() {
    let (reg, arm, ..) = chain::registry();
    let q = reg.joints(arm).position.clone();
    let text = "constraint r {\n    joint_rows all matrix ((0, 2, 0, 0, 0, 0, 0), \
                (0, 0, -1, 0, 0, 0, 0), (1, 1, 0, 0, 0, 0, 0)) rhs (1, 0.4, 0.2);\n}\n";
    let mut ctl = Controller::new(N, BackendKind::Dense);
    ctl.load_str("r.vf", text, &reg).unwrap();
    let sol = ctl.cycle(&reg).unwrap().clone();
    let t = ctl.optimizer().tableau();
    assert_eq!(t.dims().rows.inequality, 1, "q1 + q2 <= 0.2 stays a row");
    assert!((t.ux[1] - (0.5 - q[1])).abs() < 1e-15);
    assert!((t.lx[2] - (-0.4 - q[2])).abs() < 1e-15);
    let finite = t.lx.iter().chain(t.ux.iter()).filter(|v| v.is_finite());
    assert_eq!(finite.count(), 2);
    let reference = common::solve(&as_rows(t), BackendKind::Dense);
    assert_eq!(sol.status, reference.status);
    assert!((&sol.x - &reference.x).amax() < 1e-9);
}

/// Going in and out of crossed bounds switches the tableau between bounds and
/// rows; after each form has been seen once, neither allocates.
#[test]
fn switching_between_bounds_and_rows_allocates_nothing() {
    use vfc::alloc_counter::allocations;
    let (mut ctl, mut reg, arm, tip) = controller(None);
    ctl.limit_tolerance = 1.0;
    let inside = reg.joints(arm).position.clone();
    let mut outside = inside.clone();
    outside[0] = 2.6;
    // Allocations of the cycles alone (writing the kinematics allocates).
    let mut cycle = |q: &nalgebra::DVector<f64>| {
        chain::set_q(&mut reg, arm, tip, q.as_slice());
        let before = allocations();
        let status = ctl.cycle(&reg).unwrap().status;
        (status, allocations() - before)
    };
    for _ in 0..2 {
        assert!(cycle(&inside).0.is_optimal());
        assert_eq!(cycle(&outside).0, Status::Recovering);
    }
    for _ in 0..3 {
        let (status, allocated) = cycle(&inside);
        assert!(
            status.is_optimal() && allocated == 0,
            "{status:?} {allocated}"
        );
        let (status, allocated) = cycle(&outside);
        assert!(
            status == Status::Recovering && allocated == 0,
            "{status:?} {allocated}"
        );
    }
}

/// A joint-limit fixture on some joints (`only`) bounds those joints alone,
/// and two such fixtures on different joints each write their own.
#[test]
fn limits_on_some_joints_bound_only_those() {
    let (mut reg, arm, tip, goal) = chain::registry();
    chain::set_q(&mut reg, arm, tip, &[0.1, 0.5, -0.2, -1.2, 0.3, 1.0, 0.2]);
    reg.frame_mut(goal).pose = reg.frame(tip).pose;
    let mut ctl = Controller::new(N, BackendKind::Dense);
    ctl.add("follow", chain::follow(tip, goal, 0.2), true)
        .unwrap();
    let step = |lower, upper, only: Vec<usize>| {
        Box::new(JointLimits {
            joints: arm,
            only: Some(only),
            mode: LimitMode::Step { lower, upper },
            softness: Softness::Hard,
        })
    };
    ctl.add("first", step(-0.01, 0.02, vec![0, 2]), true)
        .unwrap();
    ctl.add("last", step(-0.03, f64::INFINITY, vec![6]), true)
        .unwrap();
    let sol = ctl.cycle(&reg).unwrap().clone();
    assert!(sol.status.is_optimal(), "{:?}", sol.status);
    let t = ctl.optimizer().tableau();
    assert_eq!(t.dims().rows.inequality, 0, "every limit is a bound");
    for i in 0..N {
        let (lo, up) = match i {
            0 | 2 => (-0.01, 0.02),
            6 => (-0.03, f64::INFINITY),
            _ => (f64::NEG_INFINITY, f64::INFINITY),
        };
        assert_eq!((t.lx[i], t.ux[i]), (lo, up), "joint {i}");
    }
}
