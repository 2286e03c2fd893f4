//! `vfc.run`: a scenario of `vfc run`, simulated, with its log as arrays.

use crate::errors::vfc_error;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use vfc::optimizer::BackendKind;
use vfc::sim::{RunError, Scenario, simulate};

/// Rows of `f(record)` stacked into an `N x k` array.
fn stack<'py>(
    py: Python<'py>,
    rows: usize,
    width: usize,
    values: impl Iterator<Item = f64>,
) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    PyArray1::from_iter(py, values).reshape([rows, width])
}

/// Runs the TOML scenario at ``path`` (as ``vfc run`` does, without writing
/// anything) and returns a dict: ``summary`` (cycles, optimal, refused, the
/// worst violation of a hard row and its fixture, median and p99 cycle time in
/// µs) and the log as arrays: ``t`` (N), ``q`` (N x n), ``tip`` (N x 3),
/// ``goal`` (N x 3, NaN without one), ``status`` (N strings), ``cycle_us``,
/// ``rooms`` (N x constraints, ``room_columns`` names them) and ``slacks``
/// (N x slack columns, ``slack_columns``).
#[pyfunction]
#[pyo3(signature = (path, backend = "dense"))]
pub fn run<'py>(py: Python<'py>, path: PathBuf, backend: &str) -> PyResult<Bound<'py, PyDict>> {
    let backend: BackendKind = backend
        .parse()
        .map_err(|e: vfc::optimizer::UnknownBackend| {
            pyo3::exceptions::PyValueError::new_err(e.to_string())
        })?;
    let scenario = Scenario::read(&path).map_err(|e| vfc_error(py, e))?;
    let log = simulate(&scenario, backend, &mut |_, _| {}).map_err(|e| match e {
        RunError::Load(e) => crate::errors::load_error(
            py,
            e.to_string(),
            crate::diagnostics::convert(&e.diagnostics, &e.sources),
        ),
        other => vfc_error(py, other),
    })?;
    let r = &log.records;
    let n = log.joints.len();
    let rows = r.len();
    let mut times: Vec<f64> = r.iter().map(|x| x.cycle_us).collect();
    times.sort_by(f64::total_cmp);
    let at = |p: f64| {
        times
            .get(((p * rows as f64).ceil() as usize).clamp(1, rows.max(1)) - 1)
            .copied()
            .unwrap_or(f64::NAN)
    };
    let summary = PyDict::new(py);
    summary.set_item("name", &scenario.name)?;
    summary.set_item("cycles", rows)?;
    summary.set_item(
        "optimal",
        r.iter().filter(|x| x.status == "optimal").count(),
    )?;
    summary.set_item(
        "recovering",
        r.iter().filter(|x| x.status == "recovering").count(),
    )?;
    summary.set_item(
        "refused",
        r.iter().filter(|x| x.status == "refused").count(),
    )?;
    let worst = log.worst();
    summary.set_item("worst_violation", worst.map_or(0.0, |w| w.worst.0))?;
    summary.set_item("worst_unit", worst.map(|w| w.unit))?;
    summary.set_item("worst_fixture", worst.map_or("", |w| w.name.as_str()))?;
    let violations = log
        .violations
        .iter()
        .map(|v| {
            let d = PyDict::new(py);
            d.set_item("name", &v.name)?;
            d.set_item("source", v.source.as_deref())?;
            d.set_item("first_cycle", v.cycles.0)?;
            d.set_item("last_cycle", v.cycles.1)?;
            d.set_item("cycles", v.count.0)?;
            d.set_item("relaxed_cycles", v.count.1)?;
            d.set_item("worst_depth", v.worst.0)?;
            d.set_item("worst_cycle", v.worst.1)?;
            d.set_item("unit", v.unit)?;
            d.set_item("soft", v.soft)?;
            d.set_item("overshoots", v.overshoots)?;
            Ok(d)
        })
        .collect::<PyResult<Vec<_>>>()?;
    summary.set_item("violations", violations)?;
    summary.set_item("median_us", at(0.5))?;
    summary.set_item("p99_us", at(0.99))?;
    let out = PyDict::new(py);
    out.set_item("summary", summary)?;
    out.set_item(
        "joint_names",
        log.joints.iter().map(|j| j.0.clone()).collect::<Vec<_>>(),
    )?;
    out.set_item("t", PyArray1::from_iter(py, r.iter().map(|x| x.t)))?;
    out.set_item(
        "cycle_us",
        PyArray1::from_iter(py, r.iter().map(|x| x.cycle_us)),
    )?;
    out.set_item("status", r.iter().map(|x| x.status).collect::<Vec<_>>())?;
    out.set_item(
        "conflict",
        r.iter().map(|x| x.conflict.as_str()).collect::<Vec<_>>(),
    )?;
    out.set_item(
        "q",
        stack(py, rows, n, r.iter().flat_map(|x| x.q.iter().copied()))?,
    )?;
    out.set_item(
        "tip",
        stack(py, rows, 3, r.iter().flat_map(|x| x.tip.iter().copied()))?,
    )?;
    let goal = r.iter().flat_map(|x| {
        let g = x.goal.unwrap_or(nalgebra::Vector3::repeat(f64::NAN));
        [g.x, g.y, g.z]
    });
    out.set_item("goal", stack(py, rows, 3, goal)?)?;
    let k = log.room_columns.len();
    out.set_item(
        "rooms",
        stack(py, rows, k, r.iter().flat_map(|x| x.rooms.iter().copied()))?,
    )?;
    out.set_item("room_columns", log.room_columns.clone())?;
    let m = log.slack_columns.len();
    out.set_item(
        "slacks",
        stack(py, rows, m, r.iter().flat_map(|x| x.slacks.iter().copied()))?,
    )?;
    out.set_item("slack_columns", log.slack_columns.clone())?;
    Ok(out)
}
