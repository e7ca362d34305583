//! The studies of `sphstab reproduce`: each checks claims of the founding paper ([`crate::paper`])
//! or predictions of the analysis, and is a library function that returns its data and its
//! rows of the verification table ([`Study`]); the data write their own figures and reports
//! ([`Artifacts::write`]). [`reproduce`] runs every study, in the order of [`StudyName::ALL`],
//! writes their files and the verification report, and times each study.
//!
//! - [`kernels`]: the kernel table and every kernel's normalisation;
//! - [`maps`]: growth-rate maps of the chain and the square lattice;
//! - [`pairing`]: the pairing chart under pressure on sc, bcc, fcc;
//! - [`onset`]: the chain's exact onset intervals;
//! - [`leapfrog`]: the leapfrog's amplification against its closed forms;
//! - [`step_limit`]: every integrator's stable step, confirmed in the solver;
//! - [`confirm`]: predicted against measured growth and onset (analysis against the solver);
//! - [`rings`]: the paper's solid case, colliding rubber rings;
//! - [`momentum`], [`fits`], [`balloon`], [`three_particles`], [`scheme_maps`], [`lj_chain`]:
//!   the paper's sections 3 to 5, with their parameters in `analysis/paper.toml` ([`config`]);
//! - [`free_body`]: modes of free bodies in tension;
//! - [`diffusion`]: δ-SPH density diffusion: damping, its long-wave limits, the solver's
//!   damping, and what it does in tension;
//! - [`transport`]: the transport-velocity formulation against the tensile instability;
//! - [`total_lagrangian`]: total Lagrangian SPH against Eulerian SPH, with and without
//!   hourglass control;
//! - [`cost`]: the work-precision studies of `sphstab cost`;
//! - [`choose`]: the chart to choose by of `sphstab choose`;
//! - [`check`]: the verification rows; [`report`]: the REPORT.md document; [`manifest`]: the
//!   record of a run's finished studies that `reproduce --resume` skips.
//!
//! Quick mode ([`StudyOptions::quick`]) runs smaller sizes with the same checks; each study's
//! doc comment says what it changes.

pub mod balloon;
pub mod check;
pub mod choose;
pub mod config;
pub mod confirm;
pub mod cost;
pub mod diffusion;
pub mod fits;
pub mod free_body;
pub mod kernels;
pub mod leapfrog;
pub mod lj_chain;
pub mod manifest;
pub mod maps;
pub mod momentum;
pub mod onset;
pub mod pairing;
pub mod report;
pub mod rings;
pub mod scheme_maps;
pub mod step_limit;
pub mod three_particles;
pub mod total_lagrangian;
pub mod transport;

use std::path::{Path, PathBuf};
use std::time::Instant;

pub use check::{Check, Outcome};
pub use manifest::{Manifest, Rerun};

use crate::io::{OutputError, ensure_dir, write_atomic};
use crate::progress::Progress;

/// How the studies run.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyOptions {
    /// Smaller sizes of every study (coarser maps, fewer runs, shorter runs), the same checks.
    pub quick: bool,
    /// The directory of `paper.toml` and `scenes/` (the crate's `analysis/` by default).
    pub analysis: PathBuf,
}

impl StudyOptions {
    /// Full (`quick = false`) or quick sizes, with the crate's `analysis/` directory.
    pub fn new(quick: bool) -> StudyOptions {
        StudyOptions {
            quick,
            analysis: Path::new(env!("CARGO_MANIFEST_DIR")).join("analysis"),
        }
    }
}

impl Default for StudyOptions {
    fn default() -> StudyOptions {
        StudyOptions::new(false)
    }
}

/// What a study computed: its data (which can write its files) and its verification rows.
#[derive(Clone, Debug)]
pub struct Study<D> {
    /// The study's results, for its figures and reports.
    pub data: D,
    /// Its rows of the verification table.
    pub checks: Vec<Check>,
}

/// A study's data, written as figures and reports.
pub trait Artifacts {
    /// Writes the files into `out` (its `data/` subdirectory must exist) and returns their
    /// paths. Every file is written atomically.
    fn write(&self, out: &Path) -> Result<Vec<PathBuf>, StudyError>;
}

/// A failure of a study.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A study's parameters (`analysis/paper.toml`, a scene) are missing or out of range.
    #[error("{path}: {message}")]
    Config {
        /// The file.
        path: String,
        /// What is wrong, with the accepted range.
        message: String,
    },
    /// A computation of the study failed.
    #[error("{study}: {message}")]
    Failed {
        /// The study.
        study: &'static str,
        /// The library's error.
        message: String,
    },
    /// A file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
}

