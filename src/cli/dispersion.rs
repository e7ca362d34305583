//! `sphstab dispersion`: ω² of every branch at one wavevector, and an integrator's amplification.

use super::args::{
    ArtificialStressArg, FormulaFormat, SmoothingArgs, TotalLagrangianArgs, Wavevector,
    artificial_stress, background_pressure, density_diffusion, integrator_name, kernel_file,
    kernel_name, lattice_name, spacing, stress, time_step, viscosity, wavevector,
};
use super::{CliError, to_json};
use crate::integrator::IntegratorName;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName};
use crate::scheme::potential::PotentialName;
use crate::scheme::shape::ShapeScheme;
use crate::scheme::{DensityDiffusion, DiffusionForm};
pub use crate::stability::dispersion_report::{Density, Form, Method};
use crate::stability::dispersion_report::{
    DispersionPoint, DispersionReport, Subject, SymbolicReport, dispersion_report,
};
use crate::stability::grad_h::analysis_spacing;
use crate::stability::symbolic::chain_dispersion;

/// The dispersion relation ω²(k) of SPH on a uniform lattice.
///
/// Linearised about the lattice at spacing q = Δx/h with density ρ0 (the lattice's summation
/// density) and background stress s = σ0/(ρ0c²) (positive in tension); k in units of 1/Δx
/// (a chain's zone boundary is k = π). Prints the eigenvalues ω² of D(k) (ascending, units
/// c²/h²) and the growth rate γ = √max(0, −ω²_min). With --dt, also the moduli of the
/// amplification matrix of one step of --integrator (kick-drift-kick, the leapfrog, by default),
/// the growth factor per step and each mode's stable step limit. With --symbolic (chain, polynomial
/// kernels), the closed form on the q-interval holding the spacing.
///
/// --method linearised differentiates the solver's own pair forces exactly (dual numbers) and
/// Bloch-transforms the Jacobian: it applies to every --scheme (sph, corrected, mls,
/// symmetrised-mls), to --artificial-stress EPS[:N], and to pair-potential chains
/// (--potential lennard-jones|gravity, spacing in units of the potential's equilibrium
/// spacing). It agrees with the closed form to ~1e-14 where both exist.
///
/// --scheme total-lagrangian analyses total Lagrangian SPH of an elastic solid (kernels,
/// corrected gradients and neighbours in the reference configuration, P from F by
/// --constitutive, --hourglass C): --spacing is the reference spacing, --stress the Cauchy
/// stress of the isotropic stretch it needs (units of the P-wave modulus), and each branch is
/// named growing, neutral (a zero-energy mode) or oscillating.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Kernel name (not with --potential).
    #[arg(long, value_parser = kernel_name, required_unless_present_any = ["potential", "kernel_file"], conflicts_with = "potential")]
    pub kernel: Option<KernelName>,
    /// A kernel file FILE.toml instead of --kernel (docs/guide.md, "Your own kernels"): f(q) as
    /// pieces with exact rational coefficients, normalised exactly; its `name` then names it.
    #[arg(long, value_name = "FILE.toml", value_parser = kernel_file, conflicts_with_all = ["kernel", "potential"])]
    pub kernel_file: Option<KernelName>,
    /// Lattice: chain, square, hexagonal, sc, bcc, fcc.
    #[arg(long, value_parser = lattice_name, default_value = "chain")]
    pub lattice: LatticeName,
    /// Spacing q = Δx/h in (0, 1000], and large enough that at most 1e5 lattice sites lie
    /// within the kernel's support (or the potential's cut-off). Required unless --smoothing
    /// grad-h, whose --eta then sets it.
    #[arg(long, value_parser = spacing, allow_hyphen_values = true)]
    pub spacing: Option<f64>,
    /// Background stress s = σ0/(ρ0c²) in [-100, 100], positive in tension (not with
    /// --potential, whose spacing sets the stress).
    #[arg(long, value_parser = stress, default_value_t = 0.0, allow_hyphen_values = true, conflicts_with = "potential")]
    pub stress: f64,
    /// Wavevector K1[,K2[,K3]] in units of 1/Δx, one component per dimension, each in
    /// [-1000, 1000].
    #[arg(long, value_parser = wavevector, allow_hyphen_values = true)]
    pub k: Option<Wavevector>,
    /// Momentum equation: symmetric (σ_i/ρ_i² + σ_j/ρ_j²) or paper (the paper's EQ 11).
    #[arg(long, value_enum, default_value_t = Form::Symmetric)]
    pub form: Form,
    /// Density: summation, or continuity (same D(k) plus a neutral density mode).
    #[arg(long, value_enum, default_value_t = Density::Summation)]
    pub density: Density,
    /// Step Δt in (0, 1e6] (units h/c) for the amplification matrix.
    #[arg(long, value_parser = time_step, allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Integrator of the amplification (with --dt): symplectic-euler, kick-drift-kick,
    /// drift-kick-drift, predictor-corrector, rk2, rk4, epec.
    #[arg(long, value_parser = integrator_name, default_value = "kick-drift-kick")]
    pub integrator: IntegratorName,
    /// Monaghan's artificial viscosity α in [0, 10] (closed form only): the damping matrix C(k)
    /// of its linear term at rest, switch left out (docs/guide.md). Reports each mode's
    /// damping_rate and frequency from the state-space problem and, with --dt, the damped
    /// amplification and stable_dt_damped.
    #[arg(long, value_name = "ALPHA", value_parser = viscosity)]
    pub viscosity: Option<f64>,
    /// Print the closed form (chain, polynomial kernels) instead of numbers (not with --k or
    /// --dt, which it does not use).
    #[arg(long, conflicts_with_all = ["k", "dt", "viscosity"])]
    pub symbolic: bool,
    /// Output format (latex only with --symbolic).
    #[arg(long, value_enum, default_value_t = FormulaFormat::Text)]
    pub format: FormulaFormat,
    /// closed-form (SPH without artificial stress: the default there) or linearised (exact
    /// differentiation of the pair forces; the default, and the only method, otherwise).
    #[arg(long, value_enum)]
    pub method: Option<Method>,
    /// Shape-function scheme of the momentum equation (not with --potential).
    #[arg(long, value_enum, default_value_t = ShapeScheme::Sph, conflicts_with = "potential")]
    pub scheme: ShapeScheme,
    /// Monaghan's artificial stress EPS[:N] (f = W(r)/W(Δx), 0 <= EPS <= 10, N = 1..=16,
    /// 4 by default; not with --potential).
    #[arg(long, value_parser = artificial_stress, conflicts_with = "potential")]
    pub artificial_stress: Option<ArtificialStressArg>,
    /// A pair-potential chain instead of a kernel scheme.
    #[arg(long, value_enum)]
    pub potential: Option<PotentialName>,
    /// δ-SPH density diffusion δ in [0, 1] (DualSPHysics uses 0.1), with --density
    /// continuity: the state-space problem of positions, velocities and densities gives each
    /// mode's damping_rate (c/h, positive when it decays) and frequency.
    #[arg(long, value_name = "DELTA", value_parser = density_diffusion, conflicts_with = "potential")]
    pub density_diffusion: Option<f64>,
    /// The diffusion term (with --density-diffusion): molteni (Molteni & Colagrossi 2009) or
    /// antuono (Antuono et al. 2010, with the renormalised density gradient).
    #[arg(long, value_enum, default_value_t = DiffusionForm::Antuono, requires = "density_diffusion")]
    pub diffusion_form: DiffusionForm,
    /// The transport-velocity formulation's background pressure PB in [0, 100] (units
    /// ρ0c²; Adami, Hu & Adams 2013), with --dt the step of its drift correction (Δt/2) â:
    /// the first-order problem of positions and velocities gives each mode's damping_rate
    /// and frequency (closed form; the amplification is not reported).
    #[arg(long, value_name = "PB", value_parser = background_pressure, conflicts_with_all = ["potential", "density_diffusion", "viscosity"])]
    pub transport_velocity: Option<f64>,
    #[command(flatten)]
    pub smoothing: SmoothingArgs,
    #[command(flatten)]
    pub total_lagrangian: TotalLagrangianArgs,
}

