//! Arithmetic in `.vf` values: precedence and dimensions, both spans of a unit
//! mismatch, constants evaluated at check time, runtime parameters inside
//! expressions recomputed when set, and `vfc fmt` keeping what was written.

use crate::common::chain::{self, N};
use vfc::dsl::check::{CheckOptions, check_source};
use vfc::dsl::diagnostic::Diagnostic;
use vfc::dsl::format::format;
use vfc::dsl::value::Val;
use vfc::optimizer::BackendKind;
use vfc::runtime::Controller;

fn check(text: &str) -> (Vec<Diagnostic>, vfc::dsl::program::Program) {
    let c = check_source("e.vf", text, &CheckOptions::default());
    (c.diagnostics, c.program)
}

fn codes(d: &[Diagnostic]) -> Vec<&str> {
    d.iter().map(|d| d.code.as_str()).collect()
}

/// The `through` point of the one plane in `text`, in metres.
fn through(text: &str) -> Vec<f64> {
    let (d, p) = check(text);
    assert!(d.is_empty(), "{d:?}");
    match &p.fixtures[0].args.get("through").unwrap().val {
        Val::Vector { values, .. } => values.clone(),
        v => panic!("{v:?}"),
    }
}

fn plane(z: &str) -> String {
    let decl = |name: &str, value: &str| {
        if z.contains(name) {
            format!("const {name} = {value};\n")
        } else {
            String::new()
        }
    };
    let (table_z, gap) = (decl("table_z", "70 cm"), decl("gap", "2 cm"));
    format!(
        "uses frame tip;\n{table_z}{gap}\
         constraint floor {{ plane tip normal (0, 0, 1) through (0, 0, {z}); }}\n"
    )
}

/// Every number of a dumped tableau, in order.
fn numbers(v: &serde_json::Value, out: &mut Vec<f64>) {
    match v {
        serde_json::Value::Number(x) => out.push(x.as_f64().unwrap()),
        serde_json::Value::Array(a) => a.iter().for_each(|v| numbers(v, out)),
        serde_json::Value::Object(o) => o.values().for_each(|v| numbers(v, out)),
        _ => {}
    }
}

fn same_tableau(a: &serde_json::Value, b: &serde_json::Value) {
    let (mut x, mut y) = (Vec::new(), Vec::new());
    numbers(a, &mut x);
    numbers(b, &mut y);
    assert_eq!(x.len(), y.len());
    for (x, y) in x.iter().zip(&y) {
        assert!((x - y).abs() <= 1e-14, "{x} != {y}");
    }
}

#[test]
fn arithmetic_follows_precedence_and_converts_units() {
    let z = |e: &str| through(&plane(e))[2];
    let near = |a: f64, b: f64| (a - b).abs() < 1e-15;
    assert!(near(z("table_z + 1 cm"), 0.71));
    assert!(near(z("table_z + gap * 3 - 1 mm"), 0.759));
    assert!(near(z("1 m - 20 cm - 30 cm"), 0.5), "left to right");
    assert!(near(z("-(table_z - gap) / 2"), -0.34));
    assert!(near(z("-gap"), -0.02));
    assert!(near(z("(table_z + gap) * 0.5"), 0.36));
    assert!(near(z("2 * (1 cm + 1 mm)"), 0.022));
    // An expression is one component; commas still separate components.
    assert_eq!(through(&plane("gap + gap"))[..2], [0.0, 0.0]);
}

#[test]
fn a_sign_joined_to_a_number_starts_a_new_argument() {
    // `lower -1 deg` is the word `lower` and the number -1 deg, as before.
    let (d, p) = check("constraint steps { joint_limits [0, 1] step lower -1 deg upper 2 deg; }\n");
    assert!(d.is_empty(), "{d:?}");
    let lower = p.fixtures[0]
        .args
        .get("lower")
        .unwrap()
        .val
        .as_number()
        .unwrap();
    assert!((lower + 1f64.to_radians()).abs() < 1e-15);
}

#[test]
fn adding_a_length_to_an_angle_labels_both_sides() {
    let text = plane("table_z + 5 deg");
    let (d, _) = check(&text);
    assert_eq!(codes(&d), ["E0305"], "{d:?}");
    let at = |s: vfc::dsl::ast::Span| &text[s.start..s.end];
    assert_eq!(at(d[0].primary.span), "5 deg");
    assert_eq!(d[0].primary.text, "in rad");
    assert_eq!(at(d[0].secondary[0].span), "table_z");
    assert_eq!(d[0].secondary[0].text, "in m");
    // Products carry dimensions: a length times a length is no length.
    let (d, _) = check(&plane("table_z * gap"));
    assert_eq!(codes(&d), ["E0305"], "{d:?}");
    // A length divided by a plain number stays a length.
    let (d, _) = check(&plane("table_z / 2"));
    assert!(d.is_empty(), "{d:?}");
}

