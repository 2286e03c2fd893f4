//! `vfc run`: outputs (summary, CSV, SVG), and clear errors, never panics, for
//! malformed scenarios, URDFs and `.vf` files.

use crate::cli::vfc;

use proptest::prelude::*;
use std::path::{Path, PathBuf};

const GOOD: &str = r#"
name = "probe"
urdf = "ROBOTS/lbr7.urdf"
tip = "tool"
fixtures = ["probe.vf"]
q0 = "(0, 40, 0, -80, 0, 60, 0) deg"
rate = 500
cycles = 50

[goal]
waypoints = ["(0.6, 0, 0.22) m", "(0.6, 0.05, 0.1) m"]
duration = "0.1 s"
"#;

const VF: &str = "uses frame tip, goal;\n\
    objective f { follow tip -> goal; gain 0.2; }\n\
    constraint table { plane tip normal (0, 0, 1) through (0, 0, 15 cm); }\n\
    constraint limits { joint_limits all absolute; }\n";

/// A scenario folder with `scenario` and `vf` written into it.
fn folder(name: &str, scenario: &str, vf: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vfc-run-{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    let robots = Path::new(crate::ROOT).join("fixtures/robots");
    std::fs::write(
        dir.join("scenario.toml"),
        scenario.replace("ROBOTS", robots.to_str().unwrap()),
    )
    .unwrap();
    std::fs::write(dir.join("probe.vf"), vf).unwrap();
    dir
}

/// Cylinders and meshes are drawn in both position views (their names label
/// a line in each view's legend, besides the room plot's).
#[test]
fn the_plot_draws_cylinders_and_meshes_in_both_views() {
    let vf = "uses frame tip, goal;\n\
        objective f { follow tip -> goal; gain 0.2; }\n\
        constraint pillar { cylinder tip through (0.8, 0.3, 0) axis (0, 0, 1) radius 5 cm; }\n\
        constraint slab { cylinder tip through (0.9, -0.3, 0) axis (1, 1, 0) radius 3 cm; }\n\
        constraint plate { mesh tip vertices ((1, -0.2, 0), (1, 0.2, 0), (1, 0, 0.4)) m faces ((0, 1, 2)) influence 5 cm; }\n";
    let dir = folder("shapes", GOOD, vf);
    let scenario = dir.join("scenario.toml");
    let (code, out, err) = vfc(&["run", scenario.to_str().unwrap(), "--plot"]);
    assert_eq!(code, 0, "{out}{err}");
    let svg = std::fs::read_to_string(dir.join("scenario.svg")).unwrap();
    for name in ["pillar", "slab", "plate"] {
        let labels = svg.lines().filter(|l| l.trim() == name).count();
        assert_eq!(labels, 3, "`{name}` labels: {labels}");
    }
}

#[test]
fn a_run_prints_its_summary_and_writes_the_log_and_the_plot() {
    let dir = folder("good", GOOD, VF);
    let scenario = dir.join("scenario.toml");
    let (code, out, err) = vfc(&["run", scenario.to_str().unwrap(), "--plot"]);
    assert_eq!(code, 0, "{out}{err}");
    for line in [
        "cycles              50",
        "optimal             50",
        "refused             0",
        "worst violation",
        "cycle time          median",
    ] {
        assert!(out.contains(line), "missing `{line}` in\n{out}");
    }
    let csv = std::fs::read_to_string(dir.join("scenario.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("t_s,status,cycle_us,q_a1,"), "{header}");
    assert!(
        header.ends_with("room_table,room_limits,conflict"),
        "{header}"
    );
    assert_eq!(csv.lines().count(), 51);
    let lowest = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3 + 7 + 2).unwrap().parse::<f64>().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert!(
        lowest >= 0.15 - 1e-4,
        "the logged tip stays above the plane: {lowest}"
    );
    let svg = std::fs::read_to_string(dir.join("scenario.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("joints within their limits"));
    let (code, _, _) = vfc(&[
        "run",
        scenario.to_str().unwrap(),
        "--csv",
        dir.join("other.csv").to_str().unwrap(),
    ]);
    assert_eq!(code, 0);
    assert!(dir.join("other.csv").exists());
}

/// The logged tip positions of a run.
fn tip_path(dir: &Path) -> Vec<[f64; 3]> {
    let csv = std::fs::read_to_string(dir.join("scenario.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let at = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let cols = [at("tip_x"), at("tip_y"), at("tip_z")];
    csv.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            cols.map(|c| f[c].parse().unwrap())
        })
        .collect()
}

/// In velocity mode the optimizer solves for `dq / dt` (joint columns scaled by
/// `dt`) and the robot is stepped by `x dt`: the same motion as in position
/// mode, up to the damping, which the slack-free problem scales alike.
#[test]
fn a_velocity_mode_run_moves_the_robot_as_a_position_mode_run() {
    let position = folder("mode-position", GOOD, VF);
    let velocity = folder(
        "mode-velocity",
        &GOOD.replace("rate = 500", "rate = 500\nmode = \"velocity\""),
        VF,
    );
    for dir in [&position, &velocity] {
        let (code, out, err) = vfc(&["run", dir.join("scenario.toml").to_str().unwrap()]);
        assert_eq!(code, 0, "{out}{err}");
    }
    let (a, b) = (tip_path(&position), tip_path(&velocity));
    assert_eq!(a.len(), b.len());
    let moved = (0..3)
        .map(|i| (a[a.len() - 1][i] - a[0][i]).abs())
        .fold(0.0, f64::max);
    assert!(moved > 0.01, "the tip moves: {moved}");
    let gap = a
        .iter()
        .zip(&b)
        .flat_map(|(p, q)| (0..3).map(move |i| (p[i] - q[i]).abs()))
        .fold(0.0, f64::max);
    // The log has nine decimals (1 nm); the two runs differ by rounding only.
    assert!(
        gap < 1e-7,
        "velocity mode strays {gap} m from position mode"
    );
}

/// A `[[set]]` changes a runtime parameter during the run, from the first
/// cycle at or after its time: the table rises from 15 to 18 cm at 0.08 s and
/// the tip, on it by then, is lifted onto the new height.
#[test]
fn a_scripted_set_changes_a_parameter_during_the_run() {
    let vf = "uses frame tip, goal;\nparam height = 15 cm;\n\
        objective f { follow tip -> goal; gain 0.2; }\n\
        constraint table { plane tip normal (0, 0, 1) through (0, 0, height); }\n";
    let set = "\n[[set]]\nat = \"0.08 s\"\nparam = \"height\"\nvalue = \"18 cm\"\n";
    let dir = folder("set", &format!("{GOOD}{set}"), vf);
    let (code, out, err) = vfc(&["run", dir.join("scenario.toml").to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    let csv = std::fs::read_to_string(dir.join("scenario.csv")).unwrap();
    let z: Vec<(f64, f64)> = tip_path(&dir)
        .iter()
        .zip(csv.lines().skip(1))
        .map(|(p, l)| (l.split(',').next().unwrap().parse().unwrap(), p[2]))
        .collect();
    let before = z
        .iter()
        .filter(|(t, _)| *t < 0.08)
        .map(|p| p.1)
        .fold(f64::INFINITY, f64::min);
    assert!(
        (before - 0.15).abs() < 1e-3,
        "on the old table before the set: {before}"
    );
    // The log holds the tip at the start of each cycle: the lift shows one cycle later.
    let after = z
        .iter()
        .filter(|(t, _)| *t > 0.081)
        .map(|p| p.1)
        .fold(f64::INFINITY, f64::min);
    assert!(
        after >= 0.18 - 1e-4,
        "above the new table after the set: {after}"
    );

    let (code, text) = error_of(
        "set-unknown",
        &format!("{GOOD}{}", set.replace("height", "hieght")),
        vf,
    );
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains("no runtime parameter `hieght`") && text.contains("height"),
        "{text}"
    );
    let (code, text) = error_of(
        "set-bad",
        &format!("{GOOD}{}", set.replace("18 cm", "18 deg")),
        vf,
    );
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("`set` height = \"18 deg\""), "{text}");
}

fn error_of(name: &str, scenario: &str, vf: &str) -> (i32, String) {
    let dir = folder(name, scenario, vf);
    let (code, out, err) = vfc(&["run", dir.join("scenario.toml").to_str().unwrap()]);
    (code, format!("{out}{err}"))
}

#[test]
fn malformed_scenarios_say_which_field_is_wrong() {
    let cases: [(&str, String, &str); 12] = [
        (
            "set-time",
            format!("{GOOD}\n[[set]]\nat = \"-1 s\"\nparam = \"x\"\nvalue = \"1\"\n"),
            "`set[0].at` must be a time from the start",
        ),
        (
            "mode",
            GOOD.replace("rate = 500", "rate = 500\nmode = \"torque\""),
            "`mode` must be \"position\" or \"velocity\", not \"torque\"",
        ),
        ("syntax", GOOD.replace("rate = 500", "rate = "), "rate"),
        (
            "unknown-key",
            GOOD.replace("rate = 500", "rate = 500\nspeed = 3"),
            "speed",
        ),
        (
            "q0-length",
            GOOD.replace("(0, 40, 0, -80, 0, 60, 0) deg", "(0, 40) deg"),
            "initial q has 2 values",
        ),
        (
            "q0-range",
            GOOD.replace(
                "(0, 40, 0, -80, 0, 60, 0) deg",
                "(0, 400, 0, -80, 0, 60, 0) deg",
            ),
            "a2",
        ),
        ("rate", GOOD.replace("rate = 500", "rate = 0"), "rate"),
        (
            "cycles",
            GOOD.replace("cycles = 50", "cycles = 0"),
            "cycles",
        ),
        (
            "unit",
            GOOD.replace("\"(0.6, 0, 0.22) m\"", "\"(0.6, 0, 0.22) deg\""),
            "goal.waypoints[0]",
        ),
        (
            "duration",
            GOOD.replace("\"0.1 s\"", "\"-1 s\""),
            "goal.duration",
        ),
        (
            "urdf",
            GOOD.replace("lbr7.urdf", "nothing.urdf"),
            "nothing.urdf",
        ),
        (
            "tip",
            GOOD.replace("tip = \"tool\"", "tip = \"hand\""),
            "hand",
        ),
    ];
    for (name, scenario, expect) in cases {
        let (code, text) = error_of(name, &scenario, VF);
        assert_eq!(code, 2, "{name}: {text}");
        assert!(text.contains(expect), "{name}: `{expect}` not in {text}");
        assert!(!text.contains("panicked"), "{name}: {text}");
    }
}

#[test]
fn a_vf_file_with_errors_stops_the_run_with_its_diagnostics() {
    let (code, text) = error_of("bad-vf", GOOD, &VF.replace("15 cm", "15 deg"));
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("E0305"), "{text}");
    let (code, text) = error_of("no-vf", &GOOD.replace("probe.vf", "none.vf"), VF);
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("E0002") && text.contains("none.vf"), "{text}");
}

#[test]
fn a_missing_scenario_is_an_io_error() {
    let (code, _, err) = vfc(&["run", "no/such/scenario.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("cannot read"), "{err}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]

    #[test]
    fn mutated_scenarios_never_panic(pos in any::<usize>(), cut in 0usize..12, insert in "[-0-9a-z.,()\\[\\]\" =]{0,6}") {
        let mut text = GOOD.to_string();
        let at = pos % text.len();
        let at = (0..=at).rev().find(|&i| text.is_char_boundary(i)).unwrap_or(0);
        let end = (at + cut).min(text.len());
        let end = (end..=text.len()).find(|&i| text.is_char_boundary(i)).unwrap_or(text.len());
        text.replace_range(at..end, &insert);
        let dir = folder("mutated", &text.replace("cycles = 50", "cycles = 5"), VF);
        if let Ok(mut s) = vfc::sim::Scenario::read(&dir.join("scenario.toml")) {
            s.cycles = s.cycles.min(5);
            let _ = vfc::sim::simulate(&s, vfc::optimizer::BackendKind::Dense, &mut |_, _| {});
        }
    }
}

/// A start outside a hard constraint is a warning before the summary, naming
/// the fixture, where it is written and the distance; the run recovers, so
/// the exit code is 0.
#[test]
fn a_start_outside_a_hard_constraint_is_a_warning_with_the_distance() {
    let scenario = Path::new(crate::ROOT).join("examples/outside_box/scenario.toml");
    let csv = std::env::temp_dir().join("vfc-outside-box.csv");
    let (code, out, err) = vfc(&[
        "run",
        scenario.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("warning: the start pose is outside `box` (")
            && err.contains("outside_box.vf:16:12) by 53.525 mm"),
        "{err}"
    );
    assert!(out.contains("  recovering          13"), "{out}");
    assert!(
        out.contains("  relaxed             `box` in 13 cycles"),
        "{out}"
    );
    let log = std::fs::read_to_string(&csv).unwrap();
    assert!(log.lines().next().unwrap().ends_with(",conflict"));
    assert!(
        log.lines().nth(1).unwrap().ends_with(",box"),
        "{}",
        log.lines().nth(1).unwrap()
    );
}

/// One robot for check and run: a file that passes `vfc check --robot` with the
/// scenario's URDF runs under the scenario (links by their URDF names, the tip
/// as `tip`), `--robot SCENARIO.toml` also sees the scenario's static and goal
/// frames, and a frame neither has is refused by both, each message naming
/// the place to add it.
#[test]
fn check_and_run_see_the_same_robot() {
    let scenario = format!("{GOOD}\n[frames.lamp]\nposition = \"(0.5, 0, 0.8) m\"\n");
    let vf = "uses frame tip, tool, link4, goal, lamp;\n\
        objective f { follow tip -> goal; gain 0.2; }\n\
        constraint elbow { plane link4 normal (0, 0, 1) through (0, 0, 10 cm); }\n\
        constraint tool_up { plane tool normal (0, 0, 1) through (0, 0, 5 cm); }\n\
        constraint under_lamp { sphere tip center (0, 0, 0) radius 1.2 m; }\n\
        constraint lamp_frame { box tip in lamp half_extents (1, 1, 1) m; }\n";
    let dir = folder("one-robot", &scenario, vf);
    let (probe, scenario) = (dir.join("probe.vf"), dir.join("scenario.toml"));
    let (probe, scenario) = (probe.to_str().unwrap(), scenario.to_str().unwrap());
    let (code, out, err) = vfc(&["check", "--robot", scenario, probe]);
    assert_eq!(code, 0, "{out}{err}");
    let (code, out, err) = vfc(&["run", scenario]);
    assert_eq!(code, 0, "{out}{err}");

    // The URDF alone has the links and `tip`, not the scenario's frames.
    let urdf = Path::new(crate::ROOT).join("fixtures/robots/lbr7.urdf");
    let links_only = dir.join("links.vf");
    std::fs::write(
        &links_only,
        "uses frame tip, tool, link4;\n\
         constraint elbow { plane link4 normal (0, 0, 1) through (0, 0, 10 cm); }\n\
         constraint tool_up { plane tool normal (0, 0, 1) through (0, 0, 5 cm); }\n\
         constraint ball { sphere tip center (0, 0, 0) radius 1.2 m; }\n",
    )
    .unwrap();
    let links_only = links_only.to_str().unwrap();
    let (code, out, err) = vfc(&["check", "--robot", urdf.to_str().unwrap(), links_only]);
    assert_eq!(code, 0, "{out}{err}");
    let (_, out, err) = vfc(&["check", "--robot", urdf.to_str().unwrap(), probe]);
    let all = format!("{out}{err}");
    assert!(all.contains("E0101") && all.contains("URDF"), "{all}");
    assert!(!all.contains("W0002"), "one mistake, one diagnostic: {all}");
    // The message names the flag that adds the frame as an application
    // would; with the frames added (and a sensor), the same file checks clean.
    assert!(all.contains("vfc check --frame goal"), "{all}");
    let urdf = urdf.to_str().unwrap();
    let added = [
        "check", "--robot", urdf, "--frame", "goal", "--frame", "lamp",
    ];
    let (code, out, err) = vfc(&[&added[..], &[probe]].concat());
    assert_eq!(code, 0, "{out}{err}");
    let sensed = dir.join("sensed.vf");
    std::fs::write(
        &sensed,
        "uses frame tip;\nuses sensor ft: wrench;\nobjective c { admittance tip ft gain 1 mm/N; }\n",
    )
    .unwrap();
    let sensed = sensed.to_str().unwrap();
    let (code, out, err) = vfc(&["check", "--robot", urdf, "--sensor", "ft:wrench", sensed]);
    assert_eq!(code, 0, "{out}{err}");
    let (code, _, err) = vfc(&["check", "--robot", urdf, "--sensor", "ft", sensed]);
    assert_eq!(code, 2);
    assert!(
        err.contains("NAME:KIND") && err.contains("`--sensor wrench:wrench`"),
        "{err}"
    );

    // A frame nobody provides: the scenario's message says where to add it,
    // in `check` and in `run` alike.
    std::fs::write(
        dir.join("probe.vf"),
        "uses frame tip, shelf;\nconstraint c { plane shelf normal (0, 0, 1) through (0, 0, 0); }\n",
    )
    .unwrap();
    let (code, out, err) = vfc(&["check", "--robot", scenario, probe]);
    assert_eq!(code, 1);
    assert!(
        format!("{out}{err}").contains("[frames.shelf]"),
        "{out}{err}"
    );
    let (code, out, err) = vfc(&["run", scenario]);
    assert_eq!(code, 1);
    let all = format!("{out}{err}");
    assert!(
        all.contains("[frames.shelf]") && !all.contains("manifest"),
        "{all}"
    );
}
