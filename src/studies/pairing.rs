//! The pairing chart: longitudinal growth under pressure against h/Δx on sc, bcc and fcc, at
//! fixed h and with grad-h (Dehnen & Aly 2012: Wendland C4/C6 do not pair at any neighbour
//! number, B-splines and the Gaussian do once h/Δx is large), and the neighbour number at
//! which each kernel first pairs; the grad-h closed form against the dual-number
//! linearisation.

use std::path::{Path, PathBuf};

use super::{Artifacts, Check, Study, StudyError, StudyOptions, linspace, points};
use crate::io::write_atomic;
use crate::kernel::Kernel;
use crate::kernel::KernelName;
use crate::lattice::{Lattice, LatticeName};
use crate::plot::{pairing::PairingFigure, save};
use crate::scheme::grad_h::Smoothing;
use crate::stability::grad_h::GradHDispersion;
use crate::stability::linearised::{LinearisedDispersion, SchemeChoice};
use crate::stability::pairing::{LATTICES, PairingPoint, first_pairing, pairing_chart};

/// The pressure of the pairing chart: s = −1 is an isothermal gas, p = c²ρ.
pub const PAIRING_STRESS: f64 = -1.0;

/// Growth above this (c/h) counts as pairing: far above the round-off of √(−ω²) (ω² to
/// ~1e-15, so γ to ~3e-8) and below every rate of the chart's unstable points.
pub const PAIRING_FLOOR: f64 = 1e-6;

/// The smallest h/Δx in the chart's range at which a kernel pairs.
#[derive(Clone, Debug, PartialEq)]
pub struct Onset {
    /// Lattice.
    pub lattice: LatticeName,
    /// Kernel.
    pub kernel: KernelName,
    /// Fixed h or grad-h.
    pub smoothing: Smoothing,
    /// h/Δx of the first unstable point (to 1e-4), `None` if it never pairs in [1, 3].
    pub h_over_dx: Option<f64>,
}

impl Onset {
    /// The neighbour number `N_H = (4π/3)(R h/Δx)³` (sites within the support R h).
    pub fn neighbours(&self) -> Option<f64> {
        let support = Kernel::new(self.kernel, 3).expect("3D kernel").support();
        self.h_over_dx
            .map(|r| self.lattice.sites_within(support, 1.0 / r))
    }
}

/// The pairing chart's points (lattice, kernel, smoothing, h/Δx, growth rate) and onsets.
#[derive(Clone, Debug)]
pub struct PairingData {
    /// Every (lattice, kernel, smoothing, ratio) point.
    pub points: Vec<PairingPoint>,
    /// The first pairing of every (lattice, kernel, smoothing).
    pub onsets: Vec<Onset>,
}

/// Longitudinal growth at s = −1 of every kernel on sc, bcc, fcc for h/Δx in [1, 3] (41
/// ratios), at fixed h and with grad-h; each kernel's first pairing, refined by bisection
/// between the chart's points to 1e-4. Quick mode: 11 ratios.
pub fn pairing(opts: &StudyOptions) -> Result<Study<PairingData>, StudyError> {
    let n = points(41, opts.quick);
    let ratios = linspace(1.0, 3.0, n);
    let smoothings = [Smoothing::Fixed, Smoothing::GradH];
    let pts = pairing_chart(&KernelName::ALL, &smoothings, &ratios, PAIRING_STRESS)
        .map_err(StudyError::failed("pairing chart"))?;
    let onsets = onsets(&pts, &ratios).map_err(StudyError::failed("pairing onsets"))?;
    let agreement = closed_form_agreement().map_err(StudyError::failed("grad-h closed form"))?;
    let mut checks = checks(&pts);
    checks.extend(onset_checks(&onsets));
    checks.push(Check::at_most(
        "grad-h: the closed-form D(k) equals the dual-number linearisation of the scheme's \
         code (h solved in dual arithmetic; chain, square, sc; largest entry difference)",
        agreement,
        1e-10,
    ));
    checks.extend(solver_checks()?);
    Ok(Study {
        checks,
        data: PairingData {
            points: pts,
            onsets,
        },
    })
}

