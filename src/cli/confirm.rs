//! `sphstab confirm`: the analysis' growth rate (and onset) against the solver's.

use super::args::{
    ArtificialStressArg, Sweep, TotalLagrangianArgs, Wavevector, artificial_stress,
    background_pressure, check_dimension, density_diffusion, integrator_name, kernel_file,
    kernel_name, lattice_name, spacing, stress, stress_sweep, time_step, wavevector,
};
use super::dispersion::{Density, Form};
use super::{CliError, to_json};
use crate::confirm::damping::{Damped, DampingSpec, confirm_damping};
use crate::confirm::step_limit::{StepLimitSpec, confirm_step_limit};
use crate::confirm::total_lagrangian::{TotalLagrangianSpec, confirm_total_lagrangian};
use crate::confirm::{ConfirmError, ConfirmResult, ConfirmSpec, confirm, sweep_stress};
use crate::integrator::IntegratorName;
use crate::kernel::KernelName;
use crate::lattice::LatticeName;
use crate::scheme::grad_h::Smoothing;
use crate::scheme::shape::ShapeScheme;
use crate::scheme::{DensityDiffusion, DensityForm, DiffusionForm, MomentumName};

/// Confirm a predicted growth rate (or onset stress) in the particle solver.
///
/// Builds a periodic block of the lattice (--cells per axis) at spacing q, seeds it with the
/// fastest-growing commensurate mode the analysis predicts (or --mode), runs the solver with the
/// same equations and fits the exponential growth while the mode is far below Δx (from 4× the
/// seeded 1e-8 Δx to 1e-4 Δx). With --sweep-stress A:B:N, seeds the mode that goes unstable
/// first at each stress and reports the predicted and the simulated onset stress (the latter
/// from γ² extrapolated linearly to zero through the two unstable runs nearest the onset).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Kernel name.
    #[arg(long, value_parser = kernel_name, required_unless_present = "kernel_file")]
    pub kernel: Option<KernelName>,
    /// A kernel file FILE.toml instead of --kernel (docs/guide.md, "Your own kernels"): f(q) as
    /// pieces with exact rational coefficients, normalised exactly; its `name` then names it.
    #[arg(long, value_name = "FILE.toml", value_parser = kernel_file, conflicts_with = "kernel")]
    pub kernel_file: Option<KernelName>,
    /// Lattice: chain, square or sc.
    #[arg(long, value_parser = lattice_name, default_value = "chain")]
    pub lattice: LatticeName,
    /// Spacing q = Δx/h in (0, 1000], with at most 1e5 lattice sites within the support.
    #[arg(long, value_parser = spacing, allow_hyphen_values = true)]
    pub spacing: f64,
    /// How h is set: fixed, or grad-h (h_i = η (m_i/ρ_i)^{1/d} solved every step with the
    /// summation density, and the Ω correction; the block's η = (ρ0/m)^{1/d} follows from
    /// --spacing and is reported), predicted by grad-h's closed form D(k).
    #[arg(long, value_enum, default_value_t = Smoothing::Fixed)]
    pub smoothing: Smoothing,
    /// Background stress s = σ0/(ρ0c²) in [-100, 100] (not with --sweep-stress).
    #[arg(long, value_parser = stress, default_value_t = 0.1, allow_hyphen_values = true, conflicts_with = "sweep_stress")]
    pub stress: f64,
    /// Cells of the periodic block per axis (2..=4096, and at most 2e6 particles: chain 4096,
    /// square 1414, sc 125).
    #[arg(long, default_value_t = 16, value_parser = clap::value_parser!(u32).range(2..=4096))]
    pub cells: u32,
    /// The mode to seed, K1[,K2[,K3]] in units of 1/Δx (one component per dimension, each in
    /// [-1000, 1000], commensurate with the block).
    #[arg(long, value_parser = wavevector, allow_hyphen_values = true)]
    pub mode: Option<Wavevector>,
    /// Leapfrog step in (0, 1e6] (default 0.05 / max(γ, ω_max)).
    #[arg(long, value_parser = time_step, allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Momentum equation.
    #[arg(long, value_enum, default_value_t = Form::Symmetric)]
    pub form: Form,
    /// Density evaluation.
    #[arg(long, value_enum, default_value_t = Density::Summation)]
    pub density: Density,
    /// Material: the fluid, or a 1D elastic bar (Hooke's law dσ/dt = E ∂v/∂x with E = ρ0c²;
    /// chain only).
    #[arg(long, value_enum, default_value_t = ConfirmMaterial::Fluid)]
    pub material: ConfirmMaterial,
    /// Shape-function scheme (other than sph: chain only, predicted by the linearised
    /// analysis).
    #[arg(long, value_enum, default_value_t = ShapeScheme::Sph)]
    pub scheme: ShapeScheme,
    /// Monaghan's artificial stress EPS[:N] (chain only).
    #[arg(long, value_parser = artificial_stress)]
    pub artificial_stress: Option<ArtificialStressArg>,
    /// Time integrator of the solver: symplectic-euler, kick-drift-kick, drift-kick-drift,
    /// predictor-corrector, rk2, rk4, epec.
    #[arg(long, value_parser = integrator_name, default_value = "kick-drift-kick")]
    pub integrator: IntegratorName,
    /// Confirm the integrator's stable step instead of a growth rate: seed the stiffest
    /// commensurate mode at rest and run at 0.99 and 1.01 of the analysis' limit θ_c/ω*
    /// (once at ω*Δt = 0.25 for rk2 and epec, which have none), and compare the growth per
    /// step fitted to the run with the analysis'. Needs a --stress at which no mode grows
    /// (on the chain, a compression such as --stress -0.1; on square and sc, 0).
    #[arg(long, conflicts_with_all = ["sweep_stress", "mode", "dt", "scheme", "artificial_stress"])]
    pub step_limit: bool,
    /// Scan the stress A:B:N across the predicted onset (-100 <= A <= B <= 100, N runs of
    /// the solver, 1..=1000).
    #[arg(long, value_parser = stress_sweep, allow_hyphen_values = true)]
    pub sweep_stress: Option<Sweep>,
    /// Confirm δ-SPH's damping instead of a growth rate: δ in [0, 1] (with --density
    /// continuity; chain only, zero background stress). Seeds the forward acoustic eigenmode
    /// of the state-space analysis at k = 2π·WAVE/N (N = --cells) and fits the decay of its
    /// amplitude in the solver.
    #[arg(long, value_name = "DELTA", value_parser = density_diffusion, conflicts_with_all = ["sweep_stress", "step_limit", "scheme", "artificial_stress", "stress", "mode"])]
    pub density_diffusion: Option<f64>,
    /// The diffusion term (with --density-diffusion): molteni or antuono.
    #[arg(long, value_enum, default_value_t = DiffusionForm::Antuono, requires = "density_diffusion")]
    pub diffusion_form: DiffusionForm,
    /// The wave index n of a damping confirmation, k = 2π n/N, 1 <= n < N/2 (1 by default
    /// with --density-diffusion): seeds the forward acoustic eigenmode and fits its decay or
    /// growth. With --transport-velocity it selects this travelling-wave confirmation instead
    /// of the growth of the fastest mode.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=2048), conflicts_with_all = ["sweep_stress", "step_limit", "mode", "stress"])]
    pub wave: Option<u32>,
    /// The transport-velocity formulation's background pressure PB in [0, 100] (units
    /// ρ0c²; chain, kick-drift-kick): the solver drifts with v + (Δt/2) â and the prediction is
    /// the transport state space's at the run's Δt.
    #[arg(long, value_name = "PB", value_parser = background_pressure, conflicts_with_all = ["density_diffusion", "step_limit", "scheme", "artificial_stress", "material"])]
    pub transport_velocity: Option<f64>,
    #[command(flatten)]
    pub total_lagrangian: TotalLagrangianArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = super::args::TableFormat::Table)]
    pub format: super::args::TableFormat,
}

