//! The neighbour lists the passes sum over ([`super::pair_sum`]): rows of each particle's
//! neighbours, with the separation and kernel values of each pair, kept in chunks of [`CHUNK`]
//! particles in particle order (the unit of parallel work). A [`NeighbourList`] holds every
//! neighbour of every particle; a [`PairList`] each pair once, in the row of its lower index.
//! They are built by the cell-list search of [`super::neighbours`].

use crate::lattice::Vec3;

/// Particles per chunk of rows (the unit of parallel work).
pub const CHUNK: usize = 512;

/// One neighbour `j` of a particle `i`: the separation `x_i − x_j` (minimum image), its length,
/// and the kernel values of the pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Neighbour {
    /// Index of the neighbour.
    pub j: u32,
    /// `x_i − x_j`.
    pub dx: Vec3,
    /// `W(r, h)` (zero after [`NeighbourList::build`], which evaluates no kernel).
    pub w: f64,
    /// `W'(r, h)/r`, the factor of `∇_i W_ij = (W'/r)(x_i − x_j)` (same).
    pub dwr: f64,
}

impl Neighbour {
    /// `|x_i − x_j|²`.
    #[inline]
    pub fn r2(&self) -> f64 {
        self.dx[0] * self.dx[0] + self.dx[1] * self.dx[1] + self.dx[2] * self.dx[2]
    }

    /// `|x_i − x_j|` (recomputed, not stored: a smaller list is faster to stream).
    #[inline]
    pub fn r(&self) -> f64 {
        self.r2().sqrt()
    }
}

/// The rows of [`CHUNK`] consecutive particles.
#[derive(Clone, Debug)]
pub(super) struct Chunk<T> {
    /// Row starts, relative to the chunk, with the end of the last row.
    pub(super) offsets: Vec<usize>,
    /// The rows, one after the other.
    pub(super) items: Vec<T>,
}

impl<T> Default for Chunk<T> {
    fn default() -> Self {
        Chunk {
            offsets: vec![0],
            items: Vec::new(),
        }
    }
}

impl<T> Chunk<T> {
    pub(super) fn row(&self, k: usize) -> &[T] {
        &self.items[self.offsets[k]..self.offsets[k + 1]]
    }

    pub(super) fn clear(&mut self) {
        self.offsets.clear();
        self.offsets.push(0);
        self.items.clear();
    }

    pub(super) fn end_row(&mut self) {
        self.offsets.push(self.items.len());
    }
}

/// Every particle's neighbours within the search radius (excluding itself).
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    pub(super) chunks: Vec<Chunk<Neighbour>>,
}

impl NeighbourList {
    /// The neighbours of particle `i`.
    #[inline]
    pub fn of(&self, i: usize) -> &[Neighbour] {
        self.chunks[i / CHUNK].row(i % CHUNK)
    }

    /// Total number of (ordered) pairs.
    pub fn pairs(&self) -> usize {
        self.chunks.iter().map(|c| c.items.len()).sum()
    }

    /// Number of particles (rows).
    pub fn len(&self) -> usize {
        self.chunks.iter().map(|c| c.offsets.len() - 1).sum()
    }

    /// Whether the list has no particles.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The smallest pair distance, if any pair exists: `(r, i, j)`.
    pub fn min_distance(&self) -> Option<(f64, usize, usize)> {
        self.chunks
            .iter()
            .enumerate()
            .flat_map(|(c, chunk)| {
                (0..chunk.offsets.len() - 1).flat_map(move |k| {
                    chunk
                        .row(k)
                        .iter()
                        .map(move |n| (n.r(), c * CHUNK + k, n.j as usize))
                })
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
    }
}

/// Every pair within the search radius once, in the row of its lower index (`j > i`), with the
/// separation `x_i − x_j` and the kernel values: what the solver's passes sum over
/// ([`super::pair_sum::symmetric_sum`]).
#[derive(Clone, Debug, Default)]
pub struct PairList(pub(super) NeighbourList);

impl PairList {
    /// The pairs `(i, j > i)` of particle `i`.
    #[inline]
    pub fn of(&self, i: usize) -> &[Neighbour] {
        self.0.of(i)
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether the list has no particles.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Number of (unordered) pairs.
    pub fn pairs(&self) -> usize {
        self.0.pairs()
    }

    /// The smallest pair distance, if any pair exists: `(r, i, j)` with `i < j`.
    pub fn min_distance(&self) -> Option<(f64, usize, usize)> {
        self.0.min_distance()
    }

    /// Number of chunks of [`CHUNK`] rows.
    pub fn chunk_count(&self) -> usize {
        self.0.chunks.len()
    }

    /// The rows `(i, pairs of i)` of chunk `c`.
    pub fn rows(&self, c: usize) -> impl Iterator<Item = (usize, &[Neighbour])> {
        chunk_rows(&self.0.chunks[c], c)
    }

    /// The full list: every pair in the rows of both its particles (the mirrored entry with
    /// `x_j − x_i`). Row `i` holds the pairs of lower particles first, in their order, then
    /// its own.
    pub fn full(&self) -> NeighbourList {
        let n = self.len();
        let mut degree = vec![0usize; n];
        for i in 0..n {
            degree[i] += self.of(i).len();
            for nb in self.of(i) {
                degree[nb.j as usize] += 1;
            }
        }
        let mut chunks: Vec<Chunk<Neighbour>> = degree
            .chunks(CHUNK)
            .map(|d| {
                let mut offsets = Vec::with_capacity(d.len() + 1);
                offsets.push(0);
                for k in d {
                    offsets.push(offsets.last().unwrap() + k);
                }
                let blank = Neighbour {
                    j: 0,
                    dx: [0.0; 3],
                    w: 0.0,
                    dwr: 0.0,
                };
                Chunk {
                    items: vec![blank; *offsets.last().unwrap()],
                    offsets,
                }
            })
            .collect();
        let mut cursor: Vec<usize> = (0..n)
            .map(|i| chunks[i / CHUNK].offsets[i % CHUNK])
            .collect();
        let mut put = |chunks: &mut [Chunk<Neighbour>], row: usize, nb: Neighbour| {
            chunks[row / CHUNK].items[cursor[row]] = nb;
            cursor[row] += 1;
        };
        for i in 0..n {
            for nb in self.of(i) {
                put(&mut chunks, i, *nb);
                let mirrored = Neighbour {
                    j: i as u32,
                    dx: nb.dx.map(|d| -d),
                    ..*nb
                };
                put(&mut chunks, nb.j as usize, mirrored);
            }
        }
        NeighbourList { chunks }
    }
}

/// The rows `(i, row of i)` of chunk `c`.
pub(super) fn chunk_rows<T>(chunk: &Chunk<T>, c: usize) -> impl Iterator<Item = (usize, &[T])> {
    (0..chunk.offsets.len() - 1).map(move |k| (c * CHUNK + k, chunk.row(k)))
}
