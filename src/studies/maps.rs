//! Growth-rate maps of every kernel (`sphstab map`): the chain, the square lattice, and the
//! square lattice's longitudinal (pairing) branch, each with its CSV under `data/` and its
//! figure.

use std::path::{Path, PathBuf};

use super::{Artifacts, Check, Study, StudyError, StudyOptions, linspace, points};
use crate::io::write_atomic;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::LatticeName;
use crate::plot::{map::MapFigure, save};
use crate::progress::Progress;
use crate::stability::eigen::Branch;
use crate::stability::map::{MapCell, MapSpec, growth_map};

/// A map study's data: the map's specification and cells, and the file stem it is written
/// under (`map_chain`: data/map_chain.csv, map_chain.png/.svg).
#[derive(Clone, Debug)]
pub struct MapData {
    /// The file stem.
    pub name: &'static str,
    /// What was computed.
    pub spec: MapSpec,
    /// The cells, kernel-major, then spacing, then stress.
    pub cells: Vec<MapCell>,
}

impl Artifacts for MapData {
    /// data/NAME.csv (the columns of `sphstab map`) and NAME.png/.svg.
    fn write(&self, out: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let csv_path = out.join("data").join(format!("{}.csv", self.name));
        write_atomic(
            &csv_path,
            crate::stability::shard::csv(&self.spec, &self.cells).as_bytes(),
        )?;
        let mut written = save(
            &MapFigure::new(&self.spec, &self.cells),
            &out.join(self.name),
        )?;
        written.push(csv_path);
        Ok(written)
    }
}

fn map(name: &'static str, spec: MapSpec, progress: &dyn Progress) -> Result<MapData, StudyError> {
    let cells = growth_map(&spec, progress).map_err(StudyError::failed(name))?;
    Ok(MapData { name, spec, cells })
}

/// At zero stress `D(k) = M₁ = (m/ρ0)² g gᵀ` is positive semi-definite: no cell grows beyond
/// round-off (`|ω²| ≲ 1e-13 |D|` on a zero eigenvalue, so `γ = √|ω²| ≤ 1e-6`).
pub fn zero_stress_check(lattice: LatticeName, cells: &[MapCell]) -> Check {
    let zero: Vec<f64> = cells
        .iter()
        .filter(|c| c.stress == 0.0)
        .map(|c| c.growth_rate)
        .collect();
    Check::holds(
        format!("{lattice}: no growth at zero stress (D = M₁ ⪰ 0), every kernel and spacing"),
        "γ ≤ 1e-6 (round-off)",
        format!(
            "max γ = {:.1e} over {} cells",
            zero.iter().fold(0.0f64, |m, &g| m.max(g)),
            zero.len()
        ),
        !zero.is_empty() && zero.iter().all(|&g| g <= 1e-6),
    )
}

/// The paper's criterion where it is exact: with only nearest neighbours in the support
/// (support/2 ≤ q < support), where every kernel has `W''(q) > 0`, the chain is unstable
/// exactly when `σ W''(Δx) > 0`, i.e. in tension.
pub fn nearest_neighbour_criterion(cells: &[MapCell]) -> Check {
    let support = |k: KernelName| Kernel::new(k, 1).expect("1D").support();
    let supports: Vec<(KernelName, f64)> =
        KernelName::ALL.iter().map(|&k| (k, support(k))).collect();
    let support = |k: KernelName| {
        supports
            .iter()
            .find(|(n, _)| *n == k)
            .expect("every kernel")
            .1
    };
    let nearest: Vec<&MapCell> = cells
        .iter()
        .filter(|c| {
            let r = support(c.kernel);
            c.stress != 0.0 && c.spacing >= 0.5 * r && c.spacing < r
        })
        .collect();
    let agree = nearest
        .iter()
        .filter(|c| (c.growth_rate > 0.0) == (c.stress > 0.0))
        .count();
    Check::holds(
        "seed: σ W''(Δx) > 0 ⇔ unstable, on the chain with nearest neighbours only",
        format!("{} cells unstable iff in tension", nearest.len()),
        format!("{agree} of {} agree", nearest.len()),
        agree == nearest.len() && !nearest.is_empty(),
    )
}

/// The chain's checks: no growth at zero stress, and the nearest-neighbour criterion.
pub fn chain_checks(cells: &[MapCell]) -> Vec<Check> {
    vec![
        zero_stress_check(LatticeName::Chain, cells),
        nearest_neighbour_criterion(cells),
    ]
}

