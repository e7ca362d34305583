//! A particle set as the discretised equations see it: positions in any [`Real`], masses and
//! the neighbour links of every particle.

use super::Real;
use crate::lattice::Vec3;

/// A neighbour link: particle `j`, seen from i at `x_i − x_j + shift` (the periodic image).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// The neighbour.
    pub j: u32,
    /// The image shift (zero without periodic boundaries).
    pub shift: Vec3,
}

/// A particle set: positions in T, masses, and the neighbour links of every particle
/// (symmetric: j in i's links iff i in j's; no self links).
#[derive(Clone, Copy, Debug)]
pub struct Cloud<'a, T> {
    /// Dimension (1, 2 or 3).
    pub dim: usize,
    /// Positions (components past `dim` are zero).
    pub x: &'a [[T; 3]],
    /// Masses.
    pub m: &'a [f64],
    /// Neighbour links.
    pub links: &'a [Vec<Link>],
}

impl<T: Real> Cloud<'_, T> {
    /// `(x_i − x_j + shift, |…|)` of a link.
    #[inline]
    pub fn separation(&self, i: usize, l: &Link) -> ([T; 3], T) {
        let (xi, xj) = (&self.x[i], &self.x[l.j as usize]);
        let mut d = [T::zero(); 3];
        let mut r2 = T::zero();
        for a in 0..self.dim {
            d[a] = xi[a] - xj[a] + l.shift[a];
            r2 += d[a] * d[a];
        }
        (d, r2.sqrt())
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True for an empty set.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}
