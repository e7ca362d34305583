//! The configurations whose modes [`super::modes_of`] computes, and their readers: a particle
//! snapshot (PySPH HDF5, VTK, CSV; [`crate::snapshot`]), and a periodic lattice block (a scene's initial state is
//! read by [`crate::scene::modes_configuration`], above the analysis).
//! Each reader refuses, before it links a single particle, a configuration too large for the
//! modes asked for ([`check_size`]).

use std::path::Path;

use super::ModesError;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName, Vec3};
use crate::scheme::forces::{Cloud, Continuum, Interaction, Link};
use crate::scheme::grad_h::{GradH, Smoothing};
use crate::scheme::shape::ShapeScheme;
use crate::scheme::total_lagrangian::{Reference, TotalLagrangian};
use crate::scheme::{DensityForm, LinearEos, MomentumName};
use crate::snapshot::{ReadOptions, Snapshot};
use crate::solver::lattice_block::periodic_block;
use crate::solver::lattice_block::stretched_block;
use crate::solver::model::Model;
use crate::solver::neighbours::NeighbourList;
use crate::solver::particles::{Domain, Particles};
use crate::solver::simulation::{Simulation, links_of};
use crate::stability::configuration::MAX_ORDER;
use crate::stability::dispersion::LatticeDispersion;
use crate::stability::sparse_modes::{SPARSE_MAX_ORDER, SPARSE_MAX_TOP};
use crate::stability::total_lagrangian::{TotalLagrangianChoice, analysis_material};

/// A configuration to linearise: positions, masses, neighbour links and the interaction (the
/// pair forces and their parameters, [`crate::scheme::forces`]).
pub struct Configuration {
    /// Dimension (1, 2 or 3).
    pub dim: usize,
    /// Positions, units of h.
    pub x: Vec<Vec3>,
    /// Masses.
    pub m: Vec<f64>,
    /// Each particle's neighbours.
    pub links: Vec<Vec<Link>>,
    /// The forces linearised.
    pub interaction: Interaction,
    /// The transport velocity and the step of its correction, if any: the modes are then
    /// those of the first-order problem ([`crate::stability::first_order`]).
    pub transport: Option<(crate::scheme::TransportVelocity, f64)>,
    /// δ-SPH density diffusion, if any: the modes are then those of the first-order problem
    /// of positions, velocities and densities ([`crate::stability::first_order`]).
    pub diffusion: Option<crate::scheme::DensityDiffusion>,
}

impl Configuration {
    /// The configuration of a simulation's current state, with its model's interaction.
    pub fn of(sim: &Simulation) -> Configuration {
        let p = &sim.particles;
        let tl = sim.model.total_lagrangian.as_ref();
        let links = match tl.and_then(|t| t.reference.as_ref()) {
            Some((reference, domain)) => crate::solver::rhs::current_links(p, reference, domain),
            None => links_of(p, &sim.neighbours()),
        };
        Configuration {
            dim: p.dim,
            links,
            x: p.x.clone(),
            m: p.m.clone(),
            interaction: sim.model.interaction(),
            transport: None,
            diffusion: None,
        }
    }

    /// Particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The matrix order `d · N`.
    pub fn order(&self) -> usize {
        self.dim.saturating_mul(self.x.len())
    }

    /// Positions, masses and links as a [`Cloud`].
    pub fn cloud(&self) -> Cloud<'_, f64> {
        Cloud {
            dim: self.dim,
            x: &self.x,
            m: &self.m,
            links: &self.links,
        }
    }
}

/// The largest matrix order `modes_of` takes in dimension `dim` for `top` modes: the sparse
/// path's limit ([`SPARSE_MAX_ORDER`]) for at most [`SPARSE_MAX_TOP`] modes, the dense limit
/// ([`MAX_ORDER`]) for more.
pub fn order_limit(dim: usize, top: usize) -> usize {
    if top <= SPARSE_MAX_TOP {
        SPARSE_MAX_ORDER[dim.clamp(1, 3) - 1]
    } else {
        MAX_ORDER
    }
}

/// Refuses `n` particles in dimension `dim` whose `d·n × d·n` matrix exceeds the sparse
/// path's limit, or the dense limit with more than [`SPARSE_MAX_TOP`] modes wanted.
pub fn check_size(dim: usize, n: usize, top: usize) -> Result<(), ModesError> {
    let order = dim.saturating_mul(n);
    let limit = SPARSE_MAX_ORDER[dim.clamp(1, 3) - 1];
    if order > limit {
        return Err(ModesError::AboveSparseLimit {
            particles: n,
            order,
            dim,
            limit,
        });
    }
    if order > MAX_ORDER && top > SPARSE_MAX_TOP {
        return Err(ModesError::TooManyAboveDenseLimit {
            particles: n,
            order,
            top,
        });
    }
    Ok(())
}

