//! Diagnostics: what is wrong, where, and what to do; rendered like rustc's
//! (miette) or as JSON for editors and CI.

use super::ast::Span;
use super::codes::Code;
use std::path::{Path, PathBuf};

/// Error or warning.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
#[non_exhaustive]
pub enum Severity {
    /// Stops the file from loading.
    Error,
    /// Worth a look; an error under `--deny warnings`.
    Warning,
}

impl Severity {
    /// `error` or `warning`.
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

/// Index of a file in a [`Sources`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct FileId(pub(crate) usize);

impl FileId {
    /// Its position in the [`Sources`] (0: the main file).
    pub fn index(self) -> usize {
        self.0
    }
}

/// A labelled span.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// Which file.
    pub file: FileId,
    /// Where.
    pub span: Span,
    /// What is there.
    pub text: String,
}

/// One finding: a stable code, a message, a primary label, more labels, a help line.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// Stable code, explained by `vfc explain`.
    pub code: Code,
    /// The code's severity.
    pub severity: Severity,
    /// One sentence saying what is wrong.
    pub message: String,
    /// The primary location and its label.
    pub primary: Label,
    /// Further locations (a first definition, the declaration of a type).
    pub secondary: Vec<Label>,
    /// What to do.
    pub help: Option<String>,
}

impl Diagnostic {
    /// A diagnostic of `code` at `span` of `file`.
    pub fn new(code: Code, file: FileId, span: Span, message: impl Into<String>) -> Self {
        Self {
            code,
            severity: code.severity(),
            message: message.into(),
            primary: Label {
                file,
                span,
                text: String::new(),
            },
            secondary: Vec::new(),
            help: None,
        }
    }

    /// Sets the primary label's text.
    pub fn label(mut self, text: impl Into<String>) -> Self {
        self.primary.text = text.into();
        self
    }

    /// Adds a secondary label.
    pub fn also(mut self, file: FileId, span: Span, text: impl Into<String>) -> Self {
        self.secondary.push(Label {
            file,
            span,
            text: text.into(),
        });
        self
    }

    /// Sets the help line.
    pub fn help(mut self, text: impl Into<String>) -> Self {
        self.help = Some(text.into());
        self
    }
}

/// One source file: its path as given and its text.
#[derive(Debug, Clone, PartialEq)]
pub struct SourceFile {
    /// The path (or a name such as `<input>`).
    pub path: PathBuf,
    /// The text.
    pub text: String,
}

/// Every file a check read, by [`FileId`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Sources {
    /// The files in the order read.
    pub files: Vec<SourceFile>,
}

impl Sources {
    /// Adds a file, returning its id.
    pub fn add(&mut self, path: impl Into<PathBuf>, text: impl Into<String>) -> FileId {
        self.files.push(SourceFile {
            path: path.into(),
            text: text.into(),
        });
        FileId(self.files.len() - 1)
    }

    /// The file `id` (an empty one for an unknown id).
    pub fn get(&self, id: FileId) -> Option<&SourceFile> {
        self.files.get(id.0)
    }

    /// The path of file `id`.
    pub fn path(&self, id: FileId) -> &Path {
        self.get(id).map_or(Path::new("<unknown>"), |f| &f.path)
    }

    /// 1-based line and column (in characters) of byte `offset` in file `id`.
    pub fn line_column(&self, id: FileId, offset: usize) -> (usize, usize) {
        let text = self.get(id).map_or("", |f| f.text.as_str());
        let offset = floor_char_boundary(text, offset);
        let before = &text[..offset];
        let line = before.matches('\n').count() + 1;
        let start = before.rfind('\n').map_or(0, |i| i + 1);
        (line, before[start..].chars().count() + 1)
    }
}

fn floor_char_boundary(text: &str, mut offset: usize) -> usize {
    offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

/// Sorts diagnostics into source order: by file as read, then by position.
pub fn sort(diagnostics: &mut [Diagnostic]) {
    diagnostics.sort_by_key(|d| (d.primary.file, d.primary.span.start, d.primary.span.end));
}