/// What `sphstab confirm` runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ConfirmMaterial {
    /// The fluid with the linear equation of state.
    Fluid,
    /// A 1D elastic bar (chain lattice).
    Bar,
}

impl Args {
    /// The kernel, by --kernel or --kernel-file.
    fn kernel(&self) -> KernelName {
        self.kernel
            .or(self.kernel_file)
            .expect("clap requires --kernel or --kernel-file")
    }
}

/// The library's error as the command's one line, naming the flags where an input is at fault.
fn bad(e: ConfirmError) -> CliError {
    CliError::BadInput(match e {
        ConfirmError::Lattice(l) => {
            format!("confirm supports --lattice chain, square or sc (got {l})")
        }
        ConfirmError::BarNeedsChain(l) => {
            format!("the elastic bar (--material bar) runs on the chain lattice only (got {l})")
        }
        ConfirmError::SchemeNeedsChain(scheme) => format!(
            "--scheme {scheme} and --artificial-stress are confirmed on the chain lattice only \
             (use --lattice chain)"
        ),
        ConfirmError::NotStable { stress } => format!(
            "--step-limit needs a --stress at which no mode grows, and a mode grows at --stress \
             {stress} (`sphstab timestep` shows where no mode grows: on the chain, compression)"
        ),
        ConfirmError::TransportNeedsChain => {
            "--transport-velocity is confirmed on --lattice chain \
             with --integrator kick-drift-kick"
                .to_string()
        }
        ConfirmError::BlockTooSmall {
            cells,
            spacing,
            support,
        } => format!(
            "a block of {cells} cells at spacing {spacing} is shorter than twice the kernel \
             support {support}: use more --cells"
        ),
        e => e.to_string(),
    })
}

