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

/// `--hourglass`, `--constitutive` and `--poisson-ratio` of `--scheme total-lagrangian`.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct TotalLagrangianArgs {
    /// Ganzenmüller's (2015) hourglass coefficient C in [0, 100] with --scheme
    /// total-lagrangian: the penalty on the error F_i X_ij − x_ij of the linear prediction of
    /// each neighbour's position (0, the default, means no control).
    #[arg(long, value_name = "C", value_parser = hourglass)]
    pub hourglass: Option<f64>,
    /// The law of --scheme total-lagrangian: saint-venant-kirchhoff (P = F S, S = λ tr(E) I +
    /// 2μ E; alias svk) or hooke (P = λ tr(ε) I + 2μ ε, small strain).
    #[arg(long, value_enum)]
    pub constitutive: Option<crate::scheme::total_lagrangian::Constitutive>,
    /// Poisson's ratio ν in (-1, 0.5) of --scheme total-lagrangian's solid (default 0.25; the
    /// P-wave modulus is the unit of stress, a 1D bar's is E).
    #[arg(long, value_name = "NU", value_parser = poisson_ratio)]
    pub poisson_ratio: Option<f64>,
}

impl TotalLagrangianArgs {
    /// The analysis parameters, or the one-line refusal of these flags without `--scheme
    /// total-lagrangian`.
    pub fn choice(
        &self,
        scheme: crate::scheme::shape::ShapeScheme,
    ) -> Result<crate::stability::total_lagrangian::TotalLagrangianChoice, CliError> {
        use crate::scheme::shape::ShapeScheme;
        let given = [
            (self.hourglass.is_some(), "--hourglass"),
            (self.constitutive.is_some(), "--constitutive"),
            (self.poisson_ratio.is_some(), "--poisson-ratio"),
        ];
        if scheme != ShapeScheme::TotalLagrangian
            && let Some((_, flag)) = given.iter().find(|g| g.0)
        {
            return Err(CliError::BadInput(format!(
                "{flag} applies to --scheme total-lagrangian (the scheme is {scheme})"
            )));
        }
        let d = crate::stability::total_lagrangian::TotalLagrangianChoice::default();
        Ok(crate::stability::total_lagrangian::TotalLagrangianChoice {
            law: self.constitutive.unwrap_or(d.law),
            poisson_ratio: self.poisson_ratio.unwrap_or(d.poisson_ratio),
            hourglass: self.hourglass.unwrap_or(d.hourglass),
        })
    }
}
