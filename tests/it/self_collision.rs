//! Self-collision: which link pairs `self_collision urdf` keeps apart, that
//! the shipped arms' bodies are sane (no joint alone brings two of them into
//! contact), that the kind is the hand-built fixture row for row, and that two
//! arms sent to one point stop at the safety distance.

use std::path::{Path, PathBuf};
use vfc::dsl::check::{CheckOptions, check_source};
use vfc::fixture::{Avoid, Obstacle, Softness, self_pairs};
use vfc::geometry::between;
use vfc::model::Chain;
use vfc::optimizer::BackendKind;
use vfc::runtime::Controller;
use vfc::sim::{RunLog, Scenario, SimRobot, simulate};
use vfc::state::{Frame, Registry};

fn robot(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("fixtures/robots/{name}.urdf"))
}

fn names(chain: &Chain) -> Vec<(String, String)> {
    chain
        .self_pairs()
        .into_iter()
        .map(|(a, b)| (chain.links[a].name.clone(), chain.links[b].name.clone()))
        .collect()
}

/// On the serial arm, the pairs are the bodies two or more joints apart:
/// link7, the flange and the tool are one rigid body moved by a7.
#[test]
fn the_pairs_of_a_serial_arm_are_the_links_two_joints_apart() {
    let chain = Chain::from_urdf_file(&robot("lbr7"), None, None).unwrap();
    let with_bodies = ["link1", "link2", "link3", "link4", "link5", "link6", "tool"];
    let mut expected = Vec::new();
    for (i, a) in with_bodies.iter().enumerate() {
        for b in with_bodies.iter().skip(i + 2) {
            expected.push((a.to_string(), b.to_string()));
        }
    }
    assert_eq!(names(&chain), expected);
}

/// In a tree, the torso is adjacent to each arm's first link only, and every
/// link of one arm pairs with every link of the other.
#[test]
fn the_pairs_of_a_tree_cross_between_its_branches() {
    let tips = ["left_tool", "right_tool"];
    let chain = Chain::from_urdf_tree(
        &std::fs::read_to_string(robot("bimanual")).unwrap(),
        None,
        &tips,
    )
    .unwrap();
    let pairs = names(&chain);
    let has = |a: &str, b: &str| {
        pairs
            .iter()
            .any(|(x, y)| (x == a && y == b) || (x == b && y == a))
    };
    assert!(!has("torso", "left_link1"));
    assert!(has("torso", "left_link2"));
    assert!(!has("left_link1", "left_link2"));
    assert!(has("left_link1", "left_link3"));
    assert!(has("left_link1", "right_link1"));
    assert!(has("left_tool", "right_tool"));
    let between_arms = pairs
        .iter()
        .filter(|(a, b)| a.starts_with("left") && b.starts_with("right"))
        .count();
    assert_eq!(between_arms, 7 * 7);
    // Per arm 15 pairs as on the serial arm, and the torso with six links.
    assert_eq!(pairs.len(), 49 + 2 * 15 + 2 * 6);
}

/// The smallest distance between two bodies of a self pair at `q`.
fn closest(chain: &mut Chain, q: &[f64]) -> (f64, String, String) {
    chain.move_to(q);
    let mut best = (f64::INFINITY, String::new(), String::new());
    let pose = |chain: &Chain, k: usize| {
        let mut f = Frame::new(chain.dofs());
        chain.write_link(k, &[], &mut f);
        f.pose
    };
    for (a, b) in chain.self_pairs() {
        let (pa, pb) = (pose(chain, a), pose(chain, b));
        for (_, body) in chain.bodies.iter().filter(|(k, _)| *k == a) {
            for (_, other) in chain.bodies.iter().filter(|(k, _)| *k == b) {
                let d = between(body, &pa, other, &pb).0.distance;
                if d < best.0 {
                    best = (d, chain.links[a].name.clone(), chain.links[b].name.clone());
                }
            }
        }
    }
    best
}

/// At the zero pose the bodies are at least 4 cm apart, and moving any one
/// joint through its whole range from there keeps every pair clear: the
/// bodies are not so fat that the arm collides with itself by bending.
#[test]
fn no_joint_alone_brings_the_shipped_arms_bodies_into_contact() {
    let mut chain = Chain::from_urdf_file(&robot("lbr7"), None, None).unwrap();
    let zero = [0.0; 7];
    let (d, a, b) = closest(&mut chain, &zero);
    assert!(d >= 0.04, "{a} and {b} are {d} m apart at zero");
    for i in 0..7 {
        let (lo, hi) = (chain.joints[i].lower, chain.joints[i].upper);
        for s in 0..=40 {
            let mut q = zero;
            q[i] = lo + (hi - lo) * f64::from(s) / 40.0;
            let (d, a, b) = closest(&mut chain, &q);
            assert!(
                d > 0.0,
                "joint {i} at {} rad: {a} and {b} touch ({d} m)",
                q[i]
            );
        }
    }
}

const SELF: &str = "constraint keep_clear {\n    self_collision urdf;\n    safety 1 cm;\n    influence 5 cm;\n    gain 1 mm;\n}\n";

