//! Arithmetic in values: `table_z + 1 cm`, `2 * gap`, `-(a - b) / 2`,
//! `hole - (0, 0, 2 cm)`. Each operand is a number of a dimension or a vector
//! of numbers of one dimension; `+` and `-` need one dimension on both sides,
//! `*` and `/` combine them. Vectors of one length add and subtract component
//! by component, and a vector times (or divided by) a number scales each
//! component; the dimensions are checked once per operation. Runtime
//! parameters inside an expression are kept as a [`Formula`] per component so
//! that setting one recomputes the value.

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

/// An operand of arithmetic: a number, or a vector of numbers of one
/// dimension (`hole + (0, 0, 2 cm)`, `2 * offset`).
#[derive(Debug, Clone)]
enum Operand {
    Scalar(Scalar),
    Vector(Vector),
}

/// A vector operand: its components, their shared dimension, and whether it
/// is a literal without any unit (`(0, 0, 2)`), read in SI beside a quantity.
#[derive(Debug, Clone)]
struct Vector {
    items: Vec<Scalar>,
    dim: Dimension,
    plain_literal: bool,
}

impl Vector {
    /// The vector of `f` applied to each component, in `dim`.
    fn map(&self, dim: Dimension, f: impl Fn(&Scalar) -> Scalar) -> Vector {
        Vector {
            items: self.items.iter().map(f).collect(),
            dim,
            plain_literal: false,
        }
    }

    /// A stand-in for the whole vector in the dimension checks, which are
    /// made once per operation, not once per component.
    fn head(&self) -> Scalar {
        Scalar {
            value: 0.0,
            dim: self.dim,
            formula: None,
            plain_literal: self.plain_literal,
        }
    }
}

impl Scope {
    /// A whole expression (`Binary` or `Neg`) as a value: a number, or a
    /// vector when its operands are vectors.
    pub(super) fn expression(
        &self,
        v: &Value,
        file: FileId,
        out: &mut Vec<Diagnostic>,
    ) -> Option<Evaluated> {
        let (val, parts) = match self.operand(v, file, out)? {
            Operand::Scalar(n) => (
                Val::Number {
                    value: n.value,
                    dim: n.dim,
                },
                n.formula
                    .map(|formula| Part { at: 0, formula })
                    .into_iter()
                    .collect(),
            ),
            Operand::Vector(vector) => {
                let values = vector.items.iter().map(|s| s.value).collect();
                let parts = vector
                    .items
                    .into_iter()
                    .enumerate()
                    .filter_map(|(at, s)| s.formula.map(|formula| Part { at, formula }))
                    .collect();
                (
                    Val::Vector {
                        values,
                        dim: vector.dim,
                    },
                    parts,
                )
            }
        };
        Some(Evaluated {
            val,
            param: None,
            parts,
        })
    }