impl StudyError {
    /// A closure turning a library error of `study` into [`StudyError::Failed`].
    pub(crate) fn failed<E: std::fmt::Display>(study: &'static str) -> impl Fn(E) -> StudyError {
        move |e| StudyError::Failed {
            study,
            message: e.to_string(),
        }
    }
}

/// Every study of `reproduce`, in the order of the report.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StudyName {
    /// [`kernels::kernels`].
    Kernels,
    /// [`maps::chain_map`].
    ChainMap,
    /// [`maps::square_map`].
    SquareMap,
    /// [`maps::square_map_longitudinal`].
    SquareMapLongitudinal,
    /// [`pairing::pairing`].
    Pairing,
    /// [`onset::onset`].
    Onset,
    /// [`leapfrog::leapfrog`].
    Leapfrog,
    /// [`step_limit::step_limit`].
    StepLimits,
    /// [`confirm::confirmation`].
    Confirmation,
    /// [`rings::rings`].
    Rings,
    /// [`momentum::momentum`].
    Momentum,
    /// [`fits::fits`].
    Fits,
    /// [`balloon::balloon`].
    Balloon,
    /// [`three_particles::three_particles`].
    ThreeParticles,
    /// [`scheme_maps::scheme_maps`].
    SchemeMaps,
    /// [`lj_chain::lj_chain`].
    LjChain,
    /// [`free_body::free_body_modes`].
    FreeBodyModes,
    /// [`cost::cost`].
    Cost,
    /// [`choose::choose_chart`].
    ChooseChart,
    /// [`diffusion::diffusion`].
    DensityDiffusion,
    /// [`transport::transport`].
    TransportVelocity,
    /// [`total_lagrangian::total_lagrangian`].
    TotalLagrangian,
}

impl StudyName {
    /// Every study, in the order of the report.
    pub const ALL: [StudyName; 22] = [
        StudyName::Kernels,
        StudyName::ChainMap,
        StudyName::SquareMap,
        StudyName::SquareMapLongitudinal,
        StudyName::Pairing,
        StudyName::Onset,
        StudyName::Leapfrog,
        StudyName::StepLimits,
        StudyName::Confirmation,
        StudyName::Rings,
        StudyName::Momentum,
        StudyName::Fits,
        StudyName::Balloon,
        StudyName::ThreeParticles,
        StudyName::SchemeMaps,
        StudyName::LjChain,
        StudyName::FreeBodyModes,
        StudyName::Cost,
        StudyName::ChooseChart,
        StudyName::DensityDiffusion,
        StudyName::TransportVelocity,
        StudyName::TotalLagrangian,
    ];

    /// The study's name in the report's first column.
    pub fn title(self) -> &'static str {
        match self {
            StudyName::Kernels => "kernels",
            StudyName::ChainMap => "chain map",
            StudyName::SquareMap => "square map",
            StudyName::SquareMapLongitudinal => "square map, longitudinal branch",
            StudyName::Pairing => "pairing chart",
            StudyName::Onset => "chain onset",
            StudyName::Leapfrog => "leapfrog",
            StudyName::StepLimits => "step limits",
            StudyName::Confirmation => "confirmation",
            StudyName::Rings => "colliding rings",
            StudyName::Momentum => "scheme momentum",
            StudyName::Fits => "MLS and SPH fits",
            StudyName::Balloon => "gas balloon",
            StudyName::ThreeParticles => "three particles",
            StudyName::SchemeMaps => "scheme maps",
            StudyName::LjChain => "Lennard-Jones chain",
            StudyName::FreeBodyModes => "free-body modes",
            StudyName::Cost => "cost",
            StudyName::ChooseChart => "choice chart",
            StudyName::DensityDiffusion => "δ-SPH density diffusion",
            StudyName::TransportVelocity => "transport velocity",
            StudyName::TotalLagrangian => "total Lagrangian SPH",
        }
    }
}

impl std::fmt::Display for StudyName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.title())
    }
}

