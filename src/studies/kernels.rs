//! The kernel table (`sphstab kernels`: every kernel's exact constants) and the check that
//! every kernel is normalised.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::{Artifacts, Check, Study, StudyError, StudyOptions, json};
use crate::io::write_atomic;
use crate::kernel::{Kernel, KernelName};
use crate::plot::{kernels::KernelFigure, save};
use crate::poly::RealPoint;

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

/// The kernels study's data: every kernel's summary in 1D, 2D and 3D.
#[derive(Clone, Debug)]
pub struct KernelsData {
    /// One row per kernel and dimension.
    pub rows: Vec<KernelSummary>,
}

/// Every kernel's constants in 1D/2D/3D and its normalisation ([`normalisation_checks`]).
/// Quick mode changes nothing (the study takes well under a second).
pub fn kernels(_opts: &StudyOptions) -> Result<Study<KernelsData>, StudyError> {
    Ok(Study {
        data: KernelsData {
            rows: summaries(&[1, 2, 3]),
        },
        checks: normalisation_checks(),
    })
}

impl Artifacts for KernelsData {
    /// kernels.png/.svg (the 1D kernels and derivatives), kernel_table.md and .json.
    fn write(&self, out: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let mut written = save(&KernelFigure::one_d(), &out.join("kernels"))?;
        let md = out.join("kernel_table.md");
        write_atomic(
            &md,
            format!(
                "# Kernels (h = 1)\n\nGenerated by `sphstab reproduce`.\n\n{}",
                table(&self.rows)
            )
            .as_bytes(),
        )?;
        let p_json = out.join("kernel_table.json");
        write_atomic(&p_json, json(&self.rows).as_bytes())?;
        written.extend([md, p_json]);
        Ok(written)
    }
}

/// `∫ W dV` of every kernel in 1D/2D/3D by composite Simpson on `[0, R]` with 6000
/// intervals, whose nodes fall on every breakpoint (multiples of h/2): exact for the cubic
/// pieces, ~1e-14 for the quintic ones. The compact kernels integrate to 1; the Gaussian,
/// normalised untruncated, to 1 minus its tail beyond 3h: erfc(3) in 1D, e⁻⁹ in 2D,
/// erfc(3) + 6e⁻⁹/√π in 3D (erfc(3) = 2.209049699858544e-5, Abramowitz & Stegun table 7.1).
pub fn normalisation_checks() -> Vec<Check> {
    const ERFC_3: f64 = 2.209049699858544e-5;
    let e9 = (-9.0f64).exp();
    let integral = |k: &Kernel| {
        let (d, r) = (k.dim() as i32, k.support());
        let sphere = [2.0, std::f64::consts::TAU, 2.0 * std::f64::consts::TAU][d as usize - 1];
        let n = 6000;
        let step = r / n as f64;
        let f = |q: f64| k.w(q) * sphere * q.powi(d - 1);
        let inner: f64 = (1..n)
            .map(|i| f(i as f64 * step) * if i % 2 == 1 { 4.0 } else { 2.0 })
            .sum();
        // The truncated Gaussian jumps to 0 at R: its end value is the left limit.
        (f(0.0) + inner + f(r * (1.0 - f64::EPSILON))) * step / 3.0
    };
    let mut checks = Vec::new();
    for dim in 1..=3 {
        let worst = KernelName::ALL
            .iter()
            .filter(|&&n| n != KernelName::Gaussian)
            .map(|&n| (integral(&Kernel::new(n, dim).expect("1..=3")) - 1.0).abs())
            .fold(0.0, f64::max);
        checks.push(Check::at_most(
            format!("every compact kernel integrates to 1 in {dim}D (max |∫W dV − 1|)"),
            worst,
            1e-12,
        ));
        let tail = [ERFC_3, e9, ERFC_3 + 6.0 * e9 / std::f64::consts::PI.sqrt()][dim - 1];
        checks.push(Check::absolute(
            format!("the Gaussian truncated at 3h integrates to 1 − its tail in {dim}D"),
            1.0 - tail,
            integral(&Kernel::new(KernelName::Gaussian, dim).expect("1..=3")),
            1e-12,
        ));
    }
    checks
}
