//! A `.vf` text: parse, check (with its diagnostics rendered) and format, and
//! formatting twice changes nothing.
#![no_main]

use libfuzzer_sys::fuzz_target;
use vfc::dsl::check::{CheckOptions, check_source};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let checked = check_source("fuzz.vf", text, &CheckOptions::default());
    let sources = &checked.program.sources;
    let _ = vfc::dsl::render::human(&checked.diagnostics, sources, false, 100);
    let _ = vfc::dsl::render::json(&checked.diagnostics, sources);
    if let Ok(once) = vfc::dsl::format::format(text) {
        let twice = vfc::dsl::format::format(&once).expect("formatted text parses");
        assert_eq!(once, twice, "formatting is idempotent");
    }
});
