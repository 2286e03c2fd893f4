//! Dense kernels on column-major `N x N` slices: the damped normal matrix,
//! its Cholesky factor and the inverse transpose `J = L^{-T}` that the dual
//! active-set method starts from. None of them allocates.

/// Writes the upper triangle of `H = C'C` for a column-major `m x k` block `c`
/// into the square `N x N` matrix `h` at diagonal offset `at`.
pub fn gram_into(h: &mut [f64], big_n: usize, at: usize, c: &[f64], m: usize, k: usize) {
    for j in 0..k {
        let cj = &c[j * m..(j + 1) * m];
        for i in 0..=j {
            let ci = &c[i * m..(i + 1) * m];
            h[(at + j) * big_n + at + i] = dot(ci, cj);
        }
    }
}

/// In-place Cholesky `H = L L'` of a symmetric positive definite matrix given by its
/// upper triangle. On success the lower triangle (with the diagonal) holds `L`.
/// Returns `false` when a pivot is not positive.
pub fn cholesky(h: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        // Mirror column j of the upper triangle into row j of the lower one.
        for i in j + 1..n {
            h[j * n + i] = h[i * n + j];
        }
    }
    for j in 0..n {
        let mut pivot = h[j * n + j];
        for k in 0..j {
            let l = h[k * n + j];
            pivot -= l * l;
        }
        if pivot.is_nan() || pivot <= 0.0 {
            return false;
        }
        let ljj = pivot.sqrt();
        h[j * n + j] = ljj;
        for i in j + 1..n {
            let mut v = h[j * n + i];
            for k in 0..j {
                v -= h[k * n + i] * h[k * n + j];
            }
            h[j * n + i] = v / ljj;
        }
    }
    true
}

/// Writes `J = L^{-T}` (upper triangular) for the lower-triangular `L` in `l`.
pub fn inverse_transpose(l: &[f64], j: &mut [f64], n: usize) {
    j.fill(0.0);
    // Column c of L^{-1} solves L y = e_c; it becomes row c of J.
    for c in 0..n {
        for r in c..n {
            let mut v = if r == c { 1.0 } else { 0.0 };
            for k in c..r {
                v -= l[k * n + r] * j[k * n + c];
            }
            // j[r * n + c] holds (L^{-1})[r][c] = J[c][r].
            j[r * n + c] = v / l[r * n + r];
        }
    }
}

/// Dot product of two equal-length slices.
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let chunks = a.len() / 4;
    for k in 0..chunks {
        for l in 0..4 {
            acc[l] += a[4 * k + l] * b[4 * k + l];
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for k in 4 * chunks..a.len() {
        s += a[k] * b[k];
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_transpose_times_factor_is_identity() {
        let n = 4;
        let c: Vec<f64> = (0..5 * n).map(|k| ((k * 37 % 11) as f64) - 5.0).collect();
        let mut h = vec![0.0; n * n];
        gram_into(&mut h, n, 0, &c, 5, n);
        for i in 0..n {
            h[i * n + i] += 1e-3;
        }
        let full: Vec<f64> = (0..n * n)
            .map(|k| {
                let (col, row) = (k / n, k % n);
                h[col.max(row) * n + col.min(row)]
            })
            .collect();
        assert!(cholesky(&mut h, n));
        let mut j = vec![0.0; n * n];
        inverse_transpose(&h, &mut j, n);
        // J' H J = I
        for a in 0..n {
            for b in 0..n {
                let mut v = 0.0;
                for r in 0..n {
                    for s in 0..n {
                        v += j[a * n + r] * full[s * n + r] * j[b * n + s];
                    }
                }
                let want = if a == b { 1.0 } else { 0.0 };
                assert!((v - want).abs() < 1e-9, "({a},{b}) = {v}");
            }
        }
    }
}
