//! Collision avoidance kinds: `avoid`, a body on a frame kept away from an
//! obstacle by the velocity damper ([`Avoid`]).

use super::{
    Args, Check, Choice, Default, FRAME, Kind, LENGTH, PLAIN, Param, Problem, SOFT, Unbound, shape,
};
use crate::dsl::ast::Role;
use crate::dsl::codes::Code;
use crate::dsl::value::Ty;
use crate::fixture::{Avoid, Fixture, Obstacle, Pair};
use crate::geometry::{Body, Shape};
use nalgebra::{Isometry3, Translation3, Vector3};

#[derive(Debug, Clone, Copy, PartialEq)]
enum From {
    Plane,
    Sphere,
    Capsule,
    Box,
    Body,
}

const FROM: Choice<From> = Choice::new(
    &["plane", "sphere", "capsule", "box", "body"],
    &[
        From::Plane,
        From::Sphere,
        From::Capsule,
        From::Box,
        From::Body,
    ],
);

/// The parameters each obstacle needs.
const NEEDS: [(From, &[&str]); 5] = [
    (From::Plane, &["normal", "through"]),
    (From::Sphere, &["center", "size"]),
    (From::Capsule, &["ends", "size"]),
    (From::Box, &["center", "half_extents"]),
    (From::Body, &["other"]),
];

const fn optional(name: &'static str, ty: Ty, check: Check, doc: &'static str) -> Param {
    Param {
        name,
        ty,
        default: Default::Optional,
        check,
        doc,
    }
}

const SAFETY: Param = Param {
    name: "safety",
    ty: Ty::Scalar(LENGTH),
    default: Default::Number(0.0),
    check: Check::NonNegative,
    doc: "d_s: the distance never to come closer than",
};

const INFLUENCE: Param = Param {
    name: "influence",
    ty: Ty::Scalar(LENGTH),
    default: Default::Required,
    check: Check::Positive,
    doc: "d_i: from this distance on the approach is slowed; farther, no row",
};

const GAIN: Param = Param {
    name: "gain",
    ty: Ty::Scalar(LENGTH),
    default: Default::Number(0.001),
    check: Check::Positive,
    doc: "ξ: the approach allowed per cycle at the influence distance",
};

pub(super) const KINDS: &[Kind] = &[AVOID, SELF_COLLISION];

const SELF_COLLISION: Kind = Kind {
    name: "self_collision",
    roles: &[Role::Constraint],
    summary: "keep the robot's links apart: each pair of URDF collision bodies on links that are not adjacent in its tree: `self_collision urdf safety 1 cm influence 5 cm;`",
    positional: &["bodies"],
    params: &[
        Param {
            name: "bodies",
            ty: Ty::Word(&["urdf"]),
            default: Default::Required,
            check: Check::Any,
            doc: "`urdf`: the collision bodies of the robot model's links, every pair of links not adjacent (neither joined by a fixed joint nor either side of one joint)",
        },
        SAFETY,
        INFLUENCE,
        GAIN,
        SOFT,
    ],
    row_unit: LENGTH,
    rows: |_| None,
    validate: damper_problems,
    build: self_collision,
    shape: shape::none,
};

const AVOID: Kind = Kind {
    name: "avoid",
    roles: &[Role::Constraint],
    summary: "keep a body on a frame away from an obstacle: `avoid link4 capsule ((0, 0, 0), (0, 0, 30)) cm radius 6 cm from plane normal (0, 0, 1) through (0, 0, 72 cm) influence 10 cm;`",
    positional: &["frame"],
    params: &[
        FRAME,
        optional(
            "body",
            Ty::Word(&["urdf"]),
            Check::Any,
            "`urdf`: the link's collision bodies from the URDF, one pair each (instead of `capsule` and `radius`)",
        ),
        optional(
            "capsule",
            Ty::Points(LENGTH),
            Check::Any,
            "the body's segment, two points in the frame's coordinates (none: the frame's origin)",
        ),
        Param {
            name: "radius",
            ty: Ty::Scalar(LENGTH),
            default: Default::Number(0.0),
            check: Check::NonNegative,
            doc: "the body's radius around its segment",
        },
        Param {
            name: "from",
            ty: Ty::Word(FROM.words),
            default: Default::Required,
            check: Check::Any,
            doc: "the obstacle: plane (the side against its normal), sphere, capsule, box, or body (another frame's, which moves too)",
        },
        optional(
            "normal",
            Ty::Vec3(PLAIN),
            Check::NonZero,
            "plane: its normal, pointing out of the obstacle",
        ),
        optional(
            "through",
            Ty::Vec3(LENGTH),
            Check::Any,
            "plane: a point of its surface",
        ),
        optional(
            "center",
            Ty::Vec3(LENGTH),
            Check::Any,
            "sphere, box: the centre",
        ),
        optional(
            "ends",
            Ty::Points(LENGTH),
            Check::Any,
            "capsule: the two ends of its segment",
        ),
        optional(
            "size",
            Ty::Scalar(LENGTH),
            Check::Positive,
            "sphere, capsule, body: the obstacle's radius",
        ),
        optional(
            "other",
            Ty::Frame,
            Check::Any,
            "body: the frame carrying the other body (a link of the same or another arm)",
        ),
        optional(
            "other_capsule",
            Ty::Points(LENGTH),
            Check::Any,
            "body: the other body's segment, two points in its frame's coordinates (none: its origin)",
        ),
        optional(
            "half_extents",
            Ty::Vec3(LENGTH),
            Check::Positive,
            "box: half its size along the base axes",
        ),
        SAFETY,
        INFLUENCE,
        GAIN,
        SOFT,
    ],
    row_unit: LENGTH,
    rows: |_| None,
    validate: avoid_problems,
    build: avoid,
    shape: shape::obstacle,
};

