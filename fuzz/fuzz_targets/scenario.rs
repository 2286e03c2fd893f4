//! A `vfc run` scenario TOML: read and check it (its files are not read).
#![no_main]

use libfuzzer_sys::fuzz_target;
use vfc::sim::Scenario;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let _ = Scenario::parse(text, std::path::Path::new("fuzz/scenario.toml"));
});
