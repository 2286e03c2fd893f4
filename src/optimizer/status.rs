//! What a solve returns: the status, the command `(x, s)`, the multipliers and,
//! when the problem has no solution, the rows that conflict.

use nalgebra::DVector;
use std::fmt;

/// A block of the tableau, named after the seed's symbols.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Block {
    /// Objective matrix on the joints.
    Cx,
    /// Objective target.
    D,
    /// Slack cost matrix.
    Cs,
    /// Inequality matrix on the joints.
    Ax,
    /// Inequality matrix on the slacks.
    As,
    /// Inequality bound.
    B,
    /// Equality matrix on the joints.
    Ex,
    /// Equality matrix on the slacks.
    Es,
    /// Equality right-hand side.
    F,
    /// Slack lower limits.
    Ls,
    /// Slack upper limits.
    Us,
    /// Joint lower bounds.
    Lx,
    /// Joint upper bounds.
    Ux,
}

impl Block {
    /// The symbol as written in the problem JSON (`"Cx"`, `"d"`, ...).
    pub fn symbol(self) -> &'static str {
        match self {
            Block::Cx => "Cx",
            Block::D => "d",
            Block::Cs => "Cs",
            Block::Ax => "Ax",
            Block::As => "As",
            Block::B => "b",
            Block::Ex => "Ex",
            Block::Es => "Es",
            Block::F => "f",
            Block::Ls => "Ls",
            Block::Us => "Us",
            Block::Lx => "Lx",
            Block::Ux => "Ux",
        }
    }
}

impl fmt::Display for Block {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol())
    }
}

/// What is wrong with a malformed entry.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Defect {
    /// A NaN entry.
    NaN,
    /// An infinite entry where only finite values are allowed.
    Infinite,
    /// A finite entry so large that its square would overflow (beyond
    /// [`MAX_ENTRY`](crate::optimizer::validate::MAX_ENTRY)).
    TooLarge,
    /// A row or vector of the wrong length.
    Size {
        /// Length required by `n`, `ns` or the block's row count.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// A slack whose lower limit exceeds its upper limit.
    BoundsCrossed {
        /// `Ls` of that slack.
        lower: f64,
        /// `Us` of that slack.
        upper: f64,
    },
}

/// A malformed tableau: the block, row and, for matrices, column of the first
/// bad entry, and why it is bad.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("{block} row {row}{}: {}", column_text(*.column), defect_text(.defect))]
pub struct Malformed {
    /// The block holding the entry.
    pub block: Block,
    /// Its row (for vectors, its index).
    pub row: usize,
    /// Its column, for matrix entries.
    pub column: Option<usize>,
    /// What is wrong.
    pub defect: Defect,
}

fn column_text(c: Option<usize>) -> String {
    c.map(|c| format!(" column {c}")).unwrap_or_default()
}

fn defect_text(d: &Defect) -> String {
    match d {
        Defect::NaN => "NaN; every entry must be a finite number".into(),
        Defect::Infinite => {
            "infinite; only slack limits Ls/Us may be infinite (use null for no limit)".into()
        }
        Defect::TooLarge => format!(
            "magnitude above {:e}, whose square overflows; rescale the row (units)",
            crate::optimizer::validate::MAX_ENTRY
        ),
        Defect::Size { expected, found } => {
            format!("expected {expected} entries, found {found}")
        }
        Defect::BoundsCrossed { lower, upper } => {
            format!("lower limit {lower} exceeds upper limit {upper}")
        }
    }
}

/// Which constraints cannot hold together.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Infeasibility {
    /// The equalities alone contradict each other.
    Equality,
    /// Inequalities (with slack limits) contradict each other.
    Inequality,
    /// Equalities and inequalities contradict each other.
    Both,
    /// The backend could not tell.
    Unknown,
}

