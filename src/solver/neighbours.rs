//! Neighbour search: a cell list with periodic and open axes, and a Verlet list on top of it.
//!
//! Particles are binned into cells of side ≥ the search radius; each particle's neighbours are
//! found in its own and the adjacent cells (all cells of an axis that has fewer than three).
//! Rows are kept in chunks of [`CHUNK`] particles, in particle order and, within a particle, in
//! cell order and particle index, so the list is the same whatever the number of threads.
//!
//! [`VerletList`] keeps the candidates within `R + skin` from the last cell-list build and, every
//! step, filters them to the pairs within `R` with fresh separations and kernel values; it
//! rebuilds the candidates once a particle has moved more than `skin/2` since the last build
//! (no pair can then have crossed into `R` unseen: their distance changed by at most `skin`).
//! It keeps each pair once, in the row of its lower index (a [`PairList`]): half the
//! separations, kernel values and stores of a full list, summed with [`super::pair_sum`].

use rayon::prelude::*;

pub use super::neighbour_list::{CHUNK, Neighbour, NeighbourList, PairList};
use super::neighbour_list::{Chunk, chunk_rows};
use super::pair_sum::{self, PairPass};
use super::particles::{Domain, Particles};
use crate::kernel::{Kernel, KernelAt};
use crate::lattice::Vec3;

impl NeighbourList {
    /// Builds the list within the kernel's support `R h` and stores `W` and `W'/r` of every
    /// pair, so that the passes evaluate the kernel once per pair and step.
    pub fn build_for(p: &Particles, domain: &Domain, kernel: &Kernel, h: f64) -> Self {
        let mut nl = NeighbourList::build(p, domain, kernel.support() * h);
        let at = kernel.at(h);
        nl.chunks.par_iter_mut().for_each(|c| {
            for n in &mut c.items {
                (n.w, n.dwr) = kernel_values(&at, n.r2());
            }
        });
        nl
    }

    /// Builds the list for `radius` with a cell list (periodic axes need `radius < length/2`).
    pub fn build(p: &Particles, domain: &Domain, radius: f64) -> Self {
        let r2 = radius * radius;
        let chunks = search(p, domain, radius, |i, j| {
            let dx = domain.separation(&p.x[i], &p.x[j as usize]);
            let d2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
            (d2 < r2).then_some(Neighbour {
                j,
                dx,
                w: 0.0,
                dwr: 0.0,
            })
        });
        NeighbourList { chunks }
    }
}

/// `(W, W'/r)` at squared distance `r2`, as `W'·r·(1/r²)`: the division needs only `r²`, so
/// it runs alongside the square root and the kernel's evaluation instead of after them (two
/// roundings more than `W'/r`, a few ulps).
#[inline(always)]
fn kernel_values(kernel: &KernelAt, r2: f64) -> (f64, f64) {
    let inv_r2 = 1.0 / r2;
    let r = r2.sqrt();
    let (w, dw) = kernel.w_dw(r);
    // Coincident particles: W'(r)/r → W''(0), not 0/0 (their pair force, ∝ x_i − x_j, is 0).
    if r2 > 0.0 {
        (w, dw * r * inv_r2)
    } else {
        (w, kernel.d2w_origin())
    }
}

/// The rows of a cell-list search for `radius`, in chunks of [`CHUNK`] particles: row `i` holds
/// `item(i, j)` of every other particle `j` in the cells around `i` (in cell order and particle
/// index) for which it is `Some` (the closure tests the distance).
fn search<T: Send>(
    p: &Particles,
    domain: &Domain,
    radius: f64,
    item: impl Fn(usize, u32) -> Option<T> + Sync,
) -> Vec<Chunk<T>> {
    let grid = CellGrid::new(p, domain, radius);
    (0..p.len().div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let range = c * CHUNK..((c + 1) * CHUNK).min(p.len());
            let mut chunk = Chunk {
                offsets: Vec::with_capacity(range.len() + 1),
                items: Vec::with_capacity(range.len() * 32),
            };
            chunk.clear();
            for i in range {
                grid.visit(i, |j| chunk.items.extend(item(i, j)));
                chunk.end_row();
            }
            chunk
        })
        .collect()
}

