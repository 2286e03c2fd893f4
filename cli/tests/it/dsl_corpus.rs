//! The `.vf` corpus under `fixtures/`: every valid file checks clean with
//! `vfc check FILE`; every file in `fixtures/invalid/` fails with exit 1 and
//! exactly the code its name starts with. Snapshots pin the human and JSON
//! output of each invalid file.

use crate::cli::vfc;

use std::path::{Path, PathBuf};

fn vf_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() && p.file_name().is_some_and(|n| n != "invalid") {
            vf_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "vf") {
            out.push(p);
        }
    }
}

fn relative(p: &Path) -> String {
    p.strip_prefix(crate::ROOT).unwrap().display().to_string()
}

#[test]
fn every_valid_file_checks_clean() {
    let mut files = Vec::new();
    vf_files(&Path::new(crate::ROOT).join("fixtures"), &mut files);
    vf_files(&Path::new(crate::ROOT).join("examples"), &mut files);
    assert!(files.len() >= 7, "{files:?}");
    for f in files {
        let (code, _, err) = vfc(&["check", "--deny", "warnings", &relative(&f)]);
        assert_eq!(code, 0, "{}:\n{err}", f.display());
    }
}

fn invalid_files() -> Vec<PathBuf> {
    let dir = Path::new(crate::ROOT).join("fixtures/invalid");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "vf"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_code_has_an_invalid_file_that_gives_exactly_it() {
    let files = invalid_files();
    for code in vfc::dsl::codes::Code::ALL {
        let file = files
            .iter()
            .find(|f| {
                f.file_name()
                    .unwrap()
                    .to_str()
                    .unwrap()
                    .starts_with(code.as_str())
            })
            .unwrap_or_else(|| panic!("no fixtures/invalid file for {code}"));
        let (exit, out, _) = vfc(&[
            "check",
            "--deny",
            "warnings",
            "--format",
            "json",
            &relative(file),
        ]);
        assert_eq!(exit, 1, "{}", file.display());
        let json: serde_json::Value = serde_json::from_str(&out).unwrap();
        let codes: Vec<&str> = json["diagnostics"]
            .as_array()
            .unwrap()
            .iter()
            .map(|d| d["code"].as_str().unwrap())
            .collect();
        assert_eq!(
            codes,
            [code.as_str()],
            "{}: one mistake, one diagnostic",
            file.display()
        );
    }
}

#[test]
fn warnings_pass_without_deny() {
    for f in invalid_files() {
        let name = f.file_name().unwrap().to_str().unwrap().to_string();
        if name.starts_with('W') {
            let (exit, _, err) = vfc(&["check", &relative(&f)]);
            assert_eq!(exit, 0, "{name}: {err}");
        }
    }
}

#[test]
fn human_output_snapshots() {
    for f in invalid_files() {
        let (_, _, err) = vfc(&["check", &relative(&f)]);
        let name = f.file_stem().unwrap().to_str().unwrap().to_string();
        insta::assert_snapshot!(format!("human-{name}"), err);
    }
}

#[test]
fn json_output_snapshots() {
    for f in invalid_files() {
        let (_, out, _) = vfc(&["check", "--format", "json", &relative(&f)]);
        let json: serde_json::Value = serde_json::from_str(&out).unwrap();
        let name = f.file_stem().unwrap().to_str().unwrap().to_string();
        insta::assert_json_snapshot!(format!("json-{name}"), json);
    }
}

#[test]
fn json_diagnostics_carry_every_field() {
    let (_, out, _) = vfc(&[
        "check",
        "--format",
        "json",
        "fixtures/invalid/E0406-group-size.vf",
    ]);
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    let d = &json["diagnostics"][0];
    for key in [
        "code",
        "severity",
        "message",
        "file",
        "line",
        "column",
        "end_line",
        "end_column",
        "help",
        "labels",
    ] {
        assert!(d.get(key).is_some(), "missing {key} in {d}");
    }
    assert_eq!(d["code"], "E0406");
    assert_eq!(d["severity"], "error");
    // At the group's declaration, where the fix is; the coupling is a label.
    assert_eq!(
        (d["line"].as_u64(), d["column"].as_u64()),
        (Some(3), Some(7))
    );
    assert_eq!(
        (d["end_line"].as_u64(), d["end_column"].as_u64()),
        (Some(3), Some(13))
    );
    assert_eq!(
        d["labels"].as_array().unwrap().len(),
        2,
        "the group's declaration and the coupling"
    );
}

#[test]
fn several_mistakes_are_all_reported_in_source_order() {
    let text = "robot \"../fixtures/robots/arm7.toml\";\nuses frame tip;\n\
                constraint a { sphere tip center (0, 0, 0) radius -1 cm; }\n\
                constraint b { plane tip normal (0, 0) through (0, 0, 0); }\n\
                constraint c { cone tip axis (0, 0, 1) angle 2 mm; }\n";
    let dir = std::env::temp_dir().join("vfc-corpus-several");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("several.vf");
    std::fs::write(
        &file,
        text.replace("../fixtures", &format!("{}/fixtures", crate::ROOT)),
    )
    .unwrap();
    let (exit, out, _) = vfc(&["check", "--format", "json", file.to_str().unwrap()]);
    assert_eq!(exit, 1);
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    let got: Vec<(String, u64)> = json["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| {
            (
                d["code"].as_str().unwrap().to_string(),
                d["line"].as_u64().unwrap(),
            )
        })
        .collect();
    let want = [("E0404", 3), ("E0302", 4), ("E0305", 5)].map(|(c, l)| (c.to_string(), l));
    assert_eq!(got, want);
}