    /// An operand of arithmetic, or a whole expression: numbers in SI, their
    /// dimension and, when runtime parameters feed them, how they are computed.
    fn operand(&self, v: &Value, file: FileId, out: &mut Vec<Diagnostic>) -> Option<Operand> {
        match &v.kind {
            ValueKind::Binary { op, lhs, rhs } => {
                // Both sides are read so that both sides' mistakes are reported.
                let (a, b) = (self.operand(lhs, file, out), self.operand(rhs, file, out));
                self.combine(*op, (a?, lhs), (b?, rhs), file, out)
            }
            ValueKind::Neg(inner) => Some(match self.operand(inner, file, out)? {
                Operand::Scalar(s) => Operand::Scalar(negate(s)),
                Operand::Vector(mut vector) => {
                    vector.items = vector.items.into_iter().map(negate).collect();
                    Operand::Vector(vector)
                }
            }),
            // `(a) * 2`: a parenthesised operand.
            ValueKind::Vector { items, unit: None } if items.len() == 1 => {
                self.operand(&items[0], file, out)
            }
            ValueKind::Number { value, unit } => {
                match self.number(*value, unit.as_ref(), None, file, out)? {
                    Val::Number { value: x, dim } => Some(Operand::Scalar(Scalar {
                        value: x,
                        dim,
                        formula: None,
                        plain_literal: unit.is_none() && *value != 0.0,
                    })),
                    _ => None,
                }
            }
            _ => {
                let e = self.eval(v, file, out)?;
                match e.val {
                    Val::Number { value, dim } => Some(Operand::Scalar(Scalar {
                        value,
                        dim,
                        formula: e
                            .param
                            .map(Formula::Param)
                            .or_else(|| e.parts.into_iter().next().map(|p| p.formula)),
                        plain_literal: false,
                    })),
                    Val::Vector { values, dim } if e.param.is_none() => {
                        let mut items: Vec<Scalar> = values
                            .into_iter()
                            .map(|value| Scalar {
                                value,
                                dim,
                                formula: None,
                                plain_literal: false,
                            })
                            .collect();
                        for p in e.parts {
                            if let Some(item) = items.get_mut(p.at) {
                                item.formula = Some(p.formula);
                            }
                        }
                        Some(Operand::Vector(Vector {
                            items,
                            dim,
                            plain_literal: dim == Dimension::NONE && plain_literal(v),
                        }))
                    }
                    Val::Vector { .. } => {
                        out.push(error(
                            Code::Type,
                            file,
                            v.span,
                            "a vector runtime parameter cannot be used in arithmetic".into(),
                            "vector parameter",
                            "use number-valued parameters as components: `(x, y, z + lift)`",
                        ));
                        None
                    }
                    Val::Word(w) => {
                        self.unknown_operand(&w, v, file, out);
                        None
                    }
                    other => {
                        out.push(error(
                            Code::Type,
                            file,
                            v.span,
                            format!(
                                "arithmetic works on numbers and vectors, and this is {}",
                                other.describe()
                            ),
                            "not a number",
                            "use numbers, vectors, and constants and parameters of them in `+ - * /`",
                        ));
                        None
                    }
                }
            }
        }
    }

    fn unknown_operand(&self, w: &str, v: &Value, file: FileId, out: &mut Vec<Diagnostic>) {
        let mut known: Vec<&str> = self.names.keys().map(String::as_str).collect();
        known.sort_unstable();
        let help = match suggest(w, known) {
            Some(s) => {
                format!("did you mean `{s}`? declare it with `const {w} = ...;` if it is new")
            }
            None => format!("declare it with `const {w} = ...;` or `param {w} = ...;`"),
        };
        out.push(error(
            Code::UnknownName,
            file,
            v.span,
            format!("`{w}` is no constant or parameter"),
            "unknown name",
            &help,
        ));
    }

