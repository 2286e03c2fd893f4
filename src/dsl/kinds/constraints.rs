//! Constraint kinds.

use super::{
    ANGLE, APPROACH, Args, Check, Choice, Default, FRAME, JOINT, JOINTS, Kind, LENGTH, PLAIN,
    Param, Problem, SOFT, TIME, Unbound, no_problems, one_row, shape,
};
use crate::dsl::ast::Role;
use crate::dsl::codes::Code;
use crate::dsl::value::Ty;
use crate::fixture::{
    BoxRegion, CartesianLimits, Cone, Cylinder, FixOrientation, Fixture, FramePlane, JointLimits,
    LimitMode, Mesh, Plane, Rcm, Side, Sphere, StayOnAxis,
};
use nalgebra::{UnitQuaternion, Vector3};

const CONSTRAINT: &[Role] = &[Role::Constraint];

const fn required(name: &'static str, ty: Ty, check: Check, doc: &'static str) -> Param {
    Param {
        name,
        ty,
        default: Default::Required,
        check,
        doc,
    }
}

const SIDE: Choice<Side> = Choice::new(&["inside", "outside"], &[Side::Inside, Side::Outside]);

/// `joint_limits`' `mode` (the velocity and step limits take more parameters).
#[derive(Debug, Clone, Copy, PartialEq)]
enum LimitWord {
    Absolute,
    Velocity,
    Step,
}

const LIMIT_MODE: Choice<LimitWord> = Choice::new(
    &["absolute", "velocity", "step"],
    &[LimitWord::Absolute, LimitWord::Velocity, LimitWord::Step],
);

const fn side(default: &'static str) -> Param {
    Param {
        name: "side",
        ty: Ty::Word(SIDE.words),
        default: Default::Word(default),
        check: Check::Any,
        doc: "the allowed side: inside or outside",
    }
}

const THROUGH: Param = required(
    "through",
    Ty::Vec3(LENGTH),
    Check::Any,
    "a point, in base coordinates",
);
const RADIUS: Param = required(
    "radius",
    Ty::Scalar(LENGTH),
    Check::Positive,
    "the radius (> 0)",
);
const AXIS: Param = required(
    "axis",
    Ty::Vec3(PLAIN),
    Check::NonZero,
    "a direction, in base coordinates",
);

