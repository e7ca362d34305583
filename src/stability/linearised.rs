//! The dynamical matrix of any scheme on a lattice, by exact differentiation of the pair
//! forces ([`crate::scheme::forces`]) with forward-mode dual numbers.
//!
//! # Method
//!
//! The particle at the origin of a lattice (spacing Δx, mass `m = Δx^d`, h = c = 1) has the
//! acceleration `a_0(x_1, …, x_P)` of the positions of the lattice sites within the scheme's
//! reach ([`Interaction::reach`]: 2R through the neighbours' densities, 3R for the symmetrised
//! MLS, R for a potential). A patch of every site within the reach is built, the neighbour
//! links fixed at the lattice, and the Jacobian blocks `J_0j = ∂a_0/∂x_j` are obtained column by
//! column: `x_j[b]` is seeded as the dual number `x + ε`, and the ε-part of `a_0` is the column
//! `b` of `J_0j`, exact to round-off (no step size, no truncation error). The densities of the
//! patch are summed in the same dual arithmetic, so the pressure response is included.
//!
//! For a Bloch mode `u_j = U e^{i k·R_j}`, `Ü = Σ_j J_0j e^{ik·R_j} U = −D(k) U` and, because a
//! rigid translation exerts no force (`Σ_j J_0j = 0`, the origin's own block included),
//!
//! ```text
//! D(k) = Σ_{j≠0} J_0j (2 sin²(k·R_j/2) − i sin(k·R_j)),
//! ```
//!
//! the cancellation-free form that needs no `J_00`. On a centrosymmetric lattice the sine part
//! cancels; D can still be non-symmetric (corrected and MLS schemes), so ω² comes from faer's
//! general eigen-solver, complex in general; the growth rate of `Ü = −D U` is
//! `max Re √(−ω²)`.
//!
//! The background: equilibrium density `ρ0` (the lattice's summation density, self term
//! included), stress `σ0 = s ρ0 c²` through the linear equation of state. For a potential the
//! chain's tension is set by the spacing itself.

use faer::Mat;
use num_complex::Complex64;
use num_dual::Dual64;
use rayon::prelude::*;

use super::dispersion::{StabilityError, sin_cos_pi};
use super::total_lagrangian::TotalLagrangianChoice;
use crate::kernel::Kernel;
use crate::lattice::{Lattice, Mat3, Vec3, dot, norm};
use crate::scheme::forces::{Cloud, Continuum, Interaction, Link};
use crate::scheme::grad_h::{GradH, Smoothing};
use crate::scheme::potential::Potential;
use crate::scheme::shape::ShapeScheme;
use crate::scheme::total_lagrangian::{Reference, TotalLagrangian};
use crate::scheme::{ArtificialStress, LinearEos, MomentumName};

/// A complex `dim × dim` matrix stored 3 × 3.
pub type Complex3 = [[Complex64; 3]; 3];

/// The continuum discretisation to linearise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SchemeChoice {
    /// Shape-function scheme.
    pub scheme: ShapeScheme,
    /// Momentum form (sph, corrected).
    pub momentum: MomentumName,
    /// Artificial stress `(ε, n)`, with `Δp = Δx`.
    pub artificial_stress: Option<(f64, i32)>,
    /// Fixed h, or variable smoothing lengths with grad-h terms ([`crate::scheme::grad_h`]):
    /// the lattice's h = 1 is then its own smoothing length, with η = (ρ0/m)^{1/d}
    /// ([`super::grad_h::eta_of_spacing`]).
    pub smoothing: Smoothing,
}

impl Default for SchemeChoice {
    fn default() -> Self {
        SchemeChoice {
            scheme: ShapeScheme::Sph,
            momentum: MomentumName::Symmetric,
            artificial_stress: None,
            smoothing: Smoothing::Fixed,
        }
    }
}

/// One lattice site's Jacobian block.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Block {
    /// The site `R_j` (units of Δx).
    pub r: Vec3,
    /// `J_0j = ∂a_0/∂x_j` (row a, column b), units c²/h² per h.
    pub j: Mat3,
}

/// The linearised dynamical matrix of one scheme on one lattice at one spacing and stress.
#[derive(Clone, Debug)]
pub struct LinearisedDispersion {
    dim: usize,
    mass: f64,
    rho0: f64,
    blocks: Vec<Block>,
    /// Sites within the interaction range (direct neighbours).
    neighbours: usize,
}

