//! Checking one fixture: its kind, its clauses and their arguments, defaults,
//! and the checks across parameters.

use super::scope::{Scope, suggest};
use crate::dsl::ast::{Clause, FixtureDecl, Span, Value, ValueKind};
use crate::dsl::codes::Code;
use crate::dsl::diagnostic::{Diagnostic, FileId};
use crate::dsl::kinds::{self, Arg, Args, Default, Kind, Param};
use crate::dsl::program::CompiledFixture;
use crate::dsl::units::Dimension;
use crate::dsl::value::{Ty, Val};

/// One fixture being checked.
struct Body<'s> {
    scope: &'s Scope,
    kind: &'static Kind,
    file: FileId,
    args: Args,
    /// Parameters given (even with a wrong value), and where.
    given: Vec<(&'static str, Span)>,
    active: Option<Arg>,
    /// `priority N`, and where.
    priority: Option<(u8, Span)>,
    /// Where a `priority` clause was written (even a bad one).
    priority_at: Option<Span>,
    /// An unknown parameter was met: a missing one may be it, misspelt.
    confused: bool,
    out: Vec<Diagnostic>,
}

impl Scope {
    /// Checks `f`; `None` when its kind is unknown (its body cannot be read).
    pub(super) fn fixture(
        &self,
        f: &FixtureDecl,
        file: FileId,
        out: &mut Vec<Diagnostic>,
    ) -> Option<CompiledFixture> {
        let Some(first) = f.clauses.first() else {
            out.push(
                Diagnostic::new(Code::EmptyFixture, file, f.name.span, format!("fixture `{}` has no kind", f.name.text))
                    .label("empty fixture")
                    .help("the first clause names the kind, such as `plane tip normal (0, 0, 1) through (0, 0, 0);`"),
            );
            return None;
        };
        let Some(kind) = kinds::find(&first.name.text) else {
            f.clauses.iter().for_each(|c| self.touch(&c.args));
            let names = kinds::all().map(|k| k.name);
            let help = match suggest(&first.name.text, names) {
                Some(s) => format!("did you mean `{s}`?"),
                None => format!(
                    "the kinds are {}",
                    kinds::all().map(|k| k.name).collect::<Vec<_>>().join(", ")
                ),
            };
            out.push(
                Diagnostic::new(
                    Code::UnknownKind,
                    file,
                    first.name.span,
                    format!("unknown fixture kind `{}`", first.name.text),
                )
                .label("not a kind")
                .help(help),
            );
            return None;
        };
        if !kind.roles.contains(&f.role) {
            let other = if f.role == crate::dsl::ast::Role::Objective {
                "constraint"
            } else {
                "objective"
            };
            out.push(
                Diagnostic::new(
                    Code::Role,
                    file,
                    first.name.span,
                    format!(
                        "`{}` is {} kind, used in {} {}",
                        kind.name,
                        article(other),
                        article(f.role.keyword()),
                        f.role.keyword()
                    ),
                )
                .label(format!("{other} kind"))
                .also(
                    file,
                    f.name.span,
                    format!(
                        "declared as {} {}",
                        article(f.role.keyword()),
                        f.role.keyword()
                    ),
                )
                .help(format!("write `{other} {} {{ ... }}`", f.name.text)),
            );
        }
        let mut body = Body {
            scope: self,
            kind,
            file,
            args: Args {
                role: f.role,
                items: Vec::new(),
            },
            given: Vec::new(),
            active: None,
            priority: None,
            priority_at: None,
            confused: false,
            out: Vec::new(),
        };
        body.kind_clause(first);
        for c in &f.clauses[1..] {
            body.clause(c);
        }
        body.finish(first);
        // Warnings (W0004) leave the fixture compiled.
        let failed = body
            .out
            .iter()
            .any(|d| d.severity == crate::dsl::diagnostic::Severity::Error);
        out.append(&mut body.out);
        let active = body
            .active
            .unwrap_or(Arg::fixed(Val::Flag(true), f.name.span));
        if let Some((level, span)) = body.priority {
            hardware_level(kind, level, span, file, out);
        }
        (!failed).then(|| CompiledFixture {
            name: f.name.text.clone(),
            kind,
            args: body.args,
            active,
            priority: body.priority,
            file,
            span: f.name.span,
        })
    }
}

