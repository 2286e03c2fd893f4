//! The working set of the dual active-set method and its factorisation.
//!
//! With `H = L L'` and the active normals `N_A` (columns, in `>=` form), the method
//! keeps an orthogonally updated `J` (initially `L^{-T}`) and an upper-triangular
//! `R` such that
//!
//! ```text
//! J' N_A = [R; 0],      J J' = H^{-1}.
//! ```
//!
//! The first `q` columns of `J` span `H^{-1}`-weighted directions of the active
//! normals, the remaining `N - q` span their null space. Adding a constraint is
//! one Householder reflection of the null-space columns, dropping one a sequence
//! of Givens rotations; both are `O(N^2)`, never a refactorisation.

use super::factor::{axpy_if, axpy4, rank_one};
use super::simd;
use crate::optimizer::storage::refill;

/// The working set: members, their multipliers and the `J`, `R` factors.
#[derive(Debug, Clone, Default)]
pub struct ActiveSet {
    /// Number of variables `N`.
    pub dim: usize,
    /// Leading dimension of `J`: `N`, rounded up to whole 256-bit lanes when
    /// `wide` or `N` is 5 to 8 (see [`lanes`]). The padding rows stay zero,
    /// since every update combines columns.
    pub ld: usize,
    /// `J`, column-major `N x N` with leading dimension `ld`.
    pub j: Vec<f64>,
    /// `R`, column-major `N x N`; its leading `q x q` block is used.
    pub r: Vec<f64>,
    /// Constraint index of each member, in factor order.
    pub members: Vec<usize>,
    /// Multiplier (`>= 0` for inequalities) of each member.
    pub u: Vec<f64>,
    /// Sign applied to each member's normal (`-1` for an equality entered from above).
    pub sign: Vec<f64>,
    /// `1 / R[i][i]`, so that back substitution multiplies instead of dividing.
    rinv: Vec<f64>,
    /// Whether `dim` is large enough for the 256-bit kernels on this CPU (the
    /// whole solver follows this choice).
    pub wide: bool,
    /// Whether `j` holds this solve's `L^{-T} = R^{-1}` updated for the members
    /// (formed on first need; a warm trial may finish without it).
    pub j_ready: bool,
    /// Whether each row of the solver's numbering is a member.
    pub in_set: Vec<bool>,
}

impl ActiveSet {
    /// Sizes the set for `dim` variables and `rows` rows, empty, with `J` and
    /// `R` zero and all storage reserved (reusing what it had).
    pub fn resize(&mut self, dim: usize, rows: usize) {
        self.j_ready = false;
        refill(&mut self.in_set, rows, false);
        let wide = simd::worth(dim);
        let ld = lanes(dim, wide);
        (self.dim, self.ld, self.wide) = (dim, ld, wide);
        refill(&mut self.j, ld * dim, 0.0);
        refill(&mut self.r, dim * dim, 0.0);
        refill(&mut self.rinv, dim, 0.0);
        self.members.clear();
        self.members.reserve(dim);
        for v in [&mut self.u, &mut self.sign] {
            v.clear();
            v.reserve(dim);
        }
    }

    /// Number of members `q`.
    pub fn len(&self) -> usize {
        self.members.len()
    }

    /// Empties the set (the factor `J` is reset by the caller).
    pub fn clear(&mut self) {
        self.members.clear();
        self.u.clear();
        self.sign.clear();
    }

