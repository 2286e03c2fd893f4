//! One mistake, one diagnostic: a misspelt name does not also make the
//! declaration it meant unused; a slack group of the wrong size used twice is
//! one error at its declaration with each coupling labelled; unreadable bytes
//! and control characters are named as what they are.

use vfc::dsl::check::{CheckOptions, check_source};
use vfc::dsl::diagnostic::Diagnostic;

fn check(text: &str) -> Vec<Diagnostic> {
    check_source("one.vf", text, &CheckOptions::default()).diagnostics
}

fn codes(d: &[Diagnostic]) -> Vec<&str> {
    d.iter().map(|d| d.code.as_str()).collect()
}

#[test]
fn a_misspelt_frame_is_one_error_and_its_declaration_counts_as_used() {
    let d = check("uses frame tip, goal;\nobjective follow_goal { follow tpi -> goal; }\n");
    assert_eq!(codes(&d), ["E0101"], "{d:?}");
    assert!(
        d[0].help
            .as_deref()
            .unwrap()
            .contains("did you mean `tip`?")
    );
    // A name that resembles nothing still leaves the declaration unused.
    let d = check("uses frame tip, goal;\nobjective follow_goal { follow nowhere -> goal; }\n");
    assert_eq!(codes(&d), ["W0002", "E0101"], "{d:?}");
}

#[test]
fn of_two_frames_equally_close_to_a_typo_the_first_declared_is_suggested_every_time() {
    // `gop` is two edits from both `tip` and `goal`. The suggestion (and so
    // which declaration counts as used) once followed a hash map's order and
    // changed from run to run; each check builds new maps, so 20 runs of a
    // random order would almost surely disagree.
    let text = "uses frame tip, goal;\nobjective f { follow gop -> goal; }\n";
    for _ in 0..20 {
        let d = check(text);
        assert_eq!(codes(&d), ["E0101"], "{d:?}");
        let help = d[0].help.as_deref().unwrap_or_default();
        assert!(help.contains("did you mean `tip`?"), "{help}");
    }
}

#[test]
fn a_misspelt_slack_group_is_one_error() {
    let d = check(
        "uses frame tip;\nslack margin[1] cost 100;\n\
         constraint table { plane tip normal (0, 0, 1) through (0, 0, 0); soft margni; }\n",
    );
    assert_eq!(codes(&d), ["E0103"], "{d:?}");
}

#[test]
fn a_group_of_the_wrong_size_is_one_error_at_its_declaration() {
    let text = "uses frame tip;\nslack margin[2] cost 100;\n\
                constraint table { plane tip normal (0, 0, 1) through (0, 0, 0); soft margin; }\n\
                constraint wall { plane tip normal (1, 0, 0) through (0, 0, 0); soft margin; }\n";
    let d = check(text);
    assert_eq!(codes(&d), ["E0406"], "{d:?}");
    let at = |s: vfc::dsl::ast::Span| &text[s.start..s.end];
    assert_eq!(at(d[0].primary.span), "margin");
    assert_eq!(d[0].primary.text, "declared with 2 slacks");
    let couplings: Vec<_> = d[0]
        .secondary
        .iter()
        .map(|l| (at(l.span), l.text.as_str()))
        .collect();
    assert_eq!(
        couplings,
        [
            ("margin", "`plane` couples its one row here"),
            ("margin", "`plane` couples its one row here")
        ]
    );
    assert!(d[0].secondary[0].span.start < d[0].secondary[1].span.start);
}

