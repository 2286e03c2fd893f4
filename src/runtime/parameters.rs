//! Runtime parameters: values declared `param NAME = default;` in a `.vf` file,
//! set by name while the controller runs.
//!
//! Setting one checks the new value against the declared type and dimension and
//! against every check of the fixtures that use it, rebuilds those fixtures on
//! the caller's thread, and sends them as one [`Command::Batch`]: the cycle only
//! swaps them in, without lookups or allocation of its own. The table is behind
//! a mutex that only setters take; the cycle never touches it.

use super::command::{Command, CommandSender, SendError};
use super::controller::FixtureId;
use crate::dsl::check::eval_value;
use crate::dsl::diagnostic::FileId;
use crate::dsl::program::{CompiledFixture, ParamSpec};
use crate::dsl::units::Dimension;
use crate::dsl::value::Val;
use std::sync::{Arc, Mutex, PoisonError};

/// Why a parameter could not be set. Nothing changed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ParameterError {
    /// No loaded file declares it.
    #[error("no runtime parameter `{name}`; the loaded files declare {known}")]
    Unknown {
        /// The name asked for.
        name: String,
        /// The declared ones.
        known: String,
    },
    /// The text is not one value of the language.
    #[error("`{text}` is not a value: {message}")]
    Syntax {
        /// The text given.
        text: String,
        /// What is wrong.
        message: String,
    },
    /// Another type, length or dimension than the declaration's.
    #[error("parameter `{name}` is {expected}, and {found} was given")]
    Type {
        /// The parameter.
        name: String,
        /// Its declared type.
        expected: String,
        /// What was given.
        found: String,
    },
    /// A fixture using it rejects the value (a negative radius, a gain above 1).
    #[error("[{code}] fixture `{fixture}`: {message}")]
    Rejected {
        /// The fixture.
        fixture: String,
        /// The diagnostic code.
        code: String,
        /// What is wrong.
        message: String,
    },
    /// The command queue is full; try again after the next cycle.
    #[error("the controller's command queue is full; set it again after the next cycle")]
    QueueFull,
    /// The controller these parameters belong to is gone.
    #[error("the controller these parameters belong to no longer exists")]
    Disconnected,
}

#[derive(Debug, Default)]
struct Table {
    params: Vec<ParamSpec>,
    /// The fixtures built from loaded files, with the arguments they were built from.
    fixtures: Vec<(FixtureId, CompiledFixture)>,
}

/// A handle on a controller's runtime parameters; cheap to clone and `Send`.
#[derive(Debug, Clone)]
pub struct Parameters {
    table: Arc<Mutex<Table>>,
    sender: CommandSender,
}

impl Parameters {
    pub(super) fn new(sender: CommandSender) -> Self {
        Self {
            table: Arc::default(),
            sender,
        }
    }

    /// Records a loaded file's parameters (replacing same-named ones) and the
    /// fixtures built from it.
    pub(super) fn register(
        &self,
        params: Vec<ParamSpec>,
        fixtures: Vec<(FixtureId, CompiledFixture)>,
    ) {
        let mut t = self.table.lock().unwrap_or_else(PoisonError::into_inner);
        let mut remap = Vec::new();
        for p in params {
            match t.params.iter().position(|q| q.name == p.name) {
                Some(i) => {
                    t.params[i] = p;
                    remap.push(i);
                }
                None => {
                    remap.push(t.params.len());
                    t.params.push(p);
                }
            }
        }
        for (id, mut f) in fixtures {
            for a in f
                .args
                .items
                .iter_mut()
                .map(|(_, a)| a)
                .chain(std::iter::once(&mut f.active))
            {
                a.param = a.param.and_then(|p| remap.get(p).copied());
                // Indices past the file's own parameters cannot occur; they
                // map to themselves rather than panic.
                for part in &mut a.parts {
                    part.formula.remap(&|p| remap.get(p).copied().unwrap_or(p));
                }
            }
            t.fixtures.retain(|(i, _)| *i != id);
            t.fixtures.push((id, f));
        }
    }