/// Each (lattice, kernel, smoothing)'s first pairing: the chart's first unstable ratio,
/// bisected against the stable ratio before it.
fn onsets(
    pts: &[PairingPoint],
    ratios: &[f64],
) -> Result<Vec<Onset>, crate::stability::dispersion::StabilityError> {
    use rayon::prelude::*;
    let step = ratios.get(1).map_or(0.0, |r| r - ratios[0]);
    let jobs: Vec<(LatticeName, KernelName, Smoothing)> = LATTICES
        .iter()
        .flat_map(|&l| {
            KernelName::ALL
                .iter()
                .flat_map(move |&k| [Smoothing::Fixed, Smoothing::GradH].map(move |sm| (l, k, sm)))
        })
        .collect();
    jobs.par_iter()
        .map(|&(lattice, kernel, smoothing)| {
            let first = pts.iter().find(|p| {
                p.lattice == lattice
                    && p.kernel == kernel
                    && p.smoothing == smoothing
                    && p.growth_rate > PAIRING_FLOOR
            });
            let h_over_dx = match first {
                None => None,
                Some(p) if p.h_over_dx <= ratios[0] => Some(p.h_over_dx),
                Some(p) => first_pairing(
                    &Kernel::new(kernel, 3).expect("3D kernel"),
                    &Lattice::new(lattice),
                    smoothing,
                    PAIRING_STRESS,
                    (p.h_over_dx - step, p.h_over_dx, 1),
                    PAIRING_FLOOR,
                    1e-4,
                )?,
            };
            Ok(Onset {
                lattice,
                kernel,
                smoothing,
                h_over_dx,
            })
        })
        .collect()
}

/// The largest relative entry difference between [`GradHDispersion`] and the dual-number
/// linearisation with grad-h, over the cubic spline and Wendland C2 on the chain (q = 0.6),
/// the square lattice (q = 0.8) and sc (q = 0.9), at s = −1 and 0.4 and two wavevectors each.
fn closed_form_agreement() -> Result<f64, crate::stability::dispersion::StabilityError> {
    let mut worst = 0.0f64;
    for (lattice, q, ks) in [
        (LatticeName::Chain, 0.6, [[0.7, 0.0, 0.0], [2.9, 0.0, 0.0]]),
        (LatticeName::Square, 0.8, [[0.5, 1.2, 0.0], [3.0, 0.4, 0.0]]),
        (LatticeName::Sc, 0.9, [[0.5, 0.9, 1.3], [2.0, 0.0, 0.0]]),
    ] {
        let lat = Lattice::new(lattice);
        for name in [KernelName::CubicSpline, KernelName::WendlandC2] {
            let kernel = Kernel::new(name, lat.dim()).expect("dimension 1..=3");
            for s in [-1.0, 0.4] {
                let closed = GradHDispersion::new(&kernel, &lat, q, s)?;
                let choice = SchemeChoice {
                    smoothing: Smoothing::GradH,
                    ..SchemeChoice::default()
                };
                let dual = LinearisedDispersion::continuum(&kernel, &lat, q, s, choice)?;
                for k in &ks {
                    let (a, d) = (closed.matrix(k), dual.matrix(k));
                    let (mut diff, mut size) = (0.0f64, 0.0f64);
                    for r in 0..lat.dim() {
                        for c in 0..lat.dim() {
                            diff = diff.max((a[r][c] - d[r][c].re).abs().max(d[r][c].im.abs()));
                            size = size.max(a[r][c].abs());
                        }
                    }
                    worst = worst.max(diff / size.max(1e-3));
                }
            }
        }
    }
    Ok(worst)
}

/// The solver with grad-h (each particle's h solved every step) against its analysis: the
/// cubic chain's fastest mode at q = 0.5, s = 0.3 grows at the leapfrog rate predicted at the
/// run's Δt (1e-4: the fit window ends at 1e-4 Δx); the jittered periodic square body keeps
/// its momentum (1e-13 of Σm|v|, round-off of 50 steps).
fn solver_checks() -> Result<Vec<Check>, StudyError> {
    use crate::confirm::{ConfirmSpec, confirm};
    use crate::paper::momentum::{MomentumSpec, run_momentum};
    let spec = ConfirmSpec {
        smoothing: Smoothing::GradH,
        ..ConfirmSpec::fluid(KernelName::CubicSpline, LatticeName::Chain, 0.5, 16)
    };
    let r = confirm(&spec, 0.3).map_err(StudyError::failed("grad-h confirmation"))?;
    let m = run_momentum(&MomentumSpec {
        scheme: crate::scheme::shape::ShapeScheme::Sph,
        dim: 2,
        jitter: 0.2,
        steps: 50,
        seed: 1,
        free: false,
        diffusion: None,
        transport: None,
        smoothing: Smoothing::GradH,
    })
    .map_err(StudyError::failed("grad-h momentum"))?;
    Ok(vec![
        Check::relative(
            "grad-h: the solver grows the cubic chain's fastest mode (q = 0.5, s = 0.3) at the \
             analysis' leapfrog rate",
            r.predicted_leapfrog_rate,
            r.measured_growth_rate,
            1e-4,
        ),
        Check::at_most(
            "grad-h: momentum drift of the jittered periodic square body over 50 steps \
             (relative to Σm|v|)",
            m.relative_momentum_drift,
            1e-13,
        ),
    ])
}

