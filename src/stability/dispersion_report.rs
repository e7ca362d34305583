//! The dispersion relation at one wavevector, as one report: ω² of every branch (closed form
//! or exact linearisation), the growth rate and, for the closed form, the amplification of one
//! step of an integrator (the leapfrog by default). Its JSON keys are a contract of `sphstab dispersion --format json`.

use serde::Serialize;

use super::dispersion::{LatticeDispersion, StabilityError};
use super::eigen::{growth_rate, omega2};
use super::integrators::{amplification_moduli, stable_dt, stable_dt_damped, state_space_rates};
use super::linearised::{LinearisedDispersion, SchemeChoice};
use super::state_space::StateSpaceDispersion;
use super::symbolic::ChainDispersion;
use super::total_lagrangian::{ModeKind, TotalLagrangianChoice, TotalLagrangianDispersion};
use super::transport::transport_modes;
use crate::integrator::IntegratorName;
use crate::kernel::Kernel;
use crate::lattice::Lattice;
use crate::scheme::grad_h::Smoothing;
use crate::scheme::potential::{Potential, PotentialName};
use crate::scheme::shape::ShapeScheme;
use crate::scheme::total_lagrangian::Constitutive;
use crate::scheme::{DensityDiffusion, DiffusionForm, MomentumName};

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
    /// a_i = Σ m (σ_i + σ_j)/(ρ_i ρ_j) ∇W (the paper's EQ 11).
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

/// What is analysed: a kernel scheme or a pair-potential chain.
#[derive(Debug, Clone, Copy)]
pub enum Subject<'a> {
    /// SPH or another shape-function scheme with this kernel.
    Kernel {
        /// The kernel (built for the lattice's dimension).
        kernel: &'a Kernel,
        /// The scheme.
        scheme: ShapeScheme,
        /// Monaghan's artificial stress (ε, n).
        artificial_stress: Option<(f64, i32)>,
    },
    /// A nearest-neighbour chain of this potential (spacing in units of its equilibrium).
    Potential(PotentialName),
}

/// One point of the dispersion relation to evaluate.
#[derive(Debug, Clone)]
pub struct DispersionPoint<'a> {
    /// Kernel scheme or potential.
    pub subject: Subject<'a>,
    /// The lattice.
    pub lattice: &'a Lattice,
    /// Spacing q = Δx/h.
    pub spacing: f64,
    /// Background stress s = σ0/(ρ0c²) (kernel schemes).
    pub stress: f64,
    /// Wavevector, one component per dimension (units of 1/Δx).
    pub k: Vec<f64>,
    /// Momentum form.
    pub form: Form,
    /// Density evaluation (reported; the same D(k)).
    pub density: Density,
    /// Step Δt (units h/c) for the amplification (closed form only).
    pub dt: Option<f64>,
    /// The integrator of the amplification.
    pub integrator: IntegratorName,
    /// Monaghan's artificial viscosity α, as the damping `C(k)` of
    /// [`LatticeDispersion::viscous_damping`] (closed form only).
    pub viscosity: Option<f64>,
    /// δ-SPH density diffusion (with continuity density; the state-space linearisation of
    /// [`StateSpaceDispersion`]).
    pub diffusion: Option<DensityDiffusion>,
    /// The transport-velocity formulation's background pressure `p_b` (units ρ0c²), with
    /// `dt` the step of its correction ([`super::transport`]; closed form only).
    pub transport: Option<f64>,
    /// Fixed h, or grad-h (the lattice's h is its own, with η = (ρ0/m)^{1/d}; linearised
    /// only, [`super::grad_h`] is its closed form).
    pub smoothing: Smoothing,
    /// The law, ν and hourglass coefficient of scheme total-lagrangian (ignored otherwise;
    /// `stress` is then the Cauchy stress of the stretched body, [`super::total_lagrangian`]).
    pub total_lagrangian: TotalLagrangianChoice,
}