    /// The current value of parameter `name`.
    pub fn get(&self, name: &str) -> Option<Val> {
        let t = self.table.lock().unwrap_or_else(PoisonError::into_inner);
        t.params
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.value.clone())
    }

    /// Names of the declared parameters.
    pub fn names(&self) -> Vec<String> {
        let t = self.table.lock().unwrap_or_else(PoisonError::into_inner);
        t.params.iter().map(|p| p.name.clone()).collect()
    }

    /// Sets parameter `name` to `text`, a value in the language's syntax
    /// (`5 cm`, `(0.4, 0, 0.3) m`, `0.5`, `false`), from the next cycle on.
    pub fn set(&self, name: &str, text: &str) -> Result<(), ParameterError> {
        let value = eval_value(text).map_err(|d| ParameterError::Syntax {
            text: text.to_string(),
            message: d.message,
        })?;
        self.set_value(name, value)
    }

    /// Sets parameter `name` to `value` (in SI), from the next cycle on.
    pub fn set_value(&self, name: &str, value: Val) -> Result<(), ParameterError> {
        let mut t = self.table.lock().unwrap_or_else(PoisonError::into_inner);
        let Some(index) = t.params.iter().position(|p| p.name == name) else {
            let known: Vec<_> = t.params.iter().map(|p| format!("`{}`", p.name)).collect();
            return Err(ParameterError::Unknown {
                name: name.to_string(),
                known: if known.is_empty() {
                    "none".into()
                } else {
                    known.join(", ")
                },
            });
        };
        let declared = &t.params[index].value;
        let value = same_type(declared, value).map_err(|found| ParameterError::Type {
            name: name.to_string(),
            expected: declared.describe(),
            found,
        })?;
        let mut commands = Vec::new();
        let mut rebuilt = Vec::new();
        for (k, (id, f)) in t.fixtures.iter().enumerate() {
            if !f.params().any(|p| p == index) {
                continue;
            }
            let mut f = f.clone();
            for (param, arg) in f.args.items.iter_mut() {
                // The whole value, or the argument with the parameter's
                // components replaced (`through (0, 0, height)`).
                let new = if arg.param == Some(index) {
                    value.clone()
                } else if let Some(v) = arg.recomputed(index, &|p| {
                    if p == index {
                        value.as_number()
                    } else {
                        t.params.get(p).and_then(|p| p.value.as_number())
                    }
                }) {
                    v
                } else {
                    continue;
                };
                arg.val = match f.kind.param(param) {
                    Some(spec) => {
                        crate::dsl::check::recheck(&new, spec, param, arg.span, FileId(0)).map_err(
                            |d| ParameterError::Rejected {
                                fixture: f.name.clone(),
                                code: d.code.as_str().into(),
                                message: d.message,
                            },
                        )?
                    }
                    None => new,
                };
            }
            if f.active.param == Some(index) {
                f.active.val = value.clone();
                commands.push(if f.is_active() {
                    Command::Activate(*id)
                } else {
                    Command::Deactivate(*id)
                });
            }
            if let Some(p) = (f.kind.validate)(&f.args).into_iter().next() {
                return Err(ParameterError::Rejected {
                    fixture: f.name.clone(),
                    code: p.code.as_str().into(),
                    message: p.message,
                });
            }
            let fixture = f.build().map_err(|e| ParameterError::Rejected {
                fixture: f.name.clone(),
                code: "E0000".into(),
                message: e.to_string(),
            })?;
            commands.push(Command::Update(*id, fixture));
            rebuilt.push((k, f));
        }
        if !commands.is_empty() {
            self.sender
                .send(Command::Batch(commands))
                .map_err(|e| match e {
                    SendError::Full(_) => ParameterError::QueueFull,
                    _ => ParameterError::Disconnected,
                })?;
        }
        for (k, f) in rebuilt {
            t.fixtures[k].1 = f;
        }
        t.params[index].value = value;
        Ok(())
    }
}

/// `value` if it has the type of `declared` (plain numbers count as SI), else
/// how it is described.
fn same_type(declared: &Val, value: Val) -> Result<Val, String> {
    let dims = |a: Dimension, b: Dimension| a == b || b == Dimension::NONE;
    let ok = match (declared, &value) {
        (Val::Number { dim: a, .. }, Val::Number { dim: b, .. }) => dims(*a, *b),
        (Val::Vector { values: a, dim: da }, Val::Vector { values: b, dim: db }) => {
            a.len() == b.len() && dims(*da, *db)
        }
        (Val::Flag(_), Val::Flag(_)) | (Val::Word(_), Val::Word(_)) => true,
        _ => false,
    };
    if !ok {
        return Err(value.describe());
    }
    Ok(match (declared, value) {
        (Val::Number { dim, .. }, Val::Number { value, .. }) => Val::Number { value, dim: *dim },
        (Val::Vector { dim, .. }, Val::Vector { values, .. }) => Val::Vector { values, dim: *dim },
        (_, v) => v,
    })
}