impl Infeasibility {
    /// `"equality"`, `"inequality"`, `"both"` or `"unknown"`.
    pub fn name(self) -> &'static str {
        match self {
            Infeasibility::Equality => "equality",
            Infeasibility::Inequality => "inequality",
            Infeasibility::Both => "both",
            Infeasibility::Unknown => "unknown",
        }
    }

    /// Classifies a conflict from the rows it involves.
    pub fn of_rows(rows: &[Row]) -> Self {
        let eq = rows.iter().any(|r| matches!(r, Row::Equality(_)));
        let ineq = rows.iter().any(|r| !matches!(r, Row::Equality(_)));
        match (eq, ineq) {
            (true, false) => Infeasibility::Equality,
            (false, true) => Infeasibility::Inequality,
            (true, true) => Infeasibility::Both,
            (false, false) => Infeasibility::Unknown,
        }
    }
}

/// A constraint row of the tableau.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Row {
    /// Row `i` of `Ax x + As s <= b`.
    Inequality(usize),
    /// Row `i` of `Ex x + Es s = f`.
    Equality(usize),
    /// `s_j >= Ls_j`.
    SlackLower(usize),
    /// `s_j <= Us_j`.
    SlackUpper(usize),
    /// `x_i >= Lx_i`.
    Lower(usize),
    /// `x_i <= Ux_i`.
    Upper(usize),
}

impl Row {
    /// The block that names this row in the problem JSON (`Ax`, `Ex`, `Ls` or
    /// `Us`) and its index there.
    pub fn matrix_row(self) -> (Block, usize) {
        match self {
            Row::Inequality(i) => (Block::Ax, i),
            Row::Equality(i) => (Block::Ex, i),
            Row::SlackLower(j) => (Block::Ls, j),
            Row::SlackUpper(j) => (Block::Us, j),
            Row::Lower(i) => (Block::Lx, i),
            Row::Upper(i) => (Block::Ux, i),
        }
    }

    /// The block that holds this row's bound (`b`, `f`, `Ls` or `Us`) and its index.
    pub fn block_row(self) -> (Block, usize) {
        match self {
            Row::Inequality(i) => (Block::B, i),
            Row::Equality(i) => (Block::F, i),
            Row::SlackLower(j) => (Block::Ls, j),
            Row::SlackUpper(j) => (Block::Us, j),
            Row::Lower(i) => (Block::Lx, i),
            Row::Upper(i) => (Block::Ux, i),
        }
    }
}

/// The outcome of a solve.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[non_exhaustive]
pub enum Status {
    /// Not solved yet.
    #[default]
    Unsolved,
    /// `x`, `s` are an optimum.
    Optimal,
    /// Some hard rows cannot all hold: `x`, `s` are the lexicographic optimum
    /// with those rows relaxed by their least-squares violation (the step back
    /// toward the allowed region that the levels above allow), and the
    /// solution's `conflict` lists them. The command is that step.
    Recovering,
    /// No `(x, s)` satisfies the constraints; the command is hold-still.
    Infeasible(Infeasibility),
    /// The tableau holds a bad entry; the command is hold-still.
    Malformed(Malformed),
    /// The tableau has no variables or no rows; the command is hold-still.
    Empty,
    /// The iteration cap was reached; the command is hold-still.
    IterationLimit,
    /// The backend failed numerically; the command is hold-still.
    NumericalFailure,
    /// The cycle was refused before solving (its input failed a check); the
    /// command is hold-still.
    Refused,
}

impl Status {
    /// `"optimal"`, `"infeasible"`, `"malformed"`, `"empty"`, ...
    pub fn name(&self) -> &'static str {
        match self {
            Status::Unsolved => "unsolved",
            Status::Optimal => "optimal",
            Status::Recovering => "recovering",
            Status::Infeasible(_) => "infeasible",
            Status::Malformed(_) => "malformed",
            Status::Empty => "empty",
            Status::IterationLimit => "iteration_limit",
            Status::NumericalFailure => "numerical_failure",
            Status::Refused => "refused",
        }
    }

    /// Whether `x`, `s` are an optimum with every hard row holding.
    pub fn is_optimal(&self) -> bool {
        matches!(self, Status::Optimal)
    }

    /// Whether `x` is a step to send: an optimum, or the recovery step of
    /// [`Status::Recovering`]. Otherwise it is the hold-still zero.
    pub fn has_step(&self) -> bool {
        matches!(self, Status::Optimal | Status::Recovering)
    }
}