/// `confirm --density-diffusion`: the damping of a seeded acoustic wave.
fn damping(a: &Args, scheme: Damped, json: bool) -> Result<(), CliError> {
    let flag = match scheme {
        Damped::Diffusion(_) => "--density-diffusion",
        Damped::Transport(_) => "--transport-velocity with --wave",
    };
    if a.lattice != LatticeName::Chain || a.material == ConfirmMaterial::Bar {
        return Err(CliError::BadInput(format!(
            "{flag} is confirmed on the fluid chain (use --lattice chain, no --material bar)"
        )));
    }
    let wanted = match scheme {
        Damped::Diffusion(_) => Density::Continuity,
        Damped::Transport(_) => Density::Summation,
    };
    if a.density != wanted {
        return Err(CliError::BadInput(match scheme {
            Damped::Diffusion(_) => {
                "--density-diffusion acts on an integrated density: add --density continuity".into()
            }
            Damped::Transport(_) => {
                "--transport-velocity runs with summation density (drop --density continuity)"
                    .into()
            }
        }));
    }
    let r = confirm_damping(&DampingSpec {
        kernel: a.kernel(),
        spacing: a.spacing,
        cells: a.cells as usize,
        wave: a.wave.unwrap_or(1) as usize,
        scheme,
        dt: a.dt,
        integrator: a.integrator,
    })
    .map_err(|e| match e {
        ConfirmError::BadWave { wave, cells } => CliError::BadInput(format!(
            "--wave {wave} is outside 1..{cells}/2 for --cells {cells} (k = 2π·WAVE/N must \
             lie strictly inside the zone)"
        )),
        e => bad(e),
    })?;
    if json {
        println!("{}", to_json(&r));
    } else {
        let what = match scheme {
            Damped::Diffusion(dd) => format!("δ-SPH {} δ = {}", dd.form, dd.delta),
            Damped::Transport(pb) => format!("transport velocity p_b = {pb}"),
        };
        println!(
            "{:>10} {:>24} {:>14} {:>12} {:>14} {:>10} {:>8} {:>8}",
            "k (1/Δx)", "scheme", "Γ predicted", "ω", "Γ measured", "rel. err", "steps", "N"
        );
        println!(
            "{:>10.6} {:>24} {:>14.6e} {:>12.6} {:>14.6e} {:>10.2e} {:>8} {:>8}",
            r.k,
            what,
            r.predicted_damping_rate,
            r.frequency,
            r.measured_damping_rate,
            r.relative_error,
            r.steps,
            r.particles
        );
    }
    Ok(())
}

