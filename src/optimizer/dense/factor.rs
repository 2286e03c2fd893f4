//! Dense kernels on column-major `N x N` slices and their diagonal blocks: the
//! damped normal matrix, its Cholesky factor and the inverse `J = R^{-1} = L^{-T}`
//! that the dual active-set method starts from. None of them allocates.

use super::simd;

// The kernels with twins are wide loops over whole columns: `J'n`, the
// Householder update, the primal step `J_2 d_2`, `J = R^{-1}` and the Gram
// matrix by rows. Compiled for AVX2 as well the first four took `medium`
// from 55.8k to 54.8k instructions per cycle and `cisst7` from 15.13k to
// 14.78k. Twins of the triangular solves and the factor (chains of
// dependent steps) and of the Gram matrix as dot products measured within
// 1% either way, so those have none.
wide_twin!(
    /// [`gemv_t_fixed`], compiled for AVX2 too.
    fn gemv_t_sized = gemv_t_fixed(j: &[f64], cols: usize, x: &[f64], out: &mut [f64])
);

wide_twin!(
    /// [`gram_by_rows`], compiled for AVX2 too.
    fn gram_by_rows_sized = gram_by_rows(h: &mut [f64], big_n: usize, at: usize, c: &[f64], d: &[f64], cd: &mut [f64])
);

wide_twin!(
    /// [`inverse_short`], compiled for AVX2 too.
    fn inverse_sized = inverse_short(r: &[f64], b: Block, inv_diag: &[f64], j: &mut [f64])
);

wide_twin!(
    /// [`gemv_cols_short`], compiled for AVX2 too.
    fn gemv_cols_sized = gemv_cols_short(m: &[f64], cols: std::ops::Range<usize>, coef: &[f64], out: &mut [f64])
);

wide_twin!(
    /// [`rank_one_fixed`], compiled for AVX2 too.
    fn rank_one_sized = rank_one_fixed(j: &mut [f64], step: &[f64], coef: &[f64])
);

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

/// Writes the upper triangle of `H = C'C` for a column-major `m x k` block `c`
/// into the square `N x N` matrix `h` at diagonal offset `at`.
pub fn gram_into(h: &mut [f64], big_n: usize, at: usize, c: &[f64], (m, k): (usize, usize)) {
    if m > 16 {
        return gram_into_by_four(h, big_n, at, c, m, k);
    }
    // Columns of at most 16 entries (a task of up to 16 rows) are arrays of
    // their length, so that each product is straight-line code: a third fewer
    // instructions per `cisst7` cycle's Gram matrix than padding them to 8.
    let c = &c[..m * k];
    by_length!(m, gram_short(h, big_n, at, c), {
        // No rows: C'C = 0.
        for j in 0..k {
            h[(at + j) * big_n + at..=(at + j) * big_n + at + j].fill(0.0);
        }
    })
}

/// `out[j] = c[:, j]' d` for the columns of the column-major `m x out.len()`
/// matrix `c` (the right-hand side `C'd` of the normal equations).
pub fn column_dots(c: &[f64], m: usize, d: &[f64], out: &mut [f64]) {
    by_length!(m, column_dots_short(c, d, out), {
        if m == 0 {
            out.fill(0.0);
        }
        for (o, col) in out.iter_mut().zip(c.chunks_exact(m.max(1))) {
            *o = dot(col, d);
        }
    });
}

/// [`column_dots`] for columns of exactly `M` entries.
fn column_dots_short<const M: usize>(c: &[f64], d: &[f64], out: &mut [f64]) {
    let (cols, _) = c.as_chunks::<M>();
    let Some((d, _)) = d.split_first_chunk::<M>() else {
        return;
    };
    for (o, col) in out.iter_mut().zip(cols) {
        *o = (0..M).map(|l| col[l] * d[l]).sum();
    }
}

/// [`gram_into`] for columns of exactly `M` entries.
fn gram_short<const M: usize>(h: &mut [f64], big_n: usize, at: usize, c: &[f64]) {
    let (cols, _) = c.as_chunks::<M>();
    if cols.len() <= SHORT {
        return gram_by_rows_sized::<M>(h, big_n, at, c, &[], &mut []);
    }
    for (j, cj) in cols.iter().enumerate() {
        let out = &mut h[(at + j) * big_n + at..(at + j) * big_n + at + j + 1];
        for (o, ci) in out.iter_mut().zip(cols) {
            *o = (0..M).map(|l| ci[l] * cj[l]).sum();
        }
    }
}

