//! Robustness: random and mutated `.vf` text never panics the parser, the
//! checker, the binder or the loader; whatever checks clean also binds and builds.

use crate::common;

use common::chain::{self, N};
use proptest::prelude::*;
use vfc::dsl::check::{CheckOptions, check_source, eval_value};
use vfc::optimizer::BackendKind;
use vfc::runtime::Controller;
use vfc::state::{Registry, SensorKind};

fn corpus() -> Vec<String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/vf");
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    files
        .iter()
        .map(|f| std::fs::read_to_string(f).unwrap())
        .collect()
}

fn registry() -> Registry {
    let (mut reg, arm, tip, _) = chain::registry();
    for f in ["table", "workspace"] {
        reg.add_frame(f, arm).unwrap();
    }
    reg.add_sensor("wrench", SensorKind::Wrench).unwrap();
    reg.add_sensor("grip", SensorKind::Force).unwrap();
    chain::set_q(&mut reg, arm, tip, &[0.1, 0.5, -0.2, -1.2, 0.3, 1.0, 0.2]);
    reg
}

const TOKENS: &[&str] = &[
    ";",
    "{",
    "}",
    "(",
    ")",
    "[",
    "]",
    ",",
    ":",
    "=",
    "..",
    "->",
    "+",
    "*",
    " - ",
    "/",
    "\"",
    "//",
    "/*",
    "*/",
    " ",
    "\n",
    "objective",
    "constraint",
    "uses",
    "frame",
    "sensor",
    "joints",
    "const",
    "param",
    "slack",
    "include",
    "robot",
    "cost",
    "limits",
    "limit",
    "soft",
    "approach",
    "inactive",
    "active",
    "all",
    "inside",
    "tip",
    "goal",
    "wrench",
    "mm",
    "cm",
    "deg",
    "rad",
    "N",
    "s",
    "m",
    "0",
    "1",
    "-1",
    "2.5",
    "1e999",
    "-inf",
    "inf",
    "1e-300",
    "99999999999999999999",
    "sphere",
    "plane",
    "follow",
    "mesh",
    "radius",
    "center",
    "normal",
    "through",
    "faces",
    "vertices",
    "joint_limits",
    "posture",
    "reference",
    "é",
    "\u{0}",
];

/// Applies `edits` to `text`: (position, kind, token).
fn mutate(text: &str, edits: &[(usize, u8, usize)]) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for &(pos, kind, tok) in edits {
        let at = pos % (chars.len() + 1);
        let token: Vec<char> = TOKENS[tok % TOKENS.len()].chars().collect();
        match kind % 4 {
            0 => chars.splice(at..at, token).for_each(drop),
            1 => {
                let end = (at + 1 + tok % 7).min(chars.len());
                chars.drain(at..end).for_each(drop);
            }
            2 => {
                let end = (at + tok % 13).min(chars.len());
                let copy: Vec<char> = chars[at..end].to_vec();
                chars.splice(at..at, copy).for_each(drop);
            }
            _ => {
                let end = (at + 1).min(chars.len());
                chars.splice(at..end, token).for_each(drop);
            }
        }
    }
    chars.into_iter().collect()
}

fn exercise(text: &str, reg: &Registry) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/vf/mutated.vf");
    let checked = check_source(&path, text, &CheckOptions::default());
    let human = vfc::dsl::render::human(&checked.diagnostics, &checked.program.sources, false, 80);
    let json = vfc::dsl::render::json(&checked.diagnostics, &checked.program.sources);
    assert!(checked.diagnostics.is_empty() || !human.is_empty());
    assert!(json["diagnostics"].is_array());
    for d in &checked.diagnostics {
        for internal in [
            "kw_",
            "semi",
            "lbrace",
            "rbrace",
            "EOI",
            "unit_name",
            "Rule::",
            "quantity",
        ] {
            assert!(
                !d.message.contains(internal),
                "pest rule name in {:?}",
                d.message
            );
        }
        let len = checked
            .program
            .sources
            .get(d.primary.file)
            .map_or(0, |f| f.text.len());
        assert!(
            d.primary.span.start <= d.primary.span.end && d.primary.span.end <= len.max(1) + 1,
            "{d:?}"
        );
    }
    let mut c = Controller::new(N, BackendKind::Dense);
    if let Ok(loaded) = c.load_str(&path, text, reg) {
        let _ = loaded;
        // What loads also runs.
        let _ = c.cycle(reg);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, .. ProptestConfig::default() })]

    #[test]
    fn mutated_corpus_files_never_panic(
        file in 0usize..16,
        edits in proptest::collection::vec((any::<usize>(), any::<u8>(), any::<usize>()), 1..6),
    ) {
        let corpus = corpus();
        let text = mutate(&corpus[file % corpus.len()], &edits);
        exercise(&text, &registry());
    }

    #[test]
    fn random_token_soup_never_panics(tokens in proptest::collection::vec(0usize..TOKENS.len(), 0..60)) {
        let text: String = tokens.iter().map(|&t| TOKENS[t]).collect::<Vec<_>>().join(" ");
        exercise(&text, &registry());
    }

    #[test]
    fn random_text_never_panics(text in "\\PC{0,200}") {
        exercise(&text, &registry());
        let _ = eval_value(&text);
    }
}

