//! A checked file ([`Program`]) and its binding to a live registry: typed
//! fixtures whose names are resolved into handles, ready for a controller.

use super::ast::{Role, Span};
use super::codes::Code;
use super::diagnostic::{Diagnostic, FileId, Sources};
use super::kinds::{Arg, Args, Kind, Unbound};
use super::value::{JointSelection, Val};
use crate::fixture::{Approach, Fixture, SlackGroup, SlackGroupId};
use crate::state::{Entry, Registry, Schema};

/// A declared slack group.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupSpec {
    /// Its name.
    pub name: String,
    /// Size, cost and limits.
    pub group: SlackGroup,
    /// Where it is declared.
    pub file: FileId,
    /// The name's span.
    pub span: Span,
}

/// A runtime parameter: its name and current value (whose type it keeps).
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    /// Its name.
    pub name: String,
    /// Its value (the default at load).
    pub value: Val,
    /// Where it is declared.
    pub file: FileId,
    /// The name's span.
    pub span: Span,
}

/// A checked fixture, not yet bound.
#[derive(Debug, Clone)]
pub struct CompiledFixture {
    /// Its name.
    pub name: String,
    /// Its kind.
    pub kind: &'static Kind,
    /// Its arguments, defaults filled in, runtime parameters marked.
    pub args: Args,
    /// Whether it is active (a flag, perhaps from a runtime parameter).
    pub active: Arg,
    /// Its `priority N` level and where it is written; `None` for the default
    /// levels.
    pub priority: Option<(u8, Span)>,
    /// The file it is in.
    pub file: FileId,
    /// The fixture's name span.
    pub span: Span,
}

impl CompiledFixture {
    /// Objective or constraint.
    pub fn role(&self) -> Role {
        self.args.role
    }

    /// The runtime parameters it depends on.
    pub fn params(&self) -> impl Iterator<Item = usize> + '_ {
        self.args
            .items
            .iter()
            .map(|(_, a)| a)
            .chain(std::iter::once(&self.active))
            .flat_map(|a| a.params())
    }

    /// Whether it starts active.
    pub fn is_active(&self) -> bool {
        self.active.val != Val::Flag(false)
    }

    /// Builds the library fixture (arguments must be bound), with the approach
    /// gain wrapped around constraints when it is below 1.
    pub fn build(&self) -> Result<Box<dyn Fixture>, Unbound> {
        let inner = (self.kind.build)(&self.args)?;
        match self.args.number_or("approach", 1.0)? {
            g if g < 1.0 => Ok(Box::new(Approach { inner, gain: g })),
            _ => Ok(inner),
        }
    }
}

/// A checked file: everything needed to bind it to a registry.
#[derive(Debug, Clone, Default)]
pub struct Program {
    /// Every file read (the main file first, then includes).
    pub sources: Sources,
    /// The joint set named by `uses joints`, with where.
    pub joints: Option<(String, FileId, Span)>,
    /// Slack groups in declaration order.
    pub groups: Vec<GroupSpec>,
    /// Runtime parameters in declaration order.
    pub params: Vec<ParamSpec>,
    /// Fixtures in declaration order.
    pub fixtures: Vec<CompiledFixture>,
}

impl Program {
    /// Binds every fixture to `registry`: names become handles, joint lists
    /// become indices, and the checks that need the live robot run again, with
    /// the same codes and spans as `vfc check`. `group` gives the handle of a
    /// slack group by name.
    pub fn bind(
        &self,
        registry: &Registry,
        group: &dyn Fn(&str) -> Option<SlackGroupId>,
    ) -> Result<Vec<CompiledFixture>, Vec<Diagnostic>> {
        let schema = registry.schema();
        let mut diagnostics = Vec::new();
        let joints = self.joint_set(registry, &schema, &mut diagnostics);
        let mut bound = Vec::new();
        for f in &self.fixtures {
            let mut f = f.clone();
            let mut binder = Binder {
                registry,
                schema: &schema,
                joints: joints.as_ref(),
                group,
                file: f.file,
                out: &mut diagnostics,
            };
            let before = binder.out.len();
            for (_, arg) in &mut f.args.items {
                binder.arg(arg);
            }
            if binder.out.len() == before {
                attach_urdf_bodies(&mut f, registry, &mut diagnostics);
                attach_self_pairs(&mut f, registry, &mut diagnostics);
            }
            if diagnostics.len() == before {
                for p in (f.kind.validate)(&f.args) {
                    let span = p.at.and_then(|a| f.args.get(a)).map_or(f.span, |a| a.span);
                    diagnostics.push(Diagnostic::new(p.code, f.file, span, p.message).help(p.help));
                }
            }
            bound.push(f);
        }
        if diagnostics.is_empty() {
            Ok(bound)
        } else {
            Err(diagnostics)
        }
    }

