//! Resizing that keeps capacity. The tableau, the solution and the solver
//! workspaces are resized whenever the fixture set changes shape (a fixture
//! added, removed, activated); through these helpers a shape the controller
//! has had before reuses the memory it had, so such a cycle allocates nothing
//! once the largest set has been seen.

use nalgebra::{DMatrix, DVector};

/// `v` as `len` copies of `value`, reusing its capacity.
pub(crate) fn refill<T: Clone>(v: &mut Vec<T>, len: usize, value: T) {
    v.clear();
    v.resize(len, value);
}

/// `m` as a `rows x cols` matrix of `value`, reusing its storage.
pub(crate) fn reshape(m: &mut DMatrix<f64>, rows: usize, cols: usize, value: f64) {
    let mut data: Vec<f64> = std::mem::replace(m, DMatrix::zeros(0, 0)).data.into();
    refill(&mut data, rows * cols, value);
    *m = DMatrix::from_vec(rows, cols, data);
}

/// `v` as `len` copies of `value`, reusing its storage.
pub(crate) fn relen(v: &mut DVector<f64>, len: usize, value: f64) {
    let mut data: Vec<f64> = std::mem::replace(v, DVector::zeros(0)).data.into();
    refill(&mut data, len, value);
    *v = DVector::from_vec(data);
}
