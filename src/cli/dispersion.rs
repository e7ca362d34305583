//! `sphstab dispersion`: ω² of every branch at one wavevector, and the leapfrog's amplification.

use serde::Serialize;

use super::args::{
    ArtificialStressArg, FormulaFormat, Wavevector, artificial_stress, check_dimension,
    check_neighbours, kernel_name, lattice_name, spacing, stress, time_step, wavevector,
};
use super::{CliError, to_json};
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName};
use crate::scheme::MomentumName;
use crate::scheme::potential::{Potential, PotentialName};
use crate::scheme::shape::ShapeScheme;
use crate::stability::dispersion::LatticeDispersion;
use crate::stability::eigen::{growth_rate, omega2};
use crate::stability::leapfrog::{amplification_moduli, stable_dt};
use crate::stability::linearised::{LinearisedDispersion, SchemeChoice};
use crate::stability::symbolic::chain_dispersion;

/// The dispersion relation ω²(k) of SPH on a uniform lattice.
///
/// Linearised about the lattice at spacing q = Δx/h with density ρ0 (the lattice's summation
/// density) and background stress s = σ0/(ρ0c²) (positive in tension); k in units of 1/Δx
/// (a chain's zone boundary is k = π). Prints the eigenvalues ω² of D(k) (ascending, units
/// c²/h²) and the growth rate γ = √max(0, −ω²_min). With --dt, also the moduli of the leapfrog
/// amplification matrix and the growth factor per step. With --symbolic (chain, polynomial
/// kernels), the closed form on the q-interval holding the spacing.
///
/// --method linearised differentiates the solver's own pair forces exactly (dual numbers) and
/// Bloch-transforms the Jacobian: it applies to every --scheme (sph, corrected, mls,
/// symmetrised-mls), to --artificial-stress EPS[:N], and to pair-potential chains
/// (--potential lennard-jones|gravity, spacing in units of the potential's equilibrium
/// spacing). It agrees with the closed form to ~1e-14 where both exist.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Kernel name (not with --potential).
    #[arg(long, value_parser = kernel_name, required_unless_present = "potential", conflicts_with = "potential")]
    pub kernel: Option<KernelName>,
    /// Lattice: chain, square, hexagonal, sc, bcc, fcc.
    #[arg(long, value_parser = lattice_name, default_value = "chain")]
    pub lattice: LatticeName,
    /// Spacing q = Δx/h in (0, 1000], and large enough that at most 1e5 lattice sites lie
    /// within the kernel's support (or the potential's cut-off).
    #[arg(long, value_parser = spacing, allow_hyphen_values = true)]
    pub spacing: f64,
    /// Background stress s = σ0/(ρ0c²) in [-100, 100], positive in tension (not with
    /// --potential, whose spacing sets the stress).
    #[arg(long, value_parser = stress, default_value_t = 0.0, allow_hyphen_values = true, conflicts_with = "potential")]
    pub stress: f64,
    /// Wavevector K1[,K2[,K3]] in units of 1/Δx, one component per dimension, each in
    /// [-1000, 1000].
    #[arg(long, value_parser = wavevector, allow_hyphen_values = true)]
    pub k: Option<Wavevector>,
    /// Momentum equation: symmetric (σ_i/ρ_i² + σ_j/ρ_j²) or paper (the seed's EQ 11).
    #[arg(long, value_enum, default_value_t = Form::Symmetric)]
    pub form: Form,
    /// Density: summation, or continuity (same D(k) plus a neutral density mode).
    #[arg(long, value_enum, default_value_t = Density::Summation)]
    pub density: Density,
    /// Leapfrog step Δt in (0, 1e6] (units h/c) for the amplification matrix.
    #[arg(long, value_parser = time_step, allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Print the closed form (chain, polynomial kernels) instead of numbers (not with --k or
    /// --dt, which it does not use).
    #[arg(long, conflicts_with_all = ["k", "dt"])]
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
}

/// How D(k) is obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// The lattice sums of the SPH closed form.
    ClosedForm,
    /// Dual-number differentiation of the pair forces, Bloch-transformed.
    Linearised,
}

/// Momentum equation forms. Both linearise to the same D(k) about a uniform state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Form {
    /// a_i = Σ m (σ_i/ρ_i² + σ_j/ρ_j²) ∇W.
    Symmetric,
    /// a_i = Σ m (σ_i + σ_j)/(ρ_i ρ_j) ∇W (the seed's EQ 11).
    Paper,
}

