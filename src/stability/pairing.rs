//! The pairing study: the longitudinal growth rate of cubic lattices under pressure against the
//! neighbour number h/Δx (Dehnen & Aly, MNRAS 425, 2012: B-splines pair beyond a neighbour
//! number, Wendland kernels never).
//!
//! Wavevectors run along the high-symmetry lines \[100\], \[110\], \[111\] of sc, bcc and fcc, from 0
//! to half the shortest reciprocal-lattice vector on that line (the rest of the line follows by
//! periodicity and inversion). On these lines the cubic point group makes every polarisation
//! exactly longitudinal or transverse, so the longitudinal branch is the pairing branch without
//! any mixing.

use rayon::prelude::*;

use super::dispersion::{LatticeDispersion, StabilityError};
use super::eigen::{Branch, growth_rate, min_eigenvalue};
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName, Vec3, norm};

/// The cubic lattices of the study.
pub const LATTICES: [LatticeName; 3] = [LatticeName::Sc, LatticeName::Bcc, LatticeName::Fcc];

/// Points per high-symmetry line.
const LINE_POINTS: usize = 48;

/// Wavevectors on the \[100\], \[110\], \[111\] lines of `lattice` (units of 1/Δx), excluding k = 0.
pub fn symmetry_lines(lattice: &Lattice) -> Vec<Vec3> {
    let b = lattice.reciprocal();
    let mut out = Vec::new();
    for dir in [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 1.0, 1.0]] {
        let n = norm(&dir);
        let dir = dir.map(|x| x / n);
        // The shortest reciprocal-lattice vector parallel to dir (small integer search).
        let mut best = f64::INFINITY;
        for i in -4i32..=4 {
            for j in -4i32..=4 {
                for l in -4i32..=4 {
                    let g: Vec3 = std::array::from_fn(|c| {
                        f64::from(i) * b[0][c] + f64::from(j) * b[1][c] + f64::from(l) * b[2][c]
                    });
                    let len = norm(&g);
                    let along = g.iter().zip(&dir).map(|(x, y)| x * y).sum::<f64>();
                    if len > 1e-9 && (along - len).abs() < 1e-9 * len {
                        best = best.min(len);
                    }
                }
            }
        }
        for p in 1..=LINE_POINTS {
            let t = 0.5 * best * p as f64 / LINE_POINTS as f64;
            out.push(dir.map(|x| x * t));
        }
    }
    out
}

/// One point of the pairing chart.
#[derive(Clone, Debug, PartialEq)]
pub struct PairingPoint {
    /// Lattice.
    pub lattice: LatticeName,
    /// Kernel.
    pub kernel: KernelName,
    /// Neighbour number h/Δx = 1/q.
    pub h_over_dx: f64,
    /// Largest longitudinal growth rate on the symmetry lines (units c/h).
    pub growth_rate: f64,
}

/// The longitudinal growth rate at stress `s` for every lattice, kernel and h/Δx.
pub fn pairing_chart(
    kernels: &[KernelName],
    h_over_dx: &[f64],
    stress: f64,
) -> Result<Vec<PairingPoint>, StabilityError> {
    let jobs: Vec<(LatticeName, KernelName, f64)> = LATTICES
        .iter()
        .flat_map(|&l| {
            kernels
                .iter()
                .flat_map(move |&k| h_over_dx.iter().map(move |&r| (l, k, r)))
        })
        .collect();
    jobs.par_iter()
        .map(|&(l, k, r)| {
            let lattice = Lattice::new(l);
            let kernel = Kernel::new(k, 3).expect("3D kernel");
            let disp = LatticeDispersion::new(&kernel, &lattice, 1.0 / r)?;
            let w2 = symmetry_lines(&lattice)
                .iter()
                .filter_map(|kv| {
                    min_eigenvalue(
                        &disp.modal(kv).at_stress(stress),
                        3,
                        kv,
                        Branch::Longitudinal,
                    )
                })
                .fold(f64::INFINITY, f64::min);
            Ok(PairingPoint {
                lattice: l,
                kernel: k,
                h_over_dx: r,
                growth_rate: growth_rate(w2),
            })
        })
        .collect()
}