/// The cell grid of one build.
struct CellGrid<'a> {
    p: &'a Particles,
    domain: &'a Domain,
    lo: Vec3,
    side: Vec3,
    ncell: [usize; 3],
    head: Vec<usize>,
    members: Vec<u32>,
}

impl<'a> CellGrid<'a> {
    /// Bins the particles: periodic axes span the box, open axes the particles' bounding box.
    fn new(p: &'a Particles, domain: &'a Domain, radius: f64) -> Self {
        let dim = domain.dim;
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
        let mut grid = CellGrid {
            p,
            domain,
            lo,
            side,
            ncell,
            head: Vec::new(),
            members: Vec::new(),
        };
        let total = ncell[0] * ncell[1] * ncell[2];
        let mut head = vec![0usize; total + 1];
        let cells: Vec<usize> = p.x.iter().map(|x| grid.flat(grid.cell_of(x))).collect();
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
        grid.head = head;
        grid.members = members;
        grid
    }

    fn cell_of(&self, x: &Vec3) -> [usize; 3] {
        std::array::from_fn(|a| {
            if a >= self.domain.dim {
                return 0;
            }
            let c = ((x[a] - self.lo[a]) / self.side[a]).floor();
            (c.max(0.0) as usize).min(self.ncell[a] - 1)
        })
    }

    fn flat(&self, c: [usize; 3]) -> usize {
        (c[2] * self.ncell[1] + c[1]) * self.ncell[0] + c[0]
    }

    /// Cells to visit on axis `a` around cell `c`: c − 1, c, c + 1 (wrapped or clipped), or every
    /// cell of an axis with fewer than three; at most three, ascending, no repeats.
    fn axis_cells(&self, a: usize, c: usize) -> ([usize; 3], usize) {
        let mut v = [0usize; 3];
        if a >= self.domain.dim {
            return (v, 1);
        }
        let n = self.ncell[a];
        if n < 3 {
            for (i, x) in v.iter_mut().enumerate().take(n) {
                *x = i;
            }
            return (v, n);
        }
        let mut len = 0;
        for d in [-1i64, 0, 1] {
            let k = c as i64 + d;
            let cell = if self.domain.periodic[a] {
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
    }

    /// Calls `f(j)` for every other particle in the cells around particle `i`.
    fn visit(&self, i: usize, mut f: impl FnMut(u32)) {
        let c = self.cell_of(&self.p.x[i]);
        let (zs, nz) = self.axis_cells(2, c[2]);
        let (ys, ny) = self.axis_cells(1, c[1]);
        let (xs, nx) = self.axis_cells(0, c[0]);
        for &cz in &zs[..nz] {
            for &cy in &ys[..ny] {
                for &cx in &xs[..nx] {
                    let cell = self.flat([cx, cy, cz]);
                    for &j in &self.members[self.head[cell]..self.head[cell + 1]] {
                        if j as usize != i {
                            f(j);
                        }
                    }
                }
            }
        }
    }
}

/// What a [`VerletList`] carries from step to step, for a checkpoint: the candidates (rows of
/// each chunk: row starts and the indices of the later neighbours, in their order), the
/// positions of their last build, the skin and the rebuild count. The filtered list is not part
/// of it: it is the candidates filtered at the current positions, recomputed on restore.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VerletState {
    /// Per chunk: row starts (relative, with the end) and the candidates' indices.
    pub candidates: Vec<(Vec<usize>, Vec<u32>)>,
    /// Positions at the last build.
    pub reference: Vec<Vec3>,
    /// The skin.
    pub skin: f64,
    /// Builds so far.
    pub rebuilds: u64,
}

impl VerletState {
    /// Refuses a state that cannot belong to `n` particles (a damaged or edited checkpoint):
    /// one chunk of rows per [`CHUNK`] particles, row starts from 0 to the chunk's length in
    /// order, neighbour indices above the row's particle and below `n`, a finite non-negative
    /// skin and `n` reference positions.
    pub fn check(&self, n: usize) -> Result<(), String> {
        let bad = |what: String| Err(format!("its neighbour candidates {what}"));
        if self.candidates.len() != n.div_ceil(CHUNK) || self.reference.len() != n {
            return bad(format!(
                "cover {} chunks and {} positions, not {n} particles",
                self.candidates.len(),
                self.reference.len()
            ));
        }
        for (c, (offsets, items)) in self.candidates.iter().enumerate() {
            let rows = CHUNK.min(n - c * CHUNK);
            let ordered = offsets.windows(2).all(|w| w[0] <= w[1]);
            if offsets.len() != rows + 1
                || offsets.first() != Some(&0)
                || offsets.last() != Some(&items.len())
                || !ordered
            {
                return bad(format!("have malformed row starts in chunk {c}"));
            }
            if let Some(j) = items.iter().find(|&&j| j as usize >= n) {
                return bad(format!("name particle {j} of {n} in chunk {c}"));
            }
            // Each pair is kept once, in the row of its lower index.
            for k in 0..rows {
                let i = c * CHUNK + k;
                if let Some(j) = items[offsets[k]..offsets[k + 1]]
                    .iter()
                    .find(|&&j| j as usize <= i)
                {
                    return bad(format!("pair particle {i} with {j}, not with a later one"));
                }
            }
        }
        if !(self.skin.is_finite() && self.skin >= 0.0) {
            return bad(format!("have the skin {}", self.skin));
        }
        Ok(())
    }
}

/// A Verlet list: candidates within `R + skin` (each pair once, in the row of its lower
/// index), filtered every step to the pairs within the kernel support `R`.
#[derive(Clone, Debug, Default)]
pub struct VerletList {
    candidates: Vec<Chunk<u32>>,
    reference: Vec<Vec3>,
    skin: f64,
    list: PairList,
    rebuilds: u64,
}

impl VerletList {
    /// Candidates for the current positions and the filtered list. The skin is 0.2 R, less on a
    /// periodic axis whose box leaves no room (the cell list needs `R + skin < L/2`).
    pub fn new(p: &Particles, domain: &Domain, kernel: &Kernel, h: f64) -> Self {
        let radius = kernel.support() * h;
        let room = (0..domain.dim)
            .filter(|&a| domain.periodic[a])
            .map(|a| 0.5 * (0.5 * domain.length[a] - radius))
            .fold(f64::INFINITY, f64::min);
        let mut v = VerletList {
            skin: (0.2 * radius).min(room).max(0.0),
            ..VerletList::default()
        };
        v.rebuild(p, domain, radius);
        v.filter(p, domain, kernel, h);
        v
    }

