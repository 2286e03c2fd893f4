//! The C ABI of vfc. `include/vfc.h` declares every function here; a test
//! keeps the two in step.
//!
//! Conventions: opaque handles made by `*_new`/`*_from_*` and freed by
//! `*_free`; every array comes with its length; matrices are row-major
//! (a 4 x 4 pose, a 6 x n Jacobian); every call returns a `vfc_status`
//! (`VFC_OK` = 0) and leaves a message for `vfc_last_error`, kept per thread.
//! Null pointers, wrong sizes, bad UTF-8 and unknown names are statuses; a
//! panic is caught at the boundary and becomes `VFC_PANIC`.
//!
//! `unsafe` is allowed in this crate only: reading the caller's pointers is
//! what a C ABI is. Each read goes through `slice`/`text` below, which check
//! for null first; lengths are the caller's promise, as in any C API.

#![allow(
    clippy::not_unsafe_ptr_arg_deref,
    reason = "a C ABI: pointers are checked for null, and their validity beyond that is the C caller's contract, stated in vfc.h"
)]

mod ffi;
mod remote;
mod robot;

use ffi::{Status, catch, fail, out_slice, run, slice, text};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::ffi::c_char;
use vfc::model::Chain;
use vfc::optimizer::BackendKind;
use vfc::runtime::{Command, Controller};
use vfc::state::{FrameId, JointsId, Registry, SensorId};

pub use ffi::vfc_last_error;
pub use remote::VfcRemote;

// Counts the library's own heap allocations, so that a C program can check
// that `vfc_cycle` makes none (`vfc_allocations`).
#[global_allocator]
static ALLOC: vfc::alloc_counter::CountingAllocator = vfc::alloc_counter::CountingAllocator;

/// A URDF chain: joints, limits, kinematics.
pub struct VfcRobot {
    chain: Chain,
    /// The file's text, for the chains to other links (`vfc_robot_link`).
    urdf: String,
}

/// A controller with its registry: joint set `joints`, frame `tip` (from the
/// robot's kinematics), extra frames and sensors.
pub struct VfcController {
    controller: Controller,
    registry: Registry,
    chain: Chain,
    joints: JointsId,
    tip: FrameId,
    /// The extra frames by name (a handful: a scan beats hashing the name).
    frames: Vec<(String, FrameId)>,
    sensors: HashMap<String, SensorId>,
    q: Vec<f64>,
    qd: Vec<f64>,
    /// Diagnostics of the last load: (code, severity, message, file, line, column).
    diagnostics: Vec<Diagnostic>,
    rendered: std::ffi::CString,
    /// The fixtures' names as C strings, made when the set is loaded, so that
    /// naming a conflict allocates nothing in the cycle.
    names: Vec<std::ffi::CString>,
    /// Indices into `names` of the last cycle's conflicting fixtures.
    conflicts: Vec<usize>,
    /// The strings of the last `vfc_violation`.
    violation: [std::ffi::CString; 3],
}

struct Diagnostic {
    code: std::ffi::CString,
    severity: std::ffi::CString,
    message: std::ffi::CString,
    file: std::ffi::CString,
    line: usize,
    column: usize,
}

/// One diagnostic as C sees it; the strings live until the next load or free.
#[repr(C)]
pub struct VfcDiagnostic {
    /// Stable code, such as `E0101`.
    pub code: *const c_char,
    /// `error` or `warning`.
    pub severity: *const c_char,
    /// What is wrong.
    pub message: *const c_char,
    /// The file of the primary location.
    pub file: *const c_char,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
}