/// W0003: a fixture beside or above the joint limits, or joint limits below
/// other fixtures, lets the hardware limits give way in a conflict.
fn hardware_level(kind: &Kind, level: u8, span: Span, file: FileId, out: &mut Vec<Diagnostic>) {
    use crate::optimizer::Priority;
    let hardware = kind.name == "joint_limits";
    let (message, help) = match (hardware, level) {
        (false, l) if l <= Priority::HARDWARE => (
            format!(
                "`priority {l}` puts this fixture level with or above the joint limits (level {})",
                Priority::HARDWARE
            ),
            format!(
                "when they conflict the joint limits give way too; use {} or more unless that is meant",
                Priority::CONSTRAINTS
            ),
        ),
        (true, l) if l > Priority::HARDWARE => (
            format!(
                "priority {l} puts the joint limits below the default level of hard constraints"
            ),
            format!(
                "when they conflict the joint limits give way first; leave out `priority` to keep them on top (level {})",
                Priority::HARDWARE
            ),
        ),
        _ => return,
    };
    out.push(
        Diagnostic::new(Code::HardwareLevel, file, span, message)
            .label("hardware limits may give way")
            .help(help),
    );
}

fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

impl Body<'_> {
    fn error(&mut self, code: Code, span: Span, message: String, label: &str, help: String) {
        self.out.push(
            Diagnostic::new(code, self.file, span, message)
                .label(label)
                .help(help),
        );
    }

    /// The kind clause: positional arguments, then `key value` pairs.
    fn kind_clause(&mut self, c: &Clause) {
        let mut args = c.args.as_slice();
        for &slot in self.kind.positional {
            let Some((first, rest)) = args.split_first() else {
                return;
            };
            if slot == "->" {
                if first.kind != ValueKind::Arrow {
                    self.error(
                        Code::Syntax,
                        first.span,
                        format!("expected `->` in `{}`", self.kind.summary),
                        "expected `->`",
                        format!("write {}", self.kind.summary),
                    );
                    return;
                }
                args = rest;
                continue;
            }
            // A positional slot may be skipped when its name is written as a keyword.
            if self.is_keyword(first) {
                break;
            }
            let Some(param) = self.kind.param(slot) else {
                return;
            };
            self.assign(param, std::slice::from_ref(first), first.span);
            args = rest;
        }
        self.keywords(args);
    }

    fn is_keyword(&self, v: &Value) -> bool {
        matches!(&v.kind, ValueKind::Ref(w) if self.kind.param(w).is_some() && !matches!(self.kind.param(w).map(|p| p.ty), Some(Ty::Frame | Ty::Sensor)))
    }

    /// E0307 when `word` right after the unitless number `prev` looks like a
    /// misspelt unit (`5 mmm`): the number would otherwise silently be SI.
    fn unit_typo(&mut self, prev: Option<&Value>, word: &str, span: Span) -> bool {
        let unitless = matches!(
            prev.map(|v| &v.kind),
            Some(ValueKind::Number { unit: None, .. } | ValueKind::Vector { unit: None, .. })
        );
        // A word closer to one of the kind's parameters is that, misspelt.
        let parameter = suggest(word, self.kind.params.iter().map(|p| p.name)).is_some();
        let Some(unit) = (unitless && !parameter)
            .then(|| suggest(word, crate::dsl::units::UNIT_NAMES.iter().copied()))
            .flatten()
        else {
            return false;
        };
        self.confused = true;
        // The value's missing unit is this same mistake: no W0004 for it.
        if let Some(end) = prev.map(|v| v.span.end) {
            self.out
                .retain(|d| !(d.code == Code::PlainNumber && d.primary.span.end == end));
        }
        self.error(
            Code::UnknownUnit,
            span,
            format!("`{word}` is not a unit"),
            "unknown unit",
            format!(
                "did you mean `{unit}`? The units are {} and their products and quotients (`mm/N`)",
                crate::dsl::units::UNIT_NAMES.join(", ")
            ),
        );
        true
    }

    /// `key value key value ...`, and bare words of word-valued parameters.
    fn keywords(&mut self, mut args: &[Value]) {
        let mut prev: Option<&Value> = None;
        while let Some((first, rest)) = args.split_first() {
            let ValueKind::Ref(word) = &first.kind else {
                self.error(
                    Code::UnknownParameter,
                    first.span,
                    format!("expected a parameter name, found {}", describe(first)),
                    "expected a parameter",
                    self.param_list(),
                );
                return;
            };
            if let Some(param) = self.kind.param(word) {
                let take = self.values_taken(param, rest);
                let span = rest[..take].iter().fold(first.span, |s, v| s.to(v.span));
                if take == 0 {
                    self.error(
                        Code::Missing,
                        first.span,
                        format!("`{word}` needs a value"),
                        "no value",
                        format!("{word}: {}", param.doc),
                    );
                    self.given.push((param.name, first.span));
                    return;
                }
                self.assign(param, &rest[..take], span);
                prev = rest[..take].last();
                args = &rest[take..];
            } else if let Some(param) = self.word_param(word) {
                self.assign(param, std::slice::from_ref(first), first.span);
                prev = Some(first);
                args = rest;
            } else if self.unit_typo(prev, word, first.span) {
                prev = None;
                args = rest;
            } else {
                self.unknown_parameter(word, first.span);
                self.scope.touch(rest);
                return;
            }
        }
    }

    /// How many of `rest` a keyword takes.
    fn values_taken(&self, param: &Param, rest: &[Value]) -> usize {
        match param.ty {
            Ty::Words(words) => rest
                .iter()
                .take_while(|v| matches!(&v.kind, ValueKind::Ref(w) if words.contains(&w.as_str())))
                .count()
                .max(usize::from(!rest.is_empty())),
            Ty::Softness => match rest.first().map(|v| &v.kind) {
                Some(ValueKind::Ref(w)) if w == "cost" => rest.len().min(4),
                Some(_) => 1,
                None => 0,
            },
            _ => usize::from(!rest.is_empty()),
        }
    }

    /// The word-valued parameter that `word` is a value of (`inside`, `absolute`).
    fn word_param(&self, word: &str) -> Option<&'static Param> {
        self.kind.params.iter().find(|p| match p.ty {
            Ty::Word(w) | Ty::Words(w) => w.contains(&word),
            _ => false,
        })
    }

    fn param_list(&self) -> String {
        let names: Vec<_> = self.kind.params.iter().map(|p| p.name).collect();
        format!("`{}` takes {}", self.kind.name, names.join(", "))
    }

    fn unknown_parameter(&mut self, word: &str, span: Span) {
        self.confused = true;
        let words = self
            .kind
            .params
            .iter()
            .flat_map(|p| word_set(p).iter().map(move |w| (p, *w)));
        let close = suggest(word, words.clone().map(|(_, w)| w));
        let param = suggest(word, self.kind.params.iter().map(|p| p.name));
        if let (Some(w), None) = (close, param) {
            let p = words
                .clone()
                .find(|(_, x)| *x == w)
                .map_or("", |(p, _)| p.name);
            let all: Vec<_> = words.filter(|(q, _)| q.name == p).map(|(_, w)| w).collect();
            self.error(
                Code::UnknownName,
                span,
                format!("`{word}` is not a value of `{p}`"),
                "unknown word",
                format!("did you mean `{w}`? (`{p}` is one of {})", all.join(", ")),
            );
            return;
        }
        let help = match suggest(word, self.kind.params.iter().map(|p| p.name)) {
            Some(s) => format!("did you mean `{s}`? {}", self.param_list()),
            None => self.param_list(),
        };
        self.error(
            Code::UnknownParameter,
            span,
            format!("`{}` has no parameter `{word}`", self.kind.name),
            "unknown parameter",
            help,
        );
    }

    /// A clause after the kind clause: `param values;`, `active;`, `inactive;`
    /// or a bare word (`inside;`).
    fn clause(&mut self, c: &Clause) {
        let word = c.name.text.as_str();
        match word {
            "active" | "inactive" => return self.active_clause(c),
            "priority" => return self.priority_clause(c),
            _ => {}
        }
        if let Some(param) = self.kind.param(word) {
            if c.args.is_empty() {
                self.error(
                    Code::Missing,
                    c.name.span,
                    format!("`{word}` needs a value"),
                    "no value",
                    format!("{word}: {}", param.doc),
                );
                self.given.push((param.name, c.name.span));
                return;
            }
            let take = self.values_taken(param, &c.args);
            if take == 1
                && c.args.len() == 2
                && let ValueKind::Ref(word) = &c.args[1].kind
                && self.unit_typo(Some(&c.args[0]), word, c.args[1].span)
            {
                self.given.push((param.name, c.name.span));
                return;
            }
            if take < c.args.len() {
                let extra = c.args[take].span.to(c.args[c.args.len() - 1].span);
                self.error(
                    Code::Type,
                    extra,
                    format!("`{word}` takes one value, and more follow"),
                    "extra values",
                    format!("{word}: {}", param.doc),
                );
                self.given.push((param.name, c.name.span));
                return;
            }
            let span = c.args.iter().fold(c.args[0].span, |s, v| s.to(v.span));
            self.assign(param, &c.args, span);
            return;
        }
        if let (Some(param), true) = (self.word_param(word), c.args.is_empty()) {
            let v = Value {
                kind: ValueKind::Ref(word.to_string()),
                span: c.name.span,
            };
            self.assign(param, &[v], c.name.span);
            return;
        }
        self.unknown_parameter(word, c.name.span);
        self.scope.touch(&c.args);
    }

    /// `priority N;`: every row of the fixture at level `N` (1 is the most
    /// important), a whole number fixed at load.
    fn priority_clause(&mut self, c: &Clause) {
        if let Some(first) = self.priority_at {
            self.out.push(
                Diagnostic::new(
                    Code::Repeated,
                    self.file,
                    c.span,
                    "the priority is given twice",
                )
                .label("again")
                .also(self.file, first, "first here")
                .help("keep one `priority N` clause"),
            );
            return;
        }
        self.priority_at = Some(c.span);
        let help = "write `priority N;` with N a whole number from 1 (most important) to 255; \
                    the defaults are 1 for joint limits, 2 for other constraints, 3 for objectives";
        let [v] = c.args.as_slice() else {
            let (code, span, message) = match c.args.as_slice() {
                [] => (
                    Code::Missing,
                    c.name.span,
                    "`priority` needs a level".to_string(),
                ),
                [_, extra @ ..] => (
                    Code::Priority,
                    extra[0].span.to(extra[extra.len() - 1].span),
                    "`priority` takes one level, and more follow".to_string(),
                ),
            };
            return self.error(code, span, message, "not a level", help.into());
        };
        let Some(e) = self.scope.eval(v, self.file, &mut self.out) else {
            return;
        };
        if e.param.is_some() || !e.parts.is_empty() {
            return self.error(
                Code::Priority,
                v.span,
                "a priority is fixed at load; a runtime parameter cannot set it".into(),
                "runtime parameter",
                "use a number or a `const`; to change levels at run time, load another file".into(),
            );
        }
        match e.val {
            Val::Number { value, dim } if dim == crate::dsl::units::Dimension::NONE => {
                if value.fract() == 0.0 && (1.0..=255.0).contains(&value) {
                    self.priority = Some((value as u8, v.span));
                } else {
                    self.error(
                        Code::Priority,
                        v.span,
                        format!("`priority {value}` is not a whole number from 1 to 255"),
                        "not a level",
                        help.into(),
                    );
                }
            }
            other => self.error(
                Code::Priority,
                v.span,
                format!(
                    "a priority is a plain whole number, found {}",
                    other.describe()
                ),
                "not a level",
                help.into(),
            ),
        }
    }

    fn active_clause(&mut self, c: &Clause) {
        let inactive = c.name.text == "inactive";
        if let Some(first) = &self.active {
            let first = first.span;
            self.out.push(
                Diagnostic::new(
                    Code::Repeated,
                    self.file,
                    c.span,
                    "the active state is given twice",
                )
                .label("again")
                .also(self.file, first, "first here")
                .help("keep one `active`, `inactive` or `active PARAM` clause"),
            );
            return;
        }
        let arg = match (inactive, c.args.as_slice()) {
            (_, []) => Some(Arg::fixed(Val::Flag(!inactive), c.span)),
            (false, [v]) => self.scope.eval(v, self.file, &mut self.out).and_then(|e| {
                self.scope.coerce(
                    e,
                    Ty::Flag,
                    kinds::Check::Any,
                    "active",
                    v.span,
                    self.file,
                    &mut self.out,
                )
            }),
            _ => {
                self.error(
                    Code::Type,
                    c.span,
                    format!("`{}` takes no value here", c.name.text),
                    "extra values",
                    "write `inactive;`, `active;` or `active PARAM;` with a flag parameter".into(),
                );
                None
            }
        };
        self.active = Some(arg.unwrap_or(Arg::fixed(Val::Flag(true), c.span)));
    }

    /// Evaluates `values` for `param` and records it.
    fn assign(&mut self, param: &'static Param, values: &[Value], span: Span) {
        if let Some(&(_, first)) = self.given.iter().find(|(n, _)| *n == param.name) {
            self.out.push(
                Diagnostic::new(
                    Code::Repeated,
                    self.file,
                    span,
                    format!("`{}` is given twice", param.name),
                )
                .label("given again")
                .also(self.file, first, "first given here")
                .help("keep one"),
            );
            return;
        }
        self.given.push((param.name, span));
        let arg = match param.ty {
            Ty::Words(_) => {
                let mut words = Vec::new();
                for v in values {
                    let e = self.scope.eval(v, self.file, &mut self.out);
                    let Some(a) = e.and_then(|e| {
                        self.scope.coerce(
                            e,
                            Ty::Word(word_set(param)),
                            kinds::Check::Any,
                            param.name,
                            v.span,
                            self.file,
                            &mut self.out,
                        )
                    }) else {
                        return;
                    };
                    if let Val::Word(w) = a.val
                        && !words.contains(&w)
                    {
                        words.push(w);
                    }
                }
                Some(Arg::fixed(Val::Words(words), span))
            }
            Ty::Softness => self.softness(values, span),
            ty => {
                let Some(v) = values.first() else { return };
                let e = self.scope.eval(v, self.file, &mut self.out);
                e.and_then(|e| {
                    self.scope.coerce(
                        e,
                        ty,
                        param.check,
                        param.name,
                        v.span,
                        self.file,
                        &mut self.out,
                    )
                })
            }
        };
        if let Some(a) = arg {
            self.args.set(param.name, a);
        }
    }

    fn softness(&mut self, values: &[Value], span: Span) -> Option<Arg> {
        match values {
            [v] => {
                let e = self.scope.eval(v, self.file, &mut self.out)?;
                match e.val {
                    Val::Group(..) => Some(Arg::fixed(e.val, v.span)),
                    Val::Word(w) => {
                        let groups = self.scope.groups.iter().map(|g| g.name.as_str());
                        let help = match suggest(&w, groups) {
                            Some(s) => {
                                // The group meant counts as used (no W0001 too).
                                self.scope.lookup(s);
                                format!(
                                    "did you mean `{s}`? Otherwise declare it: `slack {w}[1] cost 100 limits 0 .. 1 mm;`"
                                )
                            }
                            None => format!(
                                "declare it: `slack {w}[1] cost 100 limits 0 .. 1 mm;`, or use own slacks: `soft cost 100 limit 1 mm;`"
                            ),
                        };
                        self.error(
                            Code::UnknownGroup,
                            v.span,
                            format!("unknown slack group `{w}`"),
                            "not a slack group",
                            help,
                        );
                        None
                    }
                    other => {
                        self.error(
                            Code::Type,
                            v.span,
                            format!(
                                "`soft` takes a slack group or `cost C limit L`, not {}",
                                other.describe()
                            ),
                            "not a slack group",
                            "write `soft GROUP;` or `soft cost 100 limit 1 mm;`".into(),
                        );
                        None
                    }
                }
            }
            [c, cost, l, limit]
                if matches!(&c.kind, ValueKind::Ref(w) if w == "cost")
                    && matches!(&l.kind, ValueKind::Ref(w) if w == "limit") =>
            {
                let cost_v = self.scope.eval(cost, self.file, &mut self.out)?;
                let cost_a = self.scope.coerce(
                    cost_v,
                    Ty::Scalar(kinds::PLAIN),
                    kinds::Check::Positive,
                    "cost",
                    cost.span,
                    self.file,
                    &mut self.out,
                )?;
                let limit_v = self.scope.eval(limit, self.file, &mut self.out)?;
                let limit_a = self.scope.coerce(
                    limit_v,
                    Ty::Scalar(self.kind.row_unit),
                    kinds::Check::NonNegative,
                    "limit",
                    limit.span,
                    self.file,
                    &mut self.out,
                )?;
                Some(Arg::fixed(
                    Val::OwnSlacks {
                        cost: cost_a.val.as_number()?,
                        limit: limit_a.val.as_number()?,
                    },
                    span,
                ))
            }
            _ => {
                self.error(
                    Code::Type,
                    span,
                    "`soft` takes a slack group or `cost C limit L`".into(),
                    "not a softness",
                    "write `soft GROUP;` or `soft cost 100 limit 1 mm;`".into(),
                );
                None
            }
        }
    }

    /// Defaults, missing parameters, cross-parameter checks, slack group sizes.
    fn finish(&mut self, kind_clause: &Clause) {
        for p in self.kind.params {
            if self.given.iter().any(|(n, _)| *n == p.name) {
                continue;
            }
            let val = match p.default {
                Default::Required if self.confused => continue,
                Default::Required => {
                    let example = self
                        .kind
                        .summary
                        .split('`')
                        .nth(1)
                        .unwrap_or(self.kind.name);
                    self.error(
                        Code::Missing,
                        kind_clause.name.span,
                        format!("`{}` needs `{}`", self.kind.name, p.name),
                        &format!("missing `{}`", p.name),
                        format!("{}: {} (as in `{example}`)", p.name, p.doc),
                    );
                    continue;
                }
                Default::Optional => continue,
                Default::Number(n) => Val::number(n),
                Default::Vec3(v) => Val::Vector {
                    values: v.to_vec(),
                    dim: Dimension::NONE,
                },
                Default::Word(w) => Val::Word(w.into()),
                Default::Words(w) => Val::Words(w.iter().map(|s| s.to_string()).collect()),
            };
            self.args
                .items
                .push((p.name, Arg::fixed(val, kind_clause.name.span)));
        }
        if self
            .out
            .iter()
            .any(|d| d.severity == crate::dsl::diagnostic::Severity::Error)
        {
            return;
        }
        for p in (self.kind.validate)(&self.args) {
            let span =
                p.at.and_then(|a| self.args.get(a))
                    .map_or(kind_clause.name.span, |a| a.span);
            self.out.push(
                Diagnostic::new(p.code, self.file, span, p.message)
                    .label("here")
                    .help(p.help),
            );
        }
        self.group_size();
    }

    fn group_size(&mut self) {
        let Some(arg) = self.args.get("soft") else {
            return;
        };
        let Val::Group(name, size, _) = &arg.val else {
            return;
        };
        let rows = (self.kind.rows)(&self.args);
        let ok = *size == 1 || rows == Some(*size);
        if ok {
            return;
        }
        let (name, size, span) = (name.clone(), *size, arg.span);
        let kind = self.kind.name;
        let coupling = match rows {
            Some(1) => format!("`{kind}` couples its one row here"),
            Some(r) => format!("`{kind}` couples its {r} rows here"),
            None => format!("`{kind}` couples a varying number of rows here"),
        };
        let help = match rows {
            Some(1) => "size the group 1".into(),
            Some(r) => {
                format!("size the group 1 (one slack shared by every row) or {r} (one per row)")
            }
            None => "size the group 1: one slack shared by every row".into(),
        };
        let message = format!(
            "slack group `{name}` has {size} slacks; a fixture that uses it needs 1 (shared by its rows) or one per row"
        );
        // The fix is at the declaration: the diagnostic is there, and each
        // coupling is a label (the checker merges the couplings of one group).
        let d = match self.scope.groups.iter().find(|g| g.name == name) {
            Some(g) => Diagnostic::new(Code::GroupSize, g.file, g.span, message)
                .label(format!("declared with {size} slacks"))
                .also(self.file, span, coupling),
            None => Diagnostic::new(Code::GroupSize, self.file, span, message).label(coupling),
        };
        self.out.push(d.help(help));
    }
}

fn word_set(p: &Param) -> &'static [&'static str] {
    match p.ty {
        Ty::Word(w) | Ty::Words(w) => w,
        _ => &[],
    }
}

fn describe(v: &Value) -> &'static str {
    match v.kind {
        ValueKind::Number { .. } => "a number",
        ValueKind::Vector { .. } => "a vector",
        ValueKind::List(_) => "a list",
        ValueKind::Str(_) => "a string",
        ValueKind::Ref(_) => "a name",
        ValueKind::Arrow => "`->`",
        ValueKind::Binary { .. } | ValueKind::Neg(_) => "an expression",
    }
}
