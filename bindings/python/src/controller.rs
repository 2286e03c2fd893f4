//! `vfc.Controller`: a controller bound to a robot and a registry, fed the
//! measured state in place and cycled from Python.

use crate::arrays::{read1, read2};
use crate::diagnostics::convert;
use crate::errors::{self, load_error, vfc_error};
use crate::robot::Robot;
use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion, Vector3};
use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyString};
use std::collections::HashMap;
use std::path::PathBuf;
use vfc::dsl::manifest::sensor_kind;
use vfc::optimizer::BackendKind;
use vfc::runtime::{self, Command, Mode};
use vfc::state::{FrameId, JointsId, Registry};

/// A controller over a robot's joints: ``.vf`` files loaded into it, the
/// measured state written in place every cycle, ``dq`` out.
///
/// The registry holds the joint set ``joints`` (the robot's chain, with its
/// limits), the frame ``tip`` (filled from the robot's kinematics by
/// :meth:`set_state`), the extra ``frames`` and the ``sensors`` (name to kind:
/// ``"wrench"``, ``"force"``, ``"torque"``, ``"scalar"`` or ``"vector[k]"``).
/// ``mode`` is ``"position"`` (``dq`` is this cycle's increment) or
/// ``"velocity"`` (``dq / dt``). ``on_conflict`` is ``"recover"`` (when
/// fixtures cannot all hold, the step back of the priority levels: status
/// ``"recovering"``) or ``"hold_still"`` (status ``"infeasible"``, ``dq = 0``).
#[pyclass(module = "vfc", unsendable)]
pub struct Controller {
    controller: runtime::Controller,
    registry: Registry,
    robot: Robot,
    joints: JointsId,
    tip: FrameId,
    frames: HashMap<String, FrameId>,
    sensors: HashMap<String, vfc::state::SensorId>,
    /// The joint positions and velocities of the last `set_state`, for the
    /// kinematics (sized once, so that a state write allocates nothing).
    q: Vec<f64>,
    qd: Vec<f64>,
}

/// The outcome of one cycle.
#[pyclass(module = "vfc", frozen, get_all)]
pub struct Cycle {
    /// The joint command (zeros unless the status is ``"optimal"`` or
    /// ``"recovering"``).
    dq: Py<PyArray1<f64>>,
    /// ``"optimal"``, ``"recovering"`` (fixtures in conflict: ``dq`` is the
    /// step back that the priority levels allow), ``"infeasible"``,
    /// ``"refused"`` (a bad state), ...
    status: Py<PyString>,
    /// Names of the fixtures whose rows were relaxed (recovering) or conflict
    /// (infeasible).
    conflicts: Py<PyList>,
    /// Why the cycle was refused (the state check's message), else ``None``.
    message: Option<String>,
}

#[pymethods]
impl Cycle {
    fn __repr__(&self) -> String {
        format!(
            "Cycle(status={}, conflicts={})",
            self.status, self.conflicts
        )
    }
}

/// The runtime parameters of the loaded files, by name: ``params["reach"] =
/// "20 cm"`` sets one (checked, applied at the next cycle); reading gives the
/// current value as ``.vf`` text.
#[pyclass(module = "vfc")]
pub struct Parameters {
    inner: runtime::Parameters,
}

#[pymethods]
impl Parameters {
    fn __getitem__(&self, name: &str) -> PyResult<String> {
        self.inner
            .get(name)
            .map(|v| v.to_string())
            .ok_or_else(|| PyKeyError::new_err(unknown(name, &self.inner.names())))
    }

    fn __setitem__(&self, py: Python<'_>, name: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let text = match value.extract::<String>() {
            Ok(t) => t,
            Err(_) => value.str()?.to_string(),
        };
        self.inner.set(name, &text).map_err(|e| match e {
            runtime::ParameterError::Unknown { .. } => PyKeyError::new_err(e.to_string()),
            _ => vfc_error(py, e),
        })
    }

    fn __contains__(&self, name: &str) -> bool {
        self.inner.get(name).is_some()
    }

    fn __len__(&self) -> usize {
        self.inner.names().len()
    }

    fn __iter__(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let names = pyo3::types::PyList::new(py, self.inner.names())?;
        Ok(names.try_iter()?.into_any().unbind())
    }

    /// The declared names.
    fn keys(&self) -> Vec<String> {
        self.inner.names()
    }
}

