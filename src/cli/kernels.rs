//! `sphstab kernels`: one row per kernel and dimension with its exact constants.

use serde::Serialize;

use super::args::TableFormat;
use super::{CliError, to_json};
use crate::kernel::{Kernel, KernelName};
use crate::poly::RealPoint;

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

/// One kernel in one dimension, as reported (JSON keys are a contract).
#[derive(Debug, Clone, Serialize)]
pub struct KernelSummary {
    /// CLI name.
    pub name: String,
    /// Dimension.
    pub dim: usize,
    /// Support radius in units of h.
    pub support: f64,
    /// Exact normalisation, e.g. "10/(7π)".
    pub normalisation: String,
    /// The same in LaTeX.
    pub normalisation_latex: String,
    /// The normalisation in f64.
    pub normalisation_f64: f64,
    /// q where |W'| is largest.
    pub q_max_gradient: f64,
    /// The same, exactly, when rational (e.g. "2/3"); null otherwise.
    pub q_max_gradient_exact: Option<String>,
    /// max |W'| (h = 1).
    pub max_gradient: f64,
    /// W(0) (h = 1).
    pub w0: f64,
    /// Open q-intervals where W'' > 0, as [lo, hi] pairs.
    pub positive_curvature: Vec<[f64; 2]>,
    /// The same intervals with exact ends where rational, e.g. "(2/3, 2)".
    pub positive_curvature_exact: Vec<String>,
}

impl KernelSummary {
    /// Summarises one kernel.
    pub fn of(k: &Kernel) -> Self {
        let q = k.q_max_gradient();
        let pos = k.positive_curvature();
        KernelSummary {
            name: k.name().to_string(),
            dim: k.dim(),
            support: k.support(),
            normalisation: k.normalisation().to_string(),
            normalisation_latex: k.normalisation().to_latex(),
            normalisation_f64: k.normalisation_f64(),
            q_max_gradient: q.value(),
            q_max_gradient_exact: q.as_exact().map(ToString::to_string),
            max_gradient: k.dw(q.value()).abs(),
            w0: k.w0(),
            positive_curvature: pos.iter().map(|(a, b)| [a.value(), b.value()]).collect(),
            positive_curvature_exact: pos.iter().map(|(a, b)| interval(a, b)).collect(),
        }
    }
}

fn interval(a: &RealPoint, b: &RealPoint) -> String {
    format!("({}, {})", short(a), short(b))
}

/// Exact form when rational, else 6 significant digits (for tables).
fn short(p: &RealPoint) -> String {
    p.as_exact()
        .map_or_else(|| format!("{:.6}", p.value()), ToString::to_string)
}

/// Summaries of every kernel in the given dimensions.
pub fn summaries(dims: &[usize]) -> Vec<KernelSummary> {
    dims.iter()
        .flat_map(|&d| {
            KernelName::ALL
                .iter()
                .map(move |&n| KernelSummary::of(&Kernel::new(n, d).expect("dimension 1..=3")))
        })
        .collect()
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
