//! The control optimizer: the tableau, the seed's index protocol and the solver
//! backends. A purely numerical object that knows nothing about robots.
//!
//! ```text
//! min_{x,s}  ||Cx x - d||^2 + ||Cs s||^2
//! s.t.       Ax x + As s <= b
//!            Ex x + Es s  = f
//!            Ls <= s <= Us
//! ```
//!
//! # Example
//! The seed's known-answer problem: the answer is `x = (-1, 2)`, `s = 0.5`.
//! ```
//! use vfc::optimizer::{BackendKind, ControlOptimizer, Reservation};
//!
//! let mut opt = ControlOptimizer::new(2, BackendKind::Dense);
//! let size = Reservation::new(2, 2, 1, 1);
//! opt.reset_indices();
//! opt.reserve(size);
//! opt.allocate();
//! opt.reset_indices();
//! let mut p = opt.piece(size).unwrap();
//! p.cx()[(0, 0)] = 1.0; p.cx()[(1, 1)] = 1.0; p.d()[0] = 1.0; p.d()[1] = 2.0;
//! p.cs()[(0, 0)] = 2.0;
//! p.ax()[(0, 0)] = 1.0; p.ax()[(0, 1)] = 1.0; p.as_()[(0, 0)] = -1.0; p.b()[0] = 0.5;
//! p.ax()[(1, 1)] = -1.0;
//! p.ex()[(0, 1)] = 1.0; p.f()[0] = 2.0;
//! p.us()[0] = 1.0;
//! let sol = opt.solve();
//! assert!(sol.status.is_optimal());
//! assert!((sol.x[0] + 1.0).abs() < 1e-9 && (sol.x[1] - 2.0).abs() < 1e-9);
//! assert!((sol.s[0] - 0.5).abs() < 1e-9 && (sol.objective - 5.0).abs() < 1e-9);
//! ```

/// `$fixed::<S>(args)` for a size `S = 1..=8` (a block's rows, a column's
/// entries), whose loops then have lengths known at compile time and become
/// straight-line code; `$general` otherwise. For 7 joints the factor and the
/// triangular solves alone took `cisst7-traj` from 13.3k to 12.2k
/// instructions per cycle, spent before on short loops' set-up.
macro_rules! by_size {
    ($size:expr, $fixed:ident($($a:expr),*), $general:expr) => {
        match $size {
            1 => $fixed::<1>($($a),*),
            2 => $fixed::<2>($($a),*),
            3 => $fixed::<3>($($a),*),
            4 => $fixed::<4>($($a),*),
            5 => $fixed::<5>($($a),*),
            6 => $fixed::<6>($($a),*),
            7 => $fixed::<7>($($a),*),
            8 => $fixed::<8>($($a),*),
            _ => $general,
        }
    };
}

/// [`by_size!`] up to 16 (a column's entries): columns of a 9- to 16-row task
/// or of 9 to 16 variables (`medium`) are arrays too.
macro_rules! by_length {
    ($size:expr, $fixed:ident($($a:expr),*), $general:expr) => {
        match $size {
            9 => $fixed::<9>($($a),*),
            10 => $fixed::<10>($($a),*),
            11 => $fixed::<11>($($a),*),
            12 => $fixed::<12>($($a),*),
            13 => $fixed::<13>($($a),*),
            14 => $fixed::<14>($($a),*),
            15 => $fixed::<15>($($a),*),
            16 => $fixed::<16>($($a),*),
            size => by_size!(size, $fixed($($a),*), $general),
        }
    };
}

pub mod backend;
pub mod clarabel;
pub mod dense;
mod hierarchy;
pub mod priority;
pub mod problem;
pub mod status;
mod storage;
pub mod tableau;
pub mod validate;

pub use backend::{Backend, BackendKind, UnknownBackend};
pub use hierarchy::{Pass, StageView};
pub use priority::{Priority, RowLevels};
pub use status::{Block, Defect, Infeasibility, Malformed, Multipliers, Row, Solution, Status};
pub use tableau::{Dims, Piece, PieceError, PieceOffsets, Reservation, Tableau};

