//! Objective kinds (and `joint_rows`, which may be either).

use super::{
    Args, Check, Choice, Default, FRAME, JOINT, JOINTS, Kind, LENGTH, PLAIN, Param, Problem, TIME,
    Unbound, WEIGHT, no_problems, shape,
};
use crate::dsl::ast::Role;
use crate::dsl::codes::Code;
use crate::dsl::units::Dimension;
use crate::dsl::value::{Ty, Val};
use crate::fixture::{Compliance, Fixture, Follow, FollowRows, JointSpace, JointSpaceOf, Posture};
use crate::state::SensorKind;
use nalgebra::{DMatrix, DVector};

const OBJECTIVE: &[Role] = &[Role::Objective];

/// `follow`'s `rows`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Part {
    Translation,
    Rotation,
}

const ROWS: Choice<Part> = Choice::new(
    &["translation", "rotation"],
    &[Part::Translation, Part::Rotation],
);

/// `joint_rows`' `on`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum On {
    Position,
    Velocity,
}

const ON: Choice<On> = Choice::new(&["position", "velocity"], &[On::Position, On::Velocity]);

/// `joint_rows`' `relation` in a constraint.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Relation {
    Inequality,
    Equality,
}

const RELATION: Choice<Relation> = Choice::new(
    &["inequality", "equality"],
    &[Relation::Inequality, Relation::Equality],
);
const GAIN: Param = Param {
    name: "gain",
    ty: Ty::Scalar(PLAIN),
    default: Default::Number(1.0),
    check: Check::Fraction,
    doc: "fraction of the error removed per cycle, in (0, 1]",
};

/// The objective kinds.
pub(super) const KINDS: &[Kind] = &[
    Kind {
        name: "follow",
        roles: OBJECTIVE,
        summary: "drive a frame onto a goal frame: `follow tip -> goal;`",
        positional: &["frame", "->", "goal"],
        params: &[
            FRAME,
            Param {
                name: "goal",
                ty: Ty::Frame,
                default: Default::Required,
                check: Check::Any,
                doc: "the goal frame",
            },
            Param {
                name: "rows",
                ty: Ty::Words(ROWS.words),
                default: Default::Words(ROWS.words),
                check: Check::Any,
                doc: "which rows: translation, rotation or both",
            },
            GAIN,
            WEIGHT,
        ],
        row_unit: &[Dimension::LENGTH, Dimension::ANGLE],
        rows: |a| Some(3 * a.words("rows").map_or(2, <[_]>::len)),
        validate: no_problems,
        build: follow,
        shape: shape::none,
    },
    Kind {
        name: "admittance",
        roles: OBJECTIVE,
        summary: "move a frame along the force a sensor measures: `admittance tip wrench gain 1 mm/N;`",
        positional: &["frame", "sensor"],
        params: &[
            FRAME,
            Param {
                name: "sensor",
                ty: Ty::Sensor,
                default: Default::Required,
                check: Check::Any,
                doc: "a force or wrench sensor",
            },
            Param {
                name: "gain",
                ty: Ty::Scalar(&[Dimension {
                    length: 1,
                    force: -1,
                    ..Dimension::NONE
                }]),
                default: Default::Required,
                check: Check::NonNegative,
                doc: "translational admittance per cycle, such as 1 mm/N",
            },
            Param {
                name: "torque_gain",
                ty: Ty::Scalar(&[Dimension {
                    angle: 1,
                    length: -1,
                    force: -1,
                    ..Dimension::NONE
                }]),
                default: Default::Optional,
                check: Check::NonNegative,
                doc: "rotational admittance per cycle, such as 0.01 rad/(N m); needs a wrench sensor",
            },
            Param {
                name: "axes",
                ty: Ty::Frame,
                default: Default::Optional,
                check: Check::Any,
                doc: "the frame whose axes the sensor values are in (default: the base)",
            },
            WEIGHT,
        ],
        row_unit: LENGTH,
        rows: |a| Some(if admittance_wrench(a) { 6 } else { 3 }),
        validate: admittance_problems,
        build: admittance,
        shape: shape::none,
    },
    Kind {
        name: "posture",
        roles: OBJECTIVE,
        summary: "pull joints towards a reference: `posture all reference (0, 0, 0) deg;`",
        positional: &["joints"],
        params: &[
            JOINTS,
            Param {
                name: "reference",
                ty: Ty::Vector(JOINT),
                default: Default::Required,
                check: Check::Any,
                doc: "one reference position per selected joint",
            },
            GAIN,
            WEIGHT,
        ],
        row_unit: JOINT,
        rows: |a| a.joints("joints").ok().map(|(_, j)| j.len()),
        validate: posture_problems,
        build: posture,
        shape: shape::none,
    },
    Kind {
        name: "damping",
        roles: OBJECTIVE,
        summary: "penalise joint motion: `damping all weight 0.01;`",
        positional: &["joints"],
        params: &[JOINTS, WEIGHT],
        row_unit: JOINT,
        rows: |a| a.joints("joints").ok().map(|(_, j)| j.len()),
        validate: no_problems,
        build: damping,
        shape: shape::none,
    },
    Kind {
        name: "joint_rows",
        roles: &[Role::Objective, Role::Constraint],
        summary: "rows on the joints given directly: `joint_rows all matrix ((1, -1)) rhs (0);`",
        positional: &["joints"],
        params: &[
            JOINTS,
            Param {
                name: "matrix",
                ty: Ty::Matrix,
                default: Default::Required,
                check: Check::Any,
                doc: "one row per equation, one column per selected joint",
            },
            Param {
                name: "rhs",
                ty: Ty::Vector(&[Dimension::NONE, Dimension::ANGLE, Dimension::LENGTH]),
                default: Default::Required,
                check: Check::Any,
                doc: "one right-hand side per row, in the joints' unit (rad or m; `(2, 5) deg` converts)",
            },
            Param {
                name: "on",
                ty: Ty::Word(ON.words),
                default: Default::Word("position"),
                check: Check::Any,
                doc: "rows on the positions after the step, or on the velocities",
            },
            Param {
                name: "dt",
                ty: Ty::Scalar(TIME),
                default: Default::Optional,
                check: Check::Positive,
                doc: "cycle time, for rows on velocities",
            },
            Param {
                name: "relation",
                ty: Ty::Word(RELATION.words),
                default: Default::Word("inequality"),
                check: Check::Any,
                doc: "in a constraint: `<=` rows (inequality) or `=` rows (equality)",
            },
        ],
        row_unit: PLAIN,
        rows: |a| a.rows("matrix").ok().map(<[_]>::len),
        validate: joint_rows_problems,
        build: joint_rows,
        shape: shape::none,
    },
];

