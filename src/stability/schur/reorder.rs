//! Reordering of a real Schur form: moving a 1×1 or 2×2 diagonal block up past its neighbours
//! by orthogonal swaps of adjacent blocks (Bai & Demmel, "On swapping diagonal blocks in real
//! Schur form", Linear Algebra Appl. 186 (1993) 73–95; LAPACK's `dtrexc`/`dlaexc`), as the
//! aggressive early deflation needs to move undeflatable eigenvalues out of the way.
//!
//! Swapping `[A₁₁ A₁₂; 0 A₂₂]`: the Sylvester equation `A₁₁ X − X A₂₂ = A₁₂` makes the columns
//! of `[−X; I]` an invariant subspace of `A₂₂`'s eigenvalues, and the orthogonal `Q` of its QR
//! factorisation gives `Qᵀ A Q = [Ã₂₂ *; E Ã₁₁]`. The swap is rejected (the matrix left as it
//! was) when `‖E‖_max` exceeds `10 ε ‖A‖_max`, which only happens when the two blocks' eigenvalues
//! are too close for the swap to be stable.

use super::Square;
use super::small::{SAFE_MIN, ULP, reflector, rotate_columns, rotate_rows, standardise_in_place};

/// The order (1 or 2) of the diagonal block of the quasi-triangular `t` that starts at `p`.
pub(super) fn block_order(t: &Square, p: usize) -> usize {
    if p + 1 < t.n && t[(p + 1, p)] != 0.0 {
        2
    } else {
        1
    }
}

/// Moves the diagonal block that starts at `from` up to start at `to ≤ from` by swaps with the
/// block above, updating `t` (all of it) and accumulating into `v`'s columns. Stops early, with
/// a valid Schur form, when a swap is rejected or a 2×2 block splits; returns whether the block
/// arrived.
pub(super) fn move_block_up(t: &mut Square, v: &mut Square, from: usize, to: usize) -> bool {
    let mut here = from;
    let order = block_order(t, here);
    while here > to {
        let above = if here >= 2 && t[(here - 1, here - 2)] != 0.0 {
            2
        } else {
            1
        };
        if here < to + above || !swap_adjacent(t, v, here - above, above, order) {
            return false;
        }
        here -= above;
        if block_order(t, here) != order {
            return false;
        }
    }
    true
}

/// Swaps the adjacent diagonal blocks of orders `n1` (at `j1`) and `n2` (at `j1 + n1`) of the
/// quasi-triangular `t`, accumulating the transformation into `v`; false (and nothing changed)
/// when the swap is unstable.
fn swap_adjacent(t: &mut Square, v: &mut Square, j1: usize, n1: usize, n2: usize) -> bool {
    let n = t.n;
    if n1 == 1 && n2 == 1 {
        // A rotation taking the eigenvector of t₂₂ to e₁.
        let j2 = j1 + 1;
        let (t11, t22) = (t[(j1, j1)], t[(j2, j2)]);
        let (f, g) = (t[(j1, j2)], t22 - t11);
        let r = f.hypot(g);
        if r == 0.0 {
            return true;
        }
        let rot = (f / r, g / r);
        rotate_rows(t, j1, j2 + 1..n, rot);
        rotate_columns(t, j1, 0..j1, rot);
        t[(j1, j1)] = t22;
        t[(j2, j2)] = t11;
        let rows = v.n;
        rotate_columns(v, j1, 0..rows, rot);
        return true;
    }
    let nd = n1 + n2;
    let mut d = [[0.0; 4]; 4];
    let mut dnorm = 0.0_f64;
    for (i, row) in d.iter_mut().enumerate().take(nd) {
        for (j, x) in row.iter_mut().enumerate().take(nd) {
            *x = t[(j1 + i, j1 + j)];
            dnorm = dnorm.max(x.abs());
        }
    }
    let threshold = (10.0 * ULP * dnorm).max(SAFE_MIN / ULP);
    let x = sylvester(&d, n1, n2);
    let q = invariant_basis(&x, n1, n2);
    // The rotated block, to test the swap before committing it.
    let mut rotated = [[0.0; 4]; 4];
    for (i, row) in rotated.iter_mut().enumerate().take(nd) {
        for (j, out) in row.iter_mut().enumerate().take(nd) {
            *out = (0..nd)
                .map(|a| q[a][i] * (0..nd).map(|b| d[a][b] * q[b][j]).sum::<f64>())
                .sum();
        }
    }
    if (n2..nd).any(|i| (0..n2).any(|j| rotated[i][j].abs() > threshold)) {
        return false;
    }
    // T[j1.., :] ← Qᵀ T[j1.., :]; T[:, j1..] ← T[:, j1..] Q; V[:, j1..] ← V[:, j1..] Q.
    let mut column = [0.0; 4];
    for c in j1..n {
        for (i, out) in column.iter_mut().enumerate().take(nd) {
            *out = (0..nd).map(|a| q[a][i] * t[(j1 + a, c)]).sum();
        }
        for (i, &x) in column.iter().enumerate().take(nd) {
            t[(j1 + i, c)] = x;
        }
    }
    multiply_columns(t, j1, 0..j1 + nd, &q, nd);
    let rows = v.n;
    multiply_columns(v, j1, 0..rows, &q, nd);
    for i in n2..nd {
        for j in 0..n2 {
            t[(j1 + i, j1 + j)] = 0.0;
        }
    }
    if n2 == 2 {
        standardise_in_place(t, Some(v), j1, 0, n);
    }
    if n1 == 2 {
        standardise_in_place(t, Some(v), j1 + n2, 0, n);
    }
    true
}

