//! Provably empty regions (E0501): hard constraints on one frame that no pose
//! satisfies are one error naming each fixture; overlapping, soft, inactive,
//! lower-priority and outside regions are not. Decisions are checked against
//! the closed-form answer for pairs of planes, spheres and cylinders.

use nalgebra::{Isometry3, Vector3};
use proptest::prelude::*;
use vfc::dsl::check::{CheckOptions, check_source};
use vfc::dsl::diagnostic::Diagnostic;
use vfc::state::{Entry, Schema};

fn check(text: &str) -> Vec<Diagnostic> {
    check_source("e.vf", text, &CheckOptions::default()).diagnostics
}

fn codes(d: &[Diagnostic]) -> Vec<&str> {
    d.iter().map(|d| d.code.as_str()).collect()
}

fn labelled(text: &str, d: &Diagnostic) -> Vec<String> {
    std::iter::once(&d.primary)
        .chain(&d.secondary)
        .map(|l| text[l.span.start..l.span.end].to_string())
        .collect()
}

#[test]
fn a_floor_above_a_ceiling_is_one_error_naming_both() {
    let text = "uses frame tip;\n\
        constraint floor { plane tip normal (0, 0, 1) through (0, 0, 30 cm); }\n\
        constraint ceiling { plane tip normal (0, 0, -1) through (0, 0, 20 cm); }\n";
    let d = check(text);
    assert_eq!(codes(&d), ["E0501"], "{d:?}");
    assert_eq!(labelled(text, &d[0]), ["floor", "ceiling"]);
    assert!(
        d[0].message.contains("`floor` and `ceiling`"),
        "{}",
        d[0].message
    );
    let fine = text.replace("30 cm", "10 cm");
    assert!(check(&fine).is_empty());
}

#[test]
fn three_regions_that_meet_in_pairs_but_not_together_are_all_named() {
    // x >= 0, y >= 0 and x + y <= -1 cm: each pair overlaps.
    let text = "uses frame tip;\n\
        constraint a { plane tip normal (1, 0, 0) through (0, 0, 0); }\n\
        constraint b { plane tip normal (0, 1, 0) through (0, 0, 0); }\n\
        constraint c { plane tip normal (-1, -1, 0) through (-1, 0, 0) cm; }\n\
        constraint d { sphere tip center (0, 0, 0) radius 2 m; }\n";
    let d = check(text);
    assert_eq!(codes(&d), ["E0501"], "{d:?}");
    assert_eq!(
        labelled(text, &d[0]),
        ["a", "b", "c"],
        "the sphere is not part of it"
    );
}

#[test]
fn soft_inactive_lower_priority_and_outside_regions_are_not_conflicts() {
    let base = "uses frame tip;\n\
        constraint floor { plane tip normal (0, 0, 1) through (0, 0, 30 cm); }\n";
    for other in [
        "constraint ceiling { plane tip normal (0, 0, -1) through (0, 0, 20 cm); soft cost 100 limit 20 cm; }\n",
        "constraint ceiling { plane tip normal (0, 0, -1) through (0, 0, 20 cm); inactive; }\n",
        "constraint ceiling { plane tip normal (0, 0, -1) through (0, 0, 20 cm); priority 3; }\n",
        "constraint ball { sphere tip center (0, 0, 0) radius 1 m outside; }\n",
        "constraint pillar { cylinder tip through (0, 0, 0) axis (0, 0, 1) radius 1 m; }\n",
    ] {
        let d = check(&format!("{base}{other}"));
        assert!(d.is_empty(), "{other}: {d:?}");
    }
}

#[test]
fn cones_conflict_when_their_caps_do_not_meet() {
    let cones = |a: &str, b: &str| {
        format!(
            "uses frame tip;\n\
             constraint down {{ cone tip axis (0, 0, -1) angle {a}; }}\n\
             constraint side {{ cone tip axis (1, 0, 0) angle {b}; }}\n"
        )
    };
    // The axes are 90 degrees apart: caps of 40 + 40 do not meet, 50 + 45 do.
    assert_eq!(codes(&check(&cones("40 deg", "40 deg"))), ["E0501"]);
    assert!(check(&cones("50 deg", "45 deg")).is_empty());
    // Different tool axes are different questions.
    let other_tool = cones("40 deg", "40 deg").replacen(
        "angle 40 deg; }\n",
        "angle 40 deg; tool_axis (1, 0, 0); }\n",
        1,
    );
    assert!(check(&other_tool).is_empty(), "{other_tool}");
}

