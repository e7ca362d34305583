//! The k-sample sets over which maps maximise the growth rate (units of 1/Δx, Cartesian).
//!
//! - chain: `k_j = π j/N`, `j = 1..N`;
//! - square and sc: every component `π j/N`, `j = 0..N`, without `k = 0` (the irreducible
//!   wedge's bounding cube: by the cubic point group this covers the Brillouin zone);
//! - hexagonal, bcc, fcc: the same resolution over their whole reciprocal cell,
//!   `k = Σ_i (j_i/2N) b_i`, `j_i = 0..2N−1`, without `k = 0` (by periodicity this covers the
//!   Brillouin zone; the cell of a non-cubic lattice is not reduced by a cube).

use crate::lattice::{KGrid, Lattice, Vec3};

/// The k-sample set of `lattice` with resolution `n`.
pub fn k_samples(lattice: &Lattice, n: usize) -> Vec<Vec3> {
    let pi = std::f64::consts::PI;
    let step = pi / n as f64;
    let d = lattice.dim();
    match lattice.name().k_grid() {
        KGrid::Line => (1..=n).map(|j| [j as f64 * step, 0.0, 0.0]).collect(),
        KGrid::Cube => grid(d, n + 1, |j| j.map(|x| x as f64 * step)),
        KGrid::Cell => {
            let b = lattice.reciprocal();
            grid(d, 2 * n, |j| {
                let mut k = [0.0; 3];
                for (ji, bi) in j.iter().zip(b).take(d) {
                    let t = *ji as f64 / (2 * n) as f64;
                    for c in 0..3 {
                        k[c] += t * bi[c];
                    }
                }
                k
            })
        }
    }
}

/// Every integer vector in `{0..per_axis-1}^d` except zero, mapped to a wavevector.
fn grid(d: usize, per_axis: usize, f: impl Fn([usize; 3]) -> Vec3) -> Vec<Vec3> {
    let total = per_axis.pow(d as u32);
    (1..total)
        .map(|mut idx| {
            let mut j = [0usize; 3];
            for c in j.iter_mut().take(d) {
                *c = idx % per_axis;
                idx /= per_axis;
            }
            f(j)
        })
        .collect()
}
