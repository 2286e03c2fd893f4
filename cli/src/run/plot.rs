//! The SVG of a run: the tip's path against the fixtures' geometry (side and
//! top views), the joint trajectories within their limits, and the constraint
//! rooms and slack values over time.

use super::shapes::{Draw, shapes};
use nalgebra::Vector3;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::error::Error;
use std::ops::Range;
use std::path::Path;
use vfc::dsl::kinds::shape::Shape;
use vfc::sim::RunLog;

type Drawn = Result<(), Box<dyn Error>>;

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// A view of base coordinates: which two axes are drawn.
#[derive(Clone, Copy)]
struct View {
    h: usize,
    v: usize,
    name: &'static str,
}

fn span(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return -1.0..1.0;
    }
    let pad = ((hi - lo) * 0.15).max(0.02);
    (lo - pad)..(hi + pad)
}

/// Widens the smaller range so that one metre has the same length on both axes
/// of a `w` by `h` pixel plot.
fn equal_aspect(x: Range<f64>, y: Range<f64>, w: f64, h: f64) -> (Range<f64>, Range<f64>) {
    let (dx, dy) = (x.end - x.start, y.end - y.start);
    if dx / w > dy / h {
        let grow = (dx * h / w - dy) / 2.0;
        (x, (y.start - grow)..(y.end + grow))
    } else {
        let grow = (dy * w / h - dx) / 2.0;
        ((x.start - grow)..(x.end + grow), y)
    }
}

fn draw_view(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    view: View,
    log: &RunLog,
    shapes: &[(String, Shape)],
) -> Drawn {
    let (h, v) = (view.h, view.v);
    let mut points: Vec<Vector3<f64>> = log.records.iter().map(|r| r.tip).collect();
    points.extend(log.records.iter().filter_map(|r| r.goal));
    for (_, s) in shapes {
        s.extent(&mut points);
    }
    let (pw, ph) = area.dim_in_pixel();
    let (xr, yr) = equal_aspect(
        span(points.iter().map(|p| p[h])),
        span(points.iter().map(|p| p[v])),
        pw as f64 - 70.0,
        ph as f64 - 70.0,
    );
    let axis = ["x", "y", "z"];
    let mut chart = ChartBuilder::on(area)
        .caption(view.name, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(45)
        .build_cartesian_2d(xr.clone(), yr.clone())?;
    chart
        .configure_mesh()
        .x_desc(format!("{} (m)", axis[h]))
        .y_desc(format!("{} (m)", axis[v]))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    let slice = log.records.first().map_or(Vector3::zeros(), |r| r.tip);
    for (k, (name, s)) in shapes.iter().enumerate() {
        let color = PALETTE[(k + 3) % PALETTE.len()];
        if let Shape::Port { point } = s {
            let (x, y) = (point[h], point[v]);
            chart
                .draw_series(std::iter::once(Cross::new(
                    (x, y),
                    6,
                    color.stroke_width(2),
                )))?
                .label(name.as_str())
                .legend(move |(x, y)| Cross::new((x + 10, y), 5, color.stroke_width(2)));
            continue;
        }
        let series = s.outline(h, v, (&xr, &yr), slice);
        for (i, line) in series.into_iter().enumerate() {
            let drawn = chart.draw_series(LineSeries::new(line, color.stroke_width(2)))?;
            if i == 0 {
                drawn
                    .label(name.as_str())
                    .legend(swatch(color.stroke_width(2)));
            }
        }
    }
    let goal: Vec<(f64, f64)> = log
        .records
        .iter()
        .filter_map(|r| r.goal)
        .map(|g| (g[h], g[v]))
        .collect();
    if !goal.is_empty() {
        chart
            .draw_series(LineSeries::new(goal, BLACK.mix(0.35).stroke_width(1)))?
            .label("goal")
            .legend(swatch(BLACK.mix(0.35)));
    }
    let tip: Vec<(f64, f64)> = log.records.iter().map(|r| (r.tip[h], r.tip[v])).collect();
    chart
        .draw_series(LineSeries::new(tip, PALETTE[0].stroke_width(2)))?
        .label("tip")
        .legend(swatch(PALETTE[0].stroke_width(2)));
    legend(&mut chart)
}

/// A legend entry: a short line in `style`.
fn swatch<S: Into<ShapeStyle> + Copy>(style: S) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style)
}

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The series' legend, in the upper right corner.
fn legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>) -> Drawn {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    Ok(())
}

