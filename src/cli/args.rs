//! Value parsers and enums shared by several subcommands.

use clap::ValueEnum;

use crate::kernel::KernelName;

/// Parses a kernel name, listing the valid ones on failure.
pub fn kernel_name(s: &str) -> Result<KernelName, String> {
    s.parse()
        .map_err(|e: crate::kernel::KernelError| e.to_string())
}

/// Parses a finite, non-negative number (a spacing or a q).
pub fn non_negative(s: &str) -> Result<f64, String> {
    let x: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number (expected a finite number >= 0)"))?;
    if !x.is_finite() || x < 0.0 {
        return Err(format!(
            "{s} is out of range (expected a finite number >= 0)"
        ));
    }
    Ok(x)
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
