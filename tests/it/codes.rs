//! Every `docs/codes/CODE.md` (the text of `vfc explain CODE`) is run: its
//! example gives exactly that code, and its fix checks clean.

use std::path::{Path, PathBuf};
use vfc::dsl::check::{CheckOptions, check_file};
use vfc::dsl::codes::Code;

/// The `vf` blocks under the heading `## {section}`.
fn blocks<'a>(text: &'a str, section: &str) -> Vec<&'a str> {
    let heading = format!("## {section}\n");
    let start = text
        .find(&heading)
        .unwrap_or_else(|| panic!("no `{heading}`"));
    let body = &text[start + heading.len()..];
    let body = &body[..body.find("\n## ").unwrap_or(body.len())];
    body.split("```vf\n")
        .skip(1)
        .map(|b| &b[..b.find("```").expect("closed block")])
        .collect()
}

/// Writes a block into `dir`: one file `main.vf`, or several where the block
/// marks them with `// NAME.vf` lines (the first is checked).
fn write(dir: &Path, block: &str) -> PathBuf {
    let mut files: Vec<(String, String)> = Vec::new();
    for line in block.lines() {
        match line.strip_prefix("// ").filter(|n| n.ends_with(".vf")) {
            Some(name) => files.push((name.to_string(), String::new())),
            None => {
                if files.is_empty() {
                    files.push(("main.vf".into(), String::new()));
                }
                let text = &mut files.last_mut().unwrap().1;
                text.push_str(line);
                text.push('\n');
            }
        }
    }
    for (name, text) in &files {
        std::fs::write(dir.join(name), text).unwrap();
    }
    dir.join(&files[0].0)
}

/// A folder with what the examples name around them: an included `limits.vf`
/// and `common.vf`, a file that is no robot, one that is not UTF-8, and
/// `../robots/arm7.toml`.
fn workspace(code: Code) -> PathBuf {
    let top = std::env::temp_dir().join(format!("vfc-codes-{}-{code}", std::process::id()));
    let dir = top.join("codes");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::create_dir_all(top.join("robots")).unwrap();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/robots/arm7.toml"),
        top.join("robots/arm7.toml"),
    )
    .unwrap();
    std::fs::write(
        dir.join("limits.vf"),
        "constraint limits { joint_limits all absolute; }\n",
    )
    .unwrap();
    std::fs::write(dir.join("common.vf"), "const reach = 25 cm;\nconstraint ball { sphere tip center (0, 0, 0) radius reach; }\nuses frame tip;\n").unwrap();
    std::fs::write(dir.join("arm.txt"), "an arm with seven joints\n").unwrap();
    // `// tolerance 5 µm` saved as Latin-1 (E0005).
    std::fs::write(dir.join("latin1.vf"), b"// tolerance 5 \xb5m\n").unwrap();
    dir
}

#[test]
fn every_code_example_gives_its_code_and_every_fix_checks_clean() {
    let mut failures = Vec::new();
    for &code in Code::ALL {
        let text = code.explain();
        let dir = workspace(code);
        for (section, clean) in [("Example", false), ("Fix", true)] {
            let found = blocks(text, section);
            assert!(!found.is_empty(), "{code}: no vf block under {section}");
            for block in found {
                let file = write(&dir, block);
                let checked = check_file(&file, &CheckOptions::default());
                let codes: Vec<Code> = checked.diagnostics.iter().map(|d| d.code).collect();
                let ok = if clean {
                    codes.is_empty()
                } else {
                    !codes.is_empty() && codes.iter().all(|&c| c == code)
                };
                if !ok {
                    failures.push(format!("{code} {section}: gives {codes:?}\n{block}"));
                }
            }
        }
        std::fs::remove_dir_all(dir.parent().unwrap()).ok();
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
