//! δ-SPH density diffusion (Molteni & Colagrossi 2009; Antuono et al. 2010): the damping rate
//! of the acoustic wave against k, h/Δx and δ from the state-space analysis
//! ([`crate::stability::state_space`]), its long-wave limits in closed form (docs/schemes.md),
//! the solver's measured damping of a seeded wave ([`crate::confirm::damping`]), momentum, and
//! what the diffusion does in tension: it does not remove the tensile instability, and it can
//! raise its growth rate, up to the fixed-density limit `√(s M₂)`.

use std::path::{Path, PathBuf};

use plotters::prelude::SeriesLabelPosition;

use super::{Artifacts, Check, Study, StudyError, StudyOptions};
use crate::confirm::damping::{Damped, DampingResult, DampingSpec, confirm_damping};
use crate::integrator::IntegratorName;
use crate::io::write_atomic;
use crate::kernel::{Kernel, KernelName};
use crate::lattice::{Lattice, LatticeName};
use crate::paper::momentum::{MomentumSpec, run_momentum};
use crate::plot::lines::{LinesFigure, Panel, Series, Style};
use crate::plot::save;
use crate::scheme::shape::ShapeScheme;
use crate::scheme::{DensityDiffusion, DiffusionForm};
use crate::stability::eigen::Branch;
use crate::stability::linearised::SchemeChoice;
use crate::stability::map::{MapSpec, growth_map};
use crate::stability::state_space::StateSpaceDispersion;

/// δ of the study (DualSPHysics' default).
const DELTA: f64 = 0.1;
/// `M₂ = ∫x²W dx` of the 1D cubic spline (h = 1): the variance of four unit boxes, 4/12.
const CUBIC_M2: f64 = 1.0 / 3.0;

/// `(form, q, δ, [(kΔx, Γ)])`: one damping curve.
pub type Curve = (DiffusionForm, f64, f64, Vec<(f64, f64)>);

/// The study's data.
#[derive(Clone, Debug)]
pub struct DiffusionData {
    /// The acoustic wave's damping over the zone, cubic spline.
    pub curves: Vec<Curve>,
    /// `(form, kh, Γ analysis, Γ closed-form limit)` at q = 1/4.
    pub long_wave: Vec<(DiffusionForm, f64, f64, f64)>,
    /// The solver's confirmations, one per form.
    pub confirmations: Vec<DampingResult>,
    /// Relative momentum drift of the jittered 2D body with δ-SPH, per form.
    pub momentum: Vec<(DiffusionForm, f64)>,
    /// On the chain map in tension: cells unstable without diffusion, of them the cells
    /// stable with it, and the largest ratio of the growth rates with and without.
    pub tension: (usize, usize, f64),
}

/// The acoustic wave's damping rate at k (the pair with the largest frequency).
fn wave_damping(
    an: &StateSpaceDispersion,
    k: f64,
) -> Result<f64, crate::stability::dispersion::StabilityError> {
    let modes = an.modes(&[k, 0.0, 0.0])?;
    Ok(modes
        .iter()
        .filter(|m| m.frequency > 0.0)
        .map(|m| m.damping_rate)
        .fold(f64::NAN, f64::min))
}

fn chain(q: f64, dd: DensityDiffusion) -> Result<StateSpaceDispersion, StudyError> {
    let kernel = Kernel::new(KernelName::CubicSpline, 1).expect("1D");
    StateSpaceDispersion::continuum(
        &kernel,
        &Lattice::new(LatticeName::Chain),
        q,
        0.0,
        SchemeChoice::default(),
        Some(dd),
    )
    .map_err(StudyError::failed("density diffusion"))
}

