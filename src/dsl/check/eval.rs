//! Values: evaluating what was written, units to SI and names to what they
//! stand for; [`super::coerce`] then checks the result against a parameter.

use super::scope::{Scope, Symbol};
use crate::dsl::ast::{Op, Span, Value, ValueKind};
use crate::dsl::codes::Code;
use crate::dsl::diagnostic::{Diagnostic, FileId};
use crate::dsl::formula::{Formula, Part};
use crate::dsl::units::{Dimension, Unit};
use crate::dsl::value::{JointSelection, Val};

/// A value and the runtime parameters it comes from: the whole value, or
/// numbers inside it computed from them (see [`Arg::parts`]).
///
/// [`Arg::parts`]: crate::dsl::kinds::Arg::parts
#[derive(Debug, Clone)]
pub(super) struct Evaluated {
    pub val: Val,
    pub param: Option<usize>,
    pub parts: Vec<Part>,
}

impl Evaluated {
    /// A value no runtime parameter feeds.
    pub fn plain(val: Val) -> Self {
        Self {
            val,
            param: None,
            parts: Vec::new(),
        }
    }
}

pub(super) fn error(
    code: Code,
    file: FileId,
    span: Span,
    message: String,
    label: &str,
    help: &str,
) -> Diagnostic {
    Diagnostic::new(code, file, span, message)
        .label(label)
        .help(help)
}

impl Scope {
    /// What `v` means, without an expected type. `None` after an error (already
    /// reported) or a use of a constant whose own value had one.
    pub fn eval(&self, v: &Value, file: FileId, out: &mut Vec<Diagnostic>) -> Option<Evaluated> {
        let plain = |val| Some(Evaluated::plain(val));
        match &v.kind {
            ValueKind::Number { value, unit } => {
                plain(self.number(*value, unit.as_ref(), None, file, out)?)
            }
            ValueKind::Vector { items, unit } => {
                self.vector(items, unit.as_ref(), v.span, file, out)
            }
            ValueKind::List(items) => plain(self.joint_list(items, v.span, file, out)?),
            ValueKind::Str(_) => {
                out.push(error(
                    Code::Type,
                    file,
                    v.span,
                    "a string is not a value here".into(),
                    "string",
                    "strings only name files, after `robot` and `include`",
                ));
                None
            }
            ValueKind::Arrow => {
                out.push(error(
                    Code::Type,
                    file,
                    v.span,
                    "`->` is not a value".into(),
                    "arrow",
                    "`->` only follows the moving frame in `follow FRAME -> GOAL`",
                ));
                None
            }
            ValueKind::Binary { .. } | ValueKind::Neg(_) => self.expression(v, file, out),
            ValueKind::Ref(name) => match self.lookup(name) {
                Some(Symbol::Const(Some(val))) => plain(val.clone()),
                Some(Symbol::Const(None)) => None,
                Some(Symbol::Param(i)) => Some(Evaluated {
                    val: self.params[*i].value.clone(),
                    param: Some(*i),
                    parts: Vec::new(),
                }),
                Some(Symbol::Frame) => plain(Val::Frame(name.clone(), None)),
                Some(Symbol::Sensor(kind)) => plain(Val::Sensor(name.clone(), *kind, None)),
                Some(Symbol::Group(i)) => {
                    plain(Val::Group(name.clone(), self.groups[*i].group.size, None))
                }
                None => plain(match name.as_str() {
                    "true" => Val::Flag(true),
                    "false" => Val::Flag(false),
                    "all" => Val::Joints(JointSelection::All, None, Vec::new()),
                    _ => Val::Word(name.clone()),
                }),
            },
        }
    }

    pub(super) fn number(
        &self,
        value: f64,
        unit: Option<&(String, Span)>,
        outer: Option<&(String, Span)>,
        file: FileId,
        out: &mut Vec<Diagnostic>,
    ) -> Option<Val> {
        let Some((text, span)) = unit.or(outer) else {
            return Some(Val::number(value));
        };
        match text.parse::<Unit>() {
            Ok(u) => Some(Val::Number {
                value: value * u.scale,
                dim: u.dimension,
            }),
            Err(e) => {
                out.push(error(
                    Code::Unit,
                    file,
                    *span,
                    e.to_string(),
                    "unit",
                    "see docs/language.md for the units",
                ));
                None
            }
        }
    }

