//! Priority levels: which rows of the tableau give way to which.
//!
//! Every row has a level, a small integer; a smaller level is more important.
//! A piece's hard rows (inequalities and equalities) and its cost rows
//! (objective rows `Cx, d` and slack cost rows `Cs`) may sit at different
//! levels: by default a constraint's slack costs are traded off against the
//! objectives, as in a single-level problem. Slack limits `Ls <= s <= Us` are
//! not rows of a level: they always hold.
//!
//! The lexicographic problem solved over levels `l1 < l2 < ...` is, level by level,
//!
//! ```text
//! w_l* = argmin ||w||^2   s.t.  A_l z - w <= b_l,  E_l z - w = f_l,  every level above kept
//! then   min ||C_l z - d_l||^2   s.t.  A_l z <= b_l + w_l*,  E_l z = f_l + w_l*,  levels above kept
//! ```
//!
//! where a level above is kept by its relaxed hard rows and by its cost rows
//! held at their optimum, `C_k z = C_k z_k*` to within `1e-7 (1 + |C_k z_k*|)`
//! (Kanoun et al. 2011; Escande et al. 2014).

use super::tableau::Reservation;

/// The levels of one piece's rows. Smaller is more important.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Priority {
    /// Level of the piece's inequality and equality rows.
    pub constraints: u8,
    /// Level of the piece's objective rows and slack cost rows.
    pub costs: u8,
}

impl Priority {
    /// The default level of hardware limits (joint position and speed limits).
    pub const HARDWARE: u8 = 1;
    /// The default level of the other hard constraints.
    pub const CONSTRAINTS: u8 = 2;
    /// The default level of objectives and slack costs.
    pub const OBJECTIVES: u8 = 3;

    /// Every row of the piece at `level` (a fixture's `priority N`).
    pub const fn level(level: u8) -> Self {
        Self {
            constraints: level,
            costs: level,
        }
    }

    /// The default levels: hardware limits on top, then the other hard
    /// constraints, then every cost.
    pub const fn default_for(hardware: bool) -> Self {
        Self {
            constraints: if hardware {
                Self::HARDWARE
            } else {
                Self::CONSTRAINTS
            },
            costs: Self::OBJECTIVES,
        }
    }
}

impl Default for Priority {
    /// [`Priority::default_for`] a piece that is not a hardware limit.
    fn default() -> Self {
        Self::default_for(false)
    }
}

/// The level of every row of an allocated tableau, one vector per block.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RowLevels {
    /// Level of each objective row (`Cx`, `d`).
    pub objective: Vec<u8>,
    /// Level of each slack cost row (`Cs`).
    pub slack_cost: Vec<u8>,
    /// Level of each inequality row.
    pub inequality: Vec<u8>,
    /// Level of each equality row.
    pub equality: Vec<u8>,
    /// The distinct levels in use, most important first.
    pub distinct: Vec<u8>,
    /// Not [`RowLevels::single_solve`], computed once per structure (false,
    /// one solve, for a tableau never allocated).
    layered: bool,
}

impl RowLevels {
    /// The levels of the pieces reserved as `runs`, in order.
    pub(super) fn rebuild(&mut self, runs: &[(Reservation, Priority)]) {
        for v in [
            &mut self.objective,
            &mut self.slack_cost,
            &mut self.inequality,
            &mut self.equality,
        ] {
            v.clear();
        }
        for &(r, p) in runs {
            let extend = |v: &mut Vec<u8>, rows: usize, level: u8| {
                v.extend(std::iter::repeat_n(level, rows));
            };
            extend(&mut self.objective, r.objective, p.costs);
            extend(&mut self.slack_cost, r.slack_cost, p.costs);
            extend(&mut self.inequality, r.inequality, p.constraints);
            extend(&mut self.equality, r.equality, p.constraints);
        }
        self.distinct.clear();
        for v in [
            &self.objective,
            &self.slack_cost,
            &self.inequality,
            &self.equality,
        ] {
            self.distinct.extend_from_slice(v);
        }
        self.distinct.sort_unstable();
        self.distinct.dedup();
        self.layered = !self.compute_single();
    }

    /// Whether some hard row sits at `level`.
    pub fn has_hard(&self, level: u8) -> bool {
        self.inequality.contains(&level) || self.equality.contains(&level)
    }

    /// Whether some cost row sits at `level`.
    pub fn has_costs(&self, level: u8) -> bool {
        self.objective.contains(&level) || self.slack_cost.contains(&level)
    }

    /// Whether one solve of the whole tableau is the lexicographic optimum when
    /// it is feasible: every cost row at one level, no hard row below it.
    pub fn single_solve(&self) -> bool {
        !self.layered
    }

    fn compute_single(&self) -> bool {
        let costs = self.objective.iter().chain(&self.slack_cost);
        let (lo, hi) = costs.fold((u8::MAX, 0), |(lo, hi), &l| (lo.min(l), hi.max(l)));
        let hard = self.inequality.iter().chain(&self.equality);
        lo >= hi && hard.into_iter().all(|&l| l <= lo)
    }
}
