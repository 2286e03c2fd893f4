//! `vfc.check` and `vfc.Diagnostic`.

use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use vfc::dsl::check::{CheckOptions, check_file, check_source};
use vfc::dsl::diagnostic::Sources;
use vfc::dsl::manifest::robot_schema;
use vfc::dsl::render;

/// One finding of the checker: a stable code, where, what and what to do.
/// ``str()`` renders it as ``vfc check`` does.
#[pyclass(module = "vfc", frozen, get_all)]
#[derive(Debug, Clone)]
pub struct Diagnostic {
    /// The stable code, such as ``"E0101"`` (``vfc explain`` describes it).
    code: String,
    /// ``"error"`` or ``"warning"``.
    severity: String,
    /// One sentence saying what is wrong.
    message: String,
    /// The file of the primary location.
    file: String,
    /// 1-based line of the primary location.
    line: usize,
    /// 1-based column (in characters) of the primary location.
    column: usize,
    /// What to do, if the checker knows.
    help: Option<String>,
    /// Every labelled location as ``(file, line, column, text)``, the primary first.
    labels: Vec<(String, usize, usize, String)>,
    rendered: String,
}

#[pymethods]
impl Diagnostic {
    fn __str__(&self) -> &str {
        &self.rendered
    }

    fn __repr__(&self) -> String {
        format!(
            "Diagnostic({} {}:{}:{}: {})",
            self.code, self.file, self.line, self.column, self.message
        )
    }
}

/// The diagnostics in Python's form.
pub(crate) fn convert(
    diagnostics: &[vfc::dsl::diagnostic::Diagnostic],
    sources: &Sources,
) -> Vec<Diagnostic> {
    let json = render::json(diagnostics, sources);
    let items = json["diagnostics"].as_array().cloned().unwrap_or_default();
    diagnostics
        .iter()
        .zip(items)
        .map(|(d, v)| {
            let text = |k: &str| v[k].as_str().unwrap_or_default().to_string();
            let number = |v: &serde_json::Value, k: &str| v[k].as_u64().unwrap_or(0) as usize;
            Diagnostic {
                code: text("code"),
                severity: text("severity"),
                message: text("message"),
                file: text("file"),
                line: number(&v, "line"),
                column: number(&v, "column"),
                help: v["help"].as_str().map(str::to_string),
                labels: v["labels"]
                    .as_array()
                    .map(|ls| {
                        ls.iter()
                            .map(|l| {
                                (
                                    l["file"].as_str().unwrap_or_default().to_string(),
                                    number(l, "line"),
                                    number(l, "column"),
                                    l["text"].as_str().unwrap_or_default().to_string(),
                                )
                            })
                            .collect()
                    })
                    .unwrap_or_default(),
                rendered: render::human(std::slice::from_ref(d), sources, false, 100),
            }
        })
        .collect()
}

/// Checks a ``.vf`` file (a path) or text (anything with a newline or a ``;``
/// that is not an existing file) and returns its diagnostics, errors and
/// warnings, in source order; an empty list means clean.
///
/// ``robot`` is a URDF or a TOML manifest to check joints, frames and sensors
/// against (it overrides the file's ``robot`` item).
#[pyfunction]
#[pyo3(signature = (path_or_source, robot = None))]
pub fn check(path_or_source: &str, robot: Option<PathBuf>) -> PyResult<Vec<Diagnostic>> {
    let schema = match robot {
        Some(r) => Some(robot_schema(&r).map_err(|e| {
            let cause = std::error::Error::source(&e).map(|s| format!(": {s}"));
            pyo3::exceptions::PyValueError::new_err(format!("{e}{}", cause.unwrap_or_default()))
        })?),
        None => None,
    };
    let options = CheckOptions {
        robot: schema,
        ..CheckOptions::default()
    };
    let as_path = Path::new(path_or_source);
    let is_text =
        path_or_source.contains('\n') || (path_or_source.contains(';') && !as_path.is_file());
    let checked = if is_text {
        check_source("<string>", path_or_source, &options)
    } else {
        check_file(as_path, &options)
    };
    Ok(convert(&checked.diagnostics, &checked.program.sources))
}