/// `confirm --scheme total-lagrangian`: a stretched periodic block's seeded mode against the
/// analysis, beside Eulerian SPH's growth at the same point.
fn total_lagrangian(a: &Args, json: bool) -> Result<(), CliError> {
    let clash = [
        (a.sweep_stress.is_some(), "--sweep-stress"),
        (a.step_limit, "--step-limit"),
        (a.density_diffusion.is_some(), "--density-diffusion"),
        (a.transport_velocity.is_some(), "--transport-velocity"),
        (a.wave.is_some(), "--wave"),
        (a.artificial_stress.is_some(), "--artificial-stress"),
        (a.material == ConfirmMaterial::Bar, "--material bar"),
        (a.smoothing == Smoothing::GradH, "--smoothing grad-h"),
        (
            a.integrator != IntegratorName::KickDriftKick,
            "--integrator",
        ),
    ];
    if let Some((_, flag)) = clash.iter().find(|c| c.0) {
        return Err(CliError::BadInput(format!(
            "--scheme total-lagrangian confirms one seeded mode of a stretched block with the \
             kick-drift-kick step: not with {flag}"
        )));
    }
    let r = confirm_total_lagrangian(&TotalLagrangianSpec {
        kernel: a.kernel(),
        lattice: a.lattice,
        spacing: a.spacing,
        cells: a.cells as usize,
        stress: a.stress,
        choice: a.total_lagrangian.choice(a.scheme)?,
        mode: a
            .mode
            .as_ref()
            .map(|m| std::array::from_fn(|i| m.0.get(i).copied().unwrap_or(0.0))),
        dt: a.dt,
    })
    .map_err(|e| match e {
        ConfirmError::Lattice(l) => CliError::BadInput(format!(
            "--scheme total-lagrangian is confirmed on --lattice chain or square (got {l})"
        )),
        e => bad(e),
    })?;
    if json {
        println!("{}", to_json(&r));
        return Ok(());
    }
    let opt = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.8}"));
    println!(
        "{:>20} {:>12} {:>12} {:>13} {:>13} {:>10} {:>12} {:>12} {:>10}",
        "k (1/ΔX)",
        "mode",
        "ω²",
        "ω̃ predicted",
        "ω̃ measured",
        "rel. err",
        "|ΔA|/A0",
        "γ Eulerian",
        "|ΔP|/Σm|v|"
    );
    let k: Vec<String> = r.k[..a.lattice.dim()]
        .iter()
        .map(|c| format!("{c:.4}"))
        .collect();
    println!(
        "{:>20} {:>12} {:>12.4e} {:>13} {:>13} {:>10} {:>12} {:>12.6} {:>10.1e}",
        k.join(","),
        r.mode_kind.as_str(),
        r.omega2,
        opt(r.predicted_frequency),
        opt(r.measured_frequency),
        r.relative_error.map_or("-".into(), |e| format!("{e:.1e}")),
        r.amplitude_change
            .map_or("-".into(), |e| format!("{e:.1e}")),
        r.eulerian_growth_rate,
        r.momentum_drift
    );
    println!(
        "stretch λ = {:.10}, Δt = {}, {} steps, {} particles",
        r.stretch, r.dt, r.steps, r.particles
    );
    Ok(())
}

