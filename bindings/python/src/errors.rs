//! Raising the package's exceptions (defined in Python, `vfc/errors.py`).

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A `vfc.VfcError` with `message`.
pub(crate) fn vfc_error(py: Python<'_>, message: impl std::fmt::Display) -> PyErr {
    match (message.to_string(),).into_pyobject(py) {
        Ok(args) => raise(py, "VfcError", args),
        Err(e) => e,
    }
}

/// A `vfc.LoadError` with `message` and its diagnostics.
pub(crate) fn load_error(
    py: Python<'_>,
    message: String,
    diagnostics: Vec<crate::diagnostics::Diagnostic>,
) -> PyErr {
    match (message, diagnostics).into_pyobject(py) {
        Ok(args) => raise(py, "LoadError", args),
        Err(e) => e,
    }
}

/// An instance of the package's exception `class` made from `args`.
fn raise(py: Python<'_>, class: &str, args: Bound<'_, pyo3::types::PyTuple>) -> PyErr {
    let made = py
        .import("vfc.errors")
        .and_then(|m| m.getattr(class))
        .and_then(|c| c.call1(args));
    match made {
        Ok(instance) => PyErr::from_value(instance),
        Err(e) => e,
    }
}

/// A `ValueError` saying that `what` has `found` entries where `expected` are needed.
pub(crate) fn size(what: &str, expected: usize, found: usize) -> PyErr {
    PyValueError::new_err(format!(
        "{what} has {found} entries; {expected} are expected"
    ))
}