/// `self_collision urdf` loads as the fixture over the registry's pairs.
#[test]
fn a_loaded_self_collision_is_the_fixture_over_the_registrys_pairs() {
    let chain = Chain::from_urdf_file(&robot("lbr7"), None, None).unwrap();
    // Folded so that the tool is near the upper arm: some rows this cycle.
    let q = [0.0, 1.2, 0.0, -2.0, 0.0, -2.0, 0.0];
    let mut arm = SimRobot::new(chain, &q, 0.002).unwrap();
    let mut reg = Registry::new();
    arm.register(&mut reg, Chain::JOINT_SET, Chain::TIP)
        .unwrap();
    assert_eq!(reg.self_pairs().len(), 15);
    let mut loaded = Controller::new(7, BackendKind::Dense);
    loaded
        .load_str("self.vf", SELF, &reg)
        .unwrap_or_else(|e| panic!("{e}"));
    loaded.cycle(&reg).unwrap();
    let mut by_hand = Controller::new(7, BackendKind::Dense);
    let fixture = Avoid::new(self_pairs(&reg), 0.01, 0.05, 0.001, Softness::Hard);
    assert!(
        fixture
            .pairs
            .iter()
            .all(|p| matches!(p.obstacle, Obstacle::Body(..)))
    );
    by_hand.add("keep_clear", Box::new(fixture), true).unwrap();
    by_hand.cycle(&reg).unwrap();
    let rows = loaded.optimizer().tableau().dims().rows.inequality;
    assert!(rows > 0, "no pair within 5 cm at the folded pose");
    assert_eq!(loaded.dump().to_json(), by_hand.dump().to_json());
}

/// A robot without body pairs is E0202 at check (and at load).
#[test]
fn self_collision_on_a_robot_without_bodies_is_e0202() {
    let schema = vfc::dsl::manifest::robot_schema(&robot("panda")).unwrap();
    let options = CheckOptions {
        robot: Some(schema),
        ..CheckOptions::default()
    };
    let d = check_source("self.vf", SELF, &options).diagnostics;
    assert_eq!(
        d.iter().map(|d| d.code.as_str()).collect::<Vec<_>>(),
        ["E0202"]
    );
    assert_eq!(
        &SELF[d[0].primary.span.start..d[0].primary.span.end],
        "urdf"
    );
    let lbr7 = vfc::dsl::manifest::robot_schema(&robot("lbr7")).unwrap();
    let options = CheckOptions {
        robot: Some(lbr7),
        ..CheckOptions::default()
    };
    assert!(
        check_source("self.vf", SELF, &options)
            .diagnostics
            .is_empty()
    );
}

/// Both tools of the two-arm robot are sent to one point between them.
fn meeting(with_self_collision: bool) -> (Scenario, RunLog) {
    let dir = std::env::temp_dir().join(format!("vfc-meet-{with_self_collision}"));
    std::fs::create_dir_all(&dir).unwrap();
    let mut vf = String::from(
        "uses frame tip, goal, right_tool, right_goal;\n\
         objective left { follow tip -> goal; rows translation; gain 0.2; }\n\
         objective right { follow right_tool -> right_goal; rows translation; gain 0.2; }\n\
         constraint limits { joint_limits all absolute margin 2 deg; }\n\
         constraint speed { joint_limits all velocity dt 2 ms scale 0.5; }\n",
    );
    if with_self_collision {
        vf.push_str(SELF);
    }
    std::fs::write(dir.join("meet.vf"), vf).unwrap();
    let toml = format!(
        "name = \"meet\"\nurdf = \"{}\"\ntips = [\"left_tool\", \"right_tool\"]\n\
         fixtures = [\"meet.vf\"]\n\
         q0 = \"(0, 50, 0, -70, 0, 60, 0, 0, 50, 0, -70, 0, 60, 0) deg\"\n\
         rate = 500\ncycles = 1500\n\
         [frames.right_goal]\nposition = \"(0.6, 0, 0.62) m\"\n\
         [goal]\nwaypoints = [\"(0.6, 0, 0.62) m\"]\n",
        robot("bimanual").display()
    );
    let file = dir.join("meet.toml");
    let s = Scenario::parse(&toml, &file).unwrap_or_else(|e| panic!("{e}"));
    let log = simulate(&s, BackendKind::Dense, &mut |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    (s, log)
}

fn closest_over_run(s: &Scenario, log: &RunLog) -> (f64, String, String) {
    let mut chain = s.chain().unwrap();
    log.records
        .iter()
        .map(|r| closest(&mut chain, &r.q))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .unwrap()
}

/// Without self-collision the two tools run into each other; with it every
/// pair of the robot's 91 stays 1 cm apart (to the damper's second-order
/// term) on every cycle.
#[test]
fn two_tools_sent_to_one_point_stop_at_the_safety_distance() {
    let (s, log) = meeting(false);
    let (d, a, b) = closest_over_run(&s, &log);
    assert!(d < 0.0, "unguarded, the closest pair was {a}-{b} at {d} m");
    let (s, log) = meeting(true);
    assert!(log.records.iter().all(|r| r.status == "optimal"));
    let (d, a, b) = closest_over_run(&s, &log);
    assert!(d >= 0.01 - 1e-4, "{a} and {b} came to {d} m");
    // They were pressed together: the damper held them, not the goal.
    assert!(d < 0.012, "{a} and {b} stayed {d} m apart");
}
