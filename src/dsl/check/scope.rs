//! The checker's scope: every declared name, what it is, where, and whether it
//! is used; checks of declarations against the robot; unused warnings.

use super::super::ast::{Item, Span};
use super::super::codes::Code;
use super::super::diagnostic::{Diagnostic, FileId, Sources};
use super::super::program::{GroupSpec, ParamSpec, Program};
use super::super::value::Val;
use super::eval::Evaluated;
use crate::fixture::SlackGroup;
use crate::state::{Entry, Schema, SensorKind};
use std::cell::Cell;
use std::collections::HashMap;

/// What a name stands for.
#[derive(Debug, Clone)]
pub(super) enum Symbol {
    Frame,
    Sensor(Option<SensorKind>),
    /// `None` when its value had an error (uses then stay silent).
    Const(Option<Val>),
    Param(usize),
    Group(usize),
}

#[derive(Debug)]
pub(super) struct Declared {
    pub symbol: Symbol,
    pub file: FileId,
    pub span: Span,
    pub used: Cell<bool>,
}

/// Names and their meaning while checking one set of files.
pub(super) struct Scope {
    pub robot: Option<Schema>,
    pub names: HashMap<String, Declared>,
    /// Declaration order, for warnings.
    pub order: Vec<String>,
    /// The joint names, when the file or the robot lists them.
    pub joint_names: Option<Vec<String>>,
    pub fixtures: HashMap<String, (FileId, Span)>,
    pub params: Vec<ParamSpec>,
    pub groups: Vec<GroupSpec>,
}

impl Scope {
    pub fn new(robot: Option<Schema>) -> Self {
        Self {
            robot,
            names: HashMap::new(),
            order: Vec::new(),
            joint_names: None,
            fixtures: HashMap::new(),
            params: Vec::new(),
            groups: Vec::new(),
        }
    }

    /// Marks every name in `values` used (after an error that stops reading them).
    pub fn touch(&self, values: &[super::super::ast::Value]) {
        use super::super::ast::ValueKind;
        for v in values {
            match &v.kind {
                ValueKind::Ref(n) => {
                    self.lookup(n);
                }
                ValueKind::Vector { items, .. } | ValueKind::List(items) => self.touch(items),
                ValueKind::Binary { lhs, rhs, .. } => {
                    self.touch(std::slice::from_ref(lhs));
                    self.touch(std::slice::from_ref(rhs));
                }
                ValueKind::Neg(v) => self.touch(std::slice::from_ref(v)),
                _ => {}
            }
        }
    }

    /// Looks a name up and marks it used.
    pub fn lookup(&self, name: &str) -> Option<&Symbol> {
        let e = self.names.get(name)?;
        e.used.set(true);
        Some(&e.symbol)
    }

    fn define(
        &mut self,
        name: &str,
        symbol: Symbol,
        file: FileId,
        span: Span,
        out: &mut Vec<Diagnostic>,
    ) -> bool {
        if let Some(first) = self.names.get(name) {
            out.push(
                Diagnostic::new(Code::Duplicate, file, span, format!("`{name}` is declared twice"))
                    .label("declared again here")
                    .also(first.file, first.span, "first declared here")
                    .help("frames, sensors, constants, parameters and slack groups share one namespace; rename one"),
            );
            return false;
        }
        self.names.insert(
            name.to_string(),
            Declared {
                symbol,
                file,
                span,
                used: Cell::new(false),
            },
        );
        self.order.push(name.to_string());
        true
    }

    fn robot_has(&self, name: &str) -> Option<Option<&Entry>> {
        self.robot.as_ref().map(|s| s.get(name))
    }

    fn where_to_add(&self, what: &str, name: &str) -> String {
        self.robot
            .as_ref()
            .map(|s| s.origin.where_to_add(what, name))
            .unwrap_or_default()
    }

    fn robot_names(&self, what: impl Fn(&Entry) -> bool) -> String {
        let names: Vec<_> = self
            .robot
            .iter()
            .flat_map(|s| &s.entries)
            .filter(|(_, e)| what(e))
            .map(|(n, _)| format!("`{n}`"))
            .collect();
        if names.is_empty() {
            "none".into()
        } else {
            names.join(", ")
        }
    }

