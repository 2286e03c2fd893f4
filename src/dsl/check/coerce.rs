//! Checking an evaluated value against the type and check a parameter asks
//! for: shape, length, unit, finiteness, range, known names and joints.

use super::eval::{Evaluated, error};
use super::scope::{Scope, Symbol, suggest};
use crate::dsl::ast::Span;
use crate::dsl::codes::Code;
use crate::dsl::diagnostic::{Diagnostic, FileId};
use crate::dsl::kinds::{Arg, Check};
use crate::dsl::units::Dimension;
use crate::dsl::value::{JointSelection, Ty, Val};

impl Scope {
    /// Checks `e` against a parameter's type and check.
    #[allow(clippy::too_many_arguments)]
    pub fn coerce(
        &self,
        e: Evaluated,
        ty: Ty,
        check: Check,
        param: &str,
        span: Span,
        file: FileId,
        out: &mut Vec<Diagnostic>,
    ) -> Option<Arg> {
        let plain = plain_quantity(&e.val, ty);
        let val = self.typed(e.val, ty, param, span, file, out)?;
        if let Some(expected) = plain {
            out.push(
                Diagnostic::new(
                    Code::PlainNumber,
                    file,
                    span,
                    format!("`{param}` is in {expected}, and this value has no unit: it is read in {expected}"),
                )
                .label("no unit")
                .help(format!("write it in {}; a plain number is SI", example_unit(expected))),
            );
        }
        if let Err(d) = value_check(&val, check, param, span, file) {
            out.push(*d);
            return None;
        }
        Some(Arg {
            val,
            span,
            param: e.param,
            parts: e.parts,
        })
    }

    fn typed(
        &self,
        val: Val,
        ty: Ty,
        param: &str,
        span: Span,
        file: FileId,
        out: &mut Vec<Diagnostic>,
    ) -> Option<Val> {
        let wrong = |out: &mut Vec<Diagnostic>, val: &Val| {
            out.push(error(
                Code::Type,
                file,
                span,
                format!("`{param}` takes {}, not {}", ty.describe(), val.describe()),
                &format!("expected {}", ty.describe()),
                "docs/language.md lists each kind's parameters and their types",
            ));
            None
        };
        let dims_ok = |d: Dimension, dims: &[Dimension], out: &mut Vec<Diagnostic>| {
            if d == Dimension::NONE || dims.contains(&d) {
                return true;
            }
            let want: Vec<_> = dims.iter().map(|d| d.to_string()).collect();
            out.push(error(
                Code::Unit,
                file,
                span,
                format!("`{param}` is in {}, and this is in {d}", want.join(" or ")),
                &format!("in {d}"),
                &format!(
                    "give it in a unit of {}, such as {}",
                    want.join(" or "),
                    example_unit(dims[0])
                ),
            ));
            false
        };
        let finite = match &val {
            Val::Number { value, .. } => value.is_finite(),
            Val::Vector { values, .. } => values.iter().all(|v| v.is_finite()),
            Val::Matrix { rows, .. } => rows.iter().flatten().all(|v| v.is_finite()),
            _ => true,
        };
        if !finite {
            out.push(error(
                Code::Range,
                file,
                span,
                format!("`{param}` must be finite"),
                "not finite",
                "use finite numbers",
            ));
            return None;
        }
        match (ty, &val) {
            (Ty::Scalar(dims), Val::Number { dim, .. }) => {
                if !dims_ok(*dim, dims, out) {
                    return None;
                }
                Some(val)
            }
            (Ty::Vec3(dims) | Ty::Vector(dims), Val::Vector { values, dim }) => {
                if matches!(ty, Ty::Vec3(_)) && values.len() != 3 {
                    out.push(error(
                        Code::Length,
                        file,
                        span,
                        format!(
                            "`{param}` is a 3-vector, and this has {} components",
                            values.len()
                        ),
                        &format!("{} components", values.len()),
                        "write three components: `(x, y, z)`",
                    ));
                    return None;
                }
                if !dims_ok(*dim, dims, out) {
                    return None;
                }
                Some(val)
            }
            (Ty::Vector(_), Val::Number { value, dim }) => Some(Val::Vector {
                values: vec![*value],
                dim: *dim,
            }),
            (Ty::Matrix, Val::Matrix { .. }) => Some(val),
            (Ty::Points(dims), Val::Matrix { rows, dim }) => {
                if let Some(r) = rows.iter().find(|r| r.len() != 3) {
                    out.push(error(
                        Code::Length,
                        file,
                        span,
                        format!(
                            "`{param}` holds 3-D points, and one has {} components",
                            r.len()
                        ),
                        "not a 3-D point",
                        "write each point as `(x, y, z)`",
                    ));
                    return None;
                }
                if !dims_ok(*dim, dims, out) {
                    return None;
                }
                Some(val)
            }
            (Ty::Triangles, Val::Matrix { rows, .. }) => {
                let bad = rows.iter().any(|r| r.len() != 3)
                    || rows.iter().flatten().any(|v| *v < 0.0 || v.fract() != 0.0);
                if bad {
                    out.push(error(
                        Code::Length,
                        file,
                        span,
                        format!("`{param}` holds triples of vertex indices"),
                        "not index triples",
                        "write faces as `((0, 1, 2), (0, 2, 3))`",
                    ));
                    return None;
                }
                Some(val)
            }
            (Ty::Count, Val::Number { value, dim }) if *dim == Dimension::NONE => {
                if value.fract() != 0.0 || *value < 1.0 || *value > 1e4 {
                    out.push(error(
                        Code::Range,
                        file,
                        span,
                        format!("`{param}` is a whole number, and {value} is not one in 1..=10000"),
                        "not a count",
                        "use a whole number such as 8",
                    ));
                    return None;
                }
                Some(val)
            }
            (Ty::Flag, Val::Flag(_)) => Some(val),
            (Ty::Word(words), Val::Word(w)) => {
                if words.contains(&w.as_str()) {
                    return Some(val);
                }
                let mut d = error(
                    Code::UnknownName,
                    file,
                    span,
                    format!("`{w}` is not a value of `{param}`"),
                    "unknown word",
                    &format!("`{param}` is one of {}", words.join(", ")),
                );
                if let Some(s) = suggest(w, words.iter().copied()) {
                    d = d.help(format!(
                        "did you mean `{s}`? (`{param}` is one of {})",
                        words.join(", ")
                    ));
                }
                out.push(d);
                None
            }
            (Ty::Frame, Val::Frame(..)) | (Ty::Sensor, Val::Sensor(..)) => Some(val),
            (Ty::Frame | Ty::Sensor, Val::Word(w)) => {
                let (code, what, decl) = match ty {
                    Ty::Frame => (Code::UnknownFrame, "frame", format!("uses frame {w};")),
                    _ => (
                        Code::UnknownSensor,
                        "sensor",
                        format!("uses sensor {w}: wrench;"),
                    ),
                };
                // In declaration order, not the map's: of two names equally
                // close the first declared is suggested, the same every run.
                let known: Vec<&str> = self
                    .order
                    .iter()
                    .filter(|n| {
                        self.names.get(n.as_str()).is_some_and(|e| {
                            matches!(
                                (ty, &e.symbol),
                                (Ty::Frame, Symbol::Frame) | (Ty::Sensor, Symbol::Sensor(_))
                            )
                        })
                    })
                    .map(String::as_str)
                    .collect();
                let help = match suggest(w, known.iter().copied()) {
                    Some(s) => {
                        // The declaration this was meant to be counts as used:
                        // one mistake, one diagnostic (no W0002 for it too).
                        self.lookup(s);
                        format!("did you mean `{s}`? Otherwise declare it: `{decl}`")
                    }
                    None => format!("declare it: `{decl}`"),
                };
                out.push(error(
                    code,
                    file,
                    span,
                    format!("unknown {what} `{w}`"),
                    &format!("not a declared {what}"),
                    &help,
                ));
                None
            }
            (Ty::Joints, Val::Joints(sel, _, _)) => self.joints(sel.clone(), span, file, out),
            _ => wrong(out, &val),
        }
    }