    /// Appends constraint `k` whose normal `n` gives `d = J' n`, with multiplier `u`.
    ///
    /// One Householder reflection `P = I - v v' / beta` on `J`'s null-space columns
    /// `J_2` maps `d_2 = d[q..]` onto `mu e_1`. Because `J_2 d_2` is the primal step
    /// already at hand, `J_2 v = step - mu J[:, q]` costs `O(N)` and the update
    /// `J_2 <- J_2 - (J_2 v) v' / beta` is `N (N - q)` multiply-adds. `d[..=q]` then
    /// becomes `R`'s new column. `step` (`ld` entries) is consumed.
    pub fn add(
        &mut self,
        k: usize,
        sign: f64,
        u: f64,
        d: &mut [f64],
        step: &mut [f64],
        null2: f64,
    ) {
        let (n, ld, q) = (self.dim, self.ld, self.len());
        if q + 1 < n {
            let d0 = d[q];
            let mu = if d0 >= 0.0 {
                -null2.sqrt()
            } else {
                null2.sqrt()
            };
            let beta = null2 - mu * d0;
            if beta > 0.0 {
                let tail = &mut self.j[q * ld..];
                axpy_if(self.wide, -mu, &tail[..ld], step);
                // d[q..] turns into the update's coefficients -v / beta; it is
                // overwritten just below.
                d[q] = d0 - mu;
                let inv_beta = 1.0 / beta;
                let coef = &mut d[q..];
                coef.iter_mut().for_each(|v| *v *= -inv_beta);
                if !(self.wide && simd::rank_one(tail, step, coef)) {
                    rank_one(tail, ld, step, coef);
                }
                d[q] = mu;
                d[q + 1..].fill(0.0);
            }
        }
        self.r[q * n..q * n + q + 1].copy_from_slice(&d[..=q]);
        self.rinv[q] = 1.0 / d[q];
        self.members.push(k);
        self.u.push(u);
        self.sign.push(sign);
    }

    /// Forgets every member from position `len` on (their factor columns are the
    /// caller's to restore).
    pub fn truncate(&mut self, len: usize) {
        self.members.truncate(len);
        self.u.truncate(len);
        self.sign.truncate(len);
    }

    /// Removes the member at position `pos`, restoring `R` to triangular form by
    /// rotations on rows of `R` (columns of `J`). The same rotations are applied to
    /// `d`, so that `d = J' n` stays true for the normal being entered.
    pub fn drop_at(&mut self, pos: usize, d: &mut [f64]) {
        let (n, ld, q) = (self.dim, self.ld, self.len());
        // Shift R's columns left over the removed one.
        for c in pos..q - 1 {
            let (left, right) = self.r.split_at_mut((c + 1) * n);
            left[c * n..c * n + c + 2].copy_from_slice(&right[..c + 2]);
        }
        for c in pos..q - 1 {
            let (a, b) = (self.r[c * n + c], self.r[c * n + c + 1]);
            if b == 0.0 {
                continue;
            }
            let h = (a * a + b * b).sqrt();
            let (cs, sn) = (a / h, b / h);
            self.r[c * n + c] = h;
            self.r[c * n + c + 1] = 0.0;
            for col in c + 1..q - 1 {
                let x = self.r[col * n + c];
                let y = self.r[col * n + c + 1];
                self.r[col * n + c] = cs * x + sn * y;
                self.r[col * n + c + 1] = -sn * x + cs * y;
            }
            let (left, right) = self.j.split_at_mut((c + 1) * ld);
            let (ja, jb) = (&mut left[c * ld..], &mut right[..ld]);
            if !(self.wide && simd::rotate(ja, jb, cs, sn)) {
                rotate(ja, jb, cs, sn);
            }
            let (x, y) = (d[c], d[c + 1]);
            d[c] = cs * x + sn * y;
            d[c + 1] = -sn * x + cs * y;
        }
        for c in pos..q - 1 {
            self.rinv[c] = 1.0 / self.r[c * n + c];
        }
        self.members.remove(pos);
        self.u.remove(pos);
        self.sign.remove(pos);
    }

