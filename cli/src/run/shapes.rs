//! The fixtures' geometry as seen in the run plot's views: which fixtures have
//! a shape in base coordinates, how far each reaches, and its outline in a view
//! that shows two of the three axes.

use nalgebra::Vector3;
use std::ops::Range;
use vfc::dsl::kinds::shape::Shape;
use vfc::dsl::program::CompiledFixture;

/// The shapes of the fixtures whose kind has a region (the kinds table's
/// `shape`), with their names, in base coordinates; a region carried by a
/// frame is placed at that frame's pose in `frames`.
pub(super) fn shapes(
    fixtures: &[CompiledFixture],
    frames: &[(String, nalgebra::Isometry3<f64>)],
) -> Vec<(String, Shape)> {
    fixtures
        .iter()
        .filter_map(|f| {
            let placed = (f.kind.shape)(&f.args)?;
            let pose = match &placed.frame {
                None => nalgebra::Isometry3::identity(),
                Some(name) => frames.iter().find(|(m, _)| m == name)?.1,
            };
            Some((f.name.clone(), placed.in_base(&pose)))
        })
        .collect()
}

/// What the plot does with a shape.
pub(super) trait Draw {
    /// Adds the points this shape must keep in view to `points`.
    fn extent(&self, points: &mut Vec<Vector3<f64>>);
    /// Polylines of the shape seen along the third axis, in the view showing
    /// axes `h` and `v` over the ranges `(xr, yr)`; `slice` is the point whose
    /// third coordinate cuts planes. Empty for a port (drawn as a cross) and a
    /// plane parallel to the view.
    fn outline(
        &self,
        h: usize,
        v: usize,
        ranges: (&Range<f64>, &Range<f64>),
        slice: Vector3<f64>,
    ) -> Vec<Vec<(f64, f64)>>;
}

impl Draw for Shape {
    fn extent(&self, points: &mut Vec<Vector3<f64>>) {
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
            // A plane reaches everywhere; a shape added later is drawn once known here.
            _ => {}
        }
    }

    fn outline(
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
            _ => Vec::new(),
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
