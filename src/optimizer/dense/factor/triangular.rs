//! Triangular solves with the Cholesky factor `R` and the inverse factor
//! `J = R^{-1}` that the dual active-set method starts from.

use super::products::{axpy, axpy4, dot};
use super::{Block, SHORT};
use crate::optimizer::dense::simd;

wide_twin!(
    /// [`inverse_short`], compiled for AVX2 too.
    pub(super) fn inverse_sized = inverse_short(r: &[f64], b: Block, inv_diag: &[f64], j: &mut [f64])
);

/// Writes `J = R^{-1}` (upper triangular; `J = L^{-T}` for `L = R'`) into the
/// block of `j`, for the upper-triangular `R` in the same block of `r`, given
/// `inv_diag` from [`cholesky`]. `j` has leading dimension `ld_j` (`>= b.ld`,
/// padded for the 256-bit kernels); its block must be zero.
///
/// Column by column: `J[c][c] = 1 / R[c][c]` and
/// `J[..c, c] = -J[c][c] J[..c, ..c] R[..c, c]`, the product taken as a sum of
/// the finished columns of `J`, four at a time over their first `l + 4` rows
/// (independent sums instead of back substitution's chain of dependent steps;
/// 11% fewer instructions than summing the rows they share and then the three
/// short tails apart).
pub fn inverse_upper(r: &[f64], b: Block, inv_diag: &[f64], j: &mut [f64], ld_j: usize) {
    let jb = Block { ld: ld_j, ..b };
    if ld_j == SHORT {
        return inverse_sized::<SHORT>(r, b, inv_diag, j);
    }
    // Below 16 columns the sums are too short to pay for their set-up (7 x 7:
    // 5% more instructions per cisst7 cycle).
    if b.size < 16 {
        return by_size!(
            b.size,
            inverse_fixed(r, b, inv_diag, j, jb),
            inverse_by_substitution(r, b, inv_diag, j, jb)
        );
    }
    for c in 0..b.size {
        let (done, rest) = j.split_at_mut(jb.col(c));
        let out = &mut rest[..=c];
        let rc = &r[b.col(c)..b.col(c) + c];
        let col = |l: usize, len: usize| &done[jb.col(l)..jb.col(l) + len];
        let mut l = 0;
        while l + 4 <= c {
            // Columns l..l+4 of J vanish below row l+3 (J is upper triangular), so
            // one sum over rows ..l+4 takes all four, on whole 256-bit lanes.
            let a = [rc[l], rc[l + 1], rc[l + 2], rc[l + 3]];
            let x = [0, 1, 2, 3].map(|t| col(l + t, l + 4));
            if !simd::axpy4(a, x, &mut out[..l + 4]) {
                axpy4(a, x, &mut out[..l + 4]);
            }
            l += 4;
        }
        for (l, &coef) in rc.iter().enumerate().skip(l) {
            axpy(coef, col(l, l + 1), &mut out[..=l]);
        }
        let d = inv_diag[b.at + c];
        out[..c].iter_mut().for_each(|v| *v *= -d);
        out[c] = d;
    }
}

/// `x <- R^{-T} x` on the block's entries of `x`, for the upper-triangular `R` of
/// [`cholesky`] (forward substitution with `L = R'`, one dot per row on `R`'s
/// contiguous columns).
pub fn solve_upper_t(r: &[f64], b: Block, inv_diag: &[f64], x: &mut [f64]) {
    by_size!(
        b.size,
        solve_upper_t_fixed(r, b, inv_diag, x),
        solve_upper_t_general(r, b, inv_diag, x)
    );
}

fn solve_upper_t_fixed<const S: usize>(r: &[f64], b: Block, inv_diag: &[f64], x: &mut [f64]) {
    let Some((x, _)) = x[b.at..].split_first_chunk_mut::<S>() else {
        return;
    };
    let inv = &inv_diag[b.at..b.at + S];
    for i in 0..S {
        let col = &r[b.col(i)..b.col(i) + i];
        let mut v = x[i];
        for k in 0..i {
            v -= col[k] * x[k];
        }
        x[i] = v * inv[i];
    }
}

fn solve_upper_t_general(r: &[f64], b: Block, inv_diag: &[f64], x: &mut [f64]) {
    let x = &mut x[b.at..b.at + b.size];
    for i in 0..b.size {
        let col = &r[b.col(i)..b.col(i) + i];
        x[i] = (x[i] - dot(col, &x[..i])) * inv_diag[b.at + i];
    }
}

/// [`solve_upper_t`] on each column of the column-major `x` (columns of `ld`
/// entries), row by row across the columns: the columns' chains of dependent
/// steps interleave, and each row of `R` is set up once for all of them.
pub fn solve_upper_t_cols(r: &[f64], b: Block, inv_diag: &[f64], x: &mut [f64], ld: usize) {
    if (1..=8).contains(&b.size) {
        for col in x.chunks_exact_mut(ld) {
            solve_upper_t(r, b, inv_diag, col);
        }
        return;
    }
    for i in 0..b.size {
        let row = &r[b.col(i)..b.col(i) + i];
        let inv = inv_diag[b.at + i];
        for col in x.chunks_exact_mut(ld) {
            let xc = &mut col[b.at..b.at + i + 1];
            xc[i] = (xc[i] - dot(row, &xc[..i])) * inv;
        }
    }
}

