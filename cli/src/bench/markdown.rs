//! The README's table of measured figures, written from a `vfc bench` run
//! (`vfc bench --markdown`), and what each scenario is. A test keeps the
//! README's table to these scenarios, in this order, with these descriptions.

use super::BenchRow;

/// Every scenario of the suite, in the order `vfc bench` runs them, and what it
/// measures.
pub const SCENARIOS: &[(&str, &str)] = &[
    (
        "cisst7",
        "the anchor's 7-joint problem: a 6-row task objective, the joint steps ±0.05 as 7 joint bounds and a plane",
    ),
    (
        "cisst7-rows",
        "`cisst7` with the joint steps as the anchor's 14 inequality rows",
    ),
    (
        "cisst7-slack",
        "`cisst7` with the plane softened by one slack",
    ),
    ("cisst7-eq", "`cisst7` with the equality `dq7 = 0`"),
    (
        "cisst7-traj",
        "`cisst7` along a smooth trajectory, where warm starts pay",
    ),
    (
        "cisst7-traj-rows",
        "`cisst7-traj` with the joint steps as 14 inequality rows",
    ),
    (
        "medium",
        "random, feasible by construction: 7 joints, 3 slacks, 12 objective, 40 inequality and 3 equality rows (about 6 active)",
    ),
    (
        "large",
        "random: 40 joints, 6 slacks, 40 objective, 120 inequality and 6 equality rows (about 32 active)",
    ),
    (
        "controller-teleop7",
        "the whole controller cycle: state write, safety check, reserve, fill and solve of follow, joint limits and a soft plane",
    ),
    (
        "teleop7-levels",
        "`controller-teleop7` in three strict levels: joint limits; a hard plane and the goal's position; the goal's orientation",
    ),
    (
        "teleop7-recover",
        "`controller-teleop7` with a hard plane out of reach under 1 mrad joint steps: every cycle is a recovery step (`optimal`: steps)",
    ),
    (
        "panda-teleop",
        "the Panda's URDF kinematics plus the controller loaded from `teleop.vf` (29 inequality rows)",
    ),
    (
        "avoid7-80",
        "collision avoidance on the lbr7 URDF: 8 capsule bodies on its links against 10 obstacles (80 candidate pairs, those within 10 cm give rows), follow and joint limits",
    ),
    (
        "avoid7-near1",
        "how avoidance scales: the tool alone against 1 sphere within the influence distance (1 row), follow and joint limits",
    ),
    (
        "avoid7-near10",
        "`avoid7-near1` with 10 spheres within the influence distance (10 rows)",
    ),
    (
        "avoid7-near50",
        "`avoid7-near1` with 50 spheres within the influence distance (50 rows)",
    ),
    (
        "bimanual14",
        "two arms on one torso, 14 joints in one controller: self-collision over the URDF's bodies (91 candidate pairs: within each arm, between the arms, with the torso), both tools following goals, joint limits",
    ),
    (
        "arms7",
        "how the cost grows with the joints: one lbr7 arm, self-collision over its URDF bodies (15 candidate pairs), the tool following its goal, joint limits",
    ),
    (
        "arms14",
        "`arms7` with two arms joined from the URDF 60 cm apart (14 joints, 79 candidate pairs)",
    ),
    (
        "arms28",
        "`arms7` with four arms in a row (28 joints, 354 candidate pairs)",
    ),
    (
        "check-1000",
        "`vfc check` of a generated file of 1000 fixtures of twelve kinds: parse, check, compile (`optimal`: clean checks)",
    ),
];

/// The table's header.
pub const HEADER: &str = "| scenario | what it measures | dense median µs | dense p99 µs | clarabel median µs | optimal | max gap | dense allocs/cycle |\n| --- | --- | --- | --- | --- | --- | --- | --- |";

/// The table for `rows`: one line per scenario of [`SCENARIOS`] that ran.
pub fn table(rows: &[BenchRow]) -> String {
    let mut out = HEADER.to_string();
    for (name, what) in SCENARIOS {
        let of = |backend: &str| {
            rows.iter()
                .find(|r| r.scenario == *name && r.backend == backend)
        };
        let Some(first) = of("dense").or_else(|| rows.iter().find(|r| r.scenario == *name)) else {
            continue;
        };
        let clarabel = of("clarabel").map_or("-".into(), |r| format!("{:.1}", r.median_us));
        let number = |v: f64, digits: usize| {
            if v.is_finite() {
                format!("{v:.digits$}")
            } else {
                "-".into()
            }
        };
        let gap = if first.max_objective_gap.is_finite() {
            format!("{:.1e}", first.max_objective_gap)
        } else {
            "-".into()
        };
        out += &format!(
            "\n| `{name}` | {what} | {} | {} | {clarabel} | {:.3} | {gap} | {} |",
            number(first.median_us, 2),
            number(first.p99_us, 2),
            first.optimal_rate,
            number(first.allocs_per_cycle, 2),
        );
    }
    out
}
