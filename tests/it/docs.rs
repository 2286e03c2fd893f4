//! Generated parts of the documentation are current. `VFC_BLESS=1 cargo test -p
//! vfc --test it docs` rewrites them.

use std::path::Path;
use vfc::dsl::kinds::reference;

/// Replaces what stands between `begin` and `end` (the marker lines kept) in
/// `file`; fails the test when it differed and `VFC_BLESS` is not set.
fn generated(file: &str, begin: &str, end: &str, body: &str) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let (Some(a), Some(b)) = (text.find(begin), text.find(end)) else {
        panic!("{file} has no `{begin}` ... `{end}` markers");
    };
    let now = &text[a + begin.len()..b];
    let want = format!("\n{body}\n");
    if now == want {
        return;
    }
    if std::env::var_os("VFC_BLESS").is_some() {
        let new = format!("{}{begin}{want}{}", &text[..a], &text[b..]);
        std::fs::write(&path, new).unwrap();
        return;
    }
    panic!(
        "{file} is stale between `{begin}` and `{end}`; run `VFC_BLESS=1 cargo test -p vfc --test it docs` to rewrite it"
    );
}

#[test]
fn the_kind_sections_of_the_language_reference_are_written_from_the_kinds_table() {
    generated(
        "docs/language.md",
        reference::BEGIN,
        reference::END,
        &reference::markdown(),
    );
}

/// Each kind's example in the reference, as a user would copy it into a file
/// that declares the frames and the sensor it names, checks clean: no error
/// and no warning but the declared names it does not use (W0002). A unitless
/// length in an example would teach W0004.
#[test]
fn every_example_of_the_language_reference_checks_without_a_diagnostic() {
    use vfc::dsl::check::{CheckOptions, check_source};
    use vfc::dsl::codes::Code;
    let markdown = reference::markdown();
    let examples: Vec<&str> = markdown
        .split("```vf\n")
        .skip(1)
        .filter_map(|s| s.split_once("\n```").map(|(e, _)| e))
        .collect();
    assert_eq!(examples.len(), vfc::dsl::kinds::all().count());
    for example in examples {
        let text = format!(
            "uses frame tip, goal, table, workspace, tool, link4;\nuses sensor wrench: wrench;\n{example}\n"
        );
        let checked = check_source("example.vf", &text, &CheckOptions::default());
        let other: Vec<_> = checked
            .diagnostics
            .iter()
            .filter(|d| d.code != Code::Unused)
            .collect();
        assert!(other.is_empty(), "{example}: {other:?}");
    }
}
