//! Growth-rate maps: kernel × spacing × stress on one lattice, the growth rate maximised over a
//! k-sample set. Parallel over (kernel, spacing) rows with rayon; each row builds the lattice
//! sums once, the modal parts `M₁, M₂` once per k, and then only a small eigenvalue per stress.

use rayon::prelude::*;

use super::dispersion::{LatticeDispersion, StabilityError};
use super::eigen::{Branch, growth_rate, min_eigenvalue};
use super::ksamples::k_samples;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName, Vec3};

/// What to sweep.
#[derive(Clone, Debug)]
pub struct MapSpec {
    /// Kernels (one panel each).
    pub kernels: Vec<KernelName>,
    /// The lattice.
    pub lattice: LatticeName,
    /// Spacings q = Δx/h.
    pub spacings: Vec<f64>,
    /// Dimensionless background stresses s = σ0/(ρ0c²).
    pub stresses: Vec<f64>,
    /// k-sample resolution N (see [`k_samples`]).
    pub k_samples: usize,
    /// Branches kept.
    pub branch: Branch,
}

/// One cell of a map.
#[derive(Clone, Debug, PartialEq)]
pub struct MapCell {
    /// Kernel.
    pub kernel: KernelName,
    /// Spacing q.
    pub spacing: f64,
    /// Stress s.
    pub stress: f64,
    /// Largest growth rate over the k-samples (0 if stable), units c/h.
    pub growth_rate: f64,
    /// The smallest ω² over the k-samples and kept branches.
    pub omega2_min: f64,
    /// The wavevector of that mode (units of 1/Δx).
    pub k: Vec3,
}

/// The cells of one (kernel, spacing) row, one per stress.
fn row(
    kernel: &Kernel,
    lattice: &Lattice,
    q: f64,
    ks: &[Vec3],
    spec: &MapSpec,
) -> Result<Vec<MapCell>, StabilityError> {
    let disp = LatticeDispersion::new(kernel, lattice, q)?;
    let mut best = vec![(f64::INFINITY, [0.0; 3]); spec.stresses.len()];
    let chain = lattice.dim() == 1;
    for k in ks {
        if chain {
            if spec.branch == Branch::Transverse {
                break;
            }
            let (a, b) = disp.chain_modal(k[0]);
            for (cell, &s) in best.iter_mut().zip(&spec.stresses) {
                let w2 = a + s * (2.0 * a - b);
                if w2 < cell.0 {
                    *cell = (w2, *k);
                }
            }
        } else {
            let modal = disp.modal(k);
            for (cell, &s) in best.iter_mut().zip(&spec.stresses) {
                let d = modal.at_stress(s);
                if let Some(w2) = min_eigenvalue(&d, lattice.dim(), k, spec.branch)
                    && w2 < cell.0
                {
                    *cell = (w2, *k);
                }
            }
        }
    }
    Ok(best
        .into_iter()
        .zip(&spec.stresses)
        .map(|((w2, k), &s)| MapCell {
            kernel: kernel.name(),
            spacing: q,
            stress: s,
            growth_rate: if w2.is_finite() { growth_rate(w2) } else { 0.0 },
            omega2_min: w2,
            k,
        })
        .collect())
}

/// Computes the map, kernel-major, then spacing, then stress (a deterministic order whatever
/// the number of threads). `tick` is called once per finished (kernel, spacing) row.
pub fn growth_map(
    spec: &MapSpec,
    tick: &(dyn Fn() + Sync),
) -> Result<Vec<MapCell>, StabilityError> {
    let lattice = Lattice::new(spec.lattice);
    let ks = k_samples(&lattice, spec.k_samples);
    let kernels: Vec<Kernel> = spec
        .kernels
        .iter()
        .map(|&n| Kernel::new(n, lattice.dim()).expect("lattice dimension is 1..=3"))
        .collect();
    let jobs: Vec<(&Kernel, f64)> = kernels
        .iter()
        .flat_map(|k| spec.spacings.iter().map(move |&q| (k, q)))
        .collect();
    let rows: Vec<Vec<MapCell>> = jobs
        .par_iter()
        .map(|&(k, q)| {
            let r = row(k, &lattice, q, &ks, spec);
            tick();
            r
        })
        .collect::<Result<_, _>>()?;
    Ok(rows.into_iter().flatten().collect())
}

/// Number of mode evaluations (k-samples × spacings × stresses × kernels) a map performs.
pub fn mode_evaluations(spec: &MapSpec) -> usize {
    let lattice = Lattice::new(spec.lattice);
    k_samples(&lattice, spec.k_samples).len()
        * spec.spacings.len()
        * spec.stresses.len()
        * spec.kernels.len()
}
