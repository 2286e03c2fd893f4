//! From text to the syntax tree, with the pest grammar in `grammar/vf.pest`.
//! Syntax errors say in words which token was expected; pest's rule names never
//! reach the user.

use super::ast::{
    Clause, File, FixtureDecl, Item, Name, Op, Role, SensorDecl, SlackDecl, Span, Value, ValueKind,
};
use super::codes::Code;
use super::diagnostic::{Diagnostic, FileId};
use pest::Parser as _;
use pest::iterators::Pair;

/// The pest parser generated from `grammar/vf.pest` and its rules (internal
/// names: user-facing messages describe tokens in words).
pub mod grammar {
    #![allow(missing_docs)]
    /// The parser.
    #[derive(pest_derive::Parser)]
    #[grammar = "../grammar/vf.pest"]
    pub struct VfParser;
}
pub use grammar::{Rule, VfParser};

/// Parses a whole file. A syntax error is one diagnostic (the parser cannot
/// know what was meant after it).
pub fn parse(text: &str, file: FileId) -> Result<File, Box<Diagnostic>> {
    if let Some(at) = too_deep(text) {
        return Err(Box::new(
            Diagnostic::new(
                Code::Syntax,
                file,
                Span::new(at, at + 1),
                format!("values nested deeper than {MAX_NESTING} levels"),
            )
            .label("too deep")
            .help("no fixture needs more than a list of vectors; check the brackets"),
        ));
    }
    let mut pairs = VfParser::parse(Rule::file, text).map_err(|e| syntax_error(&e, text, file))?;
    let root = pairs.next().map(Pair::into_inner);
    let items = root
        .into_iter()
        .flatten()
        .filter(|p| p.as_rule() != Rule::EOI)
        .map(item)
        .collect();
    Ok(File { items })
}

/// Deepest nesting of `(` and `[` accepted: deeper input would only exhaust the
/// parser's stack, and no fixture needs more than a list of vectors.
pub const MAX_NESTING: usize = 64;

/// Where brackets (outside comments and strings) first nest too deeply.
fn too_deep(text: &str) -> Option<usize> {
    let b = text.as_bytes();
    let (mut i, mut depth) = (0, 0usize);
    while i < b.len() {
        match b[i] {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                    i += 1;
                }
                i += 1;
            }
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'(' | b'[' => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Some(i);
                }
            }
            b')' | b']' => depth = depth.saturating_sub(1),
            _ => {}
        }
        i += 1;
    }
    None
}

/// Parses one value (as given to a runtime parameter: `5 cm`, `(0, 0, 1)`).
pub fn parse_value(text: &str) -> Result<Value, Box<Diagnostic>> {
    let whole = format!("const v = {text};");
    let file = parse(&whole, FileId(0)).map_err(|mut d| {
        let shift = |s: usize| s.saturating_sub(10).min(text.len());
        d.primary.span = Span::new(shift(d.primary.span.start), shift(d.primary.span.end));
        d
    })?;
    match file.items.into_iter().next() {
        Some(Item::Const { mut value, .. }) => {
            shift_spans(&mut value, 10);
            Ok(value)
        }
        _ => Err(Box::new(Diagnostic::new(
            Code::Syntax,
            FileId(0),
            Span::new(0, text.len()),
            "expected one value",
        ))),
    }
}

fn shift_spans(v: &mut Value, by: usize) {
    v.span = Span::new(
        v.span.start.saturating_sub(by),
        v.span.end.saturating_sub(by),
    );
    match &mut v.kind {
        ValueKind::Vector { items, unit } => {
            items.iter_mut().for_each(|i| shift_spans(i, by));
            if let Some((_, s)) = unit {
                *s = Span::new(s.start.saturating_sub(by), s.end.saturating_sub(by));
            }
        }
        ValueKind::List(items) => items.iter_mut().for_each(|i| shift_spans(i, by)),
        ValueKind::Binary { lhs, rhs, .. } => {
            shift_spans(lhs, by);
            shift_spans(rhs, by);
        }
        ValueKind::Neg(v) => shift_spans(v, by),
        ValueKind::Number {
            unit: Some((_, s)), ..
        } => *s = Span::new(s.start.saturating_sub(by), s.end.saturating_sub(by)),
        _ => {}
    }
}

