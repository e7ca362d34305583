//! `sphstab onset`: exact spacing intervals unstable under infinitesimal tension/compression,
//! and the critical stress curves s_t(q), s_c(q).

use super::args::{Sweep, TableFormat, kernel_file, kernel_name, lattice_name, spacing_sweep};
use super::{CliError, to_json};
use crate::kernel::{Kernel, KernelName};
use crate::lattice::LatticeName;
use crate::scheme::potential::{Potential, PotentialName};
use crate::solver::output::num;
use crate::stability::chain_potential::potential_onset_report;
pub use crate::stability::onset::MAX_SHELLS;
use crate::stability::onset::{OnsetError, onset_report};

/// Onset of the tensile (and compressive) instability on the chain.
///
/// An infinitesimal stress s destabilises the chain where a mode with no pressure restoring
/// force (g(k) = 0: the zone boundary k = π, or a root of g inside the zone) has s·b(k) > 0;
/// at k = π that is s · Σ_{n odd} W''(nq) > 0 (cubic spline in tension: exactly (2/3, 2)).
/// Interval ends are exact roots of polynomials in q where rational or algebraic of that kind,
/// else isolated to 1e-15 by exact bisection. With --spacing A:B:N, also the critical stresses
/// s_t(q) = inf{s > 0 : γ > 0} and s_c(q) = sup{s < 0 : γ > 0} (null where none) on N spacings.
///
/// With --potential lennard-jones|gravity instead of --kernel: the spacing past equilibrium at
/// which a nearest-neighbour pair-potential chain starts to clump (the zone-boundary ω² of the
/// linearised chain changes sign), as `critical_spacing_ratio` of the equilibrium spacing;
/// for Lennard-Jones the inflection of the potential, (13/7)^(1/6) ≈ 1.109.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Kernel name (a polynomial kernel: not gaussian). Not with --potential.
    #[arg(long, value_parser = kernel_name, required_unless_present_any = ["potential", "kernel_file"], conflicts_with = "potential")]
    pub kernel: Option<KernelName>,
    /// A kernel file FILE.toml instead of --kernel (docs/guide.md, "Your own kernels"): f(q) as
    /// pieces with exact rational coefficients, normalised exactly; its `name` then names it.
    #[arg(long, value_name = "FILE.toml", value_parser = kernel_file, conflicts_with_all = ["kernel", "potential"])]
    pub kernel_file: Option<KernelName>,
    /// A pair-potential chain instead of a kernel.
    #[arg(long, value_enum)]
    pub potential: Option<PotentialName>,
    /// Lattice (chain only for now).
    #[arg(long, value_parser = lattice_name, default_value = "chain")]
    pub lattice: LatticeName,
    /// Spacings A:B:N for the intervals' range and the critical-stress curve (default: the
    /// intervals on (1/4, support), no curve): 0 < A < B <= 1000, A >= support/16 (16 lattice
    /// shells within the support: A >= 0.125 for a support of 2 h), N = 1..=100000. Not with
    /// --potential.
    #[arg(long, value_parser = spacing_sweep, allow_hyphen_values = true, conflicts_with = "potential")]
    pub spacing: Option<Sweep>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = TableFormat::Table)]
    pub format: TableFormat,
}

/// Runs `sphstab onset`.
pub fn run(a: &Args) -> Result<(), CliError> {
    if a.lattice != LatticeName::Chain {
        return Err(CliError::BadInput(format!(
            "onset is available for --lattice chain only (got {})",
            a.lattice
        )));
    }
    let Some(name) = a.kernel.or(a.kernel_file) else {
        let p = a.potential.expect("clap requires --kernel or --potential");
        return potential(a, Potential::new(p));
    };
    let kernel = Kernel::new(name, 1)?;
    let (lo, hi) = a
        .spacing
        .map_or((0.25, kernel.support()), |s| (s.from, s.to));
    let curve = a.spacing.map(|s| s.values());
    let r = onset_report(&kernel, lo, hi, curve.as_deref()).map_err(|e| {
        CliError::BadInput(match e {
            OnsetError::Gaussian => "onset needs a polynomial kernel, not gaussian (valid: \
                                     cubic-spline, quartic-spline, quintic-spline, wendland-c2, \
                                     wendland-c4, wendland-c6)"
                .into(),
            OnsetError::Empty { lo, hi } => {
                format!("--spacing {lo}:{hi}:N is empty (expected A < B)")
            }
            OnsetError::TooManyShells { lo, support } => format!(
                "--spacing {}:{hi}:N is out of range: at A = {} the support {support} h of {} \
                 spans {:.0} lattice shells, more than the limit {MAX_SHELLS} of the exact \
                 analysis (expected A >= {} for this kernel)",
                num(lo),
                num(lo),
                kernel.name(),
                support / lo,
                support / MAX_SHELLS
            ),
            OnsetError::Stability(e) => e.to_string(),
        })
    })?;
    match a.format {
        TableFormat::Json => println!("{}", to_json(&r)),
        TableFormat::Table => {
            println!("{} on the chain, spacings q in ({lo}, {hi}):", r.kernel);
            println!(
                "  unstable under infinitesimal tension:     {}",
                r.tension_exact.join(" ∪ ")
            );
            println!(
                "  unstable under infinitesimal compression: {}",
                r.compression_exact.join(" ∪ ")
            );
            if let Some(c) = &r.curve {
                println!("\n| q | s_t(q) | s_c(q) |\n|---|---|---|");
                let f = |x: Option<f64>| x.map_or("none".into(), |v| format!("{v:.12e}"));
                for row in c {
                    println!(
                        "| {} | {} | {} |",
                        row.spacing,
                        f(row.tension),
                        f(row.compression)
                    );
                }
            }
        }
    }
    Ok(())
}

fn potential(a: &Args, p: Potential) -> Result<(), CliError> {
    let r = potential_onset_report(p).map_err(|e| CliError::Failed(e.to_string()))?;
    match a.format {
        TableFormat::Json => println!("{}", to_json(&r)),
        TableFormat::Table => match r.critical_spacing_ratio {
            Some(x) => println!(
                "{} chain (nearest neighbours, cut-off {}): clumps past {:.15} of the \
                 equilibrium spacing (inflection (13/7)^(1/6) = {:.15})",
                r.potential,
                r.cutoff,
                x,
                r.inflection_closed_form.unwrap_or(f64::NAN)
            ),
            None => println!(
                "{} chain (cut-off {}): no stable equilibrium spacing (unstable at every spacing)",
                r.potential, r.cutoff
            ),
        },
    }
    Ok(())
}
