//! Running the `vfc` binary from the crate's folder, without colours.
#![allow(dead_code)]

use std::process::Command;

/// Runs `vfc args...`; returns the exit code, standard output and standard error.
pub fn vfc(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_vfc"))
        .args(args)
        .current_dir(crate::ROOT)
        .env("NO_COLOR", "1")
        .output()
        .expect("the vfc binary runs");
    let text = |b: Vec<u8>| String::from_utf8(b).expect("vfc writes UTF-8");
    (
        out.status.code().unwrap_or(-1),
        text(out.stdout),
        text(out.stderr),
    )
}
