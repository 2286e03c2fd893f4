//! The Cholesky factor `H = R'R` of a diagonal block of the normal matrix.

use super::Block;
use super::products::{dot_if, dot4};

/// In-place Cholesky `H = R'R` of a symmetric positive definite block given by
/// its upper triangle; on success the upper triangle holds `R` (so `L = R'`).
/// Column-major storage keeps every inner product on contiguous columns.
/// `inv_diag[at + i]` receives `1 / R[i][i]`: multiplying by it instead of
/// dividing keeps the long division latency out of the dependent chain
/// (measured: the divisions were the hottest instructions of a `large` solve).
/// A right-looking form with rank-4 updates measured no faster on a 40 x 40
/// block and 5% slower on 7 x 7. Returns `false` when a pivot is not positive.
pub fn cholesky(h: &mut [f64], b: Block, inv_diag: &mut [f64]) -> bool {
    by_size!(
        b.size,
        cholesky_fixed(h, b, inv_diag),
        cholesky_general(h, b, inv_diag)
    )
}

fn cholesky_general(h: &mut [f64], b: Block, inv_diag: &mut [f64]) -> bool {
    let inv_diag = &mut inv_diag[b.at..b.at + b.size];
    for j in 0..b.size {
        let (done, rest) = h.split_at_mut(b.col(j));
        let col_j = &mut rest[..=j];
        let col = |i: usize, len: usize| &done[b.col(i)..b.col(i) + len];
        // R[i][j] = (H[i][j] - sum_{k<i} R[k][i] R[k][j]) / R[i][i], four rows
        // at a time: their sums over the rows k < i0 above the four are one
        // pass over R[..i0, j] (`dot4`), and the 4 x 4 triangle among them
        // follows by substitution. With a dot product per entry instead, a
        // `large` cycle (a 40 x 40 block) took 14k more instructions.
        let mut i0 = 0;
        while i0 + 4 <= j {
            let s = dot4([0, 1, 2, 3].map(|t| col(i0 + t, i0)), &col_j[..i0]);
            // R[i0 + u][i0 + t]
            let r = |u: usize, t: usize| done[b.col(i0 + t) + i0 + u];
            let h = &mut col_j[i0..i0 + 4];
            let inv = &inv_diag[i0..i0 + 4];
            let v0 = (h[0] - s[0]) * inv[0];
            let v1 = (h[1] - s[1] - r(0, 1) * v0) * inv[1];
            let v2 = (h[2] - s[2] - r(0, 2) * v0 - r(1, 2) * v1) * inv[2];
            let v3 = (h[3] - s[3] - r(0, 3) * v0 - r(1, 3) * v1 - r(2, 3) * v2) * inv[3];
            h.copy_from_slice(&[v0, v1, v2, v3]);
            i0 += 4;
        }
        // Blocks of 9 rows and more: the 256-bit kernel takes the long sums.
        for i in i0..j {
            let v = col_j[i] - dot_if(true, col(i, i), &col_j[..i]);
            col_j[i] = v * inv_diag[i];
        }
        let pivot = col_j[j] - dot_if(true, &col_j[..j], &col_j[..j]);
        if !pivot.is_finite() || pivot <= 0.0 {
            return false;
        }
        col_j[j] = pivot.sqrt();
        inv_diag[j] = 1.0 / col_j[j];
    }
    true
}

/// [`cholesky`] of a block of exactly `S` rows, on a copy in an array: every
/// loop has a length known at compile time and is straight-line code.
#[allow(
    clippy::needless_range_loop,
    reason = "indices over whole ranges are what unrolls (see below)"
)]
fn cholesky_fixed<const S: usize>(h: &mut [f64], b: Block, inv_diag: &mut [f64]) -> bool {
    let mut r = [[0.0; S]; S];
    for (j, rj) in r.iter_mut().enumerate() {
        let col = &h[b.col(j)..b.col(j) + S];
        rj[..=j].copy_from_slice(&col[..=j]);
    }
    let mut inv = [0.0; S];
    // Every loop runs over all of 0..S, with the triangle as a condition:
    // then LLVM unrolls them all into straight-line code (ranges ending at
    // `j` or `i` stayed loops: `cisst7` 13.86k -> 13.52k instructions per
    // cycle, and as much on `cisst7-traj` and `medium`).
    for j in 0..S {
        // R[i][j] = (H[i][j] - sum_{k<i} R[k][i] R[k][j]) / R[i][i]
        for i in 0..S {
            if i < j {
                let mut v = r[j][i];
                for k in 0..S {
                    if k < i {
                        v -= r[i][k] * r[j][k];
                    }
                }
                r[j][i] = v * inv[i];
            }
        }
        let mut pivot = r[j][j];
        for k in 0..S {
            if k < j {
                pivot -= r[j][k] * r[j][k];
            }
        }
        if !pivot.is_finite() || pivot <= 0.0 {
            return false;
        }
        r[j][j] = pivot.sqrt();
        inv[j] = 1.0 / r[j][j];
    }
    for (j, rj) in r.iter().enumerate() {
        h[b.col(j)..=b.col(j) + j].copy_from_slice(&rj[..=j]);
    }
    inv_diag[b.at..b.at + S].copy_from_slice(&inv);
    true
}
