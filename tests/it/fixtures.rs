//! The fixture library: each kind's rows against finite differences of its
//! geometric quantity, and the behaviour of a 7-joint arm under the controller.

use crate::common;

use common::chain::{self, N, fill_one};
use nalgebra::{DVector, Isometry3, Unit, Vector3};
use vfc::fixture::{Follow, FollowRows, JointLimits, LimitMode, Plane, SlackGroup, Softness};
use vfc::optimizer::BackendKind;
use vfc::runtime::{Command, Controller, ControllerError};
use vfc::state::StateError;

const Q0: [f64; N] = [0.1, 0.5, -0.2, -1.2, 0.3, 1.0, 0.2];

fn random_dq(seed: u64) -> DVector<f64> {
    let mut rng = crate::common::rng::Rng::new(seed);
    DVector::from_fn(N, |_, _| rng.uniform(-1.0, 1.0))
}

#[test]
fn plane_row_is_the_first_order_change_of_the_distance() {
    let (mut reg, arm, tip, _) = chain::registry();
    chain::set_q(&mut reg, arm, tip, &Q0);
    let normal = Unit::new_normalize(Vector3::new(0.2, -0.3, 1.0));
    let point = Vector3::new(0.1, 0.0, 0.2);
    let plane = Plane {
        frame: tip,
        normal,
        point,
        softness: Softness::Hard,
    };
    let t = fill_one(&plane, &reg);
    let dist = |q: &[f64]| normal.dot(&(chain::kinematics(q).0.translation.vector - point));
    assert!((t.b[0] - dist(&Q0)).abs() < 1e-12);
    for seed in 0..5 {
        let dq = random_dq(seed);
        let h = 1e-6;
        let q1: Vec<f64> = Q0.iter().zip(dq.iter()).map(|(q, d)| q + h * d).collect();
        let fd = (dist(&q1) - dist(&Q0)) / h;
        let row = -(t.ax.row(0) * &dq)[0];
        assert!((fd - row).abs() < 1e-5, "fd {fd} row {row}");
    }
}

#[test]
fn follow_rows_are_the_first_order_change_of_the_pose() {
    let (mut reg, arm, tip, goal) = chain::registry();
    chain::set_q(&mut reg, arm, tip, &Q0);
    reg.frame_mut(goal).pose = Isometry3::translation(0.3, 0.2, 0.6);
    let follow = Follow {
        current: tip,
        goal,
        rows: FollowRows::Both,
        gain: 0.5,
        weight: 4.0,
    };
    let t = fill_one(&follow, &reg);
    let p = chain::kinematics(&Q0).0;
    let error = Vector3::new(0.3, 0.2, 0.6) - p.translation.vector;
    for r in 0..3 {
        assert!((t.d[r] - 2.0 * 0.5 * error[r]).abs() < 1e-12);
    }
    let rot_err = (reg.frame(goal).pose.rotation * p.rotation.inverse()).scaled_axis();
    assert!((t.d[3] - 2.0 * 0.5 * rot_err[0]).abs() < 1e-12);
    let dq = random_dq(9);
    let h = 1e-6;
    let q1: Vec<f64> = Q0.iter().zip(dq.iter()).map(|(q, d)| q + h * d).collect();
    let p1 = chain::kinematics(&q1).0;
    let fd_v = (p1.translation.vector - p.translation.vector) / h;
    let fd_w = (p1.rotation * p.rotation.inverse()).scaled_axis() / h;
    let rows = &t.cx * &dq / 2.0;
    for r in 0..3 {
        assert!((rows[r] - fd_v[r]).abs() < 1e-5);
        assert!((rows[3 + r] - fd_w[r]).abs() < 1e-5);
    }
}

/// Translation alone and rotation alone are the first and the last three
/// rows of both, `Cx` and `d`.
#[test]
fn follow_rows_of_one_kind_are_those_rows_of_both() {
    let (mut reg, arm, tip, goal) = chain::registry();
    chain::set_q(&mut reg, arm, tip, &Q0);
    reg.frame_mut(goal).pose =
        Isometry3::new(Vector3::new(0.3, 0.2, 0.6), Vector3::new(0.1, -0.2, 0.3));
    let follow = |rows| Follow {
        current: tip,
        goal,
        rows,
        gain: 0.5,
        weight: 4.0,
    };
    let both = fill_one(&follow(FollowRows::Both), &reg);
    for (rows, first) in [(FollowRows::Translation, 0), (FollowRows::Rotation, 3)] {
        let t = fill_one(&follow(rows), &reg);
        assert_eq!(t.cx.nrows(), 3);
        for r in 0..3 {
            assert_eq!(t.d[r], both.d[first + r]);
            for c in 0..N {
                assert_eq!(t.cx[(r, c)], both.cx[(first + r, c)], "{rows:?} ({r}, {c})");
            }
        }
    }
}

