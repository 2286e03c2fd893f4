//! A fixture's checked arguments, and typed access to them for the builders.

use super::Choice;
use crate::dsl::ast::{Role, Span};
use crate::dsl::formula::Part;
use crate::dsl::value::Val;
use crate::fixture::Softness;
use crate::state::{FrameId, JointsId, SensorId};
use nalgebra::{Unit, Vector3};

/// One argument: its value, where it was written, and the runtime parameters it
/// comes from (if any), so that setting a parameter can rebuild the fixture.
#[derive(Debug, Clone, PartialEq)]
pub struct Arg {
    /// The value, in SI.
    pub val: Val,
    /// Where it was written (the kind clause for a default).
    pub span: Span,
    /// Index of the runtime parameter that is the whole value.
    pub param: Option<usize>,
    /// Numbers inside the value that runtime parameters feed: `through (0, 0,
    /// height)` gives component 2 = `height`, `radius r + 1 cm` gives number
    /// 0 = `r + 0.01`. Components of a list of rows are counted row after row.
    pub parts: Vec<Part>,
}

impl Arg {
    /// A value that no runtime parameter feeds.
    pub fn fixed(val: Val, span: Span) -> Self {
        Self {
            val,
            span,
            param: None,
            parts: Vec::new(),
        }
    }

    /// Every runtime parameter the value depends on.
    pub fn params(&self) -> impl Iterator<Item = usize> + '_ {
        let mut used = Vec::new();
        for p in &self.parts {
            p.formula.visit(&mut |i| used.push(i));
        }
        self.param.into_iter().chain(used)
    }

    /// The value with every part that parameter `index` feeds recomputed from
    /// `param` (each parameter's number in SI); `None` when no part uses
    /// `index` or a part cannot be computed.
    pub fn recomputed(&self, index: usize, param: &dyn Fn(usize) -> Option<f64>) -> Option<Val> {
        if !self.parts.iter().any(|p| p.formula.uses(index)) {
            return None;
        }
        let mut val = self.val.clone();
        for p in self.parts.iter().filter(|p| p.formula.uses(index)) {
            let x = p.formula.eval(param)?;
            let slot = match &mut val {
                Val::Number { value, .. } if p.at == 0 => Some(value),
                Val::Vector { values, .. } => values.get_mut(p.at),
                Val::Matrix { rows, .. } => rows.iter_mut().flatten().nth(p.at),
                _ => None,
            };
            *slot? = x;
        }
        Some(val)
    }
}