/// Outcome of `vfc_cycle` (its return value when it ran).
pub const VFC_CYCLE_OPTIMAL: i32 = 0;
/// The fixtures cannot all hold: dq is zero, `vfc_conflict` names them.
pub const VFC_CYCLE_INFEASIBLE: i32 = 1;
/// The state failed the safety check (NaN, a joint past its limits): dq is zero.
pub const VFC_CYCLE_REFUSED: i32 = 2;
/// Any other unsolved cycle (iteration limit, numerical trouble): dq is zero.
pub const VFC_CYCLE_UNSOLVED: i32 = 3;
/// The fixtures cannot all hold: dq is the step back that the priority levels
/// allow, `vfc_conflict` names the fixtures relaxed.
pub const VFC_CYCLE_RECOVERING: i32 = 4;

/// `vfc_set_on_conflict`: relax by the priority levels (the default).
pub const VFC_RECOVER: i32 = 0;
/// `vfc_set_on_conflict`: hold still (`VFC_CYCLE_INFEASIBLE`).
pub const VFC_HOLD_STILL: i32 = 1;

/// One violated or relaxed fixture as C sees it (`vfc_violation`); the
/// strings live until the next `vfc_violation` call, load or free.
#[repr(C)]
pub struct VfcViolation {
    /// The fixture's name.
    pub name: *const c_char,
    /// Where it is written, `file:line:column`, or empty.
    pub source: *const c_char,
    /// The unit of the depths: `m`, `rad` or `1`.
    pub unit: *const c_char,
    /// First and last cycle it was violated or relaxed in (from 1).
    pub first_cycle: u64,
    /// See `first_cycle`.
    pub last_cycle: u64,
    /// Cycles violated or relaxed, and of them relaxed.
    pub cycles: u64,
    /// See `cycles`.
    pub relaxed_cycles: u64,
    /// The worst depth, in `unit`.
    pub worst_depth: f64,
    /// Whether that was on a soft row.
    pub soft: bool,
    /// Cycles deeper than the step before allowed: the motion left what the
    /// linearised rows kept (lower the gain, or cap the step).
    pub overshoots: u64,
}

fn cstring(s: &str) -> std::ffi::CString {
    std::ffi::CString::new(s.replace('\0', " ")).unwrap_or_default()
}

/// The caller's text `p`, which must not be null.
fn required<'a>(p: *const c_char, what: &str) -> Result<&'a str, Status> {
    text(p, what)?.ok_or_else(|| fail(Status::Null, &format!("{what} is null")))
}

/// Sets runtime parameter `name` to `value` through `parameters`.
fn set_parameter(
    parameters: &vfc::runtime::Parameters,
    name: *const c_char,
    value: *const c_char,
) -> Result<(), Status> {
    let (name, value) = (required(name, "name")?, required(value, "value")?);
    parameters.set(name, value).map_err(|e| match e {
        vfc::runtime::ParameterError::Unknown { .. } => fail(Status::Name, &e.to_string()),
        _ => fail(Status::Value, &e.to_string()),
    })
}

/// Queues the (de)activation of fixture `id`.
fn send_activation(
    sender: &vfc::runtime::CommandSender,
    id: vfc::runtime::FixtureId,
    on: bool,
) -> Result<(), Status> {
    let command = if on {
        Command::Activate(id)
    } else {
        Command::Deactivate(id)
    };
    sender
        .send(command)
        .map_err(|e| fail(Status::Value, &e.to_string()))
}

fn robot_mut<'a>(r: *mut VfcRobot) -> Result<&'a mut VfcRobot, Status> {
    // SAFETY: non-null pointers are handles made by `vfc_robot_from_urdf`.
    unsafe { r.as_mut() }.ok_or_else(|| fail(Status::Null, "the robot handle is null"))
}

fn controller_mut<'a>(c: *mut VfcController) -> Result<&'a mut VfcController, Status> {
    // SAFETY: non-null pointers are handles made by `vfc_controller_new`.
    unsafe { c.as_mut() }.ok_or_else(|| fail(Status::Null, "the controller handle is null"))
}

fn check_len(what: &str, expected: usize, found: usize) -> Result<(), Status> {
    if expected == found {
        Ok(())
    } else {
        Err(fail(
            Status::Size,
            &format!("{what} has {found} entries; {expected} are expected"),
        ))
    }
}