/// `M[rows, c..c+nd] ← M[rows, c..c+nd] Q` for the `nd × nd` orthogonal `q`.
fn multiply_columns(
    m: &mut Square,
    c: usize,
    rows: std::ops::Range<usize>,
    q: &[[f64; 4]; 4],
    nd: usize,
) {
    let mut row = [0.0; 4];
    for r in rows {
        for (j, out) in row.iter_mut().enumerate().take(nd) {
            *out = (0..nd).map(|a| m[(r, c + a)] * q[a][j]).sum();
        }
        for (j, &x) in row.iter().enumerate().take(nd) {
            m[(r, c + j)] = x;
        }
    }
}

/// The solution `X` (`n1 × n2`) of `A₁₁ X − X A₂₂ = A₁₂` for the blocks of `d`, by Gaussian
/// elimination with complete pivoting on its Kronecker form, pivots below
/// `max(ε ‖K‖_max, safe_min)` raised to that bound (LAPACK's `dlasy2`): a near-singular system,
/// i.e. nearly equal eigenvalues, gives a large `X` and the swap test then rejects it.
fn sylvester(d: &[[f64; 4]; 4], n1: usize, n2: usize) -> [[f64; 2]; 2] {
    let p = n1 * n2;
    let unknown = |i: usize, j: usize| i + n1 * j;
    let mut k = [[0.0; 4]; 4];
    let mut b = [0.0; 4];
    for i in 0..n1 {
        for j in 0..n2 {
            let e = unknown(i, j);
            b[e] = d[i][n1 + j];
            for a in 0..n1 {
                k[e][unknown(a, j)] += d[i][a];
            }
            for l in 0..n2 {
                k[e][unknown(i, l)] -= d[n1 + l][n1 + j];
            }
        }
    }
    let kmax = k.iter().flatten().fold(0.0_f64, |m, x| m.max(x.abs()));
    let floor = (ULP * kmax).max(SAFE_MIN);
    let mut perm: [usize; 4] = [0, 1, 2, 3];
    for c in 0..p {
        // Complete pivoting on the trailing block.
        let (mut pr, mut pc, mut best) = (c, c, -1.0);
        for (r, row) in k.iter().enumerate().take(p).skip(c) {
            for (s, x) in row.iter().enumerate().take(p).skip(c) {
                if x.abs() > best {
                    (pr, pc, best) = (r, s, x.abs());
                }
            }
        }
        k.swap(c, pr);
        b.swap(c, pr);
        for row in k.iter_mut() {
            row.swap(c, pc);
        }
        perm.swap(c, pc);
        if k[c][c].abs() < floor {
            k[c][c] = floor;
        }
        let pivot_row = k[c];
        for r in c + 1..p {
            let f = k[r][c] / pivot_row[c];
            k[r][c..p]
                .iter_mut()
                .zip(&pivot_row[c..p])
                .for_each(|(x, y)| *x -= f * y);
            b[r] -= f * b[c];
        }
    }
    let mut y = [0.0; 4];
    for c in (0..p).rev() {
        let s: f64 = (c + 1..p).map(|s| k[c][s] * y[s]).sum();
        y[c] = (b[c] - s) / k[c][c];
    }
    let mut x = [[0.0; 2]; 2];
    for c in 0..p {
        let e = perm[c];
        x[e % n1][e / n1] = y[c];
    }
    x
}

