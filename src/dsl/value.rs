//! Checked values: what a `.vf` value means once units are converted to SI and
//! names are known, and the types parameters expect.

use super::units::Dimension;
use crate::fixture::SlackGroupId;
use crate::state::{FrameId, JointsId, SensorId, SensorKind};
use std::fmt;

/// A joint selection as written.
#[derive(Debug, Clone, PartialEq)]
pub enum JointSelection {
    /// `all`.
    All,
    /// `[0, 2]`: zero-based indices.
    Indices(Vec<usize>),
    /// `[shoulder, elbow]`.
    Names(Vec<String>),
}

/// A checked value, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub enum Val {
    /// A number of a dimension.
    Number {
        /// The value in SI.
        value: f64,
        /// Its dimension ([`Dimension::NONE`] for a plain number).
        dim: Dimension,
    },
    /// A vector whose components share one dimension.
    Vector {
        /// The components in SI.
        values: Vec<f64>,
        /// Their dimension.
        dim: Dimension,
    },
    /// Rows of numbers (a matrix, or a list of points).
    Matrix {
        /// The rows.
        rows: Vec<Vec<f64>>,
        /// The dimension of every entry.
        dim: Dimension,
    },
    /// `true` or `false`.
    Flag(bool),
    /// A word from a fixed set (`inside`, `absolute`, `translation`).
    Word(String),
    /// Several words (`rows translation, rotation`).
    Words(Vec<String>),
    /// A frame, with its handle once bound.
    Frame(String, Option<FrameId>),
    /// A sensor, with its kind (when declared) and handle once bound.
    Sensor(String, Option<SensorKind>, Option<SensorId>),
    /// A slack group, its size, and its handle once bound.
    Group(String, usize, Option<SlackGroupId>),
    /// A joint selection: as written, the joint set's handle and the indices once
    /// known.
    Joints(JointSelection, Option<JointsId>, Vec<usize>),
    /// Pairs of bodies to keep apart, each on its frame: what the binder finds
    /// in the registry for `self_collision` (never written in a file).
    Pairs(Vec<crate::fixture::Pair>),
    /// Own slacks: `soft cost C limit L`.
    OwnSlacks {
        /// Cost weight.
        cost: f64,
        /// Largest violation, in the row's unit.
        limit: f64,
    },
}

impl Val {
    /// A plain number.
    pub fn number(value: f64) -> Val {
        Val::Number {
            value,
            dim: Dimension::NONE,
        }
    }

    /// How the value's type is called in messages: `a length`, `a 3-vector`.
    pub fn describe(&self) -> String {
        match self {
            Val::Number { dim, .. } if *dim == Dimension::NONE => "a number".into(),
            Val::Number { dim, .. } => format!("a number in {dim}"),
            Val::Vector { values, dim } if *dim == Dimension::NONE => {
                format!("a {}-vector", values.len())
            }
            Val::Vector { values, dim } => format!("a {}-vector in {dim}", values.len()),
            Val::Matrix { rows, .. } => format!("a list of {} rows", rows.len()),
            Val::Flag(_) => "true or false".into(),
            Val::Word(w) => format!("the word `{w}`"),
            Val::Words(_) => "a list of words".into(),
            Val::Frame(n, _) => format!("frame `{n}`"),
            Val::Sensor(n, ..) => format!("sensor `{n}`"),
            Val::Group(n, ..) => format!("slack group `{n}`"),
            Val::Joints(..) => "a joint list".into(),
            Val::Pairs(p) => format!("{} body pairs", p.len()),
            Val::OwnSlacks { .. } => "own slacks".into(),
        }
    }

    /// The number, if this is one.
    pub fn as_number(&self) -> Option<f64> {
        match self {
            Val::Number { value, .. } => Some(*value),
            _ => None,
        }
    }

    /// The components, if this is a vector.
    pub fn as_vector(&self) -> Option<&[f64]> {
        match self {
            Val::Vector { values, .. } => Some(values),
            _ => None,
        }
    }
}