/// Growth-rate map of every kernel on the chain: q = Δx/h in [0.2, 2.6] (241 spacings), s in
/// [−0.5, 0.5] (201 stresses), 256 k-samples. Quick mode: 61 × 51 cells, the same k-samples.
pub fn chain_map(
    opts: &StudyOptions,
    progress: &dyn Progress,
) -> Result<Study<MapData>, StudyError> {
    let spec = MapSpec {
        kernels: KernelName::ALL.to_vec(),
        lattice: LatticeName::Chain,
        spacings: linspace(0.2, 2.6, points(241, opts.quick)),
        stresses: linspace(-0.5, 0.5, points(201, opts.quick)),
        k_samples: 256,
        branch: Branch::All,
        diffusion: None,
        transport: None,
        smoothing: crate::scheme::grad_h::Smoothing::Fixed,
        total_lagrangian: None,
    };
    let data = map("map_chain", spec, progress)?;
    Ok(Study {
        checks: chain_checks(&data.cells),
        data,
    })
}

/// The square lattice's map: q in [0.4, 1.6] and s in [−0.3, 0.3], 61 points each, 24
/// k-samples per axis. Quick mode: 15 × 15 cells.
fn square_spec(branch: Branch, quick: bool) -> MapSpec {
    MapSpec {
        kernels: KernelName::ALL.to_vec(),
        lattice: LatticeName::Square,
        spacings: linspace(0.4, 1.6, points(61, quick)),
        stresses: linspace(-0.3, 0.3, points(61, quick)),
        k_samples: 24,
        branch,
        diffusion: None,
        transport: None,
        smoothing: crate::scheme::grad_h::Smoothing::Fixed,
        total_lagrangian: None,
    }
}

fn square(
    name: &'static str,
    branch: Branch,
    opts: &StudyOptions,
    progress: &dyn Progress,
) -> Result<Study<MapData>, StudyError> {
    let data = map(name, square_spec(branch, opts.quick), progress)?;
    Ok(Study {
        checks: vec![zero_stress_check(LatticeName::Square, &data.cells)],
        data,
    })
}

/// Growth-rate map of every kernel on the square lattice, every branch (see `square_spec`
/// for the sizes and what quick mode changes).
pub fn square_map(
    opts: &StudyOptions,
    progress: &dyn Progress,
) -> Result<Study<MapData>, StudyError> {
    square("map_square", Branch::All, opts, progress)
}

/// The pairing branch alone: without the transverse zone-boundary modes of a perfect lattice
/// under pressure, B-splines pair under compression at small spacings and Wendland kernels
/// not. Sizes and quick mode as [`square_map`].
pub fn square_map_longitudinal(
    opts: &StudyOptions,
    progress: &dyn Progress,
) -> Result<Study<MapData>, StudyError> {
    square(
        "map_square_longitudinal",
        Branch::Longitudinal,
        opts,
        progress,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(kernel: KernelName, spacing: f64, stress: f64, growth_rate: f64) -> MapCell {
        MapCell {
            kernel,
            spacing,
            stress,
            growth_rate,
            k: [0.0; 3],
            omega2_min: -growth_rate * growth_rate,
        }
    }

    /// Negative controls: the chain's checks pass on cells that obey the claims and FAIL when
    /// one cell contradicts them (the cubic spline's support is 2, so q = 1.5 has nearest
    /// neighbours only).
    #[test]
    fn the_chain_checks_fail_on_a_contradicting_cell() {
        let k = KernelName::CubicSpline;
        let good = vec![
            cell(k, 1.5, 0.0, 0.0),
            cell(k, 1.5, 0.1, 0.3),
            cell(k, 1.5, -0.1, 0.0),
        ];
        assert!(chain_checks(&good).iter().all(|c| c.pass));
        let mut grows_at_zero = good.clone();
        grows_at_zero[0].growth_rate = 1e-3;
        assert!(!chain_checks(&grows_at_zero)[0].pass);
        let mut stable_in_tension = good.clone();
        stable_in_tension[1].growth_rate = 0.0;
        assert!(!chain_checks(&stable_in_tension)[1].pass);
        // No cell to judge is a FAIL, not a vacuous PASS.
        assert!(chain_checks(&[]).iter().all(|c| !c.pass));
    }
}
