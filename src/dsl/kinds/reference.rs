//! The per-kind sections of `docs/language.md`, written from the kinds table so
//! that the reference cannot drift from what the checker accepts. A test
//! compares the file with [`markdown`]; `VFC_BLESS=1 cargo test -p vfc --test it
//! docs` rewrites it.

use super::{Default, Kind, all};

/// The line before the generated sections in `docs/language.md`.
pub const BEGIN: &str = "<!-- BEGIN kinds: written from src/dsl/kinds by `VFC_BLESS=1 cargo test -p vfc --test it docs`; do not edit -->";
/// The line after them.
pub const END: &str = "<!-- END kinds -->";

/// One section per kind, objectives first: the heading with the kind's roles,
/// its summary, an example and the parameter table.
pub fn markdown() -> String {
    all().map(section).collect::<Vec<_>>().join("\n")
}

fn section(kind: &Kind) -> String {
    let roles: Vec<_> = kind.roles.iter().map(|r| r.keyword()).collect();
    let (what, example) = kind
        .summary
        .split_once(": `")
        .map_or((kind.summary, ""), |(w, e)| (w, e.trim_end_matches('`')));
    let mut first = what.chars();
    let sentence = first
        .next()
        .map_or(String::new(), |c| c.to_uppercase().chain(first).collect());
    let mut out = format!(
        "### `{}` ({})\n\n{sentence}.\n\n```vf\n{} {} {{ {example} }}\n```\n\n",
        kind.name,
        roles.join(" or "),
        roles[0],
        kind.name,
    );
    out += "| parameter | takes | default | meaning |\n|---|---|---|---|\n";
    for p in kind.params {
        let positional = if kind.positional.contains(&p.name) {
            " (positional)"
        } else {
            ""
        };
        out += &format!(
            "| `{}`{positional} | {} | {} | {} |\n",
            p.name,
            p.ty.describe(),
            default(&p.default),
            p.doc
        );
    }
    out
}

fn default(d: &Default) -> String {
    match d {
        Default::Required => "required".into(),
        Default::Optional => "none".into(),
        Default::Number(x) => format!("`{x}`"),
        Default::Vec3([a, b, c]) => format!("`({a}, {b}, {c})`"),
        Default::Word(w) => format!("`{w}`"),
        Default::Words(w) => format!("`{}`", w.join(", ")),
    }
}
