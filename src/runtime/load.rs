//! Loading `.vf` files into a running controller: check against the live
//! registry, bind, then add or replace the fixtures and slack groups in one step
//! between two cycles. A file with errors changes nothing.

use super::controller::Controller;
use crate::dsl::check::{CheckOptions, Checked, FsLoader, check_file, check_source};
use crate::dsl::diagnostic::{Diagnostic, Severity, Sources};
use crate::dsl::program::CompiledFixture;
use crate::dsl::render;
use crate::state::Registry;
use std::fmt;
use std::path::Path;

/// A file that did not load: its diagnostics, with the sources to show them.
#[derive(Debug, Clone)]
pub struct LoadError {
    /// The files read.
    pub sources: Sources,
    /// Every diagnostic, in source order.
    pub diagnostics: Vec<Diagnostic>,
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&render::human(&self.diagnostics, &self.sources, false, 100))
    }
}

impl std::error::Error for LoadError {}

/// What a load did.
#[derive(Debug, Clone, Default)]
pub struct Loaded {
    /// Names of the fixtures added.
    pub added: Vec<String>,
    /// Names of the fixtures replaced (same name as one already there).
    pub replaced: Vec<String>,
    /// Warnings of the check.
    pub warnings: Vec<Diagnostic>,
    /// The files read, to render the warnings.
    pub sources: Sources,
    /// The fixtures as compiled and bound, in the file's order.
    pub fixtures: Vec<CompiledFixture>,
}

impl Controller {
    /// Loads the `.vf` file at `path`: see [`Controller::load_str`].
    pub fn load_file(
        &mut self,
        path: impl AsRef<Path>,
        registry: &Registry,
    ) -> Result<Loaded, LoadError> {
        let checked = check_file(path.as_ref(), &Self::options(registry));
        self.load_checked(checked, registry)
    }

    /// Checks `text` (as the file at `path`, for includes) against `registry`,
    /// binds it, and adds its slack groups and fixtures: a fixture with the name
    /// of one already loaded replaces it in place. On any error nothing changes.
    pub fn load_str(
        &mut self,
        path: impl AsRef<Path>,
        text: &str,
        registry: &Registry,
    ) -> Result<Loaded, LoadError> {
        let checked = check_source(path, text, &Self::options(registry));
        self.load_checked(checked, registry)
    }

    /// The live registry is the robot a loaded file is checked against.
    fn options(registry: &Registry) -> CheckOptions<'static> {
        CheckOptions {
            robot: Some(registry.schema()),
            loader: &FsLoader,
        }
    }

    fn load_checked(&mut self, checked: Checked, registry: &Registry) -> Result<Loaded, LoadError> {
        let Checked {
            program,
            diagnostics,
        } = checked;
        let fail = |diagnostics, sources: &Sources| {
            Err(LoadError {
                sources: sources.clone(),
                diagnostics,
            })
        };
        if diagnostics.iter().any(|d| d.severity == Severity::Error) {
            return fail(diagnostics, &program.sources);
        }
        // Handles the groups will have once added, so binding can resolve them.
        let mut names = self.group_names.clone();
        for g in &program.groups {
            if !names.contains(&g.name) {
                names.push(g.name.clone());
            }
        }
        let group = |n: &str| {
            names
                .iter()
                .position(|x| x == n)
                .map(crate::fixture::SlackGroupId)
        };
        let bound = match program.bind(registry, &group) {
            Ok(b) => b,
            Err(d) => return fail(d, &program.sources),
        };
        let mut built = Vec::new();
        for f in bound {
            match f.build() {
                Ok(fixture) => built.push((f, fixture)),
                Err(e) => {
                    let d = Diagnostic::new(
                        crate::dsl::codes::Code::Type,
                        f.file,
                        f.span,
                        e.to_string(),
                    );
                    return fail(vec![d], &program.sources);
                }
            }
        }
        for g in &program.groups {
            self.set_slack_group(&g.name, g.group.clone());
        }
        let mut loaded = Loaded {
            warnings: diagnostics,
            sources: program.sources.clone(),
            ..Loaded::default()
        };
        let mut registered = Vec::new();
        for (spec, fixture) in built {
            let active = spec.is_active();
            let id = match self.id(&spec.name) {
                Some(id) => {
                    if let Some(slot) = self.fixtures.iter_mut().find(|s| s.id == id) {
                        slot.fixture = fixture;
                        slot.active = active;
                    }
                    loaded.replaced.push(spec.name.clone());
                    id
                }
                None => {
                    loaded.added.push(spec.name.clone());
                    // Not in the set (looked up above), so the name is unique.
                    self.push(spec.name.as_str().into(), fixture, active)
                }
            };
            self.set_priority(id, spec.priority.map(|(level, _)| level));
            let (line, column) = program.sources.line_column(spec.file, spec.span.start);
            let path = program.sources.path(spec.file).display();
            self.set_source(id, &format!("{path}:{line}:{column}"));
            loaded.fixtures.push(spec.clone());
            registered.push((id, spec));
        }
        self.parameters.register(program.params, registered);
        Ok(loaded)
    }
}
