//! The Python module `vfc._vfc`, re-exported by the package `vfc`: checking
//! `.vf` files, URDF kinematics, the controller, and simulation. Arrays are
//! numpy `float64`; every Rust error becomes a Python exception with the
//! library's message, and no panic crosses into the interpreter (PyO3 turns
//! one into `PanicException`).
#![forbid(unsafe_code)]

mod arrays;
mod controller;
mod diagnostics;
mod errors;
mod robot;
mod run;

use pyo3::prelude::*;

// Counts this library's own heap allocations (the interpreter's are not
// Rust's), so that the tests can show a cycle makes none.
#[global_allocator]
static ALLOC: vfc::alloc_counter::CountingAllocator = vfc::alloc_counter::CountingAllocator;

/// Heap allocations made by vfc's Rust code on this thread so far (for tests
/// that a cycle makes none).
#[pyfunction]
fn rust_allocations() -> u64 {
    vfc::alloc_counter::allocations()
}

/// The native part of the `vfc` package.
#[pymodule]
fn _vfc(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<diagnostics::Diagnostic>()?;
    m.add_function(wrap_pyfunction!(diagnostics::check, m)?)?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<controller::Controller>()?;
    m.add_class::<controller::Parameters>()?;
    m.add_class::<controller::Cycle>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(rust_allocations, m)?)?;
    Ok(())
}
