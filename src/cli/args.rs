//! The output formats shared by several subcommands; the value parsers and the cross-flag
//! checks are the library's ([`crate::limits`]), re-exported here for the subcommands' clap
//! attributes.

use clap::ValueEnum;

use super::CliError;
pub use crate::limits::*;

impl From<LimitError> for CliError {
    fn from(e: LimitError) -> Self {
        CliError::BadInput(e.0)
    }
}

/// Output of list-like reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TableFormat {
    /// Aligned plain-text table (Markdown-compatible).
    Table,
    /// JSON array of objects.
    Json,
}

/// Output of formula-like reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormulaFormat {
    /// Plain text.
    Text,
    /// LaTeX.
    Latex,
    /// JSON object.
    Json,
}