/// `x <- R^{-1} x` on the block's entries of `x` (back substitution, one axpy
/// per column of `R`).
pub fn solve_upper(r: &[f64], b: Block, inv_diag: &[f64], x: &mut [f64]) {
    by_size!(
        b.size,
        solve_upper_fixed(r, b, inv_diag, x),
        solve_upper_general(r, b, inv_diag, x)
    );
}

fn solve_upper_fixed<const S: usize>(r: &[f64], b: Block, inv_diag: &[f64], x: &mut [f64]) {
    let Some((x, _)) = x[b.at..].split_first_chunk_mut::<S>() else {
        return;
    };
    let inv = &inv_diag[b.at..b.at + S];
    for i in (0..S).rev() {
        let v = x[i] * inv[i];
        x[i] = v;
        let col = &r[b.col(i)..b.col(i) + i];
        for k in 0..i {
            x[k] -= v * col[k];
        }
    }
}

fn solve_upper_general(r: &[f64], b: Block, inv_diag: &[f64], x: &mut [f64]) {
    let x = &mut x[b.at..b.at + b.size];
    for i in (0..b.size).rev() {
        let v = x[i] * inv_diag[b.at + i];
        x[i] = v;
        axpy(-v, &r[b.col(i)..b.col(i) + i], &mut x[..i]);
    }
}

/// [`inverse_upper`] for `J` of 8 rows (5 to 8 variables, see
/// `active_set::lanes`): `J R = I` gives, column by column,
/// `J[:, c] = (e_c - sum_{l<c} R[l][c] J[:, l]) / R[c][c]`, each term a whole
/// column of 8 entries. Columns of the other block vanish on this block's rows,
/// so whole columns are exact. A quarter of the instructions of the
/// substitution (`cisst7`).
#[inline(always)]
pub(super) fn inverse_short<const L: usize>(r: &[f64], b: Block, inv_diag: &[f64], j: &mut [f64]) {
    for c in b.at..b.at + b.size {
        let (done, rest) = j.split_at_mut(c * L);
        let (done, _) = done.as_chunks::<L>();
        let Some((out, _)) = rest.split_first_chunk_mut::<L>() else {
            return;
        };
        let mut col = [0.0; L];
        for (l, jl) in (b.at..c).zip(&done[b.at..]) {
            let a = r[c * b.ld + l];
            for (o, v) in col.iter_mut().zip(jl) {
                *o -= a * v;
            }
        }
        col[c] += 1.0;
        let d = inv_diag[c];
        for (o, v) in out.iter_mut().zip(col) {
            *o = v * d;
        }
    }
}

/// [`inverse_upper`] for a block of exactly `S` rows, as [`inverse_short`]
/// does it on whole columns, here of `S` entries in an array (`medium`'s
/// blocks of 7 joints and 3 slacks in columns of 10).
fn inverse_fixed<const S: usize>(r: &[f64], b: Block, inv_diag: &[f64], j: &mut [f64], jb: Block) {
    let mut inv = [[0.0; S]; S];
    // Whole ranges with the triangle as a condition, so that the loops
    // unroll (see `cholesky_fixed`).
    for c in 0..S {
        let rc = &r[b.col(c)..b.col(c) + S];
        let mut col = [0.0; S];
        for (l, (&a, jl)) in rc.iter().zip(&inv).enumerate() {
            if l < c {
                for (o, v) in col.iter_mut().zip(jl) {
                    *o -= a * v;
                }
            }
        }
        col[c] += 1.0;
        let d = inv_diag[b.at + c];
        for (o, v) in inv[c].iter_mut().zip(col) {
            *o = v * d;
        }
    }
    // Whole columns of the block: below the diagonal they are zeros.
    for (c, col) in inv.iter().enumerate() {
        j[jb.col(c)..jb.col(c) + S].copy_from_slice(col);
    }
}

/// [`inverse_upper`] by back substitution, one column of `J` (block `jb`) at a time.
fn inverse_by_substitution(r: &[f64], b: Block, inv_diag: &[f64], j: &mut [f64], jb: Block) {
    for c in 0..b.size {
        // Column c of R^{-1} solves R y = e_c; y vanishes below row c.
        let y = &mut j[jb.col(c)..=jb.col(c) + c];
        y[c] = 1.0;
        for k in (0..=c).rev() {
            let yk = y[k] * inv_diag[b.at + k];
            y[k] = yk;
            let rk = &r[b.col(k)..b.col(k) + k];
            for (yi, ri) in y[..k].iter_mut().zip(rk) {
                *yi -= yk * ri;
            }
        }
    }
}
