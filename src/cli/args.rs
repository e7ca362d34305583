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

/// `--smoothing` and `--eta` of the analysis commands.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct SmoothingArgs {
    /// How h is set: fixed (one h) or grad-h (h_i = η (m_i/ρ_i)^{1/d} solved with the
    /// summation density, and the Ω correction in the momentum equation; Springel &
    /// Hernquist 2002, Price 2012). With grad-h the lattice's h is its own, with η = (ρ0/m)^{1/d}
    /// reported, and the analysis is linearised (summation density, scheme sph).
    #[arg(long, value_enum, default_value_t = crate::scheme::grad_h::Smoothing::Fixed)]
    pub smoothing: crate::scheme::grad_h::Smoothing,
    /// grad-h's η in [0.5, 4] (default 1.2 with --smoothing grad-h and no --spacing): sets the
    /// lattice spacing, h ≈ η Δx, instead of --spacing.
    #[arg(long, value_name = "ETA", value_parser = eta)]
    pub eta: Option<f64>,
}
