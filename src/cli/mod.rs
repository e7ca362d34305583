//! The `sphstab` command line: one file per subcommand (arguments, table/JSON output), no
//! numerics. [`run`] dispatches; [`CliError`] separates bad input (exit code 2) from failures
//! while producing output (exit code 1).
// The doc comments here are also clap's --help text, where `x,y[,z]` and `K1[,K2,K3]` mean
// optional parts, not links.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod args;
pub mod bench;
pub mod bench_eigen;
pub mod choose;
pub mod confirm;
pub mod cost;
pub mod dispersion;
pub mod kernel;
pub mod kernels;
pub mod map;
pub mod merge;
pub mod modes;
pub mod momentum;
pub mod onset;
pub mod progress;
pub mod reproduce;
pub mod simulate;
pub mod timestep;
pub mod verify;

use clap::{Parser, Subcommand};

/// Linear stability analysis of SPH and meshless particle methods.
///
/// Units: h = 1 (smoothing length), c = 1 (sound speed), reference density 1; spacing q = Δx/h;
/// stress positive in tension. Kernels: cubic-spline, quartic-spline, quintic-spline,
/// wendland-c2, wendland-c4, wendland-c6, gaussian, and wendland-c8 or any Wendland function
/// wendland:L,K (ψ_{L,K}, exact by its recursion); or one's own, --kernel-file FILE.toml
/// (docs/guide.md, "Your own kernels").
#[derive(Debug, Parser)]
#[command(name = "sphstab", version, about, long_about)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    // Each subcommand's help is its `Args`' doc comment: the first paragraph in the command
    // list, all of it under `sphstab SUBCOMMAND --help`.
    Kernels(kernels::Args),
    Kernel(kernel::Args),
    Dispersion(dispersion::Args),
    Timestep(timestep::Args),
    Choose(choose::Args),
    Onset(onset::Args),
    Map(map::Args),
    Merge(merge::Args),
    Modes(modes::Args),
    Momentum(momentum::Args),
    Simulate(simulate::Args),
    Confirm(confirm::Args),
    Cost(cost::Args),
    Reproduce(reproduce::Args),
    Verify(verify::Args),
    Bench(bench::Args),
}

/// A failure of a subcommand.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The input (flags, files) is invalid: exit code 2.
    #[error("{0}")]
    BadInput(String),
    /// Output could not be produced: exit code 1.
    #[error(transparent)]
    Output(#[from] crate::io::OutputError),
    /// A run failed (e.g. a non-finite state): exit code 1.
    #[error("{0}")]
    Failed(String),
    /// A figure could not be drawn: exit code 1.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// Stopped by Ctrl-C or SIGTERM after writing a checkpoint: exit code 130.
    #[error("interrupted; the run can be resumed")]
    Interrupted,
}

impl CliError {
    /// The process exit code for this failure.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::BadInput(_) => 2,
            CliError::Interrupted => 130,
            CliError::Output(_) | CliError::Failed(_) | CliError::Plot(_) => 1,
        }
    }
}

impl From<crate::studies::StudyError> for CliError {
    fn from(e: crate::studies::StudyError) -> Self {
        use crate::studies::StudyError;
        match e {
            StudyError::Config { .. } => CliError::BadInput(e.to_string()),
            StudyError::Failed { .. } => CliError::Failed(e.to_string()),
            StudyError::Output(e) => CliError::Output(e),
            StudyError::Plot(e) => CliError::Plot(e),
        }
    }
}

impl From<crate::lock::LockError> for CliError {
    fn from(e: crate::lock::LockError) -> Self {
        use crate::lock::LockError;
        match e {
            LockError::Held { .. } => CliError::BadInput(e.to_string()),
            LockError::Io { lock, source } => {
                CliError::Output(crate::io::OutputError { path: lock, source })
            }
        }
    }
}

/// Locks the output directory `dir` (creating it) for this process
/// ([`crate::lock::DirLock::acquire`]), saying on stderr when the lock of a dead process was
/// taken over; a lock held by another process is bad input (exit code 2).
pub fn lock_dir(dir: &std::path::Path) -> Result<crate::lock::DirLock, CliError> {
    took_over(crate::lock::DirLock::acquire(dir)?)
}

/// Locks the output file `file` through its sibling `.NAME.lock`
/// ([`crate::lock::DirLock::acquire_file`]), as [`lock_dir`] does a directory.
pub fn lock_file(file: &std::path::Path) -> Result<crate::lock::DirLock, CliError> {
    took_over(crate::lock::DirLock::acquire_file(file)?)
}

fn took_over(a: crate::lock::Acquired) -> Result<crate::lock::DirLock, CliError> {
    if let Some(pid) = a.took_over {
        eprintln!(
            "took over {} from sphstab process {pid}, which ended without releasing it",
            a.lock.path().display()
        );
    }
    Ok(a.lock)
}

impl From<crate::kernel::KernelError> for CliError {
    fn from(e: crate::kernel::KernelError) -> Self {
        CliError::BadInput(e.to_string())
    }
}

/// Runs a parsed command, writing its report to standard output.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Kernels(a) => kernels::run(&a),
        Command::Kernel(a) => kernel::run(&a),
        Command::Dispersion(a) => dispersion::run(&a),
        Command::Timestep(a) => timestep::run(&a),
        Command::Choose(a) => choose::run(&a),
        Command::Onset(a) => onset::run(&a),
        Command::Map(a) => map::run(&a),
        Command::Merge(a) => merge::run(&a),
        Command::Modes(a) => modes::run(&a),
        Command::Momentum(a) => momentum::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::Confirm(a) => confirm::run(&a),
        Command::Cost(a) => cost::run(&a),
        Command::Reproduce(a) => reproduce::run(&a),
        Command::Verify(a) => verify::run(&a),
        Command::Bench(a) => bench::run(&a),
    }
}

/// Folds a clap error into one line: the message, the valid values and any tip, without the
/// usage block. Help and version requests are returned as they are.
pub fn one_line(err: &clap::Error) -> String {
    err.render()
        .to_string()
        .lines()
        .map(str::trim)
        .filter(|l| {
            !l.is_empty() && !l.starts_with("Usage:") && !l.starts_with("For more information")
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Pretty JSON of any serialisable report.
pub fn to_json<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_string_pretty(v).expect("report types serialise")
}