/// Density evaluations. Both give the same D(k) (continuity adds a neutral mode).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Density {
    /// ρ_i = Σ m W.
    Summation,
    /// dρ_i/dt = Σ m (v_i − v_j)·∇W.
    Continuity,
}

/// The report (JSON keys are a contract).
#[derive(Debug, Serialize)]
struct Report {
    kernel: Option<String>,
    method: Method,
    scheme: ShapeScheme,
    #[serde(skip_serializing_if = "Option::is_none")]
    potential: Option<PotentialName>,
    #[serde(skip_serializing_if = "Option::is_none")]
    artificial_stress: Option<[f64; 2]>,
    lattice: String,
    spacing: f64,
    stress: f64,
    k: Vec<f64>,
    form: Form,
    density: Density,
    rho0: f64,
    mass: f64,
    neighbours: usize,
    omega2: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    omega2_imag: Option<Vec<f64>>,
    growth_rate: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    dt: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    amplification: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    growth_per_step: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    stable_dt: Option<Vec<Option<f64>>>,
}

/// Runs `sphstab dispersion`.
pub fn run(a: &Args) -> Result<(), CliError> {
    let lattice = Lattice::new(a.lattice);
    let dim = lattice.dim();
    let closed_form_exists =
        a.scheme == ShapeScheme::Sph && a.artificial_stress.is_none() && a.potential.is_none();
    let method = a.method.unwrap_or(if closed_form_exists {
        Method::ClosedForm
    } else {
        Method::Linearised
    });
    if method == Method::ClosedForm && !closed_form_exists {
        return Err(CliError::BadInput(
            "--method closed-form exists for --scheme sph without --artificial-stress or \
             --potential only (use --method linearised)"
                .into(),
        ));
    }
    if method == Method::Linearised && (a.symbolic || a.dt.is_some()) {
        return Err(CliError::BadInput(
            "--symbolic and --dt need --method closed-form (SPH without artificial stress)".into(),
        ));
    }
    let kernel = match a.kernel {
        Some(name) => Some(Kernel::new(name, dim)?),
        None => None,
    };
    let (radius, what) = match (&kernel, a.potential) {
        (Some(k), _) => (k.support(), format!("the {} support", k.name())),
        (None, Some(p)) => (
            Potential::new(p).cutoff,
            format!("the {} cut-off", p.as_str()),
        ),
        (None, None) => unreachable!("clap requires --kernel unless --potential"),
    };
    check_neighbours("--spacing", a.spacing, radius, &what, a.lattice)?;
    if let (Some(kernel), true) = (&kernel, a.symbolic) {
        return symbolic(a, kernel);
    }
    if a.format == FormulaFormat::Latex {
        return Err(CliError::BadInput(
            "--format latex needs --symbolic (valid without it: text, json)".into(),
        ));
    }
    let k = a.k.clone().map(|w| w.0).ok_or_else(|| {
        CliError::BadInput(format!(
            "--k is required: {dim} comma-separated components for the {} lattice",
            a.lattice
        ))
    })?;
    check_dimension("--k", &Wavevector(k.clone()), a.lattice)?;
    let kv = std::array::from_fn(|i| k.get(i).copied().unwrap_or(0.0));
    let report = match (method, &kernel) {
        (Method::ClosedForm, Some(kernel)) => closed_form(a, kernel, &lattice, k, &kv)?,
        _ => linearised_report(a, kernel.as_ref(), &lattice, k, &kv)?,
    };
    match a.format {
        FormulaFormat::Json => println!("{}", to_json(&report)),
        _ => println!("{}", text(&report)),
    }
    Ok(())
}

fn closed_form(
    a: &Args,
    kernel: &Kernel,
    lattice: &Lattice,
    k: Vec<f64>,
    kv: &[f64; 3],
) -> Result<Report, CliError> {
    let dim = lattice.dim();
    let disp = LatticeDispersion::new(kernel, lattice, a.spacing).map_err(bad)?;
    let modal = disp.modal(kv);
    let w2 = omega2(&modal, a.stress).map_err(bad)?;
    let amp = match a.dt {
        Some(dt) => Some(amplification_moduli(&modal.at_stress(a.stress), dim, dt).map_err(bad)?),
        None => None,
    };
    Ok(Report {
        kernel: Some(kernel.name().to_string()),
        method: Method::ClosedForm,
        scheme: a.scheme,
        potential: None,
        artificial_stress: None,
        lattice: a.lattice.to_string(),
        spacing: a.spacing,
        stress: a.stress,
        k,
        form: a.form,
        density: a.density,
        rho0: disp.rho0(),
        mass: disp.mass(),
        neighbours: disp.neighbours(),
        growth_rate: growth_rate(w2[0]),
        growth_per_step: amp.as_ref().map(|m| m[0]),
        stable_dt: a.dt.map(|_| w2.iter().map(|&x| stable_dt(x)).collect()),
        omega2: w2,
        omega2_imag: None,
        dt: a.dt,
        amplification: amp,
    })
}