#[test]
fn a_box_on_a_fixed_frame_counts_when_the_robot_fixes_it() {
    let text = "uses frame tip, table;\n\
        constraint on_table { box tip in table half_extents (20, 20, 10) cm; }\n\
        constraint lifted { plane tip normal (0, 0, 1) through (0, 0, 1 m); }\n";
    let mut schema = Schema {
        entries: vec![
            ("tip".into(), Entry::Frame { dofs: 7 }),
            ("table".into(), Entry::Frame { dofs: 7 }),
        ],
        ..Schema::default()
    };
    let with = |s: &Schema| {
        check_source(
            "e.vf",
            text,
            &CheckOptions {
                robot: Some(s.clone()),
                ..CheckOptions::default()
            },
        )
        .diagnostics
    };
    assert!(with(&schema).is_empty(), "the table could be anywhere");
    schema.fixed = vec![("table".into(), Isometry3::translation(0.5, 0.0, 0.7))];
    let d = with(&schema);
    assert_eq!(codes(&d), ["E0501"], "{d:?}");
    schema.fixed = vec![("table".into(), Isometry3::translation(0.5, 0.0, 0.95))];
    assert!(with(&schema).is_empty(), "the box reaches 1.05 m");
}

/// A region as text and as a closed form: `(signed distance from a point to
/// the region's boundary, negative inside)`.
#[derive(Debug, Clone)]
enum Shape {
    Plane(Vector3<f64>, Vector3<f64>),
    Sphere(Vector3<f64>, f64),
    Cylinder(Vector3<f64>, Vector3<f64>, f64),
}

impl Shape {
    fn text(&self) -> String {
        let v = |v: &Vector3<f64>| format!("({}, {}, {}) m", v.x, v.y, v.z);
        match self {
            Shape::Plane(n, p) => format!(
                "plane tip normal ({}, {}, {}) through {}",
                n.x,
                n.y,
                n.z,
                v(p)
            ),
            Shape::Sphere(c, r) => format!("sphere tip center {} radius {r} m", v(c)),
            Shape::Cylinder(p, a, r) => format!(
                "cylinder tip through {} axis ({}, {}, {}) radius {r} m inside",
                v(p),
                a.x,
                a.y,
                a.z
            ),
        }
    }
}

/// Whether two regions overlap, and by how much they miss or overlap (m).
fn gap(a: &Shape, b: &Shape) -> Option<f64> {
    use Shape::*;
    let dist_line = |x: Vector3<f64>, p: Vector3<f64>, a: Vector3<f64>| {
        let a = a.normalize();
        let v = x - p;
        (v - a * a.dot(&v)).norm()
    };
    Some(match (a, b) {
        (Plane(n, p), Sphere(c, r)) | (Sphere(c, r), Plane(n, p)) => {
            // The ball's highest point along n, against the plane.
            n.normalize().dot(&(p - c)) - r
        }
        (Sphere(c1, r1), Sphere(c2, r2)) => (c1 - c2).norm() - r1 - r2,
        (Sphere(c, r), Cylinder(p, a, rc)) | (Cylinder(p, a, rc), Sphere(c, r)) => {
            dist_line(*c, *p, *a) - r - rc
        }
        (Plane(n, p), Cylinder(q, a, r)) | (Cylinder(q, a, r), Plane(n, p)) => {
            let n = n.normalize();
            let a = a.normalize();
            if (n - a * a.dot(&n)).norm() > 1e-9 {
                return None; // a tilted plane always cuts an infinite cylinder
            }
            n.dot(&(p - q)) - r
        }
        _ => return None,
    })
}

fn vec3(range: f64) -> impl Strategy<Value = Vector3<f64>> {
    (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

fn shape() -> impl Strategy<Value = Shape> {
    prop_oneof![
        (
            vec3(1.0).prop_filter("normal", |n| n.norm() > 0.1),
            vec3(1.0)
        )
            .prop_map(|(n, p)| Shape::Plane(n, p)),
        (vec3(1.0), 0.01..0.8f64).prop_map(|(c, r)| Shape::Sphere(c, r)),
        (
            vec3(1.0),
            vec3(1.0).prop_filter("axis", |a| a.norm() > 0.1),
            0.01..0.8f64
        )
            .prop_map(|(p, a, r)| Shape::Cylinder(p, a, r)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, .. ProptestConfig::default() })]

    /// Two regions are reported exactly when the closed form says they miss.
    #[test]
    fn pairs_are_decided_as_the_closed_form_says(a in shape(), b in shape()) {
        let Some(gap) = gap(&a, &b) else { return Ok(()) };
        prop_assume!(gap.abs() > 1e-6);
        let text = format!(
            "uses frame tip;\nconstraint a {{ {}; }}\nconstraint b {{ {}; }}\n",
            a.text(),
            b.text()
        );
        let d = check(&text);
        let reported = codes(&d) == ["E0501"];
        prop_assert!(d.iter().all(|d| d.code.as_str() == "E0501"), "{d:?}");
        prop_assert_eq!(reported, gap > 0.0, "gap {} m: {:?}\n{}", gap, d, text);
    }
}
