//! Total Lagrangian SPH against Eulerian SPH ([`crate::stability::total_lagrangian`]): the
//! closed form against the linearisation of the scheme's code, the tension (and compression)
//! scan over every kernel and spacing on the chain and the square lattice, the zone-boundary
//! modes with and without hourglass control, the solver on stretched periodic blocks
//! ([`crate::confirm::total_lagrangian`]), and a bar pulled apart with the Eulerian solid, its
//! artificial stress and total Lagrangian SPH with and without hourglass control.

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::{Artifacts, Check, Study, StudyError, StudyOptions, one_thread};
use crate::confirm::total_lagrangian::{
    TotalLagrangianResult, TotalLagrangianSpec, confirm_total_lagrangian,
};
use crate::io::write_atomic;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName, Vec3};
use crate::paper::momentum::{MomentumReport, MomentumSpec, run_momentum};
use crate::rings::{FRACTURE_DISTANCE, RingsPlan, RingsRun, run_rings};
use crate::scheme::shape::ShapeScheme;
use crate::scheme::total_lagrangian::Constitutive;
use crate::stability::dispersion::{LatticeDispersion, StabilityError};
use crate::stability::eigen::omega2;
use crate::stability::linearised::LinearisedDispersion;
use crate::stability::total_lagrangian::{
    ModeKind, TotalLagrangianChoice, TotalLagrangianDispersion,
};

/// The hourglass coefficient of the zone-boundary scan.
const HOURGLASS: f64 = 1.0;

/// The scan of one lattice: every kernel × spacing × stress cell, Eulerian against total
/// Lagrangian.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Scan {
    /// The lattice.
    #[serde(serialize_with = "lattice_name")]
    pub lattice: LatticeName,
    /// Tension cells (s > 0).
    pub tension: usize,
    /// Of them, unstable with Eulerian SPH.
    pub eulerian_unstable: usize,
    /// Of them, unstable with total Lagrangian SPH.
    pub total_lagrangian_unstable: usize,
    /// Compression cells (s < 0).
    pub compression: usize,
    /// Of them, unstable with Eulerian SPH.
    pub eulerian_unstable_compression: usize,
    /// Of them, unstable with total Lagrangian SPH.
    pub total_lagrangian_unstable_compression: usize,
    /// Cells where total Lagrangian SPH's growth and the law's loss of strong ellipticity
    /// (`c_⊥ < 0` or `c_∥ < 0`) disagree.
    pub ellipticity_mismatch: usize,
    /// (kernel, spacing) cells × stresses whose zone-boundary mode is not neutral without
    /// hourglass control.
    pub zone_not_neutral: usize,
    /// Those not oscillating with hourglass control (C = 1).
    pub zone_not_oscillating: usize,
    /// The zone-boundary cells.
    pub zone_cells: usize,
}

/// The study's data.
#[derive(Clone, Debug)]
pub struct TotalLagrangianData {
    /// Largest `max|D_lin − D_closed| / max|D|` over the sample.
    pub agreement: f64,
    /// One scan per lattice.
    pub scans: Vec<Scan>,
    /// The solver's runs: label and result.
    pub confirms: Vec<(String, TotalLagrangianResult)>,
    /// The pulled bar: Eulerian, with artificial stress, total Lagrangian, with hourglass.
    pub bars: Vec<RingsRun>,
    /// `sphstab momentum --scheme total-lagrangian` on the jittered 2D body, periodic then
    /// free.
    pub momentum: Vec<MomentumReport>,
}

fn lattice_name<S: serde::Serializer>(l: &LatticeName, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(l.as_str())
}

fn choice(hourglass: f64) -> TotalLagrangianChoice {
    TotalLagrangianChoice {
        hourglass,
        ..TotalLagrangianChoice::default()
    }
}

/// The k-samples: chain πi/N (i = 1..N); square both components πi/N (i = 0..N, not both 0).
fn k_samples(lattice: LatticeName, n: usize) -> Vec<Vec3> {
    let f = |i: usize| std::f64::consts::PI * i as f64 / n as f64;
    match lattice {
        LatticeName::Chain => (1..=n).map(|i| [f(i), 0.0, 0.0]).collect(),
        _ => (0..=n)
            .flat_map(|i| (0..=n).map(move |j| (i, j)))
            .filter(|&(i, j)| i + j > 0)
            .map(|(i, j)| [f(i), f(j), 0.0])
            .collect(),
    }
}

