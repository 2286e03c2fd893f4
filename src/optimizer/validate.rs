//! Entry checks run before every solve, and the objective evaluation shared by
//! all backends. Both walk the tableau once and allocate nothing.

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
    matrix(Block::Cx, &t.cx)?;
    vector(Block::D, &t.d)?;
    matrix(Block::Cs, &t.cs)?;
    matrix(Block::Ax, &t.ax)?;
    matrix(Block::As, &t.as_)?;
    vector(Block::B, &t.b)?;
    matrix(Block::Ex, &t.ex)?;
    matrix(Block::Es, &t.es)?;
    vector(Block::F, &t.f)?;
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
    let chunks = values.chunks_exact(4);
    let tail: f64 = chunks.remainder().iter().map(|v| v * v).sum();
    let mut acc = [0.0; 4];
    for c in chunks {
        for l in 0..4 {
            acc[l] += c[l] * c[l];
        }
    }
    (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail <= MAX_ENTRY * MAX_ENTRY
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
    let mut r = residual.rows_mut(0, t.cx.nrows());
    r.copy_from(&t.d);
    r.gemv(1.0, &t.cx, x, -1.0);
    let task = r.norm_squared();
    let mut r = residual.rows_mut(0, t.cs.nrows());
    r.gemv(1.0, &t.cs, s, 0.0);
    task + r.norm_squared()
}