/// Computes one study and writes its files into `out` (which, with `out/data`, must exist).
pub fn run(
    name: StudyName,
    opts: &StudyOptions,
    progress: &dyn Progress,
    out: &Path,
) -> Result<Outcome, StudyError> {
    fn done<D: Artifacts>(s: Study<D>, out: &Path) -> Result<Outcome, StudyError> {
        Ok(Outcome {
            written: s.data.write(out)?,
            checks: s.checks,
        })
    }
    match name {
        StudyName::Kernels => done(kernels::kernels(opts)?, out),
        StudyName::ChainMap => done(maps::chain_map(opts, progress)?, out),
        StudyName::SquareMap => done(maps::square_map(opts, progress)?, out),
        StudyName::SquareMapLongitudinal => {
            done(maps::square_map_longitudinal(opts, progress)?, out)
        }
        StudyName::Pairing => done(pairing::pairing(opts)?, out),
        StudyName::Onset => done(onset::onset(opts)?, out),
        StudyName::Leapfrog => done(leapfrog::leapfrog(opts)?, out),
        StudyName::StepLimits => done(step_limit::step_limit(opts)?, out),
        StudyName::Confirmation => done(confirm::confirmation(opts, progress)?, out),
        StudyName::Rings => done(rings::rings(opts)?, out),
        StudyName::Momentum => done(momentum::momentum(opts)?, out),
        StudyName::Fits => done(fits::fits(opts)?, out),
        StudyName::Balloon => done(balloon::balloon(opts)?, out),
        StudyName::ThreeParticles => done(three_particles::three_particles(opts)?, out),
        StudyName::SchemeMaps => done(scheme_maps::scheme_maps(opts)?, out),
        StudyName::LjChain => done(lj_chain::lj_chain(opts)?, out),
        StudyName::FreeBodyModes => done(free_body::free_body_modes(opts)?, out),
        StudyName::Cost => done(cost::cost(opts)?, out),
        StudyName::ChooseChart => done(choose::choose_chart(opts)?, out),
        StudyName::DensityDiffusion => done(diffusion::diffusion(opts)?, out),
        StudyName::TransportVelocity => done(transport::transport(opts)?, out),
        StudyName::TotalLagrangian => done(total_lagrangian::total_lagrangian(opts)?, out),
    }
}

/// One study of a [`reproduce`] run: its files, its rows and its wall time.
#[derive(Clone, Debug)]
pub struct StudyRecord {
    /// The study.
    pub name: StudyName,
    /// Wall time of its computation and files, in seconds.
    pub seconds: f64,
    /// CPU time (user + system, every thread of the process) over the same span, in seconds,
    /// where the platform reports it (Linux' `/proc/self/stat`): on a shared machine the wall
    /// time depends on the load, the CPU time much less.
    pub cpu_seconds: Option<f64>,
    /// Paths written.
    pub written: Vec<PathBuf>,
    /// Its verification rows.
    pub checks: Vec<Check>,
    /// Whether it was skipped, its files complete from an earlier run (`--resume`): its times,
    /// files and rows are that run's ([`manifest::Entry`]).
    pub skipped: bool,
    /// Why it ran again when resuming a run.
    pub rerun: Option<Rerun>,
}

/// What [`reproduce`] did: every study, the report's path and the total time.
#[derive(Clone, Debug)]
pub struct Report {
    /// Every study, in the order of [`StudyName::ALL`].
    pub studies: Vec<StudyRecord>,
    /// The verification report written.
    pub report: PathBuf,
    /// Total wall time in seconds.
    pub seconds: f64,
}

impl Report {
    /// Number of verification rows.
    pub fn rows(&self) -> usize {
        self.studies.iter().map(|s| s.checks.len()).sum()
    }

    /// Number of rows that FAIL.
    pub fn failed(&self) -> usize {
        self.studies
            .iter()
            .flat_map(|s| &s.checks)
            .filter(|c| !c.pass)
            .count()
    }
}

