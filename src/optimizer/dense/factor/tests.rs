//! The kernels against plain sums and products, at every length and on every
//! path (portable, fixed-size, 256-bit).

use super::cholesky::*;
use super::gram::*;
use super::products::*;
use super::triangular::*;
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
