//! The TOML scenario of `vfc run`: the robot, the `.vf` files, the start, the
//! rate and length, and what moves. Quantities are written as `.vf` values
//! (`"(0, 40, 0, -80, 0, 60, 0) deg"`, `"3 s"`) and converted to SI.

use super::{Path, SpringContact, WrenchProfile};
use crate::dsl::check::eval_value;
use crate::dsl::units::Dimension;
use crate::dsl::value::Val;
use crate::runtime::{Mode, OnConflict};
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3, Vector6};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path as FsPath, PathBuf};

/// A scenario file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    name: Option<String>,
    urdf: Option<String>,
    #[serde(default)]
    robots: Vec<RawRobot>,
    tip: Option<String>,
    #[serde(default)]
    tips: Vec<String>,
    base: Option<String>,
    fixtures: Vec<String>,
    q0: String,
    rate: f64,
    cycles: usize,
    mode: Option<String>,
    on_conflict: Option<String>,
    #[serde(default)]
    frames: BTreeMap<String, RawFrame>,
    goal: Option<RawGoal>,
    force: Option<RawForce>,
    #[serde(default)]
    set: Vec<RawSet>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSet {
    at: String,
    param: String,
    value: String,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRobot {
    urdf: String,
    prefix: String,
    position: Option<String>,
    rpy: Option<String>,
    tip: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFrame {
    position: String,
    rpy: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGoal {
    frame: Option<String>,
    waypoints: Option<Vec<String>>,
    duration: Option<String>,
    circle: Option<RawCircle>,
    rpy: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCircle {
    center: String,
    radius: String,
    axis: Option<String>,
    period: String,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawForce {
    sensor: Option<String>,
    #[serde(default)]
    profile: Vec<(String, String)>,
    contact: Option<RawContact>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawContact {
    point: String,
    normal: String,
    stiffness: f64,
}

/// The moving goal.
#[derive(Debug, Clone)]
pub struct GoalSpec {
    /// The registry frame.
    pub frame: String,
    /// Its path.
    pub path: Path,
    /// Its orientation (`None`: the tip's at the start).
    pub orientation: Option<UnitQuaternion<f64>>,
}

/// The simulated wrench sensor.
#[derive(Debug, Clone)]
pub struct ForceSpec {
    /// The registry sensor (a wrench).
    pub sensor: String,
    /// The scripted part.
    pub profile: WrenchProfile,
    /// The contact part.
    pub contact: Option<SpringContact>,
}

/// A runtime parameter set during the run, as a user interface would.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSet {
    /// When, s from the start: the first cycle at or after it runs with the value.
    pub at: f64,
    /// The parameter's name.
    pub param: String,
    /// Its new value, in the language's syntax (`20 cm`).
    pub value: String,
}

/// One robot of several in one model (`[[robots]]`).
#[derive(Debug, Clone)]
pub struct RobotSpec {
    /// Its URDF.
    pub urdf: PathBuf,
    /// Put before its link and joint names.
    pub prefix: String,
    /// Where its root link is, in the shared `world`.
    pub pose: Isometry3<f64>,
    /// Its tip link, without the prefix.
    pub tip: Option<String>,
}

/// A checked scenario, paths resolved against the scenario's folder.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The scenario file, as given.
    pub file: PathBuf,
    /// Its title.
    pub name: String,
    /// The URDF (empty when `robots` are given).
    pub urdf: PathBuf,
    /// Several robots joined in one model, each under a name prefix at a pose
    /// in `world` (empty for one robot: `urdf`).
    pub robots: Vec<RobotSpec>,
    /// The chain's tip link (`None`: as `vfc robot` chooses).
    pub tip: Option<String>,
    /// For a tree (two arms on a torso): every tip link; the model holds the
    /// paths to all of them in one joint set, and the first is `tip`.
    pub tips: Vec<String>,
    /// The chain's base link.
    pub base: Option<String>,
    /// The `.vf` files, loaded in order.
    pub fixtures: Vec<PathBuf>,
    /// Initial joint positions, SI.
    pub q0: Vec<f64>,
    /// Control rate, Hz.
    pub rate: f64,
    /// Cycles to run.
    pub cycles: usize,
    /// What the optimizer's variables are: joint increments (`position`, the
    /// default) or joint velocities (`velocity`, with `dt = 1 / rate`).
    pub mode: Mode,
    /// What a cycle whose hard constraints cannot all hold does:
    /// `"recover"` (the default: the step back of the priority levels) or
    /// `"hold_still"`.
    pub on_conflict: OnConflict,
    /// Static frames.
    pub frames: Vec<(String, Isometry3<f64>)>,
    /// The moving goal.
    pub goal: Option<GoalSpec>,
    /// The simulated wrench.
    pub force: Option<ForceSpec>,
    /// Runtime parameters set during the run, in time order.
    pub sets: Vec<ParamSet>,
}

/// Why a scenario is not valid: which field, and what is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {message}")]
pub struct ScenarioError {
    /// The scenario file.
    pub file: String,
    /// What is wrong, naming the field.
    pub message: String,
}

struct Reader<'a> {
    file: &'a FsPath,
}

impl Reader<'_> {
    fn fail<T>(&self, message: String) -> Result<T, ScenarioError> {
        Err(ScenarioError {
            file: self.file.display().to_string(),
            message,
        })
    }

    fn value(&self, field: &str, text: &str) -> Result<Val, ScenarioError> {
        eval_value(text).or_else(|d| self.fail(format!("`{field}` = \"{text}\": {}", d.message)))
    }

    fn vector(
        &self,
        field: &str,
        text: &str,
        len: usize,
        dim: Dimension,
    ) -> Result<Vec<f64>, ScenarioError> {
        match self.value(field, text)? {
            Val::Vector { values, dim: d }
                if (len == 0 || values.len() == len)
                    && (d == dim || d == Dimension::NONE)
                    && values.iter().all(|v| v.is_finite()) =>
            {
                Ok(values)
            }
            other => self.fail(format!(
                "`{field}` must be a {}vector in {dim} (plain numbers are SI), and \"{text}\" is {}",
                if len > 0 { format!("{len}-") } else { String::new() },
                other.describe()
            )),
        }
    }

    fn vec3(&self, field: &str, text: &str, dim: Dimension) -> Result<Vector3<f64>, ScenarioError> {
        let v = self.vector(field, text, 3, dim)?;
        Ok(Vector3::new(v[0], v[1], v[2]))
    }

    fn direction(&self, field: &str, text: &str) -> Result<Unit<Vector3<f64>>, ScenarioError> {
        let v = self.vec3(field, text, Dimension::NONE)?;
        match Unit::try_new(v, 1e-12) {
            Some(u) => Ok(u),
            None => self.fail(format!("`{field}` is a direction and must not be zero")),
        }
    }

    fn rotation(&self, field: &str, text: &str) -> Result<UnitQuaternion<f64>, ScenarioError> {
        let r = self.vec3(field, text, Dimension::ANGLE)?;
        Ok(UnitQuaternion::from_euler_angles(r.x, r.y, r.z))
    }

    /// A time from the start, `>= 0` (plain numbers are seconds).
    fn time(&self, field: &str, text: &str) -> Result<f64, ScenarioError> {
        match self.value(field, text)? {
            Val::Number { value, dim }
                if (dim == Dimension::TIME || dim == Dimension::NONE)
                    && value.is_finite()
                    && value >= 0.0 =>
            {
                Ok(value)
            }
            other => self.fail(format!(
                "`{field}` must be a time from the start, such as \"1 s\", and \"{text}\" is {}",
                other.describe()
            )),
        }
    }

    fn positive(&self, field: &str, text: &str, dim: Dimension) -> Result<f64, ScenarioError> {
        match self.value(field, text)? {
            Val::Number { value, dim: d }
                if (d == dim || d == Dimension::NONE) && value.is_finite() && value > 0.0 =>
            {
                Ok(value)
            }
            other => self.fail(format!(
                "`{field}` must be a positive number in {dim}, and \"{text}\" is {}",
                other.describe()
            )),
        }
    }
}

impl Scenario {
    /// Reads and checks the scenario at `file`.
    pub fn read(file: &FsPath) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(file)
            .or_else(|e| Reader { file }.fail(format!("cannot read: {e}")))?;
        Self::parse(&text, file)
    }

    /// Checks the scenario `text` as if read from `file` (its paths are relative
    /// to that file's folder; nothing is read yet).
    pub fn parse(text: &str, file: &FsPath) -> Result<Scenario, ScenarioError> {
        let r = Reader { file };
        let raw: Raw =
            toml::from_str(text).or_else(|e| r.fail(e.to_string().trim_end().to_string()))?;
        let dir = file.parent().unwrap_or(FsPath::new(""));
        if !(raw.rate.is_finite() && raw.rate > 0.0) {
            return r.fail(format!(
                "`rate` must be a positive number of Hz, not {}",
                raw.rate
            ));
        }
        if raw.cycles == 0 || raw.cycles > 1_000_000 {
            return r.fail(format!(
                "`cycles` must be in 1..=1000000, not {}",
                raw.cycles
            ));
        }
        if raw.fixtures.is_empty() {
            return r.fail("`fixtures` names no .vf file".into());
        }
        let mode = match raw.mode.as_deref() {
            None | Some("position") => Mode::Position,
            Some("velocity") => Mode::Velocity { dt: 1.0 / raw.rate },
            Some(other) => {
                return r.fail(format!(
                    "`mode` must be \"position\" or \"velocity\", not \"{other}\""
                ));
            }
        };
        let on_conflict = match raw.on_conflict.as_deref() {
            None | Some("recover") => OnConflict::Recover,
            Some("hold_still") => OnConflict::HoldStill,
            Some(other) => {
                return r.fail(format!(
                    "`on_conflict` must be \"recover\" or \"hold_still\", not \"{other}\""
                ));
            }
        };
        let q0 = match r.value("q0", &raw.q0)? {
            Val::Vector { values, .. } if values.iter().all(|v| v.is_finite()) => values,
            Val::Number { value, .. } if value.is_finite() => vec![value],
            other => {
                return r.fail(format!(
                    "`q0` must be a vector of joint positions, and it is {}",
                    other.describe()
                ));
            }
        };
        let frames = raw
            .frames
            .iter()
            .map(|(name, f)| {
                let p = r.vec3(
                    &format!("frames.{name}.position"),
                    &f.position,
                    Dimension::LENGTH,
                )?;
                let rot = match &f.rpy {
                    Some(t) => r.rotation(&format!("frames.{name}.rpy"), t)?,
                    None => UnitQuaternion::identity(),
                };
                Ok((
                    name.clone(),
                    Isometry3::from_parts(Translation3::from(p), rot),
                ))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let goal = raw.goal.as_ref().map(|g| goal(&r, g)).transpose()?;
        let force = raw.force.as_ref().map(|f| force(&r, f)).transpose()?;
        let mut sets = raw
            .set
            .iter()
            .enumerate()
            .map(|(i, s)| {
                Ok(ParamSet {
                    at: r.time(&format!("set[{i}].at"), &s.at)?,
                    param: s.param.clone(),
                    value: s.value.clone(),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        sets.sort_by(|a, b| a.at.total_cmp(&b.at));
        if let (Some(tip), Some(first)) = (&raw.tip, raw.tips.first())
            && tip != first
        {
            return r.fail(format!(
                "`tip` is `{tip}` and `tips` starts with `{first}`: give `tips` alone (its first is the tip)"
            ));
        }
        let urdf = match (&raw.urdf, raw.robots.is_empty()) {
            (Some(u), true) => dir.join(u),
            (None, false) => PathBuf::new(),
            (Some(_), false) => {
                return r.fail(
                    "give `urdf` for one robot or `[[robots]]` for several, not both".into(),
                );
            }
            (None, true) => {
                return r.fail("no robot: give `urdf = \"ROBOT.urdf\"`, or `[[robots]]` tables with `urdf` and `prefix`".into());
            }
        };
        if !raw.robots.is_empty()
            && (raw.tip.is_some() || !raw.tips.is_empty() || raw.base.is_some())
        {
            return r.fail("with `[[robots]]`, give each robot's `tip` in its table (`tip`, `tips` and `base` are for one `urdf`)".into());
        }
        let robots = raw
            .robots
            .iter()
            .enumerate()
            .map(|(i, robot)| {
                let at = |f: &str| format!("robots[{i}].{f}");
                let position = match &robot.position {
                    Some(p) => r.vec3(&at("position"), p, Dimension::LENGTH)?,
                    None => Vector3::zeros(),
                };
                let rotation = match &robot.rpy {
                    Some(t) => r.rotation(&at("rpy"), t)?,
                    None => UnitQuaternion::identity(),
                };
                Ok(RobotSpec {
                    urdf: dir.join(&robot.urdf),
                    prefix: robot.prefix.clone(),
                    pose: Isometry3::from_parts(Translation3::from(position), rotation),
                    tip: robot.tip.clone(),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Scenario {
            file: file.to_path_buf(),
            name: raw.name.unwrap_or_else(|| file.display().to_string()),
            urdf,
            robots,
            tip: raw.tip,
            tips: raw.tips,
            base: raw.base,
            fixtures: raw.fixtures.iter().map(|f| dir.join(f)).collect(),
            q0,
            rate: raw.rate,
            cycles: raw.cycles,
            mode,
            on_conflict,
            frames,
            goal,
            force,
            sets,
        })
    }
}

impl Scenario {
    /// The scenario's kinematic model: the URDF's chain (or tree, with
    /// `tips`), or the `[[robots]]` joined under `world`.
    pub fn chain(&self) -> Result<crate::model::Chain, crate::model::ModelError> {
        use crate::model::{Chain, ModelError, Mount};
        let read = |file: &FsPath| {
            std::fs::read_to_string(file)
                .map_err(|e| ModelError::Urdf(format!("{}: {e}", file.display())))
        };
        if !self.robots.is_empty() {
            let mounts = self
                .robots
                .iter()
                .map(|r| {
                    Ok(Mount {
                        prefix: r.prefix.clone(),
                        urdf: read(&r.urdf)?,
                        pose: r.pose,
                        tip: r.tip.clone(),
                    })
                })
                .collect::<Result<Vec<_>, ModelError>>()?;
            return Chain::from_mounts(&mounts);
        }
        if self.tips.is_empty() {
            return Chain::from_urdf_file(&self.urdf, self.base.as_deref(), self.tip.as_deref());
        }
        let tips: Vec<&str> = self.tips.iter().map(String::as_str).collect();
        Chain::from_urdf_tree(&read(&self.urdf)?, self.base.as_deref(), &tips)
    }
}

fn goal(r: &Reader<'_>, g: &RawGoal) -> Result<GoalSpec, ScenarioError> {
    let path = match (&g.waypoints, &g.circle) {
        (Some(points), None) => {
            if points.is_empty() {
                return r.fail("`goal.waypoints` is empty".into());
            }
            let points = points
                .iter()
                .enumerate()
                .map(|(i, p)| r.vec3(&format!("goal.waypoints[{i}]"), p, Dimension::LENGTH))
                .collect::<Result<Vec<_>, _>>()?;
            let duration = match &g.duration {
                Some(d) => r.positive("goal.duration", d, Dimension::TIME)?,
                None if points.len() == 1 => 1.0,
                None => return r.fail("`goal.waypoints` needs `goal.duration`".into()),
            };
            Path::Waypoints { points, duration }
        }
        (None, Some(c)) => Path::Circle {
            center: r.vec3("goal.circle.center", &c.center, Dimension::LENGTH)?,
            radius: r.positive("goal.circle.radius", &c.radius, Dimension::LENGTH)?,
            axis: match &c.axis {
                Some(a) => r.direction("goal.circle.axis", a)?,
                None => Unit::new_normalize(Vector3::z()),
            },
            period: r.positive("goal.circle.period", &c.period, Dimension::TIME)?,
        },
        _ => return r.fail("`goal` needs exactly one of `waypoints` and `circle`".into()),
    };
    Ok(GoalSpec {
        frame: g.frame.clone().unwrap_or_else(|| "goal".into()),
        path,
        orientation: g
            .rpy
            .as_ref()
            .map(|t| r.rotation("goal.rpy", t))
            .transpose()?,
    })
}

fn force(r: &Reader<'_>, f: &RawForce) -> Result<ForceSpec, ScenarioError> {
    let mut keys = Vec::new();
    for (i, (at, w)) in f.profile.iter().enumerate() {
        let t = match r.value(&format!("force.profile[{i}] time"), at)? {
            Val::Number { value, dim }
                if (dim == Dimension::TIME || dim == Dimension::NONE) && value.is_finite() =>
            {
                value
            }
            other => {
                return r.fail(format!(
                    "`force.profile[{i}]` time must be a time, such as \"1 s\", not {}",
                    other.describe()
                ));
            }
        };
        if keys.last().is_some_and(|&(last, _)| t < last) {
            return r.fail(format!("`force.profile[{i}]` goes back in time"));
        }
        let w = r.vector(&format!("force.profile[{i}] wrench"), w, 6, Dimension::NONE)?;
        keys.push((t, Vector6::from_column_slice(&w)));
    }
    let contact = match &f.contact {
        Some(c) => {
            if !(c.stiffness.is_finite() && c.stiffness >= 0.0) {
                return r
                    .fail("`force.contact.stiffness` must be a non-negative number of N/m".into());
            }
            Some(SpringContact {
                point: r.vec3("force.contact.point", &c.point, Dimension::LENGTH)?,
                normal: r.direction("force.contact.normal", &c.normal)?,
                stiffness: c.stiffness,
            })
        }
        None => None,
    };
    Ok(ForceSpec {
        sensor: f.sensor.clone().unwrap_or_else(|| "wrench".into()),
        profile: WrenchProfile { keys },
        contact,
    })
}
