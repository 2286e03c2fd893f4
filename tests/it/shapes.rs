//! The regions the kinds table gives the compiled fixtures (what `vfc run`
//! draws): every kind with a region has one, with the values the file wrote.

use nalgebra::{Isometry3, Translation3, Vector3};
use std::path::Path;
use vfc::dsl::check::{CheckOptions, check_file};
use vfc::dsl::kinds::shape::Shape;

#[test]
fn every_region_kind_of_the_corpus_gives_its_shape() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/vf/every_kind.vf");
    let checked = check_file(&file, &CheckOptions::default());
    assert!(!checked.has_errors(), "{:?}", checked.diagnostics);
    let mut drawn = Vec::new();
    for f in &checked.program.fixtures {
        let Some(placed) = (f.kind.shape)(&f.args) else {
            continue;
        };
        drawn.push(f.kind.name);
        let pose = Isometry3::from_parts(Translation3::new(1.0, 2.0, 3.0), Default::default());
        match (f.kind.name, placed.frame.as_deref(), placed.in_base(&pose)) {
            (
                "sphere",
                None,
                Shape::Ball {
                    center,
                    radius: 0.3,
                },
            ) => {
                assert_eq!(center, Vector3::new(0.4, 0.0, 0.4));
            }
            ("sphere", None, Shape::Ball { radius, .. }) => assert!((radius - 0.05).abs() < 1e-15),
            ("surface", Some("table"), Shape::Plane { normal, point }) => {
                assert_eq!((normal, point), (Vector3::z(), Vector3::new(1.0, 2.0, 3.0)));
            }
            ("box", Some("workspace"), Shape::Cuboid { center, half }) => {
                assert_eq!(center, Vector3::new(1.0, 2.0, 3.0));
                assert!((half - Vector3::new(0.3, 0.3, 0.2)).norm() < 1e-15);
            }
            ("plane", None, Shape::Plane { normal, .. }) => assert_eq!(normal, Vector3::z()),
            ("avoid", None, Shape::Cuboid { center, half }) => {
                assert!((center - Vector3::new(0.6, 0.0, 0.2)).norm() < 1e-15);
                assert!((half - Vector3::new(0.05, 0.05, 0.2)).norm() < 1e-15);
            }
            ("cylinder", None, Shape::Cylinder { axis, radius, .. }) => {
                assert_eq!(axis, Vector3::z());
                assert!((radius - 0.05).abs() < 1e-15);
            }
            ("rcm", None, Shape::Port { point }) => {
                assert!((point - Vector3::new(0.45, 0.0, 0.35)).norm() < 1e-15);
            }
            ("mesh", None, Shape::Mesh { vertices, faces }) => {
                assert!(faces.iter().flatten().all(|&i| i < vertices.len()));
            }
            (kind, frame, shape) => panic!("{kind} in {frame:?}: {shape:?}"),
        }
    }
    drawn.sort_unstable();
    drawn.dedup();
    assert_eq!(
        drawn,
        [
            "avoid", "box", "cylinder", "mesh", "plane", "rcm", "sphere", "surface"
        ]
    );
}
