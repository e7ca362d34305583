//! The validated scene, the model it names and the simulation it starts: particles built,
//! the seeded mode or jitter applied, the integrated fields seeded.
//!
//! A seeded mode on a periodic block is polarised along the softest branch of the fluid
//! dispersion matrix D(k) of the scene's lattice, kernel, spacing and stress
//! ([`LatticeDispersion`]), and with `grow` its velocity is that of the growing eigenmode:
//! the one place where a simulation starts from the analysis.

use super::geometry::Geometry;
use crate::integrator::IntegratorName;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName, Vec3};
use crate::random::uniform;
use crate::scheme::shape::ShapeScheme;
use crate::scheme::{
    ArtificialStress, ArtificialViscosity, DensityForm, Elastic, LinearEos, MomentumName,
    TransportVelocity,
};
use crate::solver::lattice_block::Mode;
use crate::solver::model::{Model, StepError, TotalLagrangianModel};
use crate::solver::particles::{Domain, Particles};
use crate::solver::simulation::{Simulation, seed_integrated_fields};
use crate::stability::dispersion::LatticeDispersion;
use crate::stability::eigen::{eigenvalues_small, eigenvector_2x2, growth_rate};

/// The material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Material {
    /// A fluid with the linear equation of state of sound speed c.
    Fluid {
        /// Sound speed c.
        sound_speed: f64,
    },
    /// A linear-elastic solid.
    Solid(Elastic),
}

/// The step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Step {
    /// A fixed Δt.
    Fixed(f64),
    /// Δt = C · min(h/(c + max|v|), sqrt(h/max|a|)), recomputed every step.
    Cfl(f64),
}

/// A validated scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Kernel.
    pub kernel: KernelName,
    /// Lattice.
    pub lattice: LatticeName,
    /// Spacing Δx/h.
    pub spacing: f64,
    /// Δx in the scene's length unit (h = dx/spacing).
    pub dx: f64,
    /// Block or bodies.
    pub geometry: Geometry,
    /// Fluid or solid.
    pub material: Material,
    /// Reference density: particle mass ρ_ref Δx^d; a body's initial density.
    pub density: f64,
    /// Background stress s = σ0/(ρ0c²) (c: the fluid's c, a bar's sqrt(E/ρ0), a solid's
    /// bulk sound speed).
    pub stress: f64,
    /// Seeded mode (units 1/Δx), if any.
    pub mode: Option<[f64; 3]>,
    /// Mode amplitude (units Δx).
    pub amplitude: f64,
    /// Seed the growing eigenmode's velocity.
    pub grow: bool,
    /// Random jitter amplitude (units Δx).
    pub jitter: f64,
    /// Jitter seed.
    pub seed: u64,
    /// Initial uniform velocity of a block.
    pub velocity: Vec3,
    /// Density evaluation.
    pub density_form: DensityForm,
    /// Momentum form.
    pub momentum: MomentumName,
    /// Shape-function scheme.
    pub scheme: ShapeScheme,
    /// Artificial viscosity, if named.
    pub viscosity: Option<ArtificialViscosity>,
    /// Artificial stress (ε, n), if named.
    pub artificial_stress: Option<(f64, i32)>,
    /// XSPH ε, if named.
    pub xsph: Option<f64>,
    /// δ-SPH density diffusion, if named.
    pub density_diffusion: Option<crate::scheme::DensityDiffusion>,
    /// The transport velocity's background pressure in units of ρ0c², if named.
    pub transport_velocity: Option<f64>,
    /// Variable smoothing lengths with grad-h terms, if named.
    pub grad_h: Option<crate::scheme::grad_h::GradH>,
    /// Total Lagrangian SPH's hourglass coefficient (0: none; scheme total-lagrangian only).
    pub hourglass: f64,
    /// Total Lagrangian SPH's law (scheme total-lagrangian only).
    pub constitutive: crate::scheme::total_lagrangian::Constitutive,
    /// Body force per unit mass, if named.
    pub body_force: Option<[f64; 3]>,
    /// The time integrator.
    pub integrator: IntegratorName,
    /// The step.
    pub step: Step,
    /// End time.
    pub end: f64,
    /// Diagnostics every N steps.
    pub diagnostics_every: u64,
    /// Snapshot every N steps (0: none).
    pub snapshot_every: u64,
    /// Checkpoint every N steps (`None`: every [`super::run::CHECKPOINT_SECONDS`] of wall
    /// time).
    pub checkpoint_every: Option<u64>,
}

/// A running scene: the simulation and, with a seeded mode, its probe.
pub struct Running {
    /// The simulation.
    pub sim: Simulation,
    /// The seeded mode and the lattice sites, for the amplitude diagnostic.
    pub probe: Option<(Mode, Vec<[f64; 3]>)>,
}

impl Scene {
    /// The dimension.
    pub fn dim(&self) -> usize {
        self.lattice.dim()
    }

    /// The smoothing length h = dx/spacing.
    pub fn h(&self) -> f64 {
        self.dx / self.spacing
    }

    /// The same scene at half the resolution: Δx doubled at the same h/Δx (so h doubles), and
    /// a fixed Δt doubled with it (the same Courant number).
    pub fn coarsened(&self) -> Scene {
        let mut s = self.clone();
        s.dx *= 2.0;
        if let Step::Fixed(dt) = s.step {
            s.step = Step::Fixed(2.0 * dt);
        }
        s
    }

