//! The pairing study: the longitudinal growth rate of cubic lattices under pressure against the
//! neighbour number h/Δx (Dehnen & Aly, MNRAS 425, 2012: B-splines pair beyond a neighbour
//! number, Wendland kernels never).
//!
//! Wavevectors run along the high-symmetry lines \[100\], \[110\], \[111\] of sc, bcc and fcc, from 0
//! to half the shortest reciprocal-lattice vector on that line (the rest of the line follows by
//! periodicity and inversion). On these lines the cubic point group makes every polarisation
//! exactly longitudinal or transverse, so the longitudinal branch is the pairing branch without
//! any mixing.
//!
//! Each point is computed at fixed h ([`LatticeDispersion`]) or with grad-h
//! ([`GradHDispersion`], the lattice at h/Δx with its own η): on the symmetry lines the grad-h
//! vectors `s(k)`, `s_h(k)` are both along k, so its `D(k)` is symmetric there too.

use rayon::prelude::*;

use super::dispersion::{LatticeDispersion, StabilityError};
use super::eigen::{Branch, growth_rate, min_eigenvalue};
use super::grad_h::GradHDispersion;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName, Vec3, norm};
use crate::scheme::grad_h::Smoothing;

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
    /// Fixed h or grad-h.
    pub smoothing: Smoothing,
    /// Neighbour number h/Δx = 1/q.
    pub h_over_dx: f64,
    /// Largest longitudinal growth rate on the symmetry lines (units c/h).
    pub growth_rate: f64,
}

/// The largest longitudinal growth rate on the symmetry lines of `lattice` at spacing
/// `q = Δx/h` and stress `stress` (units c/h), at fixed h or with grad-h.
pub fn longitudinal_growth(
    kernel: &Kernel,
    lattice: &Lattice,
    spacing: f64,
    stress: f64,
    smoothing: Smoothing,
) -> Result<f64, StabilityError> {
    let lines = symmetry_lines(lattice);
    let dim = lattice.dim();
    let matrices: Vec<[[f64; 3]; 3]> = match smoothing {
        Smoothing::Fixed => {
            let disp = LatticeDispersion::new(kernel, lattice, spacing)?;
            lines
                .iter()
                .map(|kv| disp.modal(kv).at_stress(stress))
                .collect()
        }
        Smoothing::GradH => {
            let disp = GradHDispersion::new(kernel, lattice, spacing, stress)?;
            lines
                .iter()
                .map(|kv| {
                    let d = disp.matrix(kv);
                    std::array::from_fn(|a| std::array::from_fn(|b| 0.5 * (d[a][b] + d[b][a])))
                })
                .collect()
        }
    };
    let w2 = lines
        .iter()
        .zip(&matrices)
        .filter_map(|(kv, d)| min_eigenvalue(d, dim, kv, Branch::Longitudinal))
        .fold(f64::INFINITY, f64::min);
    Ok(growth_rate(w2))
}

/// The longitudinal growth rate at stress `s` for every lattice, kernel, smoothing and h/Δx.
pub fn pairing_chart(
    kernels: &[KernelName],
    smoothings: &[Smoothing],
    h_over_dx: &[f64],
    stress: f64,
) -> Result<Vec<PairingPoint>, StabilityError> {
    let jobs: Vec<(LatticeName, KernelName, Smoothing, f64)> = LATTICES
        .iter()
        .flat_map(|&l| {
            kernels.iter().flat_map(move |&k| {
                smoothings
                    .iter()
                    .flat_map(move |&sm| h_over_dx.iter().map(move |&r| (l, k, sm, r)))
            })
        })
        .collect();
    jobs.par_iter()
        .map(|&(l, k, smoothing, r)| {
            let lattice = Lattice::new(l);
            let kernel = Kernel::new(k, 3).expect("3D kernel");
            Ok(PairingPoint {
                lattice: l,
                kernel: k,
                smoothing,
                h_over_dx: r,
                growth_rate: longitudinal_growth(&kernel, &lattice, 1.0 / r, stress, smoothing)?,
            })
        })
        .collect()
}

/// The smallest h/Δx in `[lo, hi]` at which `kernel` pairs on `lattice` (longitudinal growth
/// above `floor` c/h at stress `stress`): the first unstable point of a scan with `steps`
/// intervals, refined by bisection to `tol` in h/Δx; `None` if it never pairs on the scan.
pub fn first_pairing(
    kernel: &Kernel,
    lattice: &Lattice,
    smoothing: Smoothing,
    stress: f64,
    (lo, hi, steps): (f64, f64, usize),
    floor: f64,
    tol: f64,
) -> Result<Option<f64>, StabilityError> {
    let pairs = |r: f64| -> Result<bool, StabilityError> {
        Ok(longitudinal_growth(kernel, lattice, 1.0 / r, stress, smoothing)? > floor)
    };
    let mut prev = lo;
    if pairs(lo)? {
        return Ok(Some(lo));
    }
    for i in 1..=steps {
        let r = lo + (hi - lo) * i as f64 / steps as f64;
        if pairs(r)? {
            let (mut a, mut b) = (prev, r);
            while b - a > tol {
                let mid = 0.5 * (a + b);
                if pairs(mid)? {
                    b = mid;
                } else {
                    a = mid;
                }
            }
            return Ok(Some(b));
        }
        prev = r;
    }
    Ok(None)
}
