//! Overshoots: a cycle that finds a hard constraint deeper than the step
//! before allowed. The fixture's rows are its boundary to first order, so a
//! large step past a curved boundary leaves the region although every row
//! held; the violation report counts those cycles and says what to change.

use crate::common;

use common::chain::{self, N, tip_pos};
use vfc::optimizer::BackendKind;
use vfc::runtime::{Controller, OVERSHOOT_HELP};

const Q0: [f64; N] = [0.1, 0.5, -0.2, -1.2, 0.3, 1.0, 0.2];

/// Runs `cycles` cycles of `text` from `Q0` with the goal 1 m along x from
/// the tip, applying each step; the largest true distance of the tip outside
/// the ball of radius 5 cm around its start.
fn run_ball(text: &str, cycles: usize) -> (Controller, f64) {
    let (mut reg, arm, tip, goal) = chain::registry();
    let mut q = Q0.to_vec();
    chain::set_q(&mut reg, arm, tip, &q);
    let center = tip_pos(&Q0);
    let mut goal_pose = reg.frame(tip).pose;
    goal_pose.translation.vector.x += 1.0;
    reg.frame_mut(goal).pose = goal_pose;
    let text = text.replace(
        "CENTER",
        &format!("({}, {}, {}) m", center.x, center.y, center.z),
    );
    let mut ctl = Controller::new(N, BackendKind::Dense);
    ctl.load_str("ball.vf", &text, &reg).unwrap();
    let mut outside = 0.0f64;
    for _ in 0..cycles {
        let dq = ctl.cycle(&reg).unwrap().x.clone();
        assert!(dq.iter().all(|v| v.is_finite()));
        for (qi, d) in q.iter_mut().zip(dq.iter()) {
            *qi += d;
        }
        chain::set_q(&mut reg, arm, tip, &q);
        outside = outside.max((tip_pos(&q) - center).norm() - 0.05);
    }
    (ctl, outside)
}

const BALL: &str = "uses frame tip, goal;\n\
    objective reach { follow tip -> goal; rows translation; gain 1; }\n\
    constraint ball { sphere tip center CENTER radius 5 cm inside; }\n\
    constraint limits { joint_limits all absolute; }\n";

/// A goal 1 m away pulled at gain 1: the steps are tens of centimetres, the
/// tip leaves the 5 cm ball by centimetres, and the report says that the
/// steps, not a conflict, took it out: overshoots, with the advice.
#[test]
fn large_steps_past_a_ball_are_reported_as_overshoots() {
    let (ctl, outside) = run_ball(BALL, 20);
    assert!(outside > 0.01, "the tip stayed within {outside} m");
    let v: Vec<_> = ctl.violations().collect();
    assert_eq!(v.len(), 1);
    assert_eq!((v[0].name, v[0].source), ("ball", Some("ball.vf:3:12")));
    // Kept rows, then deeper: at least one overshoot, and at most one per
    // violated cycle that was not relaxed.
    assert!(v[0].overshoots >= 1, "{}", v[0]);
    assert!(
        v[0].overshoots <= v[0].cycles - v[0].relaxed_cycles,
        "{}",
        v[0]
    );
    // The depth is measured at the start of each cycle, the last step's
    // outcome after the loop.
    assert!(v[0].worst_depth <= outside + 1e-12, "{} vs {outside}", v[0]);
    let text = v[0].to_string();
    assert!(
        text.contains("deeper than the step before allowed") && text.contains(OVERSHOOT_HELP),
        "{text}"
    );
}

/// The advice works: the same task with the step capped at 1 mm keeps the
/// tip within 0.1 mm of the ball (the curvature error of a 1 mm chord of a
/// 5 cm sphere is 10 um).
#[test]
fn a_step_cap_keeps_the_overshoot_to_the_chord_error() {
    let capped =
        format!("{BALL}constraint step {{ cartesian_limits tip linear 1 mm angular 1 deg; }}\n");
    let (ctl, outside) = run_ball(&capped, 200);
    assert!(outside < 1e-4, "outside by {outside} m");
    let worst = ctl.violations().map(|v| v.worst_depth).fold(0.0, f64::max);
    assert!(worst < 1e-4, "worst {worst}");
}

/// A start outside, or a region that moves (a parameter set while running),
/// is not an overshoot; a robot that does not follow the step is.
#[test]
fn a_start_outside_or_a_moved_region_is_not_an_overshoot() {
    let (mut reg, arm, tip, _) = chain::registry();
    chain::set_q(&mut reg, arm, tip, &Q0);
    let z = tip_pos(&Q0).z;
    let text = |floor: f64| {
        format!(
            "uses frame tip;\nparam floor = {floor} m;\n\
             constraint table {{ plane tip normal (0, 0, 1) through (0, 0, floor); }}\n"
        )
    };
    let mut ctl = Controller::new(N, BackendKind::Dense);
    ctl.load_str("floor.vf", &text(z + 0.02), &reg).unwrap();
    ctl.cycle(&reg).unwrap();
    let v: Vec<_> = ctl.violations().collect();
    assert_eq!((v.len(), v[0].overshoots), (1, 0), "{v:?}");

    let mut ctl = Controller::new(N, BackendKind::Dense);
    ctl.load_str("floor.vf", &text(z - 0.1), &reg).unwrap();
    for _ in 0..3 {
        assert!(ctl.cycle(&reg).unwrap().status.is_optimal());
    }
    assert_eq!(ctl.violations().count(), 0);
    ctl.parameters()
        .set("floor", &format!("{} m", z + 0.02))
        .unwrap();
    // The robot here never moves: the cycle after the change finds the
    // plane 2 cm above the tip, which the change did, not a step.
    assert!(ctl.cycle(&reg).unwrap().status.is_optimal());
    let v: Vec<_> = ctl.violations().collect();
    assert_eq!(v.len(), 1, "{v:?}");
    assert!(
        (v[0].worst_depth - 0.02).abs() < 1e-9,
        "{}",
        v[0].worst_depth
    );
    assert_eq!(v[0].overshoots, 0, "{}", v[0]);
    // That cycle's step would have reached the plane; not taken, the next
    // cycle finds it as deep as before: the robot did not follow.
    ctl.cycle(&reg).unwrap();
    assert_eq!(ctl.violations().next().unwrap().overshoots, 1);
}
