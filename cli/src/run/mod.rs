//! `vfc run SCENARIO [--plot] [--csv FILE] [--backend B]`: runs a controller
//! loaded from `.vf` files against a simulated robot, prints a summary, writes a
//! CSV log and, with `--plot`, an SVG.

pub mod plot;
mod shapes;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use vfc::optimizer::BackendKind;
use vfc::runtime::{OVERSHOOT_HELP, depth_text};
use vfc::sim::{RunError, RunLog, Scenario};

/// Median and p99 of the cycle times, µs.
pub fn timing(log: &RunLog) -> (f64, f64) {
    let mut t: Vec<f64> = log.records.iter().map(|r| r.cycle_us).collect();
    t.sort_by(f64::total_cmp);
    let at = |p: f64| {
        t.get(((p * t.len() as f64).ceil() as usize).clamp(1, t.len().max(1)) - 1)
            .copied()
            .unwrap_or(f64::NAN)
    };
    (at(0.5), at(0.99))
}

/// The summary printed after a run.
pub fn summary(name: &str, log: &RunLog) -> String {
    let count = |s: &str| log.records.iter().filter(|r| r.status == s).count();
    let (optimal, recovering, refused) = (count("optimal"), count("recovering"), count("refused"));
    let (median, p99) = timing(log);
    let mut out = format!("{name}\n");
    out += &format!("  cycles              {}\n", log.records.len());
    out += &format!("  optimal             {optimal}\n");
    out += &format!("  recovering          {recovering}\n");
    out += &format!("  refused             {refused}\n");
    out += &format!(
        "  infeasible/other    {}\n",
        log.records.len() - optimal - recovering - refused
    );
    match log.worst() {
        None => out += "  worst violation     none\n",
        Some(w) => {
            out += &format!(
                "  worst violation     {} in `{}` ({} row, cycle {})\n",
                depth_text(w.worst.0, w.unit),
                w.name,
                if w.soft { "soft" } else { "hard" },
                w.worst.1
            );
        }
    }
    for v in &log.violations {
        let (from, to) = v.times(log.dt);
        out += &format!(
            "  violated            `{}`{}: {:.3} s to {:.3} s, {} cycles ({} relaxed), worst {}\n",
            v.name,
            v.source
                .as_deref()
                .map_or(String::new(), |s| format!(" at {s}")),
            from,
            to,
            v.count.0,
            v.count.1,
            depth_text(v.worst.0, v.unit),
        );
        if v.overshoots > 0 {
            out += &format!(
                "                      {} {} deeper than the step before allowed: {OVERSHOOT_HELP}\n",
                v.overshoots,
                if v.overshoots == 1 { "cycle" } else { "cycles" },
            );
        }
    }
    // Which fixtures the solves relaxed (recovering) or found in conflict
    // (infeasible, held still), in order of first appearance.
    let mut conflicts: Vec<(&str, &str, usize)> = Vec::new();
    for r in log.records.iter().filter(|r| !r.conflict.is_empty()) {
        match conflicts
            .iter_mut()
            .find(|c| c.0 == r.conflict && c.1 == r.status)
        {
            Some(c) => c.2 += 1,
            None => conflicts.push((&r.conflict, r.status, 1)),
        }
    }
    for (names, status, cycles) in conflicts {
        let names: Vec<String> = names.split(';').map(|n| format!("`{n}`")).collect();
        out += &format!(
            "  {:<19} {} in {cycles} cycles\n",
            if status == "recovering" {
                "relaxed"
            } else {
                "in conflict"
            },
            names.join(" + "),
        );
    }
    if let (Some(first), Some(last)) = (log.records.first(), log.records.last())
        && let Some(g) = last.goal
    {
        out += &format!(
            "  goal distance       {:.2} mm at the end ({:.2} mm at the start)\n",
            (g - last.tip).norm() * 1e3,
            first
                .goal
                .map_or(f64::NAN, |g0| (g0 - first.tip).norm() * 1e3)
        );
    }
    out += &format!(
        "  cycle time          median {median:.2} µs, p99 {p99:.2} µs (kinematics + controller)\n"
    );
    out
}

