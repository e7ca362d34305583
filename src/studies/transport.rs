//! The transport-velocity formulation (Adami, Hu & Adams 2013): does its background pressure
//! remove the tensile instability at negative pressure? The chain map with and without it
//! ([`crate::stability::transport`]), the solver at an unstable and a stable point
//! ([`crate::confirm`]), the growth it gives acoustic waves where the lattice's `2M₁ > M₂`
//! ([`crate::confirm::damping`]), and momentum.

use std::path::{Path, PathBuf};

use super::{Artifacts, Check, Study, StudyError, StudyOptions};
use crate::confirm::damping::{Damped, DampingResult, DampingSpec, confirm_damping};
use crate::confirm::{ConfirmResult, ConfirmSpec, confirm};
use crate::integrator::IntegratorName;
use crate::io::write_atomic;
use crate::kernel::KernelName;
use crate::lattice::LatticeName;
use crate::paper::momentum::{MomentumSpec, run_momentum};
use crate::scheme::shape::ShapeScheme;
use crate::stability::eigen::Branch;
use crate::stability::map::{MapSpec, growth_map};

/// The step of the correction (h/c) in the maps and runs.
const DT: f64 = 0.05;

/// One map comparison: `p_b`, cells unstable without the correction, of them stabilised,
/// the range of the growth ratio with/without, and the cells at s ≤ 0 that grow with it.
#[derive(Clone, Debug, serde::Serialize)]
pub struct MapComparison {
    /// Background pressure (units ρ0c²).
    pub background_pressure: f64,
    /// Tension cells unstable without the correction.
    pub unstable: usize,
    /// Of them, stable with it.
    pub stabilised: usize,
    /// Smallest and largest growth ratio (with / without) over the unstable cells.
    pub ratio: [f64; 2],
    /// Cells at zero or compressive stress that grow with the correction.
    pub new_growth: usize,
    /// Cells at zero or compressive stress.
    pub untensioned: usize,
    /// The largest growth among them (c/h).
    pub largest_new_growth: f64,
}

/// The study's data.
#[derive(Clone, Debug)]
pub struct TransportData {
    /// The chain maps, one per background pressure.
    pub maps: Vec<MapComparison>,
    /// The unstable point (tension) and the stable point (compression) in the solver.
    pub points: Vec<ConfirmResult>,
    /// The acoustic wave at zero stress that the correction drives.
    pub wave: DampingResult,
    /// Relative momentum drift of the jittered 2D body.
    pub momentum: f64,
}

fn spec(transport: Option<(f64, f64)>) -> MapSpec {
    MapSpec {
        kernels: vec![
            KernelName::CubicSpline,
            KernelName::QuinticSpline,
            KernelName::WendlandC2,
        ],
        lattice: LatticeName::Chain,
        spacings: (0..25).map(|i| 0.3 + 0.05 * f64::from(i)).collect(),
        stresses: (0..21).map(|i| -0.5 + 0.05 * f64::from(i)).collect(),
        k_samples: 64,
        branch: Branch::All,
        diffusion: None,
        transport,
        smoothing: crate::scheme::grad_h::Smoothing::Fixed,
        total_lagrangian: None,
    }
}