    fn joints(
        &self,
        sel: JointSelection,
        span: Span,
        file: FileId,
        out: &mut Vec<Diagnostic>,
    ) -> Option<Val> {
        let names = self.joint_names.as_deref();
        let indices = match (&sel, names) {
            (JointSelection::All, Some(n)) => (0..n.len()).collect(),
            (JointSelection::All, None) => Vec::new(),
            (JointSelection::Indices(i), n) => {
                if let Some(n) = n {
                    if i.len() > n.len() {
                        out.push(error(
                            Code::JointCount,
                            file,
                            span,
                            format!(
                                "`{}` lists {} joints, and the robot has {}",
                                Val::Joints(sel.clone(), None, Vec::new()),
                                i.len(),
                                n.len()
                            ),
                            "too many joints",
                            &format!("the robot's joints are {}", n.join(", ")),
                        ));
                        return None;
                    }
                    if let Some(bad) = i.iter().find(|&&i| i >= n.len()) {
                        out.push(error(
                            Code::JointCount,
                            file,
                            span,
                            format!(
                                "joint index `{bad}` is beyond the robot's {} joints",
                                n.len()
                            ),
                            "index out of range",
                            &format!("indices count from 0 to {}", n.len() - 1),
                        ));
                        return None;
                    }
                }
                i.clone()
            }
            (JointSelection::Names(list), Some(n)) => {
                if list.len() > n.len() {
                    out.push(error(
                        Code::JointCount,
                        file,
                        span,
                        format!(
                            "`{}` lists {} joints, and the robot has {}",
                            Val::Joints(sel.clone(), None, Vec::new()),
                            list.len(),
                            n.len()
                        ),
                        "too many joints",
                        &format!("the robot's joints are {}", n.join(", ")),
                    ));
                    return None;
                }
                let mut indices = Vec::new();
                for j in list {
                    match n.iter().position(|x| x == j) {
                        Some(i) => indices.push(i),
                        None => {
                            let help = match suggest(j, n.iter().map(String::as_str)) {
                                Some(s) => {
                                    format!("did you mean `{s}`? The joints are {}", n.join(", "))
                                }
                                None => format!("the joints are {}", n.join(", ")),
                            };
                            out.push(error(
                                Code::UnknownJoint,
                                file,
                                span,
                                format!("unknown joint `{j}`"),
                                "not a joint",
                                &help,
                            ));
                            return None;
                        }
                    }
                }
                indices
            }
            (JointSelection::Names(_), None) => Vec::new(),
        };
        let mut seen = indices.clone();
        seen.sort_unstable();
        if seen.windows(2).any(|w| w[0] == w[1]) {
            out.push(error(
                Code::Duplicate,
                file,
                span,
                "a joint is listed twice".into(),
                "repeated joint",
                "list each joint once",
            ));
            return None;
        }
        Some(Val::Joints(sel, None, indices))
    }
}