/// Lagrange multipliers of the constraints, in the seed's convention: at an optimum
///
/// ```text
/// 2 C'(C z - d) + [Ax As]' mu + [Ex Es]' nu - lo + up = 0,   mu, lo, up >= 0
/// ```
///
/// with `z = (x, s)`, `C = diag(Cx, Cs)`, `lo = (lower, slack_lower)` on
/// `x >= Lx`, `s >= Ls` and `up = (upper, slack_upper)` on `x <= Ux`, `s <= Us`.
#[derive(Debug, Clone, Default)]
pub struct Multipliers {
    /// `mu`, one per inequality row.
    pub inequality: DVector<f64>,
    /// `nu`, one per equality row (any sign).
    pub equality: DVector<f64>,
    /// `lo`, one per slack.
    pub slack_lower: DVector<f64>,
    /// `up`, one per slack.
    pub slack_upper: DVector<f64>,
    /// On `x >= Lx`, one per joint.
    pub lower: DVector<f64>,
    /// On `x <= Ux`, one per joint.
    pub upper: DVector<f64>,
}

impl Multipliers {
    /// Sets every multiplier to zero.
    pub fn clear(&mut self) {
        for v in [
            &mut self.inequality,
            &mut self.equality,
            &mut self.slack_lower,
            &mut self.slack_upper,
            &mut self.lower,
            &mut self.upper,
        ] {
            // On the slice: nalgebra's `fill` walks an iterator, not a memset.
            v.as_mut_slice().fill(0.0);
        }
    }
}

/// A solve's result, sized once per tableau structure and reused every cycle.
#[derive(Debug, Clone, Default)]
pub struct Solution {
    /// The outcome.
    pub status: Status,
    /// Joint increments, `n`; zero unless [`Status::has_step`].
    pub x: DVector<f64>,
    /// Slack values, `ns`; zero unless [`Status::has_step`].
    pub s: DVector<f64>,
    /// `||Cx x - d||^2 + ||Cs s||^2` at the returned `(x, s)`.
    pub objective: f64,
    /// Active-set changes (dense) or interior-point iterations (clarabel).
    pub iterations: usize,
    /// Multipliers at the optimum; zero otherwise.
    pub multipliers: Multipliers,
    /// When infeasible: rows that cannot hold together, where the backend can
    /// tell; when recovering: the rows relaxed.
    pub conflict: Vec<Row>,
}

impl Solution {
    /// A solution sized for `n` joints, `ns` slacks, `mi` inequalities and `me` equalities.
    pub fn new(n: usize, ns: usize, mi: usize, me: usize) -> Self {
        let mut s = Self::default();
        s.resize(n, ns, mi, me);
        s
    }

    /// Resizes every vector (allocates only when a size changes).
    pub fn resize(&mut self, n: usize, ns: usize, mi: usize, me: usize) {
        fn fit(v: &mut DVector<f64>, len: usize) {
            if v.len() != len {
                super::storage::relen(v, len, 0.0);
            }
        }
        fit(&mut self.x, n);
        fit(&mut self.s, ns);
        fit(&mut self.multipliers.inequality, mi);
        fit(&mut self.multipliers.equality, me);
        fit(&mut self.multipliers.slack_lower, ns);
        fit(&mut self.multipliers.slack_upper, ns);
        fit(&mut self.multipliers.lower, n);
        fit(&mut self.multipliers.upper, n);
        let rows = mi + me + 2 * (n + ns);
        self.conflict.clear();
        self.conflict.reserve(rows);
    }

    /// Sets the hold-still command `x = 0`, `s = 0` with `status`.
    pub fn hold_still(&mut self, status: Status) {
        self.status = status;
        self.x.as_mut_slice().fill(0.0);
        self.s.as_mut_slice().fill(0.0);
        self.multipliers.clear();
        self.objective = f64::NAN;
    }
}