impl Subject<'_> {
    /// The interaction radius (a kernel's support or a potential's cut-off, units of h) and
    /// its name in messages ("the cubic-spline support").
    pub fn radius(&self) -> (f64, String) {
        match self {
            Subject::Kernel { kernel, .. } => {
                (kernel.support(), format!("the {} support", kernel.name()))
            }
            Subject::Potential(p) => (
                crate::scheme::potential::Potential::new(*p).cutoff,
                format!("the {} cut-off", p.as_str()),
            ),
        }
    }
}

impl DispersionPoint<'_> {
    /// The checks across inputs, as one line naming the CLI's flags: the spacing within the
    /// neighbour limit ([`crate::limits::check_neighbours`]), one k component per dimension,
    /// and `requested` (default: the closed form where it exists) with the inputs only the
    /// closed form takes (`dt`, `viscosity`, and `symbolic` when asked for). Returns the method.
    pub fn checked_method(
        &self,
        requested: Option<Method>,
        symbolic: bool,
    ) -> Result<Method, crate::limits::LimitError> {
        use crate::limits::{LimitError, check_dimension, check_neighbours};
        if let Subject::Kernel {
            scheme: ShapeScheme::TotalLagrangian,
            artificial_stress,
            ..
        } = self.subject
        {
            let clash = if artificial_stress.is_some() {
                Some("--artificial-stress")
            } else if self.viscosity.is_some() {
                Some("--viscosity")
            } else if self.diffusion.is_some() || self.density != Density::Summation {
                Some("--density continuity or --density-diffusion")
            } else if self.transport.is_some() {
                Some("--transport-velocity")
            } else if self.smoothing != Smoothing::Fixed {
                Some("--smoothing grad-h")
            } else if self.form != Form::Symmetric {
                Some("--form paper")
            } else if self.dt.is_some() || symbolic {
                Some("--dt or --symbolic")
            } else {
                None
            };
            if let Some(what) = clash {
                return Err(LimitError(format!(
                    "--scheme total-lagrangian (an elastic solid, no density equation) does not \
                     take {what}"
                )));
            }
        }
        let exists = Method::closed_form_exists(&self.subject)
            && self.diffusion.is_none()
            && self.smoothing == Smoothing::Fixed;
        if self.smoothing == Smoothing::GradH {
            let clash = if matches!(self.subject, Subject::Potential(_)) {
                Some("--potential")
            } else if self.transport.is_some() {
                Some("--transport-velocity")
            } else if self.diffusion.is_some() || self.density != Density::Summation {
                Some("--density continuity")
            } else if self.dt.is_some() || self.viscosity.is_some() || symbolic {
                Some("--dt, --viscosity or --symbolic")
            } else if requested == Some(Method::ClosedForm) {
                Some("--method closed-form")
            } else {
                None
            };
            if let Some(what) = clash {
                return Err(LimitError(format!(
                    "--smoothing grad-h (summation density, linearised) does not take {what}"
                )));
            }
        }
        if self.transport.is_some() {
            if self.dt.is_none() {
                return Err(LimitError(
                    "--transport-velocity needs --dt: the drift correction is (Δt/2) â".into(),
                ));
            }
            if !exists || requested == Some(Method::Linearised) {
                return Err(LimitError(
                    "--transport-velocity is analysed in closed form: --scheme sph without \
                     --artificial-stress, --potential or --density-diffusion"
                        .into(),
                ));
            }
            if self.density != Density::Summation || self.viscosity.is_some() {
                return Err(LimitError(
                    "--transport-velocity runs with summation density and no --viscosity".into(),
                ));
            }
        }
        if self.diffusion.is_some() {
            if self.density != Density::Continuity {
                return Err(LimitError(
                    "--density-diffusion acts on an integrated density: add --density continuity"
                        .into(),
                ));
            }
            if matches!(self.subject, Subject::Potential(_)) {
                return Err(LimitError(
                    "--density-diffusion applies to a kernel scheme, not --potential".into(),
                ));
            }
            if requested == Some(Method::ClosedForm) {
                return Err(LimitError(
                    "--density-diffusion is analysed by --method linearised (the state-space \
                     linearisation)"
                        .into(),
                ));
            }
        }
        let method = requested.unwrap_or(if exists {
            Method::ClosedForm
        } else {
            Method::Linearised
        });
        if method == Method::ClosedForm && !exists {
            return Err(LimitError(
                "--method closed-form exists for --scheme sph without --artificial-stress or \
                 --potential only (use --method linearised)"
                    .into(),
            ));
        }
        if method == Method::Linearised
            && (symbolic || self.dt.is_some() || self.viscosity.is_some())
        {
            return Err(LimitError(
                "--symbolic, --dt and --viscosity need --method closed-form (SPH without \
                 artificial stress)"
                    .into(),
            ));
        }
        let (radius, what) = self.subject.radius();
        check_neighbours(
            "--spacing",
            self.spacing,
            radius,
            &what,
            self.lattice.name(),
        )?;
        if !symbolic {
            check_dimension(
                "--k",
                &crate::limits::Wavevector(self.k.clone()),
                self.lattice.name(),
            )?;
        }
        Ok(method)
    }
}

