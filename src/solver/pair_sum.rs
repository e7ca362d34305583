//! Sums over pairs with each pair visited once: the pair's term for `i` and its term for `j`
//! come from one evaluation (the separation, kernel values and velocity difference are shared).
//!
//! A [`PairPass`] names, for a pair `(i, j)`, the term it adds to each particle. Two drivers sum
//! it:
//! - [`symmetric_sum`] over a [`PairList`] (each pair once, in the row of its lower index). Rows
//!   come in chunks of [`CHUNK`] particles, processed in two phases, even chunks then odd ones
//!   (see [`sum_by_chunks`]). A chunk adds its terms to the sums of its own and of the next
//!   chunk, so no two chunks of a phase touch one sum. Terms for particles further on (periodic
//!   images, contacts between bodies listed apart) are kept and added afterwards, in a fixed
//!   order. Every sum is thus added up in one order whatever the number of threads: the same
//!   scene gives the same bits on one thread or two.
//! - [`gather_sum`] over a full [`NeighbourList`]: each particle adds its own terms from its
//!   row, every pair evaluated twice. It is the reference the symmetric sum is tested against
//!   (the `j` term of a pair must equal the `i` term of the mirrored pair), and the simple path
//!   for one-off sums.

use rayon::prelude::*;

use super::neighbour_list::{CHUNK, Neighbour, NeighbourList, PairList};

/// What one pass over the pairs sums.
pub trait PairPass: Sync {
    /// The per-particle sum.
    type Sum: Copy + Default + Send + Sync;

    /// The particle's own term, where its sum starts (zero unless overridden).
    #[inline(always)]
    fn own(&self, _i: usize) -> Self::Sum {
        Self::Sum::default()
    }

    /// Adds the terms of the pair of `i` and its neighbour `n` (`n.dx = x_i − x_j`) to `to_i`
    /// and `to_j`, in place (the sums stay in registers; no term is built and copied).
    fn pair(&self, i: usize, n: &Neighbour, to_i: &mut Self::Sum, to_j: &mut Self::Sum);

    /// `to += term`.
    fn add(&self, to: &mut Self::Sum, term: &Self::Sum);
}

/// Terms for particles past a chunk's window: `(j, term)` in the order they arose.
pub type FarTerms<T> = Vec<(u32, T)>;

/// The sums of `pass` over `pairs`, each pair evaluated once.
pub fn symmetric_sum<P: PairPass>(pairs: &PairList, pass: &P) -> Vec<P::Sum> {
    let mut none = vec![(); pairs.chunk_count()];
    sum_by_chunks(pairs.len(), &mut none, pass, |c, _, window| {
        scatter(pass, pairs.rows(c), c * CHUNK, window)
    })
}

/// The sums of `pass` over a full list, each particle gathering its own terms.
pub fn gather_sum<P: PairPass>(nl: &NeighbourList, pass: &P) -> Vec<P::Sum> {
    (0..nl.len())
        .into_par_iter()
        .map(|i| {
            let (mut row, mut unused) = (P::Sum::default(), P::Sum::default());
            for n in nl.of(i) {
                pass.pair(i, n, &mut row, &mut unused);
            }
            let mut sum = pass.own(i);
            pass.add(&mut sum, &row);
            sum
        })
        .collect()
}

/// The sums of `pass` over `n` particles: every particle's own term, then `scatter_chunk(c,
/// item c, window c)` for every chunk, even chunks in parallel and then odd ones (it adds chunk
/// `c`'s pairs to the window of chunks `c` and `c + 1`, e.g. with [`scatter`], and returns the
/// far terms), then the far terms in chunk-phase order.
/// `items` holds one entry per chunk (the rows a fused neighbour update fills first).
pub fn sum_by_chunks<P: PairPass, U: Send>(
    n: usize,
    items: &mut [U],
    pass: &P,
    scatter_chunk: impl Fn(usize, &mut U, &mut [P::Sum]) -> FarTerms<P::Sum> + Sync,
) -> Vec<P::Sum> {
    let mut sums: Vec<P::Sum> = (0..n).into_par_iter().map(|i| pass.own(i)).collect();
    let far = in_two_phases(&mut sums, items, scatter_chunk);
    for (j, t) in far.iter().flatten() {
        pass.add(&mut sums[*j as usize], t);
    }
    sums
}

/// Runs `f(c, item c, window c)` for every chunk `c`, where `window c` is the sums of chunks `c`
/// and `c + 1` (particles from `c·CHUNK`): the even chunks in parallel, then the odd ones. The
/// windows of one phase are disjoint, so each sum receives its terms in one fixed order: from
/// chunk `c − 1` (the other phase, earlier or later but always the same), then from its own
/// chunk in row order. `items` holds one entry per chunk (a chunk's neighbour rows to fill).
fn in_two_phases<T, U, R>(
    sums: &mut [T],
    items: &mut [U],
    f: impl Fn(usize, &mut U, &mut [T]) -> R + Sync,
) -> Vec<R>
where
    T: Send,
    U: Send,
    R: Send,
{
    debug_assert_eq!(items.len(), sums.len().div_ceil(CHUNK));
    let mut out = Vec::with_capacity(items.len());
    for phase in 0..2 {
        let from = (phase * CHUNK).min(sums.len());
        let first = phase.min(items.len());
        let results: Vec<R> = sums[from..]
            .par_chunks_mut(2 * CHUNK)
            .zip(items[first..].par_chunks_mut(2))
            .enumerate()
            .map(|(k, (window, item))| f(2 * k + phase, &mut item[0], window))
            .collect();
        out.extend(results);
    }
    out
}

/// Adds the terms of the rows `(i, pairs of i)` of one chunk to `window` (the sums from particle
/// `base` on): `i`'s terms once its row is done, `j`'s as they come; the terms for particles
/// past the window are returned.
#[inline]
pub fn scatter<'a, P: PairPass>(
    pass: &P,
    rows: impl Iterator<Item = (usize, &'a [Neighbour])>,
    base: usize,
    window: &mut [P::Sum],
) -> FarTerms<P::Sum> {
    let mut far = Vec::new();
    for (i, row) in rows {
        let mut own = P::Sum::default();
        for n in row {
            match window.get_mut((n.j as usize).wrapping_sub(base)) {
                Some(s) => pass.pair(i, n, &mut own, s),
                None => {
                    let mut t = P::Sum::default();
                    pass.pair(i, n, &mut own, &mut t);
                    far.push((n.j, t));
                }
            }
        }
        pass.add(&mut window[i - base], &own);
    }
    far
}