/// A controller over `robot`'s joints, with the frames `frames[0..nframes]`
/// (besides `tip`) and the sensors `sensor_names[i]` of kind
/// `sensor_kinds[i]` (`wrench`, `force`, `torque`, `scalar`, `vector[k]`).
/// Either list may be null when its count is 0.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_controller_new(
    robot: *const VfcRobot,
    frames: *const *const c_char,
    nframes: usize,
    sensor_names: *const *const c_char,
    sensor_kinds: *const *const c_char,
    nsensors: usize,
    out: *mut *mut VfcController,
) -> Status {
    catch(|| {
        // SAFETY: non-null pointers are handles made by `vfc_robot_from_urdf`.
        let robot = unsafe { robot.as_ref() }
            .ok_or_else(|| fail(Status::Null, "the robot handle is null"))?;
        if out.is_null() {
            return Err(fail(Status::Null, "out is null"));
        }
        let state = |e: vfc::state::StateError| fail(Status::Value, &e.to_string());
        let chain = robot.chain.clone();
        let mut registry = Registry::new();
        let joints = registry
            .add_joints("joints", chain.joint_state().map_err(state)?)
            .map_err(state)?;
        let tip = registry.add_frame("tip", joints).map_err(state)?;
        let mut frame_ids = Vec::new();
        for &name in slice(frames, nframes, "frames")? {
            let name = required(name, "a frame name")?;
            frame_ids.push((
                name.to_string(),
                registry.add_frame(name, joints).map_err(state)?,
            ));
        }
        let mut sensor_ids = HashMap::new();
        let names = slice(sensor_names, nsensors, "sensor_names")?;
        let kinds = slice(sensor_kinds, nsensors, "sensor_kinds")?;
        for (&name, &kind) in names.iter().zip(kinds) {
            let name = required(name, "a sensor name")?;
            let kind_text = required(kind, "a sensor kind")?;
            let kind = vfc::dsl::manifest::sensor_kind(kind_text).ok_or_else(|| {
                fail(
                    Status::Value,
                    &format!("sensor `{name}` has kind `{kind_text}`; kinds are wrench, force, torque, scalar and vector[k]"),
                )
            })?;
            sensor_ids.insert(
                name.to_string(),
                registry.add_sensor(name, kind).map_err(state)?,
            );
        }
        let n = chain.dofs();
        let ctl = VfcController {
            controller: Controller::new(n, BackendKind::Dense),
            registry,
            chain,
            joints,
            tip,
            frames: frame_ids,
            sensors: sensor_ids,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            diagnostics: Vec::new(),
            rendered: std::ffi::CString::default(),
            names: Vec::new(),
            conflicts: Vec::with_capacity(64),
            violation: Default::default(),
        };
        // SAFETY: `out` is non-null (checked) and points to the caller's slot.
        unsafe { *out = Box::into_raw(Box::new(ctl)) };
        Ok(())
    })
}

/// Frees a controller (null is ignored).
#[unsafe(no_mangle)]
pub extern "C" fn vfc_controller_free(controller: *mut VfcController) {
    if !controller.is_null() {
        // SAFETY: made by `vfc_controller_new`, freed once by the caller.
        drop(unsafe { Box::from_raw(controller) });
    }
}

fn keep_diagnostics(
    c: &mut VfcController,
    diagnostics: &[vfc::dsl::diagnostic::Diagnostic],
    sources: &vfc::dsl::diagnostic::Sources,
) {
    let json = vfc::dsl::render::json(diagnostics, sources);
    c.diagnostics = json["diagnostics"]
        .as_array()
        .map(|items| {
            items
                .iter()
                .map(|v| {
                    let s = |k: &str| cstring(v[k].as_str().unwrap_or_default());
                    Diagnostic {
                        code: s("code"),
                        severity: s("severity"),
                        message: s("message"),
                        file: s("file"),
                        line: v["line"].as_u64().unwrap_or(0) as usize,
                        column: v["column"].as_u64().unwrap_or(0) as usize,
                    }
                })
                .collect()
        })
        .unwrap_or_default();
    c.rendered = cstring(&vfc::dsl::render::human(diagnostics, sources, false, 100));
}

