//! `sphstab choose`: the chart to choose a scheme, kernel and h/Δx by.

use super::args::{
    KernelList, TableFormat, integrator_name, kernel_file, kernel_list, lattice_name,
};
use super::{CliError, to_json};
use crate::integrator::IntegratorName;
use crate::kernel::KernelName;
use crate::lattice::LatticeName;
use crate::stability::choose::{
    ChartScheme, ChartSpec, ChooseRow, DEFAULT_COMPRESSION, DEFAULT_H_OVER_DX, DEFAULT_TENSION,
    choose,
};

/// A chart to choose by: for each scheme × kernel × h/Δx, stable in tension, stable in
/// compression, and the largest stable Courant number.
///
/// A row is stable in tension when no Bloch mode grows (ω² < −1e-12 max|ω²|, or complex) at
/// any of the tensions s = S/1000, S/100, S/10, S (--tension S, 0.5 by default), over the
/// k-samples of the maps (--k-samples N; 64 on the chain, 16 in 2D, 8 in 3D by default) and
/// every branch; stable in compression the same at s = S/1000 … S (--compression S, −1 by
/// default: an isothermal gas); the JSON key pairing says whether the longitudinal branch
/// grows there. The onset columns give the smallest tested |s| at
/// which a mode grows. max_courant is the largest stable c·Δt/h at s = 0 under --integrator
/// (θ_c/ω_max, as `sphstab timestep`), null where no step is stable. Schemes: sph (closed
/// form), corrected, mls, symmetrised-mls, artificial-stress (SPH with Monaghan's artificial
/// stress ε = 0.3, n = 4), the last four by exact linearisation of the pair forces.
/// docs/choosing.md explains how to read the chart.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Lattices, comma-separated: chain, square, hexagonal, sc, bcc, fcc.
    #[arg(long, value_parser = lattice_list, default_value = "chain")]
    pub lattice: LatticeList,
    /// Kernel names, comma-separated (default: the seven of the figures).
    #[arg(long, value_parser = kernel_list)]
    pub kernels: Option<KernelList>,
    /// A kernel file FILE.toml (docs/guide.md, "Your own kernels"), repeatable: its rows come
    /// after those of --kernels, which may also name it once loaded (without --kernels, only
    /// the files' rows).
    #[arg(long, value_name = "FILE.toml", value_parser = kernel_file)]
    pub kernel_file: Vec<KernelName>,
    /// Schemes, comma-separated: sph, corrected, mls, symmetrised-mls, artificial-stress
    /// (default: all).
    #[arg(long, value_parser = scheme_list)]
    pub schemes: Option<SchemeList>,
    /// Neighbour numbers h/Δx, comma-separated, each in [0.5, 8] (default 1.0,1.1,...,2.0).
    #[arg(long, value_parser = ratio_list)]
    pub h_over_dx: Option<RatioList>,
    /// Integrator of max_courant: symplectic-euler, kick-drift-kick, drift-kick-drift,
    /// predictor-corrector, rk2, rk4, epec.
    #[arg(long, value_parser = integrator_name, default_value = "kick-drift-kick")]
    pub integrator: IntegratorName,
    /// The largest tested tension S, in (0, 100].
    #[arg(long, value_parser = tension, default_value_t = DEFAULT_TENSION, allow_hyphen_values = true)]
    pub tension: f64,
    /// The largest tested compression S, in [−100, 0).
    #[arg(long, value_parser = compression, default_value_t = DEFAULT_COMPRESSION, allow_hyphen_values = true)]
    pub compression: f64,
    /// k-sample resolution N (1..=4096, at most 2^22 wavevectors on the lattice).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub k_samples: Option<u32>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = TableFormat::Table)]
    pub format: TableFormat,
}

/// A comma-separated list of lattices.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LatticeList(pub Vec<LatticeName>);

/// A comma-separated list of chart schemes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SchemeList(pub Vec<ChartScheme>);

/// A comma-separated list of neighbour numbers h/Δx.
#[derive(Debug, Clone, PartialEq)]
pub struct RatioList(pub Vec<f64>);

fn lattice_list(s: &str) -> Result<LatticeList, String> {
    s.split(',')
        .map(|x| lattice_name(x.trim()))
        .collect::<Result<_, _>>()
        .map(LatticeList)
}

fn scheme_list(s: &str) -> Result<SchemeList, String> {
    s.split(',')
        .map(|x| {
            x.trim()
                .parse()
                .map_err(|e: crate::stability::choose::UnknownScheme| e.to_string())
        })
        .collect::<Result<_, _>>()
        .map(SchemeList)
}