    /// `out = R^{-1} d[..q]` by column-oriented back substitution, four rows at
    /// a time from the bottom: the 4 x 4 triangle on the diagonal is solved
    /// in straight-line code, and the rows above take its four columns in one
    /// pass (`axpy4`), a quarter of the passes over `out`. Per-row loops over
    /// the triangle, and single-column passes for the last 20 rows, had cost
    /// 111k instructions of a `large` cycle; this form costs 77k.
    pub fn solve_r(&self, d: &[f64], out: &mut [f64]) {
        let (n, q) = (self.dim, self.len());
        let out = &mut out[..q];
        out.copy_from_slice(&d[..q]);
        let col = |c: usize, rows: usize| &self.r[c * n..c * n + rows];
        let r = |i: usize, c: usize| self.r[c * n + i];
        let inv = &self.rinv;
        let mut end = q;
        while end >= 4 {
            let lo = end - 4;
            let x3 = out[lo + 3] * inv[lo + 3];
            let x2 = (out[lo + 2] - x3 * r(lo + 2, lo + 3)) * inv[lo + 2];
            let x1 = (out[lo + 1] - x3 * r(lo + 1, lo + 3) - x2 * r(lo + 1, lo + 2)) * inv[lo + 1];
            let x0 =
                (out[lo] - x3 * r(lo, lo + 3) - x2 * r(lo, lo + 2) - x1 * r(lo, lo + 1)) * inv[lo];
            out[lo..end].copy_from_slice(&[x0, x1, x2, x3]);
            if lo > 0 {
                let a = [-x0, -x1, -x2, -x3];
                let x = [0, 1, 2, 3].map(|t| col(lo + t, lo));
                if !(self.wide && simd::axpy4(a, x, &mut out[..lo])) {
                    axpy4(a, x, &mut out[..lo]);
                }
            }
            end = lo;
        }
        for i in (0..end).rev() {
            let v = out[i] * inv[i];
            out[i] = v;
            for (o, r) in out[..i].iter_mut().zip(col(i, i)) {
                *o -= v * r;
            }
        }
    }
}

/// Rows of `J` (and entries of the primal vectors) for `n` variables: a whole
/// number of 256-bit lanes when `wide`, so that the kernels have no tails, and
/// 8 for 5 to 8 variables, where the portable kernels' length-8 loops then
/// run without a scalar tail (`cisst7`: 2% fewer instructions per cycle).
pub fn lanes(n: usize, wide: bool) -> usize {
    if wide || (5..=8).contains(&n) {
        n.next_multiple_of(4)
    } else {
        n
    }
}

/// `x, y <- c x + s y, -s x + c y`, entry by entry (a Givens rotation of two
/// columns of `J`).
#[inline]
fn rotate(xs: &mut [f64], ys: &mut [f64], c: f64, s: f64) {
    for (x, y) in xs.iter_mut().zip(ys.iter_mut()) {
        let (p, q) = (*x, *y);
        *x = c * p + s * q;
        *y = -s * p + c * q;
    }
}

#[cfg(test)]
mod tests {
    use super::ActiveSet;

    /// `solve_r` gives `out` with `R out = d`, checked by multiplying back, for
    /// working sets below, at and above the size where the four-row passes start.
    #[test]
    fn back_substitution_solves_with_r() {
        // 7 variables stay on the portable kernels, 40 take the wide ones;
        // q covers blocks of four with every remainder.
        let cases = (1..=7).map(|q| (7, q));
        for (dim, q) in cases.chain([1, 3, 4, 5, 8, 19, 20, 21, 27, 40].map(|q| (40, q))) {
            let mut set = ActiveSet::default();
            set.resize(dim, 0);
            for c in 0..q {
                for r in 0..=c {
                    let v = ((r * 31 + c * 17) % 13) as f64 / 13.0 - 0.5;
                    set.r[c * dim + r] = if r == c { 1.5 + v } else { v };
                }
                set.rinv[c] = 1.0 / set.r[c * dim + c];
                set.members.push(c);
            }
            let d: Vec<f64> = (0..dim).map(|i| ((i * 7) % 11) as f64 - 5.0).collect();
            let mut out = vec![0.0; dim];
            set.solve_r(&d, &mut out);
            for (r, want) in d[..q].iter().enumerate() {
                let back: f64 = (r..q).map(|c| set.r[c * dim + r] * out[c]).sum();
                assert!(
                    (back - want).abs() < 1e-10,
                    "q {q} row {r}: {back} vs {want}"
                );
            }
        }
    }
}