/// The constraint kinds.
pub(super) const KINDS: &[Kind] = &[
    Kind {
        name: "joint_limits",
        roles: CONSTRAINT,
        summary: "keep joints within limits: `joint_limits all absolute margin 5 deg;`",
        positional: &["joints"],
        params: &[
            JOINTS,
            Param {
                name: "mode",
                ty: Ty::Word(LIMIT_MODE.words),
                default: Default::Word("absolute"),
                check: Check::Any,
                doc: "the robot's position limits, its velocity limits over `dt`, or `lower .. upper` per step",
            },
            Param {
                name: "dt",
                ty: Ty::Scalar(TIME),
                default: Default::Optional,
                check: Check::Positive,
                doc: "cycle time, for velocity limits",
            },
            Param {
                name: "margin",
                ty: Ty::Scalar(JOINT),
                default: Default::Optional,
                check: Check::NonNegative,
                doc: "distance kept inside each position limit, for absolute limits (none: 0)",
            },
            Param {
                name: "scale",
                ty: Ty::Scalar(PLAIN),
                default: Default::Optional,
                check: Check::Fraction,
                doc: "fraction of the rated speed allowed, for velocity limits, in (0, 1] (none: 1)",
            },
            Param {
                name: "lower",
                ty: Ty::Scalar(JOINT),
                default: Default::Optional,
                check: Check::Any,
                doc: "smallest increment per step",
            },
            Param {
                name: "upper",
                ty: Ty::Scalar(JOINT),
                default: Default::Optional,
                check: Check::Any,
                doc: "largest increment per step",
            },
            SOFT,
            APPROACH,
        ],
        row_unit: JOINT,
        rows: |a| a.joints("joints").ok().map(|(_, j)| 2 * j.len()),
        validate: joint_limit_problems,
        build: joint_limits,
        shape: shape::none,
    },
    Kind {
        name: "plane",
        roles: CONSTRAINT,
        summary: "stay on the side a plane's normal points to: `plane tip normal (0, 0, 1) through (0, 0, 2 cm);`",
        positional: &["frame"],
        params: &[
            FRAME,
            required(
                "normal",
                Ty::Vec3(PLAIN),
                Check::NonZero,
                "the normal, pointing to the allowed side",
            ),
            THROUGH,
            SOFT,
            APPROACH,
        ],
        row_unit: LENGTH,
        rows: one_row,
        validate: no_problems,
        build: plane,
        shape: shape::plane,
    },
    Kind {
        name: "surface",
        roles: CONSTRAINT,
        summary: "stay above a plane carried by a frame (its xy plane, normal +z): `surface tip on table;`",
        positional: &["frame"],
        params: &[
            FRAME,
            required("on", Ty::Frame, Check::Any, "the frame carrying the plane"),
            SOFT,
            APPROACH,
        ],
        row_unit: LENGTH,
        rows: one_row,
        validate: no_problems,
        build: surface,
        shape: shape::surface,
    },
    Kind {
        name: "sphere",
        roles: CONSTRAINT,
        summary: "stay inside or outside a ball: `sphere tip center (0.4, 0, 0.3) m radius 10 cm inside;`",
        positional: &["frame"],
        params: &[
            FRAME,
            required(
                "center",
                Ty::Vec3(LENGTH),
                Check::Any,
                "the centre, in base coordinates",
            ),
            RADIUS,
            side("inside"),
            SOFT,
            APPROACH,
        ],
        row_unit: LENGTH,
        rows: one_row,
        validate: no_problems,
        build: sphere,
        shape: shape::sphere,
    },
    Kind {
        name: "cylinder",
        roles: CONSTRAINT,
        summary: "stay outside or inside an infinite cylinder: `cylinder tip through (0.5, 0, 0) m axis (0, 0, 1) radius 5 cm outside;`",
        positional: &["frame"],
        params: &[
            FRAME,
            THROUGH,
            AXIS,
            RADIUS,
            side("outside"),
            SOFT,
            APPROACH,
        ],
        row_unit: LENGTH,
        rows: one_row,
        validate: no_problems,
        build: cylinder,
        shape: shape::cylinder,
    },
    Kind {
        name: "cone",
        roles: CONSTRAINT,
        summary: "keep a tool axis within an angle of a direction (the room, a violation and a `soft` limit are angles, rad): `cone tip axis (0, 0, -1) angle 30 deg;`",
        positional: &["frame"],
        params: &[
            FRAME,
            AXIS,
            required(
                "angle",
                Ty::Scalar(ANGLE),
                Check::HalfTurn,
                "the half-angle, in (0, 180 deg)",
            ),
            Param {
                name: "tool_axis",
                ty: Ty::Vec3(PLAIN),
                default: Default::Vec3([0.0, 0.0, 1.0]),
                check: Check::NonZero,
                doc: "the tool axis in the frame's own axes",
            },
            SOFT,
            APPROACH,
        ],
        row_unit: ANGLE,
        rows: one_row,
        validate: no_problems,
        build: cone,
        shape: shape::none,
    },
    Kind {
        name: "box",
        roles: CONSTRAINT,
        summary: "stay inside a box centred on a frame: `box tip in workspace half_extents (20, 20, 10) cm;`",
        positional: &["frame"],
        params: &[
            FRAME,
            required(
                "in",
                Ty::Frame,
                Check::Any,
                "the box's frame: its origin is the centre",
            ),
            required(
                "half_extents",
                Ty::Vec3(LENGTH),
                Check::Positive,
                "half the box's size along the frame's axes",
            ),
            SOFT,
            APPROACH,
        ],
        row_unit: LENGTH,
        rows: |_| Some(6),
        validate: no_problems,
        build: box_region,
        shape: shape::cuboid,
    },
    Kind {
        name: "rcm",
        roles: CONSTRAINT,
        summary: "keep a tool's z axis through a port: `rcm tool through (0.5, 0, 0.1) m tolerance 1 mm;`",
        positional: &["frame"],
        params: &[
            FRAME,
            THROUGH,
            required(
                "tolerance",
                Ty::Scalar(LENGTH),
                Check::Positive,
                "largest distance of the port from the shaft",
            ),
            Param {
                name: "sides",
                ty: Ty::Count,
                default: Default::Number(8.0),
                check: Check::AtLeast(3),
                doc: "sides of the polygon approximating the tolerance circle (>= 3)",
            },
            SOFT,
            APPROACH,
        ],
        row_unit: LENGTH,
        rows: |a| a.number("sides").ok().map(|s| s as usize),
        validate: no_problems,
        build: rcm,
        shape: shape::port,
    },
    Kind {
        name: "cartesian_limits",
        roles: CONSTRAINT,
        summary: "cap a frame's motion per cycle: `cartesian_limits tip linear 1 mm angular 1 deg;`",
        positional: &["frame"],
        params: &[
            FRAME,
            Param {
                name: "linear",
                ty: Ty::Scalar(LENGTH),
                default: Default::Optional,
                check: Check::Positive,
                doc: "largest motion of the origin per cycle along each base axis",
            },
            Param {
                name: "angular",
                ty: Ty::Scalar(ANGLE),
                default: Default::Optional,
                check: Check::Positive,
                doc: "largest rotation per cycle about each base axis",
            },
            SOFT,
            APPROACH,
        ],
        row_unit: &[
            crate::dsl::units::Dimension::LENGTH,
            crate::dsl::units::Dimension::ANGLE,
        ],
        rows: |a| Some(6 * (usize::from(a.has("linear")) + usize::from(a.has("angular")))),
        validate: cartesian_problems,
        build: cartesian_limits,
        shape: shape::none,
    },
    Kind {
        name: "on_axis",
        roles: CONSTRAINT,
        summary: "keep a frame's origin on a line (equalities): `on_axis tip through (0.4, 0, 0) m axis (0, 0, 1);`",
        positional: &["frame"],
        params: &[FRAME, THROUGH, AXIS],
        row_unit: LENGTH,
        rows: |_| Some(2),
        validate: no_problems,
        build: on_axis,
        shape: shape::none,
    },
    Kind {
        name: "fix_orientation",
        roles: CONSTRAINT,
        summary: "hold a frame's orientation (equalities): `fix_orientation tip rpy (180, 0, 0) deg;`",
        positional: &["frame"],
        params: &[
            FRAME,
            required(
                "rpy",
                Ty::Vec3(ANGLE),
                Check::Any,
                "roll, pitch, yaw about the base axes: R = Rz(yaw) Ry(pitch) Rx(roll)",
            ),
            Param {
                name: "gain",
                ty: Ty::Scalar(PLAIN),
                default: Default::Number(1.0),
                check: Check::Fraction,
                doc: "fraction of the orientation error removed per cycle, in (0, 1]",
            },
        ],
        row_unit: ANGLE,
        rows: |_| Some(3),
        validate: no_problems,
        build: fix_orientation,
        shape: shape::none,
    },
    Kind {
        name: "mesh",
        roles: CONSTRAINT,
        summary: "keep clear of a triangle mesh: `mesh tip vertices ((1, -1, 0), (1, 1, 0), (1, 0, 1)) m faces ((0, 1, 2)) influence 5 cm;`",
        positional: &["frame"],
        params: &[
            FRAME,
            required(
                "vertices",
                Ty::Points(LENGTH),
                Check::Any,
                "vertices, in base coordinates",
            ),
            required(
                "faces",
                Ty::Triangles,
                Check::Any,
                "faces as vertex index triples, counter-clockwise seen from outside",
            ),
            required(
                "influence",
                Ty::Scalar(LENGTH),
                Check::Positive,
                "faces farther than this give no row",
            ),
            Param {
                name: "clearance",
                ty: Ty::Scalar(LENGTH),
                default: Default::Number(0.0),
                check: Check::NonNegative,
                doc: "distance to keep from every face",
            },
            SOFT,
            APPROACH,
        ],
        row_unit: LENGTH,
        rows: |_| None,
        validate: mesh_problems,
        build: mesh,
        shape: shape::mesh,
    },
];