/// Prefixes a size refusal with the file it came from.
pub fn in_file(path: &Path, e: ModesError) -> ModesError {
    ModesError::InFile {
        file: path.display().to_string(),
        error: Box::new(e),
    }
}

/// The material of a snapshot or CSV, which the file does not carry.
#[derive(Clone, Copy, Debug, Default)]
pub struct FileMaterial {
    /// The kernel (required).
    pub kernel: Option<KernelName>,
    /// The smoothing length, in place of the file's (which must be one h for every particle,
    /// [`crate::snapshot::Snapshot::uniform_h`], where this is `None`).
    pub h: Option<f64>,
    /// Sound speed c of the fluid (default 1).
    pub sound_speed: Option<f64>,
    /// Shape-function scheme (default: none).
    pub scheme: Option<ShapeScheme>,
    /// grad-h with this η, if any: `h` is then the nominal smoothing length about which each
    /// particle's own is solved (the neighbours are found within the support at
    /// [`crate::scheme::grad_h::H_RANGE`]` h`).
    pub grad_h: Option<GradH>,
    /// Law, ν and hourglass coefficient of scheme total-lagrangian (ignored otherwise): the
    /// file's positions are then the stress-free reference, volumes m/ρ.
    pub total_lagrangian: TotalLagrangianChoice,
}

/// A particle snapshot ([`crate::snapshot::read`] with `read`: PySPH HDF5, VTK, CSV) as a
/// fluid with free boundaries and summation density, each particle's stress linearised about
/// its own isotropic value: `σ_i = σ_file − c²(ρ_i − ρ_i at the file's positions)` (linear
/// equation of state about the file's state, c from `material`, default 1). The smoothing
/// length is `material.h`, else the file's one h. `top`: the modes wanted ([`check_size`],
/// checked before the neighbours are found).
pub fn from_particle_file(
    path: &Path,
    read: &ReadOptions,
    material: &FileMaterial,
    top: usize,
) -> Result<Configuration, ModesError> {
    from_snapshot(crate::snapshot::read(path, read)?, material, top)
}

/// A snapshot as [`from_particle_file`] takes it.
pub fn from_snapshot(
    c: Snapshot,
    material: &FileMaterial,
    top: usize,
) -> Result<Configuration, ModesError> {
    let file = || c.source.clone();
    check_size(c.dim, c.x.len(), top).map_err(|e| ModesError::InFile {
        file: file(),
        error: Box::new(e),
    })?;
    let name = material
        .kernel
        .ok_or_else(|| ModesError::KernelMissing { file: file() })?;
    let h = match material.h {
        Some(h) => h,
        None => c
            .uniform_h()?
            .ok_or_else(|| ModesError::SmoothingLengthMissing { file: file() })?,
    };
    let kernel = Kernel::new(name, c.dim)?;
    let mut p = Particles::empty(c.dim);
    p.x = c.x.clone();
    p.v = vec![[0.0; 3]; c.x.len()];
    p.m = c.m.clone();
    p.rho = c.rho.clone();
    p.sigma = c.sigma.clone();
    let domain = Domain {
        dim: c.dim,
        length: [0.0; 3],
        periodic: [false; 3],
    };
    let search = match material.grad_h {
        Some(_) => crate::scheme::grad_h::H_RANGE * h,
        None => h,
    };
    let nl = NeighbourList::build_for(&p, &domain, &kernel, search);
    let links = links_of(&p, &nl);
    if material.scheme == Some(ShapeScheme::TotalLagrangian) {
        let tl = material.total_lagrangian;
        crate::stability::total_lagrangian::check_choice(&tl)?;
        let volume: Vec<f64> = c.m.iter().zip(&c.rho).map(|(m, r)| m / r).collect();
        let elastic = analysis_material(c.dim, tl.poisson_ratio);
        let x = c.x.clone();
        let reference = (x.clone(), links.clone(), links);
        return total_lagrangian_configuration(x, volume, reference, &kernel, elastic, tl);
    }
    let mut continuum = Continuum {
        kernel,
        h,
        eos: LinearEos {
            c: material.sound_speed.unwrap_or(1.0),
            rho0: 1.0,
            sigma0: 0.0,
        },
        momentum: MomentumName::Symmetric,
        scheme: material.scheme.unwrap_or_default(),
        artificial_stress: None,
        reference: None,
        grad_h: material.grad_h,
    };
    let rho = continuum
        .densities(&Cloud {
            dim: c.dim,
            x: &c.x,
            m: &c.m,
            links: &links,
        })
        .map_err(crate::stability::dispersion::StabilityError::from)?;
    continuum.reference = Some(rho.into_iter().zip(c.sigma).collect());
    Ok(Configuration {
        dim: c.dim,
        x: c.x,
        m: c.m,
        links,
        interaction: Interaction::Continuum(Box::new(continuum)),
        transport: None,
        diffusion: None,
    })
}