fn loaded(
    c: &mut VfcController,
    result: Result<vfc::runtime::Loaded, vfc::runtime::LoadError>,
) -> Result<(), Status> {
    match result {
        Ok(l) => {
            keep_diagnostics(c, &l.warnings, &l.sources);
            // The set's names as C strings, for conflicts without allocation.
            c.names.clear();
            let names: Vec<_> = c.controller.fixtures().map(|(_, n)| cstring(n)).collect();
            c.names.extend(names);
            Ok(())
        }
        Err(e) => {
            keep_diagnostics(c, &e.diagnostics, &e.sources);
            Err(fail(Status::Load, &e.to_string()))
        }
    }
}

/// Loads the `.vf` file at `path` (all or nothing). On `VFC_LOAD` the
/// diagnostics are kept: `vfc_diagnostic_count`, `vfc_diagnostic`,
/// `vfc_diagnostics_text`.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_load_file(controller: *mut VfcController, path: *const c_char) -> Status {
    catch(|| {
        let c = controller_mut(controller)?;
        let path = required(path, "path")?;
        let result = c.controller.load_file(path, &c.registry);
        loaded(c, result)
    })
}

/// Loads `.vf` text; `path` (may be null) names it in messages.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_load_str(
    controller: *mut VfcController,
    source: *const c_char,
    path: *const c_char,
) -> Status {
    catch(|| {
        let c = controller_mut(controller)?;
        let source = required(source, "source")?;
        let path = text(path, "path")?.unwrap_or("<string>");
        let result = c.controller.load_str(path, source, &c.registry);
        loaded(c, result)
    })
}

/// Diagnostics (errors or warnings) of the last load.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_diagnostic_count(controller: *const VfcController) -> usize {
    // SAFETY: non-null pointers are handles made by `vfc_controller_new`.
    unsafe { controller.as_ref() }.map_or(0, |c| c.diagnostics.len())
}

/// Diagnostic `i` of the last load into `out`.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_diagnostic(
    controller: *const VfcController,
    i: usize,
    out: *mut VfcDiagnostic,
) -> Status {
    catch(|| {
        // SAFETY: non-null pointers are handles made by `vfc_controller_new`.
        let c = unsafe { controller.as_ref() }
            .ok_or_else(|| fail(Status::Null, "the controller handle is null"))?;
        let d = c.diagnostics.get(i).ok_or_else(|| {
            fail(
                Status::Size,
                &format!("no diagnostic {i}; there are {}", c.diagnostics.len()),
            )
        })?;
        // SAFETY: checked for null; the caller's struct.
        let out = unsafe { out.as_mut() }.ok_or_else(|| fail(Status::Null, "out is null"))?;
        *out = VfcDiagnostic {
            code: d.code.as_ptr(),
            severity: d.severity.as_ptr(),
            message: d.message.as_ptr(),
            file: d.file.as_ptr(),
            line: d.line,
            column: d.column,
        };
        Ok(())
    })
}

/// The last load's diagnostics rendered as `vfc check` prints them (empty
/// when there were none; "" for a null handle). Valid until the next load.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_diagnostics_text(controller: *const VfcController) -> *const c_char {
    // SAFETY: non-null pointers are handles made by `vfc_controller_new`.
    unsafe { controller.as_ref() }.map_or(c"".as_ptr(), |c| c.rendered.as_ptr())
}

/// Sets runtime parameter `name` to the `.vf` value `value` (`"20 cm"`);
/// checked, applied at the next cycle.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_set_parameter(
    controller: *mut VfcController,
    name: *const c_char,
    value: *const c_char,
) -> Status {
    catch(|| {
        let c = controller_mut(controller)?;
        set_parameter(&c.controller.parameters(), name, value)
    })
}