/// Runs `sphstab dispersion`.
pub fn run(a: &Args) -> Result<(), CliError> {
    let lattice = Lattice::new(a.lattice);
    let dim = lattice.dim();
    let kernel = match a.kernel.or(a.kernel_file) {
        Some(name) => Some(Kernel::new(name, dim)?),
        None => None,
    };
    let subject = match (&kernel, a.potential) {
        (Some(kernel), _) => Subject::Kernel {
            kernel,
            scheme: a.scheme,
            artificial_stress: a.artificial_stress.map(|s| (s.epsilon, s.n)),
        },
        (None, Some(p)) => Subject::Potential(p),
        (None, None) => unreachable!("clap requires --kernel unless --potential"),
    };
    if !a.symbolic && a.format == FormulaFormat::Latex {
        return Err(CliError::BadInput(
            "--format latex needs --symbolic (valid without it: text, json)".into(),
        ));
    }
    if !a.symbolic && a.k.is_none() {
        return Err(CliError::BadInput(format!(
            "--k is required: {dim} comma-separated components for the {} lattice",
            a.lattice
        )));
    }
    let spacing = match &kernel {
        Some(kernel) => analysis_spacing(
            a.spacing,
            a.smoothing.smoothing,
            a.smoothing.eta,
            kernel,
            &lattice,
        )?,
        None => a
            .spacing
            .ok_or_else(|| CliError::BadInput("--spacing is required with --potential".into()))?,
    };
    let point = DispersionPoint {
        subject,
        lattice: &lattice,
        spacing,
        stress: a.stress,
        k: a.k.clone().map(|w| w.0).unwrap_or_default(),
        form: a.form,
        density: a.density,
        dt: a.dt,
        integrator: a.integrator,
        viscosity: a.viscosity,
        diffusion: a.density_diffusion.map(|delta| DensityDiffusion {
            delta,
            form: a.diffusion_form,
        }),
        transport: a.transport_velocity,
        smoothing: a.smoothing.smoothing,
        total_lagrangian: a.total_lagrangian.choice(a.scheme)?,
    };
    let method = point.checked_method(a.method, a.symbolic)?;
    if let (Some(kernel), true) = (&kernel, a.symbolic) {
        return symbolic(a, kernel, spacing);
    }
    let report =
        dispersion_report(&point, method).map_err(|e| CliError::BadInput(e.to_string()))?;
    match a.format {
        FormulaFormat::Json => println!("{}", to_json(&report)),
        FormulaFormat::Text | FormulaFormat::Latex => println!("{}", text(&report)),
    }
    Ok(())
}

