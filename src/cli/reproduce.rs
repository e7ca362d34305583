//! `sphstab reproduce`: the main job, regenerating every figure and report of the toolkit.

use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use super::kernels::{summaries, table};
use super::report::{Check, Outcome};
use super::{CliError, reproduce_seed, to_json};
use crate::confirm::{BlockAnalysis, ConfirmResult, ConfirmSpec, confirm, sweep_stress};
use crate::io::{ensure_dir, write_atomic};
use crate::kernel::{Kernel, KernelName};
use crate::lattice::Lattice;
use crate::lattice::LatticeName;
use crate::plot::confirm::{ConfirmFigure, SweepPanel};
use crate::plot::onset::OnsetFigure;
use crate::plot::rings::RingsFigure;
use crate::plot::{kernels::KernelFigure, map::MapFigure, pairing::PairingFigure, save};
use crate::rings::{FRACTURE_DISTANCE, RingsPlan, run_rings};
use crate::scheme::DensityForm;
use crate::stability::dispersion::LatticeDispersion;
use crate::stability::eigen::{Branch, growth_rate};
use crate::stability::leapfrog::amplification_moduli;
use crate::stability::map::{MapCell, MapSpec};
use crate::stability::onset::{OnsetIntervals, critical_stress, onset_intervals};
use crate::stability::pairing::pairing_chart;

/// Regenerate every figure and report of the toolkit (the main job).
///
/// Writes into DIR: kernels.png/.svg and kernel_table.md/.json (every kernel's constants);
/// map_chain, map_square and map_square_longitudinal .png/.svg (growth-rate maps of every
/// kernel, with the CSVs under DIR/data/); pairing.png/.svg and pairing.csv (longitudinal growth
/// under pressure against h/Δx on sc, bcc, fcc); onset.md/.json (the exact chain onset
/// intervals) and onset_curves.png/.svg (critical stresses); leapfrog.md (amplification and
/// its Δt → 0 limit); confirm.md/.json/.png (growth rates and onsets, analysis against the
/// solver, fluid and 1D elastic bar); rings.md/.png (the colliding rubber rings with and
/// without artificial stress); the seed's sections 3–5: momentum.md/.json/.png (momentum drift
/// and Newton's-third-law defect of the four schemes against jitter), fits.png and
/// data/fits.csv (the seed's Figure 3), balloon.md/.png (the gas balloon, SPH against MLS),
/// three_particles.md/.png, map_schemes.png and data/map_schemes.csv (growth-rate maps of
/// the four schemes, linearised), lj_chain.json/.png (the Lennard-Jones chain's onset, analysis
/// against the solver); modes_free_body.md/.png (the modes of free bodies in tension: boundary
/// modes and the bulk rate); the work-precision studies of `sphstab cost` (cost.md, cost_*.png,
/// data/cost_*.csv). Then the verification table, the time per study and the machine go to
/// --report; the exit code is non-zero if any row fails. Every file is written atomically.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output directory for figures and reports.
    #[arg(long, value_name = "DIR", default_value = "figures")]
    pub out: PathBuf,
    /// The verification report (claim, predicted, measured, tolerance, PASS/FAIL).
    #[arg(long, value_name = "FILE.md", default_value = "analysis/REPORT.md")]
    pub report: PathBuf,
    /// Smaller sizes of every study (coarser maps, fewer runs, the rings at twice the step and
    /// only until the plain rings have clumped): the same checks in about a minute.
    #[arg(long)]
    pub quick: bool,
}

/// A study: writes its figures and reports into the output directory (smaller sizes when
/// `quick`) and checks its claims.
type Study = fn(&Path, bool) -> Result<Outcome, CliError>;

/// Every study, in the order of the report.
const STUDIES: [(&str, Study); 17] = [
    ("kernels", kernel_study),
    ("chain map", chain_map),
    ("square map", square_map),
    ("square map, longitudinal branch", square_map_longitudinal),
    ("pairing chart", pairing_study),
    ("chain onset", onset_study),
    ("leapfrog", leapfrog_study),
    ("confirmation", confirm_study),
    ("colliding rings", rings_study),
    ("scheme momentum", reproduce_seed::momentum_study),
    ("MLS and SPH fits", reproduce_seed::fits_study),
    ("gas balloon", reproduce_seed::balloon_study),
    ("three particles", reproduce_seed::three_particles_study),
    ("scheme maps", reproduce_seed::scheme_maps_study),
    ("Lennard-Jones chain", reproduce_seed::lj_chain_study),
    ("free-body modes", reproduce_seed::free_body_modes_study),
    ("cost", cost_study),
];

