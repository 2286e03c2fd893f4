//! Collision geometry: distances against brute force, and the distance
//! gradient (the normal at the closest point) against finite differences of
//! rigid motions, with the degenerate cases: parallel capsules, a point on an
//! edge of a box, contact, and penetration (the normal still points out).

use crate::common::rng::Rng;
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use vfc::geometry::{Body, Shape, between, distance, point_distance};

fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

fn shapes() -> Vec<Shape> {
    vec![
        Shape::HalfSpace {
            normal: Unit::new_normalize(v(0.2, -0.1, 1.0)),
            point: v(0.0, 0.0, 0.1),
        },
        Shape::Sphere {
            center: v(0.3, 0.1, 0.4),
            radius: 0.12,
        },
        Shape::Capsule {
            a: v(0.5, -0.3, 0.0),
            b: v(0.5, -0.2, 1.0),
            radius: 0.06,
        },
        Shape::Cuboid {
            pose: Isometry3::from_parts(
                Translation3::new(0.4, 0.2, 0.3),
                UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5),
            ),
            half: v(0.1, 0.2, 0.05),
        },
        Shape::Triangle([v(0.2, 0.0, 0.6), v(0.6, 0.1, 0.7), v(0.3, 0.5, 0.5)]),
    ]
}

fn pose(rng: &mut Rng) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(
            rng.uniform(-0.2, 0.9),
            rng.uniform(-0.5, 0.6),
            rng.uniform(-0.1, 0.9),
        ),
        UnitQuaternion::from_euler_angles(
            rng.uniform(-3.0, 3.0),
            rng.uniform(-1.5, 1.5),
            rng.uniform(-3.0, 3.0),
        ),
    )
}

const FOREARM: Body = Body {
    a: Vector3::new(0.0, 0.0, 0.0),
    b: Vector3::new(0.0, 0.05, -0.3),
    radius: 0.04,
};

/// The minimum over the segment, by a fine grid: `distance` is never above it
/// and at most a hair below (the grid misses the exact minimiser).
#[test]
fn distances_are_the_minimum_over_the_body() {
    let mut rng = Rng::new(5);
    for shape in shapes() {
        for _ in 0..200 {
            let at = pose(&mut rng);
            let c = distance(&FOREARM, &at, &shape);
            let (a, b) = FOREARM.placed(&at);
            let grid = (0..=2000)
                .map(|i| point_distance(&(a + (b - a) * (i as f64 / 2000.0)), &shape).0)
                .fold(f64::INFINITY, f64::min)
                - FOREARM.radius;
            assert!(
                c.distance <= grid + 1e-12,
                "{shape:?}: {} > {grid}",
                c.distance
            );
            // The grid misses a V-shaped minimum inside a box by up to its
            // spacing times the slope.
            assert!(
                c.distance >= grid - 2e-4,
                "{shape:?}: {} << {grid}",
                c.distance
            );
            // Apart, the closest point is on the body's surface, at that distance.
            if c.distance >= 0.0 {
                let (d, _) = point_distance(&c.on_body, &shape);
                assert!(
                    (d - c.distance).abs() < 1e-9,
                    "{shape:?}: {d} vs {}",
                    c.distance
                );
            }
        }
    }
}

/// Moving the body rigidly by `h` along a twist changes the distance by
/// `h n.(v + w x (p - o))` to first order, wherever the closest point is
/// unique; contact and penetration included.
#[test]
fn the_normal_is_the_gradient_of_the_distance() {
    let mut rng = Rng::new(9);
    let h = 1e-7;
    let mut deep = 0;
    for shape in shapes() {
        for _ in 0..300 {
            let at = pose(&mut rng);
            let c = distance(&FOREARM, &at, &shape);
            let lin = v(
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
            );
            let ang = v(
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
            );
            let moved = |h: f64| {
                let o = at.translation.vector;
                let r = UnitQuaternion::from_scaled_axis(ang * h);
                Isometry3::from_parts(Translation3::from(o + lin * h), r * at.rotation)
            };
            let fd = (distance(&FOREARM, &moved(h), &shape).distance
                - distance(&FOREARM, &moved(-h), &shape).distance)
                / (2.0 * h);
            let speed = lin + ang.cross(&(c.on_body - at.translation.vector));
            let predicted = c.normal.dot(&speed);
            let (sheet, solid_box) = (
                matches!(shape, Shape::Triangle(_)),
                matches!(shape, Shape::Cuboid { .. }),
            );
            if sheet && c.distance + FOREARM.radius < 1e-6 {
                continue; // the segment touches a sheet: the distance has a kink
            }
            if solid_box && c.distance < 0.0 {
                // Inside a box the depth is the nearest face's, with kinks
                // where faces tie; the normal points out through that face.
                let Shape::Cuboid { pose: box_pose, .. } = shape else {
                    unreachable!()
                };
                let deepest = c.on_body + c.normal.into_inner() * FOREARM.radius;
                assert!(c.normal.dot(&(deepest - box_pose.translation.vector)) >= 0.0);
                continue;
            }
            deep += usize::from(c.distance < 0.0);
            assert!(
                (fd - predicted).abs() < 1e-5 * (1.0 + speed.norm()),
                "{shape:?} d = {}: fd {fd} vs {predicted}",
                c.distance
            );
        }
    }
    assert!(deep > 20, "penetrating poses were tested ({deep})");
}

