//! One stage of the hierarchy: a single-level problem built from the tableau
//! for one level, solved by its own backend (so that each stage keeps its own
//! warm start from cycle to cycle).
//!
//! For level `l`, with `z = (x, s)` and `r` the relaxations of the levels above
//! (and of `l` itself in an optimising stage):
//!
//! ```text
//! relax stage:     min ||w||^2        s.t. A_k z <= b_k + r_k (k < l),  A_l z - w <= b_l,
//!                                          E_k z  = f_k + r_k (k < l),  E_l z - w  = f_l,
//!                                          |C_k z - C_k z_k*| <= e  (k < l, levels with costs)
//! optimise stage:  min ||C_l z - d_l||^2  s.t. A_k z <= b_k + r_k,  E_k z = f_k + r_k (k <= l),
//!                                          |C_k z - C_k z_k*| <= e  (k < l)
//! ```
//!
//! with `e = 1e-7 (1 + |C_k z_k*|)`, the band a kept cost may move in. Rows
//! keep the tableau's order within each block, so that an optimising stage
//! of the last level with nothing relaxed is the tableau itself, row for row.

use crate::optimizer::backend::Backend;
use crate::optimizer::priority::RowLevels;
use crate::optimizer::status::{Row, Solution};
use crate::optimizer::storage::refill;
use crate::optimizer::tableau::{Reservation, Tableau};
use nalgebra::DMatrix;

/// Half-width of the band a kept cost row may move in, relative to `1 + |v|`.
const KEPT: f64 = 1e-7;

/// Which problem a stage solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Pass {
    /// Least-squares violation of the level's hard rows.
    Relax,
    /// The level's costs, its hard rows relaxed by what the relax stage found.
    Optimise,
}

/// A stage's tableau, backend and solution, and where its rows come from.
pub(super) struct Stage {
    pub(super) pass: Pass,
    pub(super) level: u8,
    pub(super) tableau: Tableau,
    pub(super) backend: Box<dyn Backend>,
    pub(super) solution: Solution,
    /// Tableau inequality row of each stage inequality row (the rows that
    /// keep higher levels' costs come after them and map to nothing).
    pub(super) inequality: Vec<usize>,
    /// Tableau equality row of each stage equality row.
    pub(super) equality: Vec<usize>,

    size: Reservation,
    /// Whether the last solve ran this stage.
    pub(super) ran: bool,
}

impl std::fmt::Debug for Stage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Stage")
            .field("pass", &self.pass)
            .field("level", &self.level)
            .field("size", &self.size)
            .finish()
    }
}

/// What the stages share: the relaxations and the kept cost values.
#[derive(Debug, Clone, Default)]
pub(super) struct Kept {
    /// `r` of each tableau inequality row (0 unless relaxed).
    pub(super) inequality: Vec<f64>,
    /// `r` of each tableau equality row.
    pub(super) equality: Vec<f64>,
    /// `Cx_i x*` of each objective row of a solved level.
    pub(super) objective: Vec<f64>,
    /// `Cs_i s*` of each slack cost row of a solved level.
    pub(super) slack_cost: Vec<f64>,
}

impl Stage {
    /// An unbuilt stage around `backend`; [`Stage::build`] sizes it.
    pub(super) fn new(backend: Box<dyn Backend>) -> Self {
        Self {
            pass: Pass::Optimise,
            level: 0,
            tableau: Tableau::new(0),
            backend,
            solution: Solution::default(),
            inequality: Vec::new(),
            equality: Vec::new(),
            size: Reservation::default(),
            ran: false,
        }
    }