/// Relative Tikhonov damping shared by every backend.
pub const DAMPING: f64 = 1e-9;

/// The damping `lambda` both backends add to the objective as `lambda ||(x, s)||^2`:
///
/// ```text
/// lambda = DAMPING * trace(C'C) / (n + ns),   C = diag(Cx, Cs)   (1 when C = 0)
/// ```
///
/// A rank-deficient objective (6 task rows, 7 joints) has a whole affine set of
/// minimisers; the damping makes the problem strictly convex and picks, to within
/// `DAMPING` of the objective's own scale, the minimum-norm one among them. It
/// changes the objective by `lambda ||z||^2`, about `1e-9` of the mean squared
/// column norm of `C` times `||z||^2`, and it is invariant to scaling `C`.
pub fn damping(t: &Tableau) -> f64 {
    damping_for_trace(
        t.cx.norm_squared() + t.cs.norm_squared(),
        t.dims().variables(),
    )
}

/// [`damping`] from `trace(C'C)` and the number of variables.
pub fn damping_for_trace(trace: f64, variables: usize) -> f64 {
    if trace > 0.0 {
        DAMPING * trace / variables.max(1) as f64
    } else {
        1.0
    }
}

/// The tableau, a backend and the reusable solution: everything one control
/// cycle needs to go from fixtures to `dq` (the seed's `nmrControlOptimizer`).
pub struct ControlOptimizer {
    tableau: Tableau,
    backend: Box<dyn Backend>,
    solution: Solution,
    residual: nalgebra::DVector<f64>,
    hierarchy: hierarchy::Hierarchy,
    /// What a solve does when hard rows cannot all hold.
    pub on_conflict: OnConflict,
}

/// What a solve does when hard rows cannot all hold together.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum OnConflict {
    /// Hold still: [`Status::Infeasible`], `x = 0`, the conflicting rows named.
    #[default]
    HoldStill,
    /// Relax the least important level that cannot hold by its least-squares
    /// violation and carry on below it: [`Status::Recovering`] with the step
    /// back toward the allowed region (see [`priority`]).
    Recover,
}

impl std::fmt::Debug for ControlOptimizer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ControlOptimizer")
            .field("backend", &self.backend.name())
            .field("dims", &self.tableau.dims())
            .finish()
    }
}

impl ControlOptimizer {
    /// An optimizer over `n` joint variables with a backend of `kind`.
    pub fn new(n: usize, kind: BackendKind) -> Self {
        Self::with_backend(n, kind.build())
    }

    /// An optimizer over `n` joint variables with the given backend.
    pub fn with_backend(n: usize, backend: Box<dyn Backend>) -> Self {
        Self {
            tableau: Tableau::new(n),
            backend,
            solution: Solution::new(n, 0, 0, 0),
            residual: nalgebra::DVector::zeros(0),
            hierarchy: hierarchy::Hierarchy::default(),
            on_conflict: OnConflict::default(),
        }
    }