fn activation(controller: *mut VfcController, name: *const c_char, on: bool) -> Status {
    catch(|| {
        let c = controller_mut(controller)?;
        let name = required(name, "name")?;
        let id = c
            .controller
            .id(name)
            .ok_or_else(|| fail(Status::Name, &format!("no fixture `{name}` is loaded")))?;
        send_activation(&c.controller.sender(), id, on)
    })
}

/// Lets fixture `name` take part from the next cycle on.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_activate(controller: *mut VfcController, name: *const c_char) -> Status {
    activation(controller, name, true)
}

/// Leaves fixture `name` out from the next cycle on.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_deactivate(controller: *mut VfcController, name: *const c_char) -> Status {
    activation(controller, name, false)
}

/// Copies the caller's joint positions and velocities (`qd` null: zero) into
/// the controller's buffers and its registry.
fn write_joints(
    c: &mut VfcController,
    q: *const f64,
    qd: *const f64,
    n: usize,
) -> Result<(), Status> {
    check_len("q", c.q.len(), n)?;
    c.q.copy_from_slice(slice(q, n, "q")?);
    if qd.is_null() {
        c.qd.fill(0.0);
    } else {
        c.qd.copy_from_slice(slice(qd, n, "qd")?);
    }
    let joints = c.registry.joints_mut(c.joints);
    joints.position.copy_from_slice(&c.q);
    joints.velocity.copy_from_slice(&c.qd);
    Ok(())
}

/// Writes the joint positions `q` and velocities `qd` (may be null: zero), `n`
/// of each, and the `tip` frame from the robot's kinematics. Allocates nothing.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_set_state(
    controller: *mut VfcController,
    q: *const f64,
    qd: *const f64,
    n: usize,
) -> Status {
    catch(|| {
        let c = controller_mut(controller)?;
        write_joints(c, q, qd, n)?;
        let tip = c.registry.frame_mut(c.tip);
        c.chain.update(&c.q, &c.qd, tip);
        Ok(())
    })
}

/// Writes only the joint positions `q` and velocities `qd` (may be null:
/// zero), for a controller whose frames come from the caller's own
/// kinematics (`vfc_set_frame` on `tip`, as from libfranka's model).
#[unsafe(no_mangle)]
pub extern "C" fn vfc_set_joints(
    controller: *mut VfcController,
    q: *const f64,
    qd: *const f64,
    n: usize,
) -> Status {
    catch(|| write_joints(controller_mut(controller)?, q, qd, n))
}

/// Writes frame `name`'s pose (row-major 4 x 4, 16 doubles) and, unless
/// `jacobian` is null, its row-major 6 x n Jacobian (`len` = 6 n).
#[unsafe(no_mangle)]
pub extern "C" fn vfc_set_frame(
    controller: *mut VfcController,
    name: *const c_char,
    pose: *const f64,
    jacobian: *const f64,
    len: usize,
) -> Status {
    catch(|| {
        let c = controller_mut(controller)?;
        let name = required(name, "name")?;
        let id = if name == "tip" {
            c.tip
        } else {
            c.frames
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, id)| *id)
                .ok_or_else(|| fail(Status::Name, &format!("no frame `{name}`")))?
        };
        let p = slice(pose, 16, "pose")?;
        let r = Matrix3::from_fn(|i, j| p[4 * i + j]);
        let t = Vector3::new(p[3], p[7], p[11]);
        if r.iter().chain(t.iter()).all(|v| v.is_finite())
            && (r.transpose() * r - Matrix3::identity()).amax() > 1e-6
        {
            return Err(fail(
                Status::Value,
                "the pose's 3 x 3 block is not a rotation",
            ));
        }
        let n = c.q.len();
        let frame = c.registry.frame_mut(id);
        if !jacobian.is_null() {
            check_len("jacobian", 6 * n, len)?;
            let j = slice(jacobian, len, "jacobian")?;
            for (r, row) in j.chunks_exact(n).enumerate() {
                for (col, v) in row.iter().enumerate() {
                    frame.jacobian[(r, col)] = *v;
                }
            }
        }
        frame.pose = Isometry3::from_parts(
            Translation3::from(t),
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r)),
        );
        Ok(())
    })
}

