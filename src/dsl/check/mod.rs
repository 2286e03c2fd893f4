//! The checker: reads a file and its includes, checks names, types, dimensions
//! and constants, and compiles every fixture into a [`Program`]. All findings of
//! a run are reported, in source order; one mistake gives one diagnostic.

mod arith;
mod coerce;
mod empty;
mod eval;
mod fixture;
mod scope;

use super::ast::{File, Item, Span};
use super::codes::Code;
use super::diagnostic::{self, Diagnostic, FileId, Severity, Sources};
use super::kinds::Param;
use super::manifest::{RobotError, robot_schema};
use super::parse;
use super::program::Program;
use super::value::Val;
use crate::state::Schema;
use std::path::{Path, PathBuf};

/// How the checker reads the files a `.vf` file names.
pub trait Loader {
    /// The text of an included file.
    fn read(&self, path: &Path) -> std::io::Result<String>;
    /// The schema of a robot file (a manifest or a URDF); the error says why not.
    fn robot(&self, path: &Path) -> Result<Schema, RobotError>;
}

/// Reads files from disk, and robots as TOML manifests or URDFs
/// ([`robot_schema`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct FsLoader;

impl Loader for FsLoader {
    /// The file's text; a file that is not UTF-8 is an `InvalidData` error
    /// naming the first bad byte, its offset and its line.
    fn read(&self, path: &Path) -> std::io::Result<String> {
        String::from_utf8(std::fs::read(path)?).map_err(|e| {
            let at = e.utf8_error().valid_up_to();
            let bytes = e.as_bytes();
            let line = bytes[..at].iter().filter(|&&b| b == b'\n').count() + 1;
            std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!(
                    "byte 0x{:02X} at offset {at}, line {line}",
                    bytes.get(at).copied().unwrap_or(0)
                ),
            )
        })
    }

    fn robot(&self, path: &Path) -> Result<Schema, RobotError> {
        robot_schema(path)
    }
}

/// What a check ran with.
pub struct CheckOptions<'a> {
    /// The robot to check against, overriding the file's `robot` item.
    pub robot: Option<Schema>,
    /// How to read includes and robots.
    pub loader: &'a dyn Loader,
}

impl Default for CheckOptions<'_> {
    fn default() -> Self {
        Self {
            robot: None,
            loader: &FsLoader,
        }
    }
}

/// The result of a check: the compiled program (complete only when there are no
/// errors) and every diagnostic, in source order.
#[derive(Debug, Clone, Default)]
pub struct Checked {
    /// The program.
    pub program: Program,
    /// Diagnostics in source order.
    pub diagnostics: Vec<Diagnostic>,
}

impl Checked {
    /// Whether any diagnostic is an error.
    pub fn has_errors(&self) -> bool {
        self.diagnostics
            .iter()
            .any(|d| d.severity == Severity::Error)
    }

    /// The program if there are no errors, else the diagnostics.
    pub fn into_result(self) -> Result<Program, (Sources, Vec<Diagnostic>)> {
        if self.has_errors() {
            Err((self.program.sources, self.diagnostics))
        } else {
            Ok(self.program)
        }
    }
}

/// Evaluates one value written in the language (`5 cm`, `(0, 0, 1)`, `false`),
/// without any declarations in scope.
pub fn eval_value(text: &str) -> Result<Val, Box<Diagnostic>> {
    let v = parse::parse_value(text)?;
    let mut out = Vec::new();
    match scope::Scope::new(None).eval(&v, FileId(0), &mut out) {
        Some(e) => Ok(e.val),
        None => Err(Box::new(first_or_syntax(out, text))),
    }
}

/// Checks `value` against `param`'s type and check, as the checker does for a
/// written value, and returns it in the form the builders read (a number
/// given for a vector becomes a 1-vector). Used when a runtime parameter is set.
pub fn recheck(
    value: &Val,
    param: &Param,
    name: &str,
    span: Span,
    file: FileId,
) -> Result<Val, Box<Diagnostic>> {
    let mut out = Vec::new();
    let e = eval::Evaluated::plain(value.clone());
    match scope::Scope::new(None).coerce(e, param.ty, param.check, name, span, file, &mut out) {
        Some(arg) => Ok(arg.val),
        None => Err(Box::new(first_or_syntax(out, name))),
    }
}