    /// `a op b` for numbers and vectors: numbers combine as numbers; vectors
    /// of one length add and subtract component by component; a vector times
    /// a number, or divided by one, scales each component. The dimensions are
    /// checked once for the whole operation.
    fn combine(
        &self,
        op: Op,
        (a, lhs): (Operand, &Value),
        (b, rhs): (Operand, &Value),
        file: FileId,
        out: &mut Vec<Diagnostic>,
    ) -> Option<Operand> {
        use Operand::{Scalar as S, Vector as V};
        let undefined = |out: &mut Vec<Diagnostic>, message: String, help: &str| {
            out.push(
                Diagnostic::new(Code::Type, file, rhs.span, message)
                    .label("right operand")
                    .also(file, lhs.span, "left operand")
                    .help(help),
            );
            None
        };
        match (a, b, op) {
            (S(a), S(b), _) => {
                let dim = self.dimension(op, (&a, lhs), (&b, rhs), file, out)?;
                Some(S(apply(op, &a, &b, dim)))
            }
            (V(a), V(b), Op::Add | Op::Sub) => {
                if a.items.len() != b.items.len() {
                    out.push(
                        Diagnostic::new(
                            Code::Length,
                            file,
                            rhs.span,
                            format!(
                                "`{}` joins a {}-vector to a {}-vector",
                                op.symbol(),
                                a.items.len(),
                                b.items.len()
                            ),
                        )
                        .label(format!("{} components", b.items.len()))
                        .also(file, lhs.span, format!("{} components", a.items.len()))
                        .help("add and subtract vectors of one length"),
                    );
                    return None;
                }
                let dim = self.sum_dimension(op, (&a.head(), lhs), (&b.head(), rhs), file, out)?;
                let items = a
                    .items
                    .iter()
                    .zip(&b.items)
                    .map(|(x, y)| apply(op, x, y, dim))
                    .collect();
                Some(V(Vector {
                    items,
                    dim,
                    plain_literal: false,
                }))
            }
            (V(v), S(s), Op::Mul | Op::Div) => {
                let dim = self.dimension(op, (&v.head(), lhs), (&s, rhs), file, out)?;
                Some(V(v.map(dim, |c| apply(op, c, &s, dim))))
            }
            (S(s), V(v), Op::Mul) => {
                let dim = self.dimension(op, (&s, lhs), (&v.head(), rhs), file, out)?;
                Some(V(v.map(dim, |c| apply(op, &s, c, dim))))
            }
            (V(_), V(_), _) => undefined(
                out,
                format!("`{}` of two vectors is not defined", op.symbol()),
                "multiply or divide a vector by a number: `2 * (0, 0, 1 cm)`; there is no dot or cross product",
            ),
            (S(_), V(_), Op::Div) => undefined(
                out,
                "a number divided by a vector is not defined".into(),
                "divide a vector by a number: `(0, 0, 4 cm) / 2`",
            ),
            (_, _, _) => undefined(
                out,
                format!("`{}` joins a number and a vector", op.symbol()),
                "add numbers to numbers and vectors to vectors; a number may be one component: `(0, 0, z + 1 cm)`",
            ),
        }
    }

    /// The dimension of `a op b` for numbers (or a vector's stand-in): `+`
    /// and `-` need one dimension on both sides, `*` and `/` combine them; a
    /// division by a literal zero is an error.
    fn dimension(
        &self,
        op: Op,
        (a, lhs): (&Scalar, &Value),
        (b, rhs): (&Scalar, &Value),
        file: FileId,
        out: &mut Vec<Diagnostic>,
    ) -> Option<Dimension> {
        let dim = match op {
            Op::Add | Op::Sub => self.sum_dimension(op, (a, lhs), (b, rhs), file, out)?,
            Op::Mul => a.dim.times(b.dim),
            Op::Div => a.dim.per(b.dim),
        };
        if op == Op::Div && b.value == 0.0 && b.formula.is_none() {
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
        Some(dim)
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

/// `a op b` in `dim`, with the formula when runtime parameters feed either.
fn apply(op: Op, a: &Scalar, b: &Scalar, dim: Dimension) -> Scalar {
    let formula = (a.formula.is_some() || b.formula.is_some()).then(|| {
        let f = |s: &Scalar| Box::new(s.formula.clone().unwrap_or(Formula::Number(s.value)));
        Formula::Apply(op, f(a), f(b))
    });
    Scalar {
        value: op.apply(a.value, b.value),
        dim,
        formula,
        plain_literal: false,
    }
}

fn negate(s: Scalar) -> Scalar {
    Scalar {
        value: -s.value,
        formula: s.formula.map(|f| Formula::Neg(Box::new(f))),
        ..s
    }
}

/// Whether `v` is a vector literal of plain numbers, some of them not zero.
fn plain_literal(v: &Value) -> bool {
    let ValueKind::Vector { items, unit: None } = &v.kind else {
        return false;
    };
    let plain = |i: &Value| matches!(i.kind, ValueKind::Number { unit: None, .. });
    let nonzero = |i: &Value| matches!(i.kind, ValueKind::Number { value, .. } if value != 0.0);
    items.iter().all(plain) && items.iter().any(nonzero)
}