/// One cell of a scan: Eulerian SPH unstable, total Lagrangian SPH unstable, the law's loss of
/// strong ellipticity, the zone-boundary mode neutral without and oscillating with hourglass
/// control.
struct Cell {
    euler: bool,
    tl: bool,
    lost: bool,
    neutral: bool,
    oscillating: bool,
}

fn scan(
    lattice: LatticeName,
    spacings: &[f64],
    stresses: &[f64],
    n: usize,
) -> Result<Scan, StabilityError> {
    let lat = Lattice::new(lattice);
    let ks = k_samples(lattice, n);
    let zone: Vec3 = std::array::from_fn(|a| {
        if a < lat.dim() {
            std::f64::consts::PI
        } else {
            0.0
        }
    });
    let cells: Vec<(KernelName, f64)> = KernelName::ALL
        .iter()
        .flat_map(|&k| spacings.iter().map(move |&q| (k, q)))
        .collect();
    // Per (kernel, spacing): per stress.
    let rows: Vec<Vec<Cell>> = cells
        .par_iter()
        .map(|&(name, q)| {
            let kernel = Kernel::new(name, lat.dim()).expect("dimension 1 or 2");
            let euler = LatticeDispersion::new(&kernel, &lat, q)?;
            let modal: Vec<_> = ks.iter().map(|k| euler.modal(k)).collect();
            stresses
                .iter()
                .map(|&s| {
                    let mut e_unstable = false;
                    for m in &modal {
                        e_unstable |= omega2(m, s)?[0] < 0.0;
                    }
                    let tl = TotalLagrangianDispersion::new(&kernel, &lat, q, s, choice(0.0))?;
                    let floor = tl.omega2_roundoff();
                    let tl_unstable = ks.iter().any(|k| tl.omega2(k)[0] < -floor);
                    let (par, perp) = tl.moduli();
                    let w = tl.omega2(&zone);
                    let neutral = w
                        .iter()
                        .all(|&x| ModeKind::of(x, 0.0, floor) == ModeKind::Neutral);
                    let held =
                        TotalLagrangianDispersion::new(&kernel, &lat, q, s, choice(HOURGLASS))?;
                    let w = held.omega2(&zone);
                    let floor = held.omega2_roundoff();
                    let oscillating = w
                        .iter()
                        .all(|&x| ModeKind::of(x, 0.0, floor) == ModeKind::Oscillating);
                    Ok(Cell {
                        euler: e_unstable,
                        tl: tl_unstable,
                        lost: par < 0.0 || perp < 0.0,
                        neutral,
                        oscillating,
                    })
                })
                .collect()
        })
        .collect::<Result<_, StabilityError>>()?;
    let mut out = Scan {
        lattice,
        tension: 0,
        eulerian_unstable: 0,
        total_lagrangian_unstable: 0,
        compression: 0,
        eulerian_unstable_compression: 0,
        total_lagrangian_unstable_compression: 0,
        ellipticity_mismatch: 0,
        zone_not_neutral: 0,
        zone_not_oscillating: 0,
        zone_cells: 0,
    };
    for row in &rows {
        for (&s, c) in stresses.iter().zip(row) {
            let (e, t, lost, neutral, osc) = (c.euler, c.tl, c.lost, c.neutral, c.oscillating);
            if s > 0.0 {
                out.tension += 1;
                out.eulerian_unstable += usize::from(e);
                out.total_lagrangian_unstable += usize::from(t);
            } else {
                out.compression += 1;
                out.eulerian_unstable_compression += usize::from(e);
                out.total_lagrangian_unstable_compression += usize::from(t);
            }
            out.ellipticity_mismatch += usize::from(t != lost);
            out.zone_cells += 1;
            out.zone_not_neutral += usize::from(!neutral);
            out.zone_not_oscillating += usize::from(!osc);
        }
    }
    Ok(out)
}