fn linearised_report(
    a: &Args,
    kernel: Option<&Kernel>,
    lattice: &Lattice,
    k: Vec<f64>,
    kv: &[f64; 3],
) -> Result<Report, CliError> {
    let lin = match (a.potential, kernel) {
        (Some(p), _) => LinearisedDispersion::potential(Potential::new(p), lattice, a.spacing),
        (None, Some(kernel)) => {
            let choice = SchemeChoice {
                scheme: a.scheme,
                momentum: match a.form {
                    Form::Symmetric => MomentumName::Symmetric,
                    Form::Paper => MomentumName::Paper,
                },
                artificial_stress: a.artificial_stress.map(|s| (s.epsilon, s.n)),
            };
            LinearisedDispersion::continuum(kernel, lattice, a.spacing, a.stress, choice)
        }
        (None, None) => unreachable!("clap requires --kernel unless --potential"),
    }
    .map_err(bad)?;
    let w2 = lin.omega2(kv).map_err(bad)?;
    Ok(Report {
        kernel: kernel.map(|k| k.name().to_string()),
        method: Method::Linearised,
        scheme: a.scheme,
        potential: a.potential,
        artificial_stress: a.artificial_stress.map(|s| [s.epsilon, f64::from(s.n)]),
        lattice: a.lattice.to_string(),
        spacing: a.spacing,
        stress: a.stress,
        k,
        form: a.form,
        density: a.density,
        rho0: lin.rho0(),
        mass: lin.mass(),
        neighbours: lin.neighbours(),
        growth_rate: lin.growth_rate(&w2),
        omega2: w2.iter().map(|w| w.re).collect(),
        omega2_imag: Some(w2.iter().map(|w| w.im).collect()),
        dt: None,
        amplification: None,
        growth_per_step: None,
        stable_dt: None,
    })
}

fn bad(e: crate::stability::dispersion::StabilityError) -> CliError {
    CliError::BadInput(e.to_string())
}

fn list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.10e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn text(r: &Report) -> String {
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
    if let Some(im) = r
        .omega2_imag
        .as_ref()
        .filter(|im| im.iter().any(|x| *x != 0.0))
    {
        out += &format!("\nomega2 imaginary parts = [{}]", list(im));
    }
    if let (Some(dt), Some(amp), Some(g)) = (r.dt, &r.amplification, r.growth_per_step) {
        out += &format!(
            "\nleapfrog dt = {dt}: |λ| (descending) = [{}], growth per step = {g:.12}",
            list(amp)
        );
        if let Some(lim) = &r.stable_dt {
            let lims: Vec<String> = lim
                .iter()
                .map(|l| l.map_or("none".into(), |x| format!("{x:.6}")))
                .collect();
            out += &format!("\nstable dt limit per mode (2/ω) = [{}]", lims.join(", "));
        }
    }
    out
}

fn symbolic(a: &Args, kernel: &Kernel) -> Result<(), CliError> {
    if a.lattice != LatticeName::Chain {
        return Err(CliError::BadInput(format!(
            "--symbolic is available for the chain only (got --lattice {})",
            a.lattice
        )));
    }
    let form =
        chain_dispersion(kernel, a.spacing).map_err(|e| CliError::BadInput(e.to_string()))?;
    match a.format {
        FormulaFormat::Latex => println!("{}", form.to_latex()),
        FormulaFormat::Text => println!("{} on the chain, {}", kernel.name(), form.to_text()),
        FormulaFormat::Json => {
            #[derive(Serialize)]
            struct Sym {
                kernel: String,
                lo: String,
                hi: Option<String>,
                density: String,
                slope: Vec<String>,
                curvature: Vec<String>,
                text: String,
                latex: String,
            }
            let s = Sym {
                kernel: kernel.name().to_string(),
                lo: form.lo.to_string(),
                hi: form.hi.as_ref().map(ToString::to_string),
                density: form.density.to_text("q"),
                slope: form.slope.iter().map(|p| p.to_text("q")).collect(),
                curvature: form.curvature.iter().map(|p| p.to_text("q")).collect(),
                text: form.to_text(),
                latex: form.to_latex(),
            };
            println!("{}", to_json(&s));
        }
    }
    Ok(())
}