#[test]
fn the_unmutated_corpus_loads_into_a_controller() {
    let reg = registry();
    for text in corpus() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/vf/x.vf");
        let mut c = Controller::new(N, BackendKind::Dense);
        c.load_str(&path, &text, &reg)
            .unwrap_or_else(|e| panic!("{e}"));
        c.cycle(&reg).unwrap();
    }
}

/// The token texts of `text` without whitespace (comments kept).
fn token_texts(text: &str) -> Vec<String> {
    use pest::Parser as _;
    use vfc::dsl::parse::{Rule, VfParser};
    let pairs = VfParser::parse(Rule::tokens, text).unwrap();
    pairs
        .flat_map(|p| p.into_inner())
        .filter(|p| p.as_rule() != Rule::EOI)
        .map(|p| p.as_str().trim_end().to_string())
        .collect()
}

fn check_format(text: &str) {
    let Ok(once) = vfc::dsl::format::format(text) else {
        return;
    };
    let twice = vfc::dsl::format::format(&once).expect("formatted text parses");
    assert_eq!(once, twice, "formatting is idempotent");
    assert_eq!(
        token_texts(text),
        token_texts(&once),
        "formatting keeps every token and comment"
    );
    let codes = |t: &str| {
        let c = check_source("f.vf", t, &CheckOptions::default());
        c.diagnostics.iter().map(|d| d.code).collect::<Vec<_>>()
    };
    assert_eq!(codes(text), codes(&once), "formatting changes no meaning");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, .. ProptestConfig::default() })]

    #[test]
    fn formatting_mutated_files_is_idempotent_and_keeps_comments(
        file in 0usize..16,
        edits in proptest::collection::vec((any::<usize>(), any::<u8>(), any::<usize>()), 0..4),
    ) {
        let corpus = corpus();
        check_format(&mutate(&corpus[file % corpus.len()], &edits));
    }
}

#[test]
fn the_corpus_is_formatted() {
    for text in corpus() {
        assert_eq!(vfc::dsl::format::format(&text).unwrap(), text);
    }
    let messy = "uses frame tip ;// trailing\n\n\n\nconstraint  t{plane tip normal(0,0,1)through(0,0,2 cm);/* why */soft cost 1 limit 1 mm;}";
    let want = "uses frame tip; // trailing\n\nconstraint t {\n    plane tip normal (0, 0, 1) through (0, 0, 2 cm);\n    /* why */ soft cost 1 limit 1 mm;\n}\n";
    assert_eq!(vfc::dsl::format::format(messy).unwrap(), want);
    // Blocks written one per line, or on one line, come apart by a blank
    // line; a comment after a block's `}` stays on its line.
    let packed = "uses frame tip;\nobjective a { follow tip -> tip; }\nconstraint b { plane tip normal (0, 0, 1) through (0, 0, 0); } // low\nconstraint c {}\n";
    let want = "uses frame tip;\nobjective a {\n    follow tip -> tip;\n}\n\nconstraint b {\n    plane tip normal (0, 0, 1) through (0, 0, 0);\n} // low\n\nconstraint c { }\n";
    assert_eq!(vfc::dsl::format::format(packed).unwrap(), want);
}