/// The log as CSV: time, status, cycle time, joints, tip, goal, rooms (in
/// the rows' units, m or rad, not scaled by the approach gain), slacks, and
/// the fixtures in conflict.
pub fn csv(log: &RunLog) -> String {
    let mut head = vec!["t_s".to_string(), "status".into(), "cycle_us".into()];
    head.extend(log.joints.iter().map(|(n, ..)| format!("q_{n}")));
    head.extend(["tip_x", "tip_y", "tip_z", "goal_x", "goal_y", "goal_z"].map(String::from));
    head.extend(log.room_columns.iter().map(|c| format!("room_{c}")));
    head.extend(log.slack_columns.iter().map(|c| format!("slack_{c}")));
    head.push("conflict".into());
    let mut out = head.join(",") + "\n";
    for r in &log.records {
        let mut row = vec![
            format!("{:.6}", r.t),
            r.status.to_string(),
            format!("{:.3}", r.cycle_us),
        ];
        row.extend(r.q.iter().map(|v| format!("{v:.9}")));
        row.extend(r.tip.iter().map(|v| format!("{v:.9}")));
        row.extend((0..3).map(|i| r.goal.map_or(String::new(), |g| format!("{:.9}", g[i]))));
        row.extend(r.rooms.iter().chain(&r.slacks).map(|v| {
            if v.is_nan() {
                String::new()
            } else {
                format!("{v:.9}")
            }
        }));
        row.push(r.conflict.clone());
        out += &(row.join(",") + "\n");
    }
    out
}

fn progress_bar(enabled: bool) -> impl FnMut(usize, usize) {
    let mut shown = usize::MAX;
    move |done, total| {
        if !enabled {
            return;
        }
        let percent = done * 100 / total.max(1);
        if percent == shown {
            return;
        }
        shown = percent;
        let bar = "#".repeat(percent / 4) + &" ".repeat(25 - percent / 4);
        let mut err = std::io::stderr();
        let _ = write!(err, "\r[{bar}] {percent:3}%  cycle {done}/{total}");
        if done == total {
            let _ = writeln!(err);
        }
    }
}

/// Runs `vfc run`. Exit 0 when every cycle gave a step (optimal or
/// recovering), 1 when some held still (or a `.vf` file did not load), 2 for
/// a usage or I/O error.
pub fn run(
    file: &Path,
    backend: BackendKind,
    csv_path: Option<&Path>,
    plot_path: Option<Option<PathBuf>>,
) -> ExitCode {
    let scenario = match Scenario::read(file) {
        Ok(s) => s,
        Err(e) => {
            tell!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let mut bar = progress_bar(crate::out::stderr_is_terminal());
    let log = match vfc::sim::simulate(&scenario, backend, &mut bar) {
        Ok(l) => l,
        Err(RunError::Load(e)) => {
            tell_raw!("{e}");
            tell!(
                "\nerror: the scenario's .vf files did not load; `vfc check --robot {} FILE.vf` checks one against exactly this scenario's robot and frames",
                file.display()
            );
            return ExitCode::from(1);
        }
        Err(e) => {
            tell!("error: {e}");
            return ExitCode::from(2);
        }
    };
    // The start pose against the hard constraints: the first cycle's rooms.
    for v in log.violations.iter().filter(|v| v.cycles.0 == 1 && !v.soft) {
        let column = log.room_columns.iter().position(|c| *c == v.name);
        let room = column.and_then(|c| log.records.first().map(|r| r.rooms[c]));
        let depth = room.filter(|r| r.is_finite()).map_or(v.worst.0, |r| -r);
        tell!(
            "warning: the start pose is outside `{}`{} by {}",
            v.name,
            v.source
                .as_deref()
                .map_or(String::new(), |s| format!(" ({s})")),
            depth_text(depth.max(0.0), v.unit)
        );
    }
    say!("{}", summary(&scenario.name, &log).trim_end());
    let csv_path = csv_path.map_or_else(|| file.with_extension("csv"), Path::to_path_buf);
    if let Err(e) = std::fs::write(&csv_path, csv(&log)) {
        tell!("error: cannot write `{}`: {e}", csv_path.display());
        return ExitCode::from(2);
    }
    say!("  log                 {}", csv_path.display());
    if let Some(p) = plot_path {
        let p = p.unwrap_or_else(|| file.with_extension("svg"));
        if let Err(e) = plot::svg(&p, &scenario.name, &log) {
            tell!("error: cannot write `{}`: {e}", p.display());
            return ExitCode::from(2);
        }
        say!("  plot                {}", p.display());
    }
    // Recovering cycles moved the robot as the priority levels allow; a
    // refused, infeasible or failed cycle held it still.
    if log
        .records
        .iter()
        .all(|r| r.status == "optimal" || r.status == "recovering")
    {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