    /// The kernel of the scene's dimension.
    pub fn kernel(&self) -> Kernel {
        Kernel::new(self.kernel, self.dim()).expect("dimension 1..=3")
    }

    /// The model the scene names, with ρ0 the reference density of its isotropic stress.
    pub fn model(&self, rho0: f64) -> Model {
        let dim = self.dim();
        let (c_eos, elastic) = match self.material {
            Material::Fluid { sound_speed } => (sound_speed, None),
            Material::Solid(e) => (e.bulk_sound_speed(dim, rho0), Some(e)),
        };
        let total_lagrangian = match (self.scheme, elastic) {
            (ShapeScheme::TotalLagrangian, Some(elastic)) => Some(TotalLagrangianModel {
                elastic,
                law: self.constitutive,
                hourglass: self.hourglass,
                reference: None,
            }),
            _ => None,
        };
        let elastic = elastic.filter(|_| total_lagrangian.is_none());
        let mut model = Model {
            kernel: self.kernel(),
            h: self.h(),
            eos: LinearEos {
                c: c_eos,
                rho0,
                sigma0: 0.0,
            },
            density: self.density_form,
            momentum: self.momentum,
            elastic,
            viscosity: self.viscosity,
            artificial_stress: self.artificial_stress.map(|(epsilon, n)| ArtificialStress {
                epsilon,
                n,
                spacing: self.dx,
            }),
            xsph: self.xsph,
            density_diffusion: self.density_diffusion,
            transport_velocity: self.transport_velocity.map(|pb| TransportVelocity {
                background_pressure: pb * rho0 * c_eos * c_eos,
            }),
            body_force: self.body_force,
            scheme: self.scheme,
            potential: None,
            integrator: self.integrator,
            grad_h: self.grad_h,
            total_lagrangian,
        };
        let c = model.sound_speed();
        model.eos.sigma0 = self.stress * rho0 * c * c;
        model
    }

    /// Builds the particles, seeds the mode or jitter, and starts the simulation.
    pub fn start(&self) -> Result<Running, StepError> {
        let dim = self.dim();
        let mut probe = None;
        let (mut particles, domain, rho0) = match &self.geometry {
            Geometry::Block { .. } => {
                let kernel = self.kernel();
                let disp =
                    LatticeDispersion::new(&kernel, &Lattice::new(self.lattice), self.spacing)
                        .expect("validated spacing and dimensions");
                // The lattice's summation density: ρ_ref times the analysis' ρ0 (h = 1,
                // ρ_ref = 1), since m h^{-d} = ρ_ref (Δx/h)^d whatever the length unit.
                let rho0 = disp.rho0() * self.density;
                let mut block = self.block();
                for m in &mut block.particles.m {
                    *m *= self.density;
                }
                if let Some(k) = self.mode {
                    let mode = self.polarised_mode(&disp, k, rho0);
                    mode.0.seed(&mut block, self.amplitude * self.dx, mode.1);
                    probe = Some((mode.0, block.sites.clone()));
                }
                for v in &mut block.particles.v {
                    for (vc, u) in v.iter_mut().zip(self.velocity) {
                        *vc += u;
                    }
                }
                (block.particles, block.domain, rho0)
            }
            Geometry::Bodies(bodies) => {
                let mass = self.density * self.dx.powi(dim as i32);
                let mut p = Particles::empty(dim);
                for b in bodies {
                    let sites = self.body_sites(b);
                    p.v.extend(std::iter::repeat_n(b.velocity, sites.len()));
                    p.x.extend(sites);
                }
                let n = p.x.len();
                p.m = vec![mass; n];
                p.sigma = vec![0.0; n];
                let domain = Domain {
                    dim,
                    length: [0.0; 3],
                    periodic: [false; 3],
                };
                (p, domain, self.density)
            }
        };
        if self.jitter > 0.0 {
            let mut state = self.seed;
            for x in &mut particles.x {
                for c in x.iter_mut().take(dim) {
                    *c += self.jitter * self.dx * uniform(&mut state);
                }
                domain.wrap(x);
            }
        }
        particles.rho = vec![rho0; particles.len()];
        let model = self.model(rho0);
        if probe.is_some() {
            seed_integrated_fields(&mut particles, &domain, &model);
        }
        Ok(Running {
            sim: Simulation::new(particles, domain, model)?,
            probe,
        })
    }

    /// The seeded mode's polarisation (the softest branch of the fluid D(k), in analysis units
    /// c = h = 1) and, with `grow`, its growth rate in the scene's units (c/h · γ).
    fn polarised_mode(&self, disp: &LatticeDispersion, k: Vec3, rho0: f64) -> (Mode, f64) {
        let dim = self.dim();
        let d = disp.modal(&k).at_stress(self.stress);
        let w2 = eigenvalues_small(&d, dim)[0];
        let e = match dim {
            1 => [1.0, 0.0, 0.0],
            2 => {
                let v = eigenvector_2x2(d[0][0], d[0][1], d[1][1], w2, true);
                [v[0], v[1], 0.0]
            }
            _ => {
                let eig = nalgebra::Matrix3::from_fn(|i, j| d[i][j]).symmetric_eigen();
                let c = eig.eigenvalues.imin();
                let v = eig.eigenvectors.column(c);
                [v[0], v[1], v[2]]
            }
        };
        let rate = if self.grow {
            self.model(rho0).sound_speed() / self.h() * growth_rate(w2)
        } else {
            0.0
        };
        (Mode { k, e, dx: self.dx }, rate)
    }
}
