//! Arithmetic in values: `table_z + 1 cm`, `2 * gap`, `-(a - b) / 2`. Each
//! operand is a number of a dimension; `+` and `-` need one dimension on both
//! sides, `*` and `/` combine them. Runtime parameters inside an expression are
//! kept as a [`Formula`] so that setting one recomputes the value.

use super::eval::{Evaluated, error};
use super::scope::{Scope, suggest};
use crate::dsl::ast::{Op, Value, ValueKind};
use crate::dsl::codes::Code;
use crate::dsl::diagnostic::{Diagnostic, FileId};
use crate::dsl::formula::{Formula, Part};
use crate::dsl::units::Dimension;
use crate::dsl::value::Val;

/// A number met in arithmetic.
#[derive(Debug, Clone)]
pub(super) struct Scalar {
    /// In SI.
    value: f64,
    dim: Dimension,
    /// How runtime parameters compute it, if any feed it.
    formula: Option<Formula>,
    /// A literal without a unit and not zero (`1` in `a + 1`).
    plain_literal: bool,
}

impl Scope {
    /// A whole expression (`Binary` or `Neg`) as a value.
    pub(super) fn expression(
        &self,
        v: &Value,
        file: FileId,
        out: &mut Vec<Diagnostic>,
    ) -> Option<Evaluated> {
        let n = self.scalar(v, file, out)?;
        Some(Evaluated {
            val: Val::Number {
                value: n.value,
                dim: n.dim,
            },
            param: None,
            parts: n
                .formula
                .map(|formula| Part { at: 0, formula })
                .into_iter()
                .collect(),
        })
    }

    /// An operand of arithmetic, or a whole expression: a number in SI, its
    /// dimension and, when runtime parameters feed it, how it is computed.
    fn scalar(&self, v: &Value, file: FileId, out: &mut Vec<Diagnostic>) -> Option<Scalar> {
        match &v.kind {
            ValueKind::Binary { op, lhs, rhs } => {
                // Both sides are read so that both sides' mistakes are reported.
                let (a, b) = (self.scalar(lhs, file, out), self.scalar(rhs, file, out));
                let (a, b) = (a?, b?);
                let dim = match op {
                    Op::Add | Op::Sub => {
                        self.sum_dimension(*op, (&a, lhs), (&b, rhs), file, out)?
                    }
                    Op::Mul => a.dim.times(b.dim),
                    Op::Div => a.dim.per(b.dim),
                };
                if *op == Op::Div && b.value == 0.0 && b.formula.is_none() {
                    out.push(error(
                        Code::Range,
                        file,
                        rhs.span,
                        "division by zero".into(),
                        "zero",
                        "divide by a number that is not zero",
                    ));
                    return None;
                }
                let formula = (a.formula.is_some() || b.formula.is_some()).then(|| {
                    let f = |s: Scalar| Box::new(s.formula.unwrap_or(Formula::Number(s.value)));
                    Formula::Apply(*op, f(a.clone()), f(b.clone()))
                });
                Some(Scalar {
                    value: op.apply(a.value, b.value),
                    dim,
                    formula,
                    plain_literal: false,
                })
            }
            ValueKind::Neg(inner) => {
                let s = self.scalar(inner, file, out)?;
                Some(Scalar {
                    value: -s.value,
                    formula: s.formula.map(|f| Formula::Neg(Box::new(f))),
                    ..s
                })
            }
            // `(a) * 2`: a parenthesised operand.
            ValueKind::Vector { items, unit: None } if items.len() == 1 => {
                self.scalar(&items[0], file, out)
            }
            ValueKind::Number { value, unit } => {
                match self.number(*value, unit.as_ref(), None, file, out)? {
                    Val::Number { value: x, dim } => Some(Scalar {
                        value: x,
                        dim,
                        formula: None,
                        plain_literal: unit.is_none() && *value != 0.0,
                    }),
                    _ => None,
                }
            }
            _ => {
                let e = self.eval(v, file, out)?;
                match e.val {
                    Val::Number { value, dim } => Some(Scalar {
                        value,
                        dim,
                        formula: e
                            .param
                            .map(Formula::Param)
                            .or_else(|| e.parts.into_iter().next().map(|p| p.formula)),
                        plain_literal: false,
                    }),
                    Val::Word(w) => {
                        let mut known: Vec<&str> = self.names.keys().map(String::as_str).collect();
                        known.sort_unstable();
                        let help = match suggest(&w, known) {
                            Some(s) => format!(
                                "did you mean `{s}`? declare it with `const {w} = ...;` if it is new"
                            ),
                            None => {
                                format!("declare it with `const {w} = ...;` or `param {w} = ...;`")
                            }
                        };
                        out.push(error(
                            Code::UnknownName,
                            file,
                            v.span,
                            format!("`{w}` is no constant or parameter"),
                            "unknown name",
                            &help,
                        ));
                        None
                    }
                    other => {
                        // Vectors have no arithmetic of their own, but their
                        // components may each be an expression.
                        let help = if matches!(other, Val::Vector { .. }) {
                            "`+ - * /` take numbers: write the vector with expressions as its components, as in `(55, 5, 15 - 2) cm`"
                        } else {
                            "use numbers, number constants and number parameters in `+ - * /`"
                        };
                        out.push(error(
                            Code::Type,
                            file,
                            v.span,
                            format!(
                                "arithmetic works on numbers, and this is {}",
                                other.describe()
                            ),
                            "not a number",
                            help,
                        ));
                        None
                    }
                }
            }
        }
    }

    /// The dimension of `a + b` or `a - b`: both sides' own. A plain number
    /// beside a quantity takes its dimension (read in SI, with W0004).
    fn sum_dimension(
        &self,
        op: Op,
        (a, lhs): (&Scalar, &Value),
        (b, rhs): (&Scalar, &Value),
        file: FileId,
        out: &mut Vec<Diagnostic>,
    ) -> Option<Dimension> {
        if a.dim == b.dim {
            return Some(a.dim);
        }
        let plain_side = if a.dim == Dimension::NONE {
            Some((a, lhs.span, b.dim))
        } else if b.dim == Dimension::NONE {
            Some((b, rhs.span, a.dim))
        } else {
            None
        };
        if let Some((plain, at, dim)) = plain_side {
            if plain.plain_literal {
                out.push(
                    Diagnostic::new(
                        Code::PlainNumber,
                        file,
                        at,
                        format!(
                            "this number has no unit, and `{}` joins it to a value in {dim}: it is read in {dim}",
                            op.symbol()
                        ),
                    )
                    .label("no unit")
                    .help(format!("write the number with a unit of {dim}")),
                );
            }
            return Some(dim);
        }
        out.push(
            Diagnostic::new(
                Code::Unit,
                file,
                rhs.span,
                format!(
                    "`{}` joins a value in {} to one in {}",
                    op.symbol(),
                    a.dim,
                    b.dim
                ),
            )
            .label(format!("in {}", b.dim))
            .also(file, lhs.span, format!("in {}", a.dim))
            .help("add and subtract quantities of one kind: lengths to lengths, angles to angles"),
        );
        None
    }
}
