//! `vfc solve FILE.json [--backend dense|clarabel]`: one problem in, one JSON
//! object out.

use serde_json::{Value, json};
use std::io::Read;
use std::path::Path;
use std::process::ExitCode;
use vfc::optimizer::problem::{self, ProblemError};
use vfc::optimizer::{BackendKind, ControlOptimizer, Row, Solution, Status};

/// The result object printed by `vfc solve`.
pub fn result_json(sol: &Solution) -> Value {
    let mut out = json!({
        "status": sol.status.name(),
        "x": sol.x.as_slice(),
        "s": sol.s.as_slice(),
        "objective": if sol.objective.is_finite() { json!(sol.objective) } else { Value::Null },
        "iterations": sol.iterations,
    });
    match &sol.status {
        Status::Infeasible(kind) => {
            out["infeasible"] = json!(kind.name());
            out["conflict"] = Value::Array(sol.conflict.iter().map(|&r| row_json(r)).collect());
        }
        Status::Malformed(m) => {
            out["error"] = json!(m.to_string());
            out["block"] = json!(m.block.symbol());
            out["row"] = json!(m.row);
        }
        _ => {}
    }
    out
}

fn row_json(row: Row) -> Value {
    let (block, index) = row.matrix_row();
    json!({"block": block.symbol(), "row": index})
}

fn malformed_json(e: &ProblemError) -> Value {
    let mut out = json!({"status": "malformed", "error": e.to_string()});
    if let Some(b) = &e.block {
        out["block"] = json!(b);
    }
    if let Some(r) = e.row {
        out["row"] = json!(r);
    }
    out
}

/// Solves the text of a problem file; returns the JSON to print and the exit code.
pub fn solve_text(text: &str, backend: BackendKind) -> (Value, u8) {
    let tableau = match problem::parse(text) {
        Ok(t) => t,
        Err(e) => return (malformed_json(&e), 1),
    };
    let mut opt = ControlOptimizer::new(tableau.n(), backend);
    if let Err(e) = opt.load(&tableau) {
        return (json!({"status": "malformed", "error": e.to_string()}), 1);
    }
    let sol = opt.solve();
    let code = u8::from(matches!(sol.status, Status::Malformed(_)));
    (result_json(sol), code)
}

/// Runs the command: reads `file` (or standard input for `-`), prints the result.
pub fn run(file: &Path, backend: BackendKind) -> ExitCode {
    let text = if file == Path::new("-") {
        let mut s = String::new();
        std::io::stdin().read_to_string(&mut s).map(|_| s)
    } else {
        std::fs::read_to_string(file)
    };
    let text = match text {
        Ok(t) => t,
        Err(e) => {
            tell!("error: cannot read {}: {e}", file.display());
            return ExitCode::from(2);
        }
    };
    let (value, code) = solve_text(&text, backend);
    say!("{value}");
    ExitCode::from(code)
}