#[test]
fn joint_limit_rows_bound_the_step_by_the_distance_to_the_limits() {
    let (mut reg, arm, tip, _) = chain::registry();
    chain::set_q(&mut reg, arm, tip, &Q0);
    reg.joints_mut(arm)
        .set_limits(6, f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY)
        .unwrap();
    let limits = JointLimits {
        joints: arm,
        only: None,
        mode: LimitMode::Absolute { margin: 0.0 },
        softness: Softness::Hard,
    };
    let t = fill_one(&limits, &reg);
    assert_eq!(t.b.len(), 12, "the unlimited joint gives no rows");
    assert_eq!(t.ax[(0, 0)], 1.0);
    assert!((t.b[0] - (2.5 - Q0[0])).abs() < 1e-15);
    assert_eq!(t.ax[(6, 0)], -1.0);
    assert!((t.b[6] - (Q0[0] + 2.5)).abs() < 1e-15);
    let vel = JointLimits {
        joints: arm,
        only: None,
        mode: LimitMode::Velocity {
            dt: 0.01,
            scale: 1.0,
        },
        softness: Softness::Hard,
    };
    let t = fill_one(&vel, &reg);
    assert_eq!(t.b.len(), 12);
    assert!((t.b[3] - 0.02).abs() < 1e-15);
}

/// Runs `cycles` cycles, integrating dq into q; returns the tip heights.
fn run(
    ctl: &mut Controller,
    reg: &mut vfc::state::Registry,
    q: &mut [f64],
    cycles: usize,
) -> Vec<f64> {
    let (arm, tip) = (reg.joints_id("arm").unwrap(), reg.frame_id("tip").unwrap());
    let mut heights = Vec::new();
    for _ in 0..cycles {
        chain::set_q(reg, arm, tip, q);
        let sol = ctl.cycle(reg).expect("cycle").clone();
        assert!(sol.status.is_optimal(), "{:?}", sol.status);
        for (qi, dq) in q.iter_mut().zip(sol.x.iter()) {
            *qi += dq;
        }
        chain::set_q(reg, arm, tip, q);
        heights.push(reg.frame(tip).pose.translation.vector.z);
    }
    heights
}

fn teleop(softness: Softness) -> (Controller, vfc::state::Registry, Vec<f64>, f64) {
    let (mut reg, arm, tip, goal) = chain::registry();
    let q = Q0.to_vec();
    chain::set_q(&mut reg, arm, tip, &q);
    let start = reg.frame(tip).pose.translation.vector;
    let floor = start.z - 0.05;
    // The goal lies 0.2 m below the start, behind the plane.
    reg.frame_mut(goal).pose = Isometry3::translation(start.x + 0.05, start.y, start.z - 0.2);
    let mut ctl = Controller::new(N, BackendKind::Dense);
    let follow = Follow {
        current: tip,
        goal,
        rows: FollowRows::Translation,
        gain: 0.2,
        weight: 1.0,
    };
    ctl.add("follow", Box::new(follow), true).unwrap();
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
        "velocity",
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
    let plane = Plane {
        frame: tip,
        normal: Unit::new_normalize(Vector3::z()),
        point: Vector3::new(0.0, 0.0, floor),
        softness,
    };
    ctl.add("floor", Box::new(plane), true).unwrap();
    (ctl, reg, q, floor)
}

#[test]
fn the_arm_follows_down_to_the_plane_and_never_crosses_it() {
    let (mut ctl, mut reg, mut q, floor) = teleop(Softness::Hard);
    let heights = run(&mut ctl, &mut reg, &mut q, 300);
    // The row is the plane to first order; a 0.02 rad step overshoots it by its
    // second-order term, about 0.1 mm here, which the next cycle takes back.
    let lowest = heights.iter().cloned().fold(f64::MAX, f64::min);
    assert!(lowest >= floor - 1e-4, "lowest {lowest}, floor {floor}");
    assert!(
        (heights.last().unwrap() - floor).abs() < 1e-3,
        "ends on the plane"
    );
    let arm = reg.joints_id("arm").unwrap();
    let j = reg.joints(arm);
    assert!((0..N).all(|i| j.position[i] >= j.lower[i] && j.position[i] <= j.upper[i]));
}

