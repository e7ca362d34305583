//! Periodic blocks of the lattices, built from conventional rectangular cells, with a seeded
//! Bloch mode.
//!
//! Conventional cells (in units of Δx, every lattice with unit volume per particle as in
//! [`crate::lattice`]): chain, square, sc one site; hexagonal the rectangle (1, √3) with sites
//! (0, 0), (½, √3/2), scaled by (2/√3)^½; bcc the cube with (0,0,0), (½,½,½), scaled by 2^⅓;
//! fcc the cube with (0,0,0), (0,½,½), (½,0,½), (½,½,0), scaled by 4^⅓.

use super::particles::{Domain, Particles};
use crate::lattice::{LatticeName, Vec3, dot};

/// A periodic block: particles on their lattice sites, and the sites.
#[derive(Clone, Debug)]
pub struct Block {
    /// The particles (density and stress still to be set by the model).
    pub particles: Particles,
    /// The periodic box.
    pub domain: Domain,
    /// Each particle's lattice site.
    pub sites: Vec<Vec3>,
}

/// A periodic block of `cells` conventional cells per axis at spacing `dx`, particle mass
/// `dx^d` (reference density 1).
pub fn periodic_block(lattice: LatticeName, cells: [usize; 3], dx: f64) -> Block {
    let dim = lattice.dim();
    let (side, basis) = lattice.conventional_cell();
    let n = std::array::from_fn::<usize, 3, _>(|a| if a < dim { cells[a].max(1) } else { 1 });
    let mut sites = Vec::new();
    for iz in 0..n[2] {
        for iy in 0..n[1] {
            for ix in 0..n[0] {
                for b in &basis {
                    let idx = [ix, iy, iz];
                    sites.push(std::array::from_fn(|a| {
                        if a < dim {
                            (idx[a] as f64 * side[a] + b[a]) * dx
                        } else {
                            0.0
                        }
                    }));
                }
            }
        }
    }
    let count = sites.len();
    let mass = dx.powi(dim as i32);
    Block {
        particles: Particles {
            dim,
            x: sites.clone(),
            v: vec![[0.0; 3]; count],
            m: vec![mass; count],
            rho: vec![1.0; count],
            sigma: vec![0.0; count],
            dev: Vec::new(),
        },
        domain: Domain {
            dim,
            length: std::array::from_fn(|a| {
                if a < dim {
                    n[a] as f64 * side[a] * dx
                } else {
                    0.0
                }
            }),
            periodic: std::array::from_fn(|a| a < dim),
        },
        sites,
    }
}

/// The real standing-wave mode `φ_j = cos(k·R_j)` with polarisation `e` (k in units of 1/Δx).
#[derive(Clone, Debug)]
pub struct Mode {
    /// Wavevector (units of 1/Δx, Cartesian).
    pub k: Vec3,
    /// Unit polarisation.
    pub e: Vec3,
    /// Spacing Δx (to turn positions into units of Δx).
    pub dx: f64,
}

impl Mode {
    /// `φ_j` at a site.
    pub fn shape(&self, site: &Vec3) -> f64 {
        (dot(&self.k, site) / self.dx).cos()
    }

    /// Displaces every particle by `amplitude φ_j e` and gives it the velocity
    /// `rate · amplitude φ_j e` (a growing eigenmode `e^{γt}` when `rate = γ`).
    pub fn seed(&self, block: &mut Block, amplitude: f64, rate: f64) {
        for ((x, v), s) in block
            .particles
            .x
            .iter_mut()
            .zip(block.particles.v.iter_mut())
            .zip(&block.sites)
        {
            let phi = self.shape(s);
            for c in 0..3 {
                x[c] = s[c] + amplitude * phi * self.e[c];
                v[c] = rate * amplitude * phi * self.e[c];
            }
            block.domain.wrap(x);
        }
    }

    /// The mode's amplitude in the current positions: the projection
    /// `Σ_j φ_j e·u_j / Σ_j φ_j²` of the displacements `u_j` (minimum image from the sites).
    pub fn amplitude(&self, particles: &Particles, domain: &Domain, sites: &[Vec3]) -> f64 {
        let (mut num, mut den) = (0.0, 0.0);
        for (x, s) in particles.x.iter().zip(sites) {
            let phi = self.shape(s);
            let u = domain.separation(x, s);
            num += phi * dot(&self.e, &u);
            den += phi * phi;
        }
        num / den
    }

    /// The mode's velocity amplitude: the projection `Σ_j φ_j e·v_j / Σ_j φ_j²`.
    pub fn velocity_amplitude(&self, particles: &Particles, sites: &[Vec3]) -> f64 {
        let (mut num, mut den) = (0.0, 0.0);
        for (v, s) in particles.v.iter().zip(sites) {
            let phi = self.shape(s);
            num += phi * dot(&self.e, v);
            den += phi * phi;
        }
        num / den
    }

    /// True if the mode is periodic on the block (`k·L ∈ 2πℤ` on every axis, to 1e-9).
    pub fn fits(&self, domain: &Domain) -> bool {
        (0..domain.dim).all(|a| {
            let turns = self.k[a] * domain.length[a] / self.dx / std::f64::consts::TAU;
            (turns - turns.round()).abs() < 1e-9
        })
    }
}

/// A periodic block of the lattice at reference spacing `dx` as total Lagrangian SPH's
/// reference, stretched by `stretch` with its box: the stretched block, and the reference
/// links within `radius` (minimum image in the reference box, brute force over the block).
pub fn stretched_block(
    lattice: LatticeName,
    cells: usize,
    dx: f64,
    stretch: f64,
    radius: f64,
) -> (Block, Vec<Vec3>, Vec<Vec<crate::scheme::forces::Link>>) {
    let reference = periodic_block(lattice, [cells; 3], dx);
    let xr = &reference.sites;
    let links = (0..xr.len())
        .map(|i| {
            (0..xr.len())
                .filter_map(|j| {
                    let d = reference.domain.separation(&xr[i], &xr[j]);
                    (j != i && dot(&d, &d).sqrt() < radius).then(|| crate::scheme::forces::Link {
                        j: j as u32,
                        shift: std::array::from_fn(|c| d[c] - (xr[i][c] - xr[j][c])),
                    })
                })
                .collect()
        })
        .collect();
    let mut block = reference.clone();
    for s in block.sites.iter_mut().chain(block.particles.x.iter_mut()) {
        *s = s.map(|c| c * stretch);
    }
    block.domain = Domain {
        length: block.domain.length.map(|c| c * stretch),
        ..block.domain
    };
    (block, reference.sites, links)
}