fn first_or_syntax(out: Vec<Diagnostic>, text: &str) -> Diagnostic {
    out.into_iter().next().unwrap_or_else(|| {
        Diagnostic::new(
            Code::Syntax,
            FileId(0),
            Span::default(),
            format!("`{text}` is not a value here"),
        )
    })
}

/// Checks the file at `path`.
pub fn check_file(path: &Path, options: &CheckOptions<'_>) -> Checked {
    let mut sources = Sources::default();
    match options.loader.read(path) {
        Ok(text) => check_in(sources, path, text, options),
        Err(e) => {
            let file = sources.add(path, "");
            let d = unreadable(path, &e, file, Span::default()).help(
                if e.kind() == std::io::ErrorKind::InvalidData {
                    "save the file as UTF-8 text"
                } else {
                    "check the path"
                },
            );
            Checked {
                program: Program {
                    sources,
                    ..Program::default()
                },
                diagnostics: vec![d],
            }
        }
    }
}

/// Checks `text` as if it were the file at `path` (includes and the robot are
/// read relative to its folder).
pub fn check_source(path: impl AsRef<Path>, text: &str, options: &CheckOptions<'_>) -> Checked {
    check_in(Sources::default(), path.as_ref(), text.to_string(), options)
}

fn check_in(
    mut sources: Sources,
    path: &Path,
    text: String,
    options: &CheckOptions<'_>,
) -> Checked {
    let main = sources.add(path, text);
    let mut diagnostics = Vec::new();
    let mut items = Vec::new();
    let mut stack = vec![canonical(path)];
    splice(
        main,
        &mut sources,
        &mut stack,
        options.loader,
        &mut items,
        &mut diagnostics,
    );
    let robot = robot(&items, &sources, options, &mut diagnostics);
    let mut scope = scope::Scope::new(robot);
    scope.declare(&items, &sources, &mut diagnostics);
    let mut program = Program::default();
    scope.compile(&items, &mut program, &mut diagnostics);
    if !diagnostics.iter().any(|d| d.severity == Severity::Error) {
        scope.empty_regions(&program, &mut diagnostics);
    }
    // Every error at once: a missing body is told beside the others.
    urdf_bodies_exist(&scope, &program, &mut diagnostics);
    scope.warn_unused(&mut diagnostics);
    program.sources = sources;
    merge_couplings(&mut diagnostics);
    diagnostic::sort(&mut diagnostics);
    dedup(&mut diagnostics);
    Checked {
        program,
        diagnostics,
    }
}

/// With a robot, `body urdf` names a frame that carries collision bodies.
fn urdf_bodies_exist(scope: &scope::Scope, program: &Program, out: &mut Vec<Diagnostic>) {
    let Some(robot) = &scope.robot else {
        return;
    };
    for f in &program.fixtures {
        if let Some(bodies) = f
            .args
            .get("bodies")
            .filter(|_| f.kind.name == "self_collision")
            && robot.self_pairs.is_empty()
        {
            out.push(super::program::no_self_pairs(f.file, bodies.span));
        }
        let (Some(body), Some(Val::Frame(frame, _))) =
            (f.args.get("body"), f.args.get("frame").map(|a| &a.val))
        else {
            continue;
        };
        if !robot.bodies.iter().any(|(n, c)| n == frame && *c > 0) {
            out.push(super::program::no_bodies(frame, f.file, body.span));
        }
    }
}

/// One E0406 per slack group: the couplings of the fixtures that use a group
/// of the wrong size become labels of one diagnostic at its declaration.
fn merge_couplings(diagnostics: &mut Vec<Diagnostic>) {
    let mut merged: Vec<Diagnostic> = Vec::with_capacity(diagnostics.len());
    for d in diagnostics.drain(..) {
        let first = merged.iter_mut().find(|m| {
            m.code == Code::GroupSize && d.code == Code::GroupSize && m.primary == d.primary
        });
        match first {
            Some(m) => {
                m.secondary.extend(d.secondary);
                if m.help != d.help {
                    m.help = Some(
                        "size the group 1: one slack shared by every row of every fixture".into(),
                    );
                }
            }
            None => merged.push(d),
        }
    }
    *diagnostics = merged;
}

fn dedup(diagnostics: &mut Vec<Diagnostic>) {
    diagnostics
        .dedup_by(|a, b| a.code == b.code && a.primary == b.primary && a.message == b.message);
}

