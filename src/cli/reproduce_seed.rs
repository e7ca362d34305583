//! The `reproduce` studies of the seed's sections 3 to 5 (schemes, MLS, pair potentials): each
//! reads its parameters from `analysis/seed.toml`, computes with [`crate::seed`] or the
//! linearised analysis, and writes a Markdown and/or JSON/CSV report and a figure.

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::report::{Check, Outcome};
use super::{CliError, to_json};
use crate::io::write_atomic;
use crate::kernel::KernelName;
use crate::lattice::LatticeName;
use crate::plot::lines::{LinesFigure, Panel, Series, Style};
use crate::plot::map::MapFigure;
use crate::plot::save;
use crate::scheme::potential::{Potential, PotentialName};
use crate::scheme::shape::ShapeScheme;
use crate::seed::balloon::balloon;
use crate::seed::fits::{VOID, fits};
use crate::seed::lj_chain::lj_chain;
use crate::seed::momentum::{MomentumSpec, run_momentum};
use crate::seed::three_particles::three_particles;
use crate::stability::chain_potential::critical_spacing;
use crate::stability::eigen::Branch;
use crate::stability::map::MapSpec;
use crate::stability::scheme_map::scheme_growth_map;
use plotters::prelude::SeriesLabelPosition;

fn failed(e: impl std::fmt::Display) -> CliError {
    CliError::Failed(e.to_string())
}

/// The study file.
pub const STUDIES: &str = "analysis/seed.toml";