fn follow(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    let parts = a.choices("rows", &ROWS)?;
    let rows = match (
        parts.contains(&Part::Translation),
        parts.contains(&Part::Rotation),
    ) {
        (true, true) => FollowRows::Both,
        (true, false) => FollowRows::Translation,
        (false, true) => FollowRows::Rotation,
        (false, false) => return Err(Unbound("rows")),
    };
    Ok(Box::new(Follow {
        current: a.frame("frame")?,
        goal: a.frame("goal")?,
        rows,
        gain: a.number("gain")?,
        weight: a.number("weight")?,
    }))
}

fn sensor_kind(a: &Args) -> Option<SensorKind> {
    match a.get("sensor").map(|s| &s.val) {
        Some(Val::Sensor(_, kind, _)) => *kind,
        _ => None,
    }
}

fn sensor_name(a: &Args) -> &str {
    match a.get("sensor").map(|s| &s.val) {
        Some(Val::Sensor(name, ..)) => name,
        _ => "the sensor",
    }
}

fn admittance_wrench(a: &Args) -> bool {
    sensor_kind(a) == Some(SensorKind::Wrench)
}

fn admittance_problems(a: &Args) -> Vec<Problem> {
    let kind = sensor_kind(a);
    match kind {
        Some(SensorKind::Force | SensorKind::Wrench) | None => {}
        Some(other) => {
            return vec![Problem {
                code: Code::SensorKind,
                at: Some("sensor"),
                message: format!(
                    "admittance needs a force or wrench sensor, and `{}` is a {other} sensor",
                    sensor_name(a)
                ),
                help:
                    "declare the sensor as `force` (3 values, N) or `wrench` (6 values, N and N m)"
                        .into(),
            }];
        }
    }
    if a.has("torque_gain") && kind == Some(SensorKind::Force) {
        return vec![Problem {
            code: Code::SensorKind,
            at: Some("torque_gain"),
            message: format!(
                "`torque_gain` needs a wrench sensor, and `{}` measures a 3-D force",
                sensor_name(a)
            ),
            help: "remove `torque_gain`, or use a sensor declared as `wrench`".into(),
        }];
    }
    Vec::new()
}

