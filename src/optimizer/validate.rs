//! Entry checks run before every solve, and the objective evaluation shared by
//! all backends. Both walk the tableau once and allocate nothing.

use super::dense::simd;
use super::status::{Block, Defect, Malformed};
use super::tableau::Tableau;
use nalgebra::{DMatrix, DVector};

/// Largest magnitude accepted in the matrices and right-hand sides: squares and
/// sums of squares of such entries stay finite. (Slack limits may be anything.)
pub const MAX_ENTRY: f64 = 1e150;

/// Finds the first NaN, infinite or too large (> [`MAX_ENTRY`]) entry (in block order `Cx d Cs Ax As b Ex Es f`),
/// a slack whose limits are NaN, cross, or leave no room (`Ls = +inf`, `Us = -inf`),
/// or a joint bound that is NaN or leaves no room (`Lx = +inf`, `Ux = -inf`).
pub fn check(t: &Tableau) -> Result<(), Malformed> {
    // One sum over every block for the common case; a block by block search
    // only when it fails.
    let blocks = [
        t.cx.as_slice(),
        t.d.as_slice(),
        t.cs.as_slice(),
        t.ax.as_slice(),
        t.as_.as_slice(),
        t.b.as_slice(),
        t.ex.as_slice(),
        t.es.as_slice(),
        t.f.as_slice(),
    ];
    // The inequality rows are most of a large tableau (`large`: 5520 of 7611
    // entries; 900.6k -> 898.7k instructions per cycle with the wide sum).
    if !quick_ok_all(&blocks, t.ax.len() >= 1024) {
        entries(t)?;
    }
    limits(t)
}

/// [`check`] without the entries of the matrices and right-hand sides, for
/// a backend that checks those itself ([`Backend::checks_entries`]).
///
/// [`Backend::checks_entries`]: super::backend::Backend::checks_entries
pub fn check_limits(t: &Tableau) -> Result<(), Malformed> {
    limits(t)
}

/// The first bad entry of the matrices and right-hand sides, block by block:
/// the search behind [`check`]'s one sum, for a backend whose own sum of
/// their squares exceeded `MAX_ENTRY^2` (or was not a number).
pub fn entries(t: &Tableau) -> Result<(), Malformed> {
    matrix(Block::Cx, &t.cx)?;
    vector(Block::D, &t.d)?;
    matrix(Block::Cs, &t.cs)?;
    matrix(Block::Ax, &t.ax)?;
    matrix(Block::As, &t.as_)?;
    vector(Block::B, &t.b)?;
    matrix(Block::Ex, &t.ex)?;
    matrix(Block::Es, &t.es)?;
    vector(Block::F, &t.f)
}

/// The slack limits and joint bounds (see [`check`]).
fn limits(t: &Tableau) -> Result<(), Malformed> {
    for (j, (&lo, &up)) in t.ls.as_slice().iter().zip(t.us.as_slice()).enumerate() {
        let bad = |block, defect| Malformed {
            block,
            row: j,
            column: None,
            defect,
        };
        if lo.is_nan() {
            return Err(bad(Block::Ls, Defect::NaN));
        }
        if up.is_nan() {
            return Err(bad(Block::Us, Defect::NaN));
        }
        if lo == f64::INFINITY {
            return Err(bad(Block::Ls, Defect::Infinite));
        }
        if up == f64::NEG_INFINITY {
            return Err(bad(Block::Us, Defect::Infinite));
        }
        if lo > up {
            return Err(bad(
                Block::Ls,
                Defect::BoundsCrossed {
                    lower: lo,
                    upper: up,
                },
            ));
        }
    }
    for (i, (&lo, &up)) in t.lx.as_slice().iter().zip(t.ux.as_slice()).enumerate() {
        let bad = |block, defect| Malformed {
            block,
            row: i,
            column: None,
            defect,
        };
        if lo.is_nan() || lo == f64::INFINITY {
            return Err(bad(Block::Lx, defect(lo).unwrap_or(Defect::Infinite)));
        }
        if up.is_nan() || up == f64::NEG_INFINITY {
            return Err(bad(Block::Ux, defect(up).unwrap_or(Defect::Infinite)));
        }
    }
    Ok(())
}

/// The first joint whose bounds cross (`Lx_i > Ux_i`): no `x` satisfies
/// them, an infeasibility rather than a malformed tableau (two fixtures may
/// each ask for a reasonable bound).
pub fn crossed_bound(t: &Tableau) -> Option<usize> {
    t.lx.as_slice()
        .iter()
        .zip(t.ux.as_slice())
        .position(|(lo, up)| lo > up)
}