/// Runs the study (about 1 s). Quick mode uses fewer k points on the curves.
pub fn diffusion(opts: &StudyOptions) -> Result<Study<DiffusionData>, StudyError> {
    let bad = StudyError::failed("density diffusion");
    let forms = [DiffusionForm::Molteni, DiffusionForm::Antuono];
    let points = if opts.quick { 24 } else { 96 };
    let mut curves = Vec::new();
    for form in forms {
        for (q, delta) in [(0.5, DELTA), (1.0, DELTA), (0.5, 0.05)] {
            let an = chain(q, DensityDiffusion { delta, form })?;
            let mut c = Vec::new();
            for i in 1..points {
                let k = std::f64::consts::PI * i as f64 / points as f64;
                let g = wave_damping(&an, k).map_err(&bad)?;
                if g.is_finite() {
                    c.push((k, g));
                }
            }
            curves.push((form, q, delta, c));
        }
    }
    let q = 0.25;
    let mut long_wave = Vec::new();
    for form in forms {
        let an = chain(q, DensityDiffusion { delta: DELTA, form })?;
        for kh in [0.01, 0.03] {
            let g = wave_damping(&an, kh * q).map_err(&bad)?;
            let limit = match form {
                DiffusionForm::Molteni => 0.5 * DELTA * (kh * kh - CUBIC_M2 * kh.powi(4) / 4.0),
                DiffusionForm::Antuono => 3.0 / 8.0 * DELTA * CUBIC_M2 * kh.powi(4),
            };
            long_wave.push((form, kh, g, limit));
        }
    }
    let confirmations = forms
        .iter()
        .zip([1, 4])
        .map(|(&form, wave)| {
            confirm_damping(&DampingSpec {
                kernel: KernelName::CubicSpline,
                spacing: 0.5,
                cells: 32,
                wave,
                scheme: Damped::Diffusion(DensityDiffusion { delta: DELTA, form }),
                dt: None,
                integrator: IntegratorName::KickDriftKick,
            })
            .map_err(StudyError::failed("density diffusion"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let momentum = forms
        .iter()
        .map(|&form| {
            let r = run_momentum(&MomentumSpec {
                scheme: ShapeScheme::Sph,
                dim: 2,
                jitter: 0.2,
                steps: 50,
                seed: 1,
                free: false,
                diffusion: Some(DensityDiffusion { delta: DELTA, form }),
                transport: None,
                smoothing: crate::scheme::grad_h::Smoothing::Fixed,
            })
            .map_err(StudyError::failed("density diffusion"))?;
            Ok((form, r.relative_momentum_drift))
        })
        .collect::<Result<Vec<_>, StudyError>>()?;
    let spec = |diffusion| MapSpec {
        kernels: vec![KernelName::CubicSpline, KernelName::WendlandC2],
        lattice: LatticeName::Chain,
        spacings: (0..25).map(|i| 0.3 + 0.05 * f64::from(i)).collect(),
        stresses: (1..=10).map(|i| 0.05 * f64::from(i)).collect(),
        k_samples: 64,
        branch: Branch::All,
        diffusion,
        transport: None,
        smoothing: crate::scheme::grad_h::Smoothing::Fixed,
        total_lagrangian: None,
    };
    let silent = crate::progress::Silent;
    let bad_map = StudyError::failed("density diffusion");
    let plain = growth_map(&spec(None), &silent).map_err(&bad_map)?;
    let diffused = growth_map(
        &spec(Some(DensityDiffusion {
            delta: DELTA,
            form: DiffusionForm::Antuono,
        })),
        &silent,
    )
    .map_err(&bad_map)?;
    let mut tension = (0, 0, 1.0f64);
    for (a, b) in plain.iter().zip(&diffused) {
        if a.growth_rate > 0.0 {
            tension.0 += 1;
            if b.growth_rate == 0.0 {
                tension.1 += 1;
            } else {
                tension.2 = tension.2.max(b.growth_rate / a.growth_rate);
            }
        }
    }
    let data = DiffusionData {
        curves,
        long_wave,
        confirmations,
        momentum,
        tension,
    };
    Ok(Study {
        checks: checks(&data),
        data,
    })
}

/// The rows: the long-wave limits (Molteni 1e-4, Antuono 2e-3 relative: the next terms of the
/// expansions and the lattice sums' Euler–Maclaurin error at h/Δx = 4, docs/schemes.md), the
/// solver's damping within the 1 %, momentum to round-off (1e-13 of Σm|v|), and in
/// tension no cell that diffusion stabilises.
pub fn checks(d: &DiffusionData) -> Vec<Check> {
    let mut out = Vec::new();
    for &(form, kh, g, limit) in &d.long_wave {
        let (what, tol) = match form {
            DiffusionForm::Molteni => ("(δ/2)(k²h² − M₂k⁴h⁴/4) c/h", 1e-4),
            DiffusionForm::Antuono => ("(3/8) δ M₂ k⁴h⁴ c/h", 2e-3),
        };
        out.push(Check::relative(
            format!(
                "δ-SPH ({form}) long-wave damping is {what} (cubic spline chain, h/Δx = 4, kh = {kh}, δ = {DELTA})"
            ),
            limit,
            g,
            tol,
        ));
    }
    for r in &d.confirmations {
        out.push(Check::relative(
            format!(
                "solver damps a seeded acoustic wave at the analysis' rate (δ-SPH {}, δ = {}, k = {:.4}/Δx, q = 0.5, 32 particles)",
                r.diffusion_form.map_or("", |f| f.as_str()),
                r.density_diffusion.unwrap_or(f64::NAN),
                r.k
            ),
            r.predicted_damping_rate,
            r.measured_damping_rate,
            1e-2,
        ));
    }
    for &(form, drift) in &d.momentum {
        out.push(Check::at_most(
            format!(
                "δ-SPH ({form}) keeps momentum: relative drift of the jittered 2D body, 50 steps"
            ),
            drift,
            1e-13,
        ));
    }
    let (unstable, cured, ratio) = d.tension;
    out.push(Check::at_most(
        format!(
            "δ-SPH (antuono, δ = {DELTA}) does not remove the tensile instability: cells of the chain map (cubic spline, Wendland C2; q 0.3..1.5, s 0.05..0.5) it stabilises, of {unstable} unstable (growth up to {ratio:.2}× the undamped)"
        ),
        cured as f64,
        0.0,
    ));
    out
}

impl Artifacts for DiffusionData {
    /// density_diffusion.png/.svg (Γ against k) and density_diffusion.json.
    fn write(&self, out: &Path) -> Result<Vec<PathBuf>, StudyError> {
        let panel = |form: DiffusionForm| Panel {
            caption: format!("{form}: Γ of the acoustic pair while underdamped"),
            legend: SeriesLabelPosition::UpperLeft,
            x_desc: "k Δx".into(),
            y_desc: "Γ (c/h)".into(),
            log_x: false,
            log_y: true,
            series: self
                .curves
                .iter()
                .filter(|c| c.0 == form)
                .map(|(_, q, delta, c)| Series {
                    label: format!("h/Δx = {}, δ = {delta}", 1.0 / q),
                    points: c.clone(),
                    style: Style::Line,
                })
                .collect(),
        };
        let fig = LinesFigure {
            name: "density_diffusion".into(),
            title: "δ-SPH: damping rate of the acoustic wave, cubic spline chain (each curve ends where the pair becomes overdamped)".into(),
            panels: vec![panel(DiffusionForm::Molteni), panel(DiffusionForm::Antuono)],
        };
        let mut written = save(&fig, &out.join("density_diffusion"))?;
        let json = serde_json::json!({
            "confirmations": self.confirmations,
            "long_wave": self.long_wave.iter().map(|(f, kh, g, l)| serde_json::json!({
                "form": f, "kh": kh, "damping_rate": g, "closed_form": l
            })).collect::<Vec<_>>(),
            "tension": {
                "unstable_cells": self.tension.0,
                "stabilised_cells": self.tension.1,
                "largest_growth_ratio": self.tension.2,
            },
        });
        let path = out.join("data").join("density_diffusion.json");
        write_atomic(&path, format!("{json:#}\n").as_bytes())?;
        written.push(path);
        Ok(written)
    }
}
