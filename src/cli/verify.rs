//! `sphstab verify --scipy`: the eigen-solves and root finding recomputed by scipy and numpy.

use super::CliError;

/// Recompute the toolkit's eigenvalues and polynomial roots with scipy and numpy.
///
/// Needs the `scipy` feature (an embedded Python through pyo3, with scipy installed:
/// `python3 -m pip install scipy`, then `cargo run --release --features scipy -- verify
/// --scipy`). Compares faer against scipy.linalg.eigvalsh / eigvals on the lattice dynamical
/// matrices, the linearised matrices of the corrected and MLS schemes, the leapfrog
/// amplification matrices up to 0.999 of the stability limit and finite-configuration
/// matrices, and the kernels' exact W'' roots against numpy.roots; prints the largest
/// discrepancy of each and exits 1 if any exceeds its tolerance.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Use scipy (the only oracle so far).
    #[arg(long)]
    pub scipy: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t = super::args::TableFormat::Table)]
    pub format: super::args::TableFormat,
}

/// Runs `sphstab verify`.
pub fn run(a: &Args) -> Result<(), CliError> {
    if !a.scipy {
        return Err(CliError::BadInput(
            "verify needs an oracle: --scipy (the only one so far)".into(),
        ));
    }
    run_scipy(a)
}

#[cfg(not(feature = "scipy"))]
fn run_scipy(_: &Args) -> Result<(), CliError> {
    Err(CliError::BadInput(
        "this sphstab was built without the scipy feature: run `python3 -m pip install scipy` \
         and `cargo run --release --features scipy -- verify --scipy`"
            .into(),
    ))
}

#[cfg(feature = "scipy")]
fn run_scipy(a: &Args) -> Result<(), CliError> {
    let fail = |e: crate::oracle::OracleError| CliError::Failed(e.to_string());
    let (np, sp) = crate::oracle::versions().map_err(fail)?;
    let checks = crate::verify::verify().map_err(fail)?;
    match a.format {
        super::args::TableFormat::Json => println!("{}", super::to_json(&checks)),
        super::args::TableFormat::Table => {
            println!(
                "faer against scipy {sp} / numpy {np}\n\n| check | cases | max discrepancy | tolerance | pass |\n|---|---|---|---|---|"
            );
            for c in &checks {
                println!(
                    "| {} | {} | {:.2e} | {:.0e} | {} |",
                    c.check,
                    c.cases,
                    c.max_discrepancy,
                    c.tolerance,
                    if c.pass { "yes" } else { "NO" }
                );
            }
        }
    }
    if checks.iter().all(|c| c.pass) {
        Ok(())
    } else {
        Err(CliError::Failed("a check exceeded its tolerance".into()))
    }
}
