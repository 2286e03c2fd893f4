//! `vfc bench --soak [CYCLES]`: `controller-teleop7` for many cycles (ten
//! million by default) while another thread, every 1000 cycles, changes a
//! runtime parameter and adds or removes a fixture, as an operator's console
//! would. It reports the cycle time's median, p99.99 and maximum, the
//! control thread's allocations per cycle, and the resident memory after the
//! warm-up and at the end: a leak or a growing queue shows as growth.
//!
//! The fixture set is the one of `controller-teleop7`, written in `.vf` so that
//! the table's height is a runtime parameter.

use super::teleop::{LIMIT, N, Teleop};
use serde::Serialize;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};
use vfc::alloc_counter;
use vfc::fixture::{Plane, Softness};
use vfc::optimizer::BackendKind;
use vfc::runtime::{Command, Controller};
use vfc::state::{JointState, Registry};

const FIXTURES: &str = "uses frame tip, goal;
param floor = -2 cm;
objective follow { follow tip -> goal; }
constraint limits { joint_limits all absolute; }
constraint plane { plane tip normal (0, 0, 1) through (0, 0, floor); soft cost 1 limit 1 cm; }
";

/// Histogram buckets of 10 ns up to 1 ms; longer cycles count in the last.
const BUCKET_NS: u64 = 10;
const BUCKETS: usize = 100_000;

/// What a soak run measured.
#[derive(Debug, Clone, Serialize)]
pub struct SoakReport {
    /// Cycles run.
    pub cycles: u64,
    /// Median cycle time (state write + controller cycle), µs.
    pub median_us: f64,
    /// 99.99th percentile, µs.
    pub p9999_us: f64,
    /// Longest cycle, µs.
    pub max_us: f64,
    /// Heap allocations on the control thread per cycle.
    pub allocs_per_cycle: f64,
    /// Cycles that were not optimal (or refused).
    pub not_optimal: u64,
    /// Runtime parameter changes that reached the controller's queue.
    pub parameter_changes: u64,
    /// Fixtures added and removed from the other thread.
    pub adds_and_removes: u64,
    /// Resident memory after the warm-up, KiB.
    pub rss_start_kib: u64,
    /// Resident memory at the end, KiB.
    pub rss_end_kib: u64,
}

/// Resident set size from `/proc/self/status` (0 where there is none).
fn rss_kib() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            let line = s.lines().find(|l| l.starts_with("VmRSS:"))?.to_owned();
            line.split_whitespace().nth(1)?.parse().ok()
        })
        .unwrap_or(0)
}

/// Runs the soak for `cycles` cycles.
pub fn run(cycles: u64) -> Result<SoakReport, String> {
    let teleop = Teleop::new(1000, 13);
    let mut registry = Registry::new();
    let mut joints = JointState::new((1..=N).map(|i| format!("j{i}")));
    for i in 0..N {
        joints
            .set_limits(i, -LIMIT, LIMIT, 2.0)
            .map_err(|e| e.to_string())?;
    }
    let fresh = |e: vfc::state::StateError| e.to_string();
    let arm = registry.add_joints("arm", joints).map_err(fresh)?;
    let tip = registry.add_frame("tip", arm).map_err(fresh)?;
    let goal = registry.add_frame("goal", arm).map_err(fresh)?;
    let mut controller = Controller::new(N, BackendKind::Dense);
    controller
        .load_str("soak.vf", FIXTURES, &registry)
        .map_err(|e| e.to_string())?;

    let done = Arc::new(AtomicBool::new(false));
    let progress = Arc::new(AtomicU64::new(0));
    let operator = {
        let (done, progress) = (done.clone(), progress.clone());
        let (parameters, sender) = (controller.parameters(), controller.sender());
        std::thread::spawn(move || {
            let (mut changes, mut adds) = (0u64, 0u64);
            let mut spare = None;
            let mut seen = 0;
            while !done.load(Ordering::Relaxed) {
                let now = progress.load(Ordering::Relaxed) / 1000;
                if now == seen {
                    std::thread::sleep(Duration::from_micros(100));
                    continue;
                }
                seen = now;
                let height = if now % 2 == 0 { "-2 cm" } else { "-1.9 cm" };
                changes += u64::from(parameters.set("floor", height).is_ok());
                let sent = match spare.take() {
                    None => {
                        let deep = Plane {
                            frame: tip,
                            normal: nalgebra::Unit::new_normalize(nalgebra::Vector3::z()),
                            point: nalgebra::Vector3::new(0.0, 0.0, -1.0),
                            softness: Softness::Hard,
                        };
                        sender
                            .add("spare", Box::new(deep), true)
                            .map(|id| spare = Some(id))
                    }
                    Some(id) => sender.send(Command::Remove(id)),
                };
                adds += u64::from(sent.is_ok());
            }
            (changes, adds)
        })
    };

    let mut histogram = vec![0u64; BUCKETS];
    let mut cycle = |i: u64| {
        let inst = &teleop.instances[(i % 1000) as usize];
        registry.joints_mut(arm).position.copy_from_slice(&inst.q);
        let frame = registry.frame_mut(tip);
        frame.pose = inst.tip;
        frame.jacobian.copy_from(&inst.jacobian);
        registry.frame_mut(goal).pose = inst.goal;
        registry.update_derived();
        controller
            .cycle(&registry)
            .is_ok_and(|s| s.status.is_optimal())
    };
    // The warm-up already sees the operator's changes, so that the set has had
    // its largest shape before the count starts.
    const WARM_UP: u64 = 100_000;
    for i in 0..WARM_UP {
        cycle(i);
        progress.store(i + 1, Ordering::Relaxed);
    }
    let rss_start_kib = rss_kib();
    let (mut not_optimal, mut max_ns) = (0u64, 0u64);
    let allocated = alloc_counter::allocations();
    for i in WARM_UP..WARM_UP + cycles {
        let start = Instant::now();
        let optimal = cycle(i);
        let ns = start.elapsed().as_nanos() as u64;
        histogram[((ns / BUCKET_NS) as usize).min(BUCKETS - 1)] += 1;
        max_ns = max_ns.max(ns);
        not_optimal += u64::from(!optimal);
        progress.store(i + 1, Ordering::Relaxed);
    }
    let allocations = alloc_counter::allocations() - allocated;
    done.store(true, Ordering::Relaxed);
    let (parameter_changes, adds_and_removes) = operator
        .join()
        .map_err(|_| "the operator thread panicked")?;
    controller.sender().reclaim();
    let percentile = |p: f64| {
        let rank = ((p * cycles as f64).ceil() as u64).max(1);
        let mut seen = 0;
        let bucket = histogram
            .iter()
            .position(|&c| {
                seen += c;
                seen >= rank
            })
            .unwrap_or(BUCKETS - 1);
        (bucket as u64 * BUCKET_NS + BUCKET_NS / 2) as f64 / 1000.0
    };
    Ok(SoakReport {
        cycles,
        median_us: percentile(0.5),
        p9999_us: percentile(0.9999),
        max_us: max_ns as f64 / 1000.0,
        allocs_per_cycle: allocations as f64 / cycles.max(1) as f64,
        not_optimal,
        parameter_changes,
        adds_and_removes,
        rss_start_kib,
        rss_end_kib: rss_kib(),
    })
}
