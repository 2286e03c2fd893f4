//! The `.vf` fixture language: grammar, syntax tree, checker, compiler to
//! fixtures, and diagnostics. `docs/language.md` describes the language.
//!
//! ```
//! use vfc::dsl::check::{check_source, CheckOptions};
//!
//! let text = "uses frame tip;\n\
//!             constraint table { plane tip normal (0, 0, 1) through (0, 0, 2 cm); }";
//! let checked = check_source("table.vf", text, &CheckOptions::default());
//! assert!(checked.diagnostics.is_empty());
//! assert_eq!(checked.program.fixtures[0].kind.name, "plane");
//! ```

pub mod ast;
pub mod check;
pub mod codes;
pub mod diagnostic;
pub mod format;
pub mod formula;
pub mod kinds;
pub mod manifest;
pub mod parse;
pub mod program;
pub mod render;
pub mod units;
pub mod value;