fn avoid_problems(a: &Args) -> Vec<Problem> {
    let mut out = Vec::new();
    let problem = |code, at, message: String, help: &str| Problem {
        code,
        at: Some(at),
        message,
        help: help.into(),
    };
    for (name, what) in [
        ("capsule", "the body's"),
        ("ends", "the obstacle's"),
        ("other_capsule", "the other body's"),
    ] {
        if let Ok(points) = a.rows(name)
            && points.len() != 2
        {
            out.push(problem(
                Code::Length,
                name,
                format!(
                    "`{name}` is {what} segment: two points, and {} are given",
                    points.len()
                ),
                "write both ends: `((0, 0, 0), (0, 0, 30)) cm`",
            ));
        }
    }
    if a.has("body") && (a.has("capsule") || a.number("radius").is_ok_and(|r| r > 0.0)) {
        out.push(problem(
            Code::Repeated,
            "body",
            "the body is given twice: `body urdf` takes the link's URDF bodies, `capsule` and `radius` describe one of your own".into(),
            "keep one of them",
        ));
    }
    if let Ok(from) = a.word("from") {
        let needs = NEEDS.iter().find(|(f, _)| FROM.of(from) == Some(*f));
        for need in needs.map_or(&[][..], |n| n.1) {
            if !a.has(need) {
                out.push(Problem {
                    code: Code::Missing,
                    at: Some("from"),
                    message: format!("`from {from}` needs `{need}`"),
                    help: format!(
                        "a {from} obstacle is given by {}",
                        needs.map_or(String::new(), |n| n
                            .1
                            .iter()
                            .map(|p| format!("`{p}`"))
                            .collect::<Vec<_>>()
                            .join(" and "))
                    ),
                });
            }
        }
    }
    out.extend(damper_problems(a));
    out
}

/// The damper needs `d_s < d_i`.
fn damper_problems(a: &Args) -> Vec<Problem> {
    match (a.number("safety"), a.number("influence")) {
        (Ok(s), Ok(i)) if s >= i => vec![Problem {
            code: Code::Bounds,
            at: Some("safety"),
            message: format!("`safety` {s} m is not below `influence` {i} m"),
            help: "the influence distance is where slowing down starts; make it larger than the safety distance".into(),
        }],
        _ => Vec::new(),
    }
}

fn point(v: &[f64]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

/// Where the binder puts the URDF bodies of `body urdf`'s frame: one row
/// `(ax, ay, az, bx, by, bz, radius)` per body.
pub(crate) const URDF_BODIES: &str = "urdf_bodies";

fn avoid(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    let radius = a.number("radius")?;
    let bodies: Vec<Body> = if a.has("body") {
        a.rows(URDF_BODIES)?
            .iter()
            .map(|r| Body::capsule(point(&r[..3]), point(&r[3..6]), r[6]))
            .collect()
    } else {
        vec![match a.rows("capsule") {
            Ok([p, q]) => Body::capsule(point(p), point(q), radius),
            Ok(_) => return Err(Unbound("capsule")),
            Err(_) => Body::sphere(Vector3::zeros(), radius),
        }]
    };
    let obstacle = match a.choice("from", &FROM)? {
        From::Body => {
            let size = a.number_or("size", 0.0)?;
            let other = match a.rows("other_capsule") {
                Ok([p, q]) => Body::capsule(point(p), point(q), size),
                Ok(_) => return Err(Unbound("other_capsule")),
                Err(_) => Body::sphere(Vector3::zeros(), size),
            };
            Obstacle::Body(a.frame("other")?, other)
        }
        from => Obstacle::Shape(shape(a, from)?),
    };
    let frame = a.frame("frame")?;
    Ok(Box::new(Avoid::new(
        bodies
            .into_iter()
            .map(|body| Pair {
                frame,
                body,
                obstacle: obstacle.clone(),
            })
            .collect(),
        a.number("safety")?,
        a.number("influence")?,
        a.number("gain")?,
        a.softness()?,
    )))
}

/// Where the binder puts the body pairs of `self_collision urdf`
/// ([`self_pairs`](crate::fixture::self_pairs) of the registry).
pub(crate) const SELF_PAIRS: &str = "self_pairs";

fn self_collision(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    Ok(Box::new(Avoid::new(
        a.pairs(SELF_PAIRS)?.to_vec(),
        a.number("safety")?,
        a.number("influence")?,
        a.number("gain")?,
        a.softness()?,
    )))
}

/// A fixed obstacle's shape.
fn shape(a: &Args, from: From) -> Result<Shape, Unbound> {
    Ok(match from {
        From::Plane => Shape::HalfSpace {
            normal: a.direction("normal")?,
            point: a.vec3("through")?,
        },
        From::Sphere => Shape::Sphere {
            center: a.vec3("center")?,
            radius: a.number("size")?,
        },
        From::Capsule => match a.rows("ends")? {
            [p, q] => Shape::Capsule {
                a: point(p),
                b: point(q),
                radius: a.number("size")?,
            },
            _ => return Err(Unbound("ends")),
        },
        From::Box => Shape::Cuboid {
            pose: Isometry3::from(Translation3::from(a.vec3("center")?)),
            half: a.vec3("half_extents")?,
        },
        From::Body => return Err(Unbound("from")),
    })
}