fn problem(code: Code, at: &'static str, message: String, help: &str) -> Problem {
    Problem {
        code,
        at: Some(at),
        message,
        help: help.into(),
    }
}

fn joint_limit_problems(a: &Args) -> Vec<Problem> {
    let mut out = Vec::new();
    match a.choice("mode", &LIMIT_MODE) {
        Ok(LimitWord::Velocity) if !a.has("dt") => out.push(problem(
            Code::Missing,
            "mode",
            "velocity limits need the cycle time `dt`".into(),
            "add `dt 1 ms;` (your controller's period)",
        )),
        Ok(LimitWord::Step) if !a.has("lower") && !a.has("upper") => out.push(problem(
            Code::Missing,
            "mode",
            "step limits need `lower` or `upper` (or both)".into(),
            "add `lower -1 deg; upper 1 deg;`",
        )),
        _ => {}
    }
    // A margin or a scale where its mode does not read it is a mistake.
    let mode = a.choice("mode", &LIMIT_MODE).ok();
    for (param, used, fix) in [
        (
            "margin",
            LimitWord::Absolute,
            "write `joint_limits all absolute margin 5 deg;`",
        ),
        (
            "scale",
            LimitWord::Velocity,
            "write `joint_limits all velocity dt 1 ms scale 0.5;`",
        ),
    ] {
        if a.has(param) && mode.is_some_and(|m| m != used) {
            out.push(problem(
                Code::Range,
                param,
                format!(
                    "`{param}` applies to {} limits only",
                    if param == "margin" {
                        "absolute"
                    } else {
                        "velocity"
                    }
                ),
                fix,
            ));
        }
    }
    if let (Ok(l), Ok(u)) = (a.number("lower"), a.number("upper"))
        && l > u
    {
        out.push(problem(
            Code::Bounds,
            "lower",
            format!("`lower` {l} is above `upper` {u}"),
            "swap the limits, or check their signs",
        ));
    }
    out
}