    /// Frames, sensors and the joint set: declared, and checked against the robot.
    pub fn declare(
        &mut self,
        items: &[(FileId, Item)],
        _sources: &Sources,
        out: &mut Vec<Diagnostic>,
    ) {
        let mut joints_seen: Option<(FileId, Span)> = None;
        for (file, item) in items {
            let file = *file;
            match item {
                Item::Frames(names) => {
                    for n in names {
                        if self.define(&n.text, Symbol::Frame, file, n.span, out)
                            && let Some(found) = self.robot_has(&n.text)
                            && !matches!(found, Some(Entry::Frame { .. }))
                        {
                            let known = self.robot_names(|e| matches!(e, Entry::Frame { .. }));
                            out.push(
                                Diagnostic::new(
                                    Code::UnknownFrame,
                                    file,
                                    n.span,
                                    format!("the robot has no frame `{}`", n.text),
                                )
                                .label("not a frame of the robot")
                                .help(format!(
                                    "the robot's frames are {known}; {}",
                                    self.where_to_add("frame", &n.text)
                                )),
                            );
                            // One mistake, one diagnostic: no W0002 besides.
                            self.lookup(&n.text);
                        }
                    }
                }
                Item::Sensors(decls) => {
                    for d in decls {
                        let kind = sensor_kind(&d.kind.text, d.size.map(|s| s.0));
                        if kind.is_none() {
                            out.push(
                                Diagnostic::new(
                                    Code::UnknownName,
                                    file,
                                    d.kind.span,
                                    format!("`{}` is not a sensor kind", d.kind.text),
                                )
                                .label("sensor kind")
                                .help(
                                    "sensor kinds are wrench, force, torque, scalar and vector[k]",
                                ),
                            );
                        }
                        if self.define(&d.name.text, Symbol::Sensor(kind), file, d.name.span, out) {
                            match (self.robot_has(&d.name.text), kind) {
                                (Some(Some(Entry::Sensor(live))), Some(k)) if *live != k => out.push(
                                    Diagnostic::new(Code::SensorKind, file, d.kind.span, format!("sensor `{}` is declared as {k}, but the robot's is {live}", d.name.text))
                                        .label("declared kind")
                                        .help(format!("declare it as `{}: {live}`", d.name.text)),
                                ),
                                (Some(Some(Entry::Sensor(_))), _) | (None, _) => {}
                                (Some(_), _) => {
                                    let known = self.robot_names(|e| matches!(e, Entry::Sensor(_)));
                                    out.push(
                                        Diagnostic::new(Code::UnknownSensor, file, d.name.span, format!("the robot has no sensor `{}`", d.name.text))
                                            .label("not a sensor of the robot")
                                            .help(format!("the robot's sensors are {known}; {}", self.where_to_add("sensor", &d.name.text))),
                                    );
                                    self.lookup(&d.name.text);
                                }
                            }
                        }
                    }
                }
                Item::Joints { name, joints } => {
                    if let Some((f, s)) = joints_seen {
                        out.push(
                            Diagnostic::new(
                                Code::Duplicate,
                                file,
                                name.span,
                                "a second `uses joints`",
                            )
                            .label("second joint set")
                            .also(f, s, "first here")
                            .help("fixtures of one file act on one joint set"),
                        );
                        continue;
                    }
                    joints_seen = Some((file, name.span));
                    self.declare_joints(file, name, joints, out);
                }
                _ => {}
            }
        }
        if joints_seen.is_none() && self.joint_names.is_none() {
            let sets: Vec<_> = self
                .robot
                .iter()
                .flat_map(|s| &s.entries)
                .filter_map(|(_, e)| match e {
                    Entry::Joints(n) => Some(n.clone()),
                    _ => None,
                })
                .collect();
            if let [only] = sets.as_slice() {
                self.joint_names = Some(only.clone());
            }
        }
    }

    fn declare_joints(
        &mut self,
        file: FileId,
        name: &super::super::ast::Name,
        joints: &[super::super::ast::Name],
        out: &mut Vec<Diagnostic>,
    ) {
        let live = match self.robot_has(&name.text) {
            Some(Some(Entry::Joints(names))) => Some(names.clone()),
            Some(_) => {
                let known = self.robot_names(|e| matches!(e, Entry::Joints(_)));
                out.push(
                    Diagnostic::new(
                        Code::UnknownJoint,
                        file,
                        name.span,
                        format!("the robot has no joint set `{}`", name.text),
                    )
                    .label("joint set")
                    .help(format!("the robot's joint sets are {known}")),
                );
                None
            }
            None => None,
        };
        if joints.is_empty() {
            self.joint_names = live;
            return;
        }
        if let Some(live) = &live {
            if joints.len() > live.len() {
                out.push(
                    Diagnostic::new(
                        Code::JointCount,
                        file,
                        joints[live.len()].span,
                        format!(
                            "`uses joints {}` lists {} joints, and the robot has {}",
                            name.text,
                            joints.len(),
                            live.len()
                        ),
                    )
                    .label("one joint too many")
                    .help(format!("the robot's joints are {}", live.join(", "))),
                );
            } else if let Some(bad) = joints.iter().find(|j| !live.contains(&j.text)) {
                out.push(
                    Diagnostic::new(
                        Code::UnknownJoint,
                        file,
                        bad.span,
                        format!("the robot has no joint `{}`", bad.text),
                    )
                    .label("not a joint of the robot")
                    .help(format!("the robot's joints are {}", live.join(", "))),
                );
            }
        }
        let mut seen: Vec<&str> = Vec::new();
        for j in joints {
            if seen.contains(&j.text.as_str()) {
                out.push(
                    Diagnostic::new(
                        Code::Duplicate,
                        file,
                        j.span,
                        format!("joint `{}` is listed twice", j.text),
                    )
                    .label("listed again")
                    .help("list each joint once"),
                );
            }
            seen.push(&j.text);
        }
        self.joint_names = Some(joints.iter().map(|j| j.text.clone()).collect());
    }