/// A lattice patch: site vectors (units of Δx, origin first) and links at the lattice.
pub(super) struct Patch {
    pub(super) sites: Vec<Vec3>,
    pub(super) links: Vec<Vec<Link>>,
}

impl Patch {
    /// Every site within `radius` of the origin (origin first, then ± pairs of the half
    /// shell), each linked to the patch's sites closer than `range`.
    pub(super) fn new(lattice: &Lattice, spacing: f64, radius: f64, range: f64) -> Patch {
        let half = lattice.half_shell(radius / spacing * (1.0 + 1e-12) + 1e-12);
        let mut sites = vec![[0.0; 3]];
        for r in half {
            sites.push(r);
            sites.push(r.map(|c| -c));
        }
        let n = sites.len();
        let links = (0..n)
            .map(|i| {
                (0..n)
                    .filter(|&j| {
                        let d: Vec3 =
                            std::array::from_fn(|c| (sites[i][c] - sites[j][c]) * spacing);
                        j != i && norm(&d) < range
                    })
                    .map(|j| Link {
                        j: j as u32,
                        shift: [0.0; 3],
                    })
                    .collect()
            })
            .collect();
        Patch { sites, links }
    }
}

impl LinearisedDispersion {
    /// Linearises the continuum scheme `choice` with `kernel` (h = 1) on `lattice` at spacing
    /// `q = Δx/h` about the background stress `s = σ0/(ρ0c²)`.
    pub fn continuum(
        kernel: &Kernel,
        lattice: &Lattice,
        spacing: f64,
        stress: f64,
        choice: SchemeChoice,
    ) -> Result<Self, StabilityError> {
        check(lattice, kernel.dim(), spacing)?;
        let dim = lattice.dim();
        let mass = spacing.powi(dim as i32);
        let mut continuum = Continuum {
            kernel: kernel.clone(),
            h: 1.0,
            eos: LinearEos {
                c: 1.0,
                rho0: 1.0,
                sigma0: 0.0,
            },
            momentum: choice.momentum,
            scheme: choice.scheme,
            artificial_stress: choice
                .artificial_stress
                .map(|(epsilon, n)| ArtificialStress {
                    epsilon,
                    n,
                    spacing,
                }),
            reference: None,
            grad_h: match choice.smoothing {
                Smoothing::Fixed => None,
                Smoothing::GradH => Some(GradH {
                    eta: super::grad_h::eta_of_spacing(kernel, lattice, spacing)?,
                }),
            },
        };
        let reach = continuum.scheme.reach() as f64 * kernel.support();
        let patch = Patch::new(lattice, spacing, reach, kernel.support());
        let x: Vec<[f64; 3]> = patch.sites.iter().map(|r| r.map(|c| c * spacing)).collect();
        let m = vec![mass; x.len()];
        let cloud = Cloud {
            dim,
            x: &x,
            m: &m,
            links: &patch.links,
        };
        let rho0 = continuum.density_of(&cloud, 0)?;
        continuum.eos = LinearEos {
            c: 1.0,
            rho0,
            sigma0: stress * rho0,
        };
        let blocks = jacobian(
            &Interaction::Continuum(Box::new(continuum)),
            &patch,
            &x,
            &m,
            dim,
            reach,
        )?;
        Ok(LinearisedDispersion {
            dim,
            mass,
            rho0,
            neighbours: patch.links[0].len(),
            blocks,
        })
    }

    /// Linearises a pair-potential chain (unit masses) at spacing Δx (units of the
    /// potential's length, [`crate::scheme::potential`]).
    pub fn potential(
        potential: Potential,
        lattice: &Lattice,
        spacing: f64,
    ) -> Result<Self, StabilityError> {
        check(lattice, lattice.dim(), spacing)?;
        let dim = lattice.dim();
        let patch = Patch::new(lattice, spacing, potential.cutoff, potential.cutoff);
        let x: Vec<[f64; 3]> = patch.sites.iter().map(|r| r.map(|c| c * spacing)).collect();
        let blocks = jacobian(
            &Interaction::Potential(potential),
            &patch,
            &x,
            &vec![1.0; x.len()],
            dim,
            potential.cutoff,
        )?;
        Ok(LinearisedDispersion {
            dim,
            mass: 1.0,
            rho0: 1.0 / spacing.powi(dim as i32),
            neighbours: patch.links[0].len(),
            blocks,
        })
    }