fn draw_joints(area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>, log: &RunLog) -> Drawn {
    let t_end = log.records.last().map_or(1.0, |r| r.t.max(1e-3));
    let mut chart = ChartBuilder::on(area)
        .caption(
            "joints within their limits (0: lower, 1: upper)",
            ("sans-serif", 16),
        )
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(45)
        .build_cartesian_2d(0.0..t_end, -0.05..1.05)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc("position in range")
        .draw()?;
    for y in [0.0, 1.0] {
        chart.draw_series(DashedLineSeries::new(
            vec![(0.0, y), (t_end, y)],
            8,
            4,
            BLACK.stroke_width(1),
        ))?;
    }
    for (j, (name, lo, hi)) in log.joints.iter().enumerate() {
        let color = PALETTE[j % PALETTE.len()];
        let (lo, hi) = (*lo, *hi);
        let finite = lo.is_finite() && hi.is_finite() && hi > lo;
        let series = log.records.iter().map(|r| {
            let q = r.q[j];
            (
                r.t,
                if finite {
                    (q - lo) / (hi - lo)
                } else {
                    0.5 + q / (2.0 * std::f64::consts::PI)
                },
            )
        });
        chart
            .draw_series(LineSeries::new(series, color.stroke_width(1)))?
            .label(name.as_str())
            .legend(swatch(color.stroke_width(2)));
    }
    legend(&mut chart)
}

fn draw_rooms(area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>, log: &RunLog) -> Drawn {
    let t_end = log.records.last().map_or(1.0, |r| r.t.max(1e-3));
    // Rooms far from their boundary say little; the plot shows the last 5 cm.
    let values = log.records.iter().flat_map(|r| {
        r.rooms
            .iter()
            .chain(&r.slacks)
            .copied()
            .map(|v| v.min(0.05))
    });
    let yr = span(values);
    let mut chart = ChartBuilder::on(area)
        .caption(
            "constraint rooms b (solid, row units, capped at 0.05) and slacks (dashed)",
            ("sans-serif", 16),
        )
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(45)
        .build_cartesian_2d(0.0..t_end, yr)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc("m or rad")
        .draw()?;
    chart.draw_series(LineSeries::new(
        vec![(0.0, 0.0), (t_end, 0.0)],
        BLACK.stroke_width(1),
    ))?;
    for (c, name) in log.room_columns.iter().enumerate() {
        let color = PALETTE[c % PALETTE.len()];
        let series: Vec<(f64, f64)> = log
            .records
            .iter()
            .filter(|r| r.rooms[c].is_finite())
            .map(|r| (r.t, r.rooms[c].min(0.05)))
            .collect();
        chart
            .draw_series(LineSeries::new(series, color.stroke_width(2)))?
            .label(name.as_str())
            .legend(swatch(color.stroke_width(2)));
    }
    for (c, name) in log.slack_columns.iter().enumerate() {
        let color = PALETTE[(c + log.room_columns.len()) % PALETTE.len()];
        let points: Vec<(f64, f64)> = log.records.iter().map(|r| (r.t, r.slacks[c])).collect();
        chart
            .draw_series(DashedLineSeries::new(points, 6, 4, color.stroke_width(2)))?
            .label(format!("slack {name}"))
            .legend(swatch(color.stroke_width(1)));
    }
    legend(&mut chart)
}

/// Writes the run's SVG to `path`.
pub fn svg(path: &Path, title: &str, log: &RunLog) -> Drawn {
    let root = SVGBackend::new(path, (1000, 1250)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 22))?;
    let (top, rest) = root.split_vertically(500);
    let (middle, bottom) = rest.split_vertically(340);
    let (left, right) = top.split_horizontally(500);
    let shapes = shapes(&log.fixtures, &log.frames);
    draw_view(
        &left,
        View {
            h: 0,
            v: 2,
            name: "side view (x, z)",
        },
        log,
        &shapes,
    )?;
    draw_view(
        &right,
        View {
            h: 0,
            v: 1,
            name: "top view (x, y)",
        },
        log,
        &shapes,
    )?;
    draw_joints(&middle, log)?;
    draw_rooms(&bottom, log)?;
    root.present()?;
    Ok(())
}