fn unknown(name: &str, known: &[String]) -> String {
    if known.is_empty() {
        format!("no runtime parameter `{name}`; the loaded files declare none")
    } else {
        let known: Vec<String> = known.iter().map(|k| format!("`{k}`")).collect();
        format!(
            "no runtime parameter `{name}`; the loaded files declare {}",
            known.join(", ")
        )
    }
}

/// A 4 x 4 homogeneous transform as a pose; NaN stays NaN (the state check
/// refuses it), a non-rotation is an error.
/// `"recover"` or `"hold_still"`.
fn conflict_policy(text: &str) -> PyResult<runtime::OnConflict> {
    match text {
        "recover" => Ok(runtime::OnConflict::Recover),
        "hold_still" => Ok(runtime::OnConflict::HoldStill),
        other => Err(PyValueError::new_err(format!(
            "on_conflict is \"recover\" or \"hold_still\", not {other:?}"
        ))),
    }
}

fn pose_of(m: &Bound<'_, PyAny>) -> PyResult<Isometry3<f64>> {
    let mut h = Matrix4::zeros();
    read2(m, "a pose", (4, 4), |r, c, v| h[(r, c)] = v)?;
    let r: Matrix3<f64> = h.fixed_view::<3, 3>(0, 0).into_owned();
    let t = Vector3::new(h[(0, 3)], h[(1, 3)], h[(2, 3)]);
    if r.iter().chain(t.iter()).all(|v| v.is_finite())
        && (r.transpose() * r - Matrix3::identity()).amax() > 1e-6
    {
        return Err(PyValueError::new_err(
            "the pose's upper-left 3 x 3 block is not a rotation",
        ));
    }
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(Translation3::from(t), rotation))
}

impl Controller {
    fn frame(&self, name: &str) -> PyResult<FrameId> {
        if name == "tip" {
            return Ok(self.tip);
        }
        self.frames.get(name).copied().ok_or_else(|| {
            let mut known: Vec<&str> = self.frames.keys().map(String::as_str).collect();
            known.sort_unstable();
            PyKeyError::new_err(format!(
                "no frame `{name}`; the controller has tip{}{}",
                if known.is_empty() { "" } else { ", " },
                known.join(", ")
            ))
        })
    }

    fn fixture(&self, name: &str) -> PyResult<runtime::FixtureId> {
        self.controller
            .id(name)
            .ok_or_else(|| PyKeyError::new_err(format!("no fixture `{name}` is loaded")))
    }

    fn send(&self, py: Python<'_>, command: Command) -> PyResult<()> {
        self.controller
            .sender()
            .send(command)
            .map_err(|e| vfc_error(py, e))
    }