fn canonical(path: &Path) -> PathBuf {
    path.canonicalize().unwrap_or_else(|_| path.to_path_buf())
}

/// Parses file `id` and appends its items, with includes replaced by the items
/// of the included files.
fn splice(
    id: FileId,
    sources: &mut Sources,
    stack: &mut Vec<PathBuf>,
    loader: &dyn Loader,
    out: &mut Vec<(FileId, Item)>,
    diagnostics: &mut Vec<Diagnostic>,
) {
    let Some(source) = sources.get(id) else {
        return;
    };
    let parsed: File = match parse::parse(&source.text, id) {
        Ok(f) => f,
        Err(d) => {
            diagnostics.push(*d);
            return;
        }
    };
    let dir = source
        .path
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    for item in parsed.items {
        let Item::Include { path, span } = &item else {
            out.push((id, item));
            continue;
        };
        let target = dir.join(path);
        let key = canonical(&target);
        if stack.contains(&key) {
            diagnostics.push(
                Diagnostic::new(
                    Code::IncludeCycle,
                    id,
                    *span,
                    format!("`{path}` is already being included"),
                )
                .label("includes a file that includes this one")
                .help("move what both files need into a third file that both include"),
            );
            continue;
        }
        match loader.read(&target) {
            Ok(text) => {
                let child = sources.add(&target, text);
                stack.push(key);
                splice(child, sources, stack, loader, out, diagnostics);
                stack.pop();
            }
            Err(e) => diagnostics.push(unreadable(&target, &e, id, *span).label("this file").help(
                if e.kind() == std::io::ErrorKind::InvalidData {
                    "save the included file as UTF-8 text"
                } else {
                    "include paths are relative to the including file"
                },
            )),
        }
    }
}

/// E0005 for a file that is not UTF-8 text, else E0002.
fn unreadable(path: &Path, e: &std::io::Error, file: FileId, span: Span) -> Diagnostic {
    if e.kind() == std::io::ErrorKind::InvalidData {
        Diagnostic::new(
            Code::Encoding,
            file,
            span,
            format!("`{}` is not UTF-8 text: {e}", path.display()),
        )
    } else {
        Diagnostic::new(
            Code::Io,
            file,
            span,
            format!("cannot read `{}`: {e}", path.display()),
        )
    }
}

/// The reason for `e`: its source (the robot error itself names only the file).
fn cause(e: &RobotError) -> String {
    std::error::Error::source(e).map_or_else(|| e.to_string(), |s| s.to_string())
}

/// The robot's schema: the option's, else the one the main file names.
fn robot(
    items: &[(FileId, Item)],
    sources: &Sources,
    options: &CheckOptions<'_>,
    diagnostics: &mut Vec<Diagnostic>,
) -> Option<Schema> {
    let named: Vec<_> = items
        .iter()
        .filter_map(|(f, i)| match i {
            Item::Robot { path, span } => Some((*f, path, *span)),
            _ => None,
        })
        .collect();
    let resolved = |(f, path, _): &(FileId, &String, Span)| {
        canonical(
            &sources
                .path(*f)
                .parent()
                .unwrap_or(Path::new(""))
                .join(path),
        )
    };
    let other = named
        .iter()
        .skip(1)
        .find(|n| resolved(n) != resolved(&named[0]));
    if let Some((f, _, span)) = other {
        diagnostics.push(
            Diagnostic::new(Code::Duplicate, *f, *span, "a second, different `robot`")
                .label("second robot")
                .also(named[0].0, named[0].2, "first named here")
                .help("a set of files checks against one robot; name the same robot, or remove one `robot` item"),
        );
    }
    if options.robot.is_some() {
        return options.robot.clone();
    }
    let (file, path, span) = named.first()?;
    let dir = sources.path(*file).parent().unwrap_or(Path::new(""));
    let target = dir.join(path);
    match options.loader.robot(&target) {
        Ok(schema) => Some(schema),
        Err(e) => {
            let code = if target.exists() {
                Code::Robot
            } else {
                Code::Io
            };
            diagnostics.push(
                Diagnostic::new(
                    code,
                    *file,
                    *span,
                    format!("cannot load robot `{}`: {}", target.display(), cause(&e)),
                )
                .label("this robot")
                .help("name a TOML manifest or a URDF, relative to this file"),
            );
            None
        }
    }
}