    /// A vector `(a, b, c)` or a list of rows `((a, b), (c, d))`. A component
    /// may be a number-valued runtime parameter (`(0, 0, height)`); its place,
    /// counted row after row, is recorded in [`Evaluated::parts`].
    fn vector(
        &self,
        items: &[Value],
        unit: Option<&(String, Span)>,
        span: Span,
        file: FileId,
        out: &mut Vec<Diagnostic>,
    ) -> Option<Evaluated> {
        let mut numbers = Vec::new();
        let mut rows: Vec<Vec<f64>> = Vec::new();
        let mut parts = Vec::new();
        let mut dims: Vec<(Dimension, Span)> = Vec::new();
        let mut failed = false;
        // Components written as plain numbers beside ones with a unit.
        let mut plain = Vec::new();
        for item in items {
            let at = numbers.len() + rows.iter().map(Vec::len).sum::<usize>();
            let first_part = parts.len();
            let val = match &item.kind {
                ValueKind::Number { value, unit: own } => {
                    self.number(*value, own.as_ref(), unit, file, out)
                }
                ValueKind::Vector { items, unit: own } => self
                    .vector(items, own.as_ref().or(unit), item.span, file, out)
                    .map(|e| {
                        parts.extend(e.parts.into_iter().map(|p| Part {
                            at: at + p.at,
                            formula: p.formula,
                        }));
                        e.val
                    }),
                _ => match self.eval(item, file, out) {
                    Some(Evaluated {
                        val: val @ Val::Number { .. },
                        param,
                        parts: own,
                    }) if param.is_some() || !own.is_empty() => {
                        parts.extend(param.map(|p| Part {
                            at,
                            formula: Formula::Param(p),
                        }));
                        parts.extend(own.into_iter().map(|p| Part {
                            at,
                            formula: p.formula,
                        }));
                        Some(val)
                    }
                    Some(Evaluated {
                        param: Some(_),
                        val,
                        ..
                    }) => {
                        out.push(error(
                            Code::Type,
                            file,
                            item.span,
                            format!(
                                "a runtime parameter inside a vector must be a number, not {}",
                                val.describe()
                            ),
                            "runtime parameter",
                            "use the parameter as the whole value, or one number-valued parameter per component",
                        ));
                        None
                    }
                    Some(e) => Some(e.val),
                    None => None,
                },
            };
            if let ValueKind::Number { value, unit: None } = &item.kind
                && unit.is_none()
                && *value != 0.0
            {
                plain.push(item.span);
            }
            let literal = matches!(
                item.kind,
                ValueKind::Number { .. } | ValueKind::Vector { .. }
            );
            let val = match val {
                Some(Val::Number { value, dim }) if !literal && dim == Dimension::NONE => {
                    let fed = parts.len() > first_part;
                    Some(
                        self.plain_component(value, unit, &mut parts[first_part..], fed, || {
                            plain.push(item.span)
                        }),
                    )
                }
                v => v,
            };
            match val {
                Some(Val::Number { value, dim }) => {
                    numbers.push(value);
                    dims.push((dim, item.span));
                }
                Some(Val::Vector { values, dim }) => {
                    rows.push(values);
                    dims.push((dim, item.span));
                }
                Some(other) => {
                    out.push(error(
                        Code::Type,
                        file,
                        item.span,
                        format!(
                            "a vector component must be a number, not {}",
                            other.describe()
                        ),
                        "not a number",
                        "vectors hold numbers: `(0, 0, 2 cm)`; lists of points hold vectors",
                    ));
                    failed = true;
                }
                None => failed = true,
            }
        }
        if failed {
            return None;
        }
        if !numbers.is_empty() && !rows.is_empty() {
            out.push(error(
                Code::Type,
                file,
                span,
                "a vector mixes numbers and vectors".into(),
                "mixed vector",
                "write a vector of numbers, or a list of vectors of the same length",
            ));
            return None;
        }
        let mut dim = Dimension::NONE;
        for &(d, s) in &dims {
            if d == Dimension::NONE {
                continue;
            }
            if dim != Dimension::NONE && d != dim {
                out.push(error(
                    Code::Unit,
                    file,
                    s,
                    format!("this component is in {d}, an earlier one in {dim}"),
                    "different unit",
                    "give every component in units of the same kind",
                ));
                return None;
            }
            dim = d;
        }
        if dim != Dimension::NONE {
            for at in plain {
                out.push(
                    Diagnostic::new(
                        Code::PlainNumber,
                        file,
                        at,
                        format!("this component has no unit, and others are in {dim}: it is read in {dim}"),
                    )
                    .label("no unit")
                    .help(format!(
                        "give it a unit of {dim}, or write the unit once after `)`: `(40, 0, 72) cm`"
                    )),
                );
            }
        }
        let val = if rows.is_empty() {
            Val::Vector {
                values: numbers,
                dim,
            }
        } else {
            Val::Matrix { rows, dim }
        };
        Some(Evaluated {
            val,
            param: None,
            parts,
        })
    }