/// The B-splines pair on every cubic lattice with either smoothing; Wendland C4 and C6 pair
/// with neither (Dehnen & Aly 2012, who find the instability set by the kernel's Fourier
/// transform, not by how h is chosen).
pub fn onset_checks(onsets: &[Onset]) -> Vec<Check> {
    let describe = |k: KernelName| {
        onsets
            .iter()
            .filter(|o| o.kernel == k)
            .map(|o| match (o.h_over_dx, o.neighbours()) {
                // Unstable at the range's start: the onset lies at or below it.
                (Some(r), Some(n)) if r <= 1.0 => {
                    format!("{} {}: ≤ {r} (≤ {n:.0})", o.lattice, o.smoothing)
                }
                (Some(r), Some(n)) => format!("{} {}: {r:.4} ({n:.0})", o.lattice, o.smoothing),
                _ => format!("{} {}: never", o.lattice, o.smoothing),
            })
            .collect::<Vec<_>>()
            .join("; ")
    };
    let mut out = Vec::new();
    for k in [
        KernelName::CubicSpline,
        KernelName::QuarticSpline,
        KernelName::QuinticSpline,
    ] {
        let all = onsets
            .iter()
            .filter(|o| o.kernel == k)
            .all(|o| o.h_over_dx.is_some());
        out.push(Check::holds(
            format!("{k} pairs under pressure on sc, bcc, fcc at fixed h and with grad-h: first at h/Δx (N_H)"),
            "pairs in h/Δx ∈ [1, 3] on each (Dehnen & Aly 2012)",
            describe(k),
            all,
        ));
    }
    let never = onsets
        .iter()
        .filter(|o| matches!(o.kernel, KernelName::WendlandC4 | KernelName::WendlandC6))
        .filter(|o| o.h_over_dx.is_some())
        .count();
    out.push(Check::holds(
        "Wendland C4 and C6 never pair in h/Δx ∈ [1, 3], at fixed h or with grad-h (sc, bcc, fcc)",
        "never",
        format!(
            "{never} of 12 pair; Wendland C2: {}",
            describe(KernelName::WendlandC2)
        ),
        never == 0,
    ));
    out
}

/// Wendland C4 and C6 never pair at h/Δx ≥ 2; the B-splines and the Gaussian nearly always
/// (at fixed h, the chart of Dehnen & Aly 2012).
pub fn checks(pts: &[PairingPoint]) -> Vec<Check> {
    let count = |kernels: &[KernelName]| {
        let sel: Vec<_> = pts
            .iter()
            .filter(|p| {
                kernels.contains(&p.kernel) && p.h_over_dx >= 2.0 && p.smoothing == Smoothing::Fixed
            })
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
    /// pairing.csv (lattice, kernel, smoothing, h_over_dx, growth_rate), pairing_onset.csv
    /// (lattice, kernel, smoothing, h_over_dx, neighbours; empty where it never pairs) and
    /// pairing.png/.svg.
    fn write(&self, out: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let mut csv = String::from("lattice,kernel,smoothing,h_over_dx,growth_rate\n");
        for p in &self.points {
            csv += &format!(
                "{},{},{},{},{}\n",
                p.lattice, p.kernel, p.smoothing, p.h_over_dx, p.growth_rate
            );
        }
        let path = out.join("pairing.csv");
        write_atomic(&path, csv.as_bytes())?;
        let mut onset = String::from("lattice,kernel,smoothing,h_over_dx,neighbours\n");
        let cell = |x: Option<f64>| x.map(|v| v.to_string()).unwrap_or_default();
        for o in &self.onsets {
            onset += &format!(
                "{},{},{},{},{}\n",
                o.lattice,
                o.kernel,
                o.smoothing,
                cell(o.h_over_dx),
                cell(o.neighbours())
            );
        }
        let onset_path = out.join("pairing_onset.csv");
        write_atomic(&onset_path, onset.as_bytes())?;
        let mut written = save(
            &PairingFigure::new(&self.points, PAIRING_STRESS),
            &out.join("pairing"),
        )?;
        written.push(path);
        written.push(onset_path);
        Ok(written)
    }
}
