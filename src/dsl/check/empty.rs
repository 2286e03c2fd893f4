//! Provably empty regions: hard constraints on one frame, at one priority
//! level, that no pose satisfies together (a floor above a ceiling, a ball
//! out of reach of a box). Every cycle of such a file would be infeasible, so
//! the checker says so once, naming the fixtures.
//!
//! The geometry must be constant: planes, spheres and cylinders (inside),
//! boxes and surfaces on frames the robot file fixes (a scenario's static
//! frames), and cones under 90 degrees. Outside-regions are not convex and are
//! left out, so a reported conflict is always real.
//!
//! For the frame's position `x`, each region is a half-space `g.x <= h` or a
//! ball `||P (x - c)|| <= r` (`P = I` for a sphere, `I - a a'` for a cylinder
//! with unit axis `a`). For a tool axis, the cones `a_i.u >= cos θ_i` with
//! `θ_i < 90°` meet on the unit sphere exactly when they meet in the unit
//! ball `||u|| <= 1` (scale a common point out to the sphere), so both are
//! the same convex feasibility problem, decided with the project's dense
//! optimizer by outer approximation: minimise `||x - x0||^2` over the
//! half-spaces and tangent cuts `n.x <= n.c + r`, `n = P (x_k - c) / ||..||`,
//! of every ball the last point `x_k` violates. Each cut holds on its ball,
//! so an infeasible cut problem proves the regions empty; a point within 1 nm
//! of every ball proves them not.

use super::scope::Scope;
use crate::dsl::ast::Role;
use crate::dsl::codes::Code;
use crate::dsl::diagnostic::Diagnostic;
use crate::dsl::program::{CompiledFixture, Program};
use crate::dsl::value::Val;
use crate::optimizer::{BackendKind, ControlOptimizer, Priority, Reservation, Row, Status};
use nalgebra::{Isometry3, Matrix3, Vector3};

/// One convex region, from one fixture.
#[derive(Debug, Clone)]
enum Region {
    /// `g.x <= h`.
    Half(Vector3<f64>, f64),
    /// `||P (x - c)|| <= r`.
    Ball(Matrix3<f64>, Vector3<f64>, f64),
}

/// What the regions constrain: the frame's position, or its tool axis.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Space {
    Position,
    Axis([f64; 3]),
}

/// A frame's hard regions at one level; `None` as the fixture is the unit
/// ball of the tool-axis problem.
struct Group<'a> {
    frame: &'a str,
    level: u8,
    space: Space,
    regions: Vec<(Option<usize>, Region)>,
}

/// Far more cuts than three dimensions need; an undecided problem is not
/// reported.
const ROUNDS: usize = 200;
/// A point this close to every ball (m, or 1 for axes) is inside them.
const INSIDE: f64 = 1e-9;

impl Scope {
    /// Reports each group of hard regions that no pose satisfies (E0501).
    pub(super) fn empty_regions(&self, program: &Program, out: &mut Vec<Diagnostic>) {
        let fixed = self.robot.as_ref().map_or(&[][..], |r| &r.fixed[..]);
        let mut groups: Vec<Group<'_>> = Vec::new();
        for (i, f) in program.fixtures.iter().enumerate() {
            let Some((frame, space, regions)) = regions_of(f, fixed) else {
                continue;
            };
            let level = f.priority.map_or(Priority::CONSTRAINTS, |p| p.0);
            let group = match groups
                .iter_mut()
                .position(|g| g.frame == frame && g.level == level && g.space == space)
            {
                Some(g) => &mut groups[g],
                None => {
                    let unit = matches!(space, Space::Axis(_)).then(|| {
                        (
                            None,
                            Region::Ball(Matrix3::identity(), Vector3::zeros(), 1.0),
                        )
                    });
                    groups.push(Group {
                        frame,
                        level,
                        space,
                        regions: unit.into_iter().collect(),
                    });
                    groups.last_mut().expect("just pushed")
                }
            };
            group
                .regions
                .extend(regions.into_iter().map(|r| (Some(i), r)));
        }
        for g in &groups {
            let mut owners: Vec<usize> = g.regions.iter().filter_map(|r| r.0).collect();
            owners.dedup();
            if owners.len() < 2 {
                continue;
            }
            if let Some(conflict) = conflict(&g.regions) {
                out.push(report(program, g, &conflict));
            }
        }
    }
}

