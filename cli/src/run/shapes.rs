//! The fixtures' geometry as seen in the run plot's views: which fixtures have
//! a shape in base coordinates, how far each reaches, and its outline in a view
//! that shows two of the three axes.

use nalgebra::Vector3;
use std::ops::Range;
use vfc::dsl::program::CompiledFixture;

/// Something to draw in a view.
pub(super) enum Shape {
    /// A plane's trace: points with `n'(p - p0) = 0` in the view's slice.
    Plane {
        normal: Vector3<f64>,
        point: Vector3<f64>,
    },
    /// A ball (drawn as its slice through the centre).
    Ball { center: Vector3<f64>, radius: f64 },
    /// A port (a cross) with its tolerance.
    Port { point: Vector3<f64> },
    /// An axis-aligned box.
    Cuboid {
        center: Vector3<f64>,
        half: Vector3<f64>,
    },
    /// An infinite cylinder: a point of its axis, the unit axis, the radius.
    Cylinder {
        point: Vector3<f64>,
        axis: Vector3<f64>,
        radius: f64,
    },
    /// A triangle mesh (drawn as its edges).
    Mesh {
        vertices: Vec<Vector3<f64>>,
        faces: Vec<[usize; 3]>,
    },
}

/// The shapes of the fixtures that have a place in base coordinates, with
/// their names; frames are taken at their `frames` poses.
pub(super) fn shapes(
    fixtures: &[CompiledFixture],
    frames: &[(String, nalgebra::Isometry3<f64>)],
) -> Vec<(String, Shape)> {
    let frame = |f: &CompiledFixture, p: &str| match f.args.get(p).map(|a| &a.val) {
        Some(vfc::dsl::value::Val::Frame(n, _)) => {
            frames.iter().find(|(m, _)| m == n).map(|(_, pose)| *pose)
        }
        _ => None,
    };
    fixtures
        .iter()
        .filter_map(|f| {
            let a = &f.args;
            let shape = match f.kind.name {
                "plane" => Shape::Plane {
                    normal: a.vec3("normal").ok()?.normalize(),
                    point: a.vec3("through").ok()?,
                },
                "surface" => {
                    let pose = frame(f, "on")?;
                    Shape::Plane {
                        normal: pose.rotation * Vector3::z(),
                        point: pose.translation.vector,
                    }
                }
                "sphere" => Shape::Ball {
                    center: a.vec3("center").ok()?,
                    radius: a.number("radius").ok()?,
                },
                "rcm" => Shape::Port {
                    point: a.vec3("through").ok()?,
                },
                "box" => Shape::Cuboid {
                    center: frame(f, "in")?.translation.vector,
                    half: a.vec3("half_extents").ok()?,
                },
                "cylinder" => Shape::Cylinder {
                    point: a.vec3("through").ok()?,
                    axis: a.vec3("axis").ok()?.try_normalize(0.0)?,
                    radius: a.number("radius").ok()?,
                },
                "mesh" => {
                    let row = |r: &Vec<f64>| (r.len() == 3).then(|| [r[0], r[1], r[2]]);
                    let vertices: Vec<_> = a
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
                    // The checker keeps indices in range; a hand-made file may not.
                    if faces.iter().flatten().any(|&i| i >= vertices.len()) {
                        return None;
                    }
                    Shape::Mesh {
                        vertices: vertices.into_iter().map(Vector3::from).collect(),
                        faces,
                    }
                }
                // `cone` limits an orientation and has no place in these views.
                _ => return None,
            };
            Some((f.name.clone(), shape))
        })
        .collect()
}