/// Writes sensor `name`'s `len` values (6 for a wrench: force, torque).
#[unsafe(no_mangle)]
pub extern "C" fn vfc_set_sensor(
    controller: *mut VfcController,
    name: *const c_char,
    values: *const f64,
    len: usize,
) -> Status {
    catch(|| {
        let c = controller_mut(controller)?;
        let name = required(name, "name")?;
        let id = *c
            .sensors
            .get(name)
            .ok_or_else(|| fail(Status::Name, &format!("no sensor `{name}`")))?;
        let sensor = c.registry.sensor_mut(id);
        check_len("values", sensor.values.len(), len)?;
        sensor.values.copy_from_slice(slice(values, len, "values")?);
        Ok(())
    })
}

/// Runs one cycle and writes `dq` (`n` doubles, zero unless optimal or
/// recovering). Returns `VFC_CYCLE_OPTIMAL`, `VFC_CYCLE_RECOVERING` (the
/// step back of the priority levels; `vfc_conflict` names the fixtures
/// relaxed), `VFC_CYCLE_INFEASIBLE` (with `VFC_HOLD_STILL`), `VFC_CYCLE_REFUSED`
/// (the message says which entry of the state) or `VFC_CYCLE_UNSOLVED`, or a
/// negative `vfc_status` for a bad call. Allocates nothing on an optimal,
/// recovering or refused cycle of fixtures loaded from `.vf`.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_cycle(controller: *mut VfcController, dq: *mut f64, n: usize) -> i32 {
    let outcome = run(|| {
        let c = controller_mut(controller)?;
        check_len("dq", c.q.len(), n)?;
        let out = out_slice(dq, n, "dq")?;
        c.conflicts.clear();
        // Offset frames and sensors follow what was written since the last cycle.
        c.registry.update_derived();
        let outcome = match c.controller.cycle(&c.registry) {
            Ok(sol) if sol.status.is_optimal() => VFC_CYCLE_OPTIMAL,
            Ok(sol) if sol.status == vfc::optimizer::Status::Recovering => VFC_CYCLE_RECOVERING,
            Ok(sol) if matches!(sol.status, vfc::optimizer::Status::Infeasible(_)) => {
                VFC_CYCLE_INFEASIBLE
            }
            Ok(_) => VFC_CYCLE_UNSOLVED,
            Err(e) => {
                fail(Status::Value, &e.to_string());
                VFC_CYCLE_REFUSED
            }
        };
        out.copy_from_slice(c.controller.optimizer().solution().x.as_slice());
        if outcome == VFC_CYCLE_INFEASIBLE || outcome == VFC_CYCLE_RECOVERING {
            for name in c.controller.conflicting_fixtures() {
                // A fixture added since the last load (by a remote) has no
                // C string yet: made here, once.
                let at = match c.names.iter().position(|n| n.as_bytes() == name.as_bytes()) {
                    Some(at) => at,
                    None => {
                        c.names.push(cstring(name));
                        c.names.len() - 1
                    }
                };
                c.conflicts.push(at);
            }
        }
        Ok(outcome)
    });
    outcome.unwrap_or_else(|status| -(status as i32))
}

/// Number of fixtures named by the last infeasible or recovering cycle.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_conflict_count(controller: *const VfcController) -> usize {
    // SAFETY: non-null pointers are handles made by `vfc_controller_new`.
    unsafe { controller.as_ref() }.map_or(0, |c| c.conflicts.len())
}