    /// Whether `e` is fixed when the file loads; a runtime parameter inside a
    /// constant or a parameter's default is an error (E0408).
    fn fixed_at_load(
        &self,
        e: &Evaluated,
        what: &str,
        span: Span,
        file: FileId,
        out: &mut Vec<Diagnostic>,
    ) -> bool {
        let Some(p) = e
            .param
            .or_else(|| e.parts.iter().find_map(|p| p.formula.first_param()))
        else {
            return true;
        };
        let name = &self.params[p].name;
        out.push(
            Diagnostic::new(
                Code::NotFixed,
                file,
                span,
                format!("a {what} cannot use runtime parameter `{name}`: it is fixed when the file loads"),
            )
            .label(format!("uses `{name}`"))
            .help(format!(
                "write the expression where it is used, so that setting `{name}` recomputes it there"
            )),
        );
        false
    }

    /// Constants, parameters and slack groups in file order, then the fixtures
    /// (so that a fixture may use a group declared after it).
    pub fn compile(
        &mut self,
        items: &[(FileId, Item)],
        program: &mut Program,
        out: &mut Vec<Diagnostic>,
    ) {
        let (fixtures, others): (Vec<_>, Vec<_>) = items
            .iter()
            .partition(|(_, i)| matches!(i, Item::Fixture(_)));
        for (file, item) in others.into_iter().chain(fixtures) {
            let file = *file;
            match item {
                Item::Const { name, value } => {
                    let v = self
                        .eval(value, file, out)
                        .filter(|e| self.fixed_at_load(e, "constant", value.span, file, out))
                        .map(|e| e.val);
                    self.define(&name.text, Symbol::Const(v), file, name.span, out);
                }
                Item::Param { name, value } => {
                    let Some(v) = self.eval(value, file, out).filter(|e| {
                        self.fixed_at_load(e, "parameter's default", value.span, file, out)
                    }) else {
                        self.define(&name.text, Symbol::Const(None), file, name.span, out);
                        continue;
                    };
                    let index = self.params.len();
                    if self.define(&name.text, Symbol::Param(index), file, name.span, out) {
                        self.params.push(ParamSpec {
                            name: name.text.clone(),
                            value: v.val,
                            file,
                            span: name.span,
                        });
                    }
                }
                Item::Slack(decl) => {
                    let group = self.slack_group(decl, file, out);
                    let index = self.groups.len();
                    if self.define(
                        &decl.name.text,
                        Symbol::Group(index),
                        file,
                        decl.name.span,
                        out,
                    ) {
                        self.groups.push(GroupSpec {
                            name: decl.name.text.clone(),
                            group,
                            file,
                            span: decl.name.span,
                        });
                    }
                }
                Item::Fixture(f) => {
                    if let Some(first) = self.fixtures.get(&f.name.text) {
                        out.push(
                            Diagnostic::new(
                                Code::Duplicate,
                                file,
                                f.name.span,
                                format!("fixture `{}` is declared twice", f.name.text),
                            )
                            .label("declared again here")
                            .also(first.0, first.1, "first declared here")
                            .help("fixture names are unique in a controller; rename one"),
                        );
                        continue;
                    }
                    self.fixtures
                        .insert(f.name.text.clone(), (file, f.name.span));
                    if let Some(c) = self.fixture(f, file, out) {
                        program.fixtures.push(c);
                    }
                }
                Item::Joints { name, .. } => {
                    program
                        .joints
                        .get_or_insert((name.text.clone(), file, name.span));
                }
                _ => {}
            }
        }
        program.params = self.params.clone();
        program.groups = self.groups.clone();
    }