fn list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.10e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn text(r: &DispersionReport) -> String {
    let what = match (&r.potential, &r.kernel) {
        (Some(p), _) => p.as_str().to_string(),
        (None, k) => format!("{} ({})", k.as_deref().unwrap_or(""), r.scheme),
    };
    let mut out = format!(
        "{} on the {} lattice, q = {}, s = {}, k = ({}) /Δx  [{:?} form, {:?} density, {:?}]\n\
         rho0 = {:.12}, m = {}, neighbours = {}\n\
         omega2 (ascending, c²/h²) = [{}]\n\
         growth rate = {:.10e} c/h",
        what,
        r.lattice,
        r.spacing,
        r.stress,
        r.k.iter()
            .map(f64::to_string)
            .collect::<Vec<_>>()
            .join(", "),
        r.form,
        r.density,
        r.method,
        r.rho0,
        r.mass,
        r.neighbours,
        list(&r.omega2),
        r.growth_rate
    );
    if let (Some(law), Some(stretch), Some(c)) = (r.constitutive, r.stretch, r.hourglass) {
        let nu = r
            .poisson_ratio
            .map_or(String::new(), |nu| format!(", poisson ratio {nu}"));
        out += &format!(
            "\ntotal Lagrangian: {law}{nu}, stretch λ = {stretch:.12}, hourglass C = {c} \
             (rho0 and m are the reference configuration's)"
        );
    }
    if let Some(kinds) = &r.mode_kind {
        let names: Vec<&str> = kinds.iter().map(|k| k.as_str()).collect();
        out += &format!("\nmodes = [{}]", names.join(", "));
    }
    if let Some(eta) = r.eta {
        out += &format!("\nsmoothing = grad-h, eta = {eta:.12} (h_i = eta (m/rho_i)^(1/d))");
    }
    if let Some(im) = r
        .omega2_imag
        .as_ref()
        .filter(|im| im.iter().any(|x| *x != 0.0))
    {
        out += &format!("\nomega2 imaginary parts = [{}]", list(im));
    }
    if let (Some(delta), Some(form), Some(rate), Some(freq)) = (
        r.density_diffusion,
        r.diffusion_form,
        &r.damping_rate,
        &r.frequency,
    ) {
        out += &format!(
            "\ndensity diffusion delta = {delta} ({form}): damping rate (ascending, c/h) = [{}]\n\
             frequency |Im λ| (c/h) = [{}]",
            list(rate),
            list(freq)
        );
    }
    if let (Some(pb), Some(dt), Some(rate), Some(freq)) =
        (r.transport_velocity, r.dt, &r.damping_rate, &r.frequency)
    {
        out += &format!(
            "\ntransport velocity p_b = {pb} ρ0c², Δt = {dt}: damping rate (ascending, c/h) = [{}]\n\
             frequency |Im λ| (c/h) = [{}]",
            list(rate),
            list(freq)
        );
    }
    if let (Some(alpha), Some(rate), Some(freq)) = (r.viscosity, &r.damping_rate, &r.frequency) {
        out += &format!(
            "\nviscosity alpha = {alpha}: damping rate (ascending, c/h) = [{}]\n\
             frequency |Im λ| (c/h) = [{}]",
            list(rate),
            list(freq)
        );
    }
    if let (Some(dt), Some(amp), Some(g)) = (r.dt, &r.amplification, r.growth_per_step) {
        let (name, limit) = match r.integrator {
            None | Some(IntegratorName::KickDriftKick) => ("leapfrog".to_string(), "2/ω".into()),
            Some(i) => (i.to_string(), format!("{i}")),
        };
        out += &format!(
            "\n{name} dt = {dt}: |λ| (descending) = [{}], growth per step = {g:.12}",
            list(amp)
        );
        if let Some(lim) = &r.stable_dt {
            let lims: Vec<String> = lim
                .iter()
                .map(|l| l.map_or("none".into(), |x| format!("{x:.6}")))
                .collect();
            out += &format!(
                "\nstable dt limit per mode ({limit}) = [{}]",
                lims.join(", ")
            );
        }
        if let Some(d) = r.stable_dt_damped {
            let d = d.map_or("none".into(), |x| format!("{x:.6}"));
            out += &format!("\nstable dt with the damping (all modes) = {d}");
        }
    }
    out
}

fn symbolic(a: &Args, kernel: &Kernel, spacing: f64) -> Result<(), CliError> {
    if a.lattice != LatticeName::Chain {
        return Err(CliError::BadInput(format!(
            "--symbolic is available for the chain only (got --lattice {})",
            a.lattice
        )));
    }
    let form = chain_dispersion(kernel, spacing).map_err(|e| CliError::BadInput(e.to_string()))?;
    match a.format {
        FormulaFormat::Latex => println!("{}", form.to_latex()),
        FormulaFormat::Text => println!("{} on the chain, {}", kernel.name(), form.to_text()),
        FormulaFormat::Json => println!("{}", to_json(&SymbolicReport::new(kernel, &form))),
    }
    Ok(())
}