#[test]
fn parallel_capsules_have_the_gap_between_their_surfaces_as_distance() {
    let pillar = Shape::Capsule {
        a: v(0.5, 0.0, 0.0),
        b: v(0.5, 0.0, 1.0),
        radius: 0.05,
    };
    let upright = Body::capsule(v(0.0, 0.0, 0.0), v(0.0, 0.0, 0.5), 0.04);
    let at = Isometry3::translation(0.3, 0.0, 0.2);
    let c = distance(&upright, &at, &pillar);
    assert!((c.distance - 0.11).abs() < 1e-12, "{}", c.distance);
    assert!((c.normal.into_inner() - v(-1.0, 0.0, 0.0)).norm() < 1e-12);
    // The closest point is in the middle of the overlap, so it moves smoothly.
    assert!((c.on_body.z - 0.45).abs() < 1e-12, "{}", c.on_body);
    // Translations are still differentiable: the normal gives the rate.
    let h = 1e-6;
    let step = |dx: f64| {
        distance(
            &upright,
            &Isometry3::translation(0.3 + dx, 0.0, 0.2),
            &pillar,
        )
    };
    let fd = (step(h).distance - step(-h).distance) / (2.0 * h);
    assert!((fd + 1.0).abs() < 1e-6);
}

#[test]
fn a_point_beyond_an_edge_of_a_box_is_nearest_to_the_edge() {
    let cuboid = Shape::Cuboid {
        pose: Isometry3::identity(),
        half: v(0.1, 0.1, 0.1),
    };
    // Off the edge x = y = 0.1, at 45 degrees.
    let (d, n) = point_distance(&v(0.2, 0.2, 0.0), &cuboid);
    assert!((d - 0.1 * 2f64.sqrt()).abs() < 1e-12);
    assert!((n.into_inner() - v(1.0, 1.0, 0.0).normalize()).norm() < 1e-12);
    // Exactly on the edge: contact, the normal out of the box.
    let (d, n) = point_distance(&v(0.1, 0.1, 0.0), &cuboid);
    assert_eq!(d, 0.0);
    assert!(n.x >= 0.0 && n.y >= 0.0 && (n.norm() - 1.0).abs() < 1e-12);
}

#[test]
fn contact_and_penetration_keep_the_normal_pointing_out() {
    let ball = Shape::Sphere {
        center: v(0.0, 0.0, 0.0),
        radius: 0.2,
    };
    let probe = Body::sphere(v(0.0, 0.0, 0.0), 0.05);
    for (z, d) in [(0.25, 0.0), (0.1, -0.15), (0.3, 0.05)] {
        let c = distance(&probe, &Isometry3::translation(0.0, 0.0, z), &ball);
        assert!((c.distance - d).abs() < 1e-12, "z = {z}: {}", c.distance);
        assert!((c.normal.into_inner() - v(0.0, 0.0, 1.0)).norm() < 1e-12);
    }
    // Inside a box: out through the nearest face, the depth as distance.
    let cuboid = Shape::Cuboid {
        pose: Isometry3::identity(),
        half: v(0.3, 0.3, 0.1),
    };
    let c = distance(&probe, &Isometry3::translation(0.05, 0.0, 0.06), &cuboid);
    assert!(
        (c.distance - (-0.04 - 0.05)).abs() < 1e-12,
        "{}",
        c.distance
    );
    assert_eq!(c.normal, Vector3::z_axis());
}

#[test]
fn two_bodies_measure_between_their_surfaces() {
    let a = Body::capsule(v(0.0, 0.0, 0.0), v(0.0, 0.0, 0.4), 0.05);
    let b = Body::capsule(v(0.0, -0.2, 0.0), v(0.0, 0.2, 0.0), 0.03);
    let (c, on_b) = between(
        &a,
        &Isometry3::identity(),
        &b,
        &Isometry3::translation(0.2, 0.0, 0.2),
    );
    assert!((c.distance - 0.12).abs() < 1e-12, "{}", c.distance);
    assert!((c.on_body - v(0.05, 0.0, 0.2)).norm() < 1e-12);
    assert!((on_b - v(0.17, 0.0, 0.2)).norm() < 1e-12);
    assert!((c.normal.into_inner() - v(-1.0, 0.0, 0.0)).norm() < 1e-12);
}