#[test]
fn bytes_that_are_not_text_are_named_as_such() {
    let dir = std::env::temp_dir().join(format!("vfc-bytes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("latin1.vf");
    std::fs::write(&file, b"uses frame tip;\n// 5 \xb5m\n").unwrap();
    let d = vfc::dsl::check::check_file(&file, &CheckOptions::default()).diagnostics;
    assert_eq!(codes(&d), ["E0005"], "{d:?}");
    assert!(
        d[0].message.ends_with("byte 0xB5 at offset 21, line 2"),
        "{}",
        d[0].message
    );
    // Included, it is the same error at the `include`.
    let main = dir.join("main.vf");
    std::fs::write(&main, "include \"latin1.vf\";\n").unwrap();
    let d = vfc::dsl::check::check_file(&main, &CheckOptions::default()).diagnostics;
    assert_eq!(codes(&d), ["E0005"], "{d:?}");
    std::fs::remove_dir_all(&dir).ok();
    // A control character is shown escaped, not as blank space.
    for (c, shown) in [('\u{0}', "\\u{0}"), ('\u{1}', "\\u{1}")] {
        let d = check(&format!(
            "uses frame tip;\nconstraint t {{ plane tip normal (0, 0, 1) through (0, 0, {c}); }}\n"
        ));
        assert_eq!(codes(&d), ["E0001"], "{d:?}");
        assert!(
            d[0].message
                .contains(&format!("the control character {shown}")),
            "{}",
            d[0].message
        );
    }
}

#[test]
fn a_misspelt_unit_is_named_as_a_unit() {
    for (text, word, unit) in [
        ("radius 5 mmm", "mmm", "mm"),
        ("radius 30 degs", "degs", "deg"),
        ("center (0, 0, 1) mmm radius 2 cm", "mmm", "mm"),
    ] {
        let d = check(
            &format!(
                "uses frame tip;\nconstraint ball {{ sphere tip center (0, 0, 0); {text}; }}\n"
            )
            .replace("center (0, 0, 0); center", "center"),
        );
        assert_eq!(codes(&d), ["E0307"], "{text}: {d:?}");
        assert_eq!(d[0].message, format!("`{word}` is not a unit"));
        assert!(
            d[0].help
                .as_deref()
                .unwrap()
                .starts_with(&format!("did you mean `{unit}`?"))
        );
    }
    // A word closer to a parameter is that parameter, misspelt.
    let d = check(
        "uses frame tip;\nconstraint ball { sphere tip center (0, 0, 0) radius 5 cm sid inside; }\n",
    );
    assert_eq!(codes(&d), ["E0105"], "{d:?}");
}

#[test]
fn a_number_without_a_unit_where_one_is_expected_is_a_warning() {
    let warned = |clause: &str| -> Vec<String> {
        check(&format!("uses frame tip;\nconstraint ball {{ sphere tip center (0, 0, 0) radius 5 cm; {clause}; }}\n"))
            .iter()
            .map(|d| format!("{} {}", d.code.as_str(), d.message))
            .collect()
    };
    assert_eq!(
        warned("approach 0.5"),
        Vec::<String>::new(),
        "dimensionless"
    );
    assert_eq!(
        warned("radius 5").len(),
        1,
        "a second radius is E0203, not a unit warning too"
    );
    let d = check(
        "uses frame tip;\nconstraint ball { sphere tip center (0.4, 0, 0.4) radius 5 cm; }\n",
    );
    assert_eq!(codes(&d), ["W0004"], "{d:?}");
    assert_eq!(
        d[0].message,
        "`center` is in m, and this value has no unit: it is read in m"
    );
    assert!(d[0].help.as_deref().unwrap().contains("mm, cm or m"));
    // Zero needs no unit; a constant with one carries it; and the warning
    // leaves the fixture compiled.
    let clean = check(
        "uses frame tip;\nconst r = 5 cm;\nconstraint ball { sphere tip center (0, 0, 0) radius r; }\n",
    );
    assert!(clean.is_empty(), "{clean:?}");
    let checked = check_source(
        "w.vf",
        "uses frame tip;\nconstraint ball { sphere tip center (0.4, 0, 0.4) radius 5 cm; }\n",
        &CheckOptions::default(),
    );
    assert_eq!(checked.program.fixtures.len(), 1);
}

/// The backquoted pieces of a message: `E0101 unknown frame `tip`` gives `tip`.
fn quoted(message: &str) -> Vec<&str> {
    message.split('`').skip(1).step_by(2).collect()
}

/// Over the invalid corpus: each file gives exactly the code its name starts
/// with, and its message names what the user wrote: a backquoted piece that
/// is in the file as written (a name, a value, a clause), or the path of the
/// file it is about.
#[test]
fn every_invalid_file_gives_its_one_code_and_names_what_was_written() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/invalid");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "vf"))
        .collect();
    files.sort();
    assert!(files.len() >= vfc::dsl::codes::Code::ALL.len());
    for f in files {
        let name = f.file_name().unwrap().to_str().unwrap().to_string();
        let c = vfc::dsl::check::check_file(&f, &CheckOptions::default());
        assert_eq!(
            codes(&c.diagnostics),
            [&name[..5]],
            "{name}: {:?}",
            c.diagnostics
        );
        let d = &c.diagnostics[0];
        let source = c.program.sources.get(d.primary.file).unwrap();
        let written = |q: &str| {
            source.text.contains(q)
                || q.ends_with(source.path.file_name().unwrap().to_str().unwrap())
                || source
                    .text
                    .split('"')
                    .skip(1)
                    .step_by(2)
                    .any(|path| !path.is_empty() && q.ends_with(path.trim_start_matches("../")))
        };
        assert!(
            quoted(&d.message).iter().any(|q| written(q)),
            "{name}: the message names nothing the user wrote: {}",
            d.message
        );
    }
}
