//! The simulation loop of `vfc run`: a simulated robot, its goal and sensor, a
//! controller loaded from the scenario's `.vf` files, and a log of every cycle.

use super::rig::Rig;
use super::scenario::Scenario;
use crate::dsl::ast::Role;
use crate::dsl::program::CompiledFixture;
use crate::optimizer::BackendKind;
use crate::runtime::{Controller, LoadError, Mode};
use nalgebra::{Isometry3, Vector3};
use std::time::Instant;

/// One cycle of the log.
#[derive(Debug, Clone)]
pub struct Record {
    /// Time, s.
    pub t: f64,
    /// The solution's status (`refused` for a refused cycle).
    pub status: &'static str,
    /// Kinematics update plus controller cycle, µs.
    pub cycle_us: f64,
    /// Joint positions at the start of the cycle.
    pub q: Vec<f64>,
    /// Tip position, m.
    pub tip: Vector3<f64>,
    /// Tip z axis (the tool's shaft).
    pub tip_z: Vector3<f64>,
    /// Goal position, m.
    pub goal: Option<Vector3<f64>>,
    /// Per constraint column: the smallest room of its rows at the start of
    /// the cycle, in the rows' physical unit (m, rad; negative: outside by that
    /// much), not scaled by the approach gain. NaN when inactive.
    pub rooms: Vec<f64>,
    /// Per slack column: the largest slack value.
    pub slacks: Vec<f64>,
    /// The fixtures whose rows the solve relaxed (recovering) or found in
    /// conflict (infeasible), joined by `;`.
    pub conflict: String,
}

/// One fixture's violations over a run (see
/// [`Violation`](crate::runtime::Violation)), owned.
#[derive(Debug, Clone, PartialEq)]
pub struct ViolationRecord {
    /// The fixture.
    pub name: String,
    /// Where it is written, `file:line:column`.
    pub source: Option<String>,
    /// First and last cycle (from 1) it was violated or relaxed in.
    pub cycles: (u64, u64),
    /// How many cycles, and how many of them relaxed.
    pub count: (u64, u64),
    /// The worst depth in its unit, and the cycle.
    pub worst: (f64, u64),
    /// `"m"`, `"rad"` or `"1"`.
    pub unit: &'static str,
    /// Whether the worst depth was on a soft row.
    pub soft: bool,
    /// Cycles deeper than the step before allowed (see
    /// [`Violation::overshoots`](crate::runtime::Violation::overshoots)).
    pub overshoots: u64,
}

impl ViolationRecord {
    /// The first and last time, s, at `rate` Hz (cycle 1 is at t = 0).
    pub fn times(&self, dt: f64) -> (f64, f64) {
        (
            (self.cycles.0 - 1) as f64 * dt,
            (self.cycles.1 - 1) as f64 * dt,
        )
    }
}

/// A whole run.
#[derive(Debug, Clone)]
pub struct RunLog {
    /// Names of the constraint fixtures, in the order of [`Record::rooms`].
    pub room_columns: Vec<String>,
    /// Names of the fixtures with own slacks and of the slack groups, in the
    /// order of [`Record::slacks`].
    pub slack_columns: Vec<String>,
    /// Joint names and limits.
    pub joints: Vec<(String, f64, f64)>,
    /// The compiled fixtures (for drawing their geometry).
    pub fixtures: Vec<CompiledFixture>,
    /// Static frames of the scenario.
    pub frames: Vec<(String, Isometry3<f64>)>,
    /// Every cycle.
    pub records: Vec<Record>,
    /// Every fixture violated or relaxed during the run, in the set's order.
    pub violations: Vec<ViolationRecord>,
    /// The cycle time, s.
    pub dt: f64,
}

impl RunLog {
    /// The deepest violation of the run, hard or soft rows alike (depths in
    /// metres ranked before those in other units).
    pub fn worst(&self) -> Option<&ViolationRecord> {
        self.violations.iter().max_by(|a, b| {
            (a.unit == "m", a.worst.0)
                .partial_cmp(&(b.unit == "m", b.worst.0))
                .unwrap_or(std::cmp::Ordering::Equal)
        })
    }
}

/// Why a run could not start.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The robot model or start is unusable.
    #[error("{0}")]
    Setup(String),
    /// A `.vf` file did not load.
    #[error("{0}")]
    Load(#[from] LoadError),
}

