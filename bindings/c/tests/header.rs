//! `include/vfc.h` declares exactly the functions `src/` exports.

use std::collections::BTreeSet;

fn names(text: &str, marker: &str) -> BTreeSet<String> {
    text.match_indices(marker)
        .map(|(at, _)| {
            let rest = &text[at + marker.len()..];
            rest[..rest.find('(').unwrap_or(0)].trim().to_string()
        })
        .collect()
}

#[test]
fn the_header_declares_every_exported_function_and_no_other() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let source: String = std::fs::read_dir(format!("{dir}/src"))
        .unwrap()
        .map(|e| std::fs::read_to_string(e.unwrap().path()).unwrap())
        .collect::<Vec<_>>()
        .join("\n");
    let exported = names(&source, "pub extern \"C\" fn ");
    let header = std::fs::read_to_string(format!("{dir}/include/vfc.h")).unwrap();
    let declared: BTreeSet<String> = header
        .lines()
        .filter(|l| !l.trim_start().starts_with("/*") && !l.trim_start().starts_with('*'))
        .filter(|l| l.contains('('))
        .filter_map(|l| {
            let name = l.split('(').next()?.split_whitespace().last()?;
            let name = name.trim_start_matches('*');
            name.starts_with("vfc_").then(|| name.to_string())
        })
        .collect();
    assert!(exported.len() > 20, "{exported:?}");
    assert_eq!(
        exported, declared,
        "src/ exports (left) and vfc.h declares (right)"
    );
}
