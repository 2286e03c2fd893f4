//! The tableau: every matrix and vector of one cycle's problem, and the seed's
//! index protocol that lets each fixture reserve and then fill its own rows.
//!
//! The problem held here is
//!
//! ```text
//! min_{x,s}  ||Cx x - d||^2 + ||Cs s||^2
//! s.t.       Ax x + As s <= b
//!            Ex x + Es s  = f
//!            Lx <= x <= Ux
//!            Ls <= s <= Us
//! ```
//!
//! with `x` the `n` joint increments and `s` the `ns` slack variables. The
//! joint bounds `Lx`, `Ux` are per variable (a row whose normal is a unit
//! vector, such as a joint limit, costs the solver no product); pieces tighten
//! them, so several fixtures bounding one joint combine to the tightest.
//!
//! A cycle runs the protocol twice: [`Tableau::reset_indices`], one
//! [`Tableau::reserve`] per fixture, [`Tableau::allocate`]; then
//! [`Tableau::reset_indices`] again and one [`Tableau::piece`] per fixture, in the
//! same order, each handing out that fixture's rows.

use super::priority::{Priority, RowLevels};
use super::status::Row;
use super::storage::{relen, reshape};
use nalgebra::{DMatrix, DMatrixViewMut, DVector, DVectorViewMut, Dim, Dyn, MatrixViewMut, U1};
use std::ops::Range;

/// The rows and slacks one fixture asks for in a cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Reservation {
    /// Rows of `Cx` and `d`.
    pub objective: usize,
    /// Rows of `Ax`, `As` and `b`.
    pub inequality: usize,
    /// Rows of `Ex`, `Es` and `f`.
    pub equality: usize,
    /// Slack variables (columns of `As`, `Es`, `Cs`; entries of `Ls`, `Us`).
    pub slacks: usize,
    /// Rows of `Cs`. [`Reservation::new`] gives one cost row per slack.
    pub slack_cost: usize,
}

impl Reservation {
    /// A reservation with one slack cost row per slack, as the seed's `ReserveSpace`.
    pub fn new(objective: usize, inequality: usize, equality: usize, slacks: usize) -> Self {
        Self {
            objective,
            inequality,
            equality,
            slacks,
            slack_cost: slacks,
        }
    }

    fn add(&mut self, other: Reservation) {
        self.objective += other.objective;
        self.inequality += other.inequality;
        self.equality += other.equality;
        self.slacks += other.slacks;
        self.slack_cost += other.slack_cost;
    }
}

/// The sizes of a whole tableau: `n` joint variables plus the summed reservations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Dims {
    /// Number of joint variables `x`.
    pub n: usize,
    /// Total rows and slacks.
    pub rows: Reservation,
}

impl Dims {
    /// Number of slack variables `ns`.
    pub fn ns(&self) -> usize {
        self.rows.slacks
    }
    /// Number of decision variables `n + ns`.
    pub fn variables(&self) -> usize {
        self.n + self.rows.slacks
    }
}