fn defect(v: f64) -> Option<Defect> {
    if v.is_nan() {
        Some(Defect::NaN)
    } else if v.is_infinite() {
        Some(Defect::Infinite)
    } else if v.abs() > MAX_ENTRY {
        Some(Defect::TooLarge)
    } else {
        None
    }
}

fn matrix(block: Block, m: &DMatrix<f64>) -> Result<(), Malformed> {
    if quick_ok(m.as_slice()) {
        return Ok(());
    }
    for (c, col) in m.column_iter().enumerate() {
        for (r, &v) in col.iter().enumerate() {
            if let Some(defect) = defect(v) {
                return Err(Malformed {
                    block,
                    row: r,
                    column: Some(c),
                    defect,
                });
            }
        }
    }
    Ok(())
}

/// One branch-free pass for the common case: the sum of squares is at most
/// `MAX_ENTRY^2` only if every entry is a number of at most `MAX_ENTRY` (a NaN
/// or an overflow fails the comparison). When it fails, the caller searches.
/// Four independent sums keep the additions from waiting on each other (a single
/// running sum was a tenth of a `large` cycle).
fn quick_ok(values: &[f64]) -> bool {
    quick_ok_all(&[values], false)
}

/// [`quick_ok`] over several slices in one sum: one comparison for them all.
/// When it fails (a bad entry somewhere, or many entries near `MAX_ENTRY`),
/// the caller searches block by block, so the answer is the same. When
/// `wide` (a tableau of many entries), the sum runs as compiled for AVX2
/// where the CPU has it: the same operations four lanes at once, so the
/// same sum.
fn quick_ok_all(blocks: &[&[f64]], wide: bool) -> bool {
    let sum = match wide {
        true => simd::sum_of_squares(blocks),
        false => None,
    };
    sum.unwrap_or_else(|| sum_of_squares(blocks)) <= MAX_ENTRY * MAX_ENTRY
}

