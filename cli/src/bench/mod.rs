//! `vfc bench`: the built-in suite, both backends in one run.
//!
//! Every cycle is timed on its own (fill plus solve, `Instant` around both), after
//! at least 0.2 s of untimed cycles and an untimed pass over all instances. Heap
//! allocations are counted by
//! [`vfc::alloc_counter`] over the timed cycles when the binary installs it.

pub mod arms;
pub mod avoid;
pub mod check;
pub mod markdown;
pub mod panda;
pub mod rng;
pub mod scenarios;
pub mod soak;
pub mod teleop;

use scenarios::Scenario;
use serde::Serialize;
use std::time::Instant;
use vfc::alloc_counter;
use vfc::optimizer::{BackendKind, ControlOptimizer};

/// How much to run.
#[derive(Debug, Clone, Copy)]
pub struct BenchOptions {
    /// Instances per scenario (the anchor cycles 1000).
    pub instances: usize,
    /// Timed cycles per scenario for the dense backend, at least one pass.
    pub dense_cycles: usize,
    /// Timed passes over the instances for clarabel.
    pub clarabel_passes: usize,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self {
            instances: 1000,
            dense_cycles: 50_000,
            clarabel_passes: 1,
        }
    }
}

/// One line of the report.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    /// Scenario name.
    pub scenario: String,
    /// Backend name.
    pub backend: String,
    /// Median microseconds per cycle (fill + solve).
    pub median_us: f64,
    /// 99th percentile microseconds per cycle.
    pub p99_us: f64,
    /// Fraction of cycles solved optimal (for `check-*`: of checks that were clean).
    pub optimal_rate: f64,
    /// Largest `|f - f_other| / max(||d||^2, |f|, |f_other|, 1e-6)` over the instances.
    pub max_objective_gap: f64,
    /// Heap allocations per timed cycle.
    pub allocs_per_cycle: f64,
    /// Timed cycles.
    pub cycles: usize,
}

struct Measured {
    times_us: Vec<f64>,
    /// Objective per instance (NaN when not optimal) and its scale `||d||^2`.
    objectives: Vec<(f64, f64)>,
    optimal: usize,
    allocations: u64,
}

/// The outcome of one benchmark cycle.
#[derive(Debug, Clone, Copy)]
pub struct Outcome {
    /// Whether the cycle gave a step: optimal, or the recovery step of
    /// priority levels in conflict.
    pub optimal: bool,
    /// Its objective value.
    pub objective: f64,
    /// `||d||^2`, the objective of the hold-still command.
    pub scale: f64,
}

impl Outcome {
    fn of(opt: &ControlOptimizer) -> Self {
        let sol = opt.solution();
        Self {
            optimal: sol.status.has_step(),
            objective: sol.objective,
            scale: opt.tableau().d.norm_squared(),
        }
    }
}

impl Outcome {
    /// The outcome of a controller's whole cycle on `registry` (a refused cycle
    /// is not optimal).
    pub fn of_controller(
        controller: &mut vfc::runtime::Controller,
        registry: &vfc::state::Registry,
    ) -> Self {
        match controller.cycle(registry) {
            Ok(_) => Self::of(controller.optimizer()),
            Err(_) => Self {
                optimal: false,
                objective: f64::NAN,
                scale: 0.0,
            },
        }
    }
}

/// Something that runs one benchmark cycle on instance `i`.
pub trait Runner {
    /// Runs the cycle.
    fn cycle(&mut self, i: usize) -> Outcome;
}

/// A benchmark scenario: named instances and a runner per backend.
pub trait Workload {
    /// The scenario's name.
    fn name(&self) -> &str;
    /// How many instances are cycled through.
    fn instances(&self) -> usize;
    /// A fresh runner on `kind`.
    fn runner(&self, kind: BackendKind) -> Box<dyn Runner + '_>;
}

struct OptimizerRunner<'a> {
    scenario: &'a Scenario,
    opt: ControlOptimizer,
}

impl Runner for OptimizerRunner<'_> {
    fn cycle(&mut self, i: usize) -> Outcome {
        self.scenario.instances[i].fill(&mut self.opt);
        self.opt.solve();
        Outcome::of(&self.opt)
    }
}

impl Workload for Scenario {
    fn name(&self) -> &str {
        self.name
    }
    fn instances(&self) -> usize {
        self.instances.len()
    }
    fn runner(&self, kind: BackendKind) -> Box<dyn Runner + '_> {
        Box::new(OptimizerRunner {
            scenario: self,
            opt: ControlOptimizer::new(self.n, kind),
        })
    }
}