#[test]
fn a_soft_plane_is_crossed_by_at_most_its_slack_limit() {
    let (mut ctl, mut reg, mut q, floor) = teleop(Softness::Own {
        cost: 1.0,
        limit: 0.01,
    });
    let heights = run(&mut ctl, &mut reg, &mut q, 300);
    let lowest = heights.iter().cloned().fold(f64::MAX, f64::min);
    assert!(lowest < floor - 1e-3, "the slack is used");
    assert!(
        lowest >= floor - 0.01 - 1e-4,
        "lowest {lowest}, floor {floor}"
    );
}

#[test]
fn a_slack_group_shared_by_two_planes_is_reserved_once() {
    let (mut reg, arm, tip, _) = chain::registry();
    chain::set_q(&mut reg, arm, tip, &Q0);
    let z = reg.frame(tip).pose.translation.vector.z;
    for (above, feasible) in [(0.01, true), (0.5, false)] {
        let mut ctl = Controller::new(N, BackendKind::Dense);
        // Hold still names every row of the conflict, the joint limits too.
        ctl.on_conflict = vfc::runtime::OnConflict::HoldStill;
        let group = ctl.add_slack_group(SlackGroup {
            size: 1,
            cost: 3.0,
            lower: 0.0,
            upper: 0.02,
        });
        ctl.add(
            "steps",
            Box::new(JointLimits {
                joints: arm,
                only: None,
                mode: LimitMode::Velocity {
                    dt: 0.001,
                    scale: 1.0,
                },
                softness: Softness::Hard,
            }),
            true,
        )
        .unwrap();
        for (name, normal) in [("a", Vector3::z()), ("b", Vector3::new(0.0, 0.3, 1.0))] {
            let point = Vector3::new(0.0, 0.0, z + above);
            let p = Plane {
                frame: tip,
                normal: Unit::new_normalize(normal),
                point,
                softness: Softness::Group(group),
            };
            ctl.add(name, Box::new(p), true).unwrap();
        }
        let sol = ctl.cycle(&reg).unwrap().clone();
        let t = ctl.optimizer().tableau();
        assert_eq!(t.dims().ns(), 1, "one slack for the group");
        // The step limits are joint bounds; the rows are the two planes, both
        // coupled to slack 0.
        assert_eq!(t.dims().rows.inequality, 2);
        assert_eq!((t.as_[(0, 0)], t.as_[(1, 0)]), (-1.0, -1.0));
        assert!(t.ux.iter().zip(&t.lx).all(|(u, l)| *u > 0.0 && *l == -*u));
        assert_eq!(t.cs[(0, 0)], 3.0);
        assert_eq!((t.ls[0], t.us[0]), (0.0, 0.02));
        if feasible {
            // 1 cm in one 1 ms step is out of reach (2 mrad per joint): the slack
            // takes the rest, and its cost is the objective.
            assert!(sol.status.is_optimal(), "{:?}", sol.status);
            assert!(
                sol.s[0] > 0.0 && sol.s[0] <= 0.02 + 1e-12,
                "s = {}",
                sol.s[0]
            );
            assert!((sol.objective - 9.0 * sol.s[0] * sol.s[0]).abs() < 1e-12);
        } else {
            assert!(!sol.status.is_optimal());
            assert!(sol.x.iter().all(|v| *v == 0.0));
            let names: Vec<&str> = ctl.conflicting_fixtures().collect();
            assert!(
                names.contains(&"a") && names.contains(&"steps"),
                "{names:?}"
            );
        }
    }
}

#[test]
fn commands_from_another_thread_apply_at_the_next_cycle() {
    let (mut ctl, mut reg, mut q, _) = teleop(Softness::Hard);
    let follow = ctl.id("follow").unwrap();
    let sender = ctl.sender();
    run(&mut ctl, &mut reg, &mut q, 2);
    std::thread::spawn(move || sender.send(Command::Deactivate(follow)).unwrap())
        .join()
        .unwrap();
    assert_eq!(
        ctl.is_active(follow),
        Some(true),
        "not before the next cycle"
    );
    let (arm, tip) = (reg.joints_id("arm").unwrap(), reg.frame_id("tip").unwrap());
    chain::set_q(&mut reg, arm, tip, &q);
    let sol = ctl.cycle(&reg).unwrap().clone();
    assert_eq!(ctl.is_active(follow), Some(false));
    assert!(sol.x.amax() < 1e-9, "nothing left to pull the arm");
}

