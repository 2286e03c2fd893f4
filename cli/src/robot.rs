//! `vfc robot URDF [--tip LINK] [--base LINK] [--q Q1,Q2,...] [--json]`: the
//! chain's joints with their limits, and the tip pose and Jacobian at `q`.

use serde_json::{Value, json};
use std::path::Path;
use std::process::ExitCode;
use vfc::model::Chain;
use vfc::state::Frame;

fn finite_or_null(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

/// The report as JSON: joints (chain order), tip pose and Jacobian.
pub fn report(chain: &mut Chain, q: &[f64]) -> Value {
    let mut frame = Frame::new(chain.dofs());
    chain.update(q, &[], &mut frame);
    let r = frame.pose.rotation.to_rotation_matrix();
    let joints: Vec<Value> = chain
        .joints
        .iter()
        .map(|j| {
            json!({"name": j.name, "type": j.kind.name(), "lower": finite_or_null(j.lower),
                   "upper": finite_or_null(j.upper), "velocity": finite_or_null(j.velocity)})
        })
        .collect();
    json!({
        "base": chain.base, "tip": chain.tip,
        "joints": joints,
        "pose": {
            "translation": frame.pose.translation.vector.as_slice(),
            "rotation": (0..3).map(|i| (0..3).map(|k| r[(i, k)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
        },
        "jacobian": (0..6).map(|i| frame.jacobian.row(i).iter().copied().collect::<Vec<_>>()).collect::<Vec<_>>(),
    })
}

fn parse_q(text: &str, n: usize) -> Result<Vec<f64>, String> {
    let q: Vec<f64> = text
        .split(',')
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .map_err(|e| format!("--q: `{}` is not a number ({e})", s.trim()))
        })
        .collect::<Result<_, _>>()?;
    if q.len() != n {
        return Err(format!(
            "--q: the chain has {n} joints, {} values given",
            q.len()
        ));
    }
    if let Some(v) = q.iter().find(|v| !v.is_finite()) {
        return Err(format!("--q: {v} is not finite"));
    }
    Ok(q)
}

/// Runs the command.
pub fn run(
    urdf: &Path,
    base: Option<&str>,
    tip: Option<&str>,
    q: Option<&str>,
    as_json: bool,
) -> ExitCode {
    let text = match std::fs::read_to_string(urdf) {
        Ok(t) => t,
        Err(e) => {
            tell!("error: cannot read {}: {e}", urdf.display());
            return ExitCode::from(2);
        }
    };
    let mut chain = match Chain::from_urdf_str(&text, base, tip) {
        Ok(c) => c,
        Err(e) => {
            tell!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let q = match q.map(|t| parse_q(t, chain.dofs())) {
        None => vec![0.0; chain.dofs()],
        Some(Ok(q)) => q,
        Some(Err(e)) => {
            tell!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let value = report(&mut chain, &q);
    if as_json {
        say!("{value}");
        return ExitCode::SUCCESS;
    }
    say!(
        "chain {} -> {} ({} joints)",
        chain.base,
        chain.tip,
        chain.dofs()
    );
    for j in &chain.joints {
        say!(
            "  {:<24} {:<10} [{:>9.4}, {:>9.4}]  vmax {:.3}",
            j.name,
            j.kind.name(),
            j.lower,
            j.upper,
            j.velocity
        );
    }
    let t = &value["pose"]["translation"];
    say!("tip position (m): {t}");
    say!("tip rotation: {}", value["pose"]["rotation"]);
    say!("jacobian (rows v; w):");
    if let Some(rows) = value["jacobian"].as_array() {
        for row in rows {
            let cells: Vec<String> = row
                .as_array()
                .map(|r| {
                    r.iter()
                        .map(|v| format!("{:>8.4}", v.as_f64().unwrap_or(f64::NAN)))
                        .collect()
                })
                .unwrap_or_default();
            say!("  {}", cells.join(" "));
        }
    }
    ExitCode::SUCCESS
}
