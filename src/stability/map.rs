//! Growth-rate maps: kernel × spacing × stress on one lattice, the growth rate maximised over a
//! k-sample set. Parallel over (kernel, spacing) rows with rayon; each row builds the lattice
//! sums once, the modal parts `M₁, M₂` once per k, and then only a small eigenvalue per stress.

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use super::dispersion::{LatticeDispersion, Scratch, StabilityError};
use super::eigen::{Branch, growth_rate, min_eigenvalue, min_eigenvalue_2x2};
use super::grad_h::GradHDispersion;
use super::ksamples::k_samples;
use super::linearised::SchemeChoice;
use super::shard::ShardError;
use super::state_space::StateSpaceDispersion;
use super::total_lagrangian::{TotalLagrangianChoice, TotalLagrangianDispersion};
use super::transport::transport_modes;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName, Vec3};
use crate::progress::Progress;
use crate::scheme::DensityDiffusion;
use crate::scheme::grad_h::Smoothing;

/// Largest number of (kernel, spacing, stress) cells of one map held in memory (about 4 GB).
pub const MAX_CELLS: usize = 50_000_000;

/// Why a map (or a shard of one) cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MapError {
    /// More cells than [`MAX_CELLS`].
    #[error("the map has {cells} cells (kernels × spacings × stresses); the limit is {MAX_CELLS}")]
    TooManyCells {
        /// kernels × spacings × stresses.
        cells: usize,
    },
    /// A shard that cannot be computed.
    #[error(transparent)]
    Shard(#[from] ShardError),
    /// The lattice sums of a (kernel, spacing) row failed.
    #[error(transparent)]
    Stability(#[from] StabilityError),
    /// The caller asked the work to stop ([`Progress::should_stop`]) before every row was done.
    #[error("stopped at the caller's request before the map was complete")]
    Stopped,
}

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
    /// δ-SPH density diffusion with continuity density: the growth rate is then the
    /// state-space problem's ([`super::state_space`]), on every branch together.
    pub diffusion: Option<DensityDiffusion>,
    /// The transport velocity's `(p_b, Δt)` (units ρ0c² and h/c): the growth rate is then the
    /// largest Re λ of [`super::transport`]'s first-order problem, on every branch together.
    pub transport: Option<(f64, f64)>,
    /// Fixed h, or grad-h: each lattice with its own η ([`super::grad_h`]'s closed form).
    pub smoothing: Smoothing,
    /// Total Lagrangian SPH instead of Eulerian SPH, if given ([`super::total_lagrangian`]'s
    /// closed form; the stress is the stretched body's, and zero-energy modes count as
    /// ω² = 0).
    pub total_lagrangian: Option<TotalLagrangianChoice>,
}

