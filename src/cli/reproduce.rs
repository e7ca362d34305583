//! `sphstab reproduce`: the main job, regenerating every figure and report of the toolkit
//! ([`crate::studies::reproduce`]).

use std::path::PathBuf;

use super::CliError;
use crate::progress::Silent;
use crate::studies::manifest::MANIFEST;
use crate::studies::{Manifest, StudyOptions, StudyRecord, reproduce};

/// Regenerate every figure and report of the toolkit (the main job).
///
/// Writes into DIR: kernels.png/.svg and kernel_table.md/.json (every kernel's constants);
/// map_chain, map_square and map_square_longitudinal .png/.svg (growth-rate maps of every
/// kernel, with the CSVs under DIR/data/); pairing.png/.svg and pairing.csv (longitudinal growth
/// under pressure against h/Δx on sc, bcc, fcc); onset.md/.json (the exact chain onset
/// intervals) and onset_curves.png/.svg (critical stresses); leapfrog.md (amplification and
/// its Δt → 0 limit); step_limits.md (every integrator's stable step confirmed in the solver,
/// stable at 0.99 of it and growing at 1.01); confirm.md/.json/.png (growth rates and onsets, analysis against the
/// solver, fluid and 1D elastic bar); rings.md/.png (the colliding rubber rings with and
/// without artificial stress, and with total Lagrangian SPH); the paper's sections 3–5: momentum.md/.json/.png (momentum drift
/// and Newton's-third-law defect of the four schemes against jitter), fits.png and
/// data/fits.csv (the paper's Figure 3), balloon.md/.png (the gas balloon, SPH against MLS),
/// three_particles.md/.png, map_schemes.png and data/map_schemes.csv (growth-rate maps of
/// the four schemes, linearised), lj_chain.json/.png (the Lennard-Jones chain's onset, analysis
/// against the solver); modes_free_body.md/.png (the modes of free bodies in tension: boundary
/// modes and the bulk rate); the work-precision studies of `sphstab cost` (cost.md, cost_*.png,
/// data/cost_*.csv); choose_chart.png/.svg and data/choose_chart.json (the chart of
/// `sphstab choose`); density_diffusion.png/.svg and data/density_diffusion.json (δ-SPH's
/// damping against k, its long-wave limits, the solver's measured damping, and tension);
/// data/transport_velocity.json (the transport velocity against the tensile instability);
/// data/total_lagrangian.json (total Lagrangian SPH against Eulerian SPH: every kernel and
/// spacing in tension, the zero-energy modes with and without hourglass control, the solver,
/// a bar pulled apart). Then the verification table, the time per study and the machine go to
/// --report; the exit code is non-zero if any row fails. Every file is written atomically.
/// DIR is locked while the command runs (DIR/.sphstab.lock): a second `sphstab` writing into
/// it stops with exit code 2. After each study, DIR/.reproduce.json records its files
/// (sizes, checksums) and its rows, for --resume DIR.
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
    /// Continue the run whose output directory is DIR (instead of --out): skip the studies
    /// that it finished (with the same --quick and sphstab version) and whose files are
    /// unchanged since (DIR/.reproduce.json records them); the report has the same rows as a
    /// run of every study.
    #[arg(long, value_name = "DIR", conflicts_with = "out")]
    pub resume: Option<PathBuf>,
}

/// Runs `sphstab reproduce`: every study, then the report; fails if any check fails.
pub fn run(a: &Args) -> Result<(), CliError> {
    let out = a.resume.as_ref().unwrap_or(&a.out);
    let _lock = super::lock_dir(out)?;
    let opts = StudyOptions::new(a.quick);
    let previous = a
        .resume
        .as_ref()
        .and_then(|dir| match Manifest::load(dir, &opts) {
            Ok(m) => Some(m),
            Err(e) => {
                eprintln!("{}: {e}; running every study", dir.join(MANIFEST).display());
                None
            }
        });
    let mut print = |s: &StudyRecord| {
        let failed = s.checks.iter().filter(|c| !c.pass).count();
        let time = if s.skipped {
            "skipped (complete)".to_string()
        } else {
            format!(
                "{:.2} s{}",
                s.seconds,
                s.cpu_seconds
                    .map_or(String::new(), |c| format!(" ({c:.2} s CPU)"))
            )
        };
        eprintln!(
            "{}: {time}{}, {} checks{}",
            s.name,
            s.rerun
                .as_ref()
                .map_or(String::new(), |r| format!(" (ran again: {r})")),
            s.checks.len(),
            if failed > 0 {
                format!(", {failed} FAILED")
            } else {
                String::new()
            }
        );
        if !s.skipped {
            for p in &s.written {
                eprintln!("  wrote {}", p.display());
            }
        }
    };
    let report = reproduce(
        out,
        &a.report,
        &opts,
        previous.as_ref(),
        &Silent,
        &mut print,
    )?;
    let (rows, failed) = (report.rows(), report.failed());
    eprintln!(
        "{} of {rows} checks pass; report {}",
        rows - failed,
        a.report.display()
    );
    if failed > 0 {
        return Err(CliError::Failed(format!(
            "{failed} of {rows} verification rows FAIL: see {}",
            a.report.display()
        )));
    }
    Ok(())
}
