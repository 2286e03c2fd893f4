//! The damped normal matrix: the Gram matrix `C'C` of an objective block with
//! `C'd` beside it, and the objective's gradient `H x - c` from `H`'s upper
//! triangle.

use super::SHORT;
use super::products::{axpy, dot, dot_if, dot4};
use crate::optimizer::dense::simd;

wide_twin!(
    /// [`gram_by_rows`], compiled for AVX2 too.
    pub(super) fn gram_by_rows_sized = gram_by_rows(h: &mut [f64], big_n: usize, at: usize, c: &[f64], d: &[f64], cd: &mut [f64])
);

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
pub(super) fn gram_by_rows<const M: usize>(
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

pub(super) fn gradient_general(h: &[f64], n: usize, c: &[f64], x: &[f64], out: &mut [f64]) {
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