    /// A component that is no literal (a constant, a parameter, an expression)
    /// and comes out a plain number: it takes the unit written after `)`, as a
    /// plain literal does, so `(k, 0, 15 - 2) cm` is in cm throughout, and the
    /// formulas of its runtime parameters are scaled alike. Without that unit
    /// it is read in SI, and `warn` records it for W0004 if others have a unit.
    fn plain_component(
        &self,
        value: f64,
        unit: Option<&(String, Span)>,
        parts: &mut [Part],
        fed: bool,
        warn: impl FnOnce(),
    ) -> Val {
        // A misspelt unit is reported where the vector's literals or its
        // expected type are read; it is not reported again here.
        let scale = unit.and_then(|u| u.0.parse::<Unit>().ok());
        let Some(u) = scale else {
            if unit.is_none() && (value != 0.0 || fed) {
                warn();
            }
            return Val::number(value);
        };
        for p in parts {
            let f = std::mem::replace(&mut p.formula, Formula::Number(0.0));
            p.formula = Formula::Apply(Op::Mul, Box::new(f), Box::new(Formula::Number(u.scale)));
        }
        Val::Number {
            value: value * u.scale,
            dim: u.dimension,
        }
    }

    fn joint_list(
        &self,
        items: &[Value],
        span: Span,
        file: FileId,
        out: &mut Vec<Diagnostic>,
    ) -> Option<Val> {
        if items.is_empty() {
            out.push(error(
                Code::Length,
                file,
                span,
                "an empty joint list".into(),
                "no joints",
                "name at least one joint, or write `all`",
            ));
            return None;
        }
        let names: Option<Vec<String>> = items
            .iter()
            .map(|i| match &i.kind {
                ValueKind::Ref(n) => Some(n.clone()),
                _ => None,
            })
            .collect();
        if let Some(names) = names {
            return Some(Val::Joints(JointSelection::Names(names), None, Vec::new()));
        }
        let mut indices = Vec::new();
        for i in items {
            match &i.kind {
                ValueKind::Number { value, unit: None }
                    if *value >= 0.0 && value.fract() == 0.0 && *value < 1e6 =>
                {
                    indices.push(*value as usize);
                }
                _ => {
                    out.push(error(
                        Code::Type,
                        file,
                        i.span,
                        "a joint list holds joint names or indices (from 0), not both".into(),
                        "not a joint",
                        "write `[shoulder, elbow]` or `[0, 1]`",
                    ));
                    return None;
                }
            }
        }
        Some(Val::Joints(
            JointSelection::Indices(indices),
            None,
            Vec::new(),
        ))
    }
}