impl Method {
    /// Whether the closed form exists for `subject`: SPH without artificial stress, and
    /// total Lagrangian SPH ([`super::total_lagrangian`]).
    pub fn closed_form_exists(subject: &Subject<'_>) -> bool {
        matches!(
            subject,
            Subject::Kernel {
                scheme: ShapeScheme::Sph | ShapeScheme::TotalLagrangian,
                artificial_stress: None,
                ..
            }
        )
    }
}

/// The report (JSON keys are a contract).
#[derive(Debug, Clone, Serialize)]
pub struct DispersionReport {
    /// Kernel name (none for a potential).
    pub kernel: Option<String>,
    /// How D(k) was obtained.
    pub method: Method,
    /// The shape-function scheme.
    pub scheme: ShapeScheme,
    /// The potential, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub potential: Option<PotentialName>,
    /// Artificial stress [ε, n].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub artificial_stress: Option<[f64; 2]>,
    /// Lattice name.
    pub lattice: String,
    /// q = Δx/h.
    pub spacing: f64,
    /// s = σ0/(ρ0c²).
    pub stress: f64,
    /// k (units of 1/Δx).
    pub k: Vec<f64>,
    /// Momentum form.
    pub form: Form,
    /// Density evaluation.
    pub density: Density,
    /// Fixed h or grad-h.
    pub smoothing: Smoothing,
    /// grad-h's η of the lattice, `(ρ0/m)^{1/d}` (with grad-h).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eta: Option<f64>,
    /// The lattice's summation density ρ0.
    pub rho0: f64,
    /// Particle mass.
    pub mass: f64,
    /// Neighbours in the half shell summed over.
    pub neighbours: usize,
    /// ω² ascending (real parts; units c²/h²).
    pub omega2: Vec<f64>,
    /// Imaginary parts of ω² (linearised).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub omega2_imag: Option<Vec<f64>>,
    /// γ = √max(0, −ω²_min) (units c/h); with viscosity, the largest `Re λ` of the
    /// state-space problem, or 0.
    pub growth_rate: f64,
    /// The artificial viscosity's α.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub viscosity: Option<f64>,
    /// δ-SPH's δ.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density_diffusion: Option<f64>,
    /// The transport velocity's background pressure (units ρ0c²).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transport_velocity: Option<f64>,
    /// δ-SPH's form of the diffusion term.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diffusion_form: Option<DiffusionForm>,
    /// With viscosity: each of the `2d` modes of the state-space problem
    /// `Ẏ = [[0, I], [−D, −C]] Y`, `−Re λ` (c/h, positive when it decays), ascending; with
    /// density diffusion, each of the `2d + 1` modes of [`StateSpaceDispersion`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping_rate: Option<Vec<f64>>,
    /// What becomes of each branch of ω² (linearised, and total Lagrangian SPH): growing
    /// (ω² < 0 or complex), neutral (ω² = 0 to round-off: a zero-energy mode) or oscillating.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mode_kind: Option<Vec<ModeKind>>,
    /// Total Lagrangian SPH: the background stretch λ (F0 = λ I) that gives the stress.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stretch: Option<f64>,
    /// Total Lagrangian SPH: the law.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub constitutive: Option<Constitutive>,
    /// Total Lagrangian SPH: Poisson's ratio (2D and 3D).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub poisson_ratio: Option<f64>,
    /// Total Lagrangian SPH: the hourglass coefficient (0: none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hourglass: Option<f64>,
    /// With viscosity: `|Im λ|` of the same modes (c/h).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frequency: Option<Vec<f64>>,
    /// The step of the amplification (with the transport velocity: of its correction, and no
    /// amplification is reported).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// The integrator of the amplification (with `dt`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub integrator: Option<IntegratorName>,
    /// Moduli |λ| of the integrator's amplification matrix, descending.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub amplification: Option<Vec<f64>>,
    /// The largest |λ|.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub growth_per_step: Option<f64>,
    /// Per mode, the integrator's stability limit θ_c/ω (2/ω for the leapfrog; none for
    /// ω² ≤ 0 or an integrator with no stable step). Undamped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stable_dt: Option<Vec<Option<f64>>>,
    /// With viscosity and `dt`: the largest stable step of the damped Bloch mode, all its
    /// branches together ([`stable_dt_damped`]); null when no step is stable.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stable_dt_damped: Option<Option<f64>>,
}

