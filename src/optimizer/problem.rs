//! The problem's JSON form, read by `vfc solve` and written by tableau dumps, so
//! any cycle can be re-solved offline.
//!
//! Keys are the seed's symbols; matrices are arrays of rows:
//!
//! ```json
//! {"n": 2, "ns": 1, "Cx": [[1,0],[0,1]], "d": [1,2], "Cs": [[2]],
//!  "Ax": [[1,1],[0,-1]], "As": [[-1],[0]], "b": [0.5,0],
//!  "Ex": [[0,1]], "Es": [[0]], "f": [2], "Ls": [null], "Us": [1]}
//! ```
//!
//! `n` and `ns` are required. A missing block is empty: a missing `Cx`/`d`,
//! `Ax`/`b` or `Ex`/`f` pair means no such rows, a missing `As`, `Es` or `Cs` is
//! zero, and a missing `Ls`/`Us` means no limit. The optional joint bounds
//! `Lx`/`Ux` (`n` entries each, `Lx <= x <= Ux`) are missing for none. A
//! `null` slack limit or joint bound is infinite; anywhere else every entry
//! must be a finite number. Unknown keys are refused so
//! that a misspelt block is never silently dropped.

use super::status::Block;
use super::tableau::{Reservation, Tableau};
use nalgebra::{DMatrix, DVector};
use serde_json::{Map, Value};

/// Largest `n + ns` accepted from a file: the dense backend needs `(n + ns)^2`
/// doubles of workspace.
pub const MAX_VARIABLES: usize = 5000;

/// A problem file that cannot be read as a tableau.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", location(self))]
pub struct ProblemError {
    /// The block at fault, if any (`"Cx"`, `"n"`, ...).
    pub block: Option<String>,
    /// The row (or vector index) at fault.
    pub row: Option<usize>,
    /// What is wrong and how to fix it.
    pub message: String,
}

fn location(e: &ProblemError) -> String {
    match (&e.block, e.row) {
        (Some(b), Some(r)) => format!("{b} row {r}: "),
        (Some(b), None) => format!("{b}: "),
        _ => String::new(),
    }
}

fn err(block: &str, row: Option<usize>, message: impl Into<String>) -> ProblemError {
    ProblemError {
        block: Some(block.to_string()),
        row,
        message: message.into(),
    }
}

const KEYS: [&str; 15] = [
    "n", "ns", "Cx", "d", "Cs", "Ax", "As", "b", "Ex", "Es", "f", "Ls", "Us", "Lx", "Ux",
];

/// Parses a problem's JSON text into a filled tableau.
pub fn parse(text: &str) -> Result<Tableau, ProblemError> {
    let value: Value = serde_json::from_str(text).map_err(|e| ProblemError {
        block: None,
        row: None,
        message: format!(
            "invalid JSON at line {}, column {}: {e}",
            e.line(),
            e.column()
        ),
    })?;
    let Value::Object(obj) = value else {
        return Err(ProblemError {
            block: None,
            row: None,
            message: "a problem is a JSON object with keys n, ns, Cx, d, ...".into(),
        });
    };
    from_object(&obj)
}

fn from_object(obj: &Map<String, Value>) -> Result<Tableau, ProblemError> {
    if let Some(k) = obj.keys().find(|k| !KEYS.contains(&k.as_str())) {
        return Err(err(
            k,
            None,
            format!("unknown key; expected one of {}", KEYS.join(", ")),
        ));
    }
    let n = size(obj, "n")?;
    let ns = size(obj, "ns")?;
    if n + ns > MAX_VARIABLES {
        return Err(err(
            "n",
            None,
            format!(
                "n + ns = {} exceeds the limit of {MAX_VARIABLES} variables",
                n + ns
            ),
        ));
    }
    let cx = matrix(obj, Block::Cx, n)?;
    let cs = matrix(obj, Block::Cs, ns)?;
    let (cx, d) = paired(obj, cx, None, Block::D, n, 0)?;
    let (ax, as_) = (matrix(obj, Block::Ax, n)?, matrix(obj, Block::As, ns)?);
    let (ax, b) = paired(obj, ax, Some((as_.clone(), Block::As)), Block::B, n, ns)?;
    let (ex, es) = (matrix(obj, Block::Ex, n)?, matrix(obj, Block::Es, ns)?);
    let (ex, f) = paired(obj, ex, Some((es.clone(), Block::Es)), Block::F, n, ns)?;
    let ls = limits(obj, Block::Ls, (ns, "ns"), f64::NEG_INFINITY)?;
    let us = limits(obj, Block::Us, (ns, "ns"), f64::INFINITY)?;
    let lx = limits(obj, Block::Lx, (n, "n"), f64::NEG_INFINITY)?;
    let ux = limits(obj, Block::Ux, (n, "n"), f64::INFINITY)?;

    let mi = b.len();
    let me = f.len();
    let size = Reservation {
        objective: d.len(),
        inequality: mi,
        equality: me,
        slacks: ns,
        slack_cost: cs.as_ref().map_or(0, |m| m.nrows()),
    };
    let mut t = Tableau::new(n);
    t.reset_indices();
    t.reserve(size);
    t.allocate();
    t.reset_indices();
    let mut p = t
        .piece(size)
        .map_err(|e| err("n", None, format!("internal sizing error: {e}")))?;
    p.cx().copy_from(&cx);
    p.d().copy_from(&d);
    if let Some(cs) = cs {
        p.cs().copy_from(&cs);
    }
    p.ax().copy_from(&ax);
    p.b().copy_from(&b);
    if let Some(m) = as_ {
        p.as_().copy_from(&m);
    }
    p.ex().copy_from(&ex);
    p.f().copy_from(&f);
    if let Some(m) = es {
        p.es().copy_from(&m);
    }
    p.ls().copy_from(&ls);
    p.us().copy_from(&us);
    p.lx().copy_from(&lx);
    p.ux().copy_from(&ux);
    Ok(t)
}