impl fmt::Display for Val {
    /// Writes the value in the language's syntax, in SI units.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let unit = |dim: &Dimension| {
            if *dim == Dimension::NONE {
                String::new()
            } else {
                format!(" {dim}")
            }
        };
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        match self {
            Val::Number { value, dim } => write!(f, "{value}{}", unit(dim)),
            Val::Vector { values, dim } => write!(f, "({}){}", list(values), unit(dim)),
            Val::Matrix { rows, dim } => {
                let rows: Vec<_> = rows.iter().map(|r| format!("({})", list(r))).collect();
                write!(f, "({}){}", rows.join(", "), unit(dim))
            }
            Val::Flag(b) => write!(f, "{b}"),
            Val::Word(w) => f.write_str(w),
            Val::Words(w) => f.write_str(&w.join(", ")),
            Val::Frame(n, _) | Val::Sensor(n, ..) | Val::Group(n, ..) => f.write_str(n),
            Val::Pairs(p) => write!(f, "{} body pairs", p.len()),
            Val::Joints(JointSelection::All, ..) => f.write_str("all"),
            Val::Joints(JointSelection::Indices(i), ..) => {
                let i: Vec<_> = i.iter().map(|i| i.to_string()).collect();
                write!(f, "[{}]", i.join(", "))
            }
            Val::Joints(JointSelection::Names(n), ..) => write!(f, "[{}]", n.join(", ")),
            Val::OwnSlacks { cost, limit } => write!(f, "cost {cost} limit {limit}"),
        }
    }
}

/// What a parameter accepts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ty {
    /// A number of one of these dimensions (a plain number is taken as SI).
    Scalar(&'static [Dimension]),
    /// A 3-vector of one of these dimensions.
    Vec3(&'static [Dimension]),
    /// A vector of any length (checked by the kind) of one of these dimensions.
    Vector(&'static [Dimension]),
    /// Rows of plain numbers.
    Matrix,
    /// A list of 3-D points of one of these dimensions.
    Points(&'static [Dimension]),
    /// A list of index triples.
    Triangles,
    /// A whole number of at least 1.
    Count,
    /// `true` or `false`.
    Flag,
    /// One word of the set.
    Word(&'static [&'static str]),
    /// One or more words of the set.
    Words(&'static [&'static str]),
    /// A declared frame.
    Frame,
    /// A declared sensor.
    Sensor,
    /// Joints: `all`, `[names]` or `[indices]`.
    Joints,
    /// `GROUP` or `cost C limit L`.
    Softness,
}

impl Ty {
    /// How the type is called in messages.
    pub fn describe(&self) -> String {
        let dims = |d: &[Dimension]| {
            if d == [Dimension::NONE] {
                return "plain numbers".to_string();
            }
            d.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(" or ")
        };
        match self {
            Ty::Scalar([Dimension::NONE]) => "a number".into(),
            Ty::Scalar(d) => format!("a number in {}", dims(d)),
            Ty::Vec3([Dimension::NONE]) => "a 3-vector".into(),
            Ty::Vec3(d) => format!("a 3-vector in {}", dims(d)),
            Ty::Vector([Dimension::NONE]) => "a vector".into(),
            Ty::Vector(d) => format!("a vector in {}", dims(d)),
            Ty::Matrix => "rows of numbers, such as ((1, 0), (0, 1))".into(),
            Ty::Points(d) => format!("a list of 3-D points in {}", dims(d)),
            Ty::Triangles => "a list of index triples, such as ((0, 1, 2), (0, 2, 3))".into(),
            Ty::Count => "a whole number".into(),
            Ty::Flag => "true or false".into(),
            Ty::Word(w) => format!("one of {}", w.join(", ")),
            Ty::Words(w) => format!("one or more of {}", w.join(", ")),
            Ty::Frame => "a frame".into(),
            Ty::Sensor => "a sensor".into(),
            Ty::Joints => "a joint list: all, [names] or [indices]".into(),
            Ty::Softness => "a slack group, or `cost C limit L`".into(),
        }
    }
}