#[test]
fn usage_and_io_errors_exit_2() {
    assert_eq!(vfc(&["check", "no/such/file.vf"]).0, 2);
    assert_eq!(
        vfc(&[
            "check",
            "fixtures/vf/teleop.vf",
            "--robot",
            "no/such/robot.toml"
        ])
        .0,
        2
    );
    assert_eq!(
        vfc(&["check", "--format", "yaml", "fixtures/vf/teleop.vf"]).0,
        2
    );
    assert_eq!(vfc(&["check"]).0, 2);
}

#[test]
fn a_urdf_robot_gives_the_joints() {
    let urdf = Path::new(crate::ROOT).join("fixtures/robots/panda.urdf");
    let dir = std::env::temp_dir().join("vfc-corpus-urdf");
    std::fs::create_dir_all(&dir).unwrap();
    let ok = dir.join("ok.vf");
    std::fs::write(
        &ok,
        "constraint limits { joint_limits [panda_joint1, panda_joint7] absolute; }\n",
    )
    .unwrap();
    let bad = dir.join("bad.vf");
    std::fs::write(
        &bad,
        "constraint limits { joint_limits [panda_joint1, panda_joint9] absolute; }\n",
    )
    .unwrap();
    let urdf = urdf.to_str().unwrap();
    assert_eq!(vfc(&["check", ok.to_str().unwrap(), "--robot", urdf]).0, 0);
    let (exit, out, _) = vfc(&[
        "check",
        "--format",
        "json",
        bad.to_str().unwrap(),
        "--robot",
        urdf,
    ]);
    assert_eq!(exit, 1);
    assert!(out.contains("E0107"), "{out}");
    // Without a robot the joint names cannot be checked, and nothing else is wrong.
    assert_eq!(vfc(&["check", bad.to_str().unwrap()]).0, 0);
}

#[test]
fn explain_prints_every_code_with_an_example_and_its_fix() {
    for code in vfc::dsl::codes::Code::ALL {
        let (exit, out, _) = vfc(&["explain", code.as_str()]);
        assert_eq!(exit, 0);
        assert!(out.starts_with(&format!("# {}", code.as_str())), "{out}");
        assert!(
            out.contains("## Example") && out.contains("## Fix"),
            "{out}"
        );
    }
    assert_eq!(vfc(&["explain", "e101"]).1, vfc(&["explain", "E0101"]).1);
    assert_eq!(vfc(&["explain", "E9999"]).0, 2);
    let (exit, list, _) = vfc(&["explain"]);
    assert_eq!(exit, 0);
    assert_eq!(list.lines().count(), vfc::dsl::codes::Code::ALL.len());
}