impl MapSpec {
    /// The checks across inputs, each one line naming the CLI's flags: no kernel twice, the
    /// k-sample set within [`crate::limits::MAX_K_POINTS`], the smallest spacing within every
    /// kernel's neighbour limit ([`crate::limits::check_neighbours`]).
    pub fn check_inputs(&self) -> Result<(), crate::limits::LimitError> {
        use crate::limits::{LimitError, check_k_samples, check_neighbours};
        let kernels = &self.kernels;
        if let Some((i, k)) = kernels
            .iter()
            .enumerate()
            .find(|(i, k)| kernels[..*i].contains(k))
        {
            return Err(LimitError(format!(
                "--kernel lists {k} twice (entries {} and {}): each kernel once",
                kernels.iter().position(|x| x == k).unwrap_or(0) + 1,
                i + 1
            )));
        }
        if self.diffusion.is_some() && self.branch != Branch::All {
            return Err(LimitError(
                "--branch selects a branch of D(k); with --density-diffusion the state-space \
                 modes mix positions and densities: use --branch all"
                    .into(),
            ));
        }
        if self.transport.is_some() && (self.branch != Branch::All || self.diffusion.is_some()) {
            return Err(LimitError(
                "--transport-velocity maps the first-order problem of positions and velocities \
                 on every branch: use --branch all, without --density-diffusion"
                    .into(),
            ));
        }
        if self.total_lagrangian.is_some()
            && (self.transport.is_some()
                || self.diffusion.is_some()
                || self.smoothing == Smoothing::GradH)
        {
            return Err(LimitError(
                "--scheme total-lagrangian maps the elastic solid: not with --transport-velocity, \
                 --density-diffusion or --smoothing grad-h"
                    .into(),
            ));
        }
        if let Some(c) = &self.total_lagrangian {
            crate::stability::total_lagrangian::check_choice(c)
                .map_err(|e| LimitError(e.to_string()))?;
        }
        if self.smoothing == Smoothing::GradH
            && (self.transport.is_some() || self.diffusion.is_some())
        {
            return Err(LimitError(
                "--smoothing grad-h maps summation-density SPH: not with --transport-velocity or \
                 --density-diffusion"
                    .into(),
            ));
        }
        let n = u32::try_from(self.k_samples).unwrap_or(u32::MAX);
        check_k_samples("--k-samples", n, self.lattice)?;
        let q_min = self.spacings.iter().copied().fold(f64::INFINITY, f64::min);
        for k in kernels {
            check_neighbours(
                "--spacing",
                q_min,
                crate::poly::to_f64(&k.support()),
                &format!("the {k} support"),
                self.lattice,
            )?;
        }
        Ok(())
    }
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
    /// The smallest ω² over the k-samples and kept branches (with density diffusion, of the
    /// undamped scheme).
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
    if let Some(dd) = spec.diffusion {
        return diffused_row(kernel, lattice, q, ks, spec, dd);
    }
    if let Some((pb, dt)) = spec.transport {
        return transport_row(kernel, lattice, q, ks, spec, pb, dt);
    }
    if spec.smoothing == Smoothing::GradH {
        return grad_h_row(kernel, lattice, q, ks, spec);
    }
    if let Some(choice) = spec.total_lagrangian {
        return total_lagrangian_row(kernel, lattice, q, ks, spec, choice);
    }
    let disp = LatticeDispersion::new(kernel, lattice, q)?;
    let mut scratch = Scratch::default();
    let mut best = vec![(f64::INFINITY, [0.0; 3]); spec.stresses.len()];
    if lattice.dim() == 1 {
        if spec.branch != Branch::Transverse {
            let lines: Vec<(f64, f64)> = ks
                .iter()
                .map(|k| {
                    let (a, b) = disp.chain_modal_with(k[0], &mut scratch);
                    (a, 2.0 * a - b)
                })
                .collect();
            for (cell, (w2, i)) in best.iter_mut().zip(lower_envelope(&lines, &spec.stresses)) {
                *cell = (w2, ks[i]);
            }
        }
    } else if lattice.dim() == 2 && spec.branch == Branch::All {
        // D(s) = M₁ + s (2M₁ − M₂): its three entries are linear in s, and the smaller
        // eigenvalue has the closed form of `eigenvalues_small`, vectorised over the stresses.
        let mut lam = vec![0.0; spec.stresses.len()];
        for k in ks {
            let m = disp.modal_with(k, &mut scratch);
            let entry = |i: usize, j: usize| (m.m1[i][j], 2.0 * m.m1[i][j] - m.m2[i][j]);
            let ((a0, a1), (b0, b1), (c0, c1)) = (entry(0, 0), entry(0, 1), entry(1, 1));
            for (l, &s) in lam.iter_mut().zip(&spec.stresses) {
                *l = min_eigenvalue_2x2(a0 + s * a1, b0 + s * b1, c0 + s * c1);
            }
            for (cell, &w2) in best.iter_mut().zip(&lam) {
                if w2 < cell.0 {
                    *cell = (w2, *k);
                }
            }
        }
    } else {
        for k in ks {
            let modal = disp.modal_with(k, &mut scratch);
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
    Ok(cells(kernel, q, best, &spec.stresses))
}

/// The cells of a row from each stress's smallest ω² and its k.
fn cells(kernel: &Kernel, q: f64, best: Vec<(f64, Vec3)>, stresses: &[f64]) -> Vec<MapCell> {
    best.into_iter()
        .zip(stresses)
        .map(|((w2, k), &s)| MapCell {
            kernel: kernel.name(),
            spacing: q,
            stress: s,
            growth_rate: if w2.is_finite() { growth_rate(w2) } else { 0.0 },
            omega2_min: w2,
            k,
        })
        .collect()
}

/// A row with grad-h: `D(k; s) = D(k; 0) + s (D(k; 1) − D(k; 0))` ([`GradHDispersion`] is
/// linear in the stress, and symmetric: grad-h SPH is Lagrangian), its smallest ω² over the
/// k-samples and kept branches per stress.
fn grad_h_row(
    kernel: &Kernel,
    lattice: &Lattice,
    q: f64,
    ks: &[Vec3],
    spec: &MapSpec,
) -> Result<Vec<MapCell>, StabilityError> {
    let (at0, at1) = (
        GradHDispersion::new(kernel, lattice, q, 0.0)?,
        GradHDispersion::new(kernel, lattice, q, 1.0)?,
    );
    let dim = lattice.dim();
    let mut best = vec![(f64::INFINITY, [0.0; 3]); spec.stresses.len()];
    for k in ks {
        let (d0, d1) = (at0.matrix(k), at1.matrix(k));
        for (cell, &s) in best.iter_mut().zip(&spec.stresses) {
            let d: [[f64; 3]; 3] = std::array::from_fn(|a| {
                std::array::from_fn(|b| {
                    let sym = |m: &[[f64; 3]; 3]| 0.5 * (m[a][b] + m[b][a]);
                    sym(&d0) + s * (sym(&d1) - sym(&d0))
                })
            });
            if let Some(w2) = min_eigenvalue(&d, dim, k, spec.branch)
                && w2 < cell.0
            {
                *cell = (w2, *k);
            }
        }
    }
    Ok(cells(kernel, q, best, &spec.stresses))
}

/// A row of total Lagrangian SPH: per stress the closed form's smallest ω² over the
/// k-samples and kept branches, ω² within the round-off of zero (the zero-energy modes) taken
/// as zero.
fn total_lagrangian_row(
    kernel: &Kernel,
    lattice: &Lattice,
    q: f64,
    ks: &[Vec3],
    spec: &MapSpec,
    choice: TotalLagrangianChoice,
) -> Result<Vec<MapCell>, StabilityError> {
    let dim = lattice.dim();
    let best = spec
        .stresses
        .iter()
        .map(|&s| {
            let tl = TotalLagrangianDispersion::new(kernel, lattice, q, s, choice)?;
            let floor = tl.omega2_roundoff();
            let mut cell = (f64::INFINITY, [0.0; 3]);
            for k in ks {
                if let Some(w2) = min_eigenvalue(&tl.matrix(k), dim, k, spec.branch) {
                    let w2 = if w2.abs() <= floor { 0.0 } else { w2 };
                    if w2 < cell.0 {
                        cell = (w2, *k);
                    }
                }
            }
            Ok(cell)
        })
        .collect::<Result<Vec<_>, StabilityError>>()?;
    Ok(cells(kernel, q, best, &spec.stresses))
}

/// A row with density diffusion: per stress, the state-space linearisation and its largest
/// `Re λ` over the k-samples (k of the fastest growth, or of the smallest ω² where nothing
/// grows), beside the undamped closed form's smallest ω².
fn diffused_row(
    kernel: &Kernel,
    lattice: &Lattice,
    q: f64,
    ks: &[Vec3],
    spec: &MapSpec,
    dd: DensityDiffusion,
) -> Result<Vec<MapCell>, StabilityError> {
    let undamped = row(
        kernel,
        lattice,
        q,
        ks,
        &MapSpec {
            diffusion: None,
            transport: None,
            ..spec.clone()
        },
    )?;
    undamped
        .into_iter()
        .map(|cell| {
            let an = StateSpaceDispersion::continuum(
                kernel,
                lattice,
                q,
                cell.stress,
                SchemeChoice::default(),
                Some(dd),
            )?;
            let mut best = (0.0, cell.k);
            for k in ks {
                let g = an.growth_rate(k)?;
                if g > best.0 {
                    best = (g, *k);
                }
            }
            Ok(MapCell {
                growth_rate: best.0,
                k: best.1,
                ..cell
            })
        })
        .collect()
}

/// A row with the transport velocity: per k the closed form's `M₁, M₂` once, per stress the
/// largest `Re λ` of [`transport_modes`], beside the plain scheme's smallest ω².
fn transport_row(
    kernel: &Kernel,
    lattice: &Lattice,
    q: f64,
    ks: &[Vec3],
    spec: &MapSpec,
    pb: f64,
    dt: f64,
) -> Result<Vec<MapCell>, StabilityError> {
    let plain = row(
        kernel,
        lattice,
        q,
        ks,
        &MapSpec {
            transport: None,
            ..spec.clone()
        },
    )?;
    let disp = LatticeDispersion::new(kernel, lattice, q)?;
    let mut scratch = Scratch::default();
    let mut best: Vec<(f64, Vec3)> = plain.iter().map(|c| (0.0, c.k)).collect();
    for k in ks {
        let modal = disp.modal_with(k, &mut scratch);
        for (cell, &s) in best.iter_mut().zip(&spec.stresses) {
            let g = transport_modes(&modal, s, pb, dt)?
                .first()
                .map_or(0.0, |m| (-m.damping_rate).max(0.0));
            if g > cell.0 {
                *cell = (g, *k);
            }
        }
    }
    Ok(plain
        .into_iter()
        .zip(best)
        .map(|(cell, (g, k))| MapCell {
            growth_rate: g,
            k,
            ..cell
        })
        .collect())
}

/// For lines `yᵢ(s) = aᵢ + s cᵢ` (`lines[i] = (aᵢ, cᵢ)`), the minimum over i at each `s` and
/// the minimising line: the lower envelope of the lines (convex-hull trick), built in
/// O(n log n) and walked once over the sorted stresses, instead of O(n·m) evaluations.
///
/// On the chain `ω²(k, s) = a(k) + s (2a(k) − b(k))` is such a line for every k, so the
/// minimum over the k-samples is exactly this envelope. Each returned value is computed as
/// `aᵢ + s cᵢ` like a direct evaluation; only lines whose envelope interval is narrower than the
/// round-off of the intersection test can be missed, which changes the minimum by round-off.
pub fn lower_envelope(lines: &[(f64, f64)], stresses: &[f64]) -> Vec<(f64, usize)> {
    let mut order: Vec<usize> = (0..lines.len()).collect();
    // Slopes descending (the envelope's line at s → −∞ first), then intercepts ascending.
    order.sort_unstable_by(|&i, &j| {
        lines[j]
            .1
            .total_cmp(&lines[i].1)
            .then(lines[i].0.total_cmp(&lines[j].0))
            .then(i.cmp(&j))
    });
    order.dedup_by(|j, i| lines[*i].1 == lines[*j].1);
    let mut hull: Vec<usize> = Vec::with_capacity(order.len());
    for &l in &order {
        while let [.., l1, l2] = hull[..] {
            let ((a1, c1), (a2, c2), (a3, c3)) = (lines[l1], lines[l2], lines[l]);
            // l2 is never strictly lowest if l3 crosses l1 no later than l2 does.
            if (a3 - a1) * (c1 - c2) <= (a2 - a1) * (c1 - c3) {
                hull.pop();
            } else {
                break;
            }
        }
        hull.push(l);
    }
    let y = |i: usize, s: f64| lines[i].0 + s * lines[i].1;
    let mut by_stress: Vec<usize> = (0..stresses.len()).collect();
    by_stress.sort_by(|&i, &j| stresses[i].total_cmp(&stresses[j]));
    let mut out = vec![(f64::INFINITY, 0); stresses.len()];
    let mut p = 0;
    for j in by_stress {
        let s = stresses[j];
        while p + 1 < hull.len() && y(hull[p + 1], s) <= y(hull[p], s) {
            p += 1;
        }
        if let Some(&i) = hull.get(p) {
            out[j] = (y(i, s), i);
        }
    }
    out
}

/// Computes the map, kernel-major, then spacing, then stress (a deterministic order whatever
/// the number of threads), refusing more than [`MAX_CELLS`] cells. `progress` is told of each
/// finished (kernel, spacing) row, of kernels × spacings, and asked before each row whether to
/// stop ([`MapError::Stopped`]).
pub fn growth_map(spec: &MapSpec, progress: &dyn Progress) -> Result<Vec<MapCell>, MapError> {
    let cells = spec
        .kernels
        .len()
        .saturating_mul(spec.spacings.len())
        .saturating_mul(spec.stresses.len());
    if cells > MAX_CELLS {
        return Err(MapError::TooManyCells { cells });
    }
    let rows = (spec.kernels.len() * spec.spacings.len()) as u64;
    let done = AtomicU64::new(0);
    let tick = || progress.advance(done.fetch_add(1, Ordering::Relaxed) + 1, Some(rows));
    let stopped = std::sync::atomic::AtomicBool::new(false);
    let go_on = || {
        let stop = stopped.load(Ordering::Relaxed) || progress.should_stop();
        if stop {
            stopped.store(true, Ordering::Relaxed);
        }
        !stop
    };
    let cells = growth_map_rows(spec, &tick, &go_on)?;
    if stopped.load(Ordering::Relaxed) {
        return Err(MapError::Stopped);
    }
    Ok(cells)
}

/// [`growth_map`] without the size check, calling `tick` once per finished (kernel, spacing)
/// row (shards share one count over their pieces); a row for which `go_on` is false is left out
/// (the caller, which asked to stop, discards the map).
pub(crate) fn growth_map_rows(
    spec: &MapSpec,
    tick: &(dyn Fn() + Sync),
    go_on: &(dyn Fn() -> bool + Sync),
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
            if !go_on() {
                return Ok(Vec::new());
            }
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

#[cfg(test)]
mod tests {
    use super::lower_envelope;
    use crate::random::uniform;

    #[test]
    fn lower_envelope_equals_the_brute_force_minimum() {
        let mut st = 7;
        for trial in 0..200 {
            let n = 1 + trial % 60;
            let lines: Vec<(f64, f64)> = (0..n)
                .map(|i| {
                    // Some repeated slopes and intercepts, as at symmetric k.
                    let c = if i % 7 == 3 { 0.5 } else { uniform(&mut st) };
                    (uniform(&mut st).abs(), c)
                })
                .collect();
            let stresses: Vec<f64> = (0..37).map(|_| 3.0 * uniform(&mut st)).collect();
            for ((v, i), &s) in lower_envelope(&lines, &stresses).iter().zip(&stresses) {
                let brute = lines
                    .iter()
                    .map(|(a, c)| a + s * c)
                    .fold(f64::INFINITY, f64::min);
                // Values are O(1): a missed sliver of the envelope changes the minimum by at
                // most the round-off of the intersection test, a few ulps.
                assert!(
                    (v - brute).abs() <= 1e-14,
                    "trial {trial}, s = {s}: {v} vs {brute}"
                );
                let (a, c) = lines[*i];
                assert_eq!(*v, a + s * c, "the value is the returned line's");
            }
        }
    }
}
