//! A fill-reducing order for the sparse path's factorisations: geometric nested dissection
//! (A. George, "Nested dissection of a regular finite element mesh", SIAM J. Numer. Anal. 10,
//! 1973; the coordinate-bisection variant of Heath and Raghavan, "A Cartesian parallel nested
//! dissection algorithm", SIAM J. Matrix Anal. Appl. 16, 1995).
//!
//! The unknowns are cut at the median coordinate of their longest extent. The unknowns below
//! the cut that are coupled to one above it form the separator, numbered last; the two sides,
//! now uncoupled, are dissected in turn down to [`LEAF`] unknowns. Eliminating a side cannot
//! fill in the other, so the factor's fill stays within the separators' fronts (O(n^{4/3})
//! entries for a 3D lattice, George's bound). A periodic block needs
//! no special case: the couplings across the wrap put the unknowns next to the far face into
//! the separator as well.
//!
//! Measured on periodic sc blocks (3 unknowns per particle, couplings within 2.6 spacings): the
//! Cholesky factor held 38.3 and 101.8 million entries at 16³ and 20³ against AMD's 62.9 and
//! 177.2 million; at 12³ it held 10.7 against AMD's 9.3. On the SPH configurations' own
//! matrices (couplings within twice the support, four spacings at q = 1, and a periodic cut
//! needing two separators) it fills less only on the larger 3D blocks (sc 16³: 39.8 against
//! 46.7 million; sc 8³ and 12³: 1.50× and 1.18× AMD's; square 200²: 0.97×), so
//! [`super::sparse_modes`] keeps it only where it saves a margin.

use crate::lattice::Vec3;

/// Sets of at most this many unknowns are not cut further (numbered as they come). Measured
/// on the sc 20³ block: leaves of 64, 256, 1024 and 4096 unknowns gave factors of 102, 104, 114
/// and 124 million entries.
pub const LEAF: usize = 64;

/// The nested-dissection order of the unknowns of a symmetric sparsity pattern in compressed
/// columns (`col_ptr`, `row_idx`), unknown `r` sitting at `point(r)`: `order[new] = old`.
pub fn nested_dissection(
    col_ptr: &[usize],
    row_idx: &[usize],
    point: &dyn Fn(usize) -> Vec3,
) -> Vec<usize> {
    let n = col_ptr.len().saturating_sub(1);
    let points: Vec<Vec3> = (0..n).map(point).collect();
    let mut side = vec![Side::Outside; n];
    let mut order = Vec::with_capacity(n);
    dissect(
        &Pattern { col_ptr, row_idx },
        &points,
        (0..n).collect(),
        &mut side,
        &mut order,
    );
    order
}

/// The couplings of each unknown (a column's rows).
struct Pattern<'a> {
    col_ptr: &'a [usize],
    row_idx: &'a [usize],
}

impl Pattern<'_> {
    fn neighbours(&self, r: usize) -> &[usize] {
        &self.row_idx[self.col_ptr[r]..self.col_ptr[r + 1]]
    }
}

/// Which side of the current cut an unknown lies on (`Outside`: not in the set being cut).
#[derive(Clone, Copy, PartialEq)]
enum Side {
    Outside,
    Lower,
    Upper,
}