/// Runs every study of [`StudyName::ALL`], writing their figures and reports into `out` (and
/// `out/data`) and the verification report ([`report::document`]) to `report`. `progress`
/// advances once per study (of 21), with the next study's name as its note; `finished` is
/// called with each study's record as it ends. A failing row does not stop the run: the
/// report lists it ([`Report::failed`]).
///
/// After each study the run records it in the manifest `out/.reproduce.json`
/// ([`manifest`]), which starts empty. With `resume`, the manifest of an earlier run with the
/// same options ([`Manifest::load`]), a study whose entry is there and whose files are intact
/// ([`manifest::Entry::verify`]) is skipped: its record is the entry's (files, rows and times,
/// with [`StudyRecord::skipped`]), so that the report has the same rows as a run of every
/// study; the others run ([`StudyRecord::rerun`] says why).
pub fn reproduce(
    out: &Path,
    report: &Path,
    opts: &StudyOptions,
    resume: Option<&Manifest>,
    progress: &dyn Progress,
    finished: &mut dyn FnMut(&StudyRecord),
) -> Result<Report, StudyError> {
    ensure_dir(out)?;
    ensure_dir(&out.join("data"))?;
    let start = Instant::now();
    let total = StudyName::ALL.len() as u64;
    let mut manifest = Manifest::new(opts);
    manifest.write(out)?;
    let mut studies = Vec::new();
    for (i, name) in StudyName::ALL.into_iter().enumerate() {
        progress.note(name.title());
        progress.advance(i as u64, Some(total));
        let previous = resume.map(|m| {
            m.entry(name)
                .ok_or(Rerun::NotRecorded)
                .and_then(|e| e.verify(out).map(|()| e))
        });
        let (record, entry) = match previous {
            Some(Ok(e)) => (
                StudyRecord {
                    name,
                    seconds: e.seconds,
                    cpu_seconds: e.cpu_seconds,
                    written: e.paths(out),
                    checks: e.checks.clone(),
                    skipped: true,
                    rerun: None,
                },
                e.clone(),
            ),
            previous => {
                let (t, cpu) = (Instant::now(), cpu_seconds());
                let outcome = run(name, opts, &crate::progress::Silent, out)?;
                let record = StudyRecord {
                    name,
                    seconds: t.elapsed().as_secs_f64(),
                    cpu_seconds: cpu.zip(cpu_seconds()).map(|(a, b)| b - a),
                    written: outcome.written,
                    checks: outcome.checks,
                    skipped: false,
                    rerun: previous.and_then(Result::err),
                };
                let entry = manifest::Entry::record(
                    name,
                    out,
                    &record.written,
                    &record.checks,
                    record.seconds,
                    record.cpu_seconds,
                )?;
                (record, entry)
            }
        };
        manifest.studies.push(entry);
        manifest.write(out)?;
        finished(&record);
        studies.push(record);
    }
    progress.advance(total, Some(total));
    let seconds = start.elapsed().as_secs_f64();
    let md = report::document(&studies, out, report, opts.quick, seconds);
    if let Some(dir) = report.parent().filter(|d| !d.as_os_str().is_empty()) {
        ensure_dir(dir)?;
    }
    write_atomic(report, md.as_bytes())?;
    Ok(Report {
        studies,
        report: report.to_path_buf(),
        seconds,
    })
}

/// The process' CPU time so far (user + system, all threads) in seconds, from
/// `/proc/self/stat` (fields 14 and 15, in clock ticks of 1/100 s: Linux' `USER_HZ` on every
/// architecture it runs on); `None` where that file does not exist.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name (field 2) is in parentheses and may contain spaces.
    let rest = &stat[stat.rfind(')')? + 2..];
    let mut fields = rest.split_whitespace().skip(11);
    let user: f64 = fields.next()?.parse().ok()?;
    let system: f64 = fields.next()?.parse().ok()?;
    Some((user + system) / 100.0)
}

/// Runs `f` on a rayon pool of one thread, so that the parallel loops inside it (the solver's
/// per-particle passes) run inline on that thread. For the studies' small blocks (20 to 256
/// particles) the work of one step is too small to share between threads, and the studies
/// instead run their independent runs in parallel, one such pool each.
pub(crate) fn one_thread<T: Send>(f: impl FnOnce() -> T + Send) -> T {
    match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
        Ok(pool) => pool.install(f),
        Err(_) => f(),
    }
}

/// `n` points from `from` to `to`, evenly spaced, both ends exact (`n = 1`: just `from`):
/// the points of the sweep `from:to:n` ([`Sweep::values`](crate::stability::sweep::Sweep::values)).
pub fn linspace(from: f64, to: f64, n: usize) -> Vec<f64> {
    crate::stability::sweep::Sweep { from, to, n }.values()
}

/// `full` points, or about a quarter of them (odd, at least 5) when `quick`.
pub fn points(full: usize, quick: bool) -> usize {
    if quick { (full / 4).max(5) | 1 } else { full }
}

/// Pretty JSON of a report, with its final newline.
pub(crate) fn json<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_string_pretty(v).expect("report types serialise") + "\n"
}