#[test]
fn a_plain_number_beside_a_quantity_is_warned_at_the_number() {
    let text = plane("table_z + 1");
    let (d, _) = check(&text);
    assert_eq!(codes(&d), ["W0004"], "{d:?}");
    let s = d[0].primary.span;
    assert_eq!(&text[s.start..s.end], "1");
    assert!(d[0].message.contains("read in m"), "{}", d[0].message);
}

#[test]
fn bad_operands_are_errors_that_say_what_they_are() {
    let (d, _) = check(&plane("table_z / 0"));
    assert_eq!(codes(&d), ["E0405"], "{d:?}");
    assert!(d[0].message.contains("division by zero"));
    let (d, _) = check(&plane("tip + 1 cm"));
    assert_eq!(codes(&d), ["E0301"], "{d:?}");
    assert!(d[0].message.contains("frame `tip`"), "{}", d[0].message);
    let (d, _) = check(&plane("table_z + nowhere"));
    assert_eq!(codes(&d), ["E0106"], "{d:?}");
}

#[test]
fn a_constant_cannot_be_computed_from_a_runtime_parameter() {
    let (d, _) = check(
        "uses frame tip;\nparam table_z = 70 cm;\nconst top = table_z + 2 cm;\n\
         constraint floor { plane tip normal (0, 0, 1) through (0, 0, top); }\n",
    );
    assert_eq!(codes(&d), ["E0408"], "{d:?}");
    assert!(d[0].message.contains("`table_z`"));
}

/// The dumped tableau of one cycle of `text` on the 7-joint arm, after
/// setting the runtime parameter `(name, value)` if one is given.
fn tableau_after(text: &str, set: Option<(&str, &str)>) -> serde_json::Value {
    let (mut reg, arm, tip, _) = chain::registry();
    chain::set_q(&mut reg, arm, tip, &[0.1, 0.5, -0.2, -1.2, 0.3, 1.0, 0.2]);
    let mut c = Controller::new(N, BackendKind::Dense);
    c.load_str("t.vf", text, &reg)
        .unwrap_or_else(|e| panic!("{e}"));
    if let Some((name, value)) = set {
        c.parameters().set(name, value).unwrap();
    }
    c.cycle(&reg).unwrap();
    c.dump().to_json()
}

#[test]
fn setting_a_parameter_recomputes_the_expressions_that_use_it() {
    let (mut reg, arm, tip, _) = chain::registry();
    chain::set_q(&mut reg, arm, tip, &[0.1, 0.5, -0.2, -1.2, 0.3, 1.0, 0.2]);
    let file = "uses frame tip;\nparam table_z = 2 cm;\nparam clearance = 1 cm;\n\
                constraint floor { plane tip normal (0, 0, 1) through (0, 0, table_z + clearance * 2); }\n\
                constraint ball { sphere tip center (0.4, 0, 0.4) m radius 50 cm - clearance; }\n";
    let mut c = Controller::new(N, BackendKind::Dense);
    c.load_str("p.vf", file, &reg)
        .unwrap_or_else(|e| panic!("{e}"));
    let fixed = |z: &str, r: &str| {
        let mut c = Controller::new(N, BackendKind::Dense);
        let text = format!(
            "uses frame tip;\nconstraint floor {{ plane tip normal (0, 0, 1) through (0, 0, {z}); }}\n\
             constraint ball {{ sphere tip center (0.4, 0, 0.4) m radius {r}; }}\n"
        );
        c.load_str("f.vf", &text, &reg)
            .unwrap_or_else(|e| panic!("{e}"));
        c.cycle(&reg).unwrap();
        c.dump().to_json()
    };
    c.cycle(&reg).unwrap();
    same_tableau(&c.dump().to_json(), &fixed("4 cm", "49 cm"));
    c.parameters().set("clearance", "3 cm").unwrap();
    c.cycle(&reg).unwrap();
    same_tableau(&c.dump().to_json(), &fixed("8 cm", "47 cm"));
    c.parameters().set("table_z", "-10 cm").unwrap();
    c.cycle(&reg).unwrap();
    same_tableau(&c.dump().to_json(), &fixed("-4 cm", "47 cm"));
    // A value the fixture refuses leaves everything as it was.
    assert!(c.parameters().set("clearance", "60 cm").is_err());
    c.cycle(&reg).unwrap();
    same_tableau(&c.dump().to_json(), &fixed("-4 cm", "47 cm"));
}

