//! Products and updates of vectors and columns: dot products, `J'n`, the
//! step `J_2 d_2`, the Householder update of `J`, and their 256-bit forms
//! picked by length.

use super::SHORT;
use crate::optimizer::dense::simd;

wide_twin!(
    /// [`gemv_t_fixed`], compiled for AVX2 too.
    pub(super) fn gemv_t_sized = gemv_t_fixed(j: &[f64], cols: usize, x: &[f64], out: &mut [f64])
);

wide_twin!(
    /// [`gemv_cols_short`], compiled for AVX2 too.
    pub(super) fn gemv_cols_sized = gemv_cols_short(m: &[f64], cols: std::ops::Range<usize>, coef: &[f64], out: &mut [f64])
);

wide_twin!(
    /// [`rank_one_fixed`], compiled for AVX2 too.
    pub(super) fn rank_one_sized = rank_one_fixed(j: &mut [f64], step: &[f64], coef: &[f64])
);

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
pub(super) fn gemv_t_fixed<const L: usize>(j: &[f64], cols: usize, x: &[f64], out: &mut [f64]) {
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
pub(super) fn dot4(cols: [&[f64]; 4], x: &[f64]) -> [f64; 4] {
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
pub(super) fn gemv_cols_short<const L: usize>(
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
pub(super) fn rank_one_fixed<const L: usize>(j: &mut [f64], step: &[f64], coef: &[f64]) {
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