/// Evaluates `p` by `method`: [`Method::ClosedForm`] needs
/// [`Method::closed_form_exists`]; [`Method::Linearised`] ignores `dt` and `viscosity`.
pub fn dispersion_report(
    p: &DispersionPoint<'_>,
    method: Method,
) -> Result<DispersionReport, StabilityError> {
    let kv: [f64; 3] = std::array::from_fn(|i| p.k.get(i).copied().unwrap_or(0.0));
    let (kernel, scheme, artificial_stress, potential) = match p.subject {
        Subject::Kernel {
            kernel,
            scheme,
            artificial_stress,
        } => (Some(kernel), scheme, artificial_stress, None),
        Subject::Potential(name) => (None, ShapeScheme::Sph, None, Some(name)),
    };
    let base = |rho0: f64, mass: f64, neighbours| DispersionReport {
        kernel: kernel.map(|k| k.name().to_string()),
        method,
        scheme,
        potential,
        artificial_stress: artificial_stress.map(|(e, n)| [e, f64::from(n)]),
        lattice: p.lattice.name().to_string(),
        spacing: p.spacing,
        stress: p.stress,
        k: p.k.clone(),
        form: p.form,
        density: p.density,
        smoothing: p.smoothing,
        eta: (p.smoothing == Smoothing::GradH)
            .then(|| (rho0 / mass).powf(1.0 / p.lattice.dim() as f64)),
        rho0,
        mass,
        neighbours,
        omega2: Vec::new(),
        omega2_imag: None,
        growth_rate: 0.0,
        dt: None,
        integrator: None,
        amplification: None,
        growth_per_step: None,
        stable_dt: None,
        viscosity: None,
        density_diffusion: p.diffusion.map(|d| d.delta),
        transport_velocity: p.transport,
        diffusion_form: p.diffusion.map(|d| d.form),
        damping_rate: None,
        frequency: None,
        stable_dt_damped: None,
        mode_kind: None,
        stretch: None,
        constitutive: None,
        poisson_ratio: None,
        hourglass: None,
    };
    if let (ShapeScheme::TotalLagrangian, Some(kernel)) = (scheme, kernel) {
        let c = p.total_lagrangian;
        let tl = TotalLagrangianDispersion::new(kernel, p.lattice, p.spacing, p.stress, c)?;
        let (w2, imag, floor) = match method {
            Method::ClosedForm => (tl.omega2(&kv), None, tl.omega2_roundoff()),
            Method::Linearised => {
                let lin = LinearisedDispersion::total_lagrangian(
                    kernel, p.lattice, p.spacing, p.stress, c,
                )?;
                let w = lin.omega2(&kv)?;
                (
                    w.iter().map(|w| w.re).collect::<Vec<_>>(),
                    Some(w.iter().map(|w| w.im).collect::<Vec<_>>()),
                    lin.omega2_roundoff(),
                )
            }
        };
        let kinds: Vec<ModeKind> = w2
            .iter()
            .enumerate()
            .map(|(i, &re)| ModeKind::of(re, imag.as_ref().map_or(0.0, |v| v[i]), floor))
            .collect();
        let growth = w2
            .iter()
            .zip(&kinds)
            .filter(|(_, k)| **k == ModeKind::Growing)
            .map(|(&re, _)| (-re).max(0.0).sqrt())
            .fold(0.0, f64::max);
        let dim = p.lattice.dim();
        let volume = p.spacing.powi(dim as i32);
        let neighbours = p
            .lattice
            .half_shell(kernel.support() / p.spacing * (1.0 + 1e-12) + 1e-12)
            .iter()
            .filter(|r| crate::lattice::norm(r) * p.spacing < kernel.support())
            .count()
            * 2;
        return Ok(DispersionReport {
            omega2: w2,
            omega2_imag: imag,
            growth_rate: growth,
            mode_kind: Some(kinds),
            stretch: Some(tl.stretch()),
            constitutive: Some(c.law),
            poisson_ratio: (dim > 1).then_some(c.poisson_ratio),
            hourglass: Some(c.hourglass),
            ..base(1.0, volume, neighbours)
        });
    }
    match (method, kernel) {
        (Method::ClosedForm, Some(kernel)) if Method::closed_form_exists(&p.subject) => {
            let disp = LatticeDispersion::new(kernel, p.lattice, p.spacing)?;
            let modal = disp.modal(&kv);
            let w2 = omega2(&modal, p.stress)?;
            let d = modal.at_stress(p.stress);
            let dim = p.lattice.dim();
            if let (Some(pb), Some(dt)) = (p.transport, p.dt) {
                let modes = transport_modes(&modal, p.stress, pb, dt)?;
                return Ok(DispersionReport {
                    growth_rate: modes.first().map_or(0.0, |m| (-m.damping_rate).max(0.0)),
                    omega2: w2,
                    dt: p.dt,
                    damping_rate: Some(modes.iter().map(|m| m.damping_rate).collect()),
                    frequency: Some(modes.iter().map(|m| m.frequency).collect()),
                    ..base(disp.rho0(), disp.mass(), disp.neighbours())
                });
            }
            let c = p.viscosity.map(|alpha| disp.viscous_damping(&kv, alpha));
            let amp = match p.dt {
                Some(dt) => Some(amplification_moduli(p.integrator, &d, c.as_ref(), dim, dt)?),
                None => None,
            };
            let rates = match &c {
                Some(c) => Some(state_space_rates(&d, Some(c), dim)?),
                None => None,
            };
            let stable_dt_damped = match (&c, p.dt) {
                (Some(c), Some(_)) => Some(stable_dt_damped(p.integrator, &d, Some(c), dim)?),
                _ => None,
            };
            Ok(DispersionReport {
                growth_rate: match &rates {
                    Some(r) => (-r[0].0).max(0.0),
                    None => growth_rate(w2[0]),
                },
                growth_per_step: amp.as_ref().map(|m| m[0]),
                stable_dt: p
                    .dt
                    .map(|_| w2.iter().map(|&x| stable_dt(p.integrator, x)).collect()),
                integrator: p.dt.map(|_| p.integrator),
                omega2: w2,
                dt: p.dt,
                amplification: amp,
                viscosity: p.viscosity,
                damping_rate: rates.as_ref().map(|r| r.iter().map(|x| x.0).collect()),
                frequency: rates.as_ref().map(|r| r.iter().map(|x| x.1).collect()),
                stable_dt_damped,
                ..base(disp.rho0(), disp.mass(), disp.neighbours())
            })
        }
        _ => {
            let lin = match (potential, kernel) {
                (Some(name), _) => {
                    LinearisedDispersion::potential(Potential::new(name), p.lattice, p.spacing)
                }
                (None, Some(kernel)) => LinearisedDispersion::continuum(
                    kernel,
                    p.lattice,
                    p.spacing,
                    p.stress,
                    SchemeChoice {
                        smoothing: p.smoothing,
                        ..choice_of(scheme, p.form, artificial_stress)
                    },
                ),
                (None, None) => unreachable!("a subject is a kernel or a potential"),
            }?;
            let w2 = lin.omega2(&kv)?;
            let diffused = match (p.diffusion, kernel) {
                (Some(dd), Some(kernel)) => Some(
                    StateSpaceDispersion::continuum(
                        kernel,
                        p.lattice,
                        p.spacing,
                        p.stress,
                        choice_of(scheme, p.form, artificial_stress),
                        Some(dd),
                    )?
                    .modes(&kv)?,
                ),
                _ => None,
            };
            let floor = lin.omega2_roundoff();
            Ok(DispersionReport {
                method: Method::Linearised,
                mode_kind: diffused
                    .is_none()
                    .then(|| w2.iter().map(|w| ModeKind::of(w.re, w.im, floor)).collect()),
                growth_rate: match &diffused {
                    Some(m) => m.first().map_or(0.0, |m| (-m.damping_rate).max(0.0)),
                    None => lin.growth_rate(&w2),
                },
                damping_rate: diffused
                    .as_ref()
                    .map(|m| m.iter().map(|x| x.damping_rate).collect()),
                frequency: diffused
                    .as_ref()
                    .map(|m| m.iter().map(|x| x.frequency).collect()),
                omega2: w2.iter().map(|w| w.re).collect(),
                omega2_imag: Some(w2.iter().map(|w| w.im).collect()),
                ..base(lin.rho0(), lin.mass(), lin.neighbours())
            })
        }
    }
}