/// Conflicting fixture `i`'s name (null when out of range); valid until the
/// next cycle.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_conflict(controller: *const VfcController, i: usize) -> *const c_char {
    // SAFETY: non-null pointers are handles made by `vfc_controller_new`.
    unsafe { controller.as_ref() }
        .and_then(|c| c.conflicts.get(i).and_then(|&at| c.names.get(at)))
        .map_or(std::ptr::null(), |s| s.as_ptr())
}

/// Chooses what a cycle whose fixtures cannot all hold does: `VFC_RECOVER`
/// (the default) or `VFC_HOLD_STILL`.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_set_on_conflict(controller: *mut VfcController, policy: i32) -> Status {
    catch(|| {
        let c = controller_mut(controller)?;
        c.controller.on_conflict = match policy {
            VFC_RECOVER => vfc::runtime::OnConflict::Recover,
            VFC_HOLD_STILL => vfc::runtime::OnConflict::HoldStill,
            other => {
                return Err(fail(
                    Status::Value,
                    &format!("policy {other} is neither VFC_RECOVER (0) nor VFC_HOLD_STILL (1)"),
                ));
            }
        };
        Ok(())
    })
}

/// Puts every row of fixture `name` at priority `level` (1 most important to
/// 255), or back at the default levels with 0.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_set_priority(
    controller: *mut VfcController,
    name: *const c_char,
    level: i32,
) -> Status {
    catch(|| {
        let c = controller_mut(controller)?;
        let name = required(name, "the fixture name")?;
        let level = match level {
            0 => None,
            1..=255 => Some(level as u8),
            other => {
                return Err(fail(
                    Status::Value,
                    &format!(
                        "priority {other} is not a level: 1 (most important) to 255, or 0 for the defaults"
                    ),
                ));
            }
        };
        let id = c
            .controller
            .id(name)
            .ok_or_else(|| fail(Status::Name, &format!("no fixture `{name}` is loaded")))?;
        c.controller.set_priority(id, level);
        Ok(())
    })
}

/// Number of fixtures violated or relaxed since they were loaded.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_violation_count(controller: *const VfcController) -> usize {
    // SAFETY: non-null pointers are handles made by `vfc_controller_new`.
    unsafe { controller.as_ref() }.map_or(0, |c| c.controller.violations().count())
}

/// Violated or relaxed fixture `i` into `out`: its name, source, first and
/// last cycle and worst depth (`VFC_VALUE` when `i` is out of range).
#[unsafe(no_mangle)]
pub extern "C" fn vfc_violation(
    controller: *mut VfcController,
    i: usize,
    out: *mut VfcViolation,
) -> Status {
    catch(|| {
        let c = controller_mut(controller)?;
        if out.is_null() {
            return Err(fail(Status::Null, "out is null"));
        }
        let count = c.controller.violations().count();
        let v = c
            .controller
            .violations()
            .nth(i)
            .ok_or_else(|| fail(Status::Value, &format!("violation {i} of {count}")))?;
        let strings = [
            cstring(v.name),
            cstring(v.source.unwrap_or("")),
            cstring(v.unit),
        ];
        let record = (
            v.first_cycle,
            v.last_cycle,
            v.cycles,
            v.relaxed_cycles,
            v.worst_depth,
            v.soft,
            v.overshoots,
        );
        c.violation = strings;
        let [name, source, unit] = &c.violation;
        // SAFETY: `out` is non-null (checked) and points to the caller's struct.
        unsafe {
            *out = VfcViolation {
                name: name.as_ptr(),
                source: source.as_ptr(),
                unit: unit.as_ptr(),
                first_cycle: record.0,
                last_cycle: record.1,
                cycles: record.2,
                relaxed_cycles: record.3,
                worst_depth: record.4,
                soft: record.5,
                overshoots: record.6,
            };
        }
        Ok(())
    })
}

/// Heap allocations made by vfc on this thread so far (for tests that a
/// cycle makes none).
#[unsafe(no_mangle)]
pub extern "C" fn vfc_allocations() -> u64 {
    vfc::alloc_counter::allocations()
}