/// `max|D_lin − D_closed| / max|D|` over kernels, lattices, laws, stresses, hourglass and k.
fn agreement() -> Result<f64, StabilityError> {
    let cases = [
        (
            LatticeName::Chain,
            KernelName::QuarticSpline,
            0.7,
            [2.3, 0.0, 0.0],
        ),
        (
            LatticeName::Square,
            KernelName::CubicSpline,
            0.8,
            [1.1, 2.9, 0.0],
        ),
        (
            LatticeName::Hexagonal,
            KernelName::WendlandC4,
            0.7,
            [0.4, 2.0, 0.0],
        ),
        (
            LatticeName::Sc,
            KernelName::WendlandC2,
            1.0,
            [0.9, 2.5, -1.7],
        ),
    ];
    let mut worst = 0.0f64;
    for (lat, name, q, k) in cases {
        let lattice = Lattice::new(lat);
        let kernel = Kernel::new(name, lattice.dim()).expect("dimension 1..3");
        for law in [Constitutive::SaintVenantKirchhoff, Constitutive::Hooke] {
            for (s, hg) in [(0.15, 0.0), (-0.05, 3.0)] {
                let c = TotalLagrangianChoice {
                    law,
                    hourglass: hg,
                    ..TotalLagrangianChoice::default()
                };
                let lin = LinearisedDispersion::total_lagrangian(&kernel, &lattice, q, s, c)?;
                let closed = TotalLagrangianDispersion::new(&kernel, &lattice, q, s, c)?;
                let (a, b) = (lin.matrix(&k), closed.matrix(&k));
                let scale = b.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
                for r in 0..lattice.dim() {
                    for col in 0..lattice.dim() {
                        let d = (a[r][col].re - b[r][col]).abs() + a[r][col].im.abs();
                        worst = worst.max(d / scale);
                    }
                }
            }
        }
    }
    Ok(worst)
}

