//! Reading numpy arrays element by element into Rust buffers. The numpy
//! crate's readonly views register each borrow in a table, which allocates on
//! every call; element reads do not, so the per-cycle state writes allocate
//! nothing on the Rust side. Other array-likes (lists, integer arrays) are
//! converted by numpy first.

use numpy::{Ix1, Ix2, PyArray, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

fn as_array<'py, D: numpy::ndarray::Dimension>(
    obj: &Bound<'py, PyAny>,
    what: &str,
) -> PyResult<Bound<'py, PyArray<f64, D>>> {
    if let Ok(a) = obj.cast::<PyArray<f64, D>>() {
        return Ok(a.clone());
    }
    let converted = obj
        .py()
        .import("numpy")?
        .call_method1("asarray", (obj, "float64"))?;
    converted.cast_into::<PyArray<f64, D>>().map_err(|_| {
        PyValueError::new_err(format!(
            "{what} must be a {}-dimensional array of numbers",
            D::NDIM.unwrap_or(0)
        ))
    })
}

/// Copies the 1-D array-like `obj` into `out`, which it must fill exactly.
pub(crate) fn read1(obj: &Bound<'_, PyAny>, what: &str, out: &mut [f64]) -> PyResult<()> {
    let a = as_array::<Ix1>(obj, what)?;
    if a.len() != out.len() {
        return Err(crate::errors::size(what, out.len(), a.len()));
    }
    for (i, slot) in out.iter_mut().enumerate() {
        *slot = a.get_owned([i]).unwrap_or(f64::NAN);
    }
    Ok(())
}

/// Calls `put(row, column, value)` for every entry of the `rows x cols`
/// array-like `obj`.
pub(crate) fn read2(
    obj: &Bound<'_, PyAny>,
    what: &str,
    (rows, cols): (usize, usize),
    mut put: impl FnMut(usize, usize, f64),
) -> PyResult<()> {
    let a = as_array::<Ix2>(obj, what)?;
    if a.shape() != [rows, cols] {
        return Err(PyValueError::new_err(format!(
            "{what} is {rows} x {cols}, not {:?}",
            a.shape()
        )));
    }
    for r in 0..rows {
        for c in 0..cols {
            put(r, c, a.get_owned([r, c]).unwrap_or(f64::NAN));
        }
    }
    Ok(())
}