/// An argument a builder needs is missing or not bound to the registry. The
/// checker and the binder make this impossible for compiled files; it guards
/// against hand-made [`Args`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "argument `{0}` is missing, of the wrong type, a word the kind does not know, or not bound to the registry"
)]
pub struct Unbound(pub &'static str);

/// A fixture's arguments by parameter name, defaults filled in.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Args {
    /// Whether the fixture is an objective or a constraint.
    pub role: Role,
    /// `(parameter, argument)` pairs.
    pub items: Vec<(&'static str, Arg)>,
}

impl Args {
    /// The argument for `name`.
    pub fn get(&self, name: &str) -> Option<&Arg> {
        self.items.iter().find(|(n, _)| *n == name).map(|(_, a)| a)
    }

    /// The argument for `name`, mutably.
    pub fn get_mut(&mut self, name: &str) -> Option<&mut Arg> {
        self.items
            .iter_mut()
            .find(|(n, _)| *n == name)
            .map(|(_, a)| a)
    }

    /// Sets (or adds) the argument for `name`.
    pub fn set(&mut self, name: &'static str, arg: Arg) {
        match self.get_mut(name) {
            Some(a) => *a = arg,
            None => self.items.push((name, arg)),
        }
    }

    /// Whether `name` was given or defaulted.
    pub fn has(&self, name: &str) -> bool {
        self.get(name).is_some()
    }

    fn val(&self, name: &'static str) -> Result<&Val, Unbound> {
        self.get(name).map(|a| &a.val).ok_or(Unbound(name))
    }

    /// A number.
    pub fn number(&self, name: &'static str) -> Result<f64, Unbound> {
        self.val(name)?.as_number().ok_or(Unbound(name))
    }

    /// A number, or `otherwise` when absent.
    pub fn number_or(&self, name: &'static str, otherwise: f64) -> Result<f64, Unbound> {
        if self.has(name) {
            self.number(name)
        } else {
            Ok(otherwise)
        }
    }

    /// A vector's components.
    pub fn vector(&self, name: &'static str) -> Result<&[f64], Unbound> {
        self.val(name)?.as_vector().ok_or(Unbound(name))
    }

    /// A 3-vector.
    pub fn vec3(&self, name: &'static str) -> Result<Vector3<f64>, Unbound> {
        match self.vector(name)? {
            &[x, y, z] => Ok(Vector3::new(x, y, z)),
            _ => Err(Unbound(name)),
        }
    }

    /// A 3-vector made unit (the checker rejects zero vectors).
    pub fn direction(&self, name: &'static str) -> Result<Unit<Vector3<f64>>, Unbound> {
        Unit::try_new(self.vec3(name)?, 0.0).ok_or(Unbound(name))
    }

    /// Rows of numbers.
    pub fn rows(&self, name: &'static str) -> Result<&[Vec<f64>], Unbound> {
        match self.val(name)? {
            Val::Matrix { rows, .. } => Ok(rows),
            _ => Err(Unbound(name)),
        }
    }

    /// Every bound frame the arguments name, the frames of body pairs
    /// included (with repeats): what the fixture reads each cycle.
    pub fn frames(&self) -> impl Iterator<Item = FrameId> + '_ {
        self.items.iter().flat_map(|(_, a)| -> Vec<FrameId> {
            match &a.val {
                Val::Frame(_, Some(id)) => vec![*id],
                Val::Pairs(pairs) => pairs
                    .iter()
                    .flat_map(|p| match p.obstacle {
                        crate::fixture::Obstacle::Body(other, _) => vec![p.frame, other],
                        crate::fixture::Obstacle::Shape(_) => vec![p.frame],
                    })
                    .collect(),
                _ => Vec::new(),
            }
        })
    }

    /// Body pairs (attached by the binder).
    pub fn pairs(&self, name: &'static str) -> Result<&[crate::fixture::Pair], Unbound> {
        match self.val(name)? {
            Val::Pairs(p) => Ok(p),
            _ => Err(Unbound(name)),
        }
    }

    /// A word.
    pub fn word(&self, name: &'static str) -> Result<&str, Unbound> {
        match self.val(name)? {
            Val::Word(w) => Ok(w),
            _ => Err(Unbound(name)),
        }
    }

    /// What the word `name` means in `choice`; a word outside it is an error.
    pub fn choice<T: Copy>(&self, name: &'static str, choice: &Choice<T>) -> Result<T, Unbound> {
        choice.of(self.word(name)?).ok_or(Unbound(name))
    }

    /// What each of the words `name` means in `choice`; a word outside it is an
    /// error.
    pub fn choices<T: Copy>(
        &self,
        name: &'static str,
        choice: &Choice<T>,
    ) -> Result<Vec<T>, Unbound> {
        self.words(name)?
            .iter()
            .map(|w| choice.of(w).ok_or(Unbound(name)))
            .collect()
    }

    /// Words.
    pub fn words(&self, name: &'static str) -> Result<&[String], Unbound> {
        match self.val(name)? {
            Val::Words(w) => Ok(w),
            _ => Err(Unbound(name)),
        }
    }

    /// A bound frame.
    pub fn frame(&self, name: &'static str) -> Result<FrameId, Unbound> {
        match self.val(name)? {
            Val::Frame(_, Some(id)) => Ok(*id),
            _ => Err(Unbound(name)),
        }
    }

    /// A bound frame, or `None` when absent.
    pub fn frame_or_none(&self, name: &'static str) -> Result<Option<FrameId>, Unbound> {
        self.has(name).then(|| self.frame(name)).transpose()
    }

    /// A bound sensor.
    pub fn sensor(&self, name: &'static str) -> Result<SensorId, Unbound> {
        match self.val(name)? {
            Val::Sensor(_, _, Some(id)) => Ok(*id),
            _ => Err(Unbound(name)),
        }
    }

    /// The bound joint set and the selected indices.
    pub fn joints(&self, name: &'static str) -> Result<(JointsId, &[usize]), Unbound> {
        match self.val(name)? {
            Val::Joints(_, Some(id), indices) => Ok((*id, indices)),
            _ => Err(Unbound(name)),
        }
    }

    /// The joint selection as the library takes it: `None` for every joint.
    pub fn joint_subset(&self, name: &'static str) -> Result<Option<Vec<usize>>, Unbound> {
        match self.val(name)? {
            Val::Joints(crate::dsl::value::JointSelection::All, Some(_), _) => Ok(None),
            Val::Joints(_, Some(_), indices) => Ok(Some(indices.clone())),
            _ => Err(Unbound(name)),
        }
    }

    /// The softness given by `soft` (hard when absent).
    pub fn softness(&self) -> Result<Softness, Unbound> {
        match self.get("soft").map(|a| &a.val) {
            None => Ok(Softness::Hard),
            Some(Val::OwnSlacks { cost, limit }) => Ok(Softness::Own {
                cost: *cost,
                limit: *limit,
            }),
            Some(Val::Group(_, _, Some(id))) => Ok(Softness::Group(*id)),
            Some(_) => Err(Unbound("soft")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dsl::ast::Op;
    use crate::dsl::formula::Formula;
    use crate::dsl::units::Dimension;

    /// A parameter's components are recomputed where it stands, in a number,
    /// a vector and row after row in a list of rows; other parameters' stay.
    #[test]
    fn recomputed_replaces_exactly_the_parameters_components() {
        let dim = Dimension::LENGTH;
        let part = |at, p| Part {
            at,
            formula: Formula::Param(p),
        };
        let mut arg = Arg::fixed(
            Val::Vector {
                values: vec![1.0, 2.0, 3.0],
                dim,
            },
            Span::default(),
        );
        arg.parts = vec![part(0, 4), part(2, 7)];
        let nine = |_| Some(9.0);
        assert_eq!(
            arg.recomputed(7, &nine),
            Some(Val::Vector {
                values: vec![1.0, 2.0, 9.0],
                dim
            })
        );
        assert_eq!(arg.recomputed(5, &nine), None);

        let mut points = Arg::fixed(
            Val::Matrix {
                rows: vec![vec![0.0, 0.0, 0.0], vec![1.0, 1.0, 1.0]],
                dim,
            },
            Span::default(),
        );
        points.parts = vec![part(4, 2), part(5, 2)];
        assert_eq!(
            points.recomputed(2, &|_| Some(0.5)),
            Some(Val::Matrix {
                rows: vec![vec![0.0, 0.0, 0.0], vec![1.0, 0.5, 0.5]],
                dim
            })
        );

        // radius r + 1 cm, with r = 4 cm now
        let mut radius = Arg::fixed(Val::Number { value: 0.03, dim }, Span::default());
        radius.parts = vec![Part {
            at: 0,
            formula: Formula::Apply(
                Op::Add,
                Box::new(Formula::Param(1)),
                Box::new(Formula::Number(0.01)),
            ),
        }];
        assert_eq!(
            radius.recomputed(1, &|_| Some(0.04)),
            Some(Val::Number { value: 0.05, dim })
        );
        assert_eq!(radius.params().collect::<Vec<_>>(), vec![1]);
    }

    /// A word outside a kind's table is an error from the builder, not its
    /// default meaning (the checker refuses such words first; this guards
    /// hand-made arguments).
    #[test]
    fn a_word_the_kind_does_not_know_is_an_error_not_a_default() {
        let kind = crate::dsl::kinds::find("joint_limits").unwrap();
        let mut args = Args {
            role: Role::Constraint,
            ..Args::default()
        };
        let mut registry = crate::state::Registry::new();
        let arm = registry
            .add_joints("arm", crate::state::JointState::new(["j1"]))
            .unwrap();
        let all = crate::dsl::value::JointSelection::All;
        args.set(
            "joints",
            Arg::fixed(Val::Joints(all, Some(arm), vec![0]), Span::default()),
        );
        args.set(
            "mode",
            Arg::fixed(Val::Word("absolute".into()), Span::default()),
        );
        assert!((kind.build)(&args).is_ok());
        args.set(
            "mode",
            Arg::fixed(Val::Word("velocty".into()), Span::default()),
        );
        assert_eq!((kind.build)(&args).unwrap_err(), Unbound("mode"));
    }
}