#[test]
fn a_bad_state_refuses_the_cycle_and_names_the_frame() {
    let (mut ctl, mut reg, _, _) = teleop(Softness::Hard);
    let tip = reg.frame_id("tip").unwrap();
    assert!(
        ctl.cycle(&reg).unwrap().x.amax() > 0.0,
        "a good cycle moves"
    );
    reg.frame_mut(tip).jacobian[(2, 3)] = f64::NAN;
    let err = ctl.cycle(&reg).unwrap_err();
    let sol = ctl.optimizer().solution();
    assert_eq!(sol.status, vfc::optimizer::Status::Refused);
    assert!(
        sol.x.iter().all(|v| *v == 0.0),
        "the refused cycle holds still"
    );
    assert!(
        matches!(&err, ControllerError::State(StateError::NotFinite { name, .. }) if &**name == "tip"),
        "{err}"
    );
    reg.frame_mut(tip).jacobian = nalgebra::DMatrix::zeros(6, 3);
    assert!(matches!(
        ctl.cycle(&reg).unwrap_err(),
        ControllerError::State(StateError::Shape { .. })
    ));
}

#[test]
fn velocity_mode_gives_the_increment_divided_by_dt() {
    let (mut ctl, mut reg, q, _) = teleop(Softness::Hard);
    let (arm, tip) = (reg.joints_id("arm").unwrap(), reg.frame_id("tip").unwrap());
    chain::set_q(&mut reg, arm, tip, &q);
    let dq = ctl.cycle(&reg).unwrap().x.clone();
    ctl.mode = vfc::runtime::Mode::Velocity { dt: 0.01 };
    let v = ctl.cycle(&reg).unwrap().x.clone();
    assert!(
        (&v * 0.01 - &dq).amax() < 1e-9,
        "v dt {} dq {}",
        &v * 0.01,
        dq
    );
}

#[test]
fn the_report_shows_margins_residuals_and_slacks() {
    let (mut ctl, mut reg, mut q, _) = teleop(Softness::Own {
        cost: 1.0,
        limit: 0.01,
    });
    run(&mut ctl, &mut reg, &mut q, 300);
    let report: Vec<_> = ctl.report().collect();
    assert_eq!(
        report.iter().map(|r| r.name).collect::<Vec<_>>(),
        ["follow", "limits", "velocity", "floor"]
    );
    let floor_report = report[3];
    assert_eq!(floor_report.slacks().len(), 1);
    let s = floor_report.slacks()[0];
    assert!(
        s > 0.0 && s <= 0.01 + 1e-12,
        "the soft plane is pushed: s = {s}"
    );
    assert!(floor_report.binding(1e-9), "the plane binds at the end");
    assert!(floor_report.margins().all(|m| m >= -1e-9));
    assert_eq!(report[0].residuals().count(), 3);
}

#[test]
fn a_dumped_cycle_resolves_offline_to_the_same_command() {
    let (mut ctl, mut reg, q, _) = teleop(Softness::Own {
        cost: 1.0,
        limit: 0.01,
    });
    let (arm, tip) = (reg.joints_id("arm").unwrap(), reg.frame_id("tip").unwrap());
    chain::set_q(&mut reg, arm, tip, &q);
    let x = ctl.cycle(&reg).unwrap().x.clone();
    let tableau = vfc::optimizer::problem::parse(&ctl.dump().to_string()).unwrap();
    let mut opt = vfc::optimizer::ControlOptimizer::new(tableau.n(), BackendKind::Dense);
    opt.load(&tableau).unwrap();
    let again = opt.solve();
    assert!(again.status.is_optimal());
    assert!(
        again
            .x
            .iter()
            .zip(x.iter())
            .all(|(a, b)| (a - b).abs() < 1e-12)
    );
}

/// A plane far below the arm: it adds a row (and slacks, if soft) that never binds.
fn deep_floor(tip: vfc::state::FrameId, softness: Softness) -> Box<dyn vfc::fixture::Fixture> {
    Box::new(Plane {
        frame: tip,
        normal: Unit::new_normalize(Vector3::z()),
        point: Vector3::new(0.0, 0.0, -5.0),
        softness,
    })
}