fn ratio_list(s: &str) -> Result<RatioList, String> {
    s.split(',')
        .map(|x| {
            let x = x.trim();
            match x.parse::<f64>() {
                Ok(v) if (0.5..=8.0).contains(&v) => Ok(v),
                _ => Err(format!(
                    "'{x}' is out of range (expected numbers in [0.5, 8])"
                )),
            }
        })
        .collect::<Result<_, _>>()
        .map(RatioList)
}

fn tension(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v > 0.0 && v <= 100.0 => Ok(v),
        _ => Err(format!(
            "'{s}' is out of range (expected a number in (0, 100])"
        )),
    }
}

fn compression(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if (-100.0..0.0).contains(&v) => Ok(v),
        _ => Err(format!(
            "'{s}' is out of range (expected a number in [-100, 0))"
        )),
    }
}

/// Runs `sphstab choose`.
pub fn run(a: &Args) -> Result<(), CliError> {
    let defaults = ChartSpec::default();
    let spec = ChartSpec {
        schemes: a.schemes.clone().map_or(defaults.schemes, |s| s.0),
        kernels: match (&a.kernels, a.kernel_file.is_empty()) {
            (Some(k), _) => {
                let extra = a.kernel_file.iter().filter(|f| !k.0.contains(f));
                k.0.iter().chain(extra).copied().collect()
            }
            (None, true) => defaults.kernels,
            (None, false) => a.kernel_file.clone(),
        },
        lattices: a.lattice.0.clone(),
        h_over_dx: a
            .h_over_dx
            .clone()
            .map_or(DEFAULT_H_OVER_DX.to_vec(), |r| r.0),
        integrator: a.integrator,
        tension: a.tension,
        compression: a.compression,
        k_samples: a.k_samples.map(|n| n as usize),
    };
    spec.check_inputs()?;
    let rows = choose(&spec).map_err(|e| CliError::BadInput(e.to_string()))?;
    match a.format {
        TableFormat::Json => println!("{}", to_json(&rows)),
        TableFormat::Table => print!("{}", table(&rows)),
    }
    Ok(())
}

/// `x` to 13 significant digits, shortest form (0.05/10 prints as 0.005).
fn short(x: f64) -> String {
    format!("{x:.12e}")
        .parse::<f64>()
        .map_or_else(|_| x.to_string(), |y| y.to_string())
}

fn verdict(onset: Option<f64>) -> String {
    match onset {
        None => "stable".into(),
        Some(s) => format!("unstable from s = {}", short(s)),
    }
}

fn list(v: &[f64]) -> String {
    v.iter().map(|&x| short(x)).collect::<Vec<_>>().join(", ")
}

/// The chart as an aligned Markdown table.
pub fn table(rows: &[ChooseRow]) -> String {
    let head = [
        "scheme",
        "kernel",
        "lattice",
        "h/dx",
        "tension",
        "compression",
        "max Courant",
    ];
    let cells: Vec<[String; 7]> = rows
        .iter()
        .map(|r| {
            [
                r.scheme.to_string(),
                r.kernel.clone(),
                r.lattice.clone(),
                format!("{:.2}", r.h_over_dx),
                verdict(r.tension_onset),
                verdict(r.compression_onset),
                r.max_courant.map_or("none".into(), |c| format!("{c:.4}")),
            ]
        })
        .collect();
    let width: Vec<usize> = (0..head.len())
        .map(|i| {
            cells
                .iter()
                .map(|c| c[i].chars().count())
                .chain([head[i].len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |c: &[&str]| {
        let mut s = String::from("|");
        for (x, w) in c.iter().zip(&width) {
            s += &format!(" {x:<w$} |");
        }
        s + "\n"
    };
    let mut out = line(&head);
    let rule: Vec<String> = width.iter().map(|w| "-".repeat(*w)).collect();
    out += &line(&rule.iter().map(String::as_str).collect::<Vec<_>>());
    for c in &cells {
        out += &line(&c.iter().map(String::as_str).collect::<Vec<_>>());
    }
    if let Some(r) = rows.first() {
        out += &format!(
            "\ntension tested at s = {}; compression at s = {}; max Courant c·dt/h at s = 0 \
             under {}\n",
            list(&r.tension_tested),
            list(&r.compression_tested),
            r.integrator
        );
    }
    out
}