/// The frame, space and convex regions of a hard, active constraint whose
/// geometry the checker knows.
fn regions_of<'a>(
    f: &'a CompiledFixture,
    fixed: &[(String, Isometry3<f64>)],
) -> Option<(&'a str, Space, Vec<Region>)> {
    if f.role() != Role::Constraint || f.args.get("soft").is_some() || !f.is_active() {
        return None;
    }
    let a = &f.args;
    let Some(Val::Frame(frame, _)) = a.get("frame").map(|a| &a.val) else {
        return None;
    };
    let word = |name| a.word(name).ok();
    let placed = |name| match a.get(name).map(|a| &a.val) {
        Some(Val::Frame(n, _)) => fixed.iter().find(|(f, _)| f == n).map(|(_, p)| *p),
        _ => None,
    };
    let half = |normal: Vector3<f64>, point: Vector3<f64>| {
        let n = normal.normalize();
        Region::Half(-n, -n.dot(&point))
    };
    let (space, regions) = match f.kind.name {
        "plane" => (
            Space::Position,
            vec![half(a.vec3("normal").ok()?, a.vec3("through").ok()?)],
        ),
        "surface" => {
            let p = placed("on")?;
            (
                Space::Position,
                vec![half(p.rotation * Vector3::z(), p.translation.vector)],
            )
        }
        "sphere" if word("side") == Some("inside") => (
            Space::Position,
            vec![Region::Ball(
                Matrix3::identity(),
                a.vec3("center").ok()?,
                a.number("radius").ok()?,
            )],
        ),
        "cylinder" if word("side") == Some("inside") => {
            let axis = a.direction("axis").ok()?;
            let p = Matrix3::identity() - axis.into_inner() * axis.transpose();
            (
                Space::Position,
                vec![Region::Ball(
                    p,
                    a.vec3("through").ok()?,
                    a.number("radius").ok()?,
                )],
            )
        }
        "box" => {
            let p = placed("in")?;
            let h = a.vec3("half_extents").ok()?;
            let t = p.translation.vector;
            let mut faces = Vec::new();
            for k in 0..3 {
                let e = p.rotation * Vector3::ith(k, 1.0);
                faces.push(Region::Half(e, e.dot(&t) + h[k]));
                faces.push(Region::Half(-e, -e.dot(&t) + h[k]));
            }
            (Space::Position, faces)
        }
        "cone" => {
            let angle = a.number("angle").ok()?;
            if angle >= std::f64::consts::FRAC_PI_2 {
                return None;
            }
            let tool = a.direction("tool_axis").ok()?;
            let d = a.direction("axis").ok()?;
            (
                Space::Axis([tool.x, tool.y, tool.z]),
                vec![Region::Half(-d.into_inner(), -angle.cos())],
            )
        }
        _ => return None,
    };
    Some((frame, space, regions))
}

/// The indices of the regions that cannot hold together, or `None` when they
/// can (or the question stays undecided).
fn conflict(regions: &[(Option<usize>, Region)]) -> Option<Vec<usize>> {
    let balls: Vec<(usize, &Matrix3<f64>, &Vector3<f64>, f64)> = regions
        .iter()
        .enumerate()
        .filter_map(|(i, (_, r))| match r {
            Region::Ball(p, c, r) => Some((i, p, c, *r)),
            Region::Half(..) => None,
        })
        .collect();
    let centre = balls.iter().map(|b| *b.2).sum::<Vector3<f64>>() / balls.len().max(1) as f64;
    // Each cut: its region, `g`, `h`.
    let mut cuts: Vec<(usize, Vector3<f64>, f64)> = regions
        .iter()
        .enumerate()
        .filter_map(|(i, (_, r))| match r {
            Region::Half(g, h) => Some((i, *g, *h)),
            Region::Ball(..) => None,
        })
        .collect();
    let mut x = centre;
    for _ in 0..ROUNDS {
        let mut opt = ControlOptimizer::new(3, BackendKind::Dense);
        let size = Reservation::new(3, cuts.len(), 0, 0);
        opt.reserve(size);
        opt.allocate();
        opt.reset_indices();
        let mut piece = opt.piece(size).ok()?;
        for k in 0..3 {
            piece.cx()[(k, k)] = 1.0;
            piece.d()[k] = centre[k];
        }
        for (row, (_, g, h)) in cuts.iter().enumerate() {
            for k in 0..3 {
                piece.ax()[(row, k)] = g[k];
            }
            piece.b()[row] = *h;
        }
        let sol = opt.solve();
        match sol.status {
            Status::Optimal => x.copy_from_slice(&sol.x.as_slice()[..3]),
            Status::Infeasible(_) => {
                let mut rows: Vec<usize> = sol
                    .conflict
                    .iter()
                    .filter_map(|r| match r {
                        Row::Inequality(i) => cuts.get(*i).map(|c| c.0),
                        _ => None,
                    })
                    .collect();
                rows.sort_unstable();
                rows.dedup();
                return Some(rows);
            }
            _ => return None,
        }
        let mut inside = true;
        for &(i, p, c, r) in &balls {
            let v = p * (x - c);
            let d = v.norm();
            if d > r + INSIDE * (1.0 + r) {
                inside = false;
                let n = v / d;
                // `n` is in the plane `P` projects to, so `n.P(x - c) = n.(x - c)`.
                cuts.push((i, n, n.dot(c) + r));
            }
        }
        if inside {
            return None;
        }
    }
    None
}

fn report(program: &Program, g: &Group<'_>, conflict: &[usize]) -> Diagnostic {
    let mut owners: Vec<usize> = conflict.iter().filter_map(|&i| g.regions[i].0).collect();
    owners.sort_unstable();
    owners.dedup();
    if owners.len() < 2 {
        // The solver's conflict rows named one fixture (against the unit ball
        // of a cone): name every fixture of the group.
        owners = g.regions.iter().filter_map(|r| r.0).collect();
        owners.dedup();
    }
    let f = |i: usize| &program.fixtures[i];
    let names: Vec<String> = owners.iter().map(|&i| format!("`{}`", f(i).name)).collect();
    let list = match names.as_slice() {
        [init @ .., last] if !init.is_empty() => format!("{} and {last}", init.join(", ")),
        _ => names.join(""),
    };
    let what = match g.space {
        Space::Position => format!("no position of frame `{}`", g.frame),
        Space::Axis(_) => format!("no direction of the tool axis of frame `{}`", g.frame),
    };
    let first = f(owners[0]);
    let mut d = Diagnostic::new(
        Code::EmptyRegion,
        first.file,
        first.span,
        format!("{what} satisfies the hard constraints {list} together"),
    )
    .label(format!("this {} ...", first.kind.name));
    for &i in &owners[1..] {
        d = d.also(
            f(i).file,
            f(i).span,
            format!("... and this {}", f(i).kind.name),
        );
    }
    d.help(format!(
        "every cycle would be infeasible: move one of them, make one soft (`soft cost 100 limit 1 cm;`), or put one at a lower priority (`priority {};`)",
        g.level + 1
    ))
}