/// Runs `sphstab confirm`.
pub fn run(a: &Args) -> Result<(), CliError> {
    if let Some(m) = &a.mode {
        check_dimension("--mode", m, a.lattice)?;
    }
    if a.scheme == ShapeScheme::TotalLagrangian {
        return total_lagrangian(a, a.format == super::args::TableFormat::Json);
    }
    a.total_lagrangian.choice(a.scheme)?;
    let spec = ConfirmSpec {
        kernel: a.kernel(),
        lattice: a.lattice,
        spacing: a.spacing,
        cells: a.cells as usize,
        momentum: match a.form {
            Form::Symmetric => MomentumName::Symmetric,
            Form::Paper => MomentumName::Paper,
        },
        density: match a.density {
            Density::Summation => DensityForm::Summation,
            Density::Continuity => DensityForm::Continuity,
        },
        dt: a.dt,
        mode: a
            .mode
            .as_ref()
            .map(|m| std::array::from_fn(|i| m.0.get(i).copied().unwrap_or(0.0))),
        bar: a.material == ConfirmMaterial::Bar,
        scheme: a.scheme,
        artificial_stress: a.artificial_stress.map(|s| (s.epsilon, s.n)),
        integrator: a.integrator,
        transport: a.transport_velocity,
        smoothing: a.smoothing,
    };
    if a.smoothing == Smoothing::GradH
        && (a.density_diffusion.is_some() || a.wave.is_some() || a.step_limit)
    {
        return Err(CliError::BadInput(
            "--smoothing grad-h confirms a growing or oscillating mode of the fluid with \
             summation density: not with --density-diffusion, --wave or --step-limit"
                .into(),
        ));
    }
    spec.check_inputs(a.sweep_stress.map(|s| s.n))?;
    let json = a.format == super::args::TableFormat::Json;
    if let Some(delta) = a.density_diffusion {
        let dd = DensityDiffusion {
            delta,
            form: a.diffusion_form,
        };
        return damping(a, Damped::Diffusion(dd), json);
    }
    if let (Some(pb), Some(_)) = (a.transport_velocity, a.wave) {
        return damping(a, Damped::Transport(pb), json);
    }
    if a.wave.is_some() {
        return Err(CliError::BadInput(
            "--wave selects the travelling-wave confirmation of --density-diffusion or \
             --transport-velocity: add one of them"
                .into(),
        ));
    }
    if a.step_limit {
        if a.material == ConfirmMaterial::Bar || spec.density == DensityForm::Continuity {
            return Err(CliError::BadInput(
                "--step-limit runs the fluid with summation density (drop --material bar and \
                 --density continuity)"
                    .into(),
            ));
        }
        let r = confirm_step_limit(&StepLimitSpec {
            kernel: a.kernel(),
            lattice: a.lattice,
            spacing: a.spacing,
            stress: a.stress,
            cells: a.cells as usize,
            integrator: a.integrator,
        })
        .map_err(bad)?;
        if json {
            println!("{}", to_json(&r));
        } else {
            print_step_limit(&r);
        }
        return Ok(());
    }
    let Some(sweep) = a.sweep_stress else {
        let r = confirm(&spec, a.stress).map_err(bad)?;
        if json {
            println!("{}", to_json(&r));
        } else {
            println!("{}", row_header());
            println!("{}", row(&r));
        }
        return Ok(());
    };
    let sw = sweep_stress(&spec, &sweep.values()).map_err(bad)?;
    let report = sw.report(&spec);
    let (predicted, simulated) = (report.predicted_onset, report.simulated_onset);
    if json {
        println!("{}", to_json(&report));
    } else {
        println!("{}", row_header());
        for r in &report.runs {
            println!("{}", row(r));
        }
        let f = |x: Option<f64>| x.map_or("none".to_string(), |v| format!("{v:.6}"));
        println!(
            "\npredicted onset s = {}, simulated onset s = {} (k = {:?})",
            f(predicted),
            f(simulated),
            report.k
        );
    }
    Ok(())
}

fn row_header() -> String {
    "| stress | k | predicted γ | leapfrog γ(Δt) | measured γ | relative error | Δt | steps |\n|---|---|---|---|---|---|---|---|".to_string()
}

fn row(r: &ConfirmResult) -> String {
    format!(
        "| {} | {:?} | {:.8} | {:.8} | {:.8} | {} | {:.5} | {} |",
        r.stress,
        r.k,
        r.predicted_growth_rate,
        r.predicted_leapfrog_rate,
        r.measured_growth_rate,
        r.relative_error.map_or("-".into(), |e| format!("{e:.2e}")),
        r.dt,
        r.steps
    )
}

fn print_step_limit(r: &crate::confirm::step_limit::StepLimitResult) {
    let limit = match (r.critical_omega_dt, r.stable_dt) {
        (Some(t), Some(dt)) => format!("θ_c = {t:.12}, stable Δt* = θ_c/ω* = {dt:.10}"),
        _ => "no stable step for an undamped mode".to_string(),
    };
    println!(
        "{}: stiffest commensurate mode k = {:?}, ω*² = {:.10}; {limit}",
        r.integrator, r.k, r.omega2
    );
    println!(
        "| Δt/Δt* | Δt | ω*Δt | predicted |λ| | measured |λ| | stable | steps | max |A|/A0 |\n\
         |---|---|---|---|---|---|---|---|"
    );
    for run in &r.runs {
        println!(
            "| {} | {:.8} | {:.6} | {:.10} | {:.10} | {} | {} | {:.3} |",
            run.fraction.map_or("-".into(), |f| f.to_string()),
            run.dt,
            run.omega_dt,
            run.predicted_growth_per_step,
            run.measured_growth_per_step,
            if run.stable { "yes" } else { "no" },
            run.steps,
            run.max_amplitude
        );
    }
}
