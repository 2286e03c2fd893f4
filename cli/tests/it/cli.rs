//! Running `vfc` in-process, from the workspace's top folder, with what it
//! writes captured (no colours, no progress bar), or as the built binary where
//! the process itself is the point (standard input, the real exit status).
#![allow(dead_code)]

use std::process::{Command, ExitCode};
use std::sync::Once;

/// The numeric value of `code` (ExitCode has no accessor).
fn number(code: ExitCode) -> i32 {
    (0..=255u8)
        .find(|&k| ExitCode::from(k) == code)
        .map_or(-1, i32::from)
}

/// Runs `vfc args...` in-process; returns the exit code, standard output and
/// standard error. Relative paths are relative to the workspace's top folder.
pub fn vfc(args: &[&str]) -> (i32, String, String) {
    static TOP: Once = Once::new();
    // Every in-process command of this binary runs from the top folder.
    TOP.call_once(|| std::env::set_current_dir(crate::ROOT).expect("the top folder exists"));
    let argv = std::iter::once("vfc").chain(args.iter().copied());
    let (code, out, err) = vfc_cli::out::capture(|| vfc_cli::run(argv));
    (number(code), out, err)
}

/// Runs the `vfc` binary with `args` and `stdin`, from the top folder, without
/// colours.
pub fn vfc_process(args: &[&str], stdin: Option<&str>) -> (i32, String, String) {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_vfc"))
        .args(args)
        .current_dir(crate::ROOT)
        .env("NO_COLOR", "1")
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the vfc binary runs");
    if let Some(text) = stdin {
        child
            .stdin
            .take()
            .expect("piped")
            .write_all(text.as_bytes())
            .expect("vfc reads its input");
    }
    let out = child.wait_with_output().expect("vfc finishes");
    let text = |b: Vec<u8>| String::from_utf8(b).expect("vfc writes UTF-8");
    (
        out.status.code().unwrap_or(-1),
        text(out.stdout),
        text(out.stderr),
    )
}
