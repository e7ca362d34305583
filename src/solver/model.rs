//! What a simulation computes: the kernel, the material (fluid, or elastic solid) and the
//! effects a scene names. Anything not named here is not computed at all.

use std::sync::Arc;

use super::particles::Domain;
use crate::integrator::IntegratorName;
use crate::kernel::Kernel;
use crate::lattice::Vec3;
use crate::scheme::forces::{Continuum, Interaction};
use crate::scheme::grad_h::GradH;
use crate::scheme::potential::Potential;
use crate::scheme::shape::{ShapeError, ShapeScheme};
use crate::scheme::total_lagrangian::{Constitutive, Reference, TotalLagrangian};
use crate::scheme::{
    ArtificialStress, ArtificialViscosity, DensityDiffusion, DensityForm, Elastic, LinearEos,
    MomentumName, TransportVelocity,
};

/// A discretisation: kernel and smoothing length, material, effects.
#[derive(Clone, Debug)]
pub struct Model {
    /// The kernel (of the scene's dimension).
    pub kernel: Kernel,
    /// Smoothing length h (the solver's length unit is free; h = 1 in the analysis).
    pub h: f64,
    /// Equation of state of the isotropic stress (for a solid: `c0² = K/ρ0`, zero in 1D).
    pub eos: LinearEos,
    /// Density evaluation.
    pub density: DensityForm,
    /// Momentum equation (solids: symmetric only).
    pub momentum: MomentumName,
    /// Elastic solid: Hooke's law with the Jaumann rate for the deviatoric stress, if named.
    pub elastic: Option<Elastic>,
    /// Artificial viscosity, if named.
    pub viscosity: Option<ArtificialViscosity>,
    /// Artificial stress, if named.
    pub artificial_stress: Option<ArtificialStress>,
    /// XSPH velocity smoothing ε of the drift (Monaghan 1989), if named.
    pub xsph: Option<f64>,
    /// δ-SPH density diffusion in the continuity equation, if named
    /// ([`crate::scheme::continuity`]; continuity density only).
    pub density_diffusion: Option<DensityDiffusion>,
    /// The transport-velocity formulation's background pressure, if named: the drift is
    /// `v + (Δt/2) â` ([`crate::scheme::transport`]; kick-drift-kick only).
    pub transport_velocity: Option<TransportVelocity>,
    /// A uniform body force per unit mass, if named.
    pub body_force: Option<Vec3>,
    /// The shape-function scheme of the momentum equation (`sph` runs the solver's own SPH
    /// loops; the others the generic pair forces of [`crate::scheme::forces`]).
    pub scheme: ShapeScheme,
    /// A pair potential instead of a continuum stress, if named (the kernel then only sets
    /// the neighbour radius `κh`, which must cover the cut-off).
    pub potential: Option<Potential>,
    /// The time integrator ([`crate::integrator`]; kick-drift-kick by default).
    pub integrator: IntegratorName,
    /// Variable smoothing lengths with grad-h terms, if named ([`crate::scheme::grad_h`]:
    /// a fluid with summation density and scheme sph; `h` is then the nominal smoothing
    /// length, and the neighbour search covers [`crate::scheme::grad_h::H_RANGE`]` h`).
    pub grad_h: Option<GradH>,
    /// Total Lagrangian SPH of an elastic solid, if named (scheme `total-lagrangian`; then
    /// `elastic` is `None`: the solid's constants are here, and no stress rate is integrated).
    pub total_lagrangian: Option<TotalLagrangianModel>,
}

/// Total Lagrangian SPH in the solver ([`crate::scheme::total_lagrangian`]).
#[derive(Clone, Debug)]
pub struct TotalLagrangianModel {
    /// The elastic constants.
    pub elastic: Elastic,
    /// The law that gives P from F.
    pub law: Constitutive,
    /// Ganzenmüller's hourglass coefficient α (0: none).
    pub hourglass: f64,
    /// The reference configuration and the box the current positions live in: taken by
    /// [`super::simulation::Simulation::new`] from the particles at t = 0 and their box when
    /// `None` (a caller may give a stretched body its own unstretched reference).
    pub reference: Option<(Arc<Reference>, Domain)>,
}

impl TotalLagrangianModel {
    /// The scheme over the reference (`None` before it is set).
    pub fn scheme(&self) -> Option<(TotalLagrangian, &Domain)> {
        self.reference.as_ref().map(|(r, d)| {
            (
                TotalLagrangian {
                    elastic: self.elastic,
                    law: self.law,
                    hourglass: self.hourglass,
                    reference: r.clone(),
                },
                d,
            )
        })
    }
}

