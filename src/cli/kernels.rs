//! `sphstab kernels`: one row per kernel and dimension with its exact constants.

use super::args::TableFormat;
use super::{CliError, to_json};
use crate::kernel_report::{summaries, table};

/// List every kernel: support, exact normalisation, inflection point, W(0).
///
/// With h = 1: the support radius R, the normalisation σ_d (exact, and in f64), the spacing q*
/// where |W'| is largest (the inflection point of W, past which the paper's pair force decays as
/// particles separate), W(0), and the q-intervals where W'' > 0 (tension unstable by the paper's
/// criterion W''·σ > 0).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Dimension (1, 2 or 3); every dimension when omitted.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=3))]
    pub dim: Option<u8>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = TableFormat::Table)]
    pub format: TableFormat,
}

/// Runs `sphstab kernels`.
pub fn run(a: &Args) -> Result<(), CliError> {
    let dims: Vec<usize> = match a.dim {
        Some(d) => vec![usize::from(d)],
        None => vec![1, 2, 3],
    };
    let rows = summaries(&dims);
    match a.format {
        TableFormat::Table => print!("{}", table(&rows)),
        TableFormat::Json => println!("{}", to_json(&rows)),
    }
    Ok(())
}