fn measure(workload: &dyn Workload, kind: BackendKind, passes: usize) -> Measured {
    let mut runner = workload.runner(kind);
    let count = workload.instances();
    // Untimed: at least 0.2 s of cycles, so that clocks and caches have settled.
    let settle = Instant::now();
    while settle.elapsed().as_secs_f64() < 0.2 {
        for i in 0..count.min(100) {
            runner.cycle(i);
        }
    }
    let objectives = (0..count)
        .map(|i| {
            let o = runner.cycle(i);
            (if o.optimal { o.objective } else { f64::NAN }, o.scale)
        })
        .collect();
    // Written once before timing so that no page fault lands in a timed cycle.
    let mut times_us = vec![f64::NAN; passes * count];
    let mut slot = 0;
    let mut optimal = 0;
    let before = alloc_counter::allocations();
    for _ in 0..passes {
        for i in 0..count {
            let start = Instant::now();
            let ok = runner.cycle(i).optimal;
            let elapsed = start.elapsed();
            times_us[slot] = elapsed.as_secs_f64() * 1e6;
            slot += 1;
            optimal += usize::from(ok);
        }
    }
    let allocations = alloc_counter::allocations() - before;
    Measured {
        times_us,
        objectives,
        optimal,
        allocations,
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

/// Objectives below this (a residual under 1 mm, squared) are compared absolutely.
const GAP_FLOOR: f64 = 1e-6;

fn gap(a: &[(f64, f64)], b: &[(f64, f64)]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(&(fa, scale), &(fb, _))| {
            if fa.is_nan() || fb.is_nan() {
                return f64::NAN;
            }
            (fa - fb).abs() / scale.max(fa.abs()).max(fb.abs()).max(GAP_FLOOR)
        })
        .fold(0.0, |m: f64, g| {
            if g.is_nan() || m.is_nan() {
                f64::NAN
            } else {
                m.max(g)
            }
        })
}

/// Runs one scenario on both backends.
pub fn run_scenario(scenario: &dyn Workload, options: BenchOptions) -> Vec<BenchRow> {
    let count = scenario.instances().max(1);
    let dense_passes = options.dense_cycles.div_ceil(count).max(1);
    let runs: Vec<(BackendKind, Measured)> = BackendKind::ALL
        .iter()
        .map(|&kind| {
            let passes = if kind == BackendKind::Dense {
                dense_passes
            } else {
                options.clarabel_passes.max(1)
            };
            (kind, measure(scenario, kind, passes))
        })
        .collect();
    runs.iter()
        .map(|(kind, m)| {
            let other = runs.iter().find(|(k, _)| k != kind).map(|(_, o)| o);
            let mut sorted = m.times_us.clone();
            sorted.sort_by(f64::total_cmp);
            let cycles = sorted.len();
            BenchRow {
                scenario: scenario.name().to_string(),
                backend: kind.name().to_string(),
                median_us: percentile(&sorted, 0.5),
                p99_us: percentile(&sorted, 0.99),
                optimal_rate: m.optimal as f64 / cycles.max(1) as f64,
                max_objective_gap: other.map_or(f64::NAN, |o| gap(&m.objectives, &o.objectives)),
                allocs_per_cycle: m.allocations as f64 / cycles.max(1) as f64,
                cycles,
            }
        })
        .collect()
}

/// The whole suite: the optimizer scenarios, then the controller's.
pub fn suite(instances: usize) -> Vec<Box<dyn Workload>> {
    let mut all: Vec<Box<dyn Workload>> = scenarios::suite(instances)
        .into_iter()
        .map(|s| Box::new(s) as Box<dyn Workload>)
        .collect();
    all.push(Box::new(teleop::Teleop::new(instances, 13)));
    for variant in [teleop::Variant::Levels, teleop::Variant::Recover] {
        all.push(Box::new(teleop::Teleop::new(instances, 13).with(variant)));
    }
    all.push(Box::new(panda::PandaTeleop::new(instances, 17)));
    all.push(Box::new(avoid::Avoidance::new(instances, 19)));
    for k in [1, 10, 50] {
        all.push(Box::new(avoid::Avoidance::near(instances, 23, k)));
    }
    all.push(Box::new(arms::Arms::bimanual(instances, 29)));
    for k in [1, 2, 4] {
        all.push(Box::new(arms::Arms::row(k, instances, 31)));
    }
    all
}

/// Runs the whole suite.
pub fn run(options: BenchOptions) -> Vec<BenchRow> {
    suite(options.instances)
        .iter()
        .flat_map(|s| run_scenario(s.as_ref(), options))
        .collect()
}

/// The report as a fixed-width table.
pub fn table(rows: &[BenchRow]) -> String {
    let mut out = format!(
        "{:<18} {:<9} {:>10} {:>10} {:>8} {:>10} {:>12} {:>8}\n",
        "scenario",
        "backend",
        "median_us",
        "p99_us",
        "optimal",
        "max_gap",
        "allocs/cycle",
        "cycles"
    );
    for r in rows {
        out += &format!(
            "{:<18} {:<9} {:>10.3} {:>10.3} {:>8.3} {:>10.1e} {:>12.2} {:>8}\n",
            r.scenario,
            r.backend,
            r.median_us,
            r.p99_us,
            r.optimal_rate,
            r.max_objective_gap,
            r.allocs_per_cycle,
            r.cycles
        );
    }
    out
}
