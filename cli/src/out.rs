//! Where the commands write: the process's standard output and error, or, when
//! a test runs a command in-process ([`capture`]), buffers of the calling
//! thread. Writing to a closed standard output (`vfc ... | head`) is ignored
//! rather than a panic.

use std::cell::RefCell;
use std::fmt::{self, Write as _};
use std::io::{IsTerminal, Write as _};
use std::process::ExitCode;

#[derive(Default)]
struct Captured {
    out: String,
    err: String,
}

thread_local! {
    static CAPTURE: RefCell<Option<Captured>> = const { RefCell::new(None) };
}

/// Writes `args` to standard output (`err`: standard error).
pub(crate) fn write(err: bool, args: fmt::Arguments<'_>) {
    CAPTURE.with(|c| match &mut *c.borrow_mut() {
        Some(buffers) => {
            let _ = if err {
                &mut buffers.err
            } else {
                &mut buffers.out
            }
            .write_fmt(args);
        }
        None if err => {
            let _ = std::io::stderr().write_fmt(args);
        }
        None => {
            let _ = std::io::stdout().write_fmt(args);
        }
    });
}

/// Whether this thread's output is being captured.
pub(crate) fn capturing() -> bool {
    CAPTURE.with(|c| c.borrow().is_some())
}

/// Whether standard error is a terminal (never while captured): decides colour
/// and the progress bar.
pub(crate) fn stderr_is_terminal() -> bool {
    !capturing() && std::io::stderr().is_terminal()
}

/// Runs `command` with what it writes captured; returns its exit code, standard
/// output and standard error.
pub fn capture(command: impl FnOnce() -> ExitCode) -> (ExitCode, String, String) {
    CAPTURE.with(|c| *c.borrow_mut() = Some(Captured::default()));
    let code = command();
    let buffers = CAPTURE.with(|c| c.borrow_mut().take()).unwrap_or_default();
    (code, buffers.out, buffers.err)
}