    fn joint_set(
        &self,
        registry: &Registry,
        schema: &Schema,
        out: &mut Vec<Diagnostic>,
    ) -> Option<(crate::state::JointsId, Vec<String>)> {
        let sets: Vec<_> = schema
            .entries
            .iter()
            .filter_map(|(n, e)| match e {
                Entry::Joints(names) => Some((n.as_str(), names)),
                _ => None,
            })
            .collect();
        let (file, span) = self
            .joints
            .as_ref()
            .map_or((FileId(0), Span::default()), |(_, f, s)| (*f, *s));
        let chosen = match &self.joints {
            Some((name, ..)) => sets.iter().find(|(n, _)| n == name),
            None if sets.len() == 1 => sets.first(),
            None => None,
        };
        let uses_joints = self.fixtures.iter().any(|f| {
            f.args
                .items
                .iter()
                .any(|(_, a)| matches!(a.val, Val::Joints(..)))
        });
        match chosen {
            Some((name, names)) => Some((registry.joints_id(name).ok()?, names.to_vec())),
            None if self.joints.is_some() || uses_joints => {
                let known: Vec<_> = sets.iter().map(|(n, _)| format!("`{n}`")).collect();
                out.push(
                    Diagnostic::new(
                        Code::UnknownJoint,
                        file,
                        span,
                        match &self.joints {
                            Some((n, ..)) => format!("the registry has no joint set `{n}`"),
                            None => format!(
                                "the registry has {} joint sets, and the file does not say which it uses",
                                sets.len()
                            ),
                        },
                    )
                    .label("joint set")
                    .help(format!(
                        "name one of the registry's joint sets with `uses joints NAME;` (it has {})",
                        if known.is_empty() { "none".into() } else { known.join(", ") }
                    )),
                );
                None
            }
            None => None,
        }
    }
}

/// `body urdf`: the bodies of the fixture's frame, from the registry, as the
/// argument the builder reads; none is an error (E0202).
fn attach_urdf_bodies(f: &mut CompiledFixture, registry: &Registry, out: &mut Vec<Diagnostic>) {
    let Some(body) = f.args.get("body") else {
        return;
    };
    let span = body.span;
    let Some(Val::Frame(name, Some(id))) = f.args.get("frame").map(|a| a.val.clone()) else {
        return;
    };
    let rows: Vec<Vec<f64>> = registry
        .bodies(id)
        .iter()
        .map(|b| vec![b.a.x, b.a.y, b.a.z, b.b.x, b.b.y, b.b.z, b.radius])
        .collect();
    if rows.is_empty() {
        out.push(no_bodies(&name, f.file, span));
        return;
    }
    let val = Val::Matrix {
        rows,
        dim: crate::dsl::units::Dimension::LENGTH,
    };
    f.args.set(super::kinds::URDF_BODIES, Arg::fixed(val, span));
}

/// `self_collision urdf`: the registry's body pairs as the argument the
/// builder reads; none is an error (E0202).
fn attach_self_pairs(f: &mut CompiledFixture, registry: &Registry, out: &mut Vec<Diagnostic>) {
    let Some(bodies) = f
        .args
        .get("bodies")
        .filter(|_| f.kind.name == "self_collision")
    else {
        return;
    };
    let span = bodies.span;
    let pairs = crate::fixture::self_pairs(registry);
    if pairs.is_empty() {
        out.push(no_self_pairs(f.file, span));
        return;
    }
    f.args.set(
        super::kinds::SELF_PAIRS,
        Arg::fixed(Val::Pairs(pairs), span),
    );
}

/// E0202 for `self_collision urdf` on a robot without two links that carry
/// collision bodies and are not adjacent.
pub(crate) fn no_self_pairs(file: FileId, span: Span) -> Diagnostic {
    Diagnostic::new(
        Code::Missing,
        file,
        span,
        "`self_collision urdf`: the robot has no two links with collision bodies that are not adjacent",
    )
    .label("no body pairs")
    .help("add `<collision>` sphere, capsule, cylinder or box elements to the URDF's links (at least two links that are not either side of one joint), or keep chosen links apart with `avoid LINK ... from body other LINK`")
}