    /// The state a checkpoint keeps.
    pub fn state(&self) -> VerletState {
        VerletState {
            candidates: self
                .candidates
                .iter()
                .map(|c| (c.offsets.clone(), c.items.clone()))
                .collect(),
            reference: self.reference.clone(),
            skin: self.skin,
            rebuilds: self.rebuilds,
        }
    }

    /// The list of a checkpoint's `state`, filtered at the positions `p`: the same candidates in
    /// the same order, so the run continues with the same sums, bit for bit.
    pub fn restore(
        state: VerletState,
        p: &Particles,
        domain: &Domain,
        kernel: &Kernel,
        h: f64,
    ) -> Self {
        let mut v = VerletList {
            candidates: state
                .candidates
                .into_iter()
                .map(|(offsets, items)| Chunk { offsets, items })
                .collect(),
            reference: state.reference,
            skin: state.skin,
            list: PairList::default(),
            rebuilds: state.rebuilds,
        };
        v.filter(p, domain, kernel, h);
        v
    }

    /// The pairs within the support for the positions of the last update.
    pub fn list(&self) -> &PairList {
        &self.list
    }

    /// How many times the candidates were rebuilt (the first build included).
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// The skin.
    pub fn skin(&self) -> f64 {
        self.skin
    }

    /// Updates the list for the current positions: rebuilds the candidates if a particle moved
    /// more than half the skin since the last build, then filters them.
    pub fn update(&mut self, p: &Particles, domain: &Domain, kernel: &Kernel, h: f64) {
        self.refresh(p, domain, kernel.support() * h);
        self.filter(p, domain, kernel, h);
    }