#[test]
fn the_benchmark_file_of_1000_fixtures_checks_clean() {
    let text = vfc_cli::bench::check::generated_file(1000);
    let dir = std::env::temp_dir().join("vfc-corpus-generated");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("generated.vf");
    std::fs::write(&file, &text).unwrap();
    let robot = format!("{}/fixtures/robots/arm7.toml", crate::ROOT);
    let (exit, _, err) = vfc(&[
        "check",
        "--deny",
        "warnings",
        file.to_str().unwrap(),
        "--robot",
        &robot,
    ]);
    assert_eq!(exit, 0, "{err}");
    let row = vfc_cli::bench::check::run(50, 2);
    assert_eq!(row.optimal_rate, 1.0, "every timed check was clean");
}

#[test]
fn the_language_reference_documents_every_kind_and_parameter_and_its_examples_parse() {
    let doc = std::fs::read_to_string(Path::new(crate::ROOT).join("docs/language.md")).unwrap();
    for kind in vfc::dsl::kinds::all() {
        let head = format!("### `{}`", kind.name);
        let start = doc
            .find(&head)
            .unwrap_or_else(|| panic!("no section for {}", kind.name));
        let section = &doc[start..];
        let section = &section[..section[4..].find("### ").map_or(section.len(), |e| e + 4)];
        for p in kind.params {
            assert!(
                section.contains(&format!("`{}`", p.name)),
                "{}: parameter {} undocumented",
                kind.name,
                p.name
            );
        }
    }
    for code in vfc::dsl::codes::Code::ALL {
        assert!(
            doc.contains(&format!("`{}`", code.as_str())),
            "{code} missing from the table"
        );
    }
    let mut blocks = 0;
    for block in doc.split("```vf\n").skip(1) {
        let text = &block[..block.find("```").unwrap()];
        vfc::dsl::parse::parse(text, vfc::dsl::diagnostic::FileId::default())
            .unwrap_or_else(|d| panic!("{}\n{text}", d.message));
        blocks += 1;
    }
    assert!(blocks > 20);
}

#[test]
fn the_readme_example_checks_clean_and_its_check_output_is_current() {
    let readme = std::fs::read_to_string(Path::new(crate::ROOT).join("README.md")).unwrap();
    let start = readme.find("```vf\n").unwrap() + 6;
    let text = &readme[start..start + readme[start..].find("```").unwrap()];
    let path = Path::new(crate::ROOT).join("fixtures/vf/readme.vf");
    let checked =
        vfc::dsl::check::check_source(&path, text, &vfc::dsl::check::CheckOptions::default());
    assert!(checked.diagnostics.is_empty(), "{:?}", checked.diagnostics);
    let (_, _, err) = vfc(&["check", "fixtures/invalid/E0406-group-size.vf"]);
    assert!(
        readme.contains(err.trim_end()),
        "README shows stale output; now:\n{err}"
    );
}

#[test]
fn the_sketch_of_the_language_issue_checks_as_written() {
    let sketch = "uses frame tip, goal; uses sensor wrench: wrench;\n\
        slack table_margin[1] cost 100 limits 0 .. 2 mm;\n\
        objective follow_goal { follow tip -> goal; rows translation, rotation; gain 0.8; }\n\
        constraint table { plane tip normal (0,0,1) through (0,0,2 cm); soft table_margin; }\n\
        constraint limits { joint_limits all absolute; }\n\
        objective comply { admittance tip wrench gain 1 mm/N; inactive; }\n";
    let checked = vfc::dsl::check::check_source(
        "sketch.vf",
        sketch,
        &vfc::dsl::check::CheckOptions::default(),
    );
    assert!(checked.diagnostics.is_empty(), "{:?}", checked.diagnostics);
    let p = &checked.program;
    assert_eq!(p.fixtures.len(), 4);
    assert_eq!(
        p.groups[0].group,
        vfc::fixture::SlackGroup {
            size: 1,
            cost: 100.0,
            lower: 0.0,
            upper: 0.002
        }
    );
    let table = &p.fixtures[1].args;
    assert_eq!(
        table.get("through").unwrap().val.as_vector(),
        Some(&[0.0, 0.0, 0.02][..])
    );
    let comply = &p.fixtures[3];
    assert!(!comply.is_active());
    assert_eq!(comply.args.get("gain").unwrap().val.as_number(), Some(1e-3));
}

