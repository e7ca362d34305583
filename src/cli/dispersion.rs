//! `sphstab dispersion`: ω² of every branch at one wavevector, and the leapfrog's amplification.

use serde::Serialize;

use super::args::{
    FormulaFormat, Wavevector, finite, kernel_name, lattice_name, positive, wavevector,
};
use super::{CliError, to_json};
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName};
use crate::stability::dispersion::LatticeDispersion;
use crate::stability::eigen::{growth_rate, omega2};
use crate::stability::leapfrog::{amplification_moduli, stable_dt};
use crate::stability::symbolic::chain_dispersion;

/// The dispersion relation ω²(k) of SPH on a uniform lattice.
///
/// Linearised about the lattice at spacing q = Δx/h with density ρ0 (the lattice's summation
/// density) and background stress s = σ0/(ρ0c²) (positive in tension); k in units of 1/Δx
/// (a chain's zone boundary is k = π). Prints the eigenvalues ω² of D(k) (ascending, units
/// c²/h²) and the growth rate γ = √max(0, −ω²_min). With --dt, also the moduli of the leapfrog
/// amplification matrix and the growth factor per step. With --symbolic (chain, polynomial
/// kernels), the closed form on the q-interval holding the spacing.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Kernel name.
    #[arg(long, value_parser = kernel_name)]
    pub kernel: KernelName,
    /// Lattice: chain, square, hexagonal, sc, bcc, fcc.
    #[arg(long, value_parser = lattice_name, default_value = "chain")]
    pub lattice: LatticeName,
    /// Spacing q = Δx/h (> 0).
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    pub spacing: f64,
    /// Background stress s = σ0/(ρ0c²), positive in tension.
    #[arg(long, value_parser = finite, default_value_t = 0.0, allow_hyphen_values = true)]
    pub stress: f64,
    /// Wavevector K1[,K2[,K3]] in units of 1/Δx, one component per dimension.
    #[arg(long, value_parser = wavevector, allow_hyphen_values = true)]
    pub k: Option<Wavevector>,
    /// Momentum equation: symmetric (σ_i/ρ_i² + σ_j/ρ_j²) or paper (the seed's EQ 11).
    #[arg(long, value_enum, default_value_t = Form::Symmetric)]
    pub form: Form,
    /// Density: summation, or continuity (same D(k) plus a neutral density mode).
    #[arg(long, value_enum, default_value_t = Density::Summation)]
    pub density: Density,
    /// Leapfrog step Δt (units h/c) for the amplification matrix.
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Print the closed form (chain, polynomial kernels) instead of numbers.
    #[arg(long)]
    pub symbolic: bool,
    /// Output format (latex only with --symbolic).
    #[arg(long, value_enum, default_value_t = FormulaFormat::Text)]
    pub format: FormulaFormat,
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
    kernel: String,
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
    let kernel = Kernel::new(a.kernel, dim)?;
    if a.symbolic {
        return symbolic(a, &kernel);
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
    if k.len() != dim {
        return Err(CliError::BadInput(format!(
            "--k {} has {} components; the {} lattice needs {dim}",
            k.iter().map(f64::to_string).collect::<Vec<_>>().join(","),
            k.len(),
            a.lattice
        )));
    }
    let disp = LatticeDispersion::new(&kernel, &lattice, a.spacing).map_err(bad)?;
    let kv = std::array::from_fn(|i| k.get(i).copied().unwrap_or(0.0));
    let modal = disp.modal(&kv);
    let w2 = omega2(&modal, a.stress).map_err(bad)?;
    let amp = match a.dt {
        Some(dt) => Some(amplification_moduli(&modal.at_stress(a.stress), dim, dt).map_err(bad)?),
        None => None,
    };
    let report = Report {
        kernel: kernel.name().to_string(),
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
        dt: a.dt,
        amplification: amp,
    };
    match a.format {
        FormulaFormat::Json => println!("{}", to_json(&report)),
        _ => println!("{}", text(&report)),
    }
    Ok(())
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
    let mut out = format!(
        "{} on the {} lattice, q = {}, s = {}, k = ({}) /Δx  [{:?} form, {:?} density]\n\
         rho0 = {:.12}, m = {}, neighbours = {}\n\
         omega2 (ascending, c²/h²) = [{}]\n\
         growth rate = {:.10e} c/h",
        r.kernel,
        r.lattice,
        r.spacing,
        r.stress,
        r.k.iter()
            .map(f64::to_string)
            .collect::<Vec<_>>()
            .join(", "),
        r.form,
        r.density,
        r.rho0,
        r.mass,
        r.neighbours,
        list(&r.omega2),
        r.growth_rate
    );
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