/// All blocks of one cycle's problem, sized by [`Tableau::allocate`].
///
/// Matrices are column-major (`nalgebra`); every block has exactly the rows the
/// reservations asked for, and `As`, `Es`, `Cs` have one column per slack.
#[derive(Debug, Clone)]
pub struct Tableau {
    n: usize,
    allocated: Reservation,
    cursor: Reservation,
    /// Pieces handed out since the last reset; the next piece's ordinal.
    pieces: usize,
    /// The piece that wrote each joint's tightest `[lower, upper]` bound in
    /// this fill pass (`NO_PIECE`: none).
    bound_owner: Vec<[usize; 2]>,
    generation: u64,
    /// The reservations since the last reset, with their levels.
    runs: Vec<(Reservation, Priority)>,
    /// The reservations of the allocated structure.
    allocated_runs: Vec<(Reservation, Priority)>,
    levels: RowLevels,
    /// Objective matrix on the joints, `objective x n`.
    pub cx: DMatrix<f64>,
    /// Objective target, `objective`.
    pub d: DVector<f64>,
    /// Slack cost matrix, `slack_cost x ns`.
    pub cs: DMatrix<f64>,
    /// Inequality matrix on the joints, `inequality x n`.
    pub ax: DMatrix<f64>,
    /// Inequality matrix on the slacks, `inequality x ns`.
    pub as_: DMatrix<f64>,
    /// Inequality bounds, `inequality`.
    pub b: DVector<f64>,
    /// Equality matrix on the joints, `equality x n`.
    pub ex: DMatrix<f64>,
    /// Equality matrix on the slacks, `equality x ns`.
    pub es: DMatrix<f64>,
    /// Equality right-hand side, `equality`.
    pub f: DVector<f64>,
    /// Slack lower limits, `ns`; `-inf` for none.
    pub ls: DVector<f64>,
    /// Slack upper limits, `ns`; `+inf` for none.
    pub us: DVector<f64>,
    /// Joint lower bounds, `n`; `-inf` for none.
    pub lx: DVector<f64>,
    /// Joint upper bounds, `n`; `+inf` for none.
    pub ux: DVector<f64>,
}

/// One fixture's piece of the tableau: its own rows, handed out as mutable
/// views on demand (`piece.cx()`, `piece.b()`, ...).
///
/// Every view comes zeroed (slack limits come as `-inf .. +inf`): the first piece
/// after [`Tableau::reset_indices`] clears the whole tableau, so a fixture writes
/// only its non-zero entries. `as_`, `es` and `cs` span all slack columns:
/// a fixture coupling into a shared slack group writes the group's columns, which
/// it addresses by slack index (see [`PieceOffsets::slack`]).
///
/// The views are made when asked for, not when the piece is: a fixture
/// touches two or three of the thirteen blocks, and making all of them up
/// front was about 600 instructions of a 7-joint cycle of four pieces.
/// A view borrows the piece; take one at a time, or a block's views
/// together ([`objective`](Self::objective), [`inequality`](Self::inequality),
/// [`equality`](Self::equality)).
#[derive(Debug)]
pub struct Piece<'a> {
    table: &'a mut Tableau,
    /// Where this piece sits in the tableau.
    pub offsets: PieceOffsets,
    bound_room: f64,
}

/// No piece has written this bound.
const NO_PIECE: usize = usize::MAX;

/// The first row (or slack) of each block a piece covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PieceOffsets {
    /// Index of the piece's first objective row.
    pub objective: usize,
    /// Index of the piece's first inequality row.
    pub inequality: usize,
    /// Index of the piece's first equality row.
    pub equality: usize,
    /// Index of the piece's first own slack.
    pub slacks: usize,
    /// Index of the piece's first slack cost row.
    pub slack_cost: usize,
    /// The sizes that were asked for.
    pub size: Reservation,
    /// The piece's place in its fill pass (0 for the first), by which the
    /// tableau knows who wrote a joint bound ([`Tableau::bound_owner`]).
    pub piece: usize,
}

impl PieceOffsets {
    /// Column index (in `As`, `Es`, `Cs`) of the piece's own slack `k`.
    pub fn slack(&self, k: usize) -> usize {
        self.slacks + k
    }
    /// The range of the piece's own slack columns.
    pub fn slacks(&self) -> Range<usize> {
        self.slacks..self.slacks + self.size.slacks
    }
}

/// Why the tableau refused a [`Tableau::piece`] call.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum PieceError {
    /// The pieces handed out would exceed what was reserved before `allocate`.
    #[error(
        "piece exceeds the allocated tableau (asked {asked:?} at {at:?}, allocated {allocated:?}); reserve the same sizes before allocate()"
    )]
    Overrun {
        /// The piece asked for.
        asked: Reservation,
        /// Where the cursor stood.
        at: Reservation,
        /// The allocated totals.
        allocated: Reservation,
    },
    /// A tableau over a different number of joint variables was given.
    #[error("tableau has {found} joint variables, this one {expected}")]
    Columns {
        /// This tableau's `n`.
        expected: usize,
        /// The other tableau's `n`.
        found: usize,
    },
}

