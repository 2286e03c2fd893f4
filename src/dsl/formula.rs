//! Numbers computed from runtime parameters: what is kept of an expression
//! such as `height + 2 cm` so that setting `height` recomputes the value.
//!
//! Literals are stored in SI, so evaluating a formula needs only the
//! parameters' current values (in SI).
//!
//! ```
//! use vfc::dsl::ast::Op;
//! use vfc::dsl::formula::Formula;
//!
//! // height + 0.02 (m), with parameter 0 = height
//! let f = Formula::Apply(Op::Add, Box::new(Formula::Param(0)), Box::new(Formula::Number(0.02)));
//! assert_eq!(f.eval(&|_| Some(0.3)), Some(0.32));
//! assert!(f.uses(0) && !f.uses(1));
//! ```

use super::ast::Op;

/// A number as a function of runtime parameters.
#[derive(Debug, Clone, PartialEq)]
pub enum Formula {
    /// A literal or a constant, in SI.
    Number(f64),
    /// The runtime parameter of this index (its value in SI).
    Param(usize),
    /// `-f`.
    Neg(Box<Formula>),
    /// `a op b`.
    Apply(Op, Box<Formula>, Box<Formula>),
}

impl Formula {
    /// The value, given each parameter's current number; `None` when a
    /// parameter it uses has no number.
    pub fn eval(&self, param: &dyn Fn(usize) -> Option<f64>) -> Option<f64> {
        Some(match self {
            Formula::Number(x) => *x,
            Formula::Param(i) => param(*i)?,
            Formula::Neg(f) => -f.eval(param)?,
            Formula::Apply(op, a, b) => op.apply(a.eval(param)?, b.eval(param)?),
        })
    }

    /// Whether parameter `index` feeds it.
    pub fn uses(&self, index: usize) -> bool {
        let mut found = false;
        self.visit(&mut |p| found |= p == index);
        found
    }

    /// The first parameter it uses, if any.
    pub fn first_param(&self) -> Option<usize> {
        let mut first = None;
        self.visit(&mut |p| {
            first.get_or_insert(p);
        });
        first
    }

    /// Calls `f` with every parameter index it uses.
    pub fn visit(&self, f: &mut dyn FnMut(usize)) {
        match self {
            Formula::Number(_) => {}
            Formula::Param(i) => f(*i),
            Formula::Neg(a) => a.visit(f),
            Formula::Apply(_, a, b) => {
                a.visit(f);
                b.visit(f);
            }
        }
    }

    /// The same formula with every parameter index mapped by `map`.
    pub fn remap(&mut self, map: &dyn Fn(usize) -> usize) {
        match self {
            Formula::Number(_) => {}
            Formula::Param(i) => *i = map(*i),
            Formula::Neg(a) => a.remap(map),
            Formula::Apply(_, a, b) => {
                a.remap(map);
                b.remap(map);
            }
        }
    }
}

/// A number inside a value that runtime parameters feed: component `at` of a
/// vector (counted row after row in a list of rows), or `0` for a number.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// Which component.
    pub at: usize,
    /// How it is computed.
    pub formula: Formula,
}