fn span(p: &Pair<'_, Rule>) -> Span {
    Span::new(p.as_span().start(), p.as_span().end())
}

fn name(p: Pair<'_, Rule>) -> Name {
    Name {
        text: p.as_str().to_string(),
        span: span(&p),
    }
}

/// The children that carry content (punctuation and keywords dropped).
fn content(p: Pair<'_, Rule>) -> impl Iterator<Item = Pair<'_, Rule>> {
    p.into_inner().filter(|c| !is_token(c.as_rule()))
}

fn is_token(rule: Rule) -> bool {
    matches!(
        rule,
        Rule::semi
            | Rule::colon
            | Rule::comma
            | Rule::equals
            | Rule::dotdot
            | Rule::lbrace
            | Rule::rbrace
            | Rule::lparen
            | Rule::rparen
            | Rule::lbracket
            | Rule::rbracket
            | Rule::kw_robot
            | Rule::kw_include
            | Rule::kw_uses
            | Rule::kw_joints
            | Rule::kw_frame
            | Rule::kw_sensor
            | Rule::kw_const
            | Rule::kw_param
            | Rule::kw_slack
            | Rule::kw_cost
            | Rule::kw_limits
    )
}

fn string_of(p: Pair<'_, Rule>) -> (String, Span) {
    let s = span(&p);
    let text = p.into_inner().next().map_or("", |t| t.as_str()).to_string();
    (text, s)
}

fn integer(p: Pair<'_, Rule>) -> (usize, Span) {
    // The grammar admits only digits; an overlong number saturates, and the
    // checker's range checks then reject it.
    (p.as_str().parse().unwrap_or(usize::MAX), span(&p))
}

fn item(p: Pair<'_, Rule>) -> Item {
    let whole = span(&p);
    let rule = p.as_rule();
    let mut parts = content(p);
    let mut next = || parts.next();
    match rule {
        Rule::robot | Rule::include => {
            let (path, span) = next().map(string_of).unwrap_or_default();
            if rule == Rule::robot {
                Item::Robot { path, span }
            } else {
                Item::Include { path, span }
            }
        }
        Rule::uses => uses(next()),
        Rule::constant | Rule::param => {
            let n = next().map(name);
            let v = next().map(value);
            let (name, value) = (n.unwrap_or_else(empty_name), v.unwrap_or_else(empty_value));
            if rule == Rule::constant {
                Item::Const { name, value }
            } else {
                Item::Param { name, value }
            }
        }
        Rule::slack => {
            let n = next().map(name).unwrap_or_else(empty_name);
            let size = next().map(integer).unwrap_or_default();
            let mut decl = SlackDecl {
                name: n,
                size,
                cost: None,
                limits: None,
                span: whole,
            };
            for option in parts.flat_map(Pair::into_inner) {
                let rule = option.as_rule();
                let mut values = content(option).map(value);
                match rule {
                    Rule::slack_cost => decl.cost = values.next(),
                    _ => decl.limits = values.next().zip(values.next()),
                }
            }
            Item::Slack(decl)
        }
        _ => Item::Fixture(fixture(parts, whole)),
    }
}

fn uses<'a>(p: Option<Pair<'a, Rule>>) -> Item {
    let Some(p) = p else {
        return Item::Frames(Vec::new());
    };
    let rule = p.as_rule();
    let mut parts = content(p);
    match rule {
        Rule::uses_joints => Item::Joints {
            name: parts.next().map(name).unwrap_or_else(empty_name),
            joints: parts.map(name).collect(),
        },
        Rule::uses_frames => Item::Frames(parts.map(name).collect()),
        _ => Item::Sensors(
            parts
                .map(|d| {
                    let mut d = content(d);
                    SensorDecl {
                        name: d.next().map(name).unwrap_or_else(empty_name),
                        kind: d.next().map(name).unwrap_or_else(empty_name),
                        size: d.next().map(integer),
                    }
                })
                .collect(),
        ),
    }
}

