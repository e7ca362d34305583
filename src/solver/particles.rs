//! Particles and the periodic or open box they live in.

use crate::lattice::Vec3;
use crate::scheme::forces::{Cloud, Link};

/// The particles' state, as structure of arrays (components past the dimension are zero).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Particles {
    /// Dimension (1, 2 or 3).
    pub dim: usize,
    /// Positions.
    pub x: Vec<Vec3>,
    /// Velocities.
    pub v: Vec<Vec3>,
    /// Masses.
    pub m: Vec<f64>,
    /// Densities.
    pub rho: Vec<f64>,
    /// Isotropic stress σ (positive in tension): a fluid's whole stress, a solid's `−p`.
    pub sigma: Vec<f64>,
    /// A solid's deviatoric stress `S` (empty for a fluid); the full stress is `σ I + S`.
    pub dev: Vec<crate::scheme::Mat3>,
}

impl Particles {
    /// No particles, in dimension `dim`.
    pub fn empty(dim: usize) -> Self {
        Particles {
            dim,
            x: Vec::new(),
            v: Vec::new(),
            m: Vec::new(),
            rho: Vec::new(),
            sigma: Vec::new(),
            dev: Vec::new(),
        }
    }

    /// The positions and masses as the pair forces' [`Cloud`] over `links`.
    pub fn cloud<'a>(&'a self, links: &'a [Vec<Link>]) -> Cloud<'a, f64> {
        Cloud {
            dim: self.dim,
            x: &self.x,
            m: &self.m,
            links,
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}

/// The simulation box: `[0, length_a)` on every axis, each axis periodic or open.
#[derive(Clone, Debug, PartialEq)]
pub struct Domain {
    /// Dimension.
    pub dim: usize,
    /// Box lengths (periodic axes) or extents used for the cell grid (open axes).
    pub length: Vec3,
    /// Periodicity per axis.
    pub periodic: [bool; 3],
}

impl Domain {
    /// The separation `x_i − x_j` with the minimum-image convention on periodic axes, for
    /// positions inside the box (so `|x_i − x_j| < L`): one image shift when beyond `L/2`.
    /// Exactly antisymmetric in i and j (the tests of momentum conservation rely on it).
    #[inline]
    pub fn separation(&self, xi: &Vec3, xj: &Vec3) -> Vec3 {
        let mut d = [0.0; 3];
        for a in 0..self.dim {
            let mut s = xi[a] - xj[a];
            if self.periodic[a] {
                let l = self.length[a];
                if s > 0.5 * l {
                    s -= l;
                } else if s < -0.5 * l {
                    s += l;
                }
            }
            d[a] = s;
        }
        d
    }

    /// Wraps a position into the box on periodic axes.
    #[inline]
    pub fn wrap(&self, x: &mut Vec3) {
        for ((xa, &l), &periodic) in x
            .iter_mut()
            .zip(&self.length)
            .zip(&self.periodic)
            .take(self.dim)
        {
            if periodic {
                *xa -= l * (*xa / l).floor();
                if *xa >= l {
                    *xa -= l;
                }
            }
        }
    }
}