fn example_unit(d: Dimension) -> &'static str {
    match d {
        Dimension::LENGTH => "mm, cm or m",
        Dimension::ANGLE => "deg or rad",
        Dimension::TIME => "ms or s",
        Dimension::FORCE => "N",
        _ => "the SI unit",
    }
}

/// The check of a parameter's value beyond its type; also used when a runtime
/// parameter is set.
pub(crate) fn value_check(
    val: &Val,
    check: Check,
    param: &str,
    span: Span,
    file: FileId,
) -> Result<(), Box<Diagnostic>> {
    let numbers: Vec<f64> = match val {
        Val::Number { value, .. } => vec![*value],
        Val::Vector { values, .. } => values.clone(),
        _ => return Ok(()),
    };
    let fail = |code: Code, message: String, help: &str| {
        Err(Box::new(error(code, file, span, message, "here", help)))
    };
    match check {
        Check::Any => Ok(()),
        Check::Positive if numbers.iter().any(|v| *v <= 0.0) => {
            let code = if numbers.iter().any(|v| *v < 0.0) && matches!(param, "weight" | "cost") {
                Code::Negative
            } else {
                Code::NotPositive
            };
            fail(
                code,
                format!("`{param}` must be positive, and it is {val}"),
                "use a value above 0",
            )
        }
        Check::NonNegative if numbers.iter().any(|v| *v < 0.0) => fail(
            Code::Negative,
            format!("`{param}` must not be negative, and it is {val}"),
            "use a value of 0 or more",
        ),
        Check::Fraction if numbers.iter().any(|v| !(*v > 0.0 && *v <= 1.0)) => fail(
            Code::Range,
            format!("`{param}` is a fraction per cycle in (0, 1], and it is {val}"),
            "use a value above 0 and at most 1, such as 0.5",
        ),
        Check::HalfTurn
            if numbers
                .iter()
                .any(|v| !(*v > 0.0 && *v < std::f64::consts::PI)) =>
        {
            // In degrees, the unit the range is given in (`200 deg`, not
            // `3.490658503988659 rad`).
            let degrees: Vec<String> = numbers
                .iter()
                .map(|v| {
                    format!("{:.3}", v.to_degrees())
                        .trim_end_matches('0')
                        .trim_end_matches('.')
                        .to_string()
                })
                .collect();
            fail(
                Code::Range,
                format!(
                    "`{param}` must be in (0, 180 deg), and it is {} deg",
                    degrees.join(", ")
                ),
                "use an angle such as 30 deg",
            )
        }
        Check::NonZero if numbers.iter().all(|v| *v == 0.0) => fail(
            Code::ZeroVector,
            format!("`{param}` is a direction, and the zero vector has none"),
            "give a non-zero vector, such as (0, 0, 1)",
        ),
        Check::AtLeast(n) if numbers.iter().any(|v| *v < n as f64) => fail(
            Code::Range,
            format!("`{param}` must be at least {n}, and it is {val}"),
            &format!("use {n} or more"),
        ),
        _ => Ok(()),
    }
}

/// The SI unit expected when `val` is a plain, non-zero number (or vector of
/// them) where `ty` wants a quantity with a unit: W0004.
fn plain_quantity(val: &Val, ty: Ty) -> Option<Dimension> {
    let dims = match ty {
        Ty::Scalar(d) | Ty::Vec3(d) | Ty::Vector(d) | Ty::Points(d) => d,
        _ => return None,
    };
    if dims.contains(&Dimension::NONE) {
        return None;
    }
    let nonzero = match val {
        Val::Number { value, dim } => *dim == Dimension::NONE && *value != 0.0,
        Val::Vector { values, dim } => *dim == Dimension::NONE && values.iter().any(|v| *v != 0.0),
        Val::Matrix { rows, dim } => {
            *dim == Dimension::NONE && rows.iter().flatten().any(|v| *v != 0.0)
        }
        _ => false,
    };
    nonzero.then(|| dims[0])
}
