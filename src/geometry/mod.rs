//! Distances between collision bodies and obstacles, for collision avoidance.
//!
//! A [`Body`] is a capsule: the points within `radius` of a segment `a..b`
//! (a sphere when `a = b`), in the coordinates of the frame that carries it.
//! A [`Shape`] is a convex obstacle in base coordinates: a half-space, a
//! sphere, a capsule, a box, or a triangle. [`distance`] gives the signed
//! distance `d` between a body placed at a pose and a shape (negative when
//! they overlap: minus the depth), the body's closest point `w`, and the unit
//! normal `n` along which moving `w` increases `d`:
//!
//! ```text
//! d = min_t sdf(a + t (b - a)) - radius,    t in [0, 1],    d(w + e n) ≈ d + e
//! ```
//!
//! `sdf` is the shape's signed distance. It is convex for every shape here,
//! so the minimum over the segment is found in closed form for planes,
//! spheres and capsules, and by a golden-section search of 40 steps (the
//! bracket shrinks to `5e-9` of the segment) for boxes and triangles. When
//! they overlap the normal still points out, the way that separates them.
//! Nothing here allocates.
//!
//! ```
//! use nalgebra::{Isometry3, Vector3};
//! use vfc::geometry::{distance, Body, Shape};
//!
//! let forearm = Body::capsule(Vector3::zeros(), Vector3::new(0.0, 0.0, -0.3), 0.05);
//! let table = Shape::HalfSpace { normal: Vector3::z_axis(), point: Vector3::zeros() };
//! let at = Isometry3::translation(0.4, 0.0, 0.5);
//! let c = distance(&forearm, &at, &table);
//! assert!((c.distance - 0.15).abs() < 1e-12); // 0.5 - 0.3 - 0.05
//! assert_eq!(c.normal, Vector3::z_axis());
//! ```

mod segment;
mod triangle;

pub use segment::{closest_between, closest_to_point};
pub use triangle::closest_on_triangle;

use nalgebra::{Isometry3, Point3, Unit, Vector3};

/// A capsule carried by a frame: the points within `radius` of `a..b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    /// One end of the segment, m, in the frame's coordinates.
    pub a: Vector3<f64>,
    /// The other end (equal to `a` for a sphere).
    pub b: Vector3<f64>,
    /// Radius, m.
    pub radius: f64,
}

impl Body {
    /// A sphere of `radius` around `center`.
    pub fn sphere(center: Vector3<f64>, radius: f64) -> Self {
        Self {
            a: center,
            b: center,
            radius,
        }
    }

    /// A capsule of `radius` around `a..b`.
    pub fn capsule(a: Vector3<f64>, b: Vector3<f64>, radius: f64) -> Self {
        Self { a, b, radius }
    }

    /// The segment in base coordinates, with the frame at `pose`.
    pub fn placed(&self, pose: &Isometry3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        (
            (pose * Point3::from(self.a)).coords,
            (pose * Point3::from(self.b)).coords,
        )
    }

    /// The centre of the smallest ball around the segment (its midpoint), in
    /// the frame's coordinates.
    pub fn middle(&self) -> Vector3<f64> {
        0.5 * (self.a + self.b)
    }

    /// The radius of the ball around [`Body::middle`] that holds the whole
    /// body (for culling).
    pub fn reach(&self) -> f64 {
        0.5 * (self.b - self.a).norm() + self.radius
    }
}

/// A convex obstacle, in base coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Shape {
    /// Everything on the side of the plane opposite to `normal`: a table top
    /// whose surface passes through `point`.
    HalfSpace {
        /// Unit normal, pointing out of the obstacle.
        normal: Unit<Vector3<f64>>,
        /// A point of the surface.
        point: Vector3<f64>,
    },
    /// A ball.
    Sphere {
        /// Centre, m.
        center: Vector3<f64>,
        /// Radius, m.
        radius: f64,
    },
    /// The points within `radius` of `a..b` (a pillar, a tool shaft).
    Capsule {
        /// One end, m.
        a: Vector3<f64>,
        /// The other end, m.
        b: Vector3<f64>,
        /// Radius, m.
        radius: f64,
    },
    /// A box of half extents `half` along the axes of `pose`, centred on it.
    Cuboid {
        /// Centre and axes.
        pose: Isometry3<f64>,
        /// Half the size along each axis, m.
        half: Vector3<f64>,
    },
    /// A triangle (of a mesh); it has no inside.
    Triangle([Vector3<f64>; 3]),
}

/// The closest approach of a body and a shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Signed distance, m (negative: the depth of the overlap).
    pub distance: f64,
    /// The body's closest point, m, in base coordinates.
    pub on_body: Vector3<f64>,
    /// The direction in which moving `on_body` increases the distance.
    pub normal: Unit<Vector3<f64>>,
}

