//! Every example runs (at reduced length where the claim allows) and does what
//! its README claims, measured on the simulated robot's true kinematics.

use nalgebra::Vector3;
use std::path::Path;
use vfc::optimizer::BackendKind;
use vfc::sim::{RunLog, Scenario, simulate};

fn scenario(example: &str) -> Scenario {
    let file = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(example)
        .join("scenario.toml");
    Scenario::read(&file).unwrap_or_else(|e| panic!("{e}"))
}

fn simulated(s: &Scenario) -> RunLog {
    simulate(s, BackendKind::Dense, &mut |_, _| {}).unwrap_or_else(|e| panic!("{e}"))
}

fn run(example: &str, cycles: Option<usize>) -> RunLog {
    let mut s = scenario(example);
    if let Some(c) = cycles {
        s.cycles = c;
    }
    let log = simulated(&s);
    assert!(
        log.records.iter().all(|r| r.status == "optimal"),
        "{example}: a cycle was not optimal"
    );
    log
}

/// The first time from which `inside` holds for every later cycle.
fn inside_from(log: &RunLog, inside: impl Fn(&vfc::sim::Record) -> bool) -> Option<f64> {
    let last_out = log.records.iter().rposition(|r| !inside(r));
    match last_out {
        None => Some(0.0),
        Some(i) => log.records.get(i + 1).map(|r| r.t),
    }
}

/// Starting 53.5 mm outside a hard box under joint speed limits: the tip is
/// back inside within 50 ms and stays; the recovering cycles name the box;
/// then the goal is followed. With hold-still the robot never moves.
#[test]
fn a_start_outside_the_box_recovers_within_50_ms_and_stays() {
    let s = scenario("outside_box");
    let log = simulated(&s);
    let inside = |r: &vfc::sim::Record| r.tip.x <= 0.55 + 1e-6;
    let back = inside_from(&log, inside).expect("the tip never came back");
    assert!(back <= 0.05, "inside only from {back} s");
    assert_eq!(log.records[0].status, "recovering");
    assert!(
        log.records
            .iter()
            .all(|r| r.status == "optimal" || r.status == "recovering")
    );
    assert!(
        log.records
            .iter()
            .filter(|r| r.status == "recovering")
            .all(|r| r.conflict == "box" && r.t < back),
        "only the box is relaxed, and only on the way back"
    );
    let v = &log.violations;
    assert_eq!(v.len(), 1, "{v:?}");
    assert_eq!(v[0].name, "box");
    assert!(
        v[0].source
            .as_deref()
            .is_some_and(|s| s.ends_with("outside_box.vf:16:12")),
        "{:?}",
        v[0].source
    );
    assert!((v[0].worst.0 - 0.0535).abs() < 1e-3 && !v[0].soft, "{v:?}");
    let last = log.records.last().unwrap();
    assert!(
        (last.tip - last.goal.unwrap()).norm() < 1e-3,
        "follows the goal afterwards"
    );

    let mut held = s.clone();
    held.on_conflict = vfc::runtime::OnConflict::HoldStill;
    held.cycles = 200;
    let frozen = simulated(&held);
    assert!(frozen.records.iter().all(|r| r.status == "infeasible"));
    assert!((frozen.records.last().unwrap().tip - log.records[0].tip).norm() < 1e-12);
}

/// A floor raised by 3 cm past the resting tool at 1 s: the tool is on the
/// new floor within 50 ms and stays above it; before the raise it rests on
/// the old one.
#[test]
fn a_floor_raised_past_the_tool_lifts_it_within_50_ms() {
    let log = simulated(&scenario("raised_floor"));
    let at = |t: f64| log.records.iter().find(|r| r.t >= t - 1e-9).unwrap();
    assert!(
        (at(0.9).tip.z - 0.10).abs() < 2e-4,
        "on the old floor: {}",
        at(0.9).tip.z
    );
    let after: Vec<_> = log.records.iter().filter(|r| r.t >= 1.0 - 1e-9).collect();
    let last_below = after.iter().rposition(|r| r.tip.z < 0.13 - 1e-6).unwrap();
    let back = after[last_below + 1].t;
    assert!(back <= 1.05, "on the new floor only from {back} s");
    assert!(log.records.iter().any(|r| r.status == "recovering"));
    assert!(
        log.records
            .iter()
            .all(|r| r.status == "optimal" || r.status == "recovering")
    );
    let v = &log.violations;
    assert!(
        v.len() == 1 && v[0].name == "table" && (v[0].worst.0 - 0.03).abs() < 1e-4,
        "{v:?}"
    );
    assert!(
        (v[0].times(log.dt).0 - 1.0).abs() < 1e-9,
        "first violated at the raise"
    );
}