fn size(obj: &Map<String, Value>, key: &str) -> Result<usize, ProblemError> {
    match obj.get(key) {
        None => Err(err(
            key,
            None,
            "required: the number of joint variables (n) or slacks (ns)",
        )),
        Some(v) => v
            .as_u64()
            .and_then(|v| usize::try_from(v).ok())
            .ok_or_else(|| {
                err(
                    key,
                    None,
                    format!("expected a non-negative integer, found {v}"),
                )
            }),
    }
}

fn number(v: &Value, block: Block, row: usize, col: Option<usize>) -> Result<f64, ProblemError> {
    let at = col.map(|c| format!("column {c}: ")).unwrap_or_default();
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        _ => Err(err(
            block.symbol(),
            Some(row),
            format!("{at}expected a finite number, found {v}"),
        )),
    }
}

/// A present matrix block, checked to have rows of length `width`.
fn matrix(
    obj: &Map<String, Value>,
    block: Block,
    width: usize,
) -> Result<Option<DMatrix<f64>>, ProblemError> {
    let Some(v) = obj.get(block.symbol()) else {
        return Ok(None);
    };
    let rows = v
        .as_array()
        .ok_or_else(|| err(block.symbol(), None, "expected an array of rows"))?;
    let mut m = DMatrix::zeros(rows.len(), width);
    for (i, row) in rows.iter().enumerate() {
        let entries = row.as_array().ok_or_else(|| {
            err(
                block.symbol(),
                Some(i),
                "expected a row (an array of numbers)",
            )
        })?;
        if entries.len() != width {
            let what = if matches!(block, Block::Cs | Block::As | Block::Es) {
                "ns"
            } else {
                "n"
            };
            return Err(err(
                block.symbol(),
                Some(i),
                format!(
                    "expected {width} entries ({what} = {width}), found {}",
                    entries.len()
                ),
            ));
        }
        for (c, e) in entries.iter().enumerate() {
            m[(i, c)] = number(e, block, i, Some(c))?;
        }
    }
    Ok(Some(m))
}

fn vector(obj: &Map<String, Value>, block: Block) -> Result<Option<DVector<f64>>, ProblemError> {
    let Some(v) = obj.get(block.symbol()) else {
        return Ok(None);
    };
    let items = v
        .as_array()
        .ok_or_else(|| err(block.symbol(), None, "expected an array of numbers"))?;
    let mut out = DVector::zeros(items.len());
    for (i, e) in items.iter().enumerate() {
        out[i] = number(e, block, i, None)?;
    }
    Ok(Some(out))
}

/// A joint-side matrix, its right-hand side and optional slack-side partner, with
/// consistent row counts; absent blocks become zero rows.
#[allow(clippy::type_complexity)]
fn paired(
    obj: &Map<String, Value>,
    mx: Option<DMatrix<f64>>,
    partner: Option<(Option<DMatrix<f64>>, Block)>,
    rhs_block: Block,
    n: usize,
    ns: usize,
) -> Result<(DMatrix<f64>, DVector<f64>), ProblemError> {
    let rhs = vector(obj, rhs_block)?;
    let x_block = match rhs_block {
        Block::D => Block::Cx,
        Block::B => Block::Ax,
        _ => Block::Ex,
    };
    let rows = mx
        .as_ref()
        .map(|m| m.nrows())
        .or_else(|| {
            partner
                .as_ref()
                .and_then(|(m, _)| m.as_ref().map(|m| m.nrows()))
        })
        .or_else(|| rhs.as_ref().map(|v| v.len()))
        .unwrap_or(0);
    let rhs = rhs.unwrap_or_else(|| DVector::zeros(0));
    if rhs.len() != rows {
        return Err(err(
            rhs_block.symbol(),
            None,
            format!(
                "expected {rows} entries, one per row of {}, found {}",
                x_block.symbol(),
                rhs.len()
            ),
        ));
    }
    if let Some((Some(m), block)) = &partner {
        if m.nrows() != rows {
            return Err(err(
                block.symbol(),
                None,
                format!(
                    "expected {rows} rows, as {} has, found {}",
                    x_block.symbol(),
                    m.nrows()
                ),
            ));
        }
        debug_assert_eq!(m.ncols(), ns);
    }
    let mx = match mx {
        Some(m) => m,
        None => DMatrix::zeros(rows, n),
    };
    Ok((mx, rhs))
}

