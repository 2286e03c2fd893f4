//! Several robots in one model: two lbr7 URDFs mounted under prefixes are the
//! two-arm tree link for link (poses and 14-column Jacobians), a scenario's
//! `[[robots]]` runs one controller over both, and clashing names are refused.

use nalgebra::{Isometry3, Translation3};
use std::path::Path;
use vfc::model::{Chain, Mount};
use vfc::optimizer::BackendKind;
use vfc::sim::{Scenario, simulate};
use vfc::state::Frame;

fn text(name: &str) -> String {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("fixtures/robots/{name}.urdf"));
    std::fs::read_to_string(file).unwrap()
}

fn two_arms(left: &str, right: &str) -> Result<Chain, vfc::model::ModelError> {
    let lbr7 = text("lbr7");
    let at = |y: f64| Isometry3::from(Translation3::new(0.0, y, 0.45));
    Chain::from_mounts(&[
        Mount {
            prefix: left.into(),
            urdf: lbr7.clone(),
            pose: at(0.25),
            tip: None,
        },
        Mount {
            prefix: right.into(),
            urdf: lbr7,
            pose: at(-0.25),
            tip: None,
        },
    ])
}

/// `bimanual.urdf` is two lbr7 arms mounted 25 cm either side at 45 cm: the
/// same arms joined from two files give every arm link the same pose and
/// Jacobian, columns included (left joints first).
#[test]
fn two_mounted_urdfs_are_the_two_arm_tree() {
    let mut joined = two_arms("left_", "right_").unwrap();
    let mut tree =
        Chain::from_urdf_tree(&text("bimanual"), None, &["left_tool", "right_tool"]).unwrap();
    assert_eq!(joined.dofs(), 14);
    let names = |c: &Chain| c.joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(&joined), names(&tree));
    assert_eq!(joined.tip, "left_tool");
    let q: Vec<f64> = (0..14).map(|i| 0.3 * ((i as f64) * 1.7).sin()).collect();
    let qd: Vec<f64> = (0..14).map(|i| 0.1 * ((i as f64) * 0.9).cos()).collect();
    joined.move_to(&q);
    tree.move_to(&q);
    let mut compared = 0;
    for (k, link) in joined.links.iter().enumerate() {
        let Some(t) = tree.links.iter().position(|l| l.name == link.name) else {
            continue;
        };
        let (mut a, mut b) = (Frame::new(14), Frame::new(14));
        joined.write_link(k, &qd, &mut a);
        tree.write_link(t, &qd, &mut b);
        assert!(
            (a.pose.to_homogeneous() - b.pose.to_homogeneous()).amax() < 1e-12,
            "{}",
            link.name
        );
        assert!((&a.jacobian - &b.jacobian).amax() < 1e-12, "{}", link.name);
        compared += 1;
    }
    // Every moving link of both arms (link1 to the tool, 9 each; the tree
    // calls the bases `left_mount` and `right_mount`).
    assert_eq!(compared, 18);
    // The same self pairs, less the torso's (it is not in the joined model).
    assert_eq!(joined.self_pairs().len(), 49 + 2 * 15);
}

#[test]
fn robots_whose_names_clash_are_refused_with_the_name() {
    let err = two_arms("arm_", "arm_").unwrap_err().to_string();
    assert!(
        err.contains("`arm_base`") && err.contains("prefixes"),
        "{err}"
    );
}

const SCENARIO: &str = r#"
name = "two robots"
fixtures = ["both.vf"]
q0 = "(0, 50, 0, -70, 0, 60, 0, 0, 50, 0, -70, 0, 60, 0) deg"
rate = 500
cycles = 400

[[robots]]
urdf = "LBR7"
prefix = "left_"
position = "(0, 25, 45) cm"

[[robots]]
urdf = "LBR7"
prefix = "right_"
position = "(0, -25, 45) cm"
rpy = "(0, 0, 180) deg"

[frames.right_goal]
position = "(0.55, -0.1, 0.7) m"

[goal]
waypoints = ["(0.55, 0.1, 0.7) m"]
"#;

/// A scenario's `[[robots]]`: both arms in one controller, each tool reaching
/// its goal, `vfc check --robot` seeing the prefixed links.
#[test]
fn a_scenario_drives_two_robots_from_two_files() {
    let dir = std::env::temp_dir().join("vfc-two-robots");
    std::fs::create_dir_all(&dir).unwrap();
    let lbr7 = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/robots/lbr7.urdf");
    let vf = "uses frame tip, goal, right_tool, right_goal;\n\
              objective left { follow tip -> goal; rows translation; gain 0.2; }\n\
              objective right { follow right_tool -> right_goal; rows translation; gain 0.2; }\n\
              constraint limits { joint_limits all absolute margin 2 deg; }\n\
              constraint keep_clear { self_collision urdf; safety 1 cm; influence 5 cm; }\n";
    std::fs::write(dir.join("both.vf"), vf).unwrap();
    let toml = SCENARIO.replace("LBR7", lbr7.to_str().unwrap());
    let s = Scenario::parse(&toml, &dir.join("both.toml")).unwrap_or_else(|e| panic!("{e}"));
    let schema = s.schema().unwrap();
    assert!(schema.get("right_link4").is_some());
    assert!(schema.get("left_tool").is_some());
    let log = simulate(&s, BackendKind::Dense, &mut |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
    assert!(log.records.iter().all(|r| r.status == "optimal"));
    let last = log.records.last().unwrap();
    let mut chain = s.chain().unwrap();
    chain.move_to(&last.q);
    let k = chain
        .links
        .iter()
        .position(|l| l.name == "right_tool")
        .unwrap();
    let mut f = Frame::new(14);
    chain.write_link(k, &[], &mut f);
    let right = (f.pose.translation.vector - nalgebra::Vector3::new(0.55, -0.1, 0.7)).norm();
    let left = (last.tip - nalgebra::Vector3::new(0.55, 0.1, 0.7)).norm();
    assert!(
        left < 1e-3 && right < 1e-3,
        "left {left} m, right {right} m from the goals"
    );
}

#[test]
fn a_scenario_with_urdf_and_robots_is_refused() {
    let toml = format!("urdf = \"x.urdf\"\n{SCENARIO}");
    let err = Scenario::parse(&toml, Path::new("s.toml")).unwrap_err();
    assert!(err.message.contains("not both"), "{}", err.message);
}