impl Tableau {
    /// An empty tableau over `n` joint variables.
    pub fn new(n: usize) -> Self {
        let z = |r, c| DMatrix::zeros(r, c);
        Self {
            n,
            allocated: Reservation::default(),
            cursor: Reservation::default(),
            pieces: 0,
            bound_owner: vec![[NO_PIECE; 2]; n],
            generation: 0,
            runs: Vec::new(),
            allocated_runs: Vec::new(),
            levels: RowLevels::default(),
            cx: z(0, n),
            d: DVector::zeros(0),
            cs: z(0, 0),
            ax: z(0, n),
            as_: z(0, 0),
            b: DVector::zeros(0),
            ex: z(0, n),
            es: z(0, 0),
            f: DVector::zeros(0),
            ls: DVector::zeros(0),
            us: DVector::zeros(0),
            lx: DVector::from_element(n, f64::NEG_INFINITY),
            ux: DVector::from_element(n, f64::INFINITY),
        }
    }

    /// Number of joint variables.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The allocated sizes.
    pub fn dims(&self) -> Dims {
        Dims {
            n: self.n,
            rows: self.allocated,
        }
    }

    /// Increases each time [`Tableau::allocate`] actually changes a size; solvers
    /// compare it to know when to resize their workspace.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Sets every index back to zero (the seed's `ResetIndices`).
    pub fn reset_indices(&mut self) {
        self.cursor = Reservation::default();
        self.pieces = 0;
        self.runs.clear();
    }

    /// The piece ([`PieceOffsets::piece`]) that wrote the bound of
    /// [`Row::Lower`] or [`Row::Upper`] `i` in the last fill pass: with
    /// several on one joint, the tightest. `None` for other rows and for
    /// bounds no piece wrote.
    pub fn bound_owner(&self, row: Row) -> Option<usize> {
        let (i, side) = match row {
            Row::Lower(i) => (i, 0),
            Row::Upper(i) => (i, 1),
            _ => return None,
        };
        let owner = self.bound_owner.get(i)?[side];
        (owner != NO_PIECE).then_some(owner)
    }

    /// Advances the indices by one fixture's needs (the seed's `ReserveSpace`),
    /// its rows at the [default](Priority::default) levels.
    pub fn reserve(&mut self, size: Reservation) {
        self.reserve_with(size, Priority::default());
    }

    /// Advances the indices by one fixture's needs, its rows at `priority`'s
    /// levels (see [`priority`](super::priority)).
    pub fn reserve_with(&mut self, size: Reservation, priority: Priority) {
        self.cursor.add(size);
        self.runs.push((size, priority));
    }

    /// The reservations of the allocated structure, in order, with their levels.
    pub fn allocated_runs(&self) -> &[(Reservation, Priority)] {
        &self.allocated_runs
    }

    /// The level of every row, as of the last [`Tableau::allocate`].
    pub fn levels(&self) -> &RowLevels {
        &self.levels
    }

    /// The sizes reserved since the last [`Tableau::reset_indices`].
    pub fn reserved(&self) -> Reservation {
        self.cursor
    }

    /// Resizes every block to the reserved indices. Does nothing, and allocates
    /// nothing, when the sizes are those of the previous call; a resize within
    /// sizes the tableau has had before reuses their memory.
    ///
    /// Returns `true` when a size or a level changed.
    pub fn allocate(&mut self) -> bool {
        if self.cursor == self.allocated && self.runs == self.allocated_runs {
            return false;
        }
        if self.runs != self.allocated_runs {
            self.levels.rebuild(&self.runs);
            self.allocated_runs.clone_from(&self.runs);
        }
        let (n, r) = (self.n, self.cursor);
        reshape(&mut self.cx, r.objective, n, 0.0);
        relen(&mut self.d, r.objective, 0.0);
        reshape(&mut self.cs, r.slack_cost, r.slacks, 0.0);
        reshape(&mut self.ax, r.inequality, n, 0.0);
        reshape(&mut self.as_, r.inequality, r.slacks, 0.0);
        relen(&mut self.b, r.inequality, 0.0);
        reshape(&mut self.ex, r.equality, n, 0.0);
        reshape(&mut self.es, r.equality, r.slacks, 0.0);
        relen(&mut self.f, r.equality, 0.0);
        relen(&mut self.ls, r.slacks, f64::NEG_INFINITY);
        relen(&mut self.us, r.slacks, f64::INFINITY);
        self.allocated = r;
        self.generation += 1;
        true
    }

