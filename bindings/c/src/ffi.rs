//! The boundary: statuses, the last error message of each thread, panics
//! caught, and checked reads of the caller's pointers.

use std::cell::RefCell;
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// What a call did; `VFC_OK` (0) is success.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Done.
    Ok = 0,
    /// A required pointer was null.
    Null = 1,
    /// An array of the wrong length.
    Size = 2,
    /// An unknown frame, sensor, fixture or parameter name.
    Name = 3,
    /// A `.vf` file or text did not load (see the diagnostics); nothing changed.
    Load = 4,
    /// A value that is not accepted (a bad URDF, a rejected parameter, a
    /// non-rotation, text that is not UTF-8).
    Value = 5,
    /// vfc panicked; the handle may be inconsistent and should be freed.
    Panic = 6,
}

thread_local! {
    static LAST: RefCell<CString> = RefCell::new(CString::default());
}

/// Records `message` as this thread's last error and returns `status`.
pub(crate) fn fail(status: Status, message: &str) -> Status {
    let text = CString::new(message.replace('\0', " ")).unwrap_or_default();
    LAST.with(|l| *l.borrow_mut() = text);
    status
}

/// Runs `f`, turning a panic into `Status::Panic`.
pub(crate) fn run<T>(f: impl FnOnce() -> Result<T, Status>) -> Result<T, Status> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(_) => Err(fail(Status::Panic, "vfc panicked; free the handle")),
    }
}

/// Runs `f` as a call that returns a status.
pub(crate) fn catch(f: impl FnOnce() -> Result<(), Status>) -> Status {
    match run(f) {
        Ok(()) => Status::Ok,
        Err(s) => s,
    }
}

/// The caller's `n` elements at `p` (none when `n` is 0, so `p` may be null).
pub(crate) fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], Status> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(fail(Status::Null, &format!("{what} is null")));
    }
    // SAFETY: non-null, and the caller promises `n` readable elements.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// The caller's `n` writable doubles at `p`.
pub(crate) fn out_slice<'a>(p: *mut f64, n: usize, what: &str) -> Result<&'a mut [f64], Status> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(fail(Status::Null, &format!("{what} is null")));
    }
    // SAFETY: non-null, and the caller promises `n` writable doubles.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// The caller's NUL-terminated UTF-8 text (`None` for a null pointer).
pub(crate) fn text<'a>(p: *const c_char, what: &str) -> Result<Option<&'a str>, Status> {
    if p.is_null() {
        return Ok(None);
    }
    // SAFETY: non-null, and the caller promises a NUL-terminated string.
    let c = unsafe { CStr::from_ptr(p) };
    c.to_str()
        .map(Some)
        .map_err(|_| fail(Status::Value, &format!("{what} is not UTF-8")))
}

/// This thread's last error message ("" when none); valid until this thread's
/// next failing call.
#[unsafe(no_mangle)]
pub extern "C" fn vfc_last_error() -> *const c_char {
    LAST.with(|l| l.borrow().as_ptr())
}