impl Model {
    /// A fluid with the given kernel, smoothing length, equation of state and density, the
    /// symmetric momentum form, scheme sph and no optional effect (set fields to add them).
    pub fn fluid(kernel: Kernel, h: f64, eos: LinearEos, density: DensityForm) -> Model {
        Model {
            kernel,
            h,
            eos,
            density,
            momentum: MomentumName::Symmetric,
            elastic: None,
            viscosity: None,
            artificial_stress: None,
            xsph: None,
            density_diffusion: None,
            transport_velocity: None,
            body_force: None,
            scheme: ShapeScheme::Sph,
            potential: None,
            integrator: IntegratorName::KickDriftKick,
            grad_h: None,
            total_lagrangian: None,
        }
    }

    /// True when the accelerations come from the generic pair forces (a scheme other than
    /// `sph`, or a pair potential).
    pub fn generic_forces(&self) -> bool {
        self.scheme != ShapeScheme::Sph || self.potential.is_some() || self.grad_h.is_some()
    }

    /// The smoothing length the neighbour search covers: `h`, or with grad-h the largest a
    /// particle may take, [`crate::scheme::grad_h::H_RANGE`]` h`.
    pub fn search_h(&self) -> f64 {
        match self.grad_h {
            Some(_) => crate::scheme::grad_h::H_RANGE * self.h,
            None => self.h,
        }
    }

    /// The interaction the generic pair forces evaluate (total Lagrangian SPH's once its
    /// reference is set: its links are then the reference links).
    pub fn interaction(&self) -> Interaction {
        if let Some((scheme, _)) = self.total_lagrangian.as_ref().and_then(|t| t.scheme()) {
            return Interaction::TotalLagrangian(Box::new(scheme));
        }
        match self.potential {
            Some(p) => Interaction::Potential(p),
            None => Interaction::Continuum(Box::new(Continuum {
                kernel: self.kernel.clone(),
                h: self.h,
                eos: self.eos,
                momentum: self.momentum,
                scheme: self.scheme,
                artificial_stress: self.artificial_stress,
                reference: None,
                grad_h: self.grad_h,
            })),
        }
    }

    /// Refuses XSPH with an integrator other than kick-drift-kick, and the combinations the
    /// generic pair forces do not implement: a solid, artificial
    /// viscosity, or a potential whose cut-off the neighbour radius does not cover.
    pub fn check_scheme(&self) -> Result<(), ShapeError> {
        if self.xsph.is_some() && self.integrator != IntegratorName::KickDriftKick {
            return Err(ShapeError::Unsupported(format!(
                "XSPH drifts with a corrected velocity, which only the kick-drift-kick step \
                 implements (got integrator {})",
                self.integrator
            )));
        }
        if self.transport_velocity.is_some() {
            if self.integrator != IntegratorName::KickDriftKick {
                return Err(ShapeError::Unsupported(format!(
                    "the transport velocity drifts with v + (Δt/2) â, which only the \
                     kick-drift-kick step implements (got integrator {})",
                    self.integrator
                )));
            }
            if self.elastic.is_some() || self.density != DensityForm::Summation {
                return Err(ShapeError::Unsupported(
                    "the transport-velocity formulation runs a fluid with summation density".into(),
                ));
            }
        }
        if self.density_diffusion.is_some()
            && (self.density != DensityForm::Continuity || self.elastic.is_some())
        {
            return Err(ShapeError::Unsupported(
                "density diffusion acts on a fluid's continuity density (the density form is \
                 summation, or the material a solid)"
                    .into(),
            ));
        }
        if self.grad_h.is_some()
            && (self.density != DensityForm::Summation
                || self.xsph.is_some()
                || self.transport_velocity.is_some())
        {
            return Err(ShapeError::Unsupported(
                "grad-h runs a fluid with summation density, without XSPH or the transport \
                 velocity (they assume one fixed h)"
                    .into(),
            ));
        }
        if self.scheme == ShapeScheme::TotalLagrangian || self.total_lagrangian.is_some() {
            return self.check_total_lagrangian();
        }
        if !self.generic_forces() {
            return Ok(());
        }
        let what = match self.potential {
            Some(_) => "a pair potential".to_string(),
            None => format!("scheme {}", self.scheme),
        };
        if self.elastic.is_some() {
            return Err(ShapeError::Unsupported(format!(
                "{what} runs on fluids only (the elastic solid needs scheme sph)"
            )));
        }
        if self.viscosity.is_some() {
            return Err(ShapeError::Unsupported(format!(
                "{what} takes no artificial viscosity (only scheme sph does)"
            )));
        }
        if let Some(p) = self.potential {
            let radius = self.kernel.support() * self.h;
            if radius < p.cutoff {
                return Err(ShapeError::Unsupported(format!(
                    "the neighbour radius {radius} is below the potential's cut-off {} \
                     (raise h to at least {})",
                    p.cutoff,
                    p.cutoff / self.kernel.support()
                )));
            }
        }
        // Artificial stress with MLS is refused by the pair forces themselves.
        Ok(())
    }