fn joint_limits(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    let mode = match a.choice("mode", &LIMIT_MODE)? {
        LimitWord::Velocity => LimitMode::Velocity {
            dt: a.number("dt")?,
            scale: a.number_or("scale", 1.0)?,
        },
        LimitWord::Step => LimitMode::Step {
            lower: a.number_or("lower", f64::NEG_INFINITY)?,
            upper: a.number_or("upper", f64::INFINITY)?,
        },
        LimitWord::Absolute => LimitMode::Absolute {
            margin: a.number_or("margin", 0.0)?,
        },
    };
    Ok(Box::new(JointLimits {
        joints: a.joints("joints")?.0,
        only: a.joint_subset("joints")?,
        mode,
        softness: a.softness()?,
    }))
}

fn plane(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    Ok(Box::new(Plane {
        frame: a.frame("frame")?,
        normal: a.direction("normal")?,
        point: a.vec3("through")?,
        softness: a.softness()?,
    }))
}

fn surface(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    Ok(Box::new(FramePlane {
        frame: a.frame("frame")?,
        surface: a.frame("on")?,
        softness: a.softness()?,
    }))
}

fn sphere(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    Ok(Box::new(Sphere {
        frame: a.frame("frame")?,
        center: a.vec3("center")?,
        radius: a.number("radius")?,
        side: a.choice("side", &SIDE)?,
        softness: a.softness()?,
    }))
}

fn cylinder(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    Ok(Box::new(Cylinder {
        frame: a.frame("frame")?,
        point: a.vec3("through")?,
        axis: a.direction("axis")?,
        radius: a.number("radius")?,
        side: a.choice("side", &SIDE)?,
        softness: a.softness()?,
    }))
}

fn cone(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    Ok(Box::new(Cone {
        frame: a.frame("frame")?,
        tool_axis: a.direction("tool_axis")?,
        direction: a.direction("axis")?,
        angle: a.number("angle")?,
        softness: a.softness()?,
    }))
}

fn box_region(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    Ok(Box::new(BoxRegion {
        frame: a.frame("frame")?,
        box_frame: a.frame("in")?,
        half_extents: a.vec3("half_extents")?,
        softness: a.softness()?,
    }))
}

fn rcm(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    Ok(Box::new(Rcm {
        frame: a.frame("frame")?,
        point: a.vec3("through")?,
        tolerance: a.number("tolerance")?,
        sides: a.number("sides")? as usize,
        softness: a.softness()?,
    }))
}

fn cartesian_problems(a: &Args) -> Vec<Problem> {
    if a.has("linear") || a.has("angular") {
        return Vec::new();
    }
    vec![Problem {
        code: Code::Missing,
        at: None,
        message: "cartesian limits need `linear` or `angular` (or both)".into(),
        help: "add `linear 1 mm;` or `angular 1 deg;` (motion per cycle)".into(),
    }]
}

fn cartesian_limits(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    let mut limits = CartesianLimits::cap(
        a.frame("frame")?,
        a.number_or("linear", f64::INFINITY)?,
        a.number_or("angular", f64::INFINITY)?,
    );
    limits.softness = a.softness()?;
    Ok(Box::new(limits))
}

fn on_axis(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    Ok(Box::new(StayOnAxis {
        frame: a.frame("frame")?,
        point: a.vec3("through")?,
        axis: a.direction("axis")?,
    }))
}

fn fix_orientation(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    let rpy = a.vec3("rpy")?;
    Ok(Box::new(FixOrientation {
        frame: a.frame("frame")?,
        orientation: UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z),
        gain: a.number("gain")?,
    }))
}

fn mesh_problems(a: &Args) -> Vec<Problem> {
    let (Ok(vertices), Ok(faces)) = (a.rows("vertices"), a.rows("faces")) else {
        return Vec::new();
    };
    match faces
        .iter()
        .flatten()
        .find(|&&i| i as usize >= vertices.len())
    {
        Some(&i) => vec![problem(
            Code::Range,
            "faces",
            format!("face index {i} is beyond the {} vertices", vertices.len()),
            "indices count vertices from 0",
        )],
        None => Vec::new(),
    }
}

fn mesh(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    let vertices = a
        .rows("vertices")?
        .iter()
        .map(|v| Vector3::new(v[0], v[1], v[2]))
        .collect();
    let faces = a
        .rows("faces")?
        .iter()
        .map(|f| [f[0] as usize, f[1] as usize, f[2] as usize])
        .collect();
    Ok(Box::new(Mesh {
        frame: a.frame("frame")?,
        vertices,
        faces,
        influence: a.number("influence")?,
        clearance: a.number("clearance")?,
        softness: a.softness()?,
    }))
}
