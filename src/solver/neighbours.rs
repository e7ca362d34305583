//! Cell-list neighbour search with periodic and open axes, rebuilt every step.
//!
//! Particles are binned into cells of side ≥ the search radius; each particle's neighbours are
//! found in its own and the adjacent cells (all cells of an axis that has fewer than three).
//! The list is in particle order and, within a particle, in cell order and particle index, so
//! it is the same whatever the number of threads.

use rayon::prelude::*;

use super::particles::{Domain, Particles};
use crate::kernel::Kernel;
use crate::lattice::Vec3;

/// One neighbour `j` of a particle `i`: the separation `x_i − x_j` (minimum image) and its length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Neighbour {
    /// Index of the neighbour.
    pub j: u32,
    /// `x_i − x_j`.
    pub dx: Vec3,
    /// `|x_i − x_j|`.
    pub r: f64,
    /// `W(r, h)` (filled by [`NeighbourList::build_for`]; zero after [`NeighbourList::build`]).
    pub w: f64,
    /// `W'(r, h)/r`, the factor of `∇_i W_ij = (W'/r)(x_i − x_j)` (same).
    pub dwr: f64,
}

/// Every particle's neighbours within the search radius (excluding itself), compressed rows.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    offsets: Vec<usize>,
    pairs: Vec<Neighbour>,
}

impl NeighbourList {
    /// The neighbours of particle `i`.
    #[inline]
    pub fn of(&self, i: usize) -> &[Neighbour] {
        &self.pairs[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Total number of (ordered) pairs.
    pub fn pairs(&self) -> usize {
        self.pairs.len()
    }

    /// The smallest pair distance, if any pair exists.
    pub fn min_distance(&self) -> Option<(f64, usize, usize)> {
        (0..self.offsets.len() - 1)
            .flat_map(|i| self.of(i).iter().map(move |n| (n.r, i, n.j as usize)))
            .min_by(|a, b| a.0.total_cmp(&b.0))
    }

    /// Builds the list within the kernel's support `R h` and stores `W` and `W'/r` of every pair,
    /// so that the density and momentum passes evaluate the kernel once per pair and step.
    pub fn build_for(p: &Particles, domain: &Domain, kernel: &Kernel, h: f64) -> Self {
        let mut nl = NeighbourList::build(p, domain, kernel.support() * h);
        nl.pairs.par_iter_mut().for_each(|n| {
            n.w = kernel.w_at(n.r, h);
            n.dwr = kernel.dw_at(n.r, h) / n.r;
        });
        nl
    }

    /// Builds the list for `radius` (periodic axes need `radius < length/2`).
    pub fn build(p: &Particles, domain: &Domain, radius: f64) -> Self {
        let dim = domain.dim;
        // Grid: periodic axes span the box; open axes span the particles' bounding box.
        let mut lo = [0.0; 3];
        let mut ncell = [1usize; 3];
        let mut side = [1.0; 3];
        for a in 0..dim {
            let (min, max) = if domain.periodic[a] {
                (0.0, domain.length[a])
            } else {
                p.x.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                        (l.min(x[a]), h.max(x[a]))
                    })
            };
            let extent = (max - min).max(radius);
            ncell[a] = ((extent / radius).floor() as usize).clamp(1, 1 << 20);
            side[a] = extent / ncell[a] as f64;
            lo[a] = min;
        }
        let cell_of = |x: &Vec3| -> [usize; 3] {
            std::array::from_fn(|a| {
                if a >= dim {
                    return 0;
                }
                let c = ((x[a] - lo[a]) / side[a]).floor();
                (c.max(0.0) as usize).min(ncell[a] - 1)
            })
        };
        let flat = |c: [usize; 3]| (c[2] * ncell[1] + c[1]) * ncell[0] + c[0];
        let total = ncell[0] * ncell[1] * ncell[2];
        let mut head = vec![0usize; total + 1];
        let cells: Vec<usize> = p.x.iter().map(|x| flat(cell_of(x))).collect();
        for &c in &cells {
            head[c + 1] += 1;
        }
        for c in 0..total {
            head[c + 1] += head[c];
        }
        let mut fill = head.clone();
        let mut members = vec![0u32; p.len()];
        for (i, &c) in cells.iter().enumerate() {
            members[fill[c]] = i as u32;
            fill[c] += 1;
        }
        // Cells to visit on each axis: c − 1, c, c + 1 (wrapped or clipped), or every cell of
        // an axis with fewer than three; at most three, in ascending order, no repeats.
        let axis_cells = |a: usize, c: usize| -> ([usize; 3], usize) {
            let mut v = [0usize; 3];
            if a >= dim {
                return (v, 1);
            }
            let n = ncell[a];
            if n < 3 {
                for (i, x) in v.iter_mut().enumerate().take(n) {
                    *x = i;
                }
                return (v, n);
            }
            let mut len = 0;
            for d in [-1i64, 0, 1] {
                let k = c as i64 + d;
                let cell = if domain.periodic[a] {
                    Some(k.rem_euclid(n as i64) as usize)
                } else {
                    (0..n as i64).contains(&k).then_some(k as usize)
                };
                if let Some(cell) = cell {
                    v[len] = cell;
                    len += 1;
                }
            }
            v[..len].sort_unstable();
            (v, len)
        };
        let r2 = radius * radius;
        let neighbours_of = |i: usize, out: &mut Vec<Neighbour>| {
            let c = cell_of(&p.x[i]);
            let (zs, nz) = axis_cells(2, c[2]);
            let (ys, ny) = axis_cells(1, c[1]);
            let (xs, nx) = axis_cells(0, c[0]);
            for &cz in &zs[..nz] {
                for &cy in &ys[..ny] {
                    for &cx in &xs[..nx] {
                        let cell = flat([cx, cy, cz]);
                        for &j in &members[head[cell]..head[cell + 1]] {
                            if j as usize == i {
                                continue;
                            }
                            let dx = domain.separation(&p.x[i], &p.x[j as usize]);
                            let d2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
                            if d2 < r2 {
                                out.push(Neighbour {
                                    j,
                                    dx,
                                    r: d2.sqrt(),
                                    w: 0.0,
                                    dwr: 0.0,
                                });
                            }
                        }
                    }
                }
            }
        };
        // Chunks of particles in parallel, one buffer per chunk (not per particle), joined in
        // particle order.
        const CHUNK: usize = 512;
        let chunks: Vec<(Vec<Neighbour>, Vec<usize>)> = (0..p.len().div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let range = c * CHUNK..((c + 1) * CHUNK).min(p.len());
                let mut pairs = Vec::with_capacity(range.len() * 24);
                let mut counts = Vec::with_capacity(range.len());
                for i in range {
                    let before = pairs.len();
                    neighbours_of(i, &mut pairs);
                    counts.push(pairs.len() - before);
                }
                (pairs, counts)
            })
            .collect();
        let mut offsets = Vec::with_capacity(p.len() + 1);
        offsets.push(0);
        let mut pairs = Vec::with_capacity(chunks.iter().map(|c| c.0.len()).sum());
        for (chunk, counts) in chunks {
            for n in counts {
                offsets.push(offsets.last().expect("non-empty") + n);
            }
            pairs.extend(chunk);
        }
        NeighbourList { offsets, pairs }
    }
}