/// The sum of the squares of every entry of `blocks`, in four lanes.
#[inline(always)]
pub(super) fn sum_of_squares(blocks: &[&[f64]]) -> f64 {
    let mut acc = [0.0; 4];
    let mut tail = 0.0;
    for values in blocks {
        let chunks = values.chunks_exact(4);
        tail += chunks.remainder().iter().map(|v| v * v).sum::<f64>();
        for c in chunks {
            for l in 0..4 {
                acc[l] += c[l] * c[l];
            }
        }
    }
    (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail
}

fn vector(block: Block, v: &DVector<f64>) -> Result<(), Malformed> {
    if quick_ok(v.as_slice()) {
        return Ok(());
    }
    for (r, &x) in v.iter().enumerate() {
        if let Some(defect) = defect(x) {
            return Err(Malformed {
                block,
                row: r,
                column: None,
                defect,
            });
        }
    }
    Ok(())
}

/// `||Cx x - d||^2 + ||Cs s||^2`, using `residual` (resized if needed) as scratch.
pub fn objective(
    t: &Tableau,
    x: &DVector<f64>,
    s: &DVector<f64>,
    residual: &mut DVector<f64>,
) -> f64 {
    let rows = t.cx.nrows().max(t.cs.nrows());
    if residual.len() < rows {
        *residual = DVector::zeros(rows);
    }
    let r = residual.as_mut_slice();
    let (task, slack) = (&mut r[..t.cx.nrows()], t.cs.nrows());
    let task = residual_norm2(t.cx.as_slice(), x.as_slice(), Some(t.d.as_slice()), task);
    task + residual_norm2(t.cs.as_slice(), s.as_slice(), None, &mut r[..slack])
}

/// `|M v - d|^2` for the column-major `m` of `r.len()` rows (`d = 0` when
/// `None`), with `r` as scratch: one column update per entry of `v`.
fn residual_norm2(m: &[f64], v: &[f64], d: Option<&[f64]>, r: &mut [f64]) -> f64 {
    let rows = r.len();
    by_length!(rows, residual_norm2_short(m, v, d), {
        match d {
            Some(d) => r.iter_mut().zip(d).for_each(|(ri, di)| *ri = -di),
            None => r.fill(0.0),
        }
        for (col, &vc) in m.chunks_exact(rows.max(1)).zip(v) {
            for (ri, mi) in r.iter_mut().zip(col) {
                *ri += vc * mi;
            }
        }
        r.iter().map(|v| v * v).sum()
    })
}

/// [`residual_norm2`] for `M` rows, the residual in registers.
fn residual_norm2_short<const M: usize>(m: &[f64], v: &[f64], d: Option<&[f64]>) -> f64 {
    let mut r = [0.0; M];
    if let Some(d) = d {
        r.iter_mut().zip(d).for_each(|(ri, di)| *ri = -di);
    }
    let (cols, _) = m.as_chunks::<M>();
    for (col, &vc) in cols.iter().zip(v) {
        for (ri, mi) in r.iter_mut().zip(col) {
            *ri += vc * mi;
        }
    }
    r.iter().map(|v| v * v).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimizer::Reservation;

    /// The AVX2 build of the one-sum test (a tableau of 1024 inequality
    /// entries or more) sums the same bits as the portable one, and a NaN or
    /// an entry past `MAX_ENTRY` among many good ones is reported at its place.
    #[test]
    fn the_wide_entry_check_agrees_with_the_portable_one() {
        let (n, rows) = (40, 30);
        let size = Reservation::new(2, rows, 0, 0);
        let mut t = Tableau::new(n);
        t.reserve(size);
        t.allocate();
        t.reset_indices();
        {
            let mut p = t.piece(size).unwrap();
            for (k, v) in p.ax().iter_mut().enumerate() {
                *v = ((k * 37 % 101) as f64 - 50.0) / 7.0;
            }
            p.cx().fill(0.5);
        }
        let blocks = [t.cx.as_slice(), t.ax.as_slice(), t.b.as_slice()];
        if let Some(wide) = simd::sum_of_squares(&blocks) {
            assert_eq!(wide.to_bits(), sum_of_squares(&blocks).to_bits());
        }
        assert!(check(&t).is_ok());
        for (bad, defect) in [(f64::NAN, Defect::NaN), (2.0 * MAX_ENTRY, Defect::TooLarge)] {
            let mut u = t.clone();
            u.ax[(17, 23)] = bad;
            let m = check(&u).unwrap_err();
            assert_eq!((m.block, m.row, m.column), (Block::Ax, 17, Some(23)));
            assert_eq!(m.defect, defect);
        }
    }

    /// Entries near `MAX_ENTRY` whose squares sum past `MAX_ENTRY^2` fail the
    /// one-sum test but are accepted by the search; a NaN after them is
    /// found in its block, and a bad block is reported before bad limits.
    #[test]
    fn entries_near_the_limit_pass_and_a_nan_is_found_in_its_block() {
        let size = Reservation::new(3, 2, 1, 1);
        let mut t = Tableau::new(2);
        t.reserve(size);
        t.allocate();
        t.reset_indices();
        {
            let mut p = t.piece(size).unwrap();
            p.cx().fill(0.9 * MAX_ENTRY);
            p.ax().fill(-0.9 * MAX_ENTRY);
            p.us()[0] = 1.0;
        }
        assert_eq!(check(&t), Ok(()));
        t.f[0] = f64::NAN;
        t.us[0] = f64::NEG_INFINITY;
        let m = check(&t).unwrap_err();
        assert_eq!(
            (m.block, m.row, m.column, m.defect),
            (Block::F, 0, None, Defect::NaN)
        );
        t.f[0] = 0.0;
        assert_eq!(check(&t).unwrap_err().block, Block::Us);
    }

    /// The objective against nalgebra's products for every task height on
    /// both paths (none, 1 to 16 rows unrolled, 17 and more in loops), with slacks.
    #[test]
    fn the_objective_is_the_squared_residual_at_every_size() {
        for rows in 0..=18 {
            let (n, ns) = (3, 2);
            let mut t = Tableau::new(n);
            let size = Reservation::new(rows, 0, 0, ns);
            t.reserve(size);
            t.allocate();
            t.reset_indices();
            {
                let mut p = t.piece(size).unwrap();
                for (k, v) in p.cx().iter_mut().enumerate() {
                    *v = ((k * 7 % 11) as f64) - 5.0;
                }
                for (k, v) in p.d().iter_mut().enumerate() {
                    *v = 0.5 * k as f64 - 1.0;
                }
                p.cs()[(0, 0)] = 2.0;
                p.cs()[(1, 1)] = -1.5;
            }
            let x = DVector::from_vec(vec![0.3, -1.2, 2.0]);
            let s = DVector::from_vec(vec![0.25, 0.5]);
            let want = (&t.cx * &x - &t.d).norm_squared() + (&t.cs * &s).norm_squared();
            let got = objective(&t, &x, &s, &mut DVector::zeros(0));
            assert!(
                (got - want).abs() < 1e-12 * (1.0 + want),
                "{rows} rows: {got} != {want}"
            );
        }
    }
}