fn choice_of(
    scheme: ShapeScheme,
    form: Form,
    artificial_stress: Option<(f64, i32)>,
) -> SchemeChoice {
    SchemeChoice {
        scheme,
        momentum: match form {
            Form::Symmetric => MomentumName::Symmetric,
            Form::Paper => MomentumName::Paper,
        },
        artificial_stress,
        smoothing: Smoothing::Fixed,
    }
}

/// The closed form of a chain's dispersion relation as a report (JSON keys are a contract of
/// `sphstab dispersion --symbolic --format json`).
#[derive(Debug, Clone, Serialize)]
pub struct SymbolicReport {
    /// Kernel name.
    pub kernel: String,
    /// The q-interval's lower end (exact).
    pub lo: String,
    /// Its upper end (none past the support).
    pub hi: Option<String>,
    /// ρ0(q).
    pub density: String,
    /// The slope polynomials.
    pub slope: Vec<String>,
    /// The curvature polynomials.
    pub curvature: Vec<String>,
    /// The whole form as text.
    pub text: String,
    /// The whole form as LaTeX.
    pub latex: String,
}

impl SymbolicReport {
    /// The report of `form`, the closed form of `kernel`'s chain.
    pub fn new(kernel: &Kernel, form: &ChainDispersion) -> SymbolicReport {
        SymbolicReport {
            kernel: kernel.name().to_string(),
            lo: form.lo.to_string(),
            hi: form.hi.as_ref().map(ToString::to_string),
            density: form.density.to_text("q"),
            slope: form.slope.iter().map(|p| p.to_text("q")).collect(),
            curvature: form.curvature.iter().map(|p| p.to_text("q")).collect(),
            text: form.to_text(),
            latex: form.to_latex(),
        }
    }
}