/// A vector of limits, `len` of them (`len` is the size called `of`), `null`
/// or missing for `none`.
fn limits(
    obj: &Map<String, Value>,
    block: Block,
    (len, of): (usize, &str),
    none: f64,
) -> Result<DVector<f64>, ProblemError> {
    let Some(v) = obj.get(block.symbol()) else {
        return Ok(DVector::from_element(len, none));
    };
    let items = v
        .as_array()
        .ok_or_else(|| err(block.symbol(), None, "expected an array of numbers or null"))?;
    if items.len() != len {
        return Err(err(
            block.symbol(),
            None,
            format!(
                "expected {len} entries ({of} = {len}), found {}",
                items.len()
            ),
        ));
    }
    let mut out = DVector::from_element(len, none);
    for (j, e) in items.iter().enumerate() {
        if !e.is_null() {
            out[j] = number(e, block, j, None)?;
        }
    }
    Ok(out)
}

/// A tableau in the JSON form above (`None`, written `null`, for an infinite
/// limit or a non-finite entry): what [`crate::runtime::Controller::dump`]
/// returns, so that `vfc solve` re-solves any cycle offline. Its `Display` is
/// the JSON text.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct Problem {
    /// Joints (columns of the `x` blocks).
    pub n: usize,
    /// Slack variables (columns of the `s` blocks).
    pub ns: usize,
    /// Objective rows on the joints, row by row.
    #[serde(rename = "Cx")]
    pub cx: Vec<Vec<Option<f64>>>,
    /// Objective targets.
    pub d: Vec<Option<f64>>,
    /// Slack cost rows.
    #[serde(rename = "Cs")]
    pub cs: Vec<Vec<Option<f64>>>,
    /// Inequality rows on the joints.
    #[serde(rename = "Ax")]
    pub ax: Vec<Vec<Option<f64>>>,
    /// Inequality rows on the slacks.
    #[serde(rename = "As")]
    pub as_: Vec<Vec<Option<f64>>>,
    /// Inequality bounds.
    pub b: Vec<Option<f64>>,
    /// Equality rows on the joints.
    #[serde(rename = "Ex")]
    pub ex: Vec<Vec<Option<f64>>>,
    /// Equality rows on the slacks.
    #[serde(rename = "Es")]
    pub es: Vec<Vec<Option<f64>>>,
    /// Equality right-hand sides.
    pub f: Vec<Option<f64>>,
    /// Slack lower limits (`None`: unlimited).
    #[serde(rename = "Ls")]
    pub ls: Vec<Option<f64>>,
    /// Slack upper limits (`None`: unlimited).
    #[serde(rename = "Us")]
    pub us: Vec<Option<f64>>,
    /// Joint lower bounds (`None`: unbounded); left out of the JSON when
    /// every joint is unbounded.
    #[serde(rename = "Lx", skip_serializing_if = "unbounded")]
    pub lx: Vec<Option<f64>>,
    /// Joint upper bounds (`None`: unbounded); left out when all are.
    #[serde(rename = "Ux", skip_serializing_if = "unbounded")]
    pub ux: Vec<Option<f64>>,
}

fn unbounded(v: &[Option<f64>]) -> bool {
    v.iter().all(Option::is_none)
}

impl Problem {
    /// The tableau's blocks in the JSON form.
    pub fn of(t: &Tableau) -> Self {
        fn num(v: f64) -> Option<f64> {
            v.is_finite().then_some(v)
        }
        fn rows(m: &DMatrix<f64>) -> Vec<Vec<Option<f64>>> {
            (0..m.nrows())
                .map(|i| m.row(i).iter().map(|&v| num(v)).collect())
                .collect()
        }
        fn vec(v: &DVector<f64>) -> Vec<Option<f64>> {
            v.iter().map(|&x| num(x)).collect()
        }
        Self {
            n: t.n(),
            ns: t.dims().ns(),
            cx: rows(&t.cx),
            d: vec(&t.d),
            cs: rows(&t.cs),
            ax: rows(&t.ax),
            as_: rows(&t.as_),
            b: vec(&t.b),
            ex: rows(&t.ex),
            es: rows(&t.es),
            f: vec(&t.f),
            ls: vec(&t.ls),
            us: vec(&t.us),
            lx: vec(&t.lx),
            ux: vec(&t.ux),
        }
    }

    /// The JSON value (keys in the order above).
    pub fn to_json(&self) -> Value {
        serde_json::to_value(self).expect("a problem is plain numbers and arrays")
    }
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.to_json().to_string())
    }
}