/// A periodic lattice block for [`from_lattice_block`].
#[derive(Clone, Copy, Debug)]
pub struct LatticeBlock {
    /// The lattice.
    pub lattice: LatticeName,
    /// The kernel.
    pub kernel: KernelName,
    /// Spacing q = Δx/h.
    pub spacing: f64,
    /// Background stress s (units ρ₀c²; σ₀ = s ρ₀).
    pub stress: f64,
    /// Cells per axis.
    pub cells: usize,
    /// Shape-function scheme (default: none).
    pub scheme: Option<ShapeScheme>,
    /// Fixed h, or grad-h with the lattice's own η ([`crate::stability::grad_h::eta_of_spacing`]).
    pub smoothing: Smoothing,
    /// Law, ν and hourglass coefficient of scheme total-lagrangian (ignored otherwise): the
    /// block is then the stretched solid of [`crate::stability::total_lagrangian`].
    pub total_lagrangian: TotalLagrangianChoice,
}

/// The periodic block of `block.cells` cells per axis, h = 1, c = 1, ρ₀ the lattice's
/// summation density and σ₀ = s ρ₀, summation density. A block not longer than twice the
/// kernel's support would let a particle meet its own periodic image.
pub fn from_lattice_block(block: &LatticeBlock) -> Result<Configuration, ModesError> {
    let lattice = Lattice::new(block.lattice);
    let kernel = Kernel::new(block.kernel, lattice.dim())?;
    let (cells, q) = (block.cells, block.spacing);
    if (cells as f64) * q <= 2.0 * kernel.support() {
        return Err(ModesError::BlockTooShort {
            cells,
            spacing: q,
            support: kernel.support(),
        });
    }
    if block.scheme == Some(ShapeScheme::TotalLagrangian) {
        let c = block.total_lagrangian;
        let (material, stretch) =
            crate::stability::total_lagrangian::background(&kernel, &lattice, q, block.stress, &c)?;
        let (built, xr, links) =
            stretched_block(block.lattice, cells, q, stretch, kernel.support());
        let volume = vec![q.powi(lattice.dim() as i32); xr.len()];
        let current: Vec<Vec<Link>> = links
            .iter()
            .map(|row| {
                row.iter()
                    .map(|l| Link {
                        j: l.j,
                        shift: l.shift.map(|x| x * stretch),
                    })
                    .collect()
            })
            .collect();
        return total_lagrangian_configuration(
            built.particles.x,
            volume,
            (xr, links, current),
            &kernel,
            material,
            c,
        );
    }
    let rho0 = LatticeDispersion::new(&kernel, &lattice, q)?.rho0();
    let built = periodic_block(block.lattice, [cells; 3], q);
    let eos = LinearEos {
        c: 1.0,
        rho0,
        sigma0: block.stress * rho0,
    };
    let grad_h = match block.smoothing {
        Smoothing::Fixed => None,
        Smoothing::GradH => Some(GradH {
            eta: crate::stability::grad_h::eta_of_spacing(&kernel, &lattice, q)?,
        }),
    };
    let model = Model {
        scheme: block.scheme.unwrap_or_default(),
        grad_h,
        ..Model::fluid(kernel, 1.0, eos, DensityForm::Summation)
    };
    Ok(Configuration::of(&Simulation::new(
        built.particles,
        built.domain,
        model,
    )?))
}

/// A configuration of total Lagrangian SPH: current positions `x`, reference volumes, and the
/// reference `(X, links there, the same links with the current image shifts)`; masses are
/// the volumes (ρ_ref = 1), the material of [`analysis_material`].
fn total_lagrangian_configuration(
    x: Vec<Vec3>,
    volume: Vec<f64>,
    (xr, links, current): (Vec<Vec3>, Vec<Vec<Link>>, Vec<Vec<Link>>),
    kernel: &Kernel,
    elastic: crate::scheme::Elastic,
    choice: TotalLagrangianChoice,
) -> Result<Configuration, ModesError> {
    let dim = kernel.dim();
    let reference = Reference::new(dim, xr, volume.clone(), links, kernel, 1.0)
        .map_err(crate::stability::dispersion::StabilityError::from)?;
    Ok(Configuration {
        dim,
        x,
        m: volume,
        links: current,
        interaction: Interaction::TotalLagrangian(Box::new(TotalLagrangian {
            elastic,
            law: choice.law,
            hourglass: choice.hourglass,
            reference: std::sync::Arc::new(reference),
        })),
        transport: None,
        diffusion: None,
    })
}