/// Runs the scenario; `progress(done, total)` is called as cycles complete.
pub fn simulate(
    s: &Scenario,
    backend: BackendKind,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<RunLog, RunError> {
    let dt = 1.0 / s.rate;
    let Rig {
        mut robot,
        mut registry,
        tip,
        goal,
        sensor,
        ..
    } = Rig::new(s)?;
    let sensor = sensor.zip(s.force.as_ref());
    let mut controller = Controller::new(robot.chain.dofs(), backend);
    controller.mode = s.mode;
    controller.on_conflict = s.on_conflict;
    let mut fixtures = Vec::new();
    for file in &s.fixtures {
        fixtures.extend(controller.load_file(file, &registry)?.fixtures);
    }
    // The link frames no fixture uses need not be computed every cycle.
    let used: Vec<_> = fixtures.iter().flat_map(|f| f.args.frames()).collect();
    robot.keep_frames(|id| id == tip || used.contains(&id));
    let params = controller.parameters();
    if let Some(unknown) = s.sets.iter().find(|p| params.get(&p.param).is_none()) {
        let declared = params.names();
        return Err(RunError::Setup(format!(
            "`set`: the .vf files declare no runtime parameter `{}` (they declare: {})",
            unknown.param,
            if declared.is_empty() {
                "none".into()
            } else {
                declared.join(", ")
            }
        )));
    }
    let mut next_set = 0;
    let room_columns: Vec<String> = fixtures
        .iter()
        .filter(|f| f.role() == Role::Constraint)
        .map(|f| f.name.clone())
        .collect();
    let mut slack_columns: Vec<String> = fixtures
        .iter()
        .filter(|f| {
            f.args
                .get("soft")
                .is_some_and(|a| matches!(a.val, crate::dsl::value::Val::OwnSlacks { .. }))
        })
        .map(|f| f.name.clone())
        .collect();
    for f in &fixtures {
        if let Some(crate::dsl::value::Val::Group(g, ..)) = f.args.get("soft").map(|a| &a.val)
            && !slack_columns.contains(g)
        {
            slack_columns.push(g.clone());
        }
    }
    let mut log = RunLog {
        room_columns,
        slack_columns,
        joints: robot
            .chain
            .joints
            .iter()
            .map(|j| (j.name.clone(), j.lower, j.upper))
            .collect(),
        fixtures,
        frames: s.frames.clone(),
        records: Vec::with_capacity(s.cycles.min(100_000)),
        violations: Vec::new(),
        dt,
    };
    for k in 0..s.cycles {
        let t = k as f64 * dt;
        // Scripted sets, as from a user interface: from this cycle on.
        while let Some(p) = s.sets.get(next_set).filter(|p| p.at <= t + 1e-9 * dt) {
            params.set(&p.param, &p.value).map_err(|e| {
                RunError::Setup(format!("`set` {} = \"{}\" at {t} s: {e}", p.param, p.value))
            })?;
            next_set += 1;
        }
        if let Some((id, g)) = &goal {
            registry.frame_mut(*id).pose = g.pose(t);
        }
        let started = Instant::now();
        robot.write(&mut registry);
        if let Some((id, f)) = &sensor {
            let p = registry.frame(tip).pose.translation.vector;
            let mut w = f.profile.at(t);
            if let Some(c) = &f.contact {
                w += c.wrench(&p);
            }
            registry
                .sensor_mut(*id)
                .values
                .copy_from_slice(w.as_slice());
        }
        registry.update_derived();
        let result = controller.cycle(&registry);
        let cycle_us = started.elapsed().as_secs_f64() * 1e6;
        let outcome = result.map(|sol| (sol.status.name(), sol.status.has_step(), sol.x.clone()));
        let tip_pose = registry.frame(tip).pose;
        let mut record = Record {
            t,
            status: "refused",
            cycle_us,
            q: robot.q.as_slice().to_vec(),
            tip: tip_pose.translation.vector,
            tip_z: tip_pose.rotation * Vector3::z(),
            goal: goal
                .as_ref()
                .map(|(id, _)| registry.frame(*id).pose.translation.vector),
            rooms: vec![f64::NAN; log.room_columns.len()],
            slacks: vec![0.0; log.slack_columns.len()],
            conflict: String::new(),
        };
        match outcome {
            Ok((status, step, x)) => {
                record.status = status;
                observe(&controller, &log, &mut record);
                if step {
                    // In velocity mode the solution is dq / dt.
                    let dq = match s.mode {
                        Mode::Position => x,
                        Mode::Velocity { dt } => x * dt,
                    };
                    robot.step(&dq);
                } else {
                    robot.hold();
                }
            }
            Err(_) => robot.hold(),
        }
        log.records.push(record);
        progress(k + 1, s.cycles);
    }
    log.violations = controller
        .violations()
        .map(|v| ViolationRecord {
            name: v.name.to_string(),
            source: v.source.map(str::to_string),
            cycles: (v.first_cycle, v.last_cycle),
            count: (v.cycles, v.relaxed_cycles),
            worst: (v.worst_depth, v.worst_cycle),
            unit: v.unit,
            soft: v.soft,
            overshoots: v.overshoots,
        })
        .collect();
    Ok(log)
}

/// Rooms, slacks and the conflicting fixtures of the last cycle.
fn observe(controller: &Controller, log: &RunLog, record: &mut Record) {
    for r in controller.report() {
        if let Some(col) = log.room_columns.iter().position(|c| c == r.name) {
            record.rooms[col] = r.rooms().fold(f64::INFINITY, f64::min);
        }
        if let Some(col) = log.slack_columns.iter().position(|c| c == r.name) {
            record.slacks[col] = r.slacks().iter().copied().fold(0.0, f64::max);
        }
    }
    for (name, values) in controller.slack_group_values() {
        if let Some(col) = log.slack_columns.iter().position(|c| c == name) {
            record.slacks[col] = values.iter().copied().fold(0.0, f64::max);
        }
    }
    record.conflict = controller
        .conflicting_fixtures()
        .collect::<Vec<_>>()
        .join(";");
}