    /// The joint bounds that piece `piece` ([`PieceOffsets::piece`]) wrote in
    /// the last fill pass, the tightest on their joints, in the rows' `<=`
    /// form: `(Row::Upper(i), Ux_i)` for `x_i <= Ux_i`, `(Row::Lower(i), -Lx_i)`
    /// for `-x_i <= -Lx_i`.
    pub fn bounds_of(&self, piece: usize) -> impl Iterator<Item = (Row, f64)> + '_ {
        let owners = self.bound_owner.iter().enumerate();
        owners.flat_map(move |(i, &[lower, upper])| {
            let up = (upper == piece).then(|| (Row::Upper(i), self.ux[i]));
            let lo = (lower == piece).then(|| (Row::Lower(i), -self.lx[i]));
            up.into_iter().chain(lo)
        })
    }

    /// Hands out the next piece of `size` (the seed's `SetRefs`), zeroed, and
    /// advances the indices.
    #[inline]
    pub fn piece(&mut self, size: Reservation) -> Result<Piece<'_>, PieceError> {
        let at = self.cursor;
        let mut end = at;
        end.add(size);
        let a = self.allocated;
        if end.objective > a.objective
            || end.inequality > a.inequality
            || end.equality > a.equality
            || end.slacks > a.slacks
            || end.slack_cost > a.slack_cost
        {
            return Err(PieceError::Overrun {
                asked: size,
                at,
                allocated: a,
            });
        }
        if self.pieces == 0 {
            // The first piece of a fill pass clears the whole tableau in one
            // contiguous sweep; later pieces then find their rows zeroed.
            self.clear();
        }
        let piece = self.pieces;
        self.pieces += 1;
        self.cursor = end;
        Ok(Piece {
            table: self,
            offsets: PieceOffsets {
                objective: at.objective,
                inequality: at.inequality,
                equality: at.equality,
                slacks: at.slacks,
                slack_cost: at.slack_cost,
                size,
                piece,
            },
            bound_room: f64::INFINITY,
        })
    }

    /// Fills the whole tableau with a copy of `src`, which has its sizes, as
    /// the one piece of a fill pass. Every entry is written, so the zeroing that
    /// [`piece`](Self::piece) does first is skipped (61 KB per `large` cycle).
    pub fn assign(&mut self, src: &Tableau) -> Result<(), PieceError> {
        let size = src.dims().rows;
        if self.pieces != 0 || self.dims() != src.dims() {
            return self.piece(size).map(|mut p| p.copy_rows_from(src));
        }
        for (to, from) in [
            (self.cx.as_mut_slice(), src.cx.as_slice()),
            (self.cs.as_mut_slice(), src.cs.as_slice()),
            (self.ax.as_mut_slice(), src.ax.as_slice()),
            (self.as_.as_mut_slice(), src.as_.as_slice()),
            (self.ex.as_mut_slice(), src.ex.as_slice()),
            (self.es.as_mut_slice(), src.es.as_slice()),
            (self.d.as_mut_slice(), src.d.as_slice()),
            (self.b.as_mut_slice(), src.b.as_slice()),
            (self.f.as_mut_slice(), src.f.as_slice()),
            (self.ls.as_mut_slice(), src.ls.as_slice()),
            (self.us.as_mut_slice(), src.us.as_slice()),
            (self.lx.as_mut_slice(), src.lx.as_slice()),
            (self.ux.as_mut_slice(), src.ux.as_slice()),
        ] {
            to.copy_from_slice(from);
        }
        let finite = |v: f64| if v.is_finite() { 0 } else { NO_PIECE };
        for (owner, (&lo, &up)) in self.bound_owner.iter_mut().zip(src.lx.iter().zip(&src.ux)) {
            *owner = [finite(lo), finite(up)];
        }
        self.pieces = 1;
        self.cursor = size;
        Ok(())
    }

    #[inline(never)]
    fn clear(&mut self) {
        for m in [
            &mut self.cx,
            &mut self.cs,
            &mut self.ax,
            &mut self.as_,
            &mut self.ex,
            &mut self.es,
        ] {
            m.as_mut_slice().fill(0.0);
        }
        for v in [&mut self.d, &mut self.b, &mut self.f] {
            v.as_mut_slice().fill(0.0);
        }
        self.ls.as_mut_slice().fill(f64::NEG_INFINITY);
        self.us.as_mut_slice().fill(f64::INFINITY);
        self.lx.as_mut_slice().fill(f64::NEG_INFINITY);
        self.ux.as_mut_slice().fill(f64::INFINITY);
        self.bound_owner.fill([NO_PIECE; 2]);
    }
}

