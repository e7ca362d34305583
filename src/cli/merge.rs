//! `sphstab merge`: joins the shard files of `sphstab map --shard I/N` into the map's CSV
//! ([`crate::stability::merge`]).

use std::path::PathBuf;

use super::CliError;
use crate::plot::{map::MapFigure, save};
use crate::stability::map::MAX_CELLS;
use crate::stability::merge::{MergeError, merge};

/// Merge the shards of a map into its CSV.
///
/// PARTS are the files written by `sphstab map ... --shard I/N --out PART` for I = 1..N, in any
/// order. Checks that every part is a shard file of the same spec (the fingerprint of the
/// first line), that each of the shards 1..N is given exactly once, and that each part holds
/// its rows (count, and the kernel, lattice, spacing and stress of each); then writes the rows
/// in shard order under the CSV header, atomically: the file the unsharded `sphstab map` writes,
/// byte for byte. On any problem nothing is written. With --plot, draws the merged map like
/// `sphstab map --plot` (the spec is rebuilt from the shards' first line).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Shard files (any order).
    #[arg(required = true, value_name = "PARTS")]
    pub parts: Vec<PathBuf>,
    /// Output CSV file.
    #[arg(long, value_name = "FILE.csv")]
    pub out: PathBuf,
    /// Heatmap figure of the merged map (PNG; an SVG is written beside it; maps of at most
    /// 5e7 rows).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// Kernel files FILE.toml of the map's own kernels (repeatable; the shards name them, as
    /// `map --kernel-file` registered them).
    #[arg(long, value_name = "FILE.toml", value_parser = super::args::kernel_file)]
    pub kernel_file: Vec<crate::kernel::KernelName>,
}

/// Runs `sphstab merge`.
pub fn run(a: &Args) -> Result<(), CliError> {
    let merged = merge(&a.parts, &a.out, a.plot.is_some()).map_err(|e| match e {
        MergeError::Output(e) => CliError::Output(e),
        MergeError::TooManyCells { rows } => CliError::BadInput(format!(
            "--plot: the map has {rows} rows, more than the limit {MAX_CELLS} of one figure \
             (merge without --plot)"
        )),
        e => CliError::BadInput(e.to_string()),
    })?;
    eprintln!(
        "wrote {} ({} shards, {} rows)",
        a.out.display(),
        merged.shards,
        merged.rows
    );
    if let (Some(p), Some(cells)) = (&a.plot, &merged.cells) {
        for f in save(&MapFigure::new(&merged.spec, cells), &p.with_extension(""))? {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}