/// `analysis/seed.toml`: one table per study.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Studies {
    momentum: MomentumStudy,
    fits: FitsStudy,
    balloon: BalloonStudy,
    three_particles: ThreeStudy,
    map_schemes: MapStudy,
    lj_chain: ChainStudy,
    free_body_modes: FreeBodyStudy,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FreeBodyStudy {
    sides: Vec<usize>,
    stress: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MomentumStudy {
    dim: usize,
    jitters: Vec<f64>,
    steps: u64,
    seed: u64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FitsStudy {
    seed: u64,
    grid_points: usize,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BalloonStudy {
    t_end: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ThreeStudy {
    stress: f64,
    t_end: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MapStudy {
    spacing: (f64, f64, usize),
    stress: (f64, f64, usize),
    k_samples: usize,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ChainStudy {
    spacings: Vec<f64>,
}

/// Reads and checks `analysis/seed.toml` (under the crate's directory).
pub fn studies() -> Result<Studies, CliError> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(STUDIES);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| CliError::BadInput(format!("{}: {e}", path.display())))?;
    let st: Studies = toml::from_str(&text)
        .map_err(|e| CliError::BadInput(format!("{}: {}", path.display(), e.message())))?;
    let bad = |what: &str| CliError::BadInput(format!("{}: {what}", path.display()));
    if !(1..=3).contains(&st.momentum.dim) {
        return Err(bad("momentum.dim must be 1, 2 or 3"));
    }
    if st.fits.grid_points < 2 || st.map_schemes.spacing.2 < 1 || st.map_schemes.stress.2 < 1 {
        return Err(bad(
            "fits.grid_points >= 2 and map_schemes point counts >= 1",
        ));
    }
    if !(st.balloon.t_end > 0.0 && st.three_particles.t_end > 0.0) {
        return Err(bad("balloon.t_end and three_particles.t_end must be > 0"));
    }
    Ok(st)
}

/// Floor for exact zeros on a logarithmic axis.
const LOG_FLOOR: f64 = 1e-17;

/// Momentum drift and Newton's-third-law defect against jitter, four schemes, 2D periodic.
pub fn momentum_study(out: &Path, quick: bool) -> Result<Outcome, CliError> {
    let mut st = studies()?.momentum;
    if quick {
        st.jitters.retain(|&j| j == 0.0 || j == 0.2);
        st.steps = st.steps.min(20);
    }
    let mut rows = Vec::new();
    for scheme in ShapeScheme::ALL {
        for &jitter in &st.jitters {
            let spec = MomentumSpec {
                scheme,
                dim: st.dim,
                jitter,
                steps: st.steps,
                seed: st.seed,
                free: false,
            };
            rows.push(run_momentum(&spec).map_err(failed)?);
        }
    }
    let series = |f: &dyn Fn(&crate::seed::momentum::MomentumReport) -> f64| {
        ShapeScheme::ALL
            .iter()
            .map(|&sch| Series {
                label: sch.to_string(),
                points: rows
                    .iter()
                    .filter(|r| r.scheme == sch)
                    .map(|r| (r.jitter, f(r).max(LOG_FLOOR)))
                    .collect(),
                style: Style::LineAndPoints,
            })
            .collect()
    };
    let fig = LinesFigure {
        name: "momentum".into(),
        title: format!(
            "momentum conservation of the schemes: {}D periodic jittered block, {} steps \
             (exact zeros drawn at 1e-17)",
            st.dim, st.steps
        ),
        panels: vec![
            Panel {
                caption: "linear-momentum drift".into(),
                legend: SeriesLabelPosition::UpperLeft,
                x_desc: "jitter / Δx".into(),
                y_desc: "|ΔP| / Σ m|v|".into(),
                log_x: false,
                log_y: true,
                series: series(&|r| r.relative_momentum_drift),
            },
            Panel {
                caption: "Newton's third law at t = 0".into(),
                legend: SeriesLabelPosition::UpperLeft,
                x_desc: "jitter / Δx".into(),
                y_desc: "max|F_IJ + F_JI| / max|F_IJ|".into(),
                log_x: false,
                log_y: true,
                series: series(&|r| r.relative_newton_defect),
            },
        ],
    };
    let mut written = save(&fig, &out.join("momentum"))?;
    let json = out.join("momentum.json");
    write_atomic(&json, (to_json(&rows) + "\n").as_bytes())?;
    let mut md = format!(
        "# Momentum conservation of the shape-function schemes\n\nGenerated by `sphstab \
         reproduce` from {STUDIES} (`sphstab momentum --dim {d} --scheme S --jitter J --steps \
         {n}`): a periodic {d}D block, Δx = 0.8h, continuity density from a 5 % bump, {n} steps \
         of 0.1.\n\n\
         | scheme | jitter | relative momentum drift | max |F_IJ+F_JI| / max |F_IJ| |\n\
         |---|---|---|---|\n",
        d = st.dim,
        n = st.steps
    );
    for r in &rows {
        let _ = writeln!(
            md,
            "| {} | {} | {:.2e} | {:.2e} |",
            r.scheme, r.jitter, r.relative_momentum_drift, r.relative_newton_defect
        );
    }
    let mdp = out.join("momentum.md");
    write_atomic(&mdp, md.as_bytes())?;
    written.extend([json, mdp]);
    let worst = |sch: ShapeScheme, f: &dyn Fn(&crate::seed::momentum::MomentumReport) -> f64| {
        rows.iter()
            .filter(|r| r.scheme == sch)
            .map(f)
            .fold(0.0, f64::max)
    };
    let least_jittered = |sch: ShapeScheme| {
        rows.iter()
            .filter(|r| r.scheme == sch && r.jitter > 0.0)
            .map(|r| r.relative_momentum_drift)
            .fold(f64::INFINITY, f64::min)
    };
    let mut checks = Vec::new();
    for sch in [ShapeScheme::Sph, ShapeScheme::SymmetrisedMls] {
        // Round-off: ~1e-16 per step of the total, over ≤ 100 steps.
        checks.push(Check::at_most(
            format!(
                "seed: {sch} conserves linear momentum (max relative drift, {} steps)",
                st.steps
            ),
            worst(sch, &|r| r.relative_momentum_drift),
            1e-13,
        ));
        checks.push(Check::at_most(
            format!(
                "seed: {sch} pair forces obey Newton's third law (max |F_IJ + F_JI| / max |F_IJ|)"
            ),
            worst(sch, &|r| r.relative_newton_defect),
            1e-14,
        ));
    }
    for sch in [ShapeScheme::Corrected, ShapeScheme::Mls] {
        checks.push(Check::at_least(
            format!("seed: {sch} does not conserve momentum on jittered particles (smallest drift at jitter > 0)"),
            least_jittered(sch),
            1e-5,
        ));
    }
    Ok(Outcome { written, checks })
}

/// The seed's Figure 3: SPH and MLS fits of a constant field with a void and boundaries.
pub fn fits_study(out: &Path, _quick: bool) -> Result<Outcome, CliError> {
    let st = studies()?.fits;
    let f = fits(st.seed, st.grid_points).map_err(failed)?;
    let fig = LinesFigure {
        name: "fits".into(),
        title: format!(
            "fits of σ ≡ 1 on irregular particles, none in ({}, {}) h (the seed's Figure 3)",
            VOID.0, VOID.1
        ),
        panels: vec![Panel {
            caption: "SPH falls off at the boundaries and the void; MLS does not".into(),
            legend: SeriesLabelPosition::LowerRight,
            x_desc: "x / h".into(),
            y_desc: "fitted σ".into(),
            log_x: false,
            log_y: false,
            series: vec![
                Series {
                    label: "SPH Σ V_J σ_J W(x − x_J)".into(),
                    points: f.sph.clone(),
                    style: Style::Line,
                },
                Series {
                    label: "MLS Σ φ_J(x) σ_J".into(),
                    points: f.mls.clone(),
                    style: Style::Line,
                },
                Series {
                    label: "particles".into(),
                    points: f.particles.iter().map(|&x| (x, 0.0)).collect(),
                    style: Style::Points,
                },
            ],
        }],
    };
    let mut written = save(&fig, &out.join("fits"))?;
    let mut csv = String::from("x,sph,mls\n");
    for (s, m) in f.sph.iter().zip(&f.mls) {
        let _ = writeln!(csv, "{},{},{}", s.0, s.1, m.1);
    }
    let path = out.join("data").join("fits.csv");
    write_atomic(&path, csv.as_bytes())?;
    written.push(path);
    let checks = vec![
        Check::at_most(
            "seed (Figure 3): the MLS fit of σ ≡ 1 is exact (max |fit − 1|)",
            f.mls.iter().map(|p| (p.1 - 1.0).abs()).fold(0.0, f64::max),
            1e-12,
        ),
        Check::at_most(
            "seed (Figure 3): the SPH fit of σ ≡ 1 falls off at the ends and the void (min fit)",
            f.sph.iter().map(|p| p.1).fold(f64::INFINITY, f64::min),
            0.9,
        ),
    ];
    Ok(Outcome { written, checks })
}

/// The gas balloon released into vacuum, SPH against MLS.
pub fn balloon_study(out: &Path, quick: bool) -> Result<Outcome, CliError> {
    let t_end = studies()?.balloon.t_end;
    let t_end = if quick { t_end.min(5.0) } else { t_end };
    let runs = [ShapeScheme::Sph, ShapeScheme::Mls]
        .map(|sch| balloon(sch, t_end).map_err(failed))
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    let fig = LinesFigure {
        name: "balloon".into(),
        title: "gas balloon (disc at uniform pressure s = −0.5) released into vacuum".into(),
        panels: vec![
            Panel {
                caption: "rms radius".into(),
                legend: SeriesLabelPosition::UpperLeft,
                x_desc: "t [h/c]".into(),
                y_desc: "r_rms(t) / r_rms(0)".into(),
                log_x: false,
                log_y: false,
                series: runs
                    .iter()
                    .map(|r| Series {
                        label: r.scheme.to_string(),
                        points: r.radius.clone(),
                        style: Style::Line,
                    })
                    .collect(),
            },
            Panel {
                caption: format!("particles at t = {t_end}"),
                legend: SeriesLabelPosition::UpperLeft,
                x_desc: "x / h".into(),
                y_desc: "y / h".into(),
                log_x: false,
                log_y: false,
                series: runs
                    .iter()
                    .map(|r| Series {
                        label: r.scheme.to_string(),
                        points: r.final_positions.iter().map(|p| (p[0], p[1])).collect(),
                        style: Style::Points,
                    })
                    .collect(),
            },
        ],
    };
    let mut written = save(&fig, &out.join("balloon"))?;
    let mut md = String::from(
        "# Gas balloon\n\nGenerated by `sphstab reproduce`: a disc of radius 8Δx (Δx = 0.8h) at \
         uniform pressure (s = −0.5, continuity density), at rest in vacuum.\n\n\
         | scheme | particles | surface particles | max |a| surface, t = 0 | min outward a, t = 0 | max |a| interior, t = 0 | r_rms(20)/r_rms(0) |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for r in &runs {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.3e} | {:.3e} | {:.3e} | {:.6} |",
            r.scheme,
            r.particles,
            r.surface,
            r.surface_acceleration,
            r.min_outward_acceleration,
            r.interior_acceleration,
            r.radius.last().map_or(1.0, |p| p.1)
        );
    }
    let path = out.join("balloon.md");
    write_atomic(&path, md.as_bytes())?;
    written.push(path);
    let (sph, mls) = (&runs[0], &runs[1]);
    let growth = |r: &crate::seed::balloon::Balloon| r.radius.last().map_or(1.0, |p| p.1);
    let checks = vec![
        Check::at_most(
            "seed: MLS reproduces the uniform stress, no particle of the balloon accelerates at t = 0 (max |a|)",
            mls.surface_acceleration.max(mls.interior_acceleration),
            1e-12,
        ),
        Check::holds(
            "seed: under SPH every surface particle accelerates outward at t = 0",
            "min outward a > 0",
            format!("{:.3e}", sph.min_outward_acceleration),
            sph.min_outward_acceleration > 0.0,
        ),
        Check::at_least(
            format!("seed: the SPH balloon expands (r_rms({t_end}) / r_rms(0))"),
            growth(sph),
            1.2,
        ),
        Check::at_most(
            format!("seed: the MLS balloon stays put (|r_rms({t_end}) / r_rms(0) − 1|)"),
            (growth(mls) - 1.0).abs(),
            1e-9,
        ),
    ];
    Ok(Outcome { written, checks })
}

/// The three-particle line in tension and compression.
pub fn three_particles_study(out: &Path, _quick: bool) -> Result<Outcome, CliError> {
    let st = studies()?.three_particles;
    let s0 = st.stress.abs();
    // (scheme, stress, label, whether the seed says the middle particle joins a neighbour)
    let cases = [
        (ShapeScheme::Sph, s0, "sph, tension", true),
        (ShapeScheme::Sph, -s0, "sph, compression", false),
        (ShapeScheme::Mls, s0, "mls, tension", false),
        (
            ShapeScheme::SymmetrisedMls,
            s0,
            "symmetrised-mls, tension",
            true,
        ),
    ];
    let mut checks = Vec::new();
    let mut series = Vec::new();
    let mut md = String::from(
        "# Three particles in a line\n\nGenerated by `sphstab reproduce`: particles at −h, 0, h \
         (cubic spline), outer two fixed, constant stress σ0, the middle one displaced by \
         0.01h at rest.\n\n| case | final x / h | time [h/c] | joined a neighbour |\n|---|---|---|---|\n",
    );
    for (scheme, sigma, label, joins) in cases {
        let path = three_particles(scheme, sigma, st.t_end).map_err(failed)?;
        let (t, x) = *path.last().expect("the start is recorded");
        let joined = 1.0 - x.abs() < 0.1;
        let _ = writeln!(
            md,
            "| {label} | {x:.4} | {t:.2} | {} |",
            if joined { "yes" } else { "no" }
        );
        checks.push(Check::holds(
            format!(
                "seed: three particles, {label}: the middle one {}",
                if joins {
                    "joins a neighbour"
                } else {
                    "stays near the middle"
                }
            ),
            if joins {
                "|x| > 0.9 h"
            } else {
                "|x| ≤ 0.9 h"
            },
            format!("x = {x:.4} h at t = {t:.2}"),
            joined == joins,
        ));
        series.push(Series {
            label: label.into(),
            points: path,
            style: Style::Line,
        });
    }
    let fig = LinesFigure {
        name: "three_particles".into(),
        title: "three particles in a line, the middle one displaced by 0.01h".into(),
        panels: vec![Panel {
            caption: "position of the middle particle (neighbours at ±1)".into(),
            legend: SeriesLabelPosition::UpperLeft,
            x_desc: "t [h/c]".into(),
            y_desc: "x / h".into(),
            log_x: false,
            log_y: false,
            series,
        }],
    };
    let mut written = save(&fig, &out.join("three_particles"))?;
    let p = out.join("three_particles.md");
    write_atomic(&p, md.as_bytes())?;
    written.push(p);
    Ok(Outcome { written, checks })
}

/// Growth-rate maps of the four schemes on the chain (cubic spline), from the linearisation.
pub fn scheme_maps_study(out: &Path, quick: bool) -> Result<Outcome, CliError> {
    let mut st = studies()?.map_schemes;
    if quick {
        st.spacing.2 = st.spacing.2.div_ceil(4);
        st.stress.2 = st.stress.2.div_ceil(4) | 1;
        st.k_samples = st.k_samples.min(16);
    }
    let sweep = |(from, to, n): (f64, f64, usize)| super::args::Sweep { from, to, n }.values();
    let (spacings, stresses) = (sweep(st.spacing), sweep(st.stress));
    let cells = scheme_growth_map(
        KernelName::CubicSpline,
        &ShapeScheme::ALL,
        &spacings,
        &stresses,
        st.k_samples,
    )
    .map_err(failed)?;
    let spec = MapSpec {
        kernels: vec![KernelName::CubicSpline; ShapeScheme::ALL.len()],
        lattice: LatticeName::Chain,
        spacings,
        stresses,
        k_samples: st.k_samples,
        branch: Branch::All,
    };
    let titles = ShapeScheme::ALL
        .iter()
        .map(|s| format!("cubic spline, {s}"))
        .collect();
    let mut written = save(
        &MapFigure::new(&spec, &cells).with_titles(titles),
        &out.join("map_schemes"),
    )?;
    let mut csv = String::from("scheme,spacing,stress,growth_rate,omega2_min,k\n");
    let per = spec.spacings.len() * spec.stresses.len();
    for (i, c) in cells.iter().enumerate() {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{}",
            ShapeScheme::ALL[i / per],
            c.spacing,
            c.stress,
            c.growth_rate,
            c.omega2_min,
            c.k[0]
        );
    }
    let path = out.join("data").join("map_schemes.csv");
    write_atomic(&path, csv.as_bytes())?;
    written.push(path);
    let of = |sch: ShapeScheme| {
        let i = ShapeScheme::ALL
            .iter()
            .position(|&x| x == sch)
            .expect("listed");
        &cells[i * per..(i + 1) * per]
    };
    let tension_unstable = |sch: ShapeScheme| {
        let t: Vec<_> = of(sch).iter().filter(|c| c.stress > 0.0).collect();
        (t.iter().filter(|c| c.growth_rate > 1e-6).count(), t.len())
    };
    // MLS's ω² are zero to round-off (~1e-13 of the Jacobian's terms), so γ = √|ω²| ≤ 1e-6.
    let mut checks = vec![Check::at_most(
        "seed: MLS has no tensile instability (max γ over the whole map, chain)",
        of(ShapeScheme::Mls)
            .iter()
            .map(|c| c.growth_rate)
            .fold(0.0, f64::max),
        1e-6,
    )];
    for sch in [ShapeScheme::Sph, ShapeScheme::SymmetrisedMls] {
        let (bad, all) = tension_unstable(sch);
        checks.push(Check::holds(
            format!(
                "seed: {sch} has the tensile instability (chain, cells in tension with γ > 1e-6)"
            ),
            "some unstable",
            format!("{bad} of {all}"),
            bad > 0,
        ));
    }
    Ok(Outcome { written, checks })
}

#[derive(Serialize)]
struct ChainReport {
    critical_spacing_ratio: Option<f64>,
    inflection_closed_form: Option<f64>,
    runs: Vec<ChainRow>,
}

#[derive(Serialize)]
struct ChainRow {
    spacing: f64,
    predicted_growth_rate: f64,
    measured_growth_rate: f64,
    closest_pair: f64,
}

/// The Lennard-Jones chain: the analysis' onset and the solver's growth and clumping.
pub fn lj_chain_study(out: &Path, quick: bool) -> Result<Outcome, CliError> {
    let pot = Potential::new(PotentialName::LennardJones);
    let critical = critical_spacing(pot).map_err(failed)?;
    let mut spacings = studies()?.lj_chain.spacings;
    if quick {
        spacings.retain(|&a| a == 1.1 || a == 1.15);
    }
    let runs = spacings
        .iter()
        .map(|&a| lj_chain(pot, a).map_err(failed))
        .collect::<Result<Vec<_>, _>>()?;
    let (lo, hi) = spacings
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let fine: Vec<(f64, f64)> = (0..=150)
        .map(|i| lo + (hi - lo) * f64::from(i) / 150.0)
        .map(|a| {
            let d2 = pot.d2v(a);
            (a, (-4.0 * d2).max(0.0).sqrt())
        })
        .collect();
    let fig = LinesFigure {
        name: "lj_chain".into(),
        title: format!(
            "Lennard-Jones chain: clumping past the inflection a = {:.6}",
            critical.unwrap_or(f64::NAN)
        ),
        panels: vec![
            Panel {
                caption: "growth rate of the zone-boundary mode".into(),
                legend: SeriesLabelPosition::UpperLeft,
                x_desc: "spacing / equilibrium spacing".into(),
                y_desc: "γ".into(),
                log_x: false,
                log_y: false,
                series: vec![
                    Series {
                        label: "analysis √(−4V''(a))".into(),
                        points: fine,
                        style: Style::Line,
                    },
                    Series {
                        label: "solver".into(),
                        points: runs
                            .iter()
                            .map(|r| (r.spacing, r.measured_growth_rate))
                            .collect(),
                        style: Style::Points,
                    },
                ],
            },
            Panel {
                caption: "closest pair over t ≤ 40".into(),
                legend: SeriesLabelPosition::UpperRight,
                x_desc: "spacing / equilibrium spacing".into(),
                y_desc: "min r / a".into(),
                log_x: false,
                log_y: false,
                series: vec![Series {
                    label: "solver".into(),
                    points: runs.iter().map(|r| (r.spacing, r.closest_pair)).collect(),
                    style: Style::LineAndPoints,
                }],
            },
        ],
    };
    let mut written = save(&fig, &out.join("lj_chain"))?;
    let report = ChainReport {
        critical_spacing_ratio: critical,
        inflection_closed_form: pot.inflection(),
        runs: runs
            .iter()
            .map(|r| ChainRow {
                spacing: r.spacing,
                predicted_growth_rate: r.predicted_growth_rate,
                measured_growth_rate: r.measured_growth_rate,
                closest_pair: r.closest_pair,
            })
            .collect(),
    };
    let path = out.join("lj_chain.json");
    write_atomic(&path, (to_json(&report) + "\n").as_bytes())?;
    written.push(path);
    let mut checks = vec![Check::relative(
        "Lennard-Jones chain: critical spacing = the inflection (13/7)^(1/6), found by the linearisation",
        (13.0f64 / 7.0).powf(1.0 / 6.0),
        critical.unwrap_or(f64::NAN),
        1e-12,
    )];
    for r in &runs {
        checks.push(if r.predicted_growth_rate > 0.0 {
            Check::relative(
                format!(
                    "Lennard-Jones chain at a = {}: measured growth = predicted",
                    r.spacing
                ),
                r.predicted_growth_rate,
                r.measured_growth_rate,
                1e-3,
            )
        } else {
            Check::at_most(
                format!(
                    "Lennard-Jones chain at a = {}: stable, stays uniform (1 − min r/a)",
                    r.spacing
                ),
                1.0 - r.closest_pair,
                1e-6,
            )
        });
    }
    Ok(Outcome { written, checks })
}

/// Modes of free square bodies in tension: the fastest (boundary) modes, the fastest bulk
/// mode against the periodic lattice's rate, and the mode shapes of the largest body.
pub fn free_body_modes_study(out: &Path, quick: bool) -> Result<Outcome, CliError> {
    use crate::kernel::Kernel;
    use crate::lattice::Lattice;
    use crate::plot::modes::{ModePanel, ModesFigure};
    use crate::solver::scene::Scene;
    use crate::solver::simulation::links_of;
    use crate::stability::configuration::{dynamical_matrix, modes};
    use crate::stability::linearised::{LinearisedDispersion, SchemeChoice};
    use crate::stability::regions::regions;
    use crate::stability::sparse_modes::{Certificate, SPARSE_TOLERANCE, sparse_modes};
    let mut st = studies()?.free_body_modes;
    if quick {
        st.sides.retain(|&n| n <= 20);
    }
    let kernel = Kernel::new(KernelName::CubicSpline, 2).expect("2D");
    let mut checks = Vec::new();
    let mut ratios = Vec::new();
    let lin = LinearisedDispersion::continuum(
        &kernel,
        &Lattice::new(LatticeName::Square),
        1.0,
        st.stress,
        SchemeChoice::default(),
    )
    .map_err(failed)?;
    let lattice_rate = lin.growth_rate(
        &lin.omega2(&[std::f64::consts::PI, 0.0, 0.0])
            .map_err(failed)?,
    );
    let mut md = format!(
        "# Modes of free square bodies\n\nGenerated by `sphstab reproduce` from {STUDIES} \
         (`sphstab modes SCENE`): cubic spline, h = Δx, s = {}, free boundaries. Boundary \
         particles have fewer than 90 % of the most neighbours. The periodic lattice's rate is \
         {lattice_rate:.6}.\n\n| side | particles | fastest γ | its share on the boundary | \
         fastest bulk γ (share < 0.3) | bulk / lattice |\n|---|---|---|---|---|---|\n",
        st.stress
    );
    let mut written = Vec::new();
    for (n, &side) in st.sides.iter().enumerate() {
        let text = format!(
            "kernel = \"cubic-spline\"\n[lattice]\nname = \"square\"\ndx = 1.0\nh_over_dx = 1.0\n\n\
             [[body]]\nshape = \"box\"\nlo = [0.0, 0.0]\nhi = [{side}.0, {side}.0]\n\n\
             [material]\nsound_speed = 1.0\nstress = {}\n\n[time]\ndt = 0.02\nend = 1.0\n",
            st.stress
        );
        let scene = Scene::parse(&text, STUDIES).map_err(failed)?;
        let sim = scene.start().map_err(failed)?.sim;
        let p = &sim.particles;
        let links = links_of(p, &sim.neighbours());
        let inter = sim.model.interaction();
        let a = dynamical_matrix(&inter, 2, &p.x, &p.m, &links).map_err(failed)?;
        let sites = regions(&p.x, &links);
        let m = modes(&a, 2, &p.m, &sites, 2 * p.len()).map_err(failed)?;
        // The sparse path (what `modes` takes above the dense limit) on the same body.
        let (sparse, eigen) =
            sparse_modes(&inter, p.cloud(&links), &sites, 6, &|_, _| {}).map_err(failed)?;
        let worst = sparse
            .omega2
            .iter()
            .zip(&m.omega2)
            .fold(0.0f64, |w, (s, d)| w.max((s - d).abs()));
        checks.push(Check::at_most(
            format!(
                "free {side} × {side} body: the sparse path's 6 lowest ω² are the dense \
                 path's (largest difference / ‖S‖, bound: its residual tolerance)"
            ),
            worst / eigen.norm_bound,
            SPARSE_TOLERANCE,
        ));
        // Its certificate against the dense spectrum: the LDLᵀ inertia's count below the cut
        // is the number of the dense path's ω² there (NaN, failing, if it gave no count).
        let miscount = match eigen.certificate {
            Certificate::Proven { cut, below, .. } => {
                (below as f64 - m.omega2.iter().filter(|&&w| w < cut).count() as f64).abs()
            }
            Certificate::Unavailable { .. } => f64::NAN,
        };
        checks.push(Check::at_most(
            format!(
                "free {side} × {side} body: the sparse path's inertia certificate counts the \
                 dense path's ω² below its cut (miscount)"
            ),
            miscount,
            0.0,
        ));
        let bulk = m.modes.iter().find(|x| x.boundary_fraction < 0.3);
        checks.push(Check::at_least(
            format!("free {side} × {side} body in tension: the fastest mode sits on the boundary (its share)"),
            m.modes[0].boundary_fraction,
            0.9,
        ));
        ratios.push(bulk.map_or(f64::NAN, |b| b.growth_rate / lattice_rate));
        let _ = writeln!(
            md,
            "| {side} | {} | {:.6} | {:.3} | {} | {} |",
            p.len(),
            m.modes[0].growth_rate,
            m.modes[0].boundary_fraction,
            bulk.map_or("-".into(), |b| format!("{:.6}", b.growth_rate)),
            bulk.map_or("-".into(), |b| format!(
                "{:.4}",
                b.growth_rate / lattice_rate
            ))
        );
        if n + 1 == st.sides.len() {
            let mut panels: Vec<ModePanel> = m
                .modes
                .iter()
                .take(2)
                .map(|x| ModePanel {
                    caption: format!(
                        "boundary mode: γ = {:.4}, {:.0} % on the boundary",
                        x.growth_rate,
                        100.0 * x.boundary_fraction
                    ),
                    shape: x.shape.clone(),
                })
                .collect();
            if let Some(b) = bulk {
                panels.push(ModePanel {
                    caption: format!(
                        "bulk mode: γ = {:.4} ({:.3} of the lattice's)",
                        b.growth_rate,
                        b.growth_rate / lattice_rate
                    ),
                    shape: b.shape.clone(),
                });
            }
            let fig = ModesFigure {
                positions: &p.x,
                dim: 2,
                panels,
            };
            written.extend(save(&fig, &out.join("modes_free_body"))?);
        }
    }
    let path = out.join("modes_free_body.md");
    write_atomic(&path, md.as_bytes())?;
    written.push(path);
    let last = ratios.last().copied().unwrap_or(f64::NAN);
    checks.push(Check::holds(
        "free bodies: the bulk mode's rate approaches the lattice's as the body grows",
        "rising, ≥ 0.95 at the largest side",
        ratios
            .iter()
            .map(|r| format!("{r:.4}"))
            .collect::<Vec<_>>()
            .join(" → "),
        ratios.windows(2).all(|w| w[1] > w[0]) && last >= 0.95,
    ));
    Ok(Outcome { written, checks })
}