/// The orthogonal `Q` (`nd × nd`, `nd = n1 + n2`) whose first `n2` columns span those of
/// `[−X; I]`, from Householder reflectors.
fn invariant_basis(x: &[[f64; 2]; 2], n1: usize, n2: usize) -> [[f64; 4]; 4] {
    let nd = n1 + n2;
    let mut m = [[0.0; 2]; 4];
    for i in 0..n1 {
        for j in 0..n2 {
            m[i][j] = -x[i][j];
        }
    }
    for j in 0..n2 {
        m[n1 + j][j] = 1.0;
    }
    let mut q = [[0.0; 4]; 4];
    for (i, row) in q.iter_mut().enumerate().take(nd) {
        row[i] = 1.0;
    }
    for c in 0..n2 {
        let mut w = [0.0; 4];
        for (i, x) in w.iter_mut().enumerate().take(nd - c).skip(1) {
            *x = m[c + i][c];
        }
        let (tau, _) = reflector(m[c][c], &mut w[1..nd - c]);
        w[0] = 1.0;
        // m ← H m on the remaining columns; q ← q H.
        for j in c..n2 {
            let s: f64 = (0..nd - c).map(|i| w[i] * m[c + i][j]).sum();
            for (row, wi) in m[c..nd].iter_mut().zip(&w) {
                row[j] -= tau * s * wi;
            }
        }
        for row in q.iter_mut().take(nd) {
            let s: f64 = (0..nd - c).map(|i| row[c + i] * w[i]).sum();
            for i in 0..nd - c {
                row[c + i] -= tau * s * w[i];
            }
        }
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stability::schur::small::standardise_at;

    /// An upper quasi-triangular matrix with 2×2 standard blocks at `pairs` (eigenvalues
    /// `a ± ib`) and 1×1 blocks elsewhere, random above the blocks.
    fn quasi_triangular(n: usize, pairs: &[usize]) -> Square {
        let mut t = Square::zeros(n);
        let mut state = 7u64;
        for j in 0..n {
            for i in 0..=j {
                t[(i, j)] = crate::random::uniform(&mut state);
            }
        }
        for &p in pairs {
            let (a, b, c) = (t[(p, p)], 0.5 + t[(p, p + 1)].abs(), -0.3);
            t[(p + 1, p + 1)] = a;
            t[(p, p + 1)] = b;
            t[(p + 1, p)] = c;
        }
        t
    }

    fn eigenvalues_at(t: &Square, p: usize) -> Vec<(f64, f64)> {
        if block_order(t, p) == 1 {
            vec![(t[(p, p)], 0.0)]
        } else {
            standardise_at(t, p).eigenvalues.to_vec()
        }
    }

    #[test]
    fn moving_a_block_up_is_an_orthogonal_similarity_that_carries_its_eigenvalues() {
        // Each case: 2×2 blocks at `pairs`; the block at `from` moves to `to`, past 1×1 and
        // 2×2 neighbours (all four swap kinds: 1-1, 1-2, 2-1, 2-2).
        for (pairs, from, to) in [
            (vec![], 7, 1),
            (vec![6], 6, 0),
            (vec![1, 6], 6, 1),
            (vec![1, 4], 7, 0),
            (vec![0, 3, 6], 6, 0),
        ] {
            let n = 9;
            let t0 = quasi_triangular(n, &pairs);
            let moved = eigenvalues_at(&t0, from);
            let (mut t, mut v) = (quasi_triangular(n, &pairs), Square::identity(n));
            assert!(
                move_block_up(&mut t, &mut v, from, to),
                "{pairs:?}: swap refused"
            );
            // V orthogonal and Vᵀ T₀ V = T, both to a few ε.
            for i in 0..n {
                for j in 0..n {
                    let vtv: f64 = (0..n).map(|k| v[(k, i)] * v[(k, j)]).sum();
                    let expect = if i == j { 1.0 } else { 0.0 };
                    assert!((vtv - expect).abs() < 1e-14, "{pairs:?}: VᵀV");
                    let vt0v: f64 = (0..n)
                        .map(|a| {
                            (0..n)
                                .map(|b| v[(a, i)] * t0[(a, b)] * v[(b, j)])
                                .sum::<f64>()
                        })
                        .sum();
                    assert!(
                        (vt0v - t[(i, j)]).abs() < 1e-13,
                        "{pairs:?}: VᵀT₀V ≠ T at {i},{j}"
                    );
                }
            }
            // Still quasi-triangular, and the block's eigenvalues are now at `to`.
            for j in 0..n {
                for i in j + 2..n {
                    assert_eq!(t[(i, j)], 0.0);
                }
            }
            let there = eigenvalues_at(&t, to);
            assert_eq!(there.len(), moved.len());
            for (x, y) in there.iter().zip(&moved) {
                assert!(
                    (x.0 - y.0).abs() < 1e-13 && (x.1 - y.1).abs() < 1e-13,
                    "{pairs:?}"
                );
            }
        }
    }
}
