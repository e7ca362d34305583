//! `sphstab onset`: exact spacing intervals unstable under infinitesimal tension/compression,
//! and the critical stress curves s_t(q), s_c(q).

use serde::Serialize;

use super::args::{Sweep, TableFormat, kernel_name, lattice_name, spacing_sweep};
use super::{CliError, to_json};
use crate::kernel::{Kernel, KernelName};
use crate::lattice::LatticeName;
use crate::poly::RealPoint;
use crate::scheme::potential::{Potential, PotentialName};
use crate::solver::output::num;
use crate::stability::chain_potential::critical_spacing;
use crate::stability::onset::{critical_stress, onset_intervals};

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
    #[arg(long, value_parser = kernel_name, required_unless_present = "potential", conflicts_with = "potential")]
    pub kernel: Option<KernelName>,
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

/// Most lattice shells within the support at the smallest spacing A (R/A ≤ 16: A ≥ 0.125 for
/// a support of 2 h, 0.1875 for 3 h).
pub const MAX_SHELLS: f64 = 16.0;

#[derive(Debug, Serialize)]
struct CurveRow {
    spacing: f64,
    tension: Option<f64>,
    compression: Option<f64>,
}

#[derive(Debug, Serialize)]
struct Report {
    kernel: String,
    lattice: String,
    range: [f64; 2],
    criterion: &'static str,
    tension: Vec<[f64; 2]>,
    compression: Vec<[f64; 2]>,
    tension_exact: Vec<String>,
    compression_exact: Vec<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    curve: Option<Vec<CurveRow>>,
}

fn pairs(v: &[(RealPoint, RealPoint)]) -> Vec<[f64; 2]> {
    v.iter().map(|(a, b)| [a.value(), b.value()]).collect()
}

fn exact(v: &[(RealPoint, RealPoint)]) -> Vec<String> {
    v.iter().map(|(a, b)| format!("({a}, {b})")).collect()
}

/// Runs `sphstab onset`.
pub fn run(a: &Args) -> Result<(), CliError> {
    if a.lattice != LatticeName::Chain {
        return Err(CliError::BadInput(format!(
            "onset is available for --lattice chain only (got {})",
            a.lattice
        )));
    }
    let Some(name) = a.kernel else {
        let p = a.potential.expect("clap requires --kernel or --potential");
        return potential(a, Potential::new(p));
    };
    let kernel = Kernel::new(name, 1)?;
    if kernel.is_gaussian() {
        return Err(CliError::BadInput(
            "onset needs a polynomial kernel, not gaussian (valid: cubic-spline, quartic-spline, quintic-spline, wendland-c2, wendland-c4, wendland-c6)".into(),
        ));
    }
    let (lo, hi) = a
        .spacing
        .map_or((0.25, kernel.support()), |s| (s.from, s.to));
    if lo >= hi {
        return Err(CliError::BadInput(format!(
            "--spacing {lo}:{hi}:N is empty (expected A < B)"
        )));
    }
    // The exact analysis isolates the roots of Σ W''(nq) over the shells n ≤ R/q inside the
    // support; its cost grows steeply with their number (here the quintic spline takes about
    // 20 s at R/q = 15 and 90 s at R/q = 20), so the smallest spacing keeps R/A ≤ 16.
    let support = kernel.support();
    if support / lo > MAX_SHELLS {
        return Err(CliError::BadInput(format!(
            "--spacing {}:{hi}:N is out of range: at A = {} the support {support} h of {} \
             spans {:.0} lattice shells, more than the limit {MAX_SHELLS} of the exact \
             analysis (expected A >= {} for this kernel)",
            num(lo),
            num(lo),
            kernel.name(),
            support / lo,
            support / MAX_SHELLS
        )));
    }
    let iv = onset_intervals(&kernel, lo, hi);
    let curve = match a.spacing {
        Some(s) => Some(
            s.values()
                .iter()
                .map(|&q| {
                    critical_stress(&kernel, q)
                        .map(|c| CurveRow {
                            spacing: q,
                            tension: c.tension,
                            compression: c.compression,
                        })
                        .map_err(|e| CliError::BadInput(e.to_string()))
                })
                .collect::<Result<Vec<_>, _>>()?,
        ),
        None => None,
    };
    let r = Report {
        kernel: kernel.name().to_string(),
        lattice: a.lattice.to_string(),
        range: [lo, hi],
        criterion: "a mode with g(k) = 0 (k = pi, or a root of G(cos k) inside the zone) and s * b(k) > 0",
        tension: pairs(&iv.tension),
        compression: pairs(&iv.compression),
        tension_exact: exact(&iv.tension),
        compression_exact: exact(&iv.compression),
        curve,
    };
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

#[derive(Debug, Serialize)]
struct PotentialReport {
    potential: &'static str,
    lattice: &'static str,
    cutoff: f64,
    equilibrium_spacing: Option<f64>,
    critical_spacing: Option<f64>,
    critical_spacing_ratio: Option<f64>,
    inflection_closed_form: Option<f64>,
    criterion: &'static str,
}

fn potential(a: &Args, p: Potential) -> Result<(), CliError> {
    let critical = critical_spacing(p).map_err(|e| CliError::Failed(e.to_string()))?;
    let eq = p.equilibrium();
    let r = PotentialReport {
        potential: p.name.as_str(),
        lattice: "chain",
        cutoff: p.cutoff,
        equilibrium_spacing: eq,
        critical_spacing: critical,
        critical_spacing_ratio: critical.zip(eq).map(|(c, e)| c / e),
        inflection_closed_form: p.inflection(),
        criterion: "first spacing past equilibrium where the linearised zone-boundary omega2 < 0",
    };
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