#[test]
fn teleoperation_never_crosses_the_table_and_reaches_the_goal() {
    let log = run("teleop_plane", None);
    let lowest = log
        .records
        .iter()
        .map(|r| r.tip.z)
        .fold(f64::INFINITY, f64::min);
    assert!(lowest >= 0.10 - 1e-4, "the tip went to z = {lowest}");
    assert!(
        lowest <= 0.10 + 1e-4,
        "the tip reached the table ({lowest})"
    );
    let at = |t: f64| log.records.iter().find(|r| r.t >= t).unwrap();
    let sliding = at(3.0);
    assert!(
        (sliding.tip.z - 0.10).abs() < 2e-4,
        "slides on the table at 3 s: {}",
        sliding.tip.z
    );
    let last = log.records.last().unwrap();
    assert!(
        (last.tip - last.goal.unwrap()).norm() < 1e-3,
        "reaches the goal"
    );
}

#[test]
fn cooperative_control_moves_with_the_force_and_stops_above_the_table() {
    let log = run("cooperative", Some(2600));
    let start = log.records[0].tip;
    let lowest = log
        .records
        .iter()
        .map(|r| r.tip.z)
        .fold(f64::INFINITY, f64::min);
    assert!(lowest >= 0.12 - 1e-4, "the virtual plane holds: {lowest}");
    assert!(lowest < 0.12 + 1e-3, "the push brought the tool down to it");
    let last = log.records.last().unwrap().tip;
    assert!(
        last.x < start.x - 0.01 && last.y > start.y + 0.01,
        "moved along the sideways push: {last:?}"
    );
    // 5 cm/s at most: 0.1 mm per 2 ms cycle, per axis.
    let fastest = log
        .records
        .windows(2)
        .map(|w| (w[1].tip - w[0].tip).amax())
        .fold(0.0, f64::max);
    assert!(fastest <= 1e-4 + 2e-6, "speed cap: {fastest}");
}

#[test]
fn the_tool_shaft_stays_through_the_port_while_following_the_goal() {
    let log = run("rcm", Some(2500));
    let port = Vector3::new(0.6035, 0.0, 0.27);
    let worst = log
        .records
        .iter()
        .map(|r| {
            let d = port - r.tip;
            (d - r.tip_z * d.dot(&r.tip_z)).norm()
        })
        .fold(0.0, f64::max);
    assert!(worst < 1e-3, "RCM error {worst} m");
    let tracking = log.records[500..]
        .iter()
        .map(|r| (r.tip - r.goal.unwrap()).norm())
        .fold(0.0, f64::max);
    assert!(tracking < 3e-3, "follows the goal within 3 mm: {tracking}");
}

#[test]
fn the_tip_stays_inside_the_ball_and_the_box() {
    let log = run("workspace", Some(2000));
    let center = Vector3::new(0.55, 0.0, 0.22);
    for r in &log.records {
        let d = r.tip - center;
        assert!(
            d.norm() <= 0.10 + 1e-4,
            "outside the ball at {}: {}",
            r.t,
            d.norm()
        );
        assert!(
            d.x.abs() <= 0.20 + 1e-4 && d.y.abs() <= 0.06 + 1e-4,
            "outside the box at {}",
            r.t
        );
    }
    let reach = log
        .records
        .iter()
        .map(|r| (r.tip - center).norm())
        .fold(0.0, f64::max);
    assert!(reach > 0.095, "pressed against the ball: {reach}");
}

#[test]
fn the_shared_slack_bounds_how_far_the_corner_is_entered() {
    let log = run("shared_slack", None);
    let deepest_table = log
        .records
        .iter()
        .map(|r| 0.12 - r.tip.z)
        .fold(f64::NEG_INFINITY, f64::max);
    let deepest_wall = log
        .records
        .iter()
        .map(|r| r.tip.x - 0.65)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(
        deepest_table <= 0.005 + 1e-4 && deepest_wall <= 0.005 + 1e-4,
        "{deepest_table} {deepest_wall}"
    );
    assert!(
        deepest_table > 1e-3 && deepest_wall > 1e-3,
        "both planes were entered: {deepest_table} {deepest_wall}"
    );
    let col = log
        .slack_columns
        .iter()
        .position(|c| c == "margin")
        .unwrap();
    let slack = log
        .records
        .iter()
        .map(|r| r.slacks[col])
        .fold(0.0, f64::max);
    assert!(
        slack > 1e-3 && slack <= 0.005 + 1e-9,
        "the group's one slack carries it: {slack}"
    );
    let last = log.records.last().unwrap();
    assert!((last.tip - last.goal.unwrap()).norm() < 1e-3);
}

