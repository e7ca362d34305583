//! Reports of the kernels (their JSON keys are a contract of `sphstab kernels` and
//! `sphstab kernel`): a summary of each kernel and dimension with its exact constants, the
//! exact pieces of W, W', W'', and their values at one q.

use serde::Serialize;

use crate::kernel::analysis::BreakRow;
use crate::kernel::{Kernel, KernelName};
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

/// One exact piece on [from, to).
#[derive(Debug, Clone, Serialize)]
pub struct Piece {
    /// Lower end (exact).
    pub from: String,
    /// Upper end (exact).
    pub to: String,
    /// The polynomial in q, as text.
    pub text: String,
    /// The same in LaTeX.
    pub latex: String,
}

/// Values at one q (JSON keys `w`, `dw`, `d2w` are a contract).
#[derive(Debug, Clone, Serialize)]
pub struct KernelValues {
    /// Kernel name.
    pub name: String,
    /// Dimension.
    pub dim: usize,
    /// q = r/h.
    pub q: f64,
    /// W(q).
    pub w: f64,
    /// W'(q).
    pub dw: f64,
    /// W''(q).
    pub d2w: f64,
}

/// The exact pieces (JSON).
#[derive(Debug, Clone, Serialize)]
pub struct KernelPieces {
    /// Kernel name.
    pub name: String,
    /// Dimension.
    pub dim: usize,
    /// Support radius (units of h).
    pub support: f64,
    /// Exact normalisation σ_d.
    pub normalisation: String,
    /// The same in LaTeX.
    pub normalisation_latex: String,
    /// σ_d in f64.
    pub normalisation_f64: f64,
    /// "exp(-q^2)" for the Gaussian (the pieces are its prefactors), else null.
    pub envelope: Option<&'static str>,
    /// The pieces of W, W', W''.
    pub pieces: PiecesByOrder,
    /// The kernel file it was read from (null for a built-in kernel).
    pub file: Option<String>,
    /// The continuity of f at the origin (as W(|x|)), each breakpoint and the support.
    pub continuity: Vec<BreakRow>,
    /// True when f >= 0 on [0, support].
    pub nonnegative: bool,
    /// Open q-intervals where f < 0, as [lo, hi] pairs.
    pub negative_on: Vec<[f64; 2]>,
    /// The same with exact ends where rational, e.g. "(3/2, 2)".
    pub negative_on_exact: Vec<String>,
}

/// The pieces of each derivative order.
#[derive(Debug, Clone, Serialize)]
pub struct PiecesByOrder {
    /// W.
    pub w: Vec<Piece>,
    /// W'.
    pub dw: Vec<Piece>,
    /// W''.
    pub d2w: Vec<Piece>,
}

impl KernelValues {
    /// W(q), W'(q), W''(q) of `k` (h = 1).
    pub fn at(k: &Kernel, q: f64) -> KernelValues {
        KernelValues {
            name: k.name().to_string(),
            dim: k.dim(),
            q,
            w: k.w(q),
            dw: k.dw(q),
            d2w: k.d2w(q),
        }
    }
}

impl KernelPieces {
    /// The exact pieces of `k`.
    pub fn of(k: &Kernel) -> KernelPieces {
        let order = |d: usize| {
            k.exact(d)
                .pieces()
                .map(|pc| Piece {
                    from: pc.lo.to_string(),
                    to: pc.hi.to_string(),
                    text: pc.poly.to_text("q"),
                    latex: pc.poly.to_latex("q"),
                })
                .collect()
        };
        let sign = k.sign();
        let file = k.name().file_definition().map(|def| def.file.clone());
        KernelPieces {
            name: k.name().to_string(),
            dim: k.dim(),
            support: k.support(),
            normalisation: k.normalisation().to_string(),
            normalisation_latex: k.normalisation().to_latex(),
            normalisation_f64: k.normalisation_f64(),
            envelope: k.is_gaussian().then_some("exp(-q^2)"),
            pieces: PiecesByOrder {
                w: order(0),
                dw: order(1),
                d2w: order(2),
            },
            file,
            continuity: k.continuity().iter().map(BreakRow::of).collect(),
            nonnegative: sign.nonnegative,
            negative_on: sign
                .negative
                .iter()
                .map(|(a, b)| [a.value(), b.value()])
                .collect(),
            negative_on_exact: sign.negative.iter().map(|(a, b)| interval(a, b)).collect(),
        }
    }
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
