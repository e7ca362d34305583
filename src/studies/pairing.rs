//! The pairing chart: longitudinal growth under pressure against h/Δx on sc, bcc and fcc
//! (Dehnen & Aly 2012: Wendland C4/C6 do not pair at any neighbour number, B-splines and the
//! Gaussian do once h/Δx is large).

use std::path::{Path, PathBuf};

use super::{Artifacts, Check, Study, StudyError, StudyOptions, linspace, points};
use crate::io::write_atomic;
use crate::kernel::KernelName;
use crate::plot::{pairing::PairingFigure, save};
use crate::stability::pairing::{PairingPoint, pairing_chart};

/// The pressure of the pairing chart: s = −1 is an isothermal gas, p = c²ρ.
pub const PAIRING_STRESS: f64 = -1.0;

/// The pairing chart's points (lattice, kernel, h/Δx, growth rate).
#[derive(Clone, Debug)]
pub struct PairingData {
    /// Every (lattice, kernel, ratio) point.
    pub points: Vec<PairingPoint>,
}

/// Longitudinal growth at s = −1 of every kernel on sc, bcc, fcc for h/Δx in [1, 3] (41
/// ratios). Quick mode: 11 ratios.
pub fn pairing(opts: &StudyOptions) -> Result<Study<PairingData>, StudyError> {
    let ratios = linspace(1.0, 3.0, points(41, opts.quick));
    let pts = pairing_chart(&KernelName::ALL, &ratios, PAIRING_STRESS)
        .map_err(StudyError::failed("pairing chart"))?;
    Ok(Study {
        checks: checks(&pts),
        data: PairingData { points: pts },
    })
}

/// Wendland C4 and C6 never pair at h/Δx ≥ 2; the B-splines and the Gaussian nearly always.
pub fn checks(pts: &[PairingPoint]) -> Vec<Check> {
    let count = |kernels: &[KernelName]| {
        let sel: Vec<_> = pts
            .iter()
            .filter(|p| kernels.contains(&p.kernel) && p.h_over_dx >= 2.0)
            .collect();
        (
            sel.iter().filter(|p| p.growth_rate > 0.0).count(),
            sel.len(),
        )
    };
    let (w_bad, w_all) = count(&[KernelName::WendlandC4, KernelName::WendlandC6]);
    let (b_bad, b_all) = count(&[
        KernelName::CubicSpline,
        KernelName::QuarticSpline,
        KernelName::QuinticSpline,
        KernelName::Gaussian,
    ]);
    vec![
        Check::holds(
            "Wendland C4 and C6 do not pair under pressure at h/Δx ≥ 2 (sc, bcc, fcc)",
            "0 unstable",
            format!("{w_bad} of {w_all} unstable"),
            w_bad == 0 && w_all > 0,
        ),
        Check::holds(
            "B-splines and the Gaussian pair under pressure at h/Δx ≥ 2 (sc, bcc, fcc)",
            "nearly all unstable (≥ 95 %)",
            format!("{b_bad} of {b_all} unstable"),
            b_all > 0 && b_bad as f64 >= 0.95 * b_all as f64,
        ),
    ]
}

impl Artifacts for PairingData {
    /// pairing.csv (lattice, kernel, h_over_dx, growth_rate) and pairing.png/.svg.
    fn write(&self, out: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let mut csv = String::from("lattice,kernel,h_over_dx,growth_rate\n");
        for p in &self.points {
            csv += &format!(
                "{},{},{},{}\n",
                p.lattice, p.kernel, p.h_over_dx, p.growth_rate
            );
        }
        let path = out.join("pairing.csv");
        write_atomic(&path, csv.as_bytes())?;
        let mut written = save(
            &PairingFigure::new(&self.points, PAIRING_STRESS),
            &out.join("pairing"),
        )?;
        written.push(path);
        Ok(written)
    }
}