impl Piece<'_> {
    /// Rows of `Cx` (`objective x n`).
    #[inline]
    pub fn cx(&mut self) -> DMatrixViewMut<'_, f64> {
        let o = self.offsets;
        self.table.cx.rows_mut(o.objective, o.size.objective)
    }
    /// Rows of `d`.
    #[inline]
    pub fn d(&mut self) -> DVectorViewMut<'_, f64> {
        let o = self.offsets;
        self.table.d.rows_mut(o.objective, o.size.objective)
    }
    /// Rows of `Cs` (`slack_cost x ns`, all slack columns).
    #[inline]
    pub fn cs(&mut self) -> DMatrixViewMut<'_, f64> {
        let o = self.offsets;
        self.table.cs.rows_mut(o.slack_cost, o.size.slack_cost)
    }
    /// Rows of `Ax` (`inequality x n`).
    #[inline]
    pub fn ax(&mut self) -> DMatrixViewMut<'_, f64> {
        let o = self.offsets;
        self.table.ax.rows_mut(o.inequality, o.size.inequality)
    }
    /// Rows of `As` (`inequality x ns`, all slack columns).
    #[inline]
    pub fn as_(&mut self) -> DMatrixViewMut<'_, f64> {
        let o = self.offsets;
        self.table.as_.rows_mut(o.inequality, o.size.inequality)
    }
    /// Rows of `b`.
    #[inline]
    pub fn b(&mut self) -> DVectorViewMut<'_, f64> {
        let o = self.offsets;
        self.table.b.rows_mut(o.inequality, o.size.inequality)
    }
    /// Rows of `Ex` (`equality x n`).
    #[inline]
    pub fn ex(&mut self) -> DMatrixViewMut<'_, f64> {
        let o = self.offsets;
        self.table.ex.rows_mut(o.equality, o.size.equality)
    }
    /// Rows of `Es` (`equality x ns`, all slack columns).
    #[inline]
    pub fn es(&mut self) -> DMatrixViewMut<'_, f64> {
        let o = self.offsets;
        self.table.es.rows_mut(o.equality, o.size.equality)
    }
    /// Rows of `f`.
    #[inline]
    pub fn f(&mut self) -> DVectorViewMut<'_, f64> {
        let o = self.offsets;
        self.table.f.rows_mut(o.equality, o.size.equality)
    }
    /// Lower limits of this piece's own slacks.
    #[inline]
    pub fn ls(&mut self) -> DVectorViewMut<'_, f64> {
        let o = self.offsets;
        self.table.ls.rows_mut(o.slacks, o.size.slacks)
    }
    /// Upper limits of this piece's own slacks.
    #[inline]
    pub fn us(&mut self) -> DVectorViewMut<'_, f64> {
        let o = self.offsets;
        self.table.us.rows_mut(o.slacks, o.size.slacks)
    }
    /// The joint lower bounds, all `n`, shared by every piece: tighten them
    /// with [`bound_below`](Self::bound_below), which also records who
    /// wrote them.
    #[inline]
    pub fn lx(&mut self) -> DVectorViewMut<'_, f64> {
        self.table.lx.rows_mut(0, self.table.n)
    }
    /// The joint upper bounds, all `n`: tighten them with
    /// [`bound_above`](Self::bound_above).
    #[inline]
    pub fn ux(&mut self) -> DVectorViewMut<'_, f64> {
        self.table.ux.rows_mut(0, self.table.n)
    }

    /// The objective rows `(Cx, d)` together.
    pub fn objective(&mut self) -> (DMatrixViewMut<'_, f64>, DVectorViewMut<'_, f64>) {
        let (o, t) = (self.offsets, &mut *self.table);
        let r = (o.objective, o.size.objective);
        (t.cx.rows_mut(r.0, r.1), t.d.rows_mut(r.0, r.1))
    }
    /// The inequality rows `(Ax, As, b)` together.
    pub fn inequality(&mut self) -> ConstraintRows<'_> {
        let (o, t) = (self.offsets, &mut *self.table);
        let rows = (o.inequality, o.size.inequality);
        constraint_rows(&mut t.ax, &mut t.as_, &mut t.b, rows)
    }
    /// The equality rows `(Ex, Es, f)` together.
    pub fn equality(&mut self) -> ConstraintRows<'_> {
        let (o, t) = (self.offsets, &mut *self.table);
        let rows = (o.equality, o.size.equality);
        constraint_rows(&mut t.ex, &mut t.es, &mut t.f, rows)
    }

    /// `x_i >= lower`, combined with the bounds already written: the larger
    /// lower bound holds (a NaN is kept, for validation to refuse).
    #[inline]
    pub fn bound_below(&mut self, i: usize, lower: f64) {
        self.bound_room = self.bound_room.min(-lower);
        let t = &mut *self.table;
        let slot = &mut t.lx.as_mut_slice()[i];
        if lower.is_nan() || lower > *slot {
            *slot = lower;
            t.bound_owner[i][0] = self.offsets.piece;
        }
    }

    /// `x_i <= upper`, combined with the bounds already written: the smaller
    /// upper bound holds (a NaN is kept, for validation to refuse).
    #[inline]
    pub fn bound_above(&mut self, i: usize, upper: f64) {
        self.bound_room = self.bound_room.min(upper);
        let t = &mut *self.table;
        let slot = &mut t.ux.as_mut_slice()[i];
        if upper.is_nan() || upper < *slot {
            *slot = upper;
            t.bound_owner[i][1] = self.offsets.piece;
        }
    }

    /// The smallest room of the joint bounds this piece asked for, tightest
    /// or not, in the rows' `<=` form (`upper` for `x_i <= upper`, `-lower`
    /// for `x_i >= lower`; negative: already outside); `+inf` for none.
    pub fn bound_room(&self) -> f64 {
        self.bound_room
    }

    /// Copies another tableau's rows `[offsets, offsets + size)` into this
    /// piece, and tightens the joint bounds by its bounds.
    pub fn copy_rows_from(&mut self, src: &Tableau) {
        for i in 0..self.table.n.min(src.lx.len()) {
            self.bound_below(i, src.lx[i]);
            self.bound_above(i, src.ux[i]);
        }
        let o = self.offsets;
        let (m, v) = (matrix_rows, vector_rows);
        copy_rows(&mut self.cx(), m(&src.cx), o.objective);
        copy_rows(&mut self.d(), v(&src.d), o.objective);
        copy_rows(&mut self.cs(), m(&src.cs), o.slack_cost);
        copy_rows(&mut self.ax(), m(&src.ax), o.inequality);
        copy_rows(&mut self.as_(), m(&src.as_), o.inequality);
        copy_rows(&mut self.b(), v(&src.b), o.inequality);
        copy_rows(&mut self.ex(), m(&src.ex), o.equality);
        copy_rows(&mut self.es(), m(&src.es), o.equality);
        copy_rows(&mut self.f(), v(&src.f), o.equality);
        copy_rows(&mut self.ls(), v(&src.ls), o.slacks);
        copy_rows(&mut self.us(), v(&src.us), o.slacks);
    }
}