    /// Linearises total Lagrangian SPH ([`crate::scheme::total_lagrangian`]) with `kernel`
    /// (h = 1 in the reference configuration) on `lattice` at reference spacing `q = ΔX/h`,
    /// about the isotropic stretch whose Cauchy stress is `s` (units of the P-wave modulus,
    /// [`super::total_lagrangian`]): the reference links are the lattice's within the support,
    /// the positions `λ X`. Masses `m = q^d` (ρ_ref = 1); `rho0` reports ρ_ref.
    pub fn total_lagrangian(
        kernel: &Kernel,
        lattice: &Lattice,
        spacing: f64,
        stress: f64,
        choice: TotalLagrangianChoice,
    ) -> Result<Self, StabilityError> {
        let dim = lattice.dim();
        let (material, stretch) =
            super::total_lagrangian::background(kernel, lattice, spacing, stress, &choice)?;
        let volume = spacing.powi(dim as i32);
        let reach = ShapeScheme::TotalLagrangian.reach() as f64 * kernel.support();
        let patch = Patch::new(lattice, spacing, reach, kernel.support());
        let x_ref: Vec<[f64; 3]> = patch.sites.iter().map(|r| r.map(|c| c * spacing)).collect();
        let m = vec![volume; x_ref.len()];
        let reference = Reference::new(
            dim,
            x_ref.clone(),
            m.clone(),
            patch.links.clone(),
            kernel,
            1.0,
        )?;
        let tl = TotalLagrangian {
            elastic: material,
            law: choice.law,
            hourglass: choice.hourglass,
            reference: std::sync::Arc::new(reference),
        };
        let x: Vec<[f64; 3]> = x_ref.iter().map(|p| p.map(|c| c * stretch)).collect();
        let blocks = jacobian(
            &Interaction::TotalLagrangian(Box::new(tl)),
            &patch,
            &x,
            &m,
            dim,
            reach * stretch,
        )?;
        Ok(LinearisedDispersion {
            dim,
            mass: volume,
            rho0: 1.0,
            neighbours: patch.links[0].len(),
            blocks,
        })
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Particle mass.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Equilibrium density.
    pub fn rho0(&self) -> f64 {
        self.rho0
    }

    /// Number of direct neighbours (sites within the interaction range).
    pub fn neighbours(&self) -> usize {
        self.neighbours
    }

    /// The round-off level of ω²: `D(k)` sums the blocks with weights of modulus ≤ 2, each
    /// entry to a few ulps, so eigenvalues below `1e-13 · 2 Σ_j max|J_0j|` (a hundred ulps of
    /// the terms' magnitude) are zero to round-off.
    pub fn omega2_roundoff(&self) -> f64 {
        let terms: f64 = self
            .blocks
            .iter()
            .map(|b| b.j.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs())))
            .sum();
        1e-13 * 2.0 * terms
    }

    /// The growth rate `max Re √(−ω²)` with real and imaginary parts of ω² below the
    /// round-off level ([`Self::omega2_roundoff`]) taken as zero (a stable ω² > 0 with a
    /// round-off imaginary part would otherwise show a spurious rate `|Im|/(2√Re)`).
    pub fn growth_rate(&self, omega2: &[Complex64]) -> f64 {
        let floor = self.omega2_roundoff();
        let clean = |x: f64| if x.abs() <= floor { 0.0 } else { x };
        growth_rate(
            &omega2
                .iter()
                .map(|w| Complex64::new(clean(w.re), clean(w.im)))
                .collect::<Vec<_>>(),
        )
    }

    /// The Jacobian blocks `J_0j`, `j ≠ 0`, within the reach.
    pub fn blocks(&self) -> &[Block] {
        &self.blocks
    }

    /// `D(k)` (k in units of 1/Δx, Cartesian).
    pub fn matrix(&self, k: &Vec3) -> Complex3 {
        let mut d = [[Complex64::new(0.0, 0.0); 3]; 3];
        for b in &self.blocks {
            let (s, c) = sin_cos_pi(dot(k, &b.r) / std::f64::consts::TAU);
            let f = Complex64::new(2.0 * s * s, -2.0 * s * c);
            for (row, jr) in d.iter_mut().zip(&b.j).take(self.dim) {
                for (x, &jab) in row.iter_mut().zip(jr).take(self.dim) {
                    *x += f * jab;
                }
            }
        }
        d
    }

    /// The eigenvalues ω² of `D(k)` by faer's general eigen-solver, sorted by real part.
    pub fn omega2(&self, k: &Vec3) -> Result<Vec<Complex64>, StabilityError> {
        let d = self.matrix(k);
        let m = Mat::<Complex64>::from_fn(self.dim, self.dim, |i, j| d[i][j]);
        let mut ev = m.eigenvalues()?;
        ev.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        Ok(ev)
    }
}