/// Signed distance from `p` to `shape`, and the outward unit direction.
pub fn point_distance(p: &Vector3<f64>, shape: &Shape) -> (f64, Unit<Vector3<f64>>) {
    match shape {
        Shape::HalfSpace { normal, point } => (normal.dot(&(p - point)), *normal),
        Shape::Sphere { center, radius } => away(p - center, *radius),
        Shape::Capsule { a, b, radius } => {
            let t = closest_to_point(p, a, b);
            away(p - (a + (b - a) * t), *radius)
        }
        Shape::Cuboid { pose, half } => {
            let x = pose.inverse_transform_vector(&(p - pose.translation.vector));
            let q = x.zip_map(half, |x, h| x.clamp(-h, h));
            let out = x - q;
            if out.norm_squared() > 0.0 {
                let d = out.norm();
                return (d, Unit::new_unchecked(pose.rotation * (out / d)));
            }
            // Inside: out through the nearest face.
            let depth = half - x.abs();
            let k = depth.imin();
            let sign = if x[k] >= 0.0 { 1.0 } else { -1.0 };
            let n = pose.rotation * Vector3::ith(k, sign);
            (-depth[k], Unit::new_unchecked(n))
        }
        Shape::Triangle([a, b, c]) => {
            let q = closest_on_triangle(p, a, b, c);
            let v = p - q;
            let d = v.norm();
            if d > 0.0 {
                return (d, Unit::new_unchecked(v / d));
            }
            let face = (b - a).cross(&(c - a));
            (
                0.0,
                Unit::try_new(face, 1e-300).unwrap_or(Vector3::z_axis()),
            )
        }
    }
}

/// Signed distance from `x`, in a box's own axes, to the box of half extents
/// `half` centred on the origin.
fn box_distance(x: &Vector3<f64>, half: &Vector3<f64>) -> f64 {
    let q = x.abs() - half;
    let outside = q.sup(&Vector3::zeros()).norm();
    outside + q.max().min(0.0)
}

/// Distance `|v| - radius` and the direction of `v` (`+z` for `v = 0`).
fn away(v: Vector3<f64>, radius: f64) -> (f64, Unit<Vector3<f64>>) {
    let d = v.norm();
    let n = if d > 0.0 {
        Unit::new_unchecked(v / d)
    } else {
        Vector3::z_axis()
    };
    (d - radius, n)
}

/// The closest approach of `body`, carried by a frame at `pose`, and `shape`.
pub fn distance(body: &Body, pose: &Isometry3<f64>, shape: &Shape) -> Contact {
    let (a, b) = body.placed(pose);
    let t = match shape {
        Shape::HalfSpace { normal, point } => {
            if normal.dot(&(a - point)) <= normal.dot(&(b - point)) {
                0.0
            } else {
                1.0
            }
        }
        Shape::Sphere { center, .. } => closest_to_point(center, &a, &b),
        Shape::Capsule { a: c, b: d, .. } => closest_between(&a, &b, c, d).0,
        Shape::Cuboid { pose, half } => {
            // In the box's own axes the distance is a clamp per axis.
            let to_box =
                |p: Vector3<f64>| pose.inverse_transform_vector(&(p - pose.translation.vector));
            let (la, lb) = (to_box(a), to_box(b));
            golden(|t| box_distance(&(la + (lb - la) * t), half))
        }
        Shape::Triangle(_) => golden(|t| point_distance(&(a + (b - a) * t), shape).0),
    };
    let centre = a + (b - a) * t;
    let (d, n) = point_distance(&centre, shape);
    Contact {
        distance: d - body.radius,
        on_body: centre - n.into_inner() * body.radius,
        normal: n,
    }
}

/// The closest approach of two bodies, `first` at `pose_a` and `second` at
/// `pose_b`; the normal is the direction in which moving the first body's
/// point increases the distance.
pub fn between(
    first: &Body,
    pose_a: &Isometry3<f64>,
    second: &Body,
    pose_b: &Isometry3<f64>,
) -> (Contact, Vector3<f64>) {
    let ((a1, b1), (a2, b2)) = (first.placed(pose_a), second.placed(pose_b));
    let (s, t) = closest_between(&a1, &b1, &a2, &b2);
    let (c1, c2) = (a1 + (b1 - a1) * s, a2 + (b2 - a2) * t);
    let (d, n) = away(c1 - c2, first.radius + second.radius);
    let contact = Contact {
        distance: d,
        on_body: c1 - n.into_inner() * first.radius,
        normal: n,
    };
    (contact, c2 + n.into_inner() * second.radius)
}

/// Golden-section steps: the bracket shrinks by 0.618 each, to `5e-9` of the
/// segment (1.5 nm on a 30 cm link).
const GOLDEN_STEPS: usize = 40;

/// The minimiser in `[0, 1]` of a convex function, by golden-section search.
fn golden(f: impl Fn(f64) -> f64) -> f64 {
    const INV_PHI: f64 = 0.618_033_988_749_894_8;
    let (mut lo, mut hi) = (0.0, 1.0);
    let mut x1 = hi - INV_PHI * (hi - lo);
    let mut x2 = lo + INV_PHI * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..GOLDEN_STEPS {
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - INV_PHI * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + INV_PHI * (hi - lo);
            f2 = f(x2);
        }
    }
    let mid = 0.5 * (lo + hi);
    // The ends, where a convex function on a segment most often has its minimum.
    [0.0, mid, 1.0]
        .into_iter()
        .map(|t| (f(t), t))
        .fold(
            (f64::INFINITY, mid),
            |best, c| if c.0 < best.0 { c } else { best },
        )
        .1
}
