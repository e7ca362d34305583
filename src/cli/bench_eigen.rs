//! `sphstab bench eigen`: the table or JSON of [`crate::bench_cases::eigen::time_eigen`].

use super::args::TableFormat;
use super::progress::Bar;
use super::{CliError, to_json};
use crate::bench_cases::eigen::time_eigen;

/// Runs `sphstab bench eigen` on the orders `sizes` with `threads` threads for both
/// libraries.
pub fn bench_eigen(
    sizes: &[usize],
    repeat: u32,
    threads: usize,
    format: TableFormat,
) -> Result<(), CliError> {
    let bar = Bar::new("bench eigen", "solves");
    let rows =
        time_eigen(sizes, repeat, threads, &bar).map_err(|e| CliError::Failed(e.to_string()))?;
    bar.finish();
    match format {
        TableFormat::Json => println!("{}", to_json(&rows)),
        TableFormat::Table => {
            println!(
                "| n | kind | faer [s] | scipy [s] | faer/scipy | faer growth exponent | modes, faer [s] | modes, few-modes path [s] |\n|---|---|---|---|---|---|---|---|"
            );
            for (i, r) in rows.iter().enumerate() {
                // t ∝ n^p between this size and the previous one of the same kind.
                let p = i.checked_sub(2).map(|j| &rows[j]).map(|q| {
                    (r.faer_seconds / q.faer_seconds).ln() / (r.n as f64 / q.n as f64).ln()
                });
                let opt = |x: Option<f64>, f: &dyn Fn(f64) -> String| x.map_or("-".into(), f);
                println!(
                    "| {} | {} | {:.4} | {} | {} | {} | {} | {} |",
                    r.n,
                    r.kind,
                    r.faer_seconds,
                    opt(r.scipy_seconds, &|x| format!("{x:.4}")),
                    opt(r.ratio, &|x| format!("{x:.2}")),
                    opt(p, &|x| format!("{x:.2}")),
                    opt(r.modes_faer_seconds, &|x| format!("{x:.4}")),
                    opt(r.modes_toolkit_seconds, &|x| format!("{x:.4}"))
                );
            }
            println!(
                "\nGeneral solves split into the Hessenberg reduction and the QR (the QR: total − reduction, from the medians of separate runs):\n\n| n | faer reduction [s] | scipy reduction [s] | faer QR [s] | scipy QR [s] |\n|---|---|---|---|---|"
            );
            for r in rows.iter().filter(|r| r.kind == "general") {
                let opt = |x: Option<f64>| x.map_or("-".into(), |x| format!("{x:.4}"));
                let rest =
                    |total: Option<f64>, part: Option<f64>| total.zip(part).map(|(t, p)| t - p);
                println!(
                    "| {} | {} | {} | {} | {} |",
                    r.n,
                    opt(r.faer_reduction_seconds),
                    opt(r.scipy_reduction_seconds),
                    opt(rest(Some(r.faer_seconds), r.faer_reduction_seconds)),
                    opt(rest(r.scipy_seconds, r.scipy_reduction_seconds))
                );
            }
        }
    }
    Ok(())
}