/// A piece's rows of a constraint block: the joints' matrix, the slacks'
/// matrix and the right-hand side.
pub type ConstraintRows<'a> = (
    DMatrixViewMut<'a, f64>,
    DMatrixViewMut<'a, f64>,
    DVectorViewMut<'a, f64>,
);

/// Rows `at..at + size` of a constraint block `(x, s, rhs)`.
fn constraint_rows<'a>(
    x: &'a mut DMatrix<f64>,
    s: &'a mut DMatrix<f64>,
    rhs: &'a mut DVector<f64>,
    (at, size): (usize, usize),
) -> ConstraintRows<'a> {
    (
        x.rows_mut(at, size),
        s.rows_mut(at, size),
        rhs.rows_mut(at, size),
    )
}

/// A matrix's entries, column-major, and its rows: a source of [`copy_rows`].
fn matrix_rows(m: &DMatrix<f64>) -> (&[f64], usize) {
    (m.as_slice(), m.nrows())
}

/// A vector's entries and its rows: a source of [`copy_rows`].
fn vector_rows(v: &DVector<f64>) -> (&[f64], usize) {
    (v.as_slice(), v.nrows())
}

/// Copies `dst.nrows()` rows of `src` from row `first` on, one contiguous column
/// segment at a time (element-wise view copies were a twentieth of a `large`
/// cycle).
fn copy_rows<C: Dim>(
    dst: &mut MatrixViewMut<'_, f64, Dyn, C, U1, Dyn>,
    (src, src_rows): (&[f64], usize),
    first: usize,
) {
    let rows = dst.nrows();
    for c in 0..dst.ncols() {
        let at = c * src_rows + first;
        dst.column_mut(c)
            .as_mut_slice()
            .copy_from_slice(&src[at..at + rows]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn allocate_only_resizes_when_sizes_change() {
        let mut t = Tableau::new(3);
        t.reset_indices();
        t.reserve(Reservation::new(2, 1, 0, 1));
        t.reserve(Reservation::new(1, 2, 1, 0));
        assert!(t.allocate());
        assert_eq!(t.cx.shape(), (3, 3));
        assert_eq!(t.as_.shape(), (3, 1));
        assert_eq!(t.ex.shape(), (1, 3));
        let g = t.generation();
        t.reset_indices();
        t.reserve(Reservation::new(2, 1, 0, 1));
        t.reserve(Reservation::new(1, 2, 1, 0));
        assert!(!t.allocate());
        assert_eq!(t.generation(), g);
    }

    /// A tableau of `size` whose every entry is `v` (bounds `-v`, `v`).
    fn uniform(size: Reservation, v: f64) -> Tableau {
        let mut t = Tableau::new(3);
        t.reserve(size);
        t.allocate();
        t.reset_indices();
        let mut p = t.piece(size).unwrap();
        p.cx().fill(v);
        p.cs().fill(v);
        p.ax().fill(v);
        p.as_().fill(v);
        p.ex().fill(v);
        p.es().fill(v);
        p.d().fill(v);
        p.b().fill(v);
        p.f().fill(v);
        p.us().fill(v);
        p.ls().fill(-v);
        t
    }

    #[test]
    fn assign_copies_every_block_and_completes_the_fill_pass() {
        let size = Reservation::new(2, 3, 1, 2);
        let src = uniform(size, 2.5);
        let mut t = uniform(size, -7.0);
        t.reset_indices();
        t.assign(&src).unwrap();
        assert_eq!(t.reserved(), size);
        assert_eq!(
            (&t.cx, &t.cs, &t.ax, &t.as_, &t.ex, &t.es),
            (&src.cx, &src.cs, &src.ax, &src.as_, &src.ex, &src.es)
        );
        assert_eq!((&t.d, &t.b, &t.f), (&src.d, &src.b, &src.f));
        assert_eq!((&t.ls, &t.us), (&src.ls, &src.us));
        // Other sizes go through a piece, which reports the overrun.
        let mut small = uniform(Reservation::new(1, 1, 0, 0), 1.0);
        small.reset_indices();
        assert!(matches!(
            small.assign(&src),
            Err(PieceError::Overrun { .. })
        ));
    }

    #[test]
    fn pieces_cover_consecutive_rows_and_may_couple_foreign_slacks() {
        let mut t = Tableau::new(2);
        let a = Reservation::new(1, 1, 0, 1);
        let b = Reservation::new(0, 2, 0, 0);
        t.reset_indices();
        t.reserve(a);
        t.reserve(b);
        t.allocate();
        t.reset_indices();
        let p = t.piece(a).unwrap();
        let own = p.offsets.slack(0);
        let mut q = t.piece(b).unwrap();
        assert_eq!(q.offsets.inequality, 1);
        q.as_()[(1, own)] = -1.0;
        q.b()[1] = 0.5;
        assert_eq!(t.as_[(2, 0)], -1.0);
        assert_eq!(t.b[2], 0.5);
        assert!(t.piece(Reservation::new(0, 1, 0, 0)).is_err());
    }

    #[test]
    fn pieces_come_zeroed() {
        let mut t = Tableau::new(2);
        let r = Reservation::new(1, 1, 0, 1);
        t.reset_indices();
        t.reserve(r);
        t.allocate();
        t.reset_indices();
        t.piece(r).unwrap().ax().fill(7.0);
        t.reset_indices();
        let mut p = t.piece(r).unwrap();
        assert_eq!(p.ax()[(0, 1)], 0.0);
        assert_eq!(p.ls()[0], f64::NEG_INFINITY);
    }

    #[test]
    fn a_piece_copies_exactly_its_rows_of_another_tableau() {
        let (a, b) = (Reservation::new(1, 2, 1, 1), Reservation::new(2, 1, 1, 1));
        let layout = |t: &mut Tableau| {
            t.reset_indices();
            t.reserve(a);
            t.reserve(b);
            t.allocate();
            t.reset_indices();
        };
        let mut src = Tableau::new(3);
        layout(&mut src);
        let mut value = 0.0;
        let mut next = || {
            value += 1.0;
            value
        };
        for m in [
            &mut src.cx,
            &mut src.cs,
            &mut src.ax,
            &mut src.as_,
            &mut src.ex,
            &mut src.es,
        ] {
            m.iter_mut().for_each(|v| *v = next());
        }
        for v in [&mut src.d, &mut src.b, &mut src.f, &mut src.ls, &mut src.us] {
            v.iter_mut().for_each(|x| *x = next());
        }
        let mut dst = Tableau::new(3);
        layout(&mut dst);
        dst.piece(a).unwrap();
        dst.piece(b).unwrap().copy_rows_from(&src);
        // Rows of `a` stay as handed out; rows of `b` are `src`'s.
        assert_eq!(dst.cx.row(0).iter().sum::<f64>(), 0.0);
        assert_eq!(dst.cx.rows(1, 2), src.cx.rows(1, 2));
        assert_eq!(dst.ax.rows(2, 1), src.ax.rows(2, 1));
        assert_eq!(dst.as_.rows(2, 1), src.as_.rows(2, 1));
        assert_eq!(dst.as_.row(0).iter().sum::<f64>(), 0.0);
        assert_eq!(dst.es.row(1), src.es.row(1));
        assert_eq!(dst.cs.row(1), src.cs.row(1));
        assert_eq!(dst.d.rows(1, 2), src.d.rows(1, 2));
        assert_eq!(dst.b[2], src.b[2]);
        assert_eq!(dst.f[1], src.f[1]);
        assert_eq!((dst.ls[1], dst.us[1]), (src.ls[1], src.us[1]));
        assert_eq!(dst.ls[0], f64::NEG_INFINITY);
    }
}
