//! `vfc.Robot`: a URDF chain's joints, limits, and the pose and Jacobian of its
//! tip or of any link along it.

use crate::errors;
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::collections::HashMap;
use std::path::PathBuf;
use vfc::model::Chain;
use vfc::state::Frame;

/// A serial chain read from a URDF: from ``base`` (default the root link) to
/// ``tip`` (default down the most actuated branch). Poses are in the base
/// link's coordinates, SI units; a Jacobian is 6 x n with rows
/// ``[linear velocity of the origin; angular velocity]``.
#[pyclass(module = "vfc")]
#[derive(Debug, Clone)]
pub struct Robot {
    pub(crate) chain: Chain,
    urdf: String,
    /// Chains from the base to other links, with each of their joints' index
    /// in the full chain.
    links: HashMap<String, (Chain, Vec<usize>)>,
}

/// `q` as a slice of the chain's length.
pub(crate) fn joints<'a>(
    q: &'a PyArrayLike1<'_, f64, AllowTypeChange>,
    n: usize,
) -> PyResult<&'a [f64]> {
    let q = q.as_slice()?;
    if q.len() != n {
        return Err(errors::size("q", n, q.len()));
    }
    Ok(q)
}

/// A 4 x 4 homogeneous transform as a numpy array.
pub(crate) fn matrix4<'py>(
    py: Python<'py>,
    pose: &nalgebra::Isometry3<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let m = pose.to_homogeneous();
    let rows: Vec<f64> = (0..4)
        .flat_map(|r| (0..4).map(move |c| m[(r, c)]))
        .collect();
    PyArray1::from_vec(py, rows).reshape([4, 4])
}

impl Robot {
    /// The chain to `link`, the full chain's columns of its joints, and their
    /// entries of `q`.
    fn at(
        &mut self,
        q: &PyArrayLike1<'_, f64, AllowTypeChange>,
        link: Option<&str>,
    ) -> PyResult<(&mut Chain, Vec<usize>, Vec<f64>)> {
        let n = self.chain.dofs();
        let q = joints(q, n)?.to_vec();
        let (chain, index) = self.chain_to(link)?;
        let columns: Vec<usize> = index.map_or_else(|| (0..n).collect(), <[usize]>::to_vec);
        let sub = columns.iter().map(|&i| q[i]).collect();
        Ok((chain, columns, sub))
    }

    /// The chain to `link` and where its joints sit in the full chain.
    fn chain_to(&mut self, link: Option<&str>) -> PyResult<(&mut Chain, Option<&[usize]>)> {
        let Some(link) = link.filter(|l| *l != self.chain.tip) else {
            return Ok((&mut self.chain, None));
        };
        if !self.links.contains_key(link) {
            let sub = Chain::from_urdf_str(&self.urdf, Some(&self.chain.base), Some(link))
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
            let index: Option<Vec<usize>> = sub
                .joints
                .iter()
                .map(|j| self.chain.joints.iter().position(|k| k.name == j.name))
                .collect();
            let index = index.ok_or_else(|| {
                PyValueError::new_err(format!(
                    "link `{link}` is not on the chain {} -> {}",
                    self.chain.base, self.chain.tip
                ))
            })?;
            self.links.insert(link.to_string(), (sub, index));
        }
        let (chain, index) = self.links.get_mut(link).expect("inserted above");
        Ok((chain, Some(index.as_slice())))
    }
}

#[pymethods]
impl Robot {
    /// Reads the chain from ``base`` to ``tip`` of the URDF at ``path``
    /// (meshes are ignored).
    #[staticmethod]
    #[pyo3(signature = (path, base = None, tip = None))]
    fn from_urdf(path: PathBuf, base: Option<&str>, tip: Option<&str>) -> PyResult<Self> {
        let urdf = std::fs::read_to_string(&path).map_err(|e| {
            pyo3::exceptions::PyOSError::new_err(format!("cannot read `{}`: {e}", path.display()))
        })?;
        let chain = Chain::from_urdf_str(&urdf, base, tip)
            .map_err(|e| PyValueError::new_err(format!("{}: {e}", path.display())))?;
        Ok(Self {
            chain,
            urdf,
            links: HashMap::new(),
        })
    }

    /// The base link.
    #[getter]
    fn base(&self) -> &str {
        &self.chain.base
    }

    /// The tip link.
    #[getter]
    fn tip(&self) -> &str {
        &self.chain.tip
    }

    /// Number of joints of the chain.
    #[getter]
    fn dofs(&self) -> usize {
        self.chain.dofs()
    }

    /// The joints' names, in chain order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.chain.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Lower position limits (rad or m; ``-inf`` for continuous joints).
    #[getter]
    fn lower<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.chain.joints.iter().map(|j| j.lower))
    }

    /// Upper position limits (rad or m).
    #[getter]
    fn upper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.chain.joints.iter().map(|j| j.upper))
    }

    /// Speed limits (rad/s or m/s; ``inf`` when the URDF gives none).
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_iter(py, self.chain.joints.iter().map(|j| j.velocity))
    }

    /// The pose of ``link`` (default the tip) at joint positions ``q``, as a
    /// 4 x 4 homogeneous transform in the base link's coordinates.
    #[pyo3(signature = (q, link = None))]
    fn pose<'py>(
        &mut self,
        py: Python<'py>,
        q: PyArrayLike1<'py, f64, AllowTypeChange>,
        link: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (chain, _, sub) = self.at(&q, link)?;
        matrix4(py, &chain.pose(&sub))
    }

    /// The 6 x n Jacobian of ``link`` (default the tip) at ``q``: one column
    /// per joint of the whole chain, zero for joints beyond the link.
    #[pyo3(signature = (q, link = None))]
    fn jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: PyArrayLike1<'py, f64, AllowTypeChange>,
        link: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.chain.dofs();
        let (chain, columns, sub) = self.at(&q, link)?;
        let mut frame = Frame::new(columns.len());
        chain.update(&sub, &[], &mut frame);
        let mut out = vec![0.0; 6 * n];
        for (c, &i) in columns.iter().enumerate() {
            for r in 0..6 {
                out[r * n + i] = frame.jacobian[(r, c)];
            }
        }
        PyArray1::from_vec(py, out).reshape([6, n])
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot({} -> {}, {} joints)",
            self.chain.base,
            self.chain.tip,
            self.chain.dofs()
        )
    }
}