/// Runs `sphstab reproduce`: every study, then the report; fails if any check fails.
pub fn run(a: &Args) -> Result<(), CliError> {
    ensure_dir(&a.out)?;
    ensure_dir(&a.out.join("data"))?;
    let start = Instant::now();
    let mut rows = Vec::new();
    let mut timings = Vec::new();
    for (name, study) in STUDIES {
        let t = Instant::now();
        let outcome = study(&a.out, a.quick)?;
        let seconds = t.elapsed().as_secs_f64();
        let failed = outcome.checks.iter().filter(|c| !c.pass).count();
        eprintln!(
            "{name}: {seconds:.2} s, {} checks{}",
            outcome.checks.len(),
            if failed > 0 {
                format!(", {failed} FAILED")
            } else {
                String::new()
            }
        );
        for p in &outcome.written {
            eprintln!("  wrote {}", p.display());
        }
        rows.extend(outcome.checks.into_iter().map(|c| (name.to_string(), c)));
        timings.push((name, seconds, outcome.written));
    }
    let failed = rows.iter().filter(|(_, c)| !c.pass).count();
    let md = super::report::document(
        &rows,
        &timings,
        &a.out,
        &a.report,
        a.quick,
        start.elapsed().as_secs_f64(),
    );
    if let Some(dir) = a.report.parent().filter(|d| !d.as_os_str().is_empty()) {
        ensure_dir(dir)?;
    }
    write_atomic(&a.report, md.as_bytes())?;
    eprintln!(
        "{} of {} checks pass; report {}",
        rows.len() - failed,
        rows.len(),
        a.report.display()
    );
    if failed > 0 {
        return Err(CliError::Failed(format!(
            "{failed} of {} verification rows FAIL: see {}",
            rows.len(),
            a.report.display()
        )));
    }
    Ok(())
}

/// The work-precision studies (`sphstab cost`).
fn cost_study(out: &Path, quick: bool) -> Result<Outcome, CliError> {
    super::cost::study(out, quick)
}

fn kernel_study(out: &Path, _quick: bool) -> Result<Outcome, CliError> {
    let mut written = save(&KernelFigure::one_d(), &out.join("kernels"))?;
    let rows = summaries(&[1, 2, 3]);
    let md = out.join("kernel_table.md");
    write_atomic(
        &md,
        format!(
            "# Kernels (h = 1)\n\nGenerated by `sphstab reproduce`.\n\n{}",
            table(&rows)
        )
        .as_bytes(),
    )?;
    let json = out.join("kernel_table.json");
    write_atomic(&json, (to_json(&rows) + "\n").as_bytes())?;
    written.extend([md, json]);
    Ok(Outcome {
        written,
        checks: normalisation_checks(),
    })
}

/// `∫ W dV` of every kernel in 1D/2D/3D by composite Simpson on `[0, R]` with 6000
/// intervals, whose nodes fall on every breakpoint (multiples of h/2): exact for the cubic
/// pieces, ~1e-14 for the quintic ones. The compact kernels integrate to 1; the Gaussian,
/// normalised untruncated, to 1 minus its tail beyond 3h: erfc(3) in 1D, e⁻⁹ in 2D,
/// erfc(3) + 6e⁻⁹/√π in 3D (erfc(3) = 2.209049699858544e-5, Abramowitz & Stegun table 7.1).
fn normalisation_checks() -> Vec<Check> {
    const ERFC_3: f64 = 2.209049699858544e-5;
    let e9 = (-9.0f64).exp();
    let integral = |k: &Kernel| {
        let (d, r) = (k.dim() as i32, k.support());
        let sphere = [2.0, std::f64::consts::TAU, 2.0 * std::f64::consts::TAU][d as usize - 1];
        let n = 6000;
        let step = r / n as f64;
        let f = |q: f64| k.w(q) * sphere * q.powi(d - 1);
        let inner: f64 = (1..n)
            .map(|i| f(i as f64 * step) * if i % 2 == 1 { 4.0 } else { 2.0 })
            .sum();
        // The truncated Gaussian jumps to 0 at R: its end value is the left limit.
        (f(0.0) + inner + f(r * (1.0 - f64::EPSILON))) * step / 3.0
    };
    let mut checks = Vec::new();
    for dim in 1..=3 {
        let worst = KernelName::ALL
            .iter()
            .filter(|&&n| n != KernelName::Gaussian)
            .map(|&n| (integral(&Kernel::new(n, dim).expect("1..=3")) - 1.0).abs())
            .fold(0.0, f64::max);
        checks.push(Check::at_most(
            format!("every compact kernel integrates to 1 in {dim}D (max |∫W dV − 1|)"),
            worst,
            1e-12,
        ));
        let tail = [ERFC_3, e9, ERFC_3 + 6.0 * e9 / std::f64::consts::PI.sqrt()][dim - 1];
        checks.push(Check::absolute(
            format!("the Gaussian truncated at 3h integrates to 1 − its tail in {dim}D"),
            1.0 - tail,
            integral(&Kernel::new(KernelName::Gaussian, dim).expect("1..=3")),
            1e-12,
        ));
    }
    checks
}

