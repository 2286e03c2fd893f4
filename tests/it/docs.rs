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
