//! `vfc check FILES... [--robot ROBOT [--frame NAME]... [--sensor NAME:KIND]...]
//! [--format human|json] [--deny warnings]` and `vfc explain CODE`.

use std::path::Path;
use std::process::ExitCode;
use vfc::dsl::check::{CheckOptions, Checked, FsLoader, check_file};
use vfc::dsl::codes::Code;
use vfc::dsl::diagnostic::{Diagnostic, Severity, Sources};
use vfc::dsl::manifest::{robot_schema, sensor_kind};
use vfc::dsl::render;
use vfc::state::{Entry, Schema};

/// Output format of `vfc check`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// rustc-like text.
    Human,
    /// `{"diagnostics": [...]}`.
    Json,
}

/// The robot `--robot` names: a `vfc run` scenario (a TOML file with
/// `fixtures` or `q0`: exactly what it registers), a manifest or a URDF.
fn robot_of(path: &Path) -> Result<Schema, String> {
    let scenario = std::fs::read_to_string(path)
        .ok()
        .and_then(|t| toml::from_str::<toml::Table>(&t).ok())
        .is_some_and(|t| t.contains_key("fixtures") || t.contains_key("q0"));
    if scenario {
        let s = vfc::sim::Scenario::read(path).map_err(|e| e.to_string())?;
        return s.schema().map_err(|e| format!("`{}`: {e}", path.display()));
    }
    robot_schema(path).map_err(|e| crate::error_chain(&e))
}

/// `schema` with the frames (over all its joints) and `NAME:KIND` sensors
/// the application adds, as `vfc.Controller(robot, frames=..., sensors=...)`
/// does; a name the robot has already is kept as the robot has it.
fn with_additions(
    mut schema: Schema,
    frames: &[String],
    sensors: &[String],
) -> Result<Schema, String> {
    let dofs = schema
        .entries
        .iter()
        .find_map(|(_, e)| match e {
            Entry::Joints(names) => Some(names.len()),
            _ => None,
        })
        .unwrap_or(0);
    for name in frames {
        if schema.get(name).is_none() {
            schema.entries.push((name.clone(), Entry::Frame { dofs }));
        }
    }
    for spec in sensors {
        let kind = spec
            .split_once(':')
            .and_then(|(name, kind)| Some((name.trim(), sensor_kind(kind)?)))
            .filter(|(name, _)| !name.is_empty());
        let Some((name, kind)) = kind else {
            return Err(format!(
                "`--sensor {spec}`: write NAME:KIND, with KIND wrench, force, torque, scalar or vector[k] (`--sensor wrench:wrench`)"
            ));
        };
        if schema.get(name).is_none() {
            schema.entries.push((name.to_string(), Entry::Sensor(kind)));
        }
    }
    Ok(schema)
}

/// Checks every file against `robot` (its file, and the frames and sensors
/// added to it) or the files' own; exit 0 clean, 1 on errors (or warnings
/// under `deny`), 2 on a usage or I/O error.
pub fn run(
    files: &[std::path::PathBuf],
    robot: Option<(&Path, &[String], &[String])>,
    format: Format,
    deny_warnings: bool,
) -> ExitCode {
    let schema = match robot.map(|(path, ..)| robot_of(path)).transpose() {
        Ok(s) => s,
        Err(e) => {
            tell!("error: cannot load robot: {e}");
            return ExitCode::from(2);
        }
    };
    let schema = match (schema, robot) {
        (Some(s), Some((_, frames, sensors))) => match with_additions(s, frames, sensors) {
            Ok(s) => Some(s),
            Err(e) => {
                tell!("error: {e}");
                return ExitCode::from(2);
            }
        },
        (s, _) => s,
    };
    let options = CheckOptions {
        robot: schema,
        loader: &FsLoader,
    };
    let mut io_error = false;
    let mut failed = false;
    let mut all_json = Vec::new();
    let color = crate::out::stderr_is_terminal() && std::env::var_os("NO_COLOR").is_none();
    for file in files {
        if !file.is_file() {
            tell!("error: cannot read `{}`: no such file", file.display());
            io_error = true;
            continue;
        }
        let Checked {
            program,
            diagnostics,
        } = check_file(file, &options);
        failed |= fails(&diagnostics, deny_warnings);
        match format {
            Format::Human => {
                tell_raw!(
                    "{}",
                    render::human(&diagnostics, &program.sources, color, 100)
                );
            }
            Format::Json => {
                if let Some(items) =
                    render::json(&diagnostics, &program.sources)["diagnostics"].as_array()
                {
                    all_json.extend(items.iter().cloned());
                }
            }
        }
        if format == Format::Human {
            summary(file, &diagnostics);
        }
    }
    if format == Format::Json {
        say!("{}", serde_json::json!({ "diagnostics": all_json }));
    }
    if io_error {
        ExitCode::from(2)
    } else if failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

fn fails(diagnostics: &[Diagnostic], deny_warnings: bool) -> bool {
    diagnostics
        .iter()
        .any(|d| d.severity == Severity::Error || deny_warnings)
}

fn summary(file: &Path, diagnostics: &[Diagnostic]) {
    let errors = diagnostics
        .iter()
        .filter(|d| d.severity == Severity::Error)
        .count();
    let warnings = diagnostics.len() - errors;
    let plural = |n: usize, w: &str| format!("{n} {w}{}", if n == 1 { "" } else { "s" });
    if diagnostics.is_empty() {
        tell!("{}: ok", file.display());
    } else {
        tell!(
            "{}: {}, {}",
            file.display(),
            plural(errors, "error"),
            plural(warnings, "warning")
        );
    }
}

/// `vfc explain CODE`: the code's long explanation; exit 2 for an unknown code.
pub fn explain(code: Option<&str>) -> ExitCode {
    let Some(code) = code else {
        for c in Code::ALL {
            say!("{}  {}", c.as_str(), c.summary());
        }
        return ExitCode::SUCCESS;
    };
    match code.parse::<Code>() {
        Ok(c) => {
            say!("{}", c.explain().trim_end());
            ExitCode::SUCCESS
        }
        Err(_) => {
            tell!("error: `{code}` is not a diagnostic code; `vfc explain` lists them");
            ExitCode::from(2)
        }
    }
}

/// `vfc fmt FILES [--check]`.
pub fn fmt(files: &[std::path::PathBuf], check_only: bool) -> ExitCode {
    let mut code = 0u8;
    for file in files {
        let text = match std::fs::read_to_string(file) {
            Ok(t) => t,
            Err(e) => {
                tell!("error: cannot read `{}`: {e}", file.display());
                code = 2;
                continue;
            }
        };
        match vfc::dsl::format::format(&text) {
            Ok(formatted) if formatted == text => {}
            Ok(formatted) if check_only => {
                // What would change, as a unified diff on stdout.
                let path = file.display().to_string();
                say!(
                    "{}",
                    crate::diff::unified(&path, &text, &formatted).trim_end()
                );
                tell!("{path}: not formatted (the diff above is what `vfc fmt` would change)");
                code = code.max(1);
            }
            Ok(formatted) => {
                if let Err(e) = std::fs::write(file, formatted) {
                    tell!("error: cannot write `{}`: {e}", file.display());
                    code = 2;
                } else {
                    tell!("{}: formatted", file.display());
                }
            }
            Err(d) => {
                let mut sources = Sources::default();
                sources.add(file, text);
                tell_raw!("{}", render::human(&[*d], &sources, false, 100));
                code = code.max(1);
            }
        }
    }
    ExitCode::from(code)
}
