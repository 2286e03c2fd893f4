//! `vfc fmt`: the canonical layout of a `.vf` file.
//!
//! The formatter works on the token stream, comments included, so it never
//! loses anything: one item or clause per line, fixture bodies indented by four
//! spaces, single spaces between tokens except around `/` in units, after a
//! sign written against its operand (`-x`), after `(` and `[` and before `,`,
//! `;`, `:`, `)` and `]`. Blank lines between items are
//! kept (at most one), a block written on one line and laid out on several
//! is followed by one, and line breaks inside a long clause are kept as
//! continuation lines. Formatting a formatted file changes nothing.

use super::diagnostic::{Diagnostic, FileId};
use super::parse::{Rule, VfParser, parse};
use pest::Parser as _;

struct Token<'a> {
    rule: Rule,
    text: &'a str,
    start: usize,
    end: usize,
}

/// The canonical layout of `text`; a file with a syntax error is refused with
/// its diagnostic.
pub fn format(text: &str) -> Result<String, Box<Diagnostic>> {
    parse(text, FileId(0))?;
    let tokens: Vec<Token<'_>> = match VfParser::parse(Rule::tokens, text) {
        Ok(mut pairs) => pairs
            .next()
            .map(|p| p.into_inner())
            .into_iter()
            .flatten()
            .filter(|p| p.as_rule() != Rule::EOI)
            .map(|p| Token {
                rule: p.as_rule(),
                text: p.as_str(),
                start: p.as_span().start(),
                end: p.as_span().end(),
            })
            .collect(),
        // Every valid file is a token sequence; this only guards the grammar.
        Err(_) => return Ok(text.to_string()),
    };
    // A `/` inside a unit (`mm/N`, `rad/(N m)`) is written tight, a division
    // (`gap / 2`) spaced.
    let unit_slash: Vec<bool> = (0..tokens.len())
        .map(|i| {
            let at = |k: usize| tokens.get(k).map(|t| (t.rule, t.text));
            tokens[i].text == "/"
                && match at(i + 1) {
                    Some((Rule::unit_name, _)) => true,
                    Some((_, "(")) => matches!(at(i + 2), Some((Rule::unit_name, _))),
                    _ => false,
                }
        })
        .collect();
    let mut out = String::new();
    let mut depth = 0usize;
    let mut line_start = true;
    let mut in_clause = false;
    // Just after the `}` of a top-level block that was written on one line
    // and laid out on several here: the next item starts after a blank line
    // (blocks written one under the other stay grouped as written).
    let mut after_block = false;
    let mut block_start = 0;
    for (i, t) in tokens.iter().enumerate() {
        let prev = i.checked_sub(1).map(|p| &tokens[p]);
        let gap = prev.map_or("", |p| &text[p.end..t.start]);
        let breaks = gap.matches('\n').count();
        if t.text == "}" {
            depth = depth.saturating_sub(1);
            if !line_start && prev.is_none_or(|p| p.text != "{") {
                out.push('\n');
                line_start = true;
            }
        }
        // A comment after a clause on the same line stays there.
        let trailing = t.rule == Rule::line_comment && breaks == 0 && prev.is_some();
        if trailing && line_start && out.ends_with('\n') {
            out.pop();
            line_start = false;
        }
        if trailing {
            out.push(' ');
        } else if line_start {
            if (breaks >= 2 || after_block)
                && !out.is_empty()
                && !(t.text == "}" && prev.is_some_and(|p| p.text == "{"))
            {
                out.push('\n');
            }
            indent(&mut out, depth + usize::from(in_clause));
        } else if breaks >= 1 && in_clause && !tight_before(t.text) {
            out.push('\n');
            indent(&mut out, depth + 1);
        } else if !tight(prev, t, gap, unit_slash[i], i > 0 && unit_slash[i - 1]) {
            out.push(' ');
        }
        after_block &= trailing;
        out.push_str(if t.rule == Rule::line_comment {
            t.text.trim_end()
        } else {
            t.text
        });
        line_start = false;
        match t.text {
            ";" | "}" => {
                in_clause = false;
                after_block = t.text == "}"
                    && depth == 0
                    && prev.is_some_and(|p| p.text != "{")
                    && !text[block_start..t.start].contains('\n');
                newline(&mut out, &mut line_start);
            }
            "{" => {
                if depth == 0 {
                    block_start = t.start;
                }
                depth += 1;
                in_clause = false;
                if tokens.get(i + 1).is_none_or(|n| n.text != "}") {
                    newline(&mut out, &mut line_start);
                }
            }
            _ if t.rule == Rule::line_comment => newline(&mut out, &mut line_start),
            _ if t.rule == Rule::block_comment => {
                let next_gap = tokens.get(i + 1).map_or("", |n| &text[t.end..n.start]);
                if next_gap.contains('\n') {
                    newline(&mut out, &mut line_start);
                }
            }
            _ => in_clause = true,
        }
    }
    if !line_start {
        out.push('\n');
    }
    Ok(out)
}

fn newline(out: &mut String, line_start: &mut bool) {
    out.push('\n');
    *line_start = true;
}

fn indent(out: &mut String, depth: usize) {
    out.extend(std::iter::repeat_n("    ", depth));
}

/// Tokens that never take a space before them.
fn tight_before(t: &str) -> bool {
    matches!(t, "," | ";" | ")" | "]" | ":")
}

/// Whether `t` follows `prev` without a space. A sign written against what
/// follows stays there: `lower -x` is two arguments, `a - x` a difference.
fn tight(
    prev: Option<&Token<'_>>,
    t: &Token<'_>,
    gap: &str,
    t_unit_slash: bool,
    prev_unit_slash: bool,
) -> bool {
    let Some(p) = prev else { return true };
    if p.text == "{" && t.text == "}" {
        return false;
    }
    tight_before(t.text)
        || matches!(p.text, "(" | "[")
        || t_unit_slash
        || prev_unit_slash
        || (p.text == "-" && gap.is_empty())
        || (t.text == "[" && gap.is_empty())
}