impl Shape {
    /// Adds the points this shape must keep in view to `points`.
    pub(super) fn extent(&self, points: &mut Vec<Vector3<f64>>) {
        match self {
            Shape::Ball { center, radius } => {
                points.push(center.add_scalar(*radius));
                points.push(center.add_scalar(-radius));
            }
            Shape::Port { point } => points.push(*point),
            Shape::Cuboid { center, half } => {
                points.push(center + half);
                points.push(center - half);
            }
            Shape::Cylinder { point, radius, .. } => {
                points.push(point.add_scalar(*radius));
                points.push(point.add_scalar(-radius));
            }
            Shape::Mesh { vertices, .. } => points.extend(vertices),
            Shape::Plane { .. } => {}
        }
    }

    /// Polylines of the shape seen along the third axis, in the view showing
    /// axes `h` and `v` over the ranges `(xr, yr)`; `slice` is the point whose
    /// third coordinate cuts planes. Empty for a port (drawn as a cross) and a
    /// plane parallel to the view.
    pub(super) fn outline(
        &self,
        h: usize,
        v: usize,
        (xr, yr): (&Range<f64>, &Range<f64>),
        slice: Vector3<f64>,
    ) -> Vec<Vec<(f64, f64)>> {
        match self {
            Shape::Plane { normal, point } => vec![{
                // Points of the plane in the slice through the first tip position.
                let (a, b) = (normal[h], normal[v]);
                if a.abs() < 1e-9 && b.abs() < 1e-9 {
                    return Vec::new(); // parallel to the view: no trace
                }
                let off = 3 - h - v;
                let c = normal.dot(point) - normal[off] * slice[off];
                if b.abs() >= a.abs() {
                    [xr.start, xr.end]
                        .iter()
                        .map(|&x| (x, (c - a * x) / b))
                        .collect()
                } else {
                    [yr.start, yr.end]
                        .iter()
                        .map(|&y| ((c - b * y) / a, y))
                        .collect()
                }
            }],
            Shape::Ball { center, radius } => vec![circle((center[h], center[v]), *radius)],
            Shape::Cuboid { center, half } => vec![
                [
                    (-1.0, -1.0),
                    (1.0, -1.0),
                    (1.0, 1.0),
                    (-1.0, 1.0),
                    (-1.0, -1.0),
                ]
                .iter()
                .map(|(sx, sy)| (center[h] + sx * half[h], center[v] + sy * half[v]))
                .collect(),
            ],
            Shape::Cylinder {
                point,
                axis,
                radius,
            } => {
                // Seen along the third axis, the cylinder's outline is two lines
                // at `radius` either side of the axis' trace, or a circle when
                // the axis points along the line of sight.
                let (p, d) = ((point[h], point[v]), (axis[h], axis[v]));
                let len = d.0.hypot(d.1);
                if len < 1e-9 {
                    vec![circle(p, *radius)]
                } else {
                    let (ux, uy) = (d.0 / len, d.1 / len);
                    let reach = (xr.end - xr.start).hypot(yr.end - yr.start)
                        + (p.0 - xr.start).abs().max((p.0 - xr.end).abs())
                        + (p.1 - yr.start).abs().max((p.1 - yr.end).abs());
                    [-radius, *radius]
                        .iter()
                        .map(|off| {
                            let (cx, cy) = (p.0 - uy * off, p.1 + ux * off);
                            vec![
                                (cx - ux * reach, cy - uy * reach),
                                (cx + ux * reach, cy + uy * reach),
                            ]
                        })
                        .collect()
                }
            }
            Shape::Mesh { vertices, faces } => faces
                .iter()
                .map(|f| {
                    [f[0], f[1], f[2], f[0]]
                        .iter()
                        .map(|&i| (vertices[i][h], vertices[i][v]))
                        .collect()
                })
                .collect(),
            Shape::Port { .. } => Vec::new(),
        }
    }
}

/// A circle of `radius` around `center`, as a closed polyline.
fn circle(center: (f64, f64), radius: f64) -> Vec<(f64, f64)> {
    (0..=90)
        .map(|i| {
            let t = i as f64 / 90.0 * std::f64::consts::TAU;
            (center.0 + radius * t.cos(), center.1 + radius * t.sin())
        })
        .collect()
}