    /// [`Self::update`] fused with the sums of `pass` ([`pair_sum::symmetric_sum`]): each chunk's
    /// rows are summed as soon as they are filtered, while they are in cache.
    pub fn update_with<P: PairPass>(
        &mut self,
        p: &Particles,
        domain: &Domain,
        kernel: &Kernel,
        h: f64,
        pass: &P,
    ) -> Vec<P::Sum> {
        self.refresh(p, domain, kernel.support() * h);
        let filter = Filter::new(p, domain, kernel, h);
        let candidates = &self.candidates;
        self.list
            .0
            .chunks
            .resize_with(candidates.len(), Chunk::default);
        pair_sum::sum_by_chunks(p.len(), &mut self.list.0.chunks, pass, |c, out, window| {
            filter.chunk(c, &candidates[c], out);
            pair_sum::scatter(pass, chunk_rows(out, c), c * CHUNK, window)
        })
    }

    /// Rebuilds the candidates if a particle moved more than half the skin since the last build.
    fn refresh(&mut self, p: &Particles, domain: &Domain, radius: f64) {
        let moved =
            p.x.par_iter()
                .zip(&self.reference)
                .map(|(x, x0)| {
                    let d = domain.separation(x, x0);
                    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
                })
                .reduce(|| 0.0, f64::max);
        // (A NaN position is dropped by the max; the step's non-finite check reports it.)
        if moved.sqrt() > 0.5 * self.skin || p.len() != self.reference.len() {
            self.rebuild(p, domain, radius);
        }
    }

    /// New candidates: each pair within `radius + skin` once, in the row of its lower index
    /// (the later particles of each row, their distances not computed for the earlier ones).
    fn rebuild(&mut self, p: &Particles, domain: &Domain, radius: f64) {
        let reach = radius + self.skin;
        let r2 = reach * reach;
        self.candidates = search(p, domain, reach, |i, j| {
            if j as usize <= i {
                return None;
            }
            let dx = domain.separation(&p.x[i], &p.x[j as usize]);
            (dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2] < r2).then_some(j)
        });
        self.reference = p.x.clone();
        self.rebuilds += 1;
    }

    fn filter(&mut self, p: &Particles, domain: &Domain, kernel: &Kernel, h: f64) {
        let filter = Filter::new(p, domain, kernel, h);
        self.list
            .0
            .chunks
            .resize_with(self.candidates.len(), Chunk::default);
        self.list
            .0
            .chunks
            .par_iter_mut()
            .zip(&self.candidates)
            .enumerate()
            .for_each(|(c, (out, cand))| filter.chunk(c, cand, out));
    }
}

/// The per-step filter of the candidates: separations at the current positions, the pairs
/// within the support and their kernel values.
struct Filter<'a> {
    p: &'a Particles,
    domain: &'a Domain,
    at: KernelAt<'a>,
    r2: f64,
    periodic: bool,
}

impl<'a> Filter<'a> {
    fn new(p: &'a Particles, domain: &'a Domain, kernel: &'a Kernel, h: f64) -> Self {
        let radius = kernel.support() * h;
        Filter {
            p,
            domain,
            at: kernel.at(h),
            r2: radius * radius,
            // Open axes need no image shift (components past the dimension are zero).
            periodic: domain.periodic.iter().any(|&p| p),
        }
    }

    /// Fills `out` with the pairs of chunk `c` among its candidates `cand`.
    #[inline]
    fn chunk(&self, c: usize, cand: &Chunk<u32>, out: &mut Chunk<Neighbour>) {
        let x = &self.p.x;
        out.clear();
        for k in 0..cand.offsets.len() - 1 {
            let xi = x[c * CHUNK + k];
            for &j in cand.row(k) {
                let xj = &x[j as usize];
                let dx = if self.periodic {
                    self.domain.separation(&xi, xj)
                } else {
                    [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]]
                };
                let d2 = dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2];
                if d2 < self.r2 {
                    let (w, dwr) = kernel_values(&self.at, d2);
                    out.items.push(Neighbour { j, dx, w, dwr });
                }
            }
            out.end_row();
        }
    }
}