    /// Makes this the stage of `pass` for `level` of a tableau with these
    /// levels: its tableau, backend and solution are sized here, once per
    /// structure, reusing the memory of earlier structures.
    pub(super) fn build(&mut self, pass: Pass, level: u8, t: &Tableau, levels: &RowLevels) {
        let count = |v: &[u8], keep: &dyn Fn(u8) -> bool| v.iter().filter(|&&l| keep(l)).count();
        let above = |l: u8| l < level;
        let upto = |l: u8| l <= level;
        let at = |l: u8| l == level;
        let hard = count(&levels.inequality, &at) + count(&levels.equality, &at);
        let keep = count(&levels.objective, &above) + count(&levels.slack_cost, &above);
        let ns = t.dims().ns();
        let inequality = count(&levels.inequality, &upto) + 2 * keep;
        let equality = count(&levels.equality, &upto);
        self.size = match pass {
            Pass::Relax => Reservation {
                objective: 0,
                inequality,
                equality,
                slacks: ns + hard,
                slack_cost: hard,
            },
            Pass::Optimise => Reservation {
                objective: count(&levels.objective, &at),
                inequality,
                equality,
                slacks: ns,
                slack_cost: count(&levels.slack_cost, &at),
            },
        };
        (self.pass, self.level) = (pass, level);
        if self.tableau.n() != t.n() {
            self.tableau = Tableau::new(t.n());
        }
        self.tableau.reset_indices();
        self.tableau.reserve(self.size);
        self.tableau.allocate();
        self.backend.resize(self.tableau.dims());
        let r = self.tableau.dims().rows;
        self.solution
            .resize(t.n(), r.slacks, r.inequality, r.equality);
        let pick = |to: &mut Vec<usize>, v: &[u8]| {
            to.clear();
            to.extend((0..v.len()).filter(|&i| upto(v[i])));
        };
        pick(&mut self.inequality, &levels.inequality);
        pick(&mut self.equality, &levels.equality);
    }

    /// Writes this cycle's stage problem from `t` and solves it.
    pub(super) fn solve(&mut self, t: &Tableau, levels: &RowLevels, kept: &Kept) -> &Solution {
        self.fill(t, levels, kept);
        self.ran = true;
        let out = &mut self.solution;
        out.conflict.clear();
        out.iterations = 0;
        self.backend.solve(&self.tableau, out);
        out
    }

    fn fill(&mut self, t: &Tableau, levels: &RowLevels, kept: &Kept) {
        let (n, ns) = (t.n(), t.dims().ns());
        let level = self.level;
        let relax = self.pass == Pass::Relax;
        self.tableau.reset_indices();
        // Sized in `build`, so the piece is always there; it clears every block
        // and sets the limits to `-inf .. inf` (the violations' limits). The
        // blocks are then written whole, column by column.
        if self.tableau.piece(self.size).is_err() {
            return;
        }
        let p = &mut self.tableau;
        gather(&mut p.ax, &t.ax, &self.inequality, n);
        gather(&mut p.as_, &t.as_, &self.inequality, ns);
        gather(&mut p.ex, &t.ex, &self.equality, n);
        gather(&mut p.es, &t.es, &self.equality, ns);
        let mut w = ns;
        for (row, &i) in self.inequality.iter().enumerate() {
            p.b[row] = t.b[i] + kept.inequality[i];
            if relax && levels.inequality[i] == level {
                p.as_[(row, w)] = -1.0;
                p.cs[(w - ns, w)] = 1.0;
                w += 1;
            }
        }
        for (row, &i) in self.equality.iter().enumerate() {
            p.f[row] = t.f[i] + kept.equality[i];
            if relax && levels.equality[i] == level {
                p.es[(row, w)] = -1.0;
                p.cs[(w - ns, w)] = 1.0;
                w += 1;
            }
        }
        // Each kept cost row is a band of two inequalities, `|C_i z - v_i| <= e`,
        // rather than an equality: at a vertex where a kept row meets a bound
        // it duplicates (a slack held at 0 by `s >= 0` and by `Cs s = 0`), an
        // equality made the pair look contradictory to rounding.
        let mut row = self.inequality.len();
        for i in (0..levels.objective.len()).filter(|&i| levels.objective[i] < level) {
            let (v, e) = band(kept.objective[i]);
            for c in 0..n {
                (p.ax[(row, c)], p.ax[(row + 1, c)]) = (t.cx[(i, c)], -t.cx[(i, c)]);
            }
            (p.b[row], p.b[row + 1]) = (v + e, e - v);
            row += 2;
        }
        for i in (0..levels.slack_cost.len()).filter(|&i| levels.slack_cost[i] < level) {
            let (v, e) = band(kept.slack_cost[i]);
            for c in 0..ns {
                (p.as_[(row, c)], p.as_[(row + 1, c)]) = (t.cs[(i, c)], -t.cs[(i, c)]);
            }
            (p.b[row], p.b[row + 1]) = (v + e, e - v);
            row += 2;
        }
        p.ls.rows_mut(0, ns).copy_from(&t.ls);
        p.us.rows_mut(0, ns).copy_from(&t.us);
        // Joint bounds hold in every stage, like the hardware's limits.
        p.lx.copy_from(&t.lx);
        p.ux.copy_from(&t.ux);
        if relax {
            return;
        }
        for (row, i) in at(&levels.objective, level).enumerate() {
            for c in 0..n {
                p.cx[(row, c)] = t.cx[(i, c)];
            }
            p.d[row] = t.d[i];
        }
        for (row, i) in at(&levels.slack_cost, level).enumerate() {
            for c in 0..ns {
                p.cs[(row, c)] = t.cs[(i, c)];
            }
        }
    }