fn fixture<'a>(mut parts: impl Iterator<Item = Pair<'a, Rule>>, whole: Span) -> FixtureDecl {
    let role = match parts.next().map(|r| r.as_str().to_string()) {
        Some(r) if r == "constraint" => Role::Constraint,
        _ => Role::Objective,
    };
    let fixture_name = parts.next().map(name).unwrap_or_else(empty_name);
    let clauses = parts
        .map(|c| {
            let s = span(&c);
            let mut inner = content(c);
            Clause {
                name: inner.next().map(name).unwrap_or_else(empty_name),
                args: inner.map(value).collect(),
                span: s,
            }
        })
        .collect();
    FixtureDecl {
        role,
        name: fixture_name,
        clauses,
        span: whole,
    }
}

fn empty_name() -> Name {
    Name {
        text: String::new(),
        span: Span::default(),
    }
}

fn empty_value() -> Value {
    Value {
        kind: ValueKind::Ref(String::new()),
        span: Span::default(),
    }
}

fn unit(p: Option<Pair<'_, Rule>>) -> Option<(String, Span)> {
    let p = p?;
    let text = p.as_str().trim();
    // `10 /s` means ten per second.
    let text = if text.starts_with('/') {
        format!("1{text}")
    } else {
        text.to_string()
    };
    Some((text, span(&p)))
}

fn value(p: Pair<'_, Rule>) -> Value {
    let s = span(&p);
    let inner = if p.as_rule() == Rule::value {
        p.into_inner().next()
    } else {
        Some(p)
    };
    let Some(inner) = inner else {
        return empty_value();
    };
    let kind = match inner.as_rule() {
        Rule::sum | Rule::product => return operation(inner),
        Rule::signed => {
            let mut parts = inner.into_inner();
            let Some(first) = parts.next() else {
                return empty_value();
            };
            if first.as_rule() != Rule::negate {
                return value(first);
            }
            ValueKind::Neg(Box::new(parts.next().map_or_else(empty_value, value)))
        }
        Rule::arrow => ValueKind::Arrow,
        Rule::quantity => {
            let mut q = inner.into_inner();
            let number = q.next().map_or(f64::NAN, |n| number(n.as_str()));
            ValueKind::Number {
                value: number,
                unit: unit(q.next()),
            }
        }
        Rule::vector => {
            let commas = inner
                .clone()
                .into_inner()
                .any(|c| c.as_rule() == Rule::comma);
            let mut items = Vec::new();
            let mut unit_pair = None;
            for c in content(inner) {
                match c.as_rule() {
                    Rule::unit => unit_pair = Some(c),
                    _ => items.push(value(c)),
                }
            }
            // `(a + b)` groups; `(a)`, `(a,)` and `(a + b) cm` stay vectors.
            if let [item] = items.as_slice()
                && unit_pair.is_none()
                && !commas
                && matches!(item.kind, ValueKind::Binary { .. } | ValueKind::Neg(_))
            {
                return Value {
                    kind: item.kind.clone(),
                    span: s,
                };
            }
            ValueKind::Vector {
                items,
                unit: unit(unit_pair),
            }
        }
        Rule::list => ValueKind::List(content(inner).map(value).collect()),
        Rule::string => ValueKind::Str(string_of(inner).0),
        _ => ValueKind::Ref(inner.as_str().to_string()),
    };
    Value { kind, span: s }
}

/// A `sum` or `product`: operands joined left to right.
fn operation(p: Pair<'_, Rule>) -> Value {
    let mut parts = p.into_inner();
    let mut acc = parts.next().map_or_else(empty_value, value);
    while let (Some(op), Some(rhs)) = (parts.next(), parts.next()) {
        let op = match op.as_str().trim() {
            "+" => Op::Add,
            "-" => Op::Sub,
            "*" => Op::Mul,
            _ => Op::Div,
        };
        let rhs = value(rhs);
        let span = acc.span.to(rhs.span);
        acc = Value {
            kind: ValueKind::Binary {
                op,
                lhs: Box::new(acc),
                rhs: Box::new(rhs),
            },
            span,
        };
    }
    acc
}

fn number(text: &str) -> f64 {
    match text {
        "inf" => f64::INFINITY,
        "-inf" => f64::NEG_INFINITY,
        // The grammar admits only well-formed numbers, so this does not fail.
        _ => text.parse().unwrap_or(f64::NAN),
    }
}

