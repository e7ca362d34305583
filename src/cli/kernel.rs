//! `sphstab kernel NAME`: the exact pieces of W, W', W'' of one kernel, or their values at one q.

use super::args::{FormulaFormat, kernel_file, kernel_name, non_negative};
use super::{CliError, to_json};
use crate::kernel::analysis::BreakKind;
use crate::kernel::{Kernel, KernelName};
use crate::kernel_report::{KernelPieces, KernelValues};

/// Show one kernel's exact pieces of W, W', W'' (or their values at one q).
///
/// W(q) = σ_d f(q) with h = 1; each piece is printed as an exact polynomial in q on [a, b), and W
/// is zero past the support. For the Gaussian the pieces are the polynomial prefactors of
/// exp(-q²). With --at Q the f64 values W(Q), W'(Q), W''(Q) are printed instead. Also reported,
/// exactly: the continuity C^m of f at the origin (of W(|x|), so odd derivatives must vanish),
/// at each breakpoint and at the support (the largest m with derivatives 0..m equal on both
/// sides; JSON `continuity`), and its sign (JSON `nonnegative`, `negative_on`: the open
/// intervals where f < 0, ends exact roots where rational). With --kernel-file FILE.toml instead
/// of NAME, the same for a kernel of one's own (docs/guide.md, "Your own kernels").
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Kernel name: cubic-spline, quartic-spline, quintic-spline, wendland-c2, wendland-c4,
    /// wendland-c6, gaussian; also wendland-c8 and wendland:L,K, the Wendland function ψ_{L,K}
    /// (L, K >= 1, L + 2K <= 15), computed exactly by its recursion; or a --kernel-file's name.
    #[arg(value_parser = kernel_name, required_unless_present = "kernel_file")]
    pub name: Option<KernelName>,
    /// A kernel file FILE.toml instead of --kernel (docs/guide.md, "Your own kernels"): f(q) as
    /// pieces with exact rational coefficients, normalised exactly; its `name` then names it.
    #[arg(long, value_name = "FILE.toml", value_parser = kernel_file, conflicts_with = "name")]
    pub kernel_file: Option<KernelName>,
    /// Dimension (1, 2 or 3).
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=3))]
    pub dim: u8,
    /// Output format.
    #[arg(long, value_enum, default_value_t = FormulaFormat::Text)]
    pub format: FormulaFormat,
    /// Evaluate at this q = r/h (finite, >= 0) instead of printing the pieces.
    #[arg(long, value_name = "Q", value_parser = non_negative, allow_hyphen_values = true)]
    pub at: Option<f64>,
}

const LABELS: [&str; 3] = ["W", "W'", "W''"];

/// Runs `sphstab kernel`.
pub fn run(a: &Args) -> Result<(), CliError> {
    let name = a
        .name
        .or(a.kernel_file)
        .expect("clap requires NAME or --kernel-file");
    let k = Kernel::new(name, usize::from(a.dim))?;
    let out = match a.at {
        Some(q) => values(&k, q, a.format),
        None => pieces(&k, a.format),
    };
    println!("{out}");
    Ok(())
}

fn values(k: &Kernel, q: f64, format: FormulaFormat) -> String {
    let v = KernelValues::at(k, q);
    match format {
        FormulaFormat::Json => to_json(&v),
        FormulaFormat::Text => format!(
            "{} ({}D) at q = {q}: W = {:e}, W' = {:e}, W'' = {:e}",
            v.name, v.dim, v.w, v.dw, v.d2w
        ),
        FormulaFormat::Latex => format!(
            "W({q}) = {:e},\\quad W'({q}) = {:e},\\quad W''({q}) = {:e}",
            v.w, v.dw, v.d2w
        ),
    }
}

fn pieces(k: &Kernel, format: FormulaFormat) -> String {
    let envelope = k.is_gaussian().then_some("exp(-q^2)");
    match format {
        FormulaFormat::Json => to_json(&KernelPieces::of(k)),
        FormulaFormat::Text => {
            let env = envelope.map_or(String::new(), |e| format!(" {e} ×"));
            let mut out = format!(
                "{} in {}D, h = 1: W(q) = σ f(q), f(q) = {}\nσ = {} ≈ {:.16}, support q < {}, zero beyond\n",
                k.name(),
                k.dim(),
                k.name().shape_formula(k.dim()),
                k.normalisation(),
                k.normalisation_f64(),
                k.support()
            );
            out += &properties(k);
            for (d, label) in LABELS.iter().enumerate() {
                out += &format!(
                    "\n{label}(q) = {} ×{env}\n{}\n",
                    k.normalisation(),
                    k.exact(d).to_text("q")
                );
            }
            out.trim_end().to_string()
        }
        FormulaFormat::Latex => {
            let env = envelope.map_or(String::new(), |_| " e^{-q^2}".to_string());
            LABELS
                .iter()
                .enumerate()
                .map(|(d, tex)| {
                    format!(
                        "{tex}(q) = {}{env} {}",
                        k.normalisation().to_latex(),
                        k.exact(d).to_latex("q")
                    )
                })
                .collect::<Vec<_>>()
                .join("\n")
        }
    }
}

/// The continuity and sign lines of the text report.
fn properties(k: &Kernel) -> String {
    let breaks: Vec<String> = k
        .continuity()
        .iter()
        .map(|b| {
            let kind = match b.kind {
                BreakKind::Origin => " (origin, W(|x|))",
                BreakKind::Interior => "",
                BreakKind::Support => " (support)",
            };
            format!("q = {}{kind}: {}", b.q, b.continuity.label())
        })
        .collect();
    let sign = k.sign();
    let support = k.name().support();
    let sign = if sign.nonnegative {
        format!("f >= 0 on [0, {support}]")
    } else {
        let on: Vec<String> = KernelPieces::of(k).negative_on_exact;
        format!(
            "f < 0 on {} (f >= 0 elsewhere in [0, {support}])",
            on.join(" ∪ ")
        )
    };
    format!(
        "continuity: {}
sign: {sign}
",
        breaks.join("; ")
    )
}