    fn loaded(
        &self,
        py: Python<'_>,
        result: Result<runtime::Loaded, runtime::LoadError>,
    ) -> PyResult<Vec<crate::diagnostics::Diagnostic>> {
        match result {
            Ok(loaded) => Ok(convert(&loaded.warnings, &loaded.sources)),
            Err(e) => Err(load_error(
                py,
                e.to_string(),
                convert(&e.diagnostics, &e.sources),
            )),
        }
    }
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (robot, frames = Vec::new(), sensors = HashMap::new(), backend = "dense", mode = "position", dt = None, on_conflict = "recover"))]
    fn new(
        robot: &Robot,
        frames: Vec<String>,
        sensors: HashMap<String, String>,
        backend: &str,
        mode: &str,
        dt: Option<f64>,
        on_conflict: &str,
    ) -> PyResult<Self> {
        let on_conflict = conflict_policy(on_conflict)?;
        let value = |e: vfc::state::StateError| PyValueError::new_err(e.to_string());
        let backend: BackendKind = backend
            .parse()
            .map_err(|e: vfc::optimizer::UnknownBackend| PyValueError::new_err(e.to_string()))?;
        let mode = match (mode, dt) {
            ("position", _) => Mode::Position,
            ("velocity", Some(dt)) if dt.is_finite() && dt > 0.0 => Mode::Velocity { dt },
            ("velocity", _) => {
                return Err(PyValueError::new_err(
                    "velocity mode needs the cycle time `dt` in s (> 0)",
                ));
            }
            (other, _) => {
                return Err(PyValueError::new_err(format!(
                    "mode is \"position\" or \"velocity\", not {other:?}"
                )));
            }
        };
        let mut registry = Registry::new();
        let joints = registry
            .add_joints("joints", robot.chain.joint_state().map_err(value)?)
            .map_err(value)?;
        let tip = registry.add_frame("tip", joints).map_err(value)?;
        let mut frame_ids = HashMap::new();
        for name in frames {
            let id = registry.add_frame(&name, joints).map_err(value)?;
            frame_ids.insert(name, id);
        }
        let mut sensor_ids = HashMap::new();
        for (name, kind) in sensors {
            let kind = sensor_kind(&kind).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "sensor `{name}` has kind `{kind}`; kinds are wrench, force, torque, scalar and vector[k]"
                ))
            })?;
            let id = registry.add_sensor(&name, kind).map_err(value)?;
            sensor_ids.insert(name, id);
        }
        let mut controller = runtime::Controller::new(robot.chain.dofs(), backend);
        controller.mode = mode;
        controller.on_conflict = on_conflict;
        Ok(Self {
            controller,
            registry,
            robot: robot.clone(),
            joints,
            tip,
            frames: frame_ids,
            sensors: sensor_ids,
            q: vec![0.0; robot.chain.dofs()],
            qd: vec![0.0; robot.chain.dofs()],
        })
    }

    /// Loads the ``.vf`` file at ``path``, checked against this controller's
    /// registry; returns its warnings. Raises :class:`vfc.LoadError` (with the
    /// diagnostics) on any error, and then nothing changes.
    fn load_file(
        &mut self,
        py: Python<'_>,
        path: PathBuf,
    ) -> PyResult<Vec<crate::diagnostics::Diagnostic>> {
        let result = self.controller.load_file(&path, &self.registry);
        self.loaded(py, result)
    }

    /// Loads ``.vf`` text (``path`` names it in messages and anchors includes).
    #[pyo3(signature = (text, path = "<string>"))]
    fn load_str(
        &mut self,
        py: Python<'_>,
        text: &str,
        path: &str,
    ) -> PyResult<Vec<crate::diagnostics::Diagnostic>> {
        let result = self.controller.load_str(path, text, &self.registry);
        self.loaded(py, result)
    }

    /// The loaded files' runtime parameters, by name.
    #[getter]
    fn parameters(&self) -> Parameters {
        Parameters {
            inner: self.controller.parameters(),
        }
    }

    /// The joints' names, in the order of ``q`` and ``dq``.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.registry.joints(self.joints).names().to_vec()
    }

    /// What a cycle whose fixtures cannot all hold does: ``"recover"`` or
    /// ``"hold_still"``.
    #[getter]
    fn on_conflict(&self) -> &'static str {
        match self.controller.on_conflict {
            runtime::OnConflict::HoldStill => "hold_still",
            _ => "recover",
        }
    }

    #[setter(on_conflict)]
    fn set_on_conflict(&mut self, policy: &str) -> PyResult<()> {
        self.controller.on_conflict = conflict_policy(policy)?;
        Ok(())
    }

    /// The priority levels of fixture ``name``'s rows: ``(constraints,
    /// costs)``; smaller is more important.
    fn priority(&self, name: &str) -> PyResult<(u8, u8)> {
        let p = self
            .controller
            .priority(self.fixture(name)?)
            .ok_or_else(|| PyKeyError::new_err(format!("no fixture `{name}` is loaded")))?;
        Ok((p.constraints, p.costs))
    }

    /// Puts every row of fixture ``name`` at priority ``level`` (1 to 255, 1
    /// most important), or back at the default levels with ``None``.
    #[pyo3(signature = (name, level))]
    fn set_priority(&mut self, name: &str, level: Option<i64>) -> PyResult<()> {
        let level = match level {
            None => None,
            Some(l @ 1..=255) => Some(l as u8),
            Some(l) => {
                return Err(PyValueError::new_err(format!(
                    "priority {l} is not a level; levels are 1 (most important) to 255, or None for the defaults"
                )));
            }
        };
        let id = self.fixture(name)?;
        self.controller.set_priority(id, level);
        Ok(())
    }

    /// Every fixture violated or relaxed since it was loaded, as dicts:
    /// ``name``, ``source`` (``file:line:column``), ``first_cycle``,
    /// ``last_cycle`` (cycles count from 1), ``cycles``, ``relaxed_cycles``,
    /// ``worst_depth`` (in ``unit``: ``"m"``, ``"rad"`` or ``"1"``),
    /// ``worst_cycle``, ``soft``, ``depth`` (in the last cycle it was seen),
    /// ``overshoots`` (cycles deeper than the step before allowed: the motion
    /// left what the linearised rows kept) and ``text`` (one line for a log).
    fn violations<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, pyo3::types::PyDict>>> {
        self.controller
            .violations()
            .map(|v| {
                let d = pyo3::types::PyDict::new(py);
                d.set_item("name", v.name)?;
                d.set_item("source", v.source)?;
                d.set_item("first_cycle", v.first_cycle)?;
                d.set_item("last_cycle", v.last_cycle)?;
                d.set_item("cycles", v.cycles)?;
                d.set_item("relaxed_cycles", v.relaxed_cycles)?;
                d.set_item("worst_depth", v.worst_depth)?;
                d.set_item("worst_cycle", v.worst_cycle)?;
                d.set_item("unit", v.unit)?;
                d.set_item("soft", v.soft)?;
                d.set_item("depth", v.depth)?;
                d.set_item("overshoots", v.overshoots)?;
                d.set_item("text", v.to_string())?;
                Ok(d)
            })
            .collect()
    }

    /// Lets fixture ``name`` take part from the next cycle on.
    fn activate(&self, py: Python<'_>, name: &str) -> PyResult<()> {
        self.send(py, Command::Activate(self.fixture(name)?))
    }

    /// Leaves fixture ``name`` out from the next cycle on (it stays loaded).
    fn deactivate(&self, py: Python<'_>, name: &str) -> PyResult<()> {
        self.send(py, Command::Deactivate(self.fixture(name)?))
    }

    /// Writes the measured joint positions ``q`` (and velocities ``qd``, default
    /// zero) and the ``tip`` frame's pose, Jacobian and twist from the robot's
    /// kinematics at ``q``.
    #[pyo3(signature = (q, qd = None))]
    fn set_state(&mut self, q: &Bound<'_, PyAny>, qd: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        read1(q, "q", &mut self.q)?;
        match qd {
            Some(qd) => read1(qd, "qd", &mut self.qd)?,
            None => self.qd.fill(0.0),
        }
        let state = self.registry.joints_mut(self.joints);
        state.position.copy_from_slice(&self.q);
        state.velocity.copy_from_slice(&self.qd);
        let frame = self.registry.frame_mut(self.tip);
        self.robot.chain.update(&self.q, &self.qd, frame);
        self.registry.update_derived();
        Ok(())
    }

    /// Writes frame ``name``'s pose (a 4 x 4 transform in the base frame) and,
    /// if given, its 6 x n Jacobian.
    #[pyo3(signature = (name, pose, jacobian = None))]
    fn set_frame(
        &mut self,
        name: &str,
        pose: &Bound<'_, PyAny>,
        jacobian: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let id = self.frame(name)?;
        let pose = pose_of(pose)?;
        let n = self.robot.chain.dofs();
        let frame = self.registry.frame_mut(id);
        if let Some(j) = jacobian {
            read2(j, "the frame's Jacobian", (6, n), |r, c, v| {
                frame.jacobian[(r, c)] = v;
            })?;
        }
        frame.pose = pose;
        self.registry.update_derived();
        Ok(())
    }

    /// Writes sensor ``name``'s values (6 for a wrench: force then torque).
    fn set_sensor(&mut self, name: &str, values: &Bound<'_, PyAny>) -> PyResult<()> {
        let id = *self.sensors.get(name).ok_or_else(|| {
            let mut known: Vec<&str> = self.sensors.keys().map(String::as_str).collect();
            known.sort_unstable();
            PyKeyError::new_err(format!(
                "no sensor `{name}`; the controller has {}",
                if known.is_empty() {
                    "none".to_string()
                } else {
                    known.join(", ")
                }
            ))
        })?;
        let sensor = self.registry.sensor_mut(id);
        read1(values, "the sensor's values", sensor.values.as_mut_slice())?;
        self.registry.update_derived();
        Ok(())
    }

    /// Runs one cycle on the state written so far. ``out``, an array of n
    /// float64, receives ``dq`` instead of a new array.
    #[pyo3(signature = (out = None))]
    fn cycle<'py>(
        &mut self,
        py: Python<'py>,
        out: Option<Bound<'py, PyArray1<f64>>>,
    ) -> PyResult<Cycle> {
        let n = self.robot.chain.dofs();
        let (status, message) = match self.controller.cycle(&self.registry) {
            Ok(sol) => (sol.status.name(), None),
            Err(e) => ("refused", Some(e.to_string())),
        };
        let x = self.controller.optimizer().solution().x.as_slice();
        let fresh = PyArray1::from_slice(py, x);
        let dq = match out {
            Some(out) => {
                if out.len() != n {
                    return Err(errors::size("out", n, out.len()));
                }
                fresh.copy_to(&out)?;
                out
            }
            None => fresh,
        };
        Ok(Cycle {
            dq: dq.unbind(),
            status: PyString::intern(py, status).unbind(),
            conflicts: PyList::new(py, self.controller.conflicting_fixtures())?.unbind(),
            message,
        })
    }

    /// Per active fixture of the last cycle: ``name``, ``rooms`` (of its
    /// constraint rows at the start of the cycle, in ``unit``, m or rad, not
    /// scaled by the approach gain; negative: outside by that much; hard joint
    /// limits, written as joint bounds, give the smallest room of their
    /// bounds), ``margins`` (after the step, as the optimizer sees them: 0
    /// binds, negative is violated), ``residuals`` (of its objective rows),
    /// ``slacks`` and ``binding``.
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, pyo3::types::PyDict>>> {
        self.controller
            .report()
            .map(|r| {
                let d = pyo3::types::PyDict::new(py);
                d.set_item("name", r.name)?;
                d.set_item("rooms", PyArray1::from_iter(py, r.rooms()))?;
                d.set_item("unit", r.unit)?;
                d.set_item("margins", PyArray1::from_iter(py, r.margins()))?;
                d.set_item("residuals", PyArray1::from_iter(py, r.residuals()))?;
                d.set_item("slacks", PyArray1::from_slice(py, r.slacks()))?;
                d.set_item("binding", r.binding(1e-9))?;
                Ok(d)
            })
            .collect()
    }

    /// Times ``cycles`` cycles on the state written last, in Rust alone (no
    /// Python in between); returns each cycle's time in µs.
    fn benchmark<'py>(&mut self, py: Python<'py>, cycles: usize) -> Bound<'py, PyArray1<f64>> {
        let mut times = vec![0.0; cycles];
        for t in &mut times {
            let start = std::time::Instant::now();
            let _ = self.controller.cycle(&self.registry);
            *t = start.elapsed().as_secs_f64() * 1e6;
        }
        PyArray1::from_vec(py, times)
    }

    /// The last cycle's problem as a dict in the ``vfc solve`` form.
    fn dump<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?
            .call_method1("loads", (self.controller.dump().to_string(),))
    }
}