#[test]
fn every_example_has_a_readme_with_its_plot() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    for e in [
        "teleop_plane",
        "cooperative",
        "rcm",
        "workspace",
        "shared_slack",
        "outside_box",
        "raised_floor",
        "table_edge",
        "pillar",
        "two_arms",
    ] {
        let readme = std::fs::read_to_string(dir.join(e).join("README.md"))
            .unwrap_or_else(|_| panic!("{e}: README"));
        assert!(
            readme.contains("scenario.svg"),
            "{e}: the README shows the plot"
        );
        assert!(
            dir.join(e).join("scenario.svg").exists(),
            "{e}: plot committed"
        );
    }
}

/// The bodies of `examples/table_edge` (frame, body) and the table, as the
/// `.vf` file states them, to measure the true distances independently.
fn table_edge_bodies() -> (
    Vec<(&'static str, vfc::geometry::Body)>,
    vfc::geometry::Shape,
) {
    use vfc::geometry::{Body, Shape};
    let bodies = vec![
        ("tool", Body::sphere(Vector3::zeros(), 0.02)),
        ("link7", Body::sphere(Vector3::zeros(), 0.06)),
        (
            "link5",
            Body::capsule(Vector3::zeros(), Vector3::new(0.0, 0.0, 0.19), 0.06),
        ),
        ("link4", Body::sphere(Vector3::zeros(), 0.07)),
    ];
    let table = Shape::Cuboid {
        pose: nalgebra::Isometry3::translation(0.4, 0.0, 0.425),
        half: Vector3::new(0.25, 0.4, 0.025),
    };
    (bodies, table)
}

/// The smallest true distance between any of `bodies` (link, body) and
/// `shape` over the run, on the simulated robot's kinematics.
fn closest_approach(
    s: &Scenario,
    log: &RunLog,
    bodies: &[(&str, vfc::geometry::Body)],
    shape: &vfc::geometry::Shape,
) -> f64 {
    let mut chain = s.chain().unwrap();
    let mut frame = vfc::state::Frame::new(7);
    let mut closest = f64::INFINITY;
    for r in &log.records {
        chain.move_to(&r.q);
        for (link, body) in bodies {
            let k = chain.links.iter().position(|l| l.name == *link).unwrap();
            chain.write_link(k, &[], &mut frame);
            let d = vfc::geometry::distance(body, &frame.pose, shape).distance;
            closest = closest.min(d);
        }
    }
    closest
}

/// The smallest true distance between any body and the table over the run.
fn closest_to_table(s: &Scenario, log: &RunLog) -> f64 {
    let (bodies, table) = table_edge_bodies();
    closest_approach(s, log, &bodies, &table)
}

/// The scenario with every fixture that names `avoid` left out of its `.vf`
/// file, and its constants (the frames stay declared: unused, a warning).
fn without_avoidance(s: &Scenario) -> Scenario {
    let text = std::fs::read_to_string(&s.fixtures[0]).unwrap();
    let robot = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/robots/lbr7.toml");
    let mut kept = String::new();
    for block in text.split("\n\n") {
        if !block.contains("avoid ") && !block.starts_with("const ") {
            kept.push_str(
                &block.replace("../../fixtures/robots/lbr7.toml", robot.to_str().unwrap()),
            );
            kept.push_str("\n\n");
        }
    }
    let name = s.fixtures[0]
        .file_stem()
        .unwrap()
        .to_str()
        .unwrap()
        .to_string();
    let file = std::env::temp_dir().join(format!("vfc-{name}-unguarded.vf"));
    std::fs::write(&file, kept).unwrap();
    let mut unguarded = s.clone();
    unguarded.fixtures = vec![file];
    unguarded
}

#[test]
fn reaching_over_a_table_edge_keeps_every_body_2_cm_from_the_table() {
    let s = scenario("table_edge");
    let log = run("table_edge", None);
    // The damper keeps d >= d_s to first order; a step's second-order term is
    // far below 0.1 mm at these speeds.
    let closest = closest_to_table(&s, &log);
    assert!(closest >= 0.02 - 1e-4, "closest approach {closest} m");
    assert!(
        closest < 0.025,
        "the bodies do come near the table: {closest} m"
    );
    let end = log.records.last().unwrap();
    let goal = end.goal.unwrap();
    assert!(
        (end.tip - goal).norm() < 0.02,
        "the tool ends near the goal"
    );
    assert!(goal.z < 0.45 - 0.1, "the goal is well below the table top");

    // Without the avoid fixtures the same motion goes through the table.
    let free = simulated(&without_avoidance(&s));
    assert!(
        closest_to_table(&s, &free) < 0.0,
        "without avoidance a body enters the table"
    );
}

#[test]
fn moving_around_a_pillar_keeps_the_tool_and_wrist_2_cm_from_it() {
    use vfc::geometry::{Body, Shape};
    let s = scenario("pillar");
    let log = run("pillar", None);
    let bodies = [
        ("tool", Body::sphere(Vector3::zeros(), 0.02)),
        ("link7", Body::sphere(Vector3::zeros(), 0.06)),
    ];
    let pillar = Shape::Capsule {
        a: Vector3::new(0.5, 0.0, 0.0),
        b: Vector3::new(0.5, 0.0, 1.2),
        radius: 0.05,
    };
    let closest = closest_approach(&s, &log, &bodies, &pillar);
    assert!(closest >= 0.02 - 1e-4, "closest approach {closest} m");
    assert!(
        closest < 0.025,
        "the tool does come near the pillar: {closest} m"
    );
    let end = log.records.last().unwrap();
    assert!(
        (end.tip - end.goal.unwrap()).norm() < 1e-3,
        "around it, the goal is reached"
    );
    let free = simulated(&without_avoidance(&s));
    assert!(
        closest_approach(&s, &free, &bodies, &pillar) < 0.0,
        "without avoidance the tool goes through the pillar"
    );
}

/// The smallest true distance between the listed pairs of bodies of the two
/// arms (link, body, link, body) over the run, on the tree's kinematics.
fn closest_between_arms(
    s: &Scenario,
    log: &RunLog,
    pairs: &[(&str, vfc::geometry::Body, &str, vfc::geometry::Body)],
) -> f64 {
    let mut tree = s.chain().unwrap();
    let (mut fa, mut fb) = (vfc::state::Frame::new(14), vfc::state::Frame::new(14));
    let index = |tree: &vfc::model::Chain, name: &str| {
        tree.links.iter().position(|l| l.name == name).unwrap()
    };
    let mut closest = f64::INFINITY;
    for r in &log.records {
        tree.move_to(&r.q);
        for (la, ba, lb, bb) in pairs {
            tree.write_link(index(&tree, la), &[], &mut fa);
            tree.write_link(index(&tree, lb), &[], &mut fb);
            let (c, _) = vfc::geometry::between(ba, &fa.pose, bb, &fb.pose);
            closest = closest.min(c.distance);
        }
    }
    closest
}

#[test]
fn two_arms_pass_a_point_between_them_keeping_3_cm_apart() {
    use vfc::geometry::Body;
    let s = scenario("two_arms");
    let log = run("two_arms", None);
    assert_eq!(log.joints.len(), 14, "one controller over both arms");
    let tool = Body::sphere(Vector3::zeros(), 0.02);
    let wrist = Body::sphere(Vector3::zeros(), 0.06);
    let pairs = [
        ("left_tool", tool, "right_tool", tool),
        ("left_tool", tool, "right_link7", wrist),
        ("right_tool", tool, "left_link7", wrist),
        ("left_link7", wrist, "right_link7", wrist),
    ];
    let closest = closest_between_arms(&s, &log, &pairs);
    assert!(closest >= 0.03 - 1e-4, "closest approach {closest} m");
    assert!(
        closest < 0.035,
        "the arms do come near each other: {closest} m"
    );
    // The left tool ends on the far side of the right one, at its goal.
    let end = log.records.last().unwrap();
    assert!((end.tip - end.goal.unwrap()).norm() < 1e-3);
    assert!(
        end.tip.y < -0.15,
        "the left tool passed the point between the arms"
    );
    let free = simulated(&without_avoidance(&s));
    assert!(
        closest_between_arms(&s, &free, &pairs) < 0.0,
        "without avoidance the tools collide"
    );
}
