//! Collision bodies from a URDF's `<collision>` elements, as capsules
//! ([`Body`]) in the link's frame.
//!
//! - `sphere`: exact.
//! - `capsule` (radius `r`, length `L` of its cylinder part, along the
//!   element's z axis): exact, the segment `±L/2 z`.
//! - `cylinder` (radius `r`, length `L`): the capsule around the same segment,
//!   which holds the cylinder and adds a cap of radius `r` at each end.
//! - `box` (size `s`): the capsule along its longest axis, from face to face,
//!   whose radius is the half-diagonal of the other two sides: it holds the box.
//! - `mesh`: not read (declare its bodies in the `.vf` file instead).
//!
//! The approximations only ever add room around the link, so avoidance stays
//! on the safe side.

use crate::geometry::Body;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

/// The bodies of `link`'s collision elements (meshes left out), and how many
/// meshes there were. A size that is negative or not a number is refused with
/// what is wrong.
pub fn link_bodies(link: &urdf_rs::Link) -> Result<(Vec<Body>, usize), String> {
    let mut bodies = Vec::new();
    let mut meshes = 0;
    for c in &link.collision {
        let (x, r) = (c.origin.xyz.0, c.origin.rpy.0);
        let at = Isometry3::from_parts(
            Translation3::new(x[0], x[1], x[2]),
            UnitQuaternion::from_euler_angles(r[0], r[1], r[2]),
        );
        let point = |v: Vector3<f64>| (at * Point3::from(v)).coords;
        let size = |v: f64, what: &str| {
            if v.is_finite() && v >= 0.0 {
                Ok(v)
            } else {
                Err(format!(
                    "link `{}`: a collision {what} of {v} (sizes are finite and not negative)",
                    link.name
                ))
            }
        };
        let along = |axis: Vector3<f64>, half: f64, radius: f64| {
            Body::capsule(point(-axis * half), point(axis * half), radius)
        };
        match &c.geometry {
            urdf_rs::Geometry::Sphere { radius } => {
                bodies.push(Body::sphere(
                    point(Vector3::zeros()),
                    size(*radius, "radius")?,
                ));
            }
            urdf_rs::Geometry::Capsule { radius, length }
            | urdf_rs::Geometry::Cylinder { radius, length } => {
                let (r, l) = (size(*radius, "radius")?, size(*length, "length")?);
                bodies.push(along(Vector3::z(), 0.5 * l, r));
            }
            urdf_rs::Geometry::Box { size: s } => {
                let s = Vector3::new(
                    size(s.0[0], "box side")?,
                    size(s.0[1], "box side")?,
                    size(s.0[2], "box side")?,
                ) * 0.5;
                let k = s.imax();
                let (i, j) = ((k + 1) % 3, (k + 2) % 3);
                let radius = (s[i] * s[i] + s[j] * s[j]).sqrt();
                bodies.push(along(Vector3::ith(k, 1.0), s[k], radius));
            }
            urdf_rs::Geometry::Mesh { .. } => meshes += 1,
        }
    }
    Ok((bodies, meshes))
}
