//! Dense kernels on column-major `N x N` slices and their diagonal blocks: the
//! damped normal matrix, its Cholesky factor and the inverse `J = R^{-1} = L^{-T}`
//! that the dual active-set method starts from. None of them allocates.
//!
//! One file per kind of kernel: the normal matrix and the objective's
//! gradient (`gram`), the Cholesky factor (`cholesky`), triangular solves and
//! the inverse factor (`triangular`), and the products and updates of
//! vectors and columns that every step uses (`products`).

mod cholesky;
mod gram;
mod products;
mod triangular;

#[cfg(test)]
mod tests;

pub use cholesky::cholesky;
pub use gram::{gradient, gram_and_dots, gram_into};
pub use products::{
    axpy, axpy_if, axpy4, dot, dot_if, dot_ld, gemv_cols, gemv_cols_set, gemv_t, rank_one,
};
pub use triangular::{inverse_upper, solve_upper, solve_upper_t, solve_upper_t_cols};

// The kernels with twins (`wide_twin!`, beside their kernels) are wide
// loops over whole columns: `J'n`, the Householder update, the primal step
// `J_2 d_2`, `J = R^{-1}` and the Gram matrix by rows. Compiled for AVX2 as
// well the first four took `medium` from 55.8k to 54.8k instructions per
// cycle and `cisst7` from 15.13k to 14.78k. Twins of the triangular solves
// and the factor (chains of dependent steps) and of the Gram matrix as dot
// products measured within 1% either way, so those have none.

/// The objective's factorisation: `H = C'C + lambda I`, factorised as `H = R'R`
/// by `load` at the start of every solve (or, before a held trial, on first
/// need: see [`Factor`]), and what follows from it; `z0` only when
/// `z0_ready`.
#[derive(Debug, Clone, Default)]
pub(super) struct Objective {
    /// `H`, then in place its Cholesky factor `R` (upper triangle, `H = R'R`),
    /// `N x N` column-major.
    pub(super) chol: Vec<f64>,
    /// `1 / R[i][i]`.
    pub(super) inv_diag: Vec<f64>,
    /// `C'd`, then `g = R^{-T} C'd`, the unconstrained minimiser in whitened
    /// variables `w = R z` (the objective is `|R z - g|^2 / 2` plus a
    /// constant).
    pub(super) g: Vec<f64>,
    /// `z0 = R^{-1} g`, the unconstrained minimiser (`active.ld` entries, the
    /// padding zero), formed on first need.
    pub(super) z0: Vec<f64>,
    /// Whether `z0` holds this solve's minimiser.
    pub(super) z0_ready: bool,
    /// Whether `chol` and `g` hold `R` and `R^{-T} C'd`, or still `H`
    /// and `C'd` (`Pending`).
    pub(super) factor: Factor,
}

/// Where the objective's factorisation stands in a solve.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(super) enum Factor {
    /// `chol` holds `H`'s upper triangle, `g` holds `C'd`.
    #[default]
    Pending,
    /// `chol` holds `R`, `g` holds `R^{-T} C'd`.
    Done,
    /// A pivot was not positive: the solve holds still.
    Failed,
}

/// Rows of `J` for 5 to 8 variables (see `active_set::lanes`), and the
/// longest objective columns whose Gram products [`gram_into`] unrolls.
pub const SHORT: usize = 8;

/// A square diagonal block of a column-major `ld x ld` matrix: rows and columns
/// `at..at + size`. `H` is block diagonal (joints, slacks), so each block is
/// factorised on its own.
#[derive(Debug, Clone, Copy)]
pub struct Block {
    /// Leading dimension (rows) of the whole matrix.
    pub ld: usize,
    /// First row and column of the block.
    pub at: usize,
    /// Rows and columns of the block.
    pub size: usize,
}

impl Block {
    /// Index of the block's element `(0, j)`: local column `j` starts here.
    fn col(self, j: usize) -> usize {
        (self.at + j) * self.ld + self.at
    }
}
