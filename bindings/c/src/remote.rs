//! Remotes: runtime parameters and activation of a controller from another
//! thread, through its command queue.

use crate::ffi::{Status, catch, fail};
use crate::{VfcController, controller_mut, required, send_activation, set_parameter};
use std::ffi::c_char;

/// A handle for another thread: runtime parameters and activation of one
/// controller, as an operator's console or a ROS parameter callback would
/// send them. The changes are queued and reach the controller at the start
/// of its next cycle. Its fixture names are those loaded when it was made.
pub struct VfcRemote {
    parameters: vfc::runtime::Parameters,
    sender: vfc::runtime::CommandSender,
    fixtures: Vec<(String, vfc::runtime::FixtureId)>,
}

/// A remote for `controller` (made on the controller's thread, after
/// loading; then used from any one other thread, and freed there).
#[unsafe(no_mangle)]
pub extern "C" fn vfc_remote_new(
    controller: *mut VfcController,
    out: *mut *mut VfcRemote,
) -> Status {
    catch(|| {
        let c = controller_mut(controller)?;
        if out.is_null() {
            return Err(fail(Status::Null, "out is null"));
        }
        let fixtures = c
            .controller
            .fixtures()
            .map(|(id, name)| (name.to_string(), id))
            .collect();
        let remote = VfcRemote {
            parameters: c.controller.parameters(),
            sender: c.controller.sender(),
            fixtures,
        };
        // SAFETY: `out` is non-null (checked) and points to the caller's slot.
        unsafe { *out = Box::into_raw(Box::new(remote)) };
        Ok(())
    })
}

/// Frees a remote (null is ignored).
#[unsafe(no_mangle)]
pub extern "C" fn vfc_remote_free(remote: *mut VfcRemote) {
    if !remote.is_null() {
        // SAFETY: made by `vfc_remote_new`, freed once by the caller.
        drop(unsafe { Box::from_raw(remote) });
    }
}

fn remote_mut<'a>(r: *mut VfcRemote) -> Result<&'a mut VfcRemote, Status> {
    // SAFETY: non-null pointers are handles made by `vfc_remote_new`.
    unsafe { r.as_mut() }.ok_or_else(|| fail(Status::Null, "the remote handle is null"))
}

/// As `vfc_set_parameter`, from the remote's thread.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_remote_set_parameter(
    remote: *mut VfcRemote,
    name: *const c_char,
    value: *const c_char,
) -> Status {
    catch(|| {
        let r = remote_mut(remote)?;
        set_parameter(&r.parameters, name, value)
    })
}

/// As `vfc_activate` (`on` non-zero) or `vfc_deactivate`, from the remote's thread.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_remote_activate(
    remote: *mut VfcRemote,
    name: *const c_char,
    on: i32,
) -> Status {
    catch(|| {
        let r = remote_mut(remote)?;
        let name = required(name, "name")?;
        let id = r
            .fixtures
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, id)| *id)
            .ok_or_else(|| fail(Status::Name, &format!("no fixture `{name}` was loaded")))?;
        send_activation(&r.sender, id, on != 0)
    })
}
