//! The fixture kinds of the language: for each, its parameters with their types,
//! defaults and checks, its row count, and how it builds the library fixture.
//!
//! The table drives the checker, the error messages, `docs/language.md` (through
//! [`mod@reference`]) and the compiler alike, so adding a kind is one entry here and
//! one builder.

mod args;
mod avoidance;
mod constraints;
mod objectives;
pub mod reference;
pub mod shape;

pub use args::{Arg, Args, Unbound};
pub(crate) use avoidance::{SELF_PAIRS, URDF_BODIES};

use super::ast::Role;
use super::codes::Code;
use super::units::Dimension;
use super::value::Ty;
use crate::fixture::Fixture;

/// A parameter's default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Default {
    /// Must be given.
    Required,
    /// May be left out (the kind decides what its absence means).
    Optional,
    /// A number in SI.
    Number(f64),
    /// A 3-vector in SI.
    Vec3([f64; 3]),
    /// A word.
    Word(&'static str),
    /// Words.
    Words(&'static [&'static str]),
}

/// A check on a parameter's value beyond its type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Check {
    /// Anything of the type.
    Any,
    /// `> 0` (every component of a vector).
    Positive,
    /// `>= 0`.
    NonNegative,
    /// In `(0, 1]`: a fraction per cycle.
    Fraction,
    /// In `(0, pi)`.
    HalfTurn,
    /// A vector that is not zero (a direction).
    NonZero,
    /// A count of at least this.
    AtLeast(usize),
}

/// The words a word-valued parameter accepts and what each means. One table
/// gives both the parameter's type (what the checker accepts, [`Choice::words`])
/// and the builder's value ([`Args::choice`]), so the two cannot disagree, and a
/// word outside it is an error rather than a default.
#[derive(Debug)]
pub struct Choice<T: 'static> {
    /// The words, as written.
    pub words: &'static [&'static str],
    /// What each word means, in the same order.
    values: &'static [T],
}

impl<T: Copy> Choice<T> {
    /// The table; `words` and `values` pair up by position.
    pub const fn new(words: &'static [&'static str], values: &'static [T]) -> Self {
        assert!(words.len() == values.len(), "one value per word");
        Self { words, values }
    }

    /// What `word` means, if it is one of the words.
    pub fn of(&self, word: &str) -> Option<T> {
        let i = self.words.iter().position(|w| *w == word)?;
        Some(self.values[i])
    }
}

/// One parameter of a kind.
#[derive(Debug, Clone, Copy)]
pub struct Param {
    /// Its clause name.
    pub name: &'static str,
    /// What it accepts.
    pub ty: Ty,
    /// Its default.
    pub default: Default,
    /// The check on its value.
    pub check: Check,
    /// One line for the docs and for help texts.
    pub doc: &'static str,
}

/// A problem a kind finds among its parameters (one that no single parameter's
/// check sees, such as `lower > upper`).
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// The code.
    pub code: Code,
    /// The parameter to point at (`None`: the kind clause).
    pub at: Option<&'static str>,
    /// What is wrong.
    pub message: String,
    /// What to do.
    pub help: String,
}

/// A fixture kind.
#[derive(Debug, Clone, Copy)]
pub struct Kind {
    /// Its name, the first word of a fixture body.
    pub name: &'static str,
    /// Whether it may be an objective, a constraint, or both.
    pub roles: &'static [Role],
    /// One line for the docs.
    pub summary: &'static str,
    /// Parameters written right after the kind without their names; `->` is a
    /// literal arrow.
    pub positional: &'static [&'static str],
    /// All parameters.
    pub params: &'static [Param],
    /// The unit of the rows' right-hand side (for own slack limits).
    pub row_unit: &'static [Dimension],
    /// Rows per cycle when fixed.
    pub rows: fn(&Args) -> Option<usize>,
    /// Checks across parameters.
    pub validate: fn(&Args) -> Vec<Problem>,
    /// Builds the library fixture from checked, bound arguments (without the
    /// approach gain, which the compiler wraps around constraints).
    pub build: fn(&Args) -> Result<Box<dyn Fixture>, Unbound>,
    /// The region it keeps a frame in or out of, for drawing (`None` for kinds
    /// without one).
    pub shape: fn(&Args) -> Option<shape::Placed>,
}

impl Kind {
    /// The parameter called `name`.
    pub fn param(&self, name: &str) -> Option<&'static Param> {
        self.params.iter().find(|p| p.name == name)
    }
}

/// Every kind, objectives first.
pub fn all() -> impl Iterator<Item = &'static Kind> {
    objectives::KINDS
        .iter()
        .chain(constraints::KINDS.iter())
        .chain(avoidance::KINDS.iter())
}

/// The kind called `name`.
pub fn find(name: &str) -> Option<&'static Kind> {
    all().find(|k| k.name == name)
}

/// No cross-parameter checks.
fn no_problems(_: &Args) -> Vec<Problem> {
    Vec::new()
}

/// Lengths.
pub(crate) const LENGTH: &[Dimension] = &[Dimension::LENGTH];
/// Angles.
pub(crate) const ANGLE: &[Dimension] = &[Dimension::ANGLE];
/// Plain numbers.
pub(crate) const PLAIN: &[Dimension] = &[Dimension::NONE];
/// Joint quantities: angles for revolute joints, lengths for prismatic ones.
pub(crate) const JOINT: &[Dimension] = &[Dimension::ANGLE, Dimension::LENGTH];
/// Times.
pub(crate) const TIME: &[Dimension] = &[Dimension::TIME];

/// `soft GROUP;` or `soft cost C limit L;`.
pub(crate) const SOFT: Param = Param {
    name: "soft",
    ty: Ty::Softness,
    default: Default::Optional,
    check: Check::Any,
    doc: "lets the rows be violated: by a shared slack group, or by own slacks `cost C limit L`",
};

/// `approach K;`.
pub(crate) const APPROACH: Param = Param {
    name: "approach",
    ty: Ty::Scalar(PLAIN),
    default: Default::Number(1.0),
    check: Check::Fraction,
    doc: "fraction of the room to the boundary used per cycle, in (0, 1]",
};

/// The weight of an objective.
pub(crate) const WEIGHT: Param = Param {
    name: "weight",
    ty: Ty::Scalar(PLAIN),
    default: Default::Number(1.0),
    check: Check::Positive,
    doc: "weight on the squared error (> 0)",
};

/// A positional frame.
pub(crate) const FRAME: Param = Param {
    name: "frame",
    ty: Ty::Frame,
    default: Default::Required,
    check: Check::Any,
    doc: "the frame that moves or is constrained",
};

/// A positional joint list.
pub(crate) const JOINTS: Param = Param {
    name: "joints",
    ty: Ty::Joints,
    default: Default::Required,
    check: Check::Any,
    doc: "the joints: `all`, `[names]` or `[indices]`",
};

/// One row per kind.
fn one_row(_: &Args) -> Option<usize> {
    Some(1)
}
