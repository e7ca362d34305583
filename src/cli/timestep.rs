//! `sphstab timestep`: the largest stable Courant number of an integrator, and the margin of the
//! usual settings.

use super::args::{
    FormulaFormat, check_k_samples, check_neighbours, integrator_name, kernel_file, kernel_name,
    lattice_name, spacing, stress,
};
use super::{CliError, to_json};
use crate::integrator::IntegratorName;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName};
use crate::stability::timestep::{TimestepReport, TimestepSpec, timestep};

/// The largest stable Courant number c·Δt/h of an integrator for SPH on a lattice.
///
/// Every Bloch mode of D(k) (closed form, SPH without artificial viscosity) at spacing
/// q = Δx/h and background stress s is an undamped oscillator of frequency ω; the integrator is
/// stable while ωΔt ≤ θ_c (kick-drift-kick, drift-kick-drift, symplectic-euler and
/// predictor-corrector 2, rk4 2√2, rk2 and epec none). Over the maps' k-samples
/// (--k-samples N) and every branch, max_courant = θ_c/ω_max in units h = c = 1, and
/// limiting_k is the wavevector of ω_max. max_courant is null when a mode grows (ω² < 0, as in
/// tension past the inflection point) or the integrator has no stable step. Also printed: the
/// margin max_courant/C and the growth per step |λ| at the Courant numbers codes use by habit
/// (0.25, 0.3, 0.4).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Kernel name.
    #[arg(long, value_parser = kernel_name, required_unless_present = "kernel_file")]
    pub kernel: Option<KernelName>,
    /// A kernel file FILE.toml instead of --kernel (docs/guide.md, "Your own kernels"): f(q) as
    /// pieces with exact rational coefficients, normalised exactly; its `name` then names it.
    #[arg(long, value_name = "FILE.toml", value_parser = kernel_file, conflicts_with = "kernel")]
    pub kernel_file: Option<KernelName>,
    /// Lattice: chain, square, hexagonal, sc, bcc, fcc.
    #[arg(long, value_parser = lattice_name, default_value = "chain")]
    pub lattice: LatticeName,
    /// Spacing q = Δx/h in (0, 1000], and large enough that at most 1e5 lattice sites lie
    /// within the kernel's support.
    #[arg(long, value_parser = spacing, allow_hyphen_values = true)]
    pub spacing: f64,
    /// Background stress s = σ0/(ρ0c²) in [-100, 100], positive in tension.
    #[arg(long, value_parser = stress, default_value_t = 0.0, allow_hyphen_values = true)]
    pub stress: f64,
    /// Integrator: symplectic-euler, kick-drift-kick, drift-kick-drift, predictor-corrector,
    /// rk2, rk4, epec.
    #[arg(long, value_parser = integrator_name, default_value = "kick-drift-kick")]
    pub integrator: IntegratorName,
    /// k-sample resolution N (1..=4096, and at most 2^22 wavevectors on the lattice, as for
    /// `map`).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4096), default_value_t = 16)]
    pub k_samples: u32,
    /// Output format: text or json.
    #[arg(long, value_enum, default_value_t = FormulaFormat::Text)]
    pub format: FormulaFormat,
}

/// Runs `sphstab timestep`.
pub fn run(a: &Args) -> Result<(), CliError> {
    let lattice = Lattice::new(a.lattice);
    let name = a
        .kernel
        .or(a.kernel_file)
        .expect("clap requires --kernel or --kernel-file");
    let kernel = Kernel::new(name, lattice.dim())?;
    check_neighbours(
        "--spacing",
        a.spacing,
        kernel.support(),
        &format!("the {} support", kernel.name()),
        a.lattice,
    )?;
    check_k_samples("--k-samples", a.k_samples, a.lattice)?;
    if a.format == FormulaFormat::Latex {
        return Err(CliError::BadInput(
            "--format latex is not available for timestep (valid: text, json)".into(),
        ));
    }
    let spec = TimestepSpec {
        kernel: &kernel,
        lattice: &lattice,
        spacing: a.spacing,
        stress: a.stress,
        integrator: a.integrator,
        k_samples: a.k_samples as usize,
    };
    let report = timestep(&spec).map_err(|e| CliError::BadInput(e.to_string()))?;
    match a.format {
        FormulaFormat::Json => println!("{}", to_json(&report)),
        FormulaFormat::Text | FormulaFormat::Latex => println!("{}", text(&report)),
    }
    Ok(())
}

fn opt(x: Option<f64>) -> String {
    x.map_or("none".into(), |x| format!("{x:.6}"))
}

fn text(r: &TimestepReport) -> String {
    let k = r
        .limiting_k
        .iter()
        .map(|x| format!("{x:.6}"))
        .collect::<Vec<_>>()
        .join(", ");
    let mut out = format!(
        "{} on the {} lattice, q = {}, s = {}, {} ({} accelerations per step), k-samples N = {}\n\
         omega2 in [{:.6e}, {:.6e}] c²/h²{}\n\
         critical omega dt = {}\n\
         max Courant c dt/h = {} (limiting k = ({k}) /Δx)",
        r.kernel,
        r.lattice,
        r.spacing,
        r.stress,
        r.integrator,
        r.evaluations_per_step,
        r.k_samples,
        r.omega2_min,
        r.omega2_max,
        if r.growing {
            ": a mode grows, no step is stable"
        } else {
            ""
        },
        opt(r.critical_omega_dt),
        opt(r.max_courant),
    );
    for u in &r.usual {
        out += &format!(
            "\nCourant {}: margin {}, growth per step {:.12}",
            u.courant,
            u.margin.map_or("none".into(), |m| format!("{m:.3}")),
            u.growth_per_step
        );
    }
    out
}