/// [`gram_short`] for at most 8 columns, as a sum of the rows' outer products:
/// `H = sum_l r_l r_l'` over the rows `r_l` of `C`, each padded to 8 entries.
/// Column `j` of `H` is then `sum_l C[l][j] r_l`, whole 4- or 8-entry
/// columns of a register-sized array updated at once, where the dot products
/// of the columns were serial sums of `M` terms each (`cisst7`'s 6 x 7 Jacobian:
/// 860 instructions a cycle). The same terms are added in the same order (`l`).
/// With `M` entries of `d` and a `cd` as long as the columns, also
/// `cd = C'd = sum_l d_l r_l` from the same rows.
#[inline(always)]
fn gram_by_rows<const M: usize>(
    h: &mut [f64],
    big_n: usize,
    at: usize,
    c: &[f64],
    d: &[f64],
    cd: &mut [f64],
) {
    let (cols, _) = c.as_chunks::<M>();
    let k = cols.len().min(SHORT);
    let mut rows = [[0.0; SHORT]; M];
    for (i, col) in cols[..k].iter().enumerate() {
        for (row, &v) in rows.iter_mut().zip(col) {
            row[i] = v;
        }
    }
    // The upper triangle only: columns 0..4 need their first 4 entries.
    let mut low = [[0.0; 4]; 4];
    let mut high = [[0.0; SHORT]; 4];
    for row in &rows {
        let (head, _) = row.split_first_chunk::<4>().unwrap_or((&[0.0; 4], &[]));
        for (g, &a) in low.iter_mut().zip(row) {
            for (gi, &v) in g.iter_mut().zip(head) {
                *gi += a * v;
            }
        }
        for (g, &a) in high.iter_mut().zip(&row[4..]) {
            for (gi, &v) in g.iter_mut().zip(row) {
                *gi += a * v;
            }
        }
    }
    for j in 0..k {
        let col = if j < 4 { &low[j][..] } else { &high[j - 4][..] };
        let out = (at + j) * big_n + at;
        h[out..=out + j].copy_from_slice(&col[..=j]);
    }
    if let (Some(d), Some(cd)) = (d.first_chunk::<M>(), cd.get_mut(..k)) {
        let mut acc = [0.0; SHORT];
        for (row, &dl) in rows.iter().zip(d) {
            for (a, &v) in acc.iter_mut().zip(row) {
                *a += dl * v;
            }
        }
        cd.copy_from_slice(&acc[..k]);
    }
}

/// [`gram_into`] at `at = 0` and [`column_dots`] `cd = C'd` (`cd` as long as
/// the columns): in one pass over the rows of `C` when there are at most 16
/// of at most 8 entries (the joint block of a 7-joint task), where the dots
/// were 150 more instructions of a `cisst7` cycle.
pub fn gram_and_dots(
    h: &mut [f64],
    big_n: usize,
    c: &[f64],
    (m, k): (usize, usize),
    d: &[f64],
    cd: &mut [f64],
) {
    if (1..=16).contains(&m) && k <= SHORT && d.len() >= m && cd.len() == k {
        let c = &c[..m * k];
        return by_length!(m, gram_by_rows_sized(h, big_n, 0, c, d, cd), {});
    }
    gram_into(h, big_n, 0, c, (m, k));
    column_dots(c, m, d, cd);
}

/// [`gram_into`] with four products per pass sharing the loads of a column.
fn gram_into_by_four(h: &mut [f64], big_n: usize, at: usize, c: &[f64], m: usize, k: usize) {
    let col = |i: usize| &c[i * m..(i + 1) * m];
    for j in 0..k {
        let out = &mut h[(at + j) * big_n + at..(at + j) * big_n + at + j + 1];
        // Column j of the triangle is `C[:, ..=j]' c_j`: one call of the
        // 256-bit kernel per column instead of one per four entries and one
        // per entry left over (`large`: 0.854M -> 0.834M instructions per
        // cycle).
        if simd::gemv_t(c, m, j + 1, col(j), out) {
            continue;
        }
        let mut blocks = out.chunks_exact_mut(4);
        for (b, o) in (&mut blocks).enumerate() {
            let i = 4 * b;
            o.copy_from_slice(&dot4([col(i), col(i + 1), col(i + 2), col(i + 3)], col(j)));
        }
        let done = (j + 1) - (j + 1) % 4;
        for (i, o) in blocks.into_remainder().iter_mut().enumerate() {
            *o = dot_if(true, col(done + i), col(j));
        }
    }
}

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

/// `out = H x - c`, the gradient of `1/2 x'Hx - c'x`, for the symmetric
/// `n x n` matrix `H` given by its upper triangle (column-major, as
/// [`gram_into`] writes it).
pub fn gradient(h: &[f64], n: usize, c: &[f64], x: &[f64], out: &mut [f64]) {
    by_size!(
        n,
        gradient_fixed(h, c, x, out),
        gradient_general(h, n, c, x, out)
    );
}

fn gradient_fixed<const S: usize>(h: &[f64], c: &[f64], x: &[f64], out: &mut [f64]) {
    let (h, c, x, out) = (&h[..S * S], &c[..S], &x[..S], &mut out[..S]);
    let mut sum = [0.0; S];
    // H[i][j] = H[j][i] = h[j S + i] for i <= j; whole ranges with the
    // triangle as a condition unroll (see `cholesky_fixed`).
    for j in 0..S {
        for i in 0..S {
            if i < j {
                sum[i] += h[j * S + i] * x[j];
                sum[j] += h[j * S + i] * x[i];
            } else if i == j {
                sum[i] += h[j * S + i] * x[i];
            }
        }
    }
    for ((o, s), c) in out.iter_mut().zip(sum).zip(c) {
        *o = s - c;
    }
}

