//! Robots: a URDF chain's limits and kinematics through the C ABI.

use crate::ffi::{Status, catch, fail, out_slice, slice, text};
use crate::{VfcRobot, check_len, required, robot_mut};
use std::ffi::c_char;
use vfc::model::Chain;

/// Reads the URDF at `path` and the chain from `base` to `tip` (either may
/// be null: the root link, the most actuated branch). Writes the handle to `out`.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_robot_from_urdf(
    path: *const c_char,
    base: *const c_char,
    tip: *const c_char,
    out: *mut *mut VfcRobot,
) -> Status {
    catch(|| {
        let path = required(path, "path")?;
        let base = text(base, "base")?;
        let tip = text(tip, "tip")?;
        if out.is_null() {
            return Err(fail(Status::Null, "out is null"));
        }
        let urdf = std::fs::read_to_string(path)
            .map_err(|e| fail(Status::Value, &format!("cannot read `{path}`: {e}")))?;
        let chain = Chain::from_urdf_str(&urdf, base, tip)
            .map_err(|e| fail(Status::Value, &format!("{path}: {e}")))?;
        // SAFETY: `out` is non-null (checked) and points to the caller's slot.
        unsafe { *out = Box::into_raw(Box::new(VfcRobot { chain, urdf })) };
        Ok(())
    })
}

/// The chain from `robot`'s base to `link` of the same URDF, as a robot of its
/// own (its joints are the first joints of `robot`'s chain when `link` is on
/// it): the pose and Jacobian of any link, for the caller's own frames.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_robot_link(
    robot: *const VfcRobot,
    link: *const c_char,
    out: *mut *mut VfcRobot,
) -> Status {
    catch(|| {
        // SAFETY: non-null pointers are handles made by `vfc_robot_from_urdf`.
        let r = unsafe { robot.as_ref() }
            .ok_or_else(|| fail(Status::Null, "the robot handle is null"))?;
        let link = required(link, "link")?;
        if out.is_null() {
            return Err(fail(Status::Null, "out is null"));
        }
        let chain = Chain::from_urdf_str(&r.urdf, Some(&r.chain.base), Some(link))
            .map_err(|e| fail(Status::Name, &e.to_string()))?;
        let urdf = r.urdf.clone();
        // SAFETY: `out` is non-null (checked) and points to the caller's slot.
        unsafe { *out = Box::into_raw(Box::new(VfcRobot { chain, urdf })) };
        Ok(())
    })
}

/// Frees a robot (null is ignored).
#[unsafe(no_mangle)]
pub extern "C" fn vfc_robot_free(robot: *mut VfcRobot) {
    if !robot.is_null() {
        // SAFETY: made by `vfc_robot_from_urdf`, freed once by the caller.
        drop(unsafe { Box::from_raw(robot) });
    }
}

/// Number of joints of the chain (0 for a null handle).
#[unsafe(no_mangle)]
pub extern "C" fn vfc_robot_dofs(robot: *const VfcRobot) -> usize {
    // SAFETY: non-null pointers are handles made by `vfc_robot_from_urdf`.
    unsafe { robot.as_ref() }.map_or(0, |r| r.chain.dofs())
}

/// The joints' position limits (rad or m) and speed limits (rad/s or m/s),
/// `n` each, in chain order; `velocity` may be null.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_robot_limits(
    robot: *mut VfcRobot,
    lower: *mut f64,
    upper: *mut f64,
    velocity: *mut f64,
    n: usize,
) -> Status {
    catch(|| {
        let r = robot_mut(robot)?;
        check_len("the limit arrays", r.chain.dofs(), n)?;
        let lower = out_slice(lower, n, "lower")?;
        let upper = out_slice(upper, n, "upper")?;
        for (i, j) in r.chain.joints.iter().enumerate() {
            (lower[i], upper[i]) = (j.lower, j.upper);
        }
        if !velocity.is_null() {
            let velocity = out_slice(velocity, n, "velocity")?;
            for (v, j) in velocity.iter_mut().zip(&r.chain.joints) {
                *v = j.velocity;
            }
        }
        Ok(())
    })
}

/// The tip pose at joint positions `q` (`n` of them), as a row-major 4 x 4
/// transform into `pose` (16 doubles).
#[unsafe(no_mangle)]
pub extern "C" fn vfc_robot_pose(
    robot: *mut VfcRobot,
    q: *const f64,
    n: usize,
    pose: *mut f64,
) -> Status {
    catch(|| {
        let r = robot_mut(robot)?;
        let q = slice(q, n, "q")?;
        check_len("q", r.chain.dofs(), n)?;
        let out = out_slice(pose, 16, "pose")?;
        let m = r.chain.pose(q).to_homogeneous();
        for (i, v) in out.iter_mut().enumerate() {
            *v = m[(i / 4, i % 4)];
        }
        Ok(())
    })
}

/// The tip's 6 x n Jacobian at `q`, row-major into `jacobian` (`len` = 6 n
/// doubles): rows linear then angular velocity, in base coordinates.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_robot_jacobian(
    robot: *mut VfcRobot,
    q: *const f64,
    n: usize,
    jacobian: *mut f64,
    len: usize,
) -> Status {
    catch(|| {
        let r = robot_mut(robot)?;
        let q = slice(q, n, "q")?;
        let dofs = r.chain.dofs();
        check_len("q", dofs, n)?;
        check_len("jacobian", 6 * dofs, len)?;
        let out = out_slice(jacobian, len, "jacobian")?;
        let mut frame = vfc::state::Frame::new(dofs);
        r.chain.update(q, &[], &mut frame);
        for (i, v) in out.iter_mut().enumerate() {
            *v = frame.jacobian[(i / dofs, i % dofs)];
        }
        Ok(())
    })
}
