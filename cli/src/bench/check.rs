//! `check-1000`: `vfc check` of a generated file of 1000 fixtures (all kinds,
//! with slack groups, constants and runtime parameters), timed per whole check:
//! reading from memory, parsing, checking and compiling.

use super::BenchRow;
use std::time::Instant;
use vfc::dsl::check::{CheckOptions, check_source};
use vfc::dsl::manifest::Manifest;

/// The robot the generated file checks against.
const ROBOT: &str = include_str!("../../../fixtures/robots/arm7.toml");

/// A file of `n` fixtures cycling through every kind, each with its own
/// numbers, so that nothing is shared between fixtures except the declarations.
pub fn generated_file(n: usize) -> String {
    let mut s = String::from(
        "uses frame tip, goal, table, workspace;\nuses sensor wrench: wrench;\n\
         const lift = 2 cm;\nparam reach = 30 cm;\n\
         slack margin[1] cost 100 limits 0 .. 2 mm;\n\n",
    );
    for i in 0..n {
        let x = (i % 97) as f64 * 1e-3;
        let body = match i % 12 {
            0 => format!(
                "objective f{i} {{ follow tip -> goal; gain 0.{}; weight {}; }}",
                1 + i % 9,
                1 + i % 5
            ),
            1 => format!(
                "constraint f{i} {{ plane tip normal (0, {x}, 1) through (0, 0, lift); soft margin; }}"
            ),
            2 => format!(
                "constraint f{i} {{ sphere tip center ({x}, 0, 0.4) m radius reach inside; }}"
            ),
            3 => format!(
                "constraint f{i} {{ cylinder tip through (0.6, {x}, 0) m axis (0, 0, 1) radius 5 cm; }}"
            ),
            4 => format!(
                "constraint f{i} {{ cone tip axis (0, {x}, -1) angle 45 deg; approach 0.5; }}"
            ),
            5 => format!(
                "constraint f{i} {{ box tip in workspace half_extents (30, 30, {}) cm; }}",
                20 + i % 7
            ),
            6 => format!(
                "constraint f{i} {{ rcm tip through (0.45, {x}, 0.35) m tolerance 1 mm sides 8; }}"
            ),
            7 => format!(
                "constraint f{i} {{ joint_limits [j1, j2, j3] step lower -1 deg upper {} deg; }}",
                1 + i % 4
            ),
            8 => format!(
                "objective f{i} {{ admittance tip wrench gain {} mm/N torque_gain 0.01 rad/(N m); }}",
                1 + i % 3
            ),
            9 => format!(
                "objective f{i} {{ posture all reference (0, 30, 0, -60, 0, 90, {}) deg; weight 0.01; }}",
                i % 45
            ),
            10 => format!(
                "constraint f{i} {{ cartesian_limits tip linear {} mm angular 1 deg; }}",
                1 + i % 5
            ),
            _ => format!(
                "constraint f{i} {{ surface tip on table; soft cost 10 limit {} mm; }}",
                1 + i % 3
            ),
        };
        s.push_str(&body);
        s.push('\n');
    }
    s
}

/// Times `runs` checks of the generated file of `fixtures` fixtures.
pub fn run(fixtures: usize, runs: usize) -> BenchRow {
    let text = generated_file(fixtures);
    let robot = Manifest::parse(ROBOT).map(|m| m.schema()).ok();
    let options = CheckOptions {
        robot,
        ..CheckOptions::default()
    };
    let check = || check_source("generated.vf", &text, &options);
    let warm = Instant::now();
    while warm.elapsed().as_secs_f64() < 0.2 {
        check();
    }
    let mut times = Vec::with_capacity(runs);
    let mut clean = 0;
    for _ in 0..runs.max(1) {
        let start = Instant::now();
        let checked = check();
        times.push(start.elapsed().as_secs_f64() * 1e6);
        clean += usize::from(
            checked.diagnostics.is_empty() && checked.program.fixtures.len() == fixtures,
        );
    }
    times.sort_by(f64::total_cmp);
    BenchRow {
        scenario: format!("check-{fixtures}"),
        backend: "checker".into(),
        median_us: super::percentile(&times, 0.5),
        p99_us: super::percentile(&times, 0.99),
        optimal_rate: clean as f64 / times.len() as f64,
        max_objective_gap: f64::NAN,
        allocs_per_cycle: f64::NAN,
        cycles: times.len(),
    }
}