/// The growth rate `max Re √(−ω²)` of `Ü = −D U` over the eigenvalues ω².
pub fn growth_rate(omega2: &[Complex64]) -> f64 {
    omega2.iter().map(|w| (-w).sqrt().re).fold(0.0, f64::max)
}

pub(super) fn check(lattice: &Lattice, dim: usize, spacing: f64) -> Result<(), StabilityError> {
    if lattice.dim() != dim {
        return Err(StabilityError::DimensionMismatch {
            lattice: lattice.name().to_string(),
            lattice_dim: lattice.dim(),
            kernel_dim: dim,
        });
    }
    if !(spacing.is_finite() && spacing > 0.0) {
        return Err(StabilityError::BadSpacing { spacing });
    }
    Ok(())
}

/// `J_0j` for every site `j ≠ 0` within `reach` of the origin, one dual evaluation per
/// column, about the positions `x0` (the patch's sites, or a stretched image of them) with
/// masses `m`.
pub(super) fn jacobian(
    interaction: &Interaction,
    patch: &Patch,
    x0: &[[f64; 3]],
    m: &[f64],
    dim: usize,
    reach: f64,
) -> Result<Vec<Block>, StabilityError> {
    // The acceleration of the origin depends on the densities within one interaction range
    // less than the reach; the others (truncated at the patch's edge, where a grad-h solve
    // may have no root) are summed at fixed h and never read.
    let continuum = match interaction {
        Interaction::Continuum(c) => Some(&**c),
        Interaction::Potential(_) | Interaction::TotalLagrangian(_) => None,
    };
    let inner = continuum.map_or(0.0, |c| reach - c.kernel.support() * c.h);
    let needed = |k: usize| norm(&x0[k]) < inner * (1.0 + 1e-12) + 1e-12;
    let base_rho: Vec<f64> = match continuum {
        Some(c) => {
            let cloud = Cloud {
                dim,
                x: x0,
                m,
                links: &patch.links,
            };
            let fixed = Continuum {
                grad_h: None,
                ..c.clone()
            };
            (0..x0.len())
                .map(|k| {
                    if needed(k) {
                        c.density_of(&cloud, k)
                    } else {
                        fixed.density_of(&cloud, k)
                    }
                })
                .collect::<Result<_, _>>()?
        }
        None => Vec::new(),
    };
    let columns: Vec<(usize, usize)> = (1..x0.len())
        .filter(|&j| norm(&x0[j]) < reach * (1.0 + 1e-12))
        .flat_map(|j| (0..dim).map(move |b| (j, b)))
        .collect();
    let cols: Vec<[f64; 3]> = columns
        .par_iter()
        .map(|&(j, b)| {
            let mut x: Vec<[Dual64; 3]> =
                x0.iter().map(|p| p.map(|c| Dual64::new(c, 0.0))).collect();
            x[j][b].eps = 1.0;
            let cloud = Cloud {
                dim,
                x: &x,
                m,
                links: &patch.links,
            };
            // Moving x_j changes the densities of j and of its neighbours only.
            let mut rho: Vec<Dual64> = base_rho.iter().map(|&r| Dual64::new(r, 0.0)).collect();
            if let Some(c) = continuum {
                for k in std::iter::once(j).chain(patch.links[j].iter().map(|l| l.j as usize)) {
                    if needed(k) {
                        rho[k] = c.density_of(&cloud, k)?;
                    }
                }
            }
            let a = interaction.accelerations(&cloud, &rho, &[0])?;
            Ok(a[0].map(|c| c.eps))
        })
        .collect::<Result<_, StabilityError>>()?;
    let mut blocks: Vec<Block> = Vec::new();
    for (&(j, b), col) in columns.iter().zip(&cols) {
        if blocks.last().is_none_or(|blk| blk.r != patch.sites[j]) {
            blocks.push(Block {
                r: patch.sites[j],
                j: [[0.0; 3]; 3],
            });
        }
        let blk = blocks.last_mut().expect("pushed above");
        for (row, &c) in blk.j.iter_mut().zip(col).take(dim) {
            row[b] = c;
        }
    }
    Ok(blocks)
}
