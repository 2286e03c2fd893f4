//! Rendering diagnostics: rustc-like text through miette, or JSON.

use super::diagnostic::{Diagnostic, Severity, Sources};
use miette::{GraphicalReportHandler, GraphicalTheme, LabeledSpan, NamedSource};
use serde_json::{Value, json};
use std::fmt;

/// One diagnostic as miette sees it.
struct Report<'a> {
    d: &'a Diagnostic,
    source: NamedSource<String>,
    labels: Vec<LabeledSpan>,
    help: Option<String>,
}

impl fmt::Debug for Report<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.d.message)
    }
}

impl fmt::Display for Report<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.d.message)
    }
}

impl std::error::Error for Report<'_> {}

impl miette::Diagnostic for Report<'_> {
    fn code<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        Some(Box::new(self.d.code.as_str()))
    }

    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.d.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        })
    }

    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.help
            .as_ref()
            .map(|h| Box::new(h) as Box<dyn fmt::Display>)
    }

    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        Some(&self.source)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        Some(Box::new(self.labels.iter().cloned()))
    }
}

fn labeled(text: &str, start: usize, end: usize, len: usize, primary: bool) -> LabeledSpan {
    let start = start.min(len);
    let end = end.clamp(start, len);
    let label = (!text.is_empty()).then(|| text.to_string());
    if primary {
        LabeledSpan::new_primary_with_span(label, (start, end - start))
    } else {
        LabeledSpan::new_with_span(label, (start, end - start))
    }
}

/// The diagnostics as rustc-like text. `color` adds ANSI colours; `width` is
/// the terminal width.
pub fn human(diagnostics: &[Diagnostic], sources: &Sources, color: bool, width: usize) -> String {
    let theme = if color {
        GraphicalTheme::unicode()
    } else {
        GraphicalTheme::unicode_nocolor()
    };
    let handler = GraphicalReportHandler::new_themed(theme)
        .with_width(width)
        .with_links(false);
    let mut out = String::new();
    for d in diagnostics {
        let file = sources.get(d.primary.file);
        let (path, text) = file.map_or(("<unknown>".into(), String::new()), |f| {
            (f.path.display().to_string(), f.text.clone())
        });
        let len = text.len();
        let mut labels = vec![labeled(
            &d.primary.text,
            d.primary.span.start,
            d.primary.span.end,
            len,
            true,
        )];
        let mut elsewhere = Vec::new();
        for l in &d.secondary {
            if l.file == d.primary.file {
                labels.push(labeled(&l.text, l.span.start, l.span.end, len, false));
            } else {
                let (line, col) = sources.line_column(l.file, l.span.start);
                elsewhere.push(format!(
                    "{} at {}:{line}:{col}",
                    l.text,
                    sources.path(l.file).display()
                ));
            }
        }
        let help = match (&d.help, elsewhere.is_empty()) {
            (h, true) => h.clone(),
            (Some(h), false) => Some(format!("{h}\n{}", elsewhere.join("\n"))),
            (None, false) => Some(elsewhere.join("\n")),
        };
        let report = Report {
            d,
            source: NamedSource::new(path, text),
            labels,
            help,
        };
        // Rendering into a String cannot fail.
        let _ = handler.render_report(&mut out, &report);
    }
    out
}

/// The diagnostics as `{"diagnostics": [...]}`: code, severity, message, file,
/// 1-based line and column (characters) of the start and end, help, labels.
pub fn json(diagnostics: &[Diagnostic], sources: &Sources) -> Value {
    let place = |file, span: super::ast::Span| {
        let (line, column) = sources.line_column(file, span.start);
        let (end_line, end_column) = sources.line_column(file, span.end);
        (line, column, end_line, end_column)
    };
    let items: Vec<Value> = diagnostics
        .iter()
        .map(|d| {
            let (line, column, end_line, end_column) = place(d.primary.file, d.primary.span);
            let labels: Vec<Value> = std::iter::once(&d.primary)
                .chain(&d.secondary)
                .map(|l| {
                    let (line, column, end_line, end_column) = place(l.file, l.span);
                    json!({
                        "file": sources.path(l.file).display().to_string(),
                        "line": line, "column": column,
                        "end_line": end_line, "end_column": end_column,
                        "text": l.text,
                    })
                })
                .collect();
            json!({
                "code": d.code.as_str(),
                "severity": d.severity.as_str(),
                "message": d.message,
                "file": sources.path(d.primary.file).display().to_string(),
                "line": line, "column": column,
                "end_line": end_line, "end_column": end_column,
                "help": d.help,
                "labels": labels,
            })
        })
        .collect();
    json!({ "diagnostics": items })
}
