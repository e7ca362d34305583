//! The first-order (state-space) linearisation of a scheme with an integrated density: the
//! continuity equation, with or without δ-SPH density diffusion
//! ([`crate::scheme::continuity`]), by exact differentiation with dual numbers.
//!
//! # Method
//!
//! The state of the particle at the origin of a lattice (spacing Δx, mass `m = Δx^d`,
//! h = c = 1) is its position, velocity and density. Its rates are
//! `ẋ_0 = v_0`, `v̇_0 = a_0(x, ρ)` (the pair forces of [`crate::scheme::forces`] with the
//! densities as state) and `ρ̇_0 = Σ_j m (v_0 − v_j)·∇W_0j + D_0(x, ρ)`. About rest at the
//! lattice, with uniform density `ρ0` (the lattice's summation density) and stress
//! `σ0 = s ρ0 c²`, the Jacobian blocks `∂a_0/∂x_j`, `∂a_0/∂ρ_j`, `∂ρ̇_0/∂v_j` and `∂ρ̇_0/∂ρ_j`
//! are the ε-parts of one dual evaluation per seeded component, exact to round-off.
//! `∂ρ̇_0/∂x_j = 0`: at rest the continuity term vanishes for every position, and so does the
//! diffusion at uniform density (its fluxes are differences of ρ or of its gradient).
//!
//! Each block family sums to zero over the sites (a rigid translation, a uniform velocity and,
//! on a centrosymmetric lattice, a uniform density change exert no rate), so for a Bloch mode
//! `f_j = F e^{i k·R_j}` the transform is the cancellation-free
//! `Σ_{j≠0} J_0j (e^{i k·R_j} − 1)`, `e^{iθ} − 1 = −2 sin²(θ/2) + i sin θ`. With
//! `Y = (U, V, P)` (d + d + 1 components), `Ẏ = A(k) Y`,
//!
//! ```text
//! A = [[0, I, 0], [J_x(k), 0, J_ρ(k)], [0, R_v(k), R_ρ(k)]],
//! ```
//!
//! whose `2d + 1` eigenvalues `λ` (faer's general eigen-solve) give each mode's
//! `damping_rate = −Re λ` (units c/h, positive when it decays) and frequency `|Im λ|`. Without
//! diffusion they are `±√(−ω²)` for the ω² of the summation-density `D(k)` and one neutral
//! `λ = 0`, the density offset the continuity equation leaves free
//! (`stability::dispersion`, "Continuity density").

use faer::Mat;
use num_complex::Complex64;
use num_dual::Dual64;
use rayon::prelude::*;

use super::dispersion::{StabilityError, sin_cos_pi};
use super::linearised::{Patch, SchemeChoice, check};
use crate::kernel::Kernel;
use crate::lattice::{Lattice, Mat3, Vec3, dot, norm};
use crate::scheme::continuity::{DensityDiffusion, continuity_rate};
use crate::scheme::forces::{Cloud, Continuum, Interaction};
use crate::scheme::{ArtificialStress, LinearEos};

/// One lattice site's Jacobian blocks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateBlock {
    /// The site `R_j` (units of Δx).
    pub r: Vec3,
    /// `∂a_0/∂x_j` (row a, column b).
    pub ax: Mat3,
    /// `∂a_0/∂ρ_j`.
    pub arho: Vec3,
    /// `∂ρ̇_0/∂v_j`.
    pub rv: Vec3,
    /// `∂ρ̇_0/∂ρ_j`.
    pub rrho: f64,
}

/// The state-space linearisation of one scheme with continuity density (and optional
/// δ-SPH diffusion) on one lattice at one spacing and stress.
#[derive(Clone, Debug)]
pub struct StateSpaceDispersion {
    dim: usize,
    mass: f64,
    rho0: f64,
    neighbours: usize,
    blocks: Vec<StateBlock>,
}

/// One mode of the state-space problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateMode {
    /// `−Re λ` (c/h), positive when the mode decays.
    pub damping_rate: f64,
    /// `|Im λ|` (c/h).
    pub frequency: f64,
}

