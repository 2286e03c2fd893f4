//! The syntax tree of a `.vf` file, as written: every node keeps its byte span
//! in its file so that diagnostics can point at it.

/// A byte range `start..end` in one source file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Span {
    /// First byte.
    pub start: usize,
    /// One past the last byte.
    pub end: usize,
}

impl Span {
    /// The range `start..end`.
    pub fn new(start: usize, end: usize) -> Self {
        Self { start, end }
    }

    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span::new(self.start.min(other.start), self.end.max(other.end))
    }
}

/// A name as written, with where.
#[derive(Debug, Clone, PartialEq)]
pub struct Name {
    /// The text.
    pub text: String,
    /// Where it is.
    pub span: Span,
}

/// A value as written: a number with an optional unit, a vector `( .. )`, a list
/// `[ .. ]`, a string or a name.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum ValueKind {
    /// A number in the unit written after it (none: a plain number).
    Number {
        /// The number as written.
        value: f64,
        /// The unit text and where it is.
        unit: Option<(String, Span)>,
    },
    /// `(a, b, c) unit`: the unit applies to components written without one.
    Vector {
        /// The components.
        items: Vec<Value>,
        /// The unit after the closing parenthesis.
        unit: Option<(String, Span)>,
    },
    /// `[a, b]`: a joint list (names or indices).
    List(Vec<Value>),
    /// `"text"`.
    Str(String),
    /// A name: a constant, a parameter, a frame, a sensor, a slack group or a word.
    Ref(String),
    /// `->`.
    Arrow,
    /// `lhs op rhs`: arithmetic over numbers, constants and parameters.
    Binary {
        /// The operator.
        op: Op,
        /// The left operand.
        lhs: Box<Value>,
        /// The right operand.
        rhs: Box<Value>,
    },
    /// `-x`: the negation of a name or a parenthesised expression.
    Neg(Box<Value>),
}

/// An arithmetic operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    /// `+`: operands of one dimension.
    Add,
    /// `-`: operands of one dimension.
    Sub,
    /// `*`: dimensions multiply.
    Mul,
    /// `/`: dimensions divide.
    Div,
}

impl Op {
    /// The operator as written.
    pub fn symbol(self) -> &'static str {
        match self {
            Op::Add => "+",
            Op::Sub => "-",
            Op::Mul => "*",
            Op::Div => "/",
        }
    }

    /// `a op b`.
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            Op::Add => a + b,
            Op::Sub => a - b,
            Op::Mul => a * b,
            Op::Div => a / b,
        }
    }
}

/// A value with its span.
#[derive(Debug, Clone, PartialEq)]
pub struct Value {
    /// What was written.
    pub kind: ValueKind,
    /// Where.
    pub span: Span,
}

/// One clause of a fixture body: `name args... ;`.
#[derive(Debug, Clone, PartialEq)]
pub struct Clause {
    /// The clause's first word.
    pub name: Name,
    /// The arguments after it.
    pub args: Vec<Value>,
    /// The whole clause.
    pub span: Span,
}

/// Objective or constraint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Role {
    /// `objective NAME { .. }`: rows in the least-squares objective.
    #[default]
    Objective,
    /// `constraint NAME { .. }`: inequality or equality rows.
    Constraint,
}

impl Role {
    /// The keyword.
    pub fn keyword(self) -> &'static str {
        match self {
            Role::Objective => "objective",
            Role::Constraint => "constraint",
        }
    }
}

/// `objective NAME { clauses }` or `constraint NAME { clauses }`.
#[derive(Debug, Clone, PartialEq)]
pub struct FixtureDecl {
    /// Objective or constraint.
    pub role: Role,
    /// The fixture's name.
    pub name: Name,
    /// The body; the first clause names the kind.
    pub clauses: Vec<Clause>,
    /// From the role keyword to the closing brace.
    pub span: Span,
}

/// A sensor declaration `name: kind` or `name: vector[k]`.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorDecl {
    /// The sensor's registry name.
    pub name: Name,
    /// The kind word.
    pub kind: Name,
    /// `[k]` after the kind.
    pub size: Option<(usize, Span)>,
}

/// `slack NAME[size] cost C limits L .. U;`.
#[derive(Debug, Clone, PartialEq)]
pub struct SlackDecl {
    /// The group's name.
    pub name: Name,
    /// Number of slacks, and where it is written.
    pub size: (usize, Span),
    /// `cost C`.
    pub cost: Option<Value>,
    /// `limits L .. U`.
    pub limits: Option<(Value, Value)>,
    /// The whole declaration.
    pub span: Span,
}

/// One top-level item.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Item {
    /// `robot "path";`
    Robot {
        /// The path as written (relative to the file).
        path: String,
        /// Where the path is.
        span: Span,
    },
    /// `include "path";`
    Include {
        /// The path as written (relative to the file).
        path: String,
        /// Where the path is.
        span: Span,
    },
    /// `uses joints NAME: j1, j2;`
    Joints {
        /// The joint state's registry name.
        name: Name,
        /// The joint names, if listed.
        joints: Vec<Name>,
    },
    /// `uses frame a, b;`
    Frames(Vec<Name>),
    /// `uses sensor s: wrench;`
    Sensors(Vec<SensorDecl>),
    /// `const NAME = value;`
    Const {
        /// Its name.
        name: Name,
        /// Its value.
        value: Value,
    },
    /// `param NAME = default;`: a value the controller may change at run time.
    Param {
        /// Its name.
        name: Name,
        /// Its default, which also fixes its type.
        value: Value,
    },
    /// A slack group.
    Slack(SlackDecl),
    /// A fixture.
    Fixture(FixtureDecl),
}

/// A parsed file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct File {
    /// Its items in order.
    pub items: Vec<Item>,
}