    /// The backend's name.
    pub fn backend_name(&self) -> &'static str {
        self.backend.name()
    }

    /// Sets every index back to zero.
    pub fn reset_indices(&mut self) {
        self.tableau.reset_indices();
    }

    /// Advances the indices by one fixture's needs, at the default levels.
    pub fn reserve(&mut self, size: Reservation) {
        self.tableau.reserve(size);
    }

    /// Advances the indices by one fixture's needs, its rows at `priority`.
    pub fn reserve_with(&mut self, size: Reservation, priority: Priority) {
        self.tableau.reserve_with(size, priority);
    }

    /// Resizes the tableau, the backend's workspace and the solution when the
    /// reserved sizes changed; otherwise does nothing. Returns whether they changed.
    pub fn allocate(&mut self) -> bool {
        if !self.tableau.allocate() {
            return false;
        }
        let dims = self.tableau.dims();
        self.backend.resize(dims);
        let r = dims.rows;
        self.solution
            .resize(dims.n, r.slacks, r.inequality, r.equality);
        storage::relen(&mut self.residual, r.objective.max(r.slack_cost), 0.0);
        true
    }

    /// Hands out the next fixture's piece, zeroed, and advances the indices.
    pub fn piece(&mut self, size: Reservation) -> Result<Piece<'_>, PieceError> {
        self.tableau.piece(size)
    }

    /// Replaces the tableau's contents with `src` (one piece covering all of it).
    /// Allocates only if `src` has other sizes than the current tableau.
    pub fn load(&mut self, src: &Tableau) -> Result<(), PieceError> {
        if src.n() != self.tableau.n() {
            return Err(PieceError::Columns {
                expected: self.tableau.n(),
                found: src.n(),
            });
        }
        self.reset_indices();
        for &(size, priority) in src.allocated_runs() {
            self.reserve_with(size, priority);
        }
        self.allocate();
        self.reset_indices();
        self.tableau.assign(src)
    }

    /// The tableau as filled so far.
    pub fn tableau(&self) -> &Tableau {
        &self.tableau
    }

    /// The last solution.
    pub fn solution(&self) -> &Solution {
        &self.solution
    }

    /// Checks the tableau and solves it. Malformed data, an empty tableau or a
    /// tableau whose pieces do not cover what was allocated never reach the
    /// backend; every status without [a step](Status::has_step) comes with
    /// `x = 0`, `s = 0`.
    ///
    /// A tableau whose rows sit at several [priority levels](priority) (costs at
    /// more than one level, or hard rows below costs) is solved level by
    /// level; otherwise in one solve, and only when that is infeasible and
    /// [`OnConflict::Recover`] is set, level by level for the recovery step.
    pub fn solve(&mut self) -> &Solution {
        self.solve_levels(false)
    }

    /// Solves level by level even where one solve would do (for a check of
    /// the hierarchy against the single solve: on a feasible single-level
    /// tableau both give the same answer).
    pub fn solve_by_levels(&mut self) -> &Solution {
        self.solve_levels(true)
    }

    fn solve_levels(&mut self, by_levels: bool) -> &Solution {
        let Self {
            tableau,
            backend,
            solution,
            residual,
            hierarchy,
            on_conflict,
        } = self;
        solution.conflict.clear();
        solution.iterations = 0;
        hierarchy.forget();
        // Only a single solve leaves the entries to the backend: the stages'
        // tableaux are built from this one's rows.
        let recovering = solution.status == Status::Recovering;
        let single = tableau.levels().single_solve() && !by_levels && !recovering;
        if !Self::checked(tableau, solution, single && backend.checks_entries()) {
            return solution;
        }
        let conflicts = match on_conflict {
            OnConflict::Recover => hierarchy::Conflicts::Recover,
            OnConflict::HoldStill => hierarchy::Conflicts::HoldStill,
        };
        // While recovering, the single solve would only find the conflict
        // again: the levels go first, and end in it once nothing is relaxed.
        if single {
            backend.solve(tableau, solution);
            if matches!(solution.status, Status::Infeasible(_))
                && *on_conflict == OnConflict::Recover
            {
                hierarchy.prepare(tableau, &|| backend.spawn());
                hierarchy.solve(tableau, conflicts, solution);
            }
        } else {
            hierarchy.prepare(tableau, &|| backend.spawn());
            hierarchy.solve(tableau, conflicts, solution);
        }
        solution.objective = validate::objective(tableau, &solution.x, &solution.s, residual);
        solution
    }

    /// The stages of the last solve when it went level by level (none when one
    /// solve did): each stage's problem and solution, most important first.
    pub fn stages(&self) -> impl Iterator<Item = StageView<'_>> {
        self.hierarchy.ran()
    }

    /// Solves the same tableau again with another backend (a fallback), which is
    /// resized to the tableau first.
    pub fn solve_with(&mut self, backend: &mut dyn Backend) -> &Solution {
        backend.resize(self.tableau.dims());
        Self::solve_into(
            &self.tableau,
            backend,
            &mut self.solution,
            &mut self.residual,
        )
    }

    /// Sets the hold-still command `x = 0`, `s = 0` with [`Status::Refused`], for a
    /// cycle refused before its tableau was filled.
    pub fn refuse(&mut self) -> &Solution {
        self.solution.conflict.clear();
        self.solution.iterations = 0;
        self.solution.hold_still(Status::Refused);
        &self.solution
    }

    /// Substitutes `x = factor x'` in every row: the joint columns of `Cx`, `Ax`
    /// and `Ex` are multiplied by `factor`, and the joint bounds divided by it
    /// (`factor > 0`). With `factor = dt`, rows and bounds written for joint
    /// increments hold for joint velocities.
    pub fn scale_joint_columns(&mut self, factor: f64) {
        let t = &mut self.tableau;
        for m in [&mut t.cx, &mut t.ax, &mut t.ex] {
            m.as_mut_slice().iter_mut().for_each(|v| *v *= factor);
        }
        for v in [&mut t.lx, &mut t.ux] {
            v.as_mut_slice().iter_mut().for_each(|v| *v /= factor);
        }
    }

    fn solve_into<'a>(
        t: &Tableau,
        backend: &mut dyn Backend,
        out: &'a mut Solution,
        residual: &mut nalgebra::DVector<f64>,
    ) -> &'a Solution {
        out.conflict.clear();
        out.iterations = 0;
        if Self::checked(t, out, backend.checks_entries()) {
            backend.solve(t, out);
        }
        out.objective = validate::objective(t, &out.x, &out.s, residual);
        out
    }

    /// Whether `t` may go to a backend; otherwise `out` holds still with
    /// [`Status::Malformed`], [`Status::Empty`] or an infeasibility. With
    /// `entries_later` the entries of the matrices and right-hand sides are
    /// left to the backend ([`Backend::checks_entries`]); a tableau refused
    /// for another reason is still searched for a bad entry first, which is
    /// reported before anything else, as without it.
    fn checked(t: &Tableau, out: &mut Solution, entries_later: bool) -> bool {
        if Self::refused(t, out, entries_later) {
            if entries_later && let Err(m) = validate::entries(t) {
                out.conflict.clear();
                out.hold_still(Status::Malformed(m));
            }
            return false;
        }
        true
    }

    /// [`checked`](Self::checked)'s tests in order; `true` when one refused
    /// `t` (and `out` says why).
    fn refused(t: &Tableau, out: &mut Solution, entries_later: bool) -> bool {
        let check = if entries_later {
            validate::check_limits(t)
        } else {
            validate::check(t)
        };
        if let Err(m) = check.and_then(|()| filled(t)) {
            out.hold_still(Status::Malformed(m));
            return true;
        }
        let r = t.dims().rows;
        let rows = r.objective + r.slack_cost + r.inequality + r.equality;
        let bounded = || {
            let bounds = [&t.ls, &t.us, &t.lx, &t.ux];
            bounds
                .iter()
                .any(|b| b.as_slice().iter().any(|v| v.is_finite()))
        };
        if t.dims().variables() == 0 || (rows == 0 && !bounded()) {
            out.hold_still(Status::Empty);
            return true;
        }
        if let Some(i) = validate::crossed_bound(t) {
            out.hold_still(Status::Infeasible(Infeasibility::Inequality));
            out.conflict.extend([Row::Lower(i), Row::Upper(i)]);
            return true;
        }
        false
    }
}

/// A solve after fewer pieces than were allocated would read stale rows.
fn filled(t: &Tableau) -> Result<(), Malformed> {
    let (at, want) = (t.reserved(), t.dims().rows);
    let blocks = [
        (Block::D, at.objective, want.objective),
        (Block::B, at.inequality, want.inequality),
        (Block::F, at.equality, want.equality),
        (Block::Us, at.slacks, want.slacks),
        (Block::Cs, at.slack_cost, want.slack_cost),
    ];
    match blocks.into_iter().find(|&(_, a, w)| a != w) {
        None => Ok(()),
        Some((block, found, expected)) => Err(Malformed {
            block,
            row: found,
            column: None,
            defect: Defect::Size { expected, found },
        }),
    }
}