    fn slack_group(
        &self,
        decl: &super::super::ast::SlackDecl,
        file: FileId,
        out: &mut Vec<Diagnostic>,
    ) -> SlackGroup {
        let (size, size_span) = decl.size;
        if size == 0 || size > 10_000 {
            out.push(
                Diagnostic::new(
                    Code::Range,
                    file,
                    size_span,
                    format!("a slack group of {size} slacks"),
                )
                .label("size")
                .help("a group has 1 slack shared by all rows, or one per row (at most 10000)"),
            );
        }
        let number = |v: &super::super::ast::Value,
                      out: &mut Vec<Diagnostic>|
         -> Option<(f64, super::super::units::Dimension)> {
            match self.eval(v, file, out)?.val {
                Val::Number { value, dim } => Some((value, dim)),
                other => {
                    out.push(
                        Diagnostic::new(
                            Code::Type,
                            file,
                            v.span,
                            format!("expected a number, found {}", other.describe()),
                        )
                        .label("not a number")
                        .help("write `cost 100` and `limits 0 .. 2 mm`"),
                    );
                    None
                }
            }
        };
        let cost = match &decl.cost {
            None => 1.0,
            Some(v) => {
                match number(v, out) {
                    Some((c, _)) if !(c.is_finite() && c >= 0.0) => {
                        out.push(
                        Diagnostic::new(Code::Negative, file, v.span, format!("slack group `{}`: cost {c} is not a finite non-negative number", decl.name.text))
                            .label("cost")
                            .help("the cost weighs the squared slack; use a positive number such as 100"),
                    );
                        1.0
                    }
                    Some((c, _)) => c,
                    None => 1.0,
                }
            }
        };
        let (lower, upper) = match &decl.limits {
            None => (0.0, f64::INFINITY),
            Some((l, u)) => {
                let (lo, hi) = (number(l, out), number(u, out));
                if let (Some((a, da)), Some((b, db))) = (lo, hi) {
                    let none = super::super::units::Dimension::NONE;
                    if da != db && da != none && db != none {
                        out.push(
                            Diagnostic::new(
                                Code::Unit,
                                file,
                                u.span,
                                format!("the limits are in {da} and {db}"),
                            )
                            .label("different unit")
                            .help("give both limits in units of the same kind"),
                        );
                    }
                    if a > b {
                        out.push(
                            Diagnostic::new(
                                Code::Bounds,
                                file,
                                l.span.to(u.span),
                                format!("slack group `{}`: the lower limit {a} is above the upper limit {b}", decl.name.text),
                            )
                            .label("crossed limits")
                            .help("write the smaller limit first: `limits 0 .. 2 mm`"),
                        );
                    }
                    (a, b)
                } else {
                    (0.0, f64::INFINITY)
                }
            }
        };
        SlackGroup {
            size: size.max(1),
            cost,
            lower,
            upper,
        }
    }

    /// W0001 and W0002.
    pub fn warn_unused(&self, out: &mut Vec<Diagnostic>) {
        for name in &self.order {
            let e = &self.names[name];
            if e.used.get() {
                continue;
            }
            let (code, what) = match e.symbol {
                Symbol::Group(_) => (Code::UnusedGroup, "slack group"),
                Symbol::Frame => (Code::Unused, "frame"),
                Symbol::Sensor(_) => (Code::Unused, "sensor"),
                Symbol::Const(_) => (Code::Unused, "constant"),
                Symbol::Param(_) => (Code::Unused, "parameter"),
            };
            out.push(
                Diagnostic::new(
                    code,
                    e.file,
                    e.span,
                    format!("{what} `{name}` is never used"),
                )
                .label(format!("unused {what}"))
                .help(match code {
                    Code::UnusedGroup => {
                        "soften a constraint with `soft NAME;`, or remove the group"
                    }
                    _ => "remove it, or check the spelling where it should be used",
                }),
            );
        }
    }
}

/// The sensor kind a declaration names.
pub(super) fn sensor_kind(word: &str, size: Option<usize>) -> Option<SensorKind> {
    Some(match (word, size) {
        ("wrench", None) => SensorKind::Wrench,
        ("force", None) => SensorKind::Force,
        ("torque", None) => SensorKind::Torque,
        ("scalar", None) => SensorKind::Scalar,
        ("vector", Some(k)) if k > 0 => SensorKind::Vector(k),
        _ => return None,
    })
}

/// The candidate closest to `word`, if it is close enough to be a typo.
pub(super) fn suggest<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (distance(word, c), c))
        .filter(|&(d, c)| d <= 2.max(c.len() / 3) && d < c.len().max(word.len()))
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

/// Levenshtein distance.
fn distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}