/// Words for a token the parser expected.
fn expected(rule: Rule) -> Option<&'static str> {
    Some(match rule {
        Rule::semi => "`;`",
        Rule::colon => "`:`",
        Rule::comma => "`,`",
        Rule::equals => "`=`",
        Rule::dotdot => "`..`",
        Rule::lbrace => "`{`",
        Rule::rbrace => "`}`",
        Rule::lparen => "`(`",
        Rule::rparen => "`)`",
        Rule::lbracket => "`[`",
        Rule::rbracket => "`]`",
        Rule::arrow => "`->`",
        Rule::name | Rule::reference => "a name",
        Rule::value | Rule::quantity | Rule::number | Rule::sum | Rule::product | Rule::signed => {
            "a value"
        }
        Rule::vector => "a vector",
        Rule::list => "a list",
        Rule::integer => "a whole number",
        Rule::string => "a quoted path",
        Rule::unit | Rule::unit_name => "a unit",
        Rule::kw_joints => "`joints`",
        Rule::kw_frame => "`frame`",
        Rule::kw_sensor => "`sensor`",
        Rule::kw_cost => "`cost`",
        Rule::kw_limits => "`limits`",
        Rule::role | Rule::kw_objective | Rule::kw_constraint | Rule::fixture => {
            "`objective` or `constraint`"
        }
        Rule::robot | Rule::kw_robot => "`robot`",
        Rule::include | Rule::kw_include => "`include`",
        Rule::uses | Rule::kw_uses => "`uses`",
        Rule::constant | Rule::kw_const => "`const`",
        Rule::param | Rule::kw_param => "`param`",
        Rule::slack | Rule::kw_slack => "`slack`",
        Rule::clause => "a clause",
        Rule::EOI => "the end of the file",
        _ => return None,
    })
}

fn syntax_error(e: &pest::error::Error<Rule>, text: &str, file: FileId) -> Box<Diagnostic> {
    let at = match e.location {
        pest::error::InputLocation::Pos(p) => p,
        pest::error::InputLocation::Span((s, _)) => s,
    };
    let mut words: Vec<&str> = match &e.variant {
        pest::error::ErrorVariant::ParsingError { positives, .. } => {
            positives.iter().filter_map(|r| expected(*r)).collect()
        }
        pest::error::ErrorVariant::CustomError { .. } => Vec::new(),
    };
    words.sort_unstable();
    words.dedup();
    let wanted = match words.as_slice() {
        [] => "something else".to_string(),
        [one] => one.to_string(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    };
    let (found, len) = token_at(text, at);
    // A missing `;` belongs after the previous token, as rustc shows it.
    let (at, len) =
        if words.as_slice() == ["`;`"] || (words.contains(&"`;`") && found.starts_with("`}`")) {
            (text[..at.min(text.len())].trim_end().len(), 1)
        } else {
            (at, len)
        };
    let top_level = words.contains(&"`objective` or `constraint`");
    let help = if wanted.contains("`;`") {
        "every declaration and every clause ends with `;`"
    } else if top_level {
        "a file holds `robot`, `include`, `uses`, `const`, `param`, `slack`, `objective` and `constraint` items"
    } else {
        "see docs/language.md for the syntax of each construct"
    };
    let (message, label) = if words.is_empty() {
        (
            format!("unexpected {found}"),
            "not expected here".to_string(),
        )
    } else {
        (
            format!("expected {wanted}, found {found}"),
            format!("expected {wanted} here"),
        )
    };
    Box::new(
        Diagnostic::new(Code::Syntax, file, Span::new(at, at + len), message)
            .label(label)
            .help(help),
    )
}

/// The token at `at`, for "found ...", and its length.
fn token_at(text: &str, at: usize) -> (String, usize) {
    let rest = text.get(at..).unwrap_or("");
    let Some(c) = rest.chars().next() else {
        return ("the end of the file".into(), 0);
    };
    if c.is_alphanumeric() || c == '_' {
        let word: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '.')
            .collect();
        let len = word.len();
        return (format!("`{word}`"), len);
    }
    if c.is_control() {
        // A tab or a NUL would show as blank space between the backquotes.
        return (
            format!("the control character {}", c.escape_unicode()),
            c.len_utf8(),
        );
    }
    (format!("`{c}`"), c.len_utf8())
}