/// Appends the nested-dissection order of `set` to `order`; `side` is `Outside` everywhere on
/// entry and on return.
fn dissect(
    pattern: &Pattern<'_>,
    points: &[Vec3],
    set: Vec<usize>,
    side: &mut [Side],
    order: &mut Vec<usize>,
) {
    if set.len() <= LEAF {
        order.extend(set);
        return;
    }
    let extent = |a: usize| {
        let (lo, hi) = set
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &r| {
                (lo.min(points[r][a]), hi.max(points[r][a]))
            });
        hi - lo
    };
    let axis = (0..3)
        .max_by(|&a, &b| extent(a).total_cmp(&extent(b)))
        .expect("three axes");
    let mut coordinates: Vec<f64> = set.iter().map(|&r| points[r][axis]).collect();
    let middle = coordinates.len() / 2;
    let median = *coordinates.select_nth_unstable_by(middle, f64::total_cmp).1;
    // Below the median, or (where more than half the set shares the lowest coordinates) at it.
    let mut below = |strict: bool| {
        let mut lower = 0;
        for &r in &set {
            let c = points[r][axis];
            let is_lower = if strict { c < median } else { c <= median };
            side[r] = if is_lower { Side::Lower } else { Side::Upper };
            lower += usize::from(is_lower);
        }
        lower
    };
    let lower = match below(true) {
        0 => below(false),
        lower => lower,
    };
    if lower == 0 || lower == set.len() {
        // Every unknown at one coordinate along the longest extent: one point, not cut.
        for &r in &set {
            side[r] = Side::Outside;
        }
        order.extend(set);
        return;
    }
    let (mut lower_part, mut upper_part, mut separator) = (Vec::new(), Vec::new(), Vec::new());
    for &r in &set {
        match side[r] {
            Side::Upper => upper_part.push(r),
            _ if pattern
                .neighbours(r)
                .iter()
                .any(|&q| side[q] == Side::Upper) =>
            {
                separator.push(r)
            }
            _ => lower_part.push(r),
        }
    }
    for &r in &set {
        side[r] = Side::Outside;
    }
    drop(set);
    dissect(pattern, points, lower_part, side, order);
    dissect(pattern, points, upper_part, side, order);
    order.extend(separator);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 5-point pattern of an a × b grid, unknown `r` at (r mod a, r div a).
    fn grid(a: usize, b: usize) -> (Vec<usize>, Vec<usize>) {
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        for r in 0..a * b {
            let (i, j) = (r % a, r / a);
            let mut rows = vec![r];
            if i > 0 {
                rows.push(r - 1);
            }
            if i + 1 < a {
                rows.push(r + 1);
            }
            if j > 0 {
                rows.push(r - a);
            }
            if j + 1 < b {
                rows.push(r + a);
            }
            rows.sort_unstable();
            row_idx.extend(rows);
            col_ptr.push(row_idx.len());
        }
        (col_ptr, row_idx)
    }

    #[test]
    fn the_order_is_a_permutation_whose_last_block_separates_the_grid() {
        let (a, b) = (40, 30);
        let (col_ptr, row_idx) = grid(a, b);
        let point = |r: usize| [(r % a) as f64, (r / a) as f64, 0.0];
        let order = nested_dissection(&col_ptr, &row_idx, &point);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..a * b).collect::<Vec<_>>());
        // The first cut is across the longer (x) extent at the median x = 20: its separator
        // is the column x = 19, the last 30 unknowns.
        let last: Vec<usize> = order[a * b - b..].to_vec();
        assert!(last.iter().all(|&r| r % a == 19), "{last:?}");
        // Removing it leaves no coupling between the unknowns numbered before and after the
        // lower side (x < 19 first, then x ≥ 20).
        let position: Vec<usize> = {
            let mut p = vec![0; a * b];
            for (k, &r) in order.iter().enumerate() {
                p[r] = k;
            }
            p
        };
        let lower_count = 19 * b;
        for r in 0..a * b {
            for &q in &row_idx[col_ptr[r]..col_ptr[r + 1]] {
                let (pr, pq) = (position[r], position[q]);
                let crosses = (pr < lower_count) != (pq < lower_count);
                let touches_separator = pr >= a * b - b || pq >= a * b - b;
                assert!(
                    !crosses || touches_separator,
                    "{r} and {q} coupled across the cut"
                );
            }
        }
    }

    #[test]
    fn coincident_points_are_not_cut() {
        // 100 unknowns at one point (more than a leaf): numbered as given.
        let n = 100;
        let col_ptr: Vec<usize> = (0..=n).map(|c| c * n).collect();
        let row_idx: Vec<usize> = (0..n * n).map(|k| k % n).collect();
        let order = nested_dissection(&col_ptr, &row_idx, &|_| [1.0, 2.0, 3.0]);
        assert_eq!(order, (0..n).collect::<Vec<_>>());
    }
}
