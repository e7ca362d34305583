//! `sphstab kernels`: one row per kernel and dimension with its exact constants.

use super::args::TableFormat;
use super::{CliError, to_json};
pub use crate::kernel_report::{KernelSummary, summaries};

/// List every kernel: support, exact normalisation, inflection point, W(0).
///
/// With h = 1: the support radius R, the normalisation σ_d (exact, and in f64), the spacing q*
/// where |W'| is largest (the inflection point of W, past which the seed's pair force decays as
/// particles separate), W(0), and the q-intervals where W'' > 0 (tension unstable by the seed's
/// criterion W''·σ > 0).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Dimension (1, 2 or 3); every dimension when omitted.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=3))]
    pub dim: Option<u8>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = TableFormat::Table)]
    pub format: TableFormat,
}

/// A Markdown table of summaries (readable as plain text too).
pub fn table(rows: &[KernelSummary]) -> String {
    let head = [
        "kernel",
        "dim",
        "support",
        "σ_d",
        "σ_d (f64)",
        "q* = argmax|W'|",
        "max|W'|",
        "W(0)",
        "W'' > 0 on",
    ];
    let cells: Vec<[String; 9]> = rows
        .iter()
        .map(|r| {
            [
                r.name.clone(),
                r.dim.to_string(),
                format!("{}", r.support),
                r.normalisation.clone(),
                format!("{:.10}", r.normalisation_f64),
                r.q_max_gradient_exact
                    .clone()
                    .unwrap_or_else(|| format!("{:.10}", r.q_max_gradient)),
                format!("{:.6}", r.max_gradient),
                format!("{:.6}", r.w0),
                r.positive_curvature_exact.join(" ∪ "),
            ]
        })
        .collect();
    let width = |i: usize| {
        cells
            .iter()
            .map(|c| c[i].chars().count())
            .chain([head[i].chars().count()])
            .max()
            .unwrap_or(0)
    };
    let widths: Vec<usize> = (0..head.len()).map(width).collect();
    let line = |c: &[String]| {
        let padded: Vec<String> = c
            .iter()
            .zip(&widths)
            .map(|(s, &w)| format!("{s}{}", " ".repeat(w - s.chars().count())))
            .collect();
        format!("| {} |", padded.join(" | "))
    };
    let mut out = vec![
        line(&head.map(String::from)),
        line(&widths.iter().map(|&w| "-".repeat(w)).collect::<Vec<_>>()),
    ];
    out.extend(cells.iter().map(|c| line(c)));
    out.join("\n") + "\n"
}

/// Runs `sphstab kernels`.
pub fn run(a: &Args) -> Result<(), CliError> {
    let dims: Vec<usize> = match a.dim {
        Some(d) => vec![usize::from(d)],
        None => vec![1, 2, 3],
    };
    let rows = summaries(&dims);
    match a.format {
        TableFormat::Table => print!("{}", table(&rows)),
        TableFormat::Json => println!("{}", to_json(&rows)),
    }
    Ok(())
}