/// Runs the study (about 2 s). Quick mode changes nothing.
pub fn transport(_opts: &StudyOptions) -> Result<Study<TransportData>, StudyError> {
    let bad = StudyError::failed("transport velocity");
    let silent = crate::progress::Silent;
    let plain = growth_map(&spec(None), &silent).map_err(&bad)?;
    let mut maps = Vec::new();
    for pb in [1.0, 10.0] {
        let with = growth_map(&spec(Some((pb, DT))), &silent).map_err(&bad)?;
        let mut c = MapComparison {
            background_pressure: pb,
            unstable: 0,
            stabilised: 0,
            ratio: [f64::INFINITY, 0.0],
            new_growth: 0,
            untensioned: 0,
            largest_new_growth: 0.0,
        };
        for (a, b) in plain.iter().zip(&with) {
            if a.stress > 0.0 && a.growth_rate > 0.0 {
                c.unstable += 1;
                if b.growth_rate == 0.0 {
                    c.stabilised += 1;
                } else {
                    let r = b.growth_rate / a.growth_rate;
                    c.ratio = [c.ratio[0].min(r), c.ratio[1].max(r)];
                }
            } else if a.stress <= 0.0 {
                c.untensioned += 1;
                if b.growth_rate > 0.0 {
                    c.new_growth += 1;
                    c.largest_new_growth = c.largest_new_growth.max(b.growth_rate);
                }
            }
        }
        maps.push(c);
    }
    let point = |pb: f64| ConfirmSpec {
        dt: Some(DT),
        transport: Some(pb),
        ..ConfirmSpec::fluid(KernelName::CubicSpline, LatticeName::Chain, 1.0, 16)
    };
    let points = [(0.1, 10.0), (-0.1, 1.0)]
        .iter()
        .map(|&(s, pb)| confirm(&point(pb), s).map_err(StudyError::failed("transport velocity")))
        .collect::<Result<Vec<_>, _>>()?;
    let wave = confirm_damping(&DampingSpec {
        kernel: KernelName::WendlandC2,
        spacing: 1.0,
        cells: 32,
        wave: 5,
        scheme: Damped::Transport(1.0),
        dt: Some(DT),
        integrator: IntegratorName::KickDriftKick,
    })
    .map_err(StudyError::failed("transport velocity"))?;
    let momentum = run_momentum(&MomentumSpec {
        scheme: ShapeScheme::Sph,
        dim: 2,
        jitter: 0.2,
        steps: 50,
        seed: 1,
        free: false,
        diffusion: None,
        transport: Some(1.0),
        smoothing: crate::scheme::grad_h::Smoothing::Fixed,
    })
    .map_err(StudyError::failed("transport velocity"))?
    .relative_momentum_drift;
    let data = TransportData {
        maps,
        points,
        wave,
        momentum,
    };
    Ok(Study {
        checks: checks(&data),
        data,
    })
}

/// The rows. Solver against analysis within 1 %: the correction is taken at the start of
/// the drift, an explicit first-order term, so the kick-drift-kick run differs from the
/// semi-discrete analysis by O(Δt) (0.4 % at Δt = 0.05 at the unstable point, halving with
/// Δt; docs/schemes.md). Momentum to 1e-13 of Σm|v|.
pub fn checks(d: &TransportData) -> Vec<Check> {
    let mut out = Vec::new();
    for m in &d.maps {
        out.push(Check::at_most(
            format!(
                "the transport velocity (p_b = {} ρ0c², Δt = {DT}) does not remove the tensile instability: tension cells of the chain map (cubic, quintic, Wendland C2; q 0.3..1.5, s 0.05..0.5) it stabilises, of {} unstable (growth {:.2}..{:.2} of the plain rate)",
                m.background_pressure, m.unstable, m.ratio[0], m.ratio[1]
            ),
            m.stabilised as f64,
            0.0,
        ));
    }
    if let [unstable, stable] = &d.points[..] {
        out.push(Check::relative(
            format!(
                "solver at an unstable point (cubic spline chain, q = 1, s = {}, p_b = {}, Δt = {DT}, k = π) grows at the transport analysis' rate (plain SPH: √(8s) = {:.4})",
                unstable.stress,
                unstable.transport_velocity.unwrap_or(f64::NAN),
                (8.0 * unstable.stress).sqrt()
            ),
            unstable.predicted_growth_rate,
            unstable.measured_growth_rate,
            1e-2,
        ));
        out.push(Check::at_most(
            format!(
                "solver at a stable point (cubic spline chain, q = 1, s = {}, p_b = {}): no commensurate mode grows in the analysis, and the seeded one does not grow",
                stable.stress,
                stable.transport_velocity.unwrap_or(f64::NAN)
            ),
            stable.predicted_growth_rate.max(stable.measured_growth_rate),
            0.0,
        ));
    }
    out.push(Check::relative(
        format!(
            "the correction drives acoustic waves where 2M₁ > M₂: Wendland C2 chain, q = 1, s = 0, p_b = 1, Δt = {DT}, k = {:.4}/Δx; the solver's growth (−Γ) against the analysis'",
            d.wave.k
        ),
        -d.wave.predicted_damping_rate,
        -d.wave.measured_damping_rate,
        1e-2,
    ));
    out.push(Check::at_most(
        "the transport velocity keeps momentum: relative drift of the jittered 2D body, 50 steps",
        d.momentum,
        1e-13,
    ));
    out
}

impl Artifacts for TransportData {
    /// data/transport_velocity.json.
    fn write(&self, out: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let json = serde_json::json!({
            "maps": self.maps,
            "points": self.points,
            "wave": self.wave,
            "momentum_drift": self.momentum,
        });
        let path = out.join("data").join("transport_velocity.json");
        write_atomic(&path, format!("{json:#}\n").as_bytes())?;
        Ok(vec![path])
    }
}