/// The modes of eigenvalues `λ` of a first-order problem, the least damped first, with rates
/// and frequencies below `floor` (the matrix's round-off) zero, and every `λ` with `|λ|` below
/// `√floor` zero: a defective zero eigenvalue (a neutral mode that drifts linearly) splits
/// under round-off ε into `±√ε`-sized pairs, the counterpart of the `ω²` floor of
/// [`super::linearised::LinearisedDispersion::growth_rate`].
pub fn modes_of(lambda: &[Complex64], floor: f64) -> Vec<StateMode> {
    let cluster = floor.sqrt();
    let clean = |x: f64| if x.abs() <= floor { 0.0 } else { x };
    let mut modes: Vec<StateMode> = lambda
        .iter()
        .map(|z| {
            if z.norm() <= cluster {
                StateMode {
                    damping_rate: 0.0,
                    frequency: 0.0,
                }
            } else {
                StateMode {
                    damping_rate: clean(0.0 - z.re),
                    frequency: clean(z.im.abs()),
                }
            }
        })
        .collect();
    modes.sort_by(|a, b| {
        a.damping_rate
            .total_cmp(&b.damping_rate)
            .then(a.frequency.total_cmp(&b.frequency))
    });
    modes
}

impl StateSpaceDispersion {
    /// Linearises `choice` with continuity density and `diffusion` (none: the plain
    /// continuity equation) with `kernel` (h = 1) on `lattice` at spacing `q = Δx/h` about the
    /// background stress `s = σ0/(ρ0c²)`.
    pub fn continuum(
        kernel: &Kernel,
        lattice: &Lattice,
        spacing: f64,
        stress: f64,
        choice: SchemeChoice,
        diffusion: Option<DensityDiffusion>,
    ) -> Result<Self, StabilityError> {
        check(lattice, kernel.dim(), spacing)?;
        let dim = lattice.dim();
        let mass = spacing.powi(dim as i32);
        let support = kernel.support();
        // The diffusion at the origin reads the renormalised gradients of its neighbours,
        // and the pair forces the neighbours' densities only (which are state): two ranges.
        let reach = 2.0 * support;
        let Patch { sites, links } = Patch::new(lattice, spacing, reach, support);
        let x0: Vec<[f64; 3]> = sites.iter().map(|r| r.map(|c| c * spacing)).collect();
        let n = x0.len();
        let m = vec![mass; n];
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
            grad_h: None,
        };
        let cloud = Cloud {
            dim,
            x: &x0,
            m: &m,
            links: &links,
        };
        let rho0 = continuum.density_of(&cloud, 0)?;
        continuum.eos = LinearEos {
            c: 1.0,
            rho0,
            sigma0: stress * rho0,
        };
        let interaction = Interaction::Continuum(Box::new(continuum));
        // Seeds: (site, what) with what 0..dim a position, dim..2dim a velocity, 2dim the
        // density.
        let seeds: Vec<(usize, usize)> = (1..n)
            .filter(|&j| norm(&x0[j]) < reach * (1.0 + 1e-12))
            .flat_map(|j| (0..=2 * dim).map(move |w| (j, w)))
            .collect();
        let eval = |j: usize, what: usize| -> Result<([f64; 3], f64), StabilityError> {
            let lift = |p: &[f64; 3]| p.map(|c| Dual64::new(c, 0.0));
            let mut x: Vec<[Dual64; 3]> = x0.iter().map(lift).collect();
            let mut v: Vec<[Dual64; 3]> = vec![[Dual64::new(0.0, 0.0); 3]; n];
            let mut rho: Vec<Dual64> = vec![Dual64::new(rho0, 0.0); n];
            if what < dim {
                x[j][what].eps = 1.0;
            } else if what < 2 * dim {
                v[j][what - dim].eps = 1.0;
            } else {
                rho[j].eps = 1.0;
            }
            let cloud = Cloud {
                dim,
                x: &x,
                m: &m,
                links: &links,
            };
            let a = if what < dim || what == 2 * dim {
                interaction.accelerations(&cloud, &rho, &[0])?[0].map(|c| c.eps)
            } else {
                [0.0; 3]
            };
            let rate = if what >= dim {
                let mut r = continuity_rate(&cloud, &v, kernel, 1.0, 0);
                if let Some(dd) = diffusion {
                    r += dd.rates(&cloud, &rho, kernel, 1.0, 1.0, &[0])?[0];
                }
                r.eps
            } else {
                0.0
            };
            Ok((a, rate))
        };
        let values: Vec<([f64; 3], f64)> = seeds
            .par_iter()
            .map(|&(j, w)| eval(j, w))
            .collect::<Result<_, StabilityError>>()?;
        let mut blocks: Vec<StateBlock> = Vec::new();
        for (&(j, what), &(a, rate)) in seeds.iter().zip(&values) {
            if blocks.last().is_none_or(|b| b.r != sites[j]) {
                blocks.push(StateBlock {
                    r: sites[j],
                    ax: [[0.0; 3]; 3],
                    arho: [0.0; 3],
                    rv: [0.0; 3],
                    rrho: 0.0,
                });
            }
            let b = blocks.last_mut().expect("pushed above");
            if what < dim {
                for (row, &c) in b.ax.iter_mut().zip(&a).take(dim) {
                    row[what] = c;
                }
            } else if what < 2 * dim {
                b.rv[what - dim] = rate;
            } else {
                b.arho = a;
                b.rrho = rate;
            }
        }
        Ok(StateSpaceDispersion {
            dim,
            mass,
            rho0,
            neighbours: links[0].len(),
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

    /// Direct neighbours of a site.
    pub fn neighbours(&self) -> usize {
        self.neighbours
    }

    /// The Jacobian blocks of the sites `j ≠ 0` within the reach.
    pub fn blocks(&self) -> &[StateBlock] {
        &self.blocks
    }

    /// `A(k)` (k in units of 1/Δx), `(2d + 1) × (2d + 1)`, on `Y = (U, V, P)`.
    pub fn matrix(&self, k: &Vec3) -> Mat<Complex64> {
        let d = self.dim;
        let mut a = Mat::<Complex64>::zeros(2 * d + 1, 2 * d + 1);
        for i in 0..d {
            a[(i, d + i)] = Complex64::new(1.0, 0.0);
        }
        for b in &self.blocks {
            let (s, c) = sin_cos_pi(dot(k, &b.r) / std::f64::consts::TAU);
            // e^{iθ} − 1 with θ = k·R: −2 sin²(θ/2) + i 2 sin(θ/2) cos(θ/2).
            let f = Complex64::new(-2.0 * s * s, 2.0 * s * c);
            for r in 0..d {
                for col in 0..d {
                    a[(d + r, col)] += f * b.ax[r][col];
                }
                a[(d + r, 2 * d)] += f * b.arho[r];
                a[(2 * d, d + r)] += f * b.rv[r];
            }
            a[(2 * d, 2 * d)] += f * b.rrho;
        }
        a
    }

    /// The round-off level of the rates: `A(k)` sums the blocks with weights of modulus
    /// ≤ 2, so eigenvalues below `1e-13 · 2 Σ_j max |J_0j|` (a hundred ulps of the terms) are
    /// zero to round-off.
    pub fn rate_roundoff(&self) -> f64 {
        let terms: f64 = self
            .blocks
            .iter()
            .map(|b| {
                let m = b.ax.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
                let m = b.arho.iter().chain(&b.rv).fold(m, |m, x| m.max(x.abs()));
                m.max(b.rrho.abs())
            })
            .sum();
        1e-13 * 2.0 * terms.max(1.0)
    }

    /// Every mode's damping rate and frequency at `k`, the least damped (or fastest growing)
    /// first, cleaned of round-off by [`modes_of`] at [`Self::rate_roundoff`].
    pub fn modes(&self, k: &Vec3) -> Result<Vec<StateMode>, StabilityError> {
        Ok(modes_of(
            &self.matrix(k).eigenvalues()?,
            self.rate_roundoff(),
        ))
    }

    /// The eigenvalue `λ` with the largest `Im λ` at `k` (the forward acoustic wave) and its
    /// eigenvector on `Y = (U, V, P)`, scaled to `|U| = 1` (faer's eigen-decomposition).
    pub fn fastest_wave(&self, k: &Vec3) -> Result<(Complex64, Vec<Complex64>), StabilityError> {
        let a = self.matrix(k);
        let evd = a.eigen()?;
        let (u, vals) = (evd.U(), evd.S());
        let n = a.nrows();
        let best = (0..n)
            .max_by(|&i, &j| vals[i].im.total_cmp(&vals[j].im))
            .expect("A is not empty");
        let mut y: Vec<Complex64> = (0..n).map(|r| u[(r, best)]).collect();
        let norm_u = y[..self.dim]
            .iter()
            .map(|z| z.norm_sqr())
            .sum::<f64>()
            .sqrt();
        if norm_u > 0.0 {
            for z in y.iter_mut() {
                *z /= norm_u;
            }
        }
        Ok((vals[best], y))
    }

    /// The growth rate `max(0, max Re λ)` at `k` (c/h).
    pub fn growth_rate(&self, k: &Vec3) -> Result<f64, StabilityError> {
        Ok(self
            .modes(k)?
            .first()
            .map_or(0.0, |m| (-m.damping_rate).max(0.0)))
    }
}