#[test]
fn fixture_names_are_unique_directly_and_through_commands() {
    let (mut ctl, mut reg, mut q, _) = teleop(Softness::Hard);
    let follow = ctl.id("follow").unwrap();
    let tip = reg.frame_id("tip").unwrap();
    let spare = || deep_floor(tip, Softness::Hard);
    let err = ctl.add("follow", spare(), true).unwrap_err();
    assert!(
        matches!(&err, ControllerError::DuplicateName(n) if &**n == "follow"),
        "{err}"
    );
    assert_eq!(ctl.id("follow"), Some(follow), "the first one stays");

    // Through the queue: the add and a set naming `a` twice are refused when
    // applied; an add under a new name goes through.
    let sender = ctl.sender();
    sender.add("follow", spare(), true).unwrap();
    let deep = sender.add("deep floor", spare(), true).unwrap();
    sender
        .send(Command::Replace(vec![
            ("a".into(), spare(), true),
            ("a".into(), spare(), true),
        ]))
        .unwrap();
    run(&mut ctl, &mut reg, &mut q, 1);
    assert_eq!(ctl.refused_commands(), 2);
    assert_eq!(ctl.id("follow"), Some(follow));
    assert_eq!(
        ctl.id("deep floor"),
        Some(deep),
        "under the id the sender was given"
    );
    sender.send(Command::Remove(deep)).unwrap();
    run(&mut ctl, &mut reg, &mut q, 1);
    assert!(ctl.id("deep floor").is_none());
    assert!(ctl.id("a").is_none(), "the old set stays");
}

#[test]
fn a_set_that_changes_shape_again_allocates_nothing_in_the_cycle() {
    use vfc::alloc_counter::{allocations, deallocations};
    let (mut ctl, mut reg, mut q, _) = teleop(Softness::Hard);
    let tip = reg.frame_id("tip").unwrap();
    let sender = ctl.sender();
    let spare = || {
        deep_floor(
            tip,
            Softness::Own {
                cost: 1.0,
                limit: 0.01,
            },
        )
    };
    // Once with the extra plane and its slack, so that the largest shape is known.
    let id = sender.add("spare", spare(), true).unwrap();
    run(&mut ctl, &mut reg, &mut q, 1);
    sender.send(Command::Remove(id)).unwrap();
    run(&mut ctl, &mut reg, &mut q, 1);
    let (arm, tip) = (reg.joints_id("arm").unwrap(), reg.frame_id("tip").unwrap());
    for _ in 0..3 {
        let id = sender.add("spare", spare(), true).unwrap();
        for removed in [false, true] {
            chain::set_q(&mut reg, arm, tip, &q);
            let (allocated, freed) = (allocations(), deallocations());
            let rows = {
                let sol = ctl.cycle(&reg).unwrap();
                assert!(sol.status.is_optimal());
                sol.multipliers.inequality.len()
            };
            assert_eq!(
                (allocations() - allocated, deallocations() - freed),
                (0, 0),
                "removed: {removed}"
            );
            assert_eq!(ctl.id("spare").is_some(), !removed);
            assert!(rows > 0);
            if !removed {
                sender.send(Command::Remove(id)).unwrap();
            }
        }
    }
}

#[test]
fn a_send_says_whether_the_queue_is_full_or_the_controller_gone() {
    let (ctl, ..) = teleop(Softness::Hard);
    let follow = ctl.id("follow").unwrap();
    let sender = ctl.sender();
    let mut sent = 0;
    let full = loop {
        match sender.send(Command::Deactivate(follow)) {
            Ok(()) => sent += 1,
            Err(e) => break e,
        }
    };
    assert!(sent > 0);
    assert!(matches!(full, vfc::runtime::SendError::Full(_)), "{full}");
    assert!(matches!(full.into_command(), Command::Deactivate(id) if id == follow));
    drop(ctl);
    let gone = sender.send(Command::Activate(follow)).unwrap_err();
    assert!(
        matches!(gone, vfc::runtime::SendError::Disconnected(_)),
        "{gone}"
    );
}

#[test]
fn fallback_policy_resolves_with_clarabel() {
    let (mut reg, arm, tip, _) = chain::registry();
    chain::set_q(&mut reg, arm, tip, &Q0);
    let mut ctl = Controller::new(N, BackendKind::Dense);
    ctl.on_infeasible = vfc::runtime::OnInfeasible::Fallback;
    ctl.on_conflict = vfc::runtime::OnConflict::HoldStill;
    ctl.add(
        "steps",
        Box::new(JointLimits {
            joints: arm,
            only: None,
            mode: LimitMode::Velocity {
                dt: 0.001,
                scale: 1.0,
            },
            softness: Softness::Hard,
        }),
        true,
    )
    .unwrap();
    let z = reg.frame(tip).pose.translation.vector.z;
    ctl.add(
        "up",
        Box::new(Plane {
            frame: tip,
            normal: Unit::new_normalize(Vector3::z()),
            point: Vector3::new(0.0, 0.0, z + 0.5),
            softness: Softness::Hard,
        }),
        true,
    )
    .unwrap();
    let sol = ctl.cycle(&reg).unwrap();
    assert!(matches!(sol.status, vfc::optimizer::Status::Infeasible(_)));
    assert!(sol.x.iter().all(|v| *v == 0.0));
    assert!(
        sol.iterations > 3,
        "interior-point iterations of the fallback"
    );
}