    /// Total Lagrangian SPH needs its solid (and scheme `total-lagrangian`), and takes none of
    /// the fluid's or the Eulerian solid's effects.
    fn check_total_lagrangian(&self) -> Result<(), ShapeError> {
        if self.scheme != ShapeScheme::TotalLagrangian || self.total_lagrangian.is_none() {
            return Err(ShapeError::Unsupported(
                "scheme total-lagrangian needs an elastic solid (material kind = \"solid\")".into(),
            ));
        }
        let clash = [
            (self.elastic.is_some(), "the Eulerian solid's stress rate"),
            (self.viscosity.is_some(), "artificial viscosity"),
            (self.artificial_stress.is_some(), "artificial stress"),
            (self.xsph.is_some(), "XSPH"),
            (self.density_diffusion.is_some(), "density diffusion"),
            (self.transport_velocity.is_some(), "the transport velocity"),
            (self.grad_h.is_some(), "grad-h"),
            (self.potential.is_some(), "a pair potential"),
        ];
        match clash.iter().find(|c| c.0) {
            Some((_, what)) => Err(ShapeError::Unsupported(format!(
                "scheme total-lagrangian takes no {what} (its kernels are fixed in the reference \
                 configuration; --hourglass is its stabilisation)"
            ))),
            None => Ok(()),
        }
    }

    /// The sound speed in the artificial viscosity: the equation of state's c (for a solid the
    /// bulk sound speed, as in Gray, Monaghan & Swift), the bar speed `sqrt(E/ρ0)` in 1D.
    pub fn sound_speed(&self) -> f64 {
        match self.elastic {
            Some(e) if self.kernel.dim() == 1 => e.wave_speed(1, self.eos.rho0),
            _ => self.eos.c,
        }
    }

    /// The fastest signal for the CFL step: c of a fluid, the P-wave (or bar) speed of a solid.
    pub fn wave_speed(&self) -> f64 {
        match (self.elastic, &self.total_lagrangian) {
            (Some(e), _) => e.wave_speed(self.kernel.dim(), self.eos.rho0),
            (None, Some(tl)) => tl.elastic.wave_speed(self.kernel.dim(), self.eos.rho0),
            (None, None) => self.eos.c,
        }
    }
}

/// How many times each effect's code ran (once per evaluation of the right-hand side that
/// includes it): a structural record that an effect a scene does not name costs nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct EffectCounts {
    /// Summation-density passes.
    pub summation_density: u64,
    /// Continuity-density rate passes.
    pub continuity_density: u64,
    /// Continuity-density rate passes that included δ-SPH density diffusion.
    #[serde(default)]
    pub density_diffusion: u64,
    /// Drifts corrected by the transport velocity.
    #[serde(default)]
    pub transport_velocity: u64,
    /// Velocity-gradient passes (elastic stress rate).
    pub velocity_gradient: u64,
    /// Momentum passes.
    pub momentum: u64,
    /// Momentum passes that included the artificial viscosity.
    pub artificial_viscosity: u64,
    /// Momentum passes that included the artificial stress.
    pub artificial_stress: u64,
    /// XSPH corrections.
    pub xsph: u64,
    /// Body-force additions.
    pub body_force: u64,
}

/// Pairs closer than this many smoothing lengths stop a run ([`StepError::Coincident`]).
pub const COINCIDENT: f64 = 1e-12;

/// Why a simulation stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    /// A non-finite state.
    #[error(transparent)]
    NonFinite(#[from] NonFinite),
    /// Two particles closer than [`COINCIDENT`] h: the pair has no defined direction and the
    /// run would continue on round-off.
    #[error(
        "at step {step}: particles {i} and {j} are {distance:e} h apart, closer than {COINCIDENT:e} h \
         (coincident particles: remove duplicates, or check the scene's spacing and jitter)"
    )]
    Coincident {
        /// The step.
        step: u64,
        /// One particle.
        i: usize,
        /// The other.
        j: usize,
        /// Their distance over h.
        distance: f64,
    },
    /// A shape function that could not be built, or an unsupported combination.
    #[error("at step {step}: {source}")]
    Shape {
        /// The step.
        step: u64,
        /// The cause.
        source: ShapeError,
    },
}

/// A state that stopped being finite.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("non-finite {quantity} of particle {particle} at step {step} (t = {time})")]
pub struct NonFinite {
    /// The step at which it was detected.
    pub step: u64,
    /// Simulated time.
    pub time: f64,
    /// Particle index.
    pub particle: usize,
    /// Which quantity ("position", "velocity", "density", "stress", "acceleration").
    pub quantity: &'static str,
}