fn sweep(from: f64, to: f64, n: usize) -> Vec<f64> {
    super::args::Sweep { from, to, n }.values()
}

/// `full` points, or about a quarter of them (at least 5) when `quick`.
fn points(full: usize, quick: bool) -> usize {
    if quick { (full / 4).max(5) | 1 } else { full }
}

/// A map study: the map, its CSV under data/, its figure, and the map's checks; returns the
/// cells too.
fn map_study(out: &Path, name: &str, spec: &MapSpec) -> Result<(Outcome, Vec<MapCell>), CliError> {
    let cells = super::map::compute(spec)?;
    let csv = out.join("data").join(format!("{name}.csv"));
    write_atomic(&csv, super::map::csv(spec, &cells).as_bytes())?;
    let mut written = save(&MapFigure::new(spec, &cells), &out.join(name))?;
    written.push(csv);
    let checks = vec![zero_stress_check(spec.lattice, &cells)];
    Ok((Outcome { written, checks }, cells))
}

/// At zero stress `D(k) = M₁ = (m/ρ0)² g gᵀ` is positive semi-definite: no cell grows beyond
/// round-off (`|ω²| ≲ 1e-13 |D|` on a zero eigenvalue, so `γ = √|ω²| ≤ 1e-6`).
fn zero_stress_check(lattice: LatticeName, cells: &[MapCell]) -> Check {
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

fn chain_map(out: &Path, quick: bool) -> Result<Outcome, CliError> {
    let spec = MapSpec {
        kernels: KernelName::ALL.to_vec(),
        lattice: LatticeName::Chain,
        spacings: sweep(0.2, 2.6, points(241, quick)),
        stresses: sweep(-0.5, 0.5, points(201, quick)),
        k_samples: 256,
        branch: Branch::All,
    };
    let (mut outcome, cells) = map_study(out, "map_chain", &spec)?;
    outcome.checks.push(nearest_neighbour_criterion(&cells));
    Ok(outcome)
}

/// The seed's criterion where it is exact: with only nearest neighbours in the support
/// (support/2 ≤ q < support), where every kernel has `W''(q) > 0`, the chain is unstable
/// exactly when `σ W''(Δx) > 0`, i.e. in tension.
fn nearest_neighbour_criterion(cells: &[MapCell]) -> Check {
    let supports: Vec<(KernelName, f64)> = KernelName::ALL
        .iter()
        .map(|&k| (k, Kernel::new(k, 1).expect("1D").support()))
        .collect();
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

fn square_spec(branch: Branch, quick: bool) -> MapSpec {
    MapSpec {
        kernels: KernelName::ALL.to_vec(),
        lattice: LatticeName::Square,
        spacings: sweep(0.4, 1.6, points(61, quick)),
        stresses: sweep(-0.3, 0.3, points(61, quick)),
        k_samples: 24,
        branch,
    }
}

fn square_map(out: &Path, quick: bool) -> Result<Outcome, CliError> {
    Ok(map_study(out, "map_square", &square_spec(Branch::All, quick))?.0)
}

/// The pairing branch alone: without the transverse zone-boundary modes of a perfect lattice
/// under pressure, B-splines pair under compression at small spacings and Wendland kernels not.
fn square_map_longitudinal(out: &Path, quick: bool) -> Result<Outcome, CliError> {
    Ok(map_study(
        out,
        "map_square_longitudinal",
        &square_spec(Branch::Longitudinal, quick),
    )?
    .0)
}

/// The pressure of the pairing chart: s = −1 is an isothermal gas, p = c²ρ.
const PAIRING_STRESS: f64 = -1.0;

fn pairing_study(out: &Path, quick: bool) -> Result<Outcome, CliError> {
    let ratios = sweep(1.0, 3.0, points(41, quick));
    let pts = pairing_chart(&KernelName::ALL, &ratios, PAIRING_STRESS)
        .map_err(|e| CliError::BadInput(e.to_string()))?;
    let mut csv = String::from("lattice,kernel,h_over_dx,growth_rate\n");
    for p in &pts {
        csv += &format!(
            "{},{},{},{}\n",
            p.lattice, p.kernel, p.h_over_dx, p.growth_rate
        );
    }
    let path = out.join("pairing.csv");
    write_atomic(&path, csv.as_bytes())?;
    let mut written = save(
        &PairingFigure::new(&pts, PAIRING_STRESS),
        &out.join("pairing"),
    )?;
    written.push(path);
    // Dehnen & Aly (2012): Wendland C4/C6 do not pair at any neighbour number, B-splines
    // and the Gaussian do once h/Δx is large.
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
    let checks = vec![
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
    ];
    Ok(Outcome { written, checks })
}

#[derive(Serialize)]
struct OnsetRow {
    kernel: String,
    range: [f64; 2],
    tension: Vec<String>,
    compression: Vec<String>,
}

fn onset_study(out: &Path, quick: bool) -> Result<Outcome, CliError> {
    // The exact intervals of every piecewise-polynomial kernel on (1/4, support), once, the
    // kernels in parallel.
    let intervals: Vec<(KernelName, Kernel, OnsetIntervals)> = KernelName::ALL
        .par_iter()
        .filter(|&&k| k != KernelName::Gaussian)
        .map(|&name| {
            let k = Kernel::new(name, 1).expect("1D");
            let iv = onset_intervals(&k, 0.25, k.support());
            (name, k, iv)
        })
        .collect();
    let rows: Vec<OnsetRow> = intervals
        .iter()
        .map(|(name, k, iv)| {
            let show = |v: &[(crate::poly::RealPoint, crate::poly::RealPoint)]| {
                v.iter().map(|(a, b)| format!("({a}, {b})")).collect()
            };
            OnsetRow {
                kernel: name.to_string(),
                range: [0.25, k.support()],
                tension: show(&iv.tension),
                compression: show(&iv.compression),
            }
        })
        .collect();
    let mut md = String::from(
        "# Chain onset under infinitesimal stress\n\nGenerated by `sphstab reproduce`. Spacings q = Δx/h in (1/4, support) at which an infinitesimal tension or compression destabilises the chain: a mode without pressure restoring force (g(k) = 0: k = π, or a root of g inside the zone) has s·b(k) > 0 (at k = π: s · Σ_{n odd} W''(nq) > 0). Ends are exact polynomial roots in q (shown exactly when rational) or isolated to 1e-15 by exact bisection (shown to 15 digits).\n\n| kernel | tension unstable | compression unstable |\n|---|---|---|\n",
    );
    for r in &rows {
        md += &format!(
            "| {} | {} | {} |\n",
            r.kernel,
            r.tension.join(" ∪ "),
            r.compression.join(" ∪ ")
        );
    }
    let (p_md, p_json) = (out.join("onset.md"), out.join("onset.json"));
    write_atomic(&p_md, md.as_bytes())?;
    write_atomic(&p_json, (to_json(&rows) + "\n").as_bytes())?;
    let curves = intervals
        .par_iter()
        .map(|(name, k, _)| {
            sweep(0.25, k.support(), points(200, quick))
                .iter()
                .map(|&q| critical_stress(k, q))
                .collect::<Result<Vec<_>, _>>()
                .map(|c| (*name, c))
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| CliError::BadInput(e.to_string()))?;
    let mut written = save(&OnsetFigure::new(&curves), &out.join("onset_curves"))?;
    written.extend([p_md, p_json]);
    Ok(Outcome {
        written,
        checks: onset_criterion_checks(&intervals),
    })
}

/// The seed's criterion where it is exact, from the exact onset intervals: for
/// support/2 ≤ q < support only nearest neighbours interact and `W''(q) > 0`, so every such
/// spacing is unstable in tension and none in compression.
fn onset_criterion_checks(intervals: &[(KernelName, Kernel, OnsetIntervals)]) -> Vec<Check> {
    intervals
        .iter()
        .map(|(name, k, iv)| {
            let r = k.support();
            let covered = iv
                .tension
                .iter()
                .any(|(a, b)| a.value() <= 0.5 * r && b.value() >= r);
            let clear = iv.compression.iter().all(|(_, b)| b.value() <= 0.5 * r);
            Check::holds(
                format!("seed: {name} chain unstable in tension, stable in compression, for support/2 ≤ q < support"),
                format!("tension ⊇ [{}, {r})", 0.5 * r),
                format!(
                    "tension {}; compression {}",
                    iv.tension
                        .iter()
                        .map(|(a, b)| format!("({:.4}, {:.4})", a.value(), b.value()))
                        .collect::<Vec<_>>()
                        .join(" ∪ "),
                    if iv.compression.is_empty() {
                        "none".to_string()
                    } else {
                        iv.compression
                            .iter()
                            .map(|(a, b)| format!("({:.4}, {:.4})", a.value(), b.value()))
                            .collect::<Vec<_>>()
                            .join(" ∪ ")
                    }
                ),
                covered && clear,
            )
        })
        .collect()
}

/// The leapfrog on the seed's mode (cubic spline, chain, q = 1, s = 0.1, k = π, ω² = −0.8):
/// ln|λ|/Δt → γ as Δt → 0 with error O(Δt²), and a stable mode's |λ| = 1 up to ωΔt = 2.
fn leapfrog_study(out: &Path, _quick: bool) -> Result<Outcome, CliError> {
    let k = Kernel::new(KernelName::CubicSpline, 1).expect("1D");
    let disp = LatticeDispersion::new(&k, &Lattice::new(LatticeName::Chain), 1.0)
        .map_err(|e| CliError::BadInput(e.to_string()))?;
    let modal = disp.modal(&[std::f64::consts::PI, 0.0, 0.0]);
    let bad = |e: crate::stability::dispersion::StabilityError| CliError::BadInput(e.to_string());
    let unstable = modal.at_stress(0.1);
    let gamma = growth_rate(unstable[0][0]);
    let mut md = format!(
        "# Leapfrog (kick-drift-kick) amplification\n\nGenerated by `sphstab reproduce`. Cubic spline, chain, q = 1, k = π.\n\n## Growing mode, s = 0.1: ω² = {:.12}, γ = {gamma:.12} c/h\n\n| Δt | growth per step, max abs(λ) | ln(abs λ)/Δt | error vs γ | error ratio |\n|---|---|---|---|---|\n",
        unstable[0][0]
    );
    // Closed forms (independent of the eigen-solve): |λ| = |x| + √(x² − 1) for |x| ≥ 1 and
    // 1 otherwise, with x = 1 − ω²Δt²/2; the rate's error is γ³Δt²/24 + O(γ⁵Δt⁴).
    let modulus = |x: f64| {
        if x.abs() >= 1.0 {
            x.abs() + (x * x - 1.0).sqrt()
        } else {
            1.0
        }
    };
    let mut last: Option<f64> = None;
    let mut worst_lambda = 0.0f64;
    let mut finest = (0.0, 0.0);
    for dt in [0.4, 0.2, 0.1, 0.05, 0.025, 0.0125] {
        let lam = amplification_moduli(&unstable, 1, dt).map_err(bad)?[0];
        let rate = lam.ln() / dt;
        let err = (rate - gamma).abs();
        let ratio = last.map_or("".to_string(), |l| format!("{:.3}", l / err));
        md += &format!("| {dt} | {lam:.12} | {rate:.12} | {err:.3e} | {ratio} |\n");
        last = Some(err);
        let exact = modulus(1.0 + 0.5 * gamma * gamma * dt * dt);
        worst_lambda = worst_lambda.max((lam - exact).abs() / exact);
        finest = (dt, err);
    }
    let stable = modal.at_stress(-0.1);
    let omega = stable[0][0].sqrt();
    md += &format!(
        "\n## Stable mode, s = −0.1: ω = {omega:.12} c/h, stable step limit 2/ω = {:.12} h/c\n\n| ωΔt | max abs(λ) |\n|---|---|\n",
        2.0 / omega
    );
    let mut worst_stable = 0.0f64;
    for wdt in [0.5, 1.0, 1.5, 1.9, 1.99, 2.01, 2.1, 2.5] {
        let lam = amplification_moduli(&stable, 1, wdt / omega).map_err(bad)?[0];
        md += &format!("| {wdt} | {lam:.15} |\n");
        let exact = modulus(1.0 - 0.5 * wdt * wdt);
        worst_stable = worst_stable.max((lam - exact).abs() / exact);
    }
    let p = out.join("leapfrog.md");
    write_atomic(&p, md.as_bytes())?;
    let (dt, err) = finest;
    let checks = vec![
        Check::at_most(
            "leapfrog |λ| of the growing mode equals x + √(x² − 1), x = 1 + γ²Δt²/2 (max relative difference, 6 steps)",
            worst_lambda,
            1e-12,
        ),
        Check::relative(
            format!("leapfrog rate error ln|λ|/Δt − γ is γ³Δt²/24 at Δt = {dt}"),
            gamma.powi(3) * dt * dt / 24.0,
            err,
            1e-3,
        ),
        Check::at_most(
            "leapfrog |λ| = 1 for ωΔt < 2 and |x| + √(x² − 1) beyond (max relative difference, 8 steps)",
            worst_stable,
            1e-12,
        ),
    ];
    Ok(Outcome {
        written: vec![p],
        checks,
    })
}

/// Predicted against measured growth (chain and square, three kernels), its Δt dependence,
/// and onset sweeps on the chain.
fn confirm_study(out: &Path, quick: bool) -> Result<Outcome, CliError> {
    let bad = |e: crate::confirm::ConfirmError| CliError::BadInput(e.to_string());
    let kernels = [
        KernelName::CubicSpline,
        KernelName::WendlandC2,
        KernelName::QuinticSpline,
    ];
    // Quick: the first kernel of each table and the two coarsest steps.
    let take = if quick { 1 } else { 3 };
    let mut checks = Vec::new();
    let mut md = String::from(
        "# Confirmation: analysis against the particle solver\n\nGenerated by `sphstab reproduce`. Periodic blocks seeded with the fastest commensurate mode on its growing eigenmode (amplitude 1e-8 Δx), symmetric momentum, summation density, Δt = 0.05/max(γ, ω_max); growth fitted while 4e-8 Δx ≤ A ≤ 1e-4 Δx. Target: within 1 %.\n\n| lattice | kernel | q | s | k | predicted γ | measured γ | relative error |\n|---|---|---|---|---|---|---|---|\n",
    );
    let mut growth = Vec::new();
    for (lattice, cells) in [(LatticeName::Chain, 20), (LatticeName::Square, 16)] {
        for k in kernels.into_iter().take(take) {
            let r = confirm(&ConfirmSpec::fluid(k, lattice, 0.8, cells), 0.05).map_err(bad)?;
            checks.push(Check::relative(
                format!("{lattice}, {k}, q = 0.8, s = 0.05: measured growth rate = predicted"),
                r.predicted_growth_rate,
                r.measured_growth_rate,
                1e-2,
            ));
            md += &format!(
                "| {lattice} | {k} | 0.8 | 0.05 | {:?} | {:.8} | {:.8} | {:.2e} |\n",
                r.k,
                r.predicted_growth_rate,
                r.measured_growth_rate,
                r.relative_error.unwrap_or(f64::NAN)
            );
            growth.push(r);
        }
    }
    md += "\n## Δt dependence (cubic spline, chain, q = 1, s = 0.1, k = π)\n\nThe measured rate follows the leapfrog's own rate ln λ/Δt; both approach γ as Δt², so the error falls by 4 per halving.\n\n| Δt | γ Δt | measured γ | leapfrog ln λ/Δt | error vs γ | ratio |\n|---|---|---|---|---|---|\n";
    let mut last: Option<f64> = None;
    let mut dt_rows = Vec::new();
    for dt in [0.2, 0.1, 0.05, 0.025]
        .into_iter()
        .take(if quick { 2 } else { 4 })
    {
        let spec = ConfirmSpec {
            dt: Some(dt),
            mode: Some([std::f64::consts::PI, 0.0, 0.0]),
            ..ConfirmSpec::fluid(KernelName::CubicSpline, LatticeName::Chain, 1.0, 16)
        };
        let r = confirm(&spec, 0.1).map_err(bad)?;
        let err = (r.measured_growth_rate - r.predicted_growth_rate).abs();
        md += &format!(
            "| {dt} | {:.4} | {:.10} | {:.10} | {err:.3e} | {} |\n",
            r.predicted_growth_rate * dt,
            r.measured_growth_rate,
            r.predicted_leapfrog_rate,
            last.map_or(String::new(), |l| format!("{:.2}", l / err))
        );
        last = Some(err);
        // The fit's floor is ~1e-5 relative (finite amplitude and window).
        checks.push(Check::relative(
            format!(
                "chain, cubic spline, q = 1, s = 0.1, Δt = {dt}: measured rate = leapfrog's ln λ/Δt"
            ),
            r.predicted_leapfrog_rate,
            r.measured_growth_rate,
            1e-4,
        ));
        dt_rows.push(r);
    }
    md += "\n## Onset sweeps (chain: fluid, and the 1D elastic bar with Hooke's law dσ/dt = E ∂v/∂x)\n\n| body | kernel | q | cells | k | predicted onset s | simulated onset s | relative error |\n|---|---|---|---|---|---|---|---|\n";
    let mut panels = Vec::new();
    let mut sweeps = Vec::new();
    for (k, q, cells, lo, hi, n, bar) in [
        (KernelName::CubicSpline, 0.6, 20, 0.0, 0.05, 6, false),
        (KernelName::QuarticSpline, 0.45, 30, 0.0, 0.02, 5, false),
        (KernelName::CubicSpline, 0.6, 20, 0.0, 0.05, 6, true),
    ]
    .into_iter()
    .take(take)
    {
        let spec = ConfirmSpec {
            bar,
            density: if bar {
                DensityForm::Continuity
            } else {
                DensityForm::Summation
            },
            ..ConfirmSpec::fluid(k, LatticeName::Chain, q, cells)
        };
        let body = if bar { "elastic bar" } else { "fluid" };
        let sw = sweep_stress(&spec, &sweep(lo, hi, n)).map_err(bad)?;
        checks.push(Check::relative(
            format!("{body}, {k}, chain, q = {q}: simulated onset stress = predicted"),
            sw.predicted_onset.unwrap_or(f64::NAN),
            sw.simulated_onset.unwrap_or(f64::NAN),
            1e-2,
        ));
        md += &format!(
            "| {body} | {k} | {q} | {cells} | {:.6} | {} | {} | {} |\n",
            sw.k[0],
            sw.predicted_onset
                .map_or("none".into(), |v| format!("{v:.8}")),
            sw.simulated_onset
                .map_or("none".into(), |v| format!("{v:.8}")),
            sw.relative_error()
                .map_or("-".into(), |v| format!("{v:.2e}"))
        );
        panels.push(sweep_panel(
            format!("{body}: {k}, chain, q = {q}, k = {:.4}", sw.k[0]),
            &spec,
            &sw,
            (lo, hi),
        )?);
        sweeps.push((LatticeName::Chain, sw));
    }
    md += "\n## Onset sweeps (square lattice)\n\nA fluid lattice has no shear stiffness: its density term M1(k) is of rank one (and zero at the zone boundary k = (π, 0), where every sin(k·x) vanishes), so the transverse branch has ω² = −s·(its M2 part) and goes unstable at s = 0 on one side. The onset is therefore exactly s = 0; the error is reported against the sweep's span (target: within 2 % of it).\n\n| kernel | q | cells | k | predicted onset s | simulated onset s | error / span |\n|---|---|---|---|---|---|---|\n";
    for (k, q, cells) in [
        (KernelName::CubicSpline, 1.2, 10),
        (KernelName::WendlandC2, 1.0, 12),
        (KernelName::QuinticSpline, 0.8, 16),
    ]
    .into_iter()
    .take(take)
    {
        let (lo, hi) = (-0.02, 0.05);
        let spec = ConfirmSpec::fluid(k, LatticeName::Square, q, cells);
        let sw = sweep_stress(&spec, &sweep(lo, hi, 8)).map_err(bad)?;
        checks.push(Check::absolute(
            format!("fluid, {k}, square, q = {q}: simulated onset = predicted (to 2 % of the sweep's span)"),
            sw.predicted_onset.unwrap_or(f64::NAN),
            sw.simulated_onset.unwrap_or(f64::NAN),
            0.02 * (hi - lo),
        ));
        let err = match (sw.predicted_onset, sw.simulated_onset) {
            (Some(p), Some(s)) => format!("{:.1e}", (s - p).abs() / (hi - lo)),
            _ => "-".into(),
        };
        md += &format!(
            "| {k} | {q} | {cells} | [{:.6}, {:.6}] | {} | {} | {err} |\n",
            sw.k[0],
            sw.k[1],
            sw.predicted_onset
                .map_or("none".into(), |v| format!("{v:.2e}")),
            sw.simulated_onset
                .map_or("none".into(), |v| format!("{v:.2e}")),
        );
        panels.push(sweep_panel(
            format!(
                "fluid: {k}, square, q = {q}, k = ({:.4}, {:.4})",
                sw.k[0], sw.k[1]
            ),
            &spec,
            &sw,
            (lo, hi),
        )?);
        sweeps.push((LatticeName::Square, sw));
    }
    #[derive(Serialize)]
    struct Json<'a> {
        growth: &'a [ConfirmResult],
        dt_dependence: &'a [ConfirmResult],
        sweeps: Vec<SweepJson>,
    }
    #[derive(Serialize)]
    struct SweepJson {
        lattice: String,
        k: Vec<f64>,
        predicted_onset: Option<f64>,
        simulated_onset: Option<f64>,
        relative_error: Option<f64>,
    }
    let json = Json {
        growth: &growth,
        dt_dependence: &dt_rows,
        sweeps: sweeps
            .iter()
            .map(|(l, s)| SweepJson {
                lattice: l.to_string(),
                k: s.k[..l.dim()].to_vec(),
                predicted_onset: s.predicted_onset,
                simulated_onset: s.simulated_onset,
                relative_error: s.relative_error(),
            })
            .collect(),
    };
    let (p_md, p_json) = (out.join("confirm.md"), out.join("confirm.json"));
    write_atomic(&p_md, md.as_bytes())?;
    write_atomic(&p_json, (to_json(&json) + "\n").as_bytes())?;
    let mut written = save(&ConfirmFigure::new(&panels), &out.join("confirm"))?;
    written.extend([p_md, p_json]);
    Ok(Outcome { written, checks })
}

/// A confirmation panel: the analysis' growth rate of the sweep's mode over `range` (200 points)
/// and the runs' measured rates.
fn sweep_panel(
    title: String,
    spec: &ConfirmSpec,
    sw: &crate::confirm::SweepResult,
    range: (f64, f64),
) -> Result<SweepPanel, CliError> {
    let an = BlockAnalysis::new(spec).map_err(|e| CliError::Failed(e.to_string()))?;
    Ok(SweepPanel {
        title,
        predicted: sweep(range.0, range.1, 200)
            .into_iter()
            .map(|s| (s, growth_rate(an.mode_at(&sw.k, s).0)))
            .collect(),
        measured: sw
            .runs
            .iter()
            .map(|r| (r.stress, r.measured_growth_rate))
            .collect(),
        predicted_onset: sw.predicted_onset,
        simulated_onset: sw.simulated_onset,
    })
}

/// The seed's solid case: the colliding rubber rings with and without the artificial stress, at
/// the coarse resolution (Δx = 1e-3, 4416 particles, Δt = 2e-8; `sphstab simulate
/// analysis/scenes/rings.toml` runs the full 17 592). With `quick` the step is doubled
/// (Δt = 4e-8, cΔt/h = 0.11) and the runs stop at t = 7e-5, after the plain rings clump (their
/// minimum pair distance is 0.50 Δx at t = 6.4e-5 and 0.30 Δx at 6.8e-5 with either step, while
/// the rings with artificial stress stay above 0.59 Δx); at Δx = 2e-3 neither run clumps.
fn rings_study(out: &Path, quick: bool) -> Result<Outcome, CliError> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("analysis/scenes");
    let fail = |e: crate::rings::RingsError| CliError::Failed(e.to_string());
    let plan = RingsPlan {
        halvings: 1,
        dt_scale: if quick { 2.0 } else { 1.0 },
        until: quick.then_some(7e-5),
    };
    let runs = [
        run_rings(&dir, "rings.toml", "with artificial stress", plan, 4).map_err(fail)?,
        run_rings(
            &dir,
            "rings_plain.toml",
            "without artificial stress",
            plan,
            4,
        )
        .map_err(fail)?,
    ];
    let mut md = format!(
        "# Colliding rubber rings (Gray, Monaghan & Swift 2001)\n\nGenerated by `sphstab reproduce` from analysis/scenes/rings.toml and rings_plain.toml at the coarse resolution (`--coarse`: Δx = 1e-3, {} particles, {}). A ring fractures when particles clump: minimum pair distance below {FRACTURE_DISTANCE} Δx.\n\n| run | min pair distance / Δx | fractured | energy change | momentum drift |\n|---|---|---|---|---|\n",
        runs[0].particles,
        if quick {
            "Δt = 4e-8, to t = 7e-5 (--quick)"
        } else {
            "Δt = 2e-8"
        }
    );
    for r in &runs {
        md += &format!(
            "| {} | {:.3} | {} | {:.3} | {:.1e} |\n",
            r.label,
            r.min_distance(),
            if r.fractured() { "yes" } else { "no" },
            r.energy_change,
            r.momentum_drift
        );
    }
    let p_md = out.join("rings.md");
    write_atomic(&p_md, md.as_bytes())?;
    let mut written = save(&RingsFigure::new(&runs), &out.join("rings"))?;
    written.push(p_md);
    let fracture = |r: &crate::rings::RingsRun, expect: bool| {
        Check::holds(
            format!(
                "seed (solid): rings {} {}",
                r.label,
                if expect { "fracture" } else { "stay whole" }
            ),
            format!(
                "min pair distance {} {FRACTURE_DISTANCE} Δx",
                if expect { "<" } else { "≥" }
            ),
            format!("{:.3} Δx", r.min_distance()),
            r.fractured() == expect,
        )
    };
    let mut checks = vec![fracture(&runs[0], false), fracture(&runs[1], true)];
    for r in &runs {
        checks.push(Check::at_most(
            format!(
                "rings {}: linear momentum conserved (|ΔP| / Σ m|v|)",
                r.label
            ),
            r.momentum_drift,
            1e-12,
        ));
    }
    Ok(Outcome { written, checks })
}