#[test]
fn fmt_keeps_expressions_and_their_meaning() {
    let text = "uses frame tip;\nconst table_z = 70 cm;\n\
                constraint floor { plane tip normal (0,0,1) through (0, 0, -(table_z-  1 cm)/2 + 3 mm*2); }\n\
                constraint steps { joint_limits [0, 1] step lower -1 deg upper 2 deg; }\n";
    let once = format(text).unwrap();
    assert!(
        once.contains("through (0, 0, -(table_z - 1 cm) / 2 + 3 mm * 2);"),
        "{once}"
    );
    assert!(once.contains("lower -1 deg upper 2 deg;"), "{once}");
    assert_eq!(
        format(&once).unwrap(),
        once,
        "formatting twice changes nothing"
    );
    let (a, b) = (check(text), check(&once));
    assert!(a.0.is_empty() && b.0.is_empty(), "{:?} {:?}", a.0, b.0);
    assert_eq!(
        a.1.fixtures[0].args.get("through").unwrap().val,
        b.1.fixtures[0].args.get("through").unwrap().val
    );
}

#[test]
fn a_plain_component_beside_ones_with_a_unit_is_warned() {
    let text = "uses frame tip;\nconst table_z = 70 cm;\n\
                constraint ball { sphere tip center (0.4, 0, table_z) radius 30 cm; }\n";
    let (d, _) = check(text);
    assert_eq!(codes(&d), ["W0004"], "{d:?}");
    let s = d[0].primary.span;
    assert_eq!(&text[s.start..s.end], "0.4");
    // A unit after `)` covers the plain components.
    let (d, _) = check(
        "uses frame tip;\nconstraint ball { sphere tip center (40, 0, 70) cm radius 30 cm; }\n",
    );
    assert!(d.is_empty(), "{d:?}");
}

#[test]
fn an_angle_out_of_range_is_reported_in_degrees() {
    let (d, _) =
        check("uses frame tip;\nconstraint c { cone tip axis (0, 0, -1) angle 200 deg; }\n");
    assert_eq!(codes(&d), ["E0405"], "{d:?}");
    assert!(
        d[0].message.ends_with("and it is 200 deg"),
        "{}",
        d[0].message
    );
    let (d, _) = check("uses frame tip;\nconstraint c { cone tip axis (0, 0, -1) angle 3.5; }\n");
    assert!(
        d.iter()
            .any(|d| d.message.ends_with("and it is 200.535 deg")),
        "{d:?}"
    );
}

/// Vectors add and subtract component by component and scale by numbers,
/// with their dimensions checked once for the whole operation; a runtime
/// parameter in a component is recomputed when set.
#[test]
fn vectors_add_subtract_and_scale() {
    let at = |expr: &str| {
        through(&format!(
            "uses frame tip;\nconst hole = (0.55, 0.05, 0.15) m;\nconst up = (0, 0, 1);\n\
             constraint f {{ plane tip normal up through {expr}; }}\n"
        ))
    };
    let close = |a: Vec<f64>, b: [f64; 3]| {
        assert!(
            a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-15),
            "{a:?} vs {b:?}"
        );
    };
    close(at("hole - (0, 0, 2 cm)"), [0.55, 0.05, 0.13]);
    close(at("hole + 2 * (0, 0, 1 cm)"), [0.55, 0.05, 0.17]);
    close(at("(hole + (0.05, -0.05, 0.05) m) / 2"), [0.3, 0.0, 0.1]);
    close(at("-(1, 2, 3) cm * 2 + hole"), [0.53, 0.01, 0.09]);
    close(at("hole - 10 cm * up"), [0.55, 0.05, 0.05]);

    let tableau = |text: &str, set: Option<&str>| tableau_after(text, set.map(|v| ("lift", v)));
    let lifted = "uses frame tip;\nconst hole = (0.55, 0.05, 0.15) m;\nparam lift = 2 cm;\n\
                  constraint f { plane tip normal (0, 0, 1) through hole + (0, 0, lift); }\n";
    let fixed = |z: &str| {
        format!(
            "uses frame tip;\nconstraint f {{ plane tip normal (0, 0, 1) through (0.55, 0.05, {z}); }}\n"
        )
    };
    same_tableau(&tableau(lifted, None), &tableau(&fixed("17 cm"), None));
    same_tableau(
        &tableau(lifted, Some("5 cm")),
        &tableau(&fixed("20 cm"), None),
    );
}