    /// The tableau row of a stage conflict row, if it is one (a kept cost row
    /// or a violation's limit is not).
    pub(super) fn tableau_row(&self, row: Row, ns: usize) -> Option<Row> {
        match row {
            Row::Inequality(i) => self.inequality.get(i).map(|&k| Row::Inequality(k)),
            Row::Equality(i) => self.equality.get(i).map(|&k| Row::Equality(k)),
            Row::SlackLower(j) if j < ns => Some(Row::SlackLower(j)),
            Row::SlackUpper(j) if j < ns => Some(Row::SlackUpper(j)),
            Row::Lower(i) => Some(Row::Lower(i)),
            Row::Upper(i) => Some(Row::Upper(i)),
            _ => None,
        }
    }
}

/// A kept cost `v` and its band's half-width.
fn band(v: f64) -> (f64, f64) {
    (v, KEPT * (1.0 + v.abs()))
}

/// Writes rows `rows` of `src`'s first `cols` columns into the first rows of
/// `dst`, column by column (both column-major).
fn gather(dst: &mut DMatrix<f64>, src: &DMatrix<f64>, rows: &[usize], cols: usize) {
    let (dr, sr) = (dst.nrows(), src.nrows());
    let (d, s) = (dst.as_mut_slice(), src.as_slice());
    let all = rows.len() == sr;
    for c in 0..cols {
        let to = &mut d[c * dr..c * dr + rows.len()];
        let from = &s[c * sr..(c + 1) * sr];
        if all {
            // Every row, in order (`rows` is `0..sr`).
            to.copy_from_slice(from);
        } else {
            for (x, &i) in to.iter_mut().zip(rows) {
                *x = from[i];
            }
        }
    }
}

/// The rows of a block whose level is `level`.
fn at(v: &[u8], level: u8) -> impl Iterator<Item = usize> + '_ {
    (0..v.len()).filter(move |&i| v[i] == level)
}

/// `v` zeroed at length `len`, reusing its capacity.
pub(super) fn zeroed(v: &mut Vec<f64>, len: usize) {
    refill(v, len, 0.0);
}

/// `m_i' v`: row `i` of `m` times `v`, without a temporary.
pub(super) fn row_dot(m: &DMatrix<f64>, i: usize, v: &[f64]) -> f64 {
    v.iter().enumerate().map(|(c, x)| m[(i, c)] * x).sum()
}

/// `a' z - b` of a hard tableau row at `z = (x, s)` (`s` the tableau's own
/// slacks): positive when the row is violated.
pub(super) fn residual(t: &Tableau, x: &[f64], s: &[f64], row: Row) -> f64 {
    match row {
        Row::Inequality(i) => row_dot(&t.ax, i, x) + row_dot(&t.as_, i, s) - t.b[i],
        Row::Equality(i) => row_dot(&t.ex, i, x) + row_dot(&t.es, i, s) - t.f[i],
        _ => 0.0,
    }
}