/// E0202 for `body urdf` on a frame without collision bodies.
pub(crate) fn no_bodies(frame: &str, file: FileId, span: Span) -> Diagnostic {
    Diagnostic::new(
        Code::Missing,
        file,
        span,
        format!("`body urdf`: frame `{frame}` carries no collision bodies"),
    )
    .label("no URDF bodies")
    .help(format!(
        "give the body yourself (`capsule ((0, 0, 0), (0, 0, 30)) cm radius 6 cm`), or add `<collision>` sphere, capsule, cylinder or box elements to link `{frame}` of the URDF"
    ))
}

struct Binder<'a, 'o> {
    registry: &'a Registry,
    schema: &'a Schema,
    joints: Option<&'a (crate::state::JointsId, Vec<String>)>,
    group: &'a dyn Fn(&str) -> Option<SlackGroupId>,
    file: FileId,
    out: &'o mut Vec<Diagnostic>,
}

impl Binder<'_, '_> {
    fn error(&mut self, code: Code, span: Span, message: String, help: String) {
        self.out
            .push(Diagnostic::new(code, self.file, span, message).help(help));
    }

    fn arg(&mut self, arg: &mut Arg) {
        let span = arg.span;
        match &mut arg.val {
            Val::Frame(name, id) => match self.registry.frame_id(name) {
                Ok(f) => {
                    *id = Some(f);
                    let dofs = self.registry.frame(f).dofs();
                    if let Some((_, names)) = self.joints
                        && dofs != names.len()
                    {
                        let m = format!(
                            "frame `{name}` has a Jacobian over {dofs} joints, but the joint set has {}",
                            names.len()
                        );
                        self.error(
                            Code::Length,
                            span,
                            m,
                            "register the frame over the joint set the fixtures use".into(),
                        );
                    }
                }
                Err(_) => {
                    let m = format!("the registry has no frame `{name}`");
                    self.error(
                        Code::UnknownFrame,
                        span,
                        m,
                        self.known(|e| matches!(e, Entry::Frame { .. })),
                    );
                }
            },
            Val::Sensor(name, kind, id) => match self.registry.sensor_id(name) {
                Ok(s) => {
                    let live = self.registry.sensor(s).kind();
                    *id = Some(s);
                    match kind {
                        Some(k) if *k != live => {
                            let m = format!(
                                "sensor `{name}` is declared as {k}, but the registry's is {live}"
                            );
                            self.error(
                                Code::SensorKind,
                                span,
                                m,
                                format!("declare it as `{name}: {live}`"),
                            );
                        }
                        _ => *kind = Some(live),
                    }
                }
                Err(_) => {
                    let m = format!("the registry has no sensor `{name}`");
                    self.error(
                        Code::UnknownSensor,
                        span,
                        m,
                        self.known(|e| matches!(e, Entry::Sensor(_))),
                    );
                }
            },
            Val::Group(name, _, id) => match (self.group)(name) {
                Some(g) => *id = Some(g),
                None => {
                    let m = format!("the controller has no slack group `{name}`");
                    self.error(
                        Code::UnknownGroup,
                        span,
                        m,
                        "load the file that declares it".into(),
                    );
                }
            },
            Val::Joints(selection, id, indices) => {
                let Some((set, names)) = self.joints else {
                    return;
                };
                *id = Some(*set);
                match selection {
                    JointSelection::All => *indices = (0..names.len()).collect(),
                    JointSelection::Indices(i) => {
                        if let Some(bad) = i.iter().find(|&&i| i >= names.len()) {
                            let m = format!(
                                "joint index {bad} is beyond the {} joints of the registry",
                                names.len()
                            );
                            self.error(
                                Code::JointCount,
                                span,
                                m,
                                format!(
                                    "indices count from 0 to {}",
                                    names.len().saturating_sub(1)
                                ),
                            );
                        }
                        *indices = i.clone();
                    }
                    JointSelection::Names(list) => {
                        indices.clear();
                        for n in list.iter() {
                            match names.iter().position(|x| x == n) {
                                Some(i) => indices.push(i),
                                None => {
                                    let m = format!("the registry's joint set has no joint `{n}`");
                                    self.error(
                                        Code::UnknownJoint,
                                        span,
                                        m,
                                        format!("its joints are {}", names.join(", ")),
                                    );
                                }
                            }
                        }
                    }
                }
            }
            _ => {}
        }
    }

    fn known(&self, what: impl Fn(&Entry) -> bool) -> String {
        let names: Vec<_> = self
            .schema
            .entries
            .iter()
            .filter(|(_, e)| what(e))
            .map(|(n, _)| format!("`{n}`"))
            .collect();
        match names.as_slice() {
            [] => "the registry has none; register it before loading the file".into(),
            _ => format!("the registry has {}", names.join(", ")),
        }
    }
}
