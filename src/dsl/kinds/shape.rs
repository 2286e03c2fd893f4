//! The region a constraint kind keeps a frame in (or out of), as geometry: what
//! the run plot draws, taken from the kinds table rather than from kind names.

use super::Args;
use crate::dsl::value::Val;
use nalgebra::{Isometry3, Vector3};

/// A region's boundary, in SI units.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Shape {
    /// The plane through `point` with unit `normal`.
    Plane {
        /// Unit normal.
        normal: Vector3<f64>,
        /// A point of the plane, m.
        point: Vector3<f64>,
    },
    /// A ball.
    Ball {
        /// Centre, m.
        center: Vector3<f64>,
        /// Radius, m.
        radius: f64,
    },
    /// A port: a point a tool axis passes through.
    Port {
        /// The point, m.
        point: Vector3<f64>,
    },
    /// A box with edges along its coordinate axes.
    Cuboid {
        /// Centre, m.
        center: Vector3<f64>,
        /// Half the edge lengths, m.
        half: Vector3<f64>,
    },
    /// An infinite cylinder.
    Cylinder {
        /// A point of the axis, m.
        point: Vector3<f64>,
        /// Unit axis.
        axis: Vector3<f64>,
        /// Radius, m.
        radius: f64,
    },
    /// A triangle mesh.
    Mesh {
        /// Vertices, m.
        vertices: Vec<Vector3<f64>>,
        /// Faces as indices into `vertices`, each in range.
        faces: Vec<[usize; 3]>,
    },
}

/// A shape and the coordinates it is written in.
#[derive(Debug, Clone, PartialEq)]
pub struct Placed {
    /// The geometry.
    pub shape: Shape,
    /// `None`: base coordinates; else the frame (by name) whose coordinates
    /// they are, so the region moves with it.
    pub frame: Option<String>,
}

impl Placed {
    fn base(shape: Shape) -> Option<Self> {
        Some(Self { shape, frame: None })
    }

    /// The shape in base coordinates, given the pose of its frame (ignored for
    /// a shape in base coordinates). A box keeps its edges along the base axes.
    pub fn in_base(&self, pose: &Isometry3<f64>) -> Shape {
        if self.frame.is_none() {
            return self.shape.clone();
        }
        match &self.shape {
            Shape::Plane { normal, point } => Shape::Plane {
                normal: pose.rotation * normal,
                point: (pose * nalgebra::Point3::from(*point)).coords,
            },
            Shape::Cuboid { center, half } => Shape::Cuboid {
                center: (pose * nalgebra::Point3::from(*center)).coords,
                half: *half,
            },
            other => other.clone(),
        }
    }
}

/// No region to draw (objectives, joint-space and orientation constraints).
pub(crate) fn none(_: &Args) -> Option<Placed> {
    None
}

/// The frame named by parameter `name`.
fn frame_name(a: &Args, name: &str) -> Option<String> {
    match a.get(name).map(|x| &x.val) {
        Some(Val::Frame(n, _)) => Some(n.clone()),
        _ => None,
    }
}

pub(crate) fn plane(a: &Args) -> Option<Placed> {
    Placed::base(Shape::Plane {
        normal: a.vec3("normal").ok()?.try_normalize(0.0)?,
        point: a.vec3("through").ok()?,
    })
}

pub(crate) fn surface(a: &Args) -> Option<Placed> {
    Some(Placed {
        shape: Shape::Plane {
            normal: Vector3::z(),
            point: Vector3::zeros(),
        },
        frame: Some(frame_name(a, "on")?),
    })
}

pub(crate) fn sphere(a: &Args) -> Option<Placed> {
    Placed::base(Shape::Ball {
        center: a.vec3("center").ok()?,
        radius: a.number("radius").ok()?,
    })
}

/// An `avoid` obstacle fixed in the base: its plane, sphere or box, a
/// capsule as the cylinder round its segment (another link's body is not
/// drawn).
pub(crate) fn obstacle(a: &Args) -> Option<Placed> {
    match a.word("from").ok()? {
        "plane" => plane(a),
        "sphere" => Placed::base(Shape::Ball {
            center: a.vec3("center").ok()?,
            radius: a.number("size").ok()?,
        }),
        "box" => Placed::base(Shape::Cuboid {
            center: a.vec3("center").ok()?,
            half: a.vec3("half_extents").ok()?,
        }),
        "capsule" => match a.rows("ends").ok()? {
            [p, q] if p.len() == 3 && q.len() == 3 => {
                let (p, q) = (
                    Vector3::new(p[0], p[1], p[2]),
                    Vector3::new(q[0], q[1], q[2]),
                );
                Placed::base(Shape::Cylinder {
                    point: p,
                    axis: (q - p).try_normalize(0.0)?,
                    radius: a.number("size").ok()?,
                })
            }
            _ => None,
        },
        _ => None,
    }
}

pub(crate) fn port(a: &Args) -> Option<Placed> {
    Placed::base(Shape::Port {
        point: a.vec3("through").ok()?,
    })
}

pub(crate) fn cuboid(a: &Args) -> Option<Placed> {
    Some(Placed {
        shape: Shape::Cuboid {
            center: Vector3::zeros(),
            half: a.vec3("half_extents").ok()?,
        },
        frame: Some(frame_name(a, "in")?),
    })
}

pub(crate) fn cylinder(a: &Args) -> Option<Placed> {
    Placed::base(Shape::Cylinder {
        point: a.vec3("through").ok()?,
        axis: a.vec3("axis").ok()?.try_normalize(0.0)?,
        radius: a.number("radius").ok()?,
    })
}

pub(crate) fn mesh(a: &Args) -> Option<Placed> {
    let row = |r: &Vec<f64>| (r.len() == 3).then(|| [r[0], r[1], r[2]]);
    let vertices: Vec<[f64; 3]> = a
        .rows("vertices")
        .ok()?
        .iter()
        .map(row)
        .collect::<Option<_>>()?;
    let faces = a
        .rows("faces")
        .ok()?
        .iter()
        .map(|f| row(f).map(|f| f.map(|i| i as usize)))
        .collect::<Option<Vec<_>>>()?;
    // The checker keeps indices in range; hand-made arguments may not.
    if faces.iter().flatten().any(|&i| i >= vertices.len()) {
        return None;
    }
    Placed::base(Shape::Mesh {
        vertices: vertices.into_iter().map(Vector3::from).collect(),
        faces,
    })
}