#[test]
fn an_approach_gain_slows_the_arm_down_towards_the_plane() {
    let (mut reg, arm, tip, goal) = chain::registry();
    let mut q = Q0.to_vec();
    chain::set_q(&mut reg, arm, tip, &q);
    let start = reg.frame(tip).pose.translation.vector;
    let floor = start.z - 0.05;
    reg.frame_mut(goal).pose = Isometry3::translation(start.x, start.y, start.z - 0.2);
    let mut ctl = Controller::new(N, BackendKind::Dense);
    ctl.add("follow", chain::follow(tip, goal, 1.0), true)
        .unwrap();
    let plane = Plane {
        frame: tip,
        normal: Unit::new_normalize(Vector3::z()),
        point: Vector3::new(0.0, 0.0, floor),
        softness: Softness::Hard,
    };
    ctl.add(
        "floor",
        Box::new(vfc::fixture::Approach {
            inner: Box::new(plane),
            gain: 0.5,
        }),
        true,
    )
    .unwrap();
    let mut gaps = Vec::new();
    for _ in 0..6 {
        chain::set_q(&mut reg, arm, tip, &q);
        let sol = ctl.cycle(&reg).unwrap().clone();
        for (qi, dq) in q.iter_mut().zip(sol.x.iter()) {
            *qi += dq;
        }
        chain::set_q(&mut reg, arm, tip, &q);
        gaps.push(reg.frame(tip).pose.translation.vector.z - floor);
    }
    // Each cycle uses half the room left (to first order): 0.05, 0.025, 0.0125, ...
    for w in gaps.windows(2) {
        assert!((w[1] / w[0] - 0.5).abs() < 0.05, "gaps {gaps:?}");
    }
}

#[test]
fn a_slack_group_of_another_controller_is_an_error() {
    let (mut reg, arm, tip, _) = chain::registry();
    chain::set_q(&mut reg, arm, tip, &Q0);
    let mut other = Controller::new(N, BackendKind::Dense);
    let foreign = other.add_slack_group(SlackGroup {
        size: 1,
        cost: 1.0,
        lower: 0.0,
        upper: 1.0,
    });
    let mut ctl = Controller::new(N, BackendKind::Dense);
    let plane = Plane {
        frame: tip,
        normal: Unit::new_normalize(Vector3::z()),
        point: Vector3::zeros(),
        softness: Softness::Group(foreign),
    };
    ctl.add("plane", Box::new(plane), true).unwrap();
    let err = ctl.cycle(&reg).unwrap_err();
    assert_eq!(err, ControllerError::UnknownGroup("plane".into()));
    assert_eq!(
        ctl.optimizer().solution().status,
        vfc::optimizer::Status::Refused
    );
}

#[test]
fn a_group_smaller_than_the_rows_couples_only_the_rows_it_has() {
    let (mut reg, arm, tip, _) = chain::registry();
    chain::set_q(&mut reg, arm, tip, &Q0);
    let mut ctl = Controller::new(N, BackendKind::Dense);
    let group = ctl.add_slack_group(SlackGroup {
        size: 3,
        cost: 1.0,
        lower: 0.0,
        upper: 0.1,
    });
    ctl.add(
        "limits",
        Box::new(JointLimits {
            joints: arm,
            only: None,
            mode: LimitMode::Absolute { margin: 0.0 },
            softness: Softness::Group(group),
        }),
        true,
    )
    .unwrap();
    let sol = ctl.cycle(&reg).unwrap().clone();
    assert!(sol.status.is_optimal());
    let t = ctl.optimizer().tableau();
    assert_eq!(
        (t.as_[(0, 0)], t.as_[(1, 1)], t.as_[(2, 2)]),
        (-1.0, -1.0, -1.0)
    );
    assert!(
        t.as_.rows(3, 11).iter().all(|v| *v == 0.0),
        "rows past the group stay hard"
    );
}