/// Runs the study (about 15 s). Quick mode scans fewer spacings and stresses.
pub fn total_lagrangian(opts: &StudyOptions) -> Result<Study<TotalLagrangianData>, StudyError> {
    let fail = StudyError::failed("total Lagrangian SPH");
    // SVK reaches compressions down to −1/(3√3) ≈ −0.19 in a 1D bar, −0.5 of the P-wave
    // modulus in 2D at ν = 0.25 (docs/schemes.md).
    let (spacings, tension, chain, square): (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) = if opts.quick
    {
        (
            vec![0.5, 0.8, 1.1, 1.4],
            vec![0.1, 0.4],
            vec![-0.15],
            vec![-0.4],
        )
    } else {
        (
            (0..12).map(|i| 0.4 + 0.1 * f64::from(i)).collect(),
            (1..=5).map(|i| 0.1 * f64::from(i)).collect(),
            vec![-0.15, -0.1, -0.05],
            (1..=5).map(|i| -0.1 * f64::from(i)).collect(),
        )
    };
    let with = |c: &[f64]| [c, &tension[..]].concat();
    let scans = vec![
        scan(LatticeName::Chain, &spacings, &with(&chain), 64).map_err(&fail)?,
        scan(LatticeName::Square, &spacings, &with(&square), 16).map_err(&fail)?,
    ];
    let agreement = agreement().map_err(&fail)?;
    let pi = std::f64::consts::PI;
    let runs = [
        (
            "cubic spline chain, q = 1, s = 0.1, C = 0, k = π",
            KernelName::CubicSpline,
            LatticeName::Chain,
            1.0,
            0.1,
            0.0,
            [pi, 0.0, 0.0],
        ),
        (
            "cubic spline chain, q = 1, s = 0.1, C = 2, k = π",
            KernelName::CubicSpline,
            LatticeName::Chain,
            1.0,
            0.1,
            2.0,
            [pi, 0.0, 0.0],
        ),
        (
            "Wendland C2 square, q = 0.6, s = 0.2, C = 5, k = (π, π)",
            KernelName::WendlandC2,
            LatticeName::Square,
            0.6,
            0.2,
            5.0,
            [pi, pi, 0.0],
        ),
        (
            "quintic spline square, q = 0.7, s = 0.3, C = 0, k = (π/2, π/6)",
            KernelName::QuinticSpline,
            LatticeName::Square,
            0.7,
            0.3,
            0.0,
            [pi / 2.0, pi / 6.0, 0.0],
        ),
    ];
    let confirms = runs
        .iter()
        .map(|&(label, kernel, lattice, spacing, stress, hourglass, k)| {
            let r = confirm_total_lagrangian(&TotalLagrangianSpec {
                kernel,
                lattice,
                spacing,
                cells: 12,
                stress,
                choice: choice(hourglass),
                mode: Some(k),
                dt: None,
            })
            .map_err(StudyError::failed("total Lagrangian SPH"))?;
            Ok((label.to_string(), r))
        })
        .collect::<Result<Vec<_>, StudyError>>()?;
    let dir = opts.analysis.join("scenes");
    let plan = RingsPlan {
        halvings: 0,
        dt_scale: 1.0,
        until: opts.quick.then_some(100.0),
    };
    let bar_runs = [
        ("bar_pull.toml", "Eulerian"),
        (
            "bar_pull_artificial_stress.toml",
            "Eulerian, artificial stress",
        ),
        ("bar_pull_tl.toml", "total Lagrangian"),
        (
            "bar_pull_tl_hourglass.toml",
            "total Lagrangian, hourglass C = 5",
        ),
    ];
    let bars = bar_runs
        .par_iter()
        .map(|&(file, label)| one_thread(|| run_rings(&dir, file, label, plan, 4)))
        .collect::<Result<Vec<_>, _>>()
        .map_err(StudyError::failed("total Lagrangian SPH"))?;
    let momentum = [false, true]
        .iter()
        .map(|&free| {
            run_momentum(&MomentumSpec {
                scheme: ShapeScheme::TotalLagrangian,
                dim: 2,
                jitter: 0.2,
                steps: 50,
                seed: 1,
                free,
                diffusion: None,
                transport: None,
                smoothing: crate::scheme::grad_h::Smoothing::Fixed,
            })
            .map_err(StudyError::failed("total Lagrangian SPH"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let data = TotalLagrangianData {
        agreement,
        scans,
        confirms,
        bars,
        momentum,
    };
    Ok(Study {
        checks: checks(&data),
        data,
    })
}

/// The rows. The closed form and the linearisation agree to 1e-10 of max|D| (round-off of the
/// blocks' sums); the solver's leapfrog frequency to 1e-6 (its zero crossings are interpolated
/// linearly, exact to O((ωΔt)³) at ωΔt = 0.02, and the amplitude 1e-6 ΔX keeps the run
/// linear to 1e-6); a neutral mode's amplitude to 1e-6 (the second-order force of an
/// amplitude 1e-6 ΔX). Momentum: the pair forces are antisymmetric bit for bit, but each
/// particle's total is a sum of the prestress' pair terms, O(s) each over tens of links, that
/// cancel to the mode's O(A0 ω²) ≈ 1e-7: its round-off, 1e-16 · s · links ≈ 1e-15, is 1e-8 of
/// it, and so is the momentum drift relative to Σm|v| at most (1e-8).
pub fn checks(d: &TotalLagrangianData) -> Vec<Check> {
    let mut out = vec![Check::at_most(
        "total Lagrangian SPH: the dual-number linearisation of the scheme's code equals the closed form D(k) = Q(γ(k)) + D_HG(k) (chain, square, hexagonal, sc; SVK and Hooke; tension and compression; C = 0 and 3), max|ΔD|/max|D|",
        d.agreement,
        1e-10,
    )];
    for s in &d.scans {
        out.push(Check::at_most(
            format!(
                "{} lattice, 7 kernels × spacings × tension: Eulerian SPH is unstable in {} of {} tension cells; total Lagrangian SPH (SVK, ν = 0.25) in",
                s.lattice, s.eulerian_unstable, s.tension
            ),
            s.total_lagrangian_unstable as f64,
            0.0,
        ));
        out.push(Check::at_most(
            format!(
                "{} lattice: total Lagrangian SPH grows only where SVK itself loses strong ellipticity (c_⊥ < 0 or c_∥ < 0): cells where the two disagree, of {} (it grows in {} of {} compression cells; Eulerian SPH in {})",
                s.lattice,
                s.zone_cells,
                s.total_lagrangian_unstable_compression,
                s.compression,
                s.eulerian_unstable_compression
            ),
            s.ellipticity_mismatch as f64,
            0.0,
        ));
        out.push(Check::at_most(
            format!(
                "{} lattice: the zone-boundary mode is a neutral zero-energy mode (γ = 0) for every kernel, spacing and stress without hourglass control: cells where it is not, of {}",
                s.lattice, s.zone_cells
            ),
            s.zone_not_neutral as f64,
            0.0,
        ));
        out.push(Check::at_most(
            format!(
                "{} lattice: hourglass control (C = {HOURGLASS}) makes every zone-boundary mode oscillate: cells where it does not, of {}",
                s.lattice, s.zone_cells
            ),
            s.zone_not_oscillating as f64,
            0.0,
        ));
    }
    for (label, r) in &d.confirms {
        match (r.predicted_frequency, r.measured_frequency, r.amplitude_change) {
            (Some(p), Some(m), _) => out.push(Check::relative(
                format!(
                    "solver, total Lagrangian SPH, {label}: the stretched block's mode oscillates at the leapfrog frequency of the analysis (Eulerian SPH grows there at {:.4} c/h)",
                    r.eulerian_growth_rate
                ),
                p,
                m,
                1e-6,
            )),
            (_, _, Some(change)) => out.push(Check::at_most(
                format!(
                    "solver, total Lagrangian SPH, {label}: the zero-energy mode feels no force; max |A(t)/A0 − 1| over {} steps (Eulerian SPH grows there at {:.4} c/h)",
                    r.steps, r.eulerian_growth_rate
                ),
                change,
                1e-6,
            )),
            _ => {}
        }
        out.push(Check::at_most(
            format!("solver, total Lagrangian SPH, {label}: momentum (|ΔP| / Σ m|v|)"),
            r.momentum_drift,
            1e-8,
        ));
    }
    for b in &d.bars {
        out.push(Check::at_most(
            format!(
                "pulled bar, {}: linear momentum conserved (|ΔP| / Σ m|v|); min pair distance {:.3} Δx, energy change {:+.2e}",
                b.label,
                b.min_distance(),
                b.energy_change
            ),
            b.momentum_drift,
            1e-12,
        ));
    }
    for m in &d.momentum {
        out.push(Check::at_most(
            format!(
                "total Lagrangian SPH keeps momentum (`sphstab momentum --scheme total-lagrangian`, jittered 2D body, {}, 50 steps; Newton's-third-law defect {:.1e}): |ΔP| / Σ m|v|",
                if m.free { "free" } else { "periodic" },
                m.newton_defect
            ),
            m.relative_momentum_drift,
            1e-13,
        ));
    }
    if let [_, _, tl, held] = &d.bars[..] {
        out.push(Check::at_most(
            "pulled bar, total Lagrangian SPH without hourglass control is variational: |ΔE|/E over the run",
            tl.energy_change.abs(),
            1e-4,
        ));
        out.push(Check::holds(
            "pulled bar: without hourglass control total Lagrangian SPH's zero-energy modes clump pairs (Ganzenmüller 2015); with C = 5 every pair stays apart",
            format!("< {FRACTURE_DISTANCE} Δx without, ≥ with"),
            format!("{:.3} Δx, {:.3} Δx", tl.min_distance(), held.min_distance()),
            tl.fractured() && !held.fractured(),
        ));
    }
    out
}

impl Artifacts for TotalLagrangianData {
    /// data/total_lagrangian.json.
    fn write(&self, out: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let bars: Vec<_> = self
            .bars
            .iter()
            .map(|b| {
                serde_json::json!({
                    "label": b.label,
                    "particles": b.particles,
                    "min_pair_distance": b.min_distance(),
                    "energy_change": b.energy_change,
                    "momentum_drift": b.momentum_drift,
                })
            })
            .collect();
        let confirms: Vec<_> = self
            .confirms
            .iter()
            .map(|(l, r)| serde_json::json!({ "run": l, "result": r }))
            .collect();
        let json = serde_json::json!({
            "momentum": self.momentum,
            "closed_form_vs_linearised": self.agreement,
            "scans": self.scans,
            "confirms": confirms,
            "pulled_bar": bars,
        });
        let path = out.join("data").join("total_lagrangian.json");
        write_atomic(&path, format!("{json:#}\n").as_bytes())?;
        Ok(vec![path])
    }
}