#[test]
fn fmt_rewrites_in_place_checks_and_refuses_broken_files() {
    let dir = std::env::temp_dir().join("vfc-corpus-fmt");
    std::fs::create_dir_all(&dir).unwrap();
    let messy = dir.join("messy.vf");
    std::fs::write(
        &messy,
        "uses frame tip;constraint t{plane tip normal(0,0,1)through(0,0,0);} // end\n",
    )
    .unwrap();
    let path = messy.to_str().unwrap();
    let (code, diff, err) = vfc(&["fmt", "--check", path]);
    assert_eq!(code, 1, "not formatted yet");
    assert!(err.contains("not formatted"), "{err}");
    assert_eq!(
        diff.trim_end(),
        format!(
            "--- {path}\n+++ {path} (formatted)\n@@ -1,1 +1,4 @@\n\
             -uses frame tip;constraint t{{plane tip normal(0,0,1)through(0,0,0);}} // end\n\
             +uses frame tip;\n+constraint t {{\n+    plane tip normal (0, 0, 1) through (0, 0, 0);\n+}} // end"
        ),
        "the diff of what would change"
    );
    assert_eq!(vfc(&["fmt", path]).0, 0);
    let once = std::fs::read_to_string(&messy).unwrap();
    assert_eq!(
        once,
        "uses frame tip;\nconstraint t {\n    plane tip normal (0, 0, 1) through (0, 0, 0);\n} // end\n"
    );
    assert_eq!(vfc(&["fmt", "--check", path]).0, 0, "formatted");
    let broken = dir.join("broken.vf");
    std::fs::write(&broken, "constraint t { plane tip normal (0, 0, 1) }\n").unwrap();
    let (code, _, err) = vfc(&["fmt", broken.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("E0001"), "{err}");
    assert_eq!(
        std::fs::read_to_string(&broken).unwrap(),
        "constraint t { plane tip normal (0, 0, 1) }\n",
        "left alone"
    );
    assert_eq!(vfc(&["fmt", "no/such.vf"]).0, 2);
}

#[test]
fn deeply_nested_values_are_a_syntax_error_not_a_crash() {
    let dir = std::env::temp_dir().join("vfc-corpus-deep");
    std::fs::create_dir_all(&dir).unwrap();
    for n in [65, 100_000] {
        let file = dir.join(format!("deep{n}.vf"));
        std::fs::write(
            &file,
            format!("const a = {}1{};\n", "(".repeat(n), ")".repeat(n)),
        )
        .unwrap();
        let (code, out, _) = vfc(&["check", "--format", "json", file.to_str().unwrap()]);
        assert_eq!(code, 1);
        assert!(
            out.contains("E0001") && out.contains("nested deeper than 64"),
            "{out}"
        );
    }
}

#[test]
fn the_readme_bench_table_lists_the_suite_with_its_descriptions() {
    use vfc_cli::bench::markdown::{HEADER, SCENARIOS};
    let suite: Vec<String> = vfc_cli::bench::suite(2)
        .iter()
        .map(|w| w.name().to_string())
        .chain(["check-1000".to_string()])
        .collect();
    let described: Vec<&str> = SCENARIOS.iter().map(|(n, _)| *n).collect();
    assert_eq!(
        suite, described,
        "every scenario has a description, in order"
    );

    let readme = std::fs::read_to_string(Path::new(crate::ROOT).join("README.md")).unwrap();
    let begin = "<!-- BEGIN bench: the output of `cargo run --release -- bench --markdown` -->\n";
    let start = readme.find(begin).expect("README has the bench markers") + begin.len();
    let end = start + readme[start..].find("\n<!-- END bench -->").unwrap();
    let table = &readme[start..end];
    assert!(
        table.starts_with(HEADER),
        "the header is `vfc bench --markdown`'s"
    );
    let rows: Vec<Vec<&str>> = table
        .lines()
        .skip(2)
        .map(|l| l.trim_matches('|').split(" | ").map(str::trim).collect())
        .collect();
    assert_eq!(rows.len(), SCENARIOS.len(), "{table}");
    for (row, (name, what)) in rows.iter().zip(SCENARIOS) {
        assert_eq!(row.len(), 8, "{row:?}");
        assert_eq!((row[0], row[1]), (format!("`{name}`").as_str(), *what));
        for cell in &row[2..] {
            assert!(
                *cell == "-" || cell.parse::<f64>().is_ok(),
                "`{cell}` in {name} is not a measured figure"
            );
        }
    }
}