/// What vectors cannot do is one diagnostic at the operation, both operands
/// labelled: vectors of two lengths, two kinds of unit, a product of two
/// vectors, a number added to a vector, a vector parameter; a plain vector
/// beside a length is read in SI and warned.
#[test]
fn vector_arithmetic_mistakes_are_one_diagnostic_each() {
    let one = |expr: &str| {
        let text = format!(
            "uses frame tip;\nconst hole = (0.55, 0.05, 0.15) m;\nparam aim = (0, 0, 1);\n\
             constraint f {{ plane tip normal (0, 0, 1) through {expr}; }}\n\
             constraint g {{ plane tip normal aim through (0, 0, 0); }}\n"
        );
        let (d, _) = check(&text);
        assert_eq!(d.len(), 1, "{expr}: {d:?}");
        let span = |s: vfc::dsl::ast::Span| text[s.start..s.end].to_string();
        let labels: Vec<String> = std::iter::once(span(d[0].primary.span))
            .chain(d[0].secondary.iter().map(|l| span(l.span)))
            .collect();
        (d[0].code.as_str().to_string(), d[0].message.clone(), labels)
    };
    let (code, message, labels) = one("hole + (0, 1) cm");
    assert_eq!(
        (code.as_str(), labels),
        ("E0302", vec!["(0, 1) cm".into(), "hole".into()])
    );
    assert!(message.contains("3-vector to a 2-vector"), "{message}");
    let (code, _, labels) = one("hole + (0, 0, 5 deg)");
    assert_eq!(
        (code.as_str(), labels),
        ("E0305", vec!["(0, 0, 5 deg)".into(), "hole".into()])
    );
    let (code, message, _) = one("hole * (1, 1, 1)");
    assert_eq!(code, "E0301");
    assert!(message.contains("two vectors"), "{message}");
    let (code, message, _) = one("hole + 1 cm");
    assert_eq!(code, "E0301");
    assert!(message.contains("a number and a vector"), "{message}");
    let (code, message, labels) = one("hole + aim");
    assert_eq!((code.as_str(), labels), ("E0301", vec!["aim".into()]));
    assert!(message.contains("vector runtime parameter"), "{message}");
    let (code, _, labels) = one("hole + (0, 0, 2)");
    assert_eq!((code.as_str(), labels), ("W0004", vec!["(0, 0, 2)".into()]));
}

/// A unit after `)` covers every plain component, not only literals: a plain
/// constant, a plain runtime parameter (also after it is set) and an
/// expression are in that unit. Without it, such a component beside ones with
/// a unit is read in SI and warned at the component.
#[test]
fn a_unit_after_the_vector_covers_plain_constants_parameters_and_expressions() {
    assert_eq!(
        through(
            "uses frame tip;\nconst k = 5;\nconstraint f { plane tip normal (0, 0, 1) through (55, k, 15 - 2) cm; }\n"
        ),
        [0.55, 0.05, 0.13]
    );
    let tableau = |text: &str, set: Option<&str>| tableau_after(text, set.map(|v| ("h", v)));
    let with_param = "uses frame tip;\nparam h = 15;\n\
                      constraint f { plane tip normal (0, 0, 1) through (0, 0, h - 2) cm; }\n";
    let at = |z: &str| {
        format!(
            "uses frame tip;\nconstraint f {{ plane tip normal (0, 0, 1) through (0, 0, {z}); }}\n"
        )
    };
    same_tableau(&tableau(with_param, None), &tableau(&at("13 cm"), None));
    same_tableau(
        &tableau(with_param, Some("40")),
        &tableau(&at("38 cm"), None),
    );

    let text = "uses frame tip;\nconst k = 2;\n\
                constraint w { plane tip normal (0, 0, 1) through (1 cm, k, 3 - 1); }\n";
    let (d, _) = check(text);
    assert_eq!(codes(&d), ["W0004", "W0004"], "{d:?}");
    let spans: Vec<_> = d
        .iter()
        .map(|d| &text[d.primary.span.start..d.primary.span.end])
        .collect();
    assert_eq!(spans, ["k", "3 - 1"]);
}