fn gradient_general(h: &[f64], n: usize, c: &[f64], x: &[f64], out: &mut [f64]) {
    let out = &mut out[..n];
    for (o, c) in out.iter_mut().zip(c) {
        *o = -c;
    }
    for j in 0..n {
        let column = &h[j * n..j * n + j];
        axpy(x[j], column, &mut out[..j]);
        out[j] += dot(column, &x[..j]) + h[j * n + j] * x[j];
    }
}

/// [`inverse_upper`] for `J` of 8 rows (5 to 8 variables, see
/// `active_set::lanes`): `J R = I` gives, column by column,
/// `J[:, c] = (e_c - sum_{l<c} R[l][c] J[:, l]) / R[c][c]`, each term a whole
/// column of 8 entries. Columns of the other block vanish on this block's rows,
/// so whole columns are exact. A quarter of the instructions of the
/// substitution (`cisst7`).
#[inline(always)]
fn inverse_short<const L: usize>(r: &[f64], b: Block, inv_diag: &[f64], j: &mut [f64]) {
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

/// Dot product of two equal-length slices, in eight independent lanes so that
/// the additions do not wait on each other.
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 8];
    let (ac, bc) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: f64 = ac
        .remainder()
        .iter()
        .zip(bc.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ac.zip(bc) {
        for l in 0..8 {
            acc[l] += x[l] * y[l];
        }
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

/// `out[c] = J[:, c]' x` for the `cols` columns of a column-major matrix `J` of
/// `ld` rows: four columns at a time, so each load of `x` serves four products.
#[inline]
pub fn gemv_t(j: &[f64], ld: usize, cols: usize, x: &[f64], out: &mut [f64]) {
    if simd::gemv_t(j, ld, cols, x, out) {
        return;
    }
    if (1..=16).contains(&ld) {
        return by_length!(ld, gemv_t_sized(j, cols, x, out), {});
    }
    let x = &x[..ld];
    let mut blocks = out[..cols].chunks_exact_mut(4);
    let mut c = 0;
    for o in &mut blocks {
        let (c0, rest) = j[c * ld..(c + 4) * ld].split_at(ld);
        let (c1, rest) = rest.split_at(ld);
        let (c2, c3) = rest.split_at(ld);
        let mut acc = [0.0; 4];
        for r in 0..ld {
            let xr = x[r];
            acc[0] += c0[r] * xr;
            acc[1] += c1[r] * xr;
            acc[2] += c2[r] * xr;
            acc[3] += c3[r] * xr;
        }
        o.copy_from_slice(&acc);
        c += 4;
    }
    for (k, o) in blocks.into_remainder().iter_mut().enumerate() {
        let col = &j[(c + k) * ld..(c + k + 1) * ld];
        *o = dot(col, x);
    }
}

/// [`gemv_t`] on columns of exactly `L` rows: `x` stays in registers and each
/// product is straight-line code (`cisst7-rows` 22.3k -> 21.4k instructions
/// per cycle on columns of 8, `medium` 59.4k -> 57.6k on columns of 10).
#[inline(always)]
fn gemv_t_fixed<const L: usize>(j: &[f64], cols: usize, x: &[f64], out: &mut [f64]) {
    let Some((x, _)) = x.split_first_chunk::<L>() else {
        return;
    };
    let (columns, _) = j.as_chunks::<L>();
    for (o, col) in out[..cols].iter_mut().zip(columns) {
        let mut acc = [0.0; 4];
        for (l, (c, v)) in col.iter().zip(x).enumerate() {
            acc[l % 4] += c * v;
        }
        *o = (acc[0] + acc[2]) + (acc[1] + acc[3]);
    }
}

/// The four dot products `cols[i]' x` of slices as long as `x`, four lanes each.
#[inline]
fn dot4(cols: [&[f64]; 4], x: &[f64]) -> [f64; 4] {
    if let Some(v) = simd::dot4(cols, x) {
        return v;
    }
    let n = x.len();
    let split = n - n % 4;
    let [c0, c1, c2, c3] = cols.map(|c| &c[..n]);
    let mut acc = [[0.0; 4]; 4];
    for (r, xv) in x[..split].chunks_exact(4).enumerate() {
        let at = 4 * r;
        let rows = [
            &c0[at..at + 4],
            &c1[at..at + 4],
            &c2[at..at + 4],
            &c3[at..at + 4],
        ];
        for (a, cv) in acc.iter_mut().zip(rows) {
            for l in 0..4 {
                a[l] += cv[l] * xv[l];
            }
        }
    }
    let mut out = [0.0; 4];
    for ((o, a), col) in out.iter_mut().zip(&acc).zip([c0, c1, c2, c3]) {
        let tail: f64 = col[split..]
            .iter()
            .zip(&x[split..])
            .map(|(p, q)| p * q)
            .sum();
        *o = ((a[0] + a[2]) + (a[1] + a[3])) + tail;
    }
    out
}

/// `out += sum_{c in cols} coef[c] m[:, c]` for a column-major `rows`-row matrix
/// `m`, four columns per pass so that `out` is loaded and stored a quarter as often.
#[inline]
pub fn gemv_cols(
    m: &[f64],
    rows: usize,
    cols: std::ops::Range<usize>,
    coef: &[f64],
    out: &mut [f64],
) {
    if rows < 4 {
        // A few rows: one dot each, not a pass of column updates of one or
        // two entries each (2% of a `cisst7` cycle's instructions).
        let coef = &coef[cols.clone()];
        if rows == 1 {
            // One row (a plane beside joint bounds) is contiguous: a plain
            // dot, without the strided iterator's set-up (`cisst7`: 80 fewer
            // instructions per cycle).
            let row = m.get(cols).unwrap_or(&[]);
            out[0] += row.iter().zip(coef).map(|(a, b)| a * b).sum::<f64>();
            return;
        }
        for (k, o) in out[..rows].iter_mut().enumerate() {
            // An empty range may start past the end.
            let row = m.get(cols.start * rows + k..).unwrap_or(&[]);
            let row = row.iter().step_by(rows);
            *o += row.zip(coef).map(|(a, b)| a * b).sum::<f64>();
        }
        return;
    }
    if rows == SHORT {
        return gemv_cols_sized::<SHORT>(m, cols, coef, out);
    }
    if simd::gemv_cols(m, rows, cols.clone(), coef, out) {
        return;
    }
    let out = &mut out[..rows];
    let mut c = cols.start;
    while c + 4 <= cols.end {
        let (a0, a1, a2, a3) = (coef[c], coef[c + 1], coef[c + 2], coef[c + 3]);
        let col = |k: usize| &m[k * rows..(k + 1) * rows];
        axpy4(
            [a0, a1, a2, a3],
            [col(c), col(c + 1), col(c + 2), col(c + 3)],
            out,
        );
        c += 4;
    }
    for c in c..cols.end {
        axpy(coef[c], &m[c * rows..(c + 1) * rows], out);
    }
}

/// [`gemv_cols`] on columns of 8 rows: the sum stays in registers, set up
/// once (a quarter of the instructions of the four-column passes on the
/// `cisst7` steps).
#[inline(always)]
fn gemv_cols_short<const L: usize>(
    m: &[f64],
    cols: std::ops::Range<usize>,
    coef: &[f64],
    out: &mut [f64],
) {
    let (m, _) = m.as_chunks::<L>();
    let Some((out, _)) = out.split_first_chunk_mut::<L>() else {
        return;
    };
    let mut acc = *out;
    for (col, &a) in m[cols.clone()].iter().zip(&coef[cols]) {
        for (s, v) in acc.iter_mut().zip(col) {
            *s += a * v;
        }
    }
    *out = acc;
}

/// `out = sum_{c in cols} coef[c] m[:, c]`: [`gemv_cols`] without zeroing `out`
/// first (small vectors pay more for a `memset` call than for the products).
#[inline]
pub fn gemv_cols_set(
    m: &[f64],
    rows: usize,
    cols: std::ops::Range<usize>,
    coef: &[f64],
    out: &mut [f64],
) {
    let out = &mut out[..rows];
    let Some(first) = cols.clone().next() else {
        out.iter_mut().for_each(|v| *v = 0.0);
        return;
    };
    let a = coef[first];
    for (o, x) in out.iter_mut().zip(&m[first * rows..(first + 1) * rows]) {
        *o = a * x;
    }
    gemv_cols(m, rows, first + 1..cols.end, coef, out);
}

/// `y += a[0] x[0] + a[1] x[1] + a[2] x[2] + a[3] x[3]`: `y` is loaded and stored
/// once for four products.
#[inline]
pub fn axpy4(a: [f64; 4], x: [&[f64]; 4], y: &mut [f64]) {
    let [a0, a1, a2, a3] = a;
    let n = y.len();
    let [x0, x1, x2, x3] = x.map(|v| &v[..n]);
    for ((((o, p0), p1), p2), p3) in y.iter_mut().zip(x0).zip(x1).zip(x2).zip(x3) {
        *o += (a0 * p0 + a1 * p1) + (a2 * p2 + a3 * p3);
    }
}

/// [`dot`], on the 256-bit kernel when `wide` (set once per problem size, see
/// `simd::worth`) and the vectors are long enough. The flag keeps the 7-joint
/// problems on exactly the portable code: with a length test at every call they
/// took 2% more instructions and 3% more time per cisst7-traj cycle.
#[inline(always)]
pub fn dot_if(wide: bool, a: &[f64], b: &[f64]) -> f64 {
    if wide && let Some(v) = simd::dot(a, b) {
        return v;
    }
    dot(a, b)
}

/// [`dot`] of two vectors of the solver's `ld` entries (normals, iterates):
/// straight-line code on arrays up to 16, else [`dot_if`].
#[inline]
pub fn dot_ld(wide: bool, ld: usize, a: &[f64], b: &[f64]) -> f64 {
    by_length!(ld, dot_fixed(a, b), dot_if(wide, a, b))
}

/// [`dot`] of the first `L` entries, in four lanes.
fn dot_fixed<const L: usize>(a: &[f64], b: &[f64]) -> f64 {
    let (Some((a, _)), Some((b, _))) = (a.split_first_chunk::<L>(), b.split_first_chunk::<L>())
    else {
        return dot(a, b);
    };
    let mut acc = [0.0; 4];
    for (l, (x, y)) in a.iter().zip(b).enumerate() {
        acc[l % 4] += x * y;
    }
    (acc[0] + acc[2]) + (acc[1] + acc[3])
}

/// [`axpy`], on the 256-bit kernel as [`dot_if`].
#[inline(always)]
pub fn axpy_if(wide: bool, alpha: f64, x: &[f64], y: &mut [f64]) {
    if !(wide && simd::axpy(alpha, x, y)) {
        axpy(alpha, x, y);
    }
}

/// `J[:, c] += coef[c] step` for the columns of `J` (`ld` rows each) that
/// `coef` covers: a Householder update of the null-space columns. Columns of
/// up to 16 rows are arrays, so that `step` stays in registers (columns of 8:
/// `cisst7`; of 10: `medium`).
pub fn rank_one(j: &mut [f64], ld: usize, step: &[f64], coef: &[f64]) {
    if ld == SHORT {
        // The common case (5 to 8 variables) without the size dispatch.
        return rank_one_sized::<SHORT>(j, step, coef);
    }
    by_length!(ld, rank_one_sized(j, step, coef), {
        for (col, &a) in j.chunks_exact_mut(ld.max(1)).zip(coef) {
            axpy(a, step, col);
        }
    });
}

/// [`rank_one`] on columns of exactly `L` rows.
#[inline(always)]
fn rank_one_fixed<const L: usize>(j: &mut [f64], step: &[f64], coef: &[f64]) {
    let Some((step, _)) = step.split_first_chunk::<L>() else {
        return;
    };
    let (cols, _) = j.as_chunks_mut::<L>();
    for (col, &a) in cols.iter_mut().zip(coef) {
        for (c, v) in col.iter_mut().zip(step) {
            *c += a * v;
        }
    }
}

/// `y += alpha x`.
#[inline]
pub fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `H x - c` from the upper triangle alone, by the unrolled kernel (up
    /// to 8) and the general loops, against the product with the whole
    /// symmetric matrix.
    #[test]
    fn the_gradient_reads_the_symmetric_matrix_from_its_upper_triangle() {
        for n in 1..=11 {
            let entry = |i: usize, j: usize| ((i * 7 + j * 7 + i * j) % 13) as f64 / 3.0 - 2.0;
            let mut upper = vec![0.0; n * n];
            for j in 0..n {
                for i in 0..=j {
                    upper[j * n + i] = entry(i, j);
                }
            }
            let x: Vec<f64> = (0..n).map(|i| 0.5 - i as f64 / 4.0).collect();
            let c: Vec<f64> = (0..n).map(|i| (i % 3) as f64).collect();
            let (mut fast, mut general) = (vec![0.0; n], vec![0.0; n]);
            gradient(&upper, n, &c, &x, &mut fast);
            gradient_general(&upper, n, &c, &x, &mut general);
            for i in 0..n {
                let want: f64 = (0..n)
                    .map(|j| entry(i.min(j), i.max(j)) * x[j])
                    .sum::<f64>()
                    - c[i];
                assert!((fast[i] - want).abs() < 1e-12, "n {n} entry {i}");
                assert!((general[i] - want).abs() < 1e-12, "n {n} entry {i}");
            }
        }
    }

    /// Factors the block-diagonal `H = diag(C1'C1, C2'C2) + 1e-3 I` block by
    /// block and checks `J' H J = I` entry by entry, zero blocks included.
    fn whitens(sizes: [usize; 2], ld: usize) {
        let n = sizes[0] + sizes[1];
        let blocks = [
            Block {
                ld: n,
                at: 0,
                size: sizes[0],
            },
            Block {
                ld: n,
                at: sizes[0],
                size: sizes[1],
            },
        ];
        let mut h = vec![0.0; n * n];
        for (bi, b) in blocks.iter().enumerate() {
            let m = b.size + 3 + bi;
            let c: Vec<f64> = (0..m * b.size)
                .map(|k| (((k + 5 * bi) * 37 % 11) as f64) - 5.0)
                .collect();
            gram_into(&mut h, n, b.at, &c, (m, b.size));
        }
        for i in 0..n {
            h[i * n + i] += 1e-3;
        }
        let full: Vec<f64> = (0..n * n)
            .map(|k| {
                let (col, row) = (k / n, k % n);
                h[col.max(row) * n + col.min(row)]
            })
            .collect();
        let mut inv = vec![0.0; n];
        // J is written with padded columns, as the solver keeps it.
        // Columns of 8 rows are written whole, so their `J` may start as
        // anything (the solver skips zeroing it); the others need zeros.
        let start = if ld == SHORT { f64::NAN } else { 0.0 };
        let mut j = vec![start; ld * n];
        for b in blocks {
            assert!(cholesky(&mut h, b, &mut inv));
        }
        for b in blocks {
            inverse_upper(&h, b, &inv, &mut j, ld);
        }
        assert!(
            j.chunks_exact(ld)
                .all(|col| col[n..].iter().all(|&v| v == 0.0))
        );
        for a in 0..n {
            for b in 0..n {
                let mut v = 0.0;
                for r in 0..n {
                    for s in 0..n {
                        v += j[a * ld + r] * full[s * n + r] * j[b * ld + s];
                    }
                }
                let want = if a == b { 1.0 } else { 0.0 };
                assert!((v - want).abs() < 1e-9, "{sizes:?} ({a},{b}) = {v}");
            }
        }
    }

    #[test]
    fn inverse_factor_whitens_a_small_matrix() {
        whitens([4, 0], 8);
        whitens([4, 0], 12);
    }

    #[test]
    fn inverse_factor_whitens_blocks_of_every_size() {
        // Unrolled (1 to 8), substituted (9 to 15) and summed four columns
        // at a time (16 on), beside a block of 3 slacks, one row of padding.
        for size in 1..=17 {
            whitens([size, 3], size + 4);
        }
    }

    #[test]
    fn inverse_factor_of_eight_rows_whitens_both_blocks() {
        // Joints and slacks in the short columns of 8 rows, one of them padding.
        whitens([5, 2], 8);
    }

    #[test]
    fn inverse_factor_whitens_each_block_of_a_large_matrix() {
        // 21 columns take the four-column sums with a remainder; 3 substitute.
        whitens([21, 3], 28);
    }

    /// For every block size on both paths (1 to 8 rows unrolled, more in
    /// four-row blocks, whose sums above them take the 256-bit kernel from
    /// 16 rows up), placed at 2 in a larger matrix: `R'R` reproduces `H`, the
    /// solves with `R` and `R'` are undone by multiplying back, and nothing
    /// outside the block changes.
    #[test]
    fn factor_and_triangular_solves_are_exact_on_every_size() {
        for size in (1..=13).chain([16, 21, 22, 40]) {
            let (ld, at) = (size + 4, 2);
            let b = Block { ld, at, size };
            let c: Vec<f64> = (0..6 * size).map(|k| ((k * 7 % 13) as f64) - 6.0).collect();
            let mut h = vec![0.0; ld * ld];
            gram_into(&mut h, ld, at, &c, (6, size));
            for i in at..at + size {
                h[i * ld + i] += 1.0;
            }
            let h0 = h.clone();
            let mut inv = vec![0.0; ld];
            assert!(cholesky(&mut h, b, &mut inv), "size {size}");
            let r = |i: usize, j: usize| {
                if i <= j {
                    h[(at + j) * ld + at + i]
                } else {
                    0.0
                }
            };
            for j in 0..size {
                assert!((inv[at + j] * r(j, j) - 1.0).abs() < 1e-12);
                for i in 0..=j {
                    let rtr: f64 = (0..size).map(|k| r(k, i) * r(k, j)).sum();
                    let want = h0[(at + j) * ld + at + i];
                    assert!((rtr - want).abs() < 1e-9, "size {size} H({i},{j})");
                }
            }
            let want: Vec<f64> = (0..ld).map(|i| i as f64 - 3.5).collect();
            // R x = want and R' y = want, checked by multiplying back; the
            // column form solves three columns of `ld` entries at once.
            let (mut x, mut y) = (want.clone(), want.clone());
            let mut cols: Vec<f64> = (0..3).flat_map(|_| want.clone()).collect();
            solve_upper(&h, b, &inv, &mut x);
            solve_upper_t(&h, b, &inv, &mut y);
            solve_upper_t_cols(&h, b, &inv, &mut cols, ld);
            for i in 0..size {
                let rx: f64 = (0..size).map(|j| r(i, j) * x[at + j]).sum();
                let rty: f64 = (0..size).map(|j| r(j, i) * y[at + j]).sum();
                assert!((rx - want[at + i]).abs() < 1e-9, "size {size} R x row {i}");
                assert!((rty - want[at + i]).abs() < 1e-9, "size {size} R'y row {i}");
            }
            for col in cols.chunks_exact(ld) {
                assert_eq!(col, y.as_slice(), "size {size}");
            }
            // Entries outside the block are left alone.
            for i in (0..at).chain(at + size..ld) {
                assert_eq!((x[i], y[i]), (want[i], want[i]));
            }
        }
    }

    /// `gram_into` against the plain products for every column length, unrolled
    /// (1 to 16) and in passes of four (none, or 17 and more), at an offset.
    #[test]
    fn gram_products_match_the_plain_sum_at_every_length() {
        // Up to 8 columns by the rows' outer products, more by dot products.
        for (m, k) in (0..=18).flat_map(|m| [1, 4, 5, 7, 8, 9, 12].map(|k| (m, k))) {
            let (big_n, at) = (k + 3, 2);
            let c: Vec<f64> = (0..m * k).map(|i| ((i * 5 % 9) as f64) - 4.0).collect();
            let mut h = vec![f64::NAN; big_n * big_n];
            gram_into(&mut h, big_n, at, &c, (m, k));
            for (e, &got) in h.iter().enumerate() {
                let (j, i) = ((e / big_n).wrapping_sub(at), (e % big_n).wrapping_sub(at));
                if j >= k || i > j {
                    // Outside the block's upper triangle: not written.
                    assert!(got.is_nan(), "m {m} k {k}: entry {e} written");
                    continue;
                }
                let want: f64 = (0..m).map(|r| c[i * m + r] * c[j * m + r]).sum();
                assert!((got - want).abs() < 1e-12, "m {m} k {k} ({i}, {j})");
            }
            // The same block at 0 with C'd alongside, on either path.
            let d: Vec<f64> = (0..m).map(|r| 0.75 * r as f64 - 2.0).collect();
            let (mut h0, mut cd) = (vec![f64::NAN; big_n * big_n], vec![f64::NAN; k]);
            gram_and_dots(&mut h0, big_n, &c, (m, k), &d, &mut cd);
            for j in 0..k {
                let want: f64 = (0..m).map(|r| c[j * m + r] * d[r]).sum();
                assert!((cd[j] - want).abs() < 1e-12, "C'd m {m} k {k} ({j})");
                for i in 0..=j {
                    let got = h0[j * big_n + i];
                    assert_eq!(got, h[(at + j) * big_n + at + i], "m {m} k {k} ({i}, {j})");
                }
            }
        }
    }

    /// `column_dots` against the plain sum, unrolled (1 to 16 rows) and in
    /// loops (none, or 17 and more).
    #[test]
    fn column_dots_match_the_plain_sum_on_every_path() {
        for m in 0..=18 {
            let cols = 5;
            let c: Vec<f64> = (0..m * cols).map(|k| ((k * 5 % 11) as f64) - 4.0).collect();
            let d: Vec<f64> = (0..m).map(|i| 0.5 * i as f64 - 1.0).collect();
            let mut out = vec![f64::NAN; cols];
            column_dots(&c, m, &d, &mut out);
            for (j, &o) in out.iter().enumerate() {
                let want: f64 = (0..m).map(|i| c[j * m + i] * d[i]).sum();
                assert!((o - want).abs() < 1e-12, "m {m} column {j}: {o} != {want}");
            }
        }
    }

    /// `gemv_t` against the plain products for every column length (the
    /// four-column passes, columns of 9 to 16 as arrays, the 256-bit kernel
    /// from 16 where the machine has it) and column counts with remainders.
    #[test]
    fn transposed_products_match_the_plain_sum_at_every_length() {
        for ld in 1..=20 {
            for cols in [0, 1, 3, 4, 7, 9] {
                let j: Vec<f64> = (0..ld * cols)
                    .map(|k| ((k * 7 % 13) as f64) - 6.0)
                    .collect();
                let x: Vec<f64> = (0..ld).map(|i| 0.5 - 0.125 * i as f64).collect();
                let mut out = vec![f64::NAN; cols + 1];
                gemv_t(&j, ld, cols, &x, &mut out);
                for (c, &o) in out[..cols].iter().enumerate() {
                    let want: f64 = (0..ld).map(|r| j[c * ld + r] * x[r]).sum();
                    assert!(
                        (o - want).abs() < 1e-12,
                        "ld {ld} column {c}: {o} != {want}"
                    );
                }
                assert!(out[cols].is_nan(), "ld {ld}: wrote past the columns");
            }
        }
    }

    /// `rank_one` against column-by-column updates for every column length
    /// (1 to 16 unrolled, longer in loops), leaving the columns `coef` does
    /// not cover alone.
    #[test]
    fn rank_one_updates_match_plain_updates_at_every_length() {
        for ld in 1..=18 {
            let cols = 4;
            let j0: Vec<f64> = (0..ld * (cols + 1))
                .map(|k| ((k * 3 % 7) as f64) - 3.0)
                .collect();
            let step: Vec<f64> = (0..ld).map(|i| 0.25 * i as f64 - 1.0).collect();
            let coef = [0.5, -2.0, 1.5, 3.0];
            let mut j = j0.clone();
            rank_one(&mut j, ld, &step, &coef);
            for (k, &v) in j.iter().enumerate() {
                let (c, r) = (k / ld, k % ld);
                let want = j0[k] + coef.get(c).map_or(0.0, |a| a * step[r]);
                assert_eq!(v, want, "ld {ld} ({r}, {c})");
            }
        }
    }

    /// The AVX2 twins of `J'n`, the Householder update, the step, `J = R^{-1}`
    /// and the Gram matrix give the portable
    /// kernels' answers to the bit, on this machine's path (the twin when the
    /// CPU has AVX2, which the other tests then check through the dispatch)
    /// and on the portable one, which they then never reach.
    #[test]
    fn wide_twins_agree_with_the_portable_kernels_to_the_bit() {
        fn agree<const L: usize>() {
            let cols = 5;
            let j0: Vec<f64> = (0..L * (cols + 1))
                .map(|k| (((k * 7919) % 101) as f64 - 50.0) / 7.0)
                .collect();
            let x: Vec<f64> = (0..L).map(|i| 0.3 * i as f64 - 1.1).collect();
            let coef = [0.5, -2.25, 1.5, 3.0, -0.125];
            let (mut a, mut b) = (vec![0.0; cols], vec![0.0; cols]);
            gemv_t_sized::<L>(&j0, cols, &x, &mut a);
            gemv_t_fixed::<L>(&j0, cols, &x, &mut b);
            assert_eq!(a, b, "J'n, columns of {L}");
            let (mut a, mut b) = (j0.clone(), j0.clone());
            rank_one_sized::<L>(&mut a, &x, &coef);
            rank_one_fixed::<L>(&mut b, &x, &coef);
            assert_eq!(a, b, "rank one, columns of {L}");
            let (mut a, mut b) = (x.clone(), x.clone());
            gemv_cols_sized::<L>(&j0, 1..cols, &coef, &mut a);
            gemv_cols_short::<L>(&j0, 1..cols, &coef, &mut b);
            assert_eq!(a, b, "J_2 d_2, columns of {L}");
            // R: an upper triangle with a positive diagonal, in an L x L block.
            let r: Vec<f64> = (0..L * L)
                .map(|k| {
                    let v = (((k * 7919) % 101) as f64 - 50.0) / 7.0;
                    if k % L == k / L { 2.0 + v.abs() } else { v }
                })
                .collect();
            let inv: Vec<f64> = (0..L).map(|i| 1.0 / r[i * L + i]).collect();
            let blk = Block {
                ld: L,
                at: 0,
                size: L,
            };
            let (mut a, mut b) = (vec![0.0; L * L], vec![0.0; L * L]);
            inverse_sized::<L>(&r, blk, &inv, &mut a);
            inverse_short::<L>(&r, blk, &inv, &mut b);
            assert_eq!(a, b, "J = R^-1, columns of {L}");
            let (mut a, mut b) = (vec![0.0; 64], vec![0.0; 64]);
            let (c, k) = (&j0[..L * L.min(6)], L.min(6));
            let (mut ca, mut cb) = (vec![0.0; k], vec![0.0; k]);
            gram_by_rows_sized::<L>(&mut a, 8, 0, c, &x, &mut ca);
            gram_by_rows::<L>(&mut b, 8, 0, c, &x, &mut cb);
            assert_eq!((a, ca), (b, cb), "Gram by rows and C'd, columns of {L}");
        }
        agree::<1>();
        agree::<3>();
        agree::<4>();
        agree::<5>();
        agree::<7>();
        agree::<8>();
        agree::<10>();
        agree::<13>();
        agree::<16>();
    }

    /// `gemv_cols` against the plain sum for the strided (fewer than 4 rows),
    /// 8-row and general paths, over ranges of columns including empty ones
    /// that start past the end.
    #[test]
    fn column_sums_match_the_plain_sum_on_every_path() {
        for rows in [1, 2, 3, 5, 8, 12] {
            let cols = 6;
            let m: Vec<f64> = (0..rows * cols)
                .map(|k| ((k * 13 % 7) as f64) - 3.0)
                .collect();
            let coef: Vec<f64> = (0..cols).map(|c| 0.5 * c as f64 - 1.0).collect();
            for range in [0..cols, 2..5, 3..3, cols..cols] {
                let mut out: Vec<f64> = (0..rows).map(|r| r as f64).collect();
                gemv_cols(&m, rows, range.clone(), &coef, &mut out);
                for (r, &o) in out.iter().enumerate() {
                    let want = r as f64
                        + range
                            .clone()
                            .map(|c| coef[c] * m[c * rows + r])
                            .sum::<f64>();
                    assert!(
                        (o - want).abs() < 1e-12,
                        "rows {rows} {range:?} row {r}: {o} vs {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn cholesky_refuses_an_indefinite_block() {
        // [[1, 2], [2, 1]] has the eigenvalue -1; on its own (unrolled) and
        // as the last rows of a 10 x 10 identity (loops).
        let mut h = vec![1.0, 0.0, 2.0, 1.0];
        let b = Block {
            ld: 2,
            at: 0,
            size: 2,
        };
        assert!(!cholesky(&mut h, b, &mut [0.0; 2]));
        let mut h = vec![0.0; 100];
        for i in 0..10 {
            h[i * 10 + i] = 1.0;
        }
        h[9 * 10 + 8] = 2.0;
        let b = Block {
            ld: 10,
            at: 0,
            size: 10,
        };
        assert!(!cholesky(&mut h, b, &mut [0.0; 10]));
    }
}