fn admittance(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    Ok(Box::new(Compliance {
        frame: a.frame("frame")?,
        sensor: a.sensor("sensor")?,
        sensor_axes: a.frame_or_none("axes")?,
        force_gain: a.number("gain")?,
        torque_gain: a.number_or("torque_gain", 0.0)?,
        weight: a.number("weight")?,
    }))
}

/// A vector whose length must match the selected joints, when they are known.
fn per_joint(a: &Args, vector: &'static str, what: &str) -> Vec<Problem> {
    let (Ok((_, joints)), Ok(v)) = (a.joints("joints"), a.vector(vector)) else {
        return Vec::new();
    };
    if joints.len() == v.len() {
        return Vec::new();
    }
    vec![Problem {
        code: Code::Length,
        at: Some(vector),
        message: format!(
            "{what} has {} values but {} joints are selected",
            v.len(),
            joints.len()
        ),
        help: format!("give one value per selected joint ({})", joints.len()),
    }]
}

fn posture_problems(a: &Args) -> Vec<Problem> {
    per_joint(a, "reference", "the reference")
}

fn posture(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    Ok(Box::new(Posture {
        joints: a.joints("joints")?.0,
        only: a.joint_subset("joints")?,
        reference: DVector::from_column_slice(a.vector("reference")?),
        gain: a.number("gain")?,
        weight: a.number("weight")?,
    }))
}

fn damping(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    let joints = a.joints("joints")?;
    Ok(Box::new(Posture {
        joints: joints.0,
        only: a.joint_subset("joints")?,
        reference: DVector::zeros(joints.1.len()),
        gain: 0.0,
        weight: a.number("weight")?,
    }))
}

fn joint_rows_problems(a: &Args) -> Vec<Problem> {
    let mut out = Vec::new();
    if let (Ok(rows), Ok(rhs)) = (a.rows("matrix"), a.vector("rhs")) {
        if rows.len() != rhs.len() {
            out.push(Problem {
                code: Code::Length,
                at: Some("rhs"),
                message: format!(
                    "the matrix has {} rows but rhs has {} values",
                    rows.len(),
                    rhs.len()
                ),
                help: "give one right-hand side per matrix row".into(),
            });
        }
        if let Ok((_, joints)) = a.joints("joints")
            && let Some(r) = rows.iter().find(|r| r.len() != joints.len())
        {
            out.push(Problem {
                code: Code::Length,
                at: Some("matrix"),
                message: format!(
                    "a matrix row has {} columns but {} joints are selected",
                    r.len(),
                    joints.len()
                ),
                help: "give one column per selected joint".into(),
            });
        }
    }
    if a.choice("on", &ON) == Ok(On::Velocity) && !a.has("dt") {
        out.push(Problem {
            code: Code::Missing,
            at: Some("on"),
            message: "rows on velocities need the cycle time `dt`".into(),
            help: "add `dt 1 ms;` (your controller's period)".into(),
        });
    }
    out
}

fn joint_rows(a: &Args) -> Result<Box<dyn Fixture>, Unbound> {
    let (joints, selected) = a.joints("joints")?;
    let rows = a.rows("matrix")?;
    let width = selected.iter().max().map_or(0, |m| m + 1);
    let mut m = DMatrix::zeros(rows.len(), width);
    for (r, row) in rows.iter().enumerate() {
        for (&c, &v) in selected.iter().zip(row) {
            m[(r, c)] = v;
        }
    }
    let rhs = DVector::from_column_slice(a.vector("rhs")?);
    let of = match a.choice("on", &ON)? {
        On::Velocity => JointSpaceOf::Velocity {
            dt: a.number("dt")?,
        },
        On::Position => JointSpaceOf::Position,
    };
    let empty = (DMatrix::zeros(0, width), DVector::zeros(0));
    let ((c, d), (ai, b), (e, f)) = match (a.role, a.choice("relation", &RELATION)?) {
        (Role::Objective, _) => ((m, rhs), empty.clone(), empty),
        (Role::Constraint, Relation::Equality) => (empty.clone(), empty, (m, rhs)),
        (Role::Constraint, Relation::Inequality) => (empty.clone(), (m, rhs), empty),
    };
    Ok(Box::new(JointSpace {
        joints,
        of,
        c,
        d,
        a: ai,
        b,
        e,
        f,
    }))
}
