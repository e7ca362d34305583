//! `sphstab map`: growth-rate maps over kernel × spacing × stress, as CSV and a heatmap, and
//! shards of a map (`--shard I/N`, merged by `sphstab merge`).
//!
//! # Shard files
//!
//! The map's R = kernels × spacings × stresses CSV rows (row-major, in the order of the
//! unsharded CSV) are split into N contiguous ranges; shard I (1-based) holds the 0-based rows
//! `⌊(I−1)R/N⌋ .. ⌊IR/N⌋` (half-open), so every shard has ⌊R/N⌋ or ⌈R/N⌉ rows and shards
//! 1..N concatenated are the unsharded rows in order. A shard file is one comment line, then
//! the unsharded CSV's header and its rows, byte for byte:
//!
//! ```text
//! # sphstab map shard 2/3 rows 24..46 of 70, spec 13e6ceb4ac6a9eb3: --kernel cubic-spline --lattice chain --spacing 0.5:1.5:7 --stress -0.1:0.1:10 --k-samples 16 --branch all
//! kernel,lattice,spacing,stress,growth_rate,k1,omega2_min
//! ...
//! ```
//!
//! `rows A..B` are 1-based and inclusive; the spec after the colon is the canonical text of the
//! map's arguments ([`spec_text`]; a sweep of one point is written `A:A:1`) and the
//! fingerprint its 64-bit FNV-1a hash ([`fnv1a`]), so a merge can check that the parts are of
//! one map and rebuild the spec (for the figure).

use std::fmt::Write as _;
use std::io::IsTerminal;
use std::ops::Range;
use std::path::PathBuf;

use clap::ValueEnum as _;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use super::CliError;
use super::args::{
    KernelList, Sweep, check_k_samples, check_neighbours, kernel_list, lattice_name, spacing_sweep,
    stress_sweep,
};
use crate::io::write_atomic;
use crate::kernel::KernelName;
use crate::lattice::LatticeName;
use crate::plot::{map::MapFigure, save};
use crate::stability::eigen::Branch;
use crate::stability::map::{MapCell, MapSpec, growth_map};

/// Growth-rate map: kernel(s) × spacing × stress on one lattice.
///
/// For every kernel, spacing q and stress s the growth rate γ (units c/h) is maximised over the
/// k-sample set: chain k_j = πj/N (j = 1..N); square and sc each component πj/N (j = 0..N,
/// without k = 0); hexagonal, bcc, fcc the same resolution over the whole reciprocal cell.
/// Writes CSV with the header kernel,lattice,spacing,stress,growth_rate,k1[,k2[,k3]],omega2_min
/// (k of the mode with the smallest ω², units 1/Δx) and, with --plot, a heatmap per kernel
/// (log colour scale) with the onset contour and the seed's criterion W''(Δx)σ > 0.
/// With --shard I/N only the I-th of N contiguous, balanced slices of the CSV rows is computed
/// and written as a shard file (a comment line with the spec, then the header and the rows);
/// `sphstab merge` joins the shards into the unsharded CSV, byte for byte.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Kernel names, comma-separated.
    #[arg(long, value_parser = kernel_list)]
    pub kernel: KernelList,
    /// Lattice: chain, square, hexagonal, sc, bcc, fcc.
    #[arg(long, value_parser = lattice_name)]
    pub lattice: LatticeName,
    /// Spacings A:B:N (N = 1..=100000 points from A to B inclusive, 0 < A <= B <= 1000, with
    /// at most 1e5 lattice sites within every kernel's support at A).
    #[arg(long, value_parser = spacing_sweep, allow_hyphen_values = true)]
    pub spacing: Sweep,
    /// Stresses A:B:N (s = σ0/(ρ0c²), positive in tension; -100 <= A <= B <= 100).
    #[arg(long, value_parser = stress_sweep, allow_hyphen_values = true)]
    pub stress: Sweep,
    /// k-sample resolution N (1..=4096, and at most 2^22 wavevectors on the lattice: chain
    /// 4096, square 2047, hexagonal 1024, sc 160, bcc and fcc 80).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub k_samples: u32,
    /// Branches kept: all, longitudinal (pairing), transverse.
    #[arg(long, value_enum, default_value_t = Branch::All)]
    pub branch: Branch,
    /// Output CSV file.
    #[arg(long, value_name = "FILE.csv")]
    pub out: PathBuf,
    /// Heatmap figure (PNG; an SVG is written beside it).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// Compute only shard I of N (1 <= I <= N <= rows of the map) and write it as a shard
    /// file for `sphstab merge`.
    #[arg(long, value_name = "I/N", value_parser = shard)]
    pub shard: Option<Shard>,
}

/// Shard I of N (1-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// I, in 1..=N.
    pub index: u64,
    /// N ≥ 1.
    pub count: u64,
}

/// Parses `I/N` with integers `1 <= I <= N`.
pub fn shard(s: &str) -> Result<Shard, String> {
    let expected = "expected I/N, shard I of N, with integers 1 <= I <= N";
    let (i, n) = s
        .split_once('/')
        .and_then(|(i, n)| Some((i.trim().parse::<u64>().ok()?, n.trim().parse::<u64>().ok()?)))
        .ok_or_else(|| format!("'{s}' is not I/N ({expected})"))?;
    if n == 0 || !(1..=n).contains(&i) {
        return Err(format!("{s} is out of range ({expected})"));
    }
    Ok(Shard { index: i, count: n })
}

/// The 0-based, half-open CSV rows `⌊(I−1)R/N⌋ .. ⌊IR/N⌋` of shard I of N of a map of R rows:
/// contiguous, in order, and balanced (⌊R/N⌋ or ⌈R/N⌉ rows; none empty when N ≤ R).
pub fn shard_rows(shard: Shard, rows: u64) -> Range<u64> {
    let at = |i: u64| (u128::from(i) * u128::from(rows) / u128::from(shard.count)) as u64;
    at(shard.index - 1)..at(shard.index)
}

/// 64-bit FNV-1a hash of `bytes` (offset basis 0xcbf29ce484222325, prime 0x100000001b3):
/// the fingerprint of a map's spec text.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn sweep_text(s: &Sweep) -> String {
    // One point is `from` whatever `to` says: one canonical text for one grid.
    let to = if s.n == 1 { s.from } else { s.to };
    format!("{}:{}:{}", s.from, to, s.n)
}

/// The canonical text of a map's sweep, as the flags that reproduce it:
/// `--kernel K[,K...] --lattice L --spacing A:B:N --stress A:B:N --k-samples N --branch B`
/// (numbers in Rust's shortest round-trip form, so parsing the text gives the same grid).
pub fn spec_text(
    kernels: &[KernelName],
    lattice: LatticeName,
    spacing: &Sweep,
    stress: &Sweep,
    k_samples: u32,
    branch: Branch,
) -> String {
    let kernels: Vec<&str> = kernels.iter().map(|k| k.as_str()).collect();
    format!(
        "--kernel {} --lattice {lattice} --spacing {} --stress {} --k-samples {k_samples} \
         --branch {}",
        kernels.join(","),
        sweep_text(spacing),
        sweep_text(stress),
        branch
            .to_possible_value()
            .expect("no branch is skipped")
            .get_name()
    )
}

/// Parses a canonical spec text ([`spec_text`]) back into the map's spec; the text must be
/// exactly canonical (each flag once, in order), so equal specs have equal texts.
pub fn parse_spec_text(text: &str) -> Result<MapSpec, String> {
    let tokens: Vec<&str> = text.split(' ').collect();
    let flags = [
        "--kernel",
        "--lattice",
        "--spacing",
        "--stress",
        "--k-samples",
        "--branch",
    ];
    if tokens.len() != 2 * flags.len() || tokens.iter().step_by(2).ne(flags.iter()) {
        return Err(format!("the spec is not '{}'", flags.join(" ... ")));
    }
    let v = |i: usize| tokens[2 * i + 1];
    let kernels = kernel_list(v(0))?;
    let lattice = lattice_name(v(1))?;
    let (spacing, stress) = (spacing_sweep(v(2))?, stress_sweep(v(3))?);
    let k_samples: u32 = v(4)
        .parse()
        .ok()
        .filter(|k| (1..=4096).contains(k))
        .ok_or_else(|| format!("--k-samples {} is not in 1..=4096", v(4)))?;
    let branch = Branch::from_str(v(5), false)
        .map_err(|_| format!("--branch {} is not all, longitudinal or transverse", v(5)))?;
    let canonical = spec_text(&kernels.0, lattice, &spacing, &stress, k_samples, branch);
    if canonical != text {
        return Err(format!("the spec is not in canonical form ('{canonical}')"));
    }
    Ok(MapSpec {
        kernels: kernels.0,
        lattice,
        spacings: spacing.values(),
        stresses: stress.values(),
        k_samples: k_samples as usize,
        branch,
    })
}

/// The first line of a shard file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ShardLine {
    /// Which shard.
    pub shard: Shard,
    /// Its rows (0-based, half-open) among the map's.
    pub rows: Range<u64>,
    /// Rows of the whole map.
    pub total: u64,
    /// [`fnv1a`] of `spec`.
    pub fingerprint: u64,
    /// The canonical spec text ([`spec_text`]).
    pub spec: String,
}

/// How a shard file's first line starts.
pub const SHARD_PREFIX: &str = "# sphstab map shard ";

impl ShardLine {
    /// The line (without its newline):
    /// `# sphstab map shard I/N rows A..B of R, spec FINGERPRINT: SPEC` (rows 1-based,
    /// inclusive; the fingerprint as 16 hex digits).
    pub fn text(&self) -> String {
        format!(
            "{SHARD_PREFIX}{}/{} rows {}..{} of {}, spec {:016x}: {}",
            self.shard.index,
            self.shard.count,
            self.rows.start + 1,
            self.rows.end,
            self.total,
            self.fingerprint,
            self.spec
        )
    }

    /// Parses a first line and checks it: the fingerprint is the spec's, the spec is
    /// canonical, R is its number of rows and the rows are shard I's ([`shard_rows`]).
    /// Returns the line and the spec; errors say what is wrong with the line.
    pub fn parse(line: &str) -> Result<(ShardLine, MapSpec), String> {
        let rest = line
            .strip_prefix(SHARD_PREFIX)
            .ok_or_else(|| format!("the line does not start with '{SHARD_PREFIX}'"))?;
        let malformed =
            || format!("'{line}' is not '{SHARD_PREFIX}I/N rows A..B of R, spec F: SPEC'");
        let (head, spec) = rest.split_once(": ").ok_or_else(malformed)?;
        let (head, fp) = head.split_once(", spec ").ok_or_else(malformed)?;
        let (i_n, rows) = head.split_once(" rows ").ok_or_else(malformed)?;
        let (range, total) = rows.split_once(" of ").ok_or_else(malformed)?;
        let (a, b) = range.split_once("..").ok_or_else(malformed)?;
        let num = |t: &str| t.parse::<u64>().map_err(|_| malformed());
        let shard = shard(i_n).map_err(|e| format!("shard {e}"))?;
        let (a, b, total) = (num(a)?, num(b)?, num(total)?);
        let fingerprint = (fp.len() == 16)
            .then(|| u64::from_str_radix(fp, 16).ok())
            .flatten()
            .ok_or_else(malformed)?;
        if fnv1a(spec.as_bytes()) != fingerprint {
            return Err(format!(
                "the fingerprint {fp} is not that of its spec ({:016x}): the line is damaged",
                fnv1a(spec.as_bytes())
            ));
        }
        let map = parse_spec_text(spec)?;
        let cells = (map.kernels.len() as u128)
            * (map.spacings.len() as u128)
            * (map.stresses.len() as u128);
        if u128::from(total) != cells {
            return Err(format!("R = {total}, but the spec has {cells} rows"));
        }
        let rows = shard_rows(shard, total);
        if shard.count > total || a != rows.start + 1 || b != rows.end {
            return Err(format!(
                "rows {a}..{b} of {total} are not shard {}/{}'s",
                shard.index, shard.count
            ));
        }
        Ok((
            ShardLine {
                shard,
                rows,
                total,
                fingerprint,
                spec: spec.to_string(),
            },
            map,
        ))
    }
}

impl Args {
    /// The checks across flags: no kernel twice, the k-sample set within
    /// [`super::args::MAX_K_POINTS`], the smallest spacing within every kernel's neighbour limit.
    fn check(&self) -> Result<(), CliError> {
        let kernels = &self.kernel.0;
        if let Some((i, k)) = kernels
            .iter()
            .enumerate()
            .find(|(i, k)| kernels[..*i].contains(k))
        {
            return Err(CliError::BadInput(format!(
                "--kernel lists {k} twice (entries {} and {}): each kernel once",
                kernels.iter().position(|x| x == k).unwrap_or(0) + 1,
                i + 1
            )));
        }
        check_k_samples(self.k_samples, self.lattice)?;
        for k in kernels {
            check_neighbours(
                "--spacing",
                self.spacing.from,
                crate::poly::to_f64(&k.support()),
                &format!("the {k} support"),
                self.lattice,
            )?;
        }
        Ok(())
    }

    /// The sweep the arguments describe.
    pub fn spec(&self) -> MapSpec {
        MapSpec {
            kernels: self.kernel.0.clone(),
            lattice: self.lattice,
            spacings: self.spacing.values(),
            stresses: self.stress.values(),
            k_samples: self.k_samples as usize,
            branch: self.branch,
        }
    }
}

/// Largest number of (kernel, spacing, stress) cells in one map.
pub const MAX_CELLS: usize = 50_000_000;

fn progress(rows: u64) -> ProgressBar {
    if std::io::stderr().is_terminal() {
        ProgressBar::new(rows).with_style(
            ProgressStyle::with_template("map {bar:40} {pos}/{len} rows, eta {eta}")
                .expect("valid template"),
        )
    } else {
        ProgressBar::hidden()
    }
}

/// Computes a map with a progress bar on stderr when it is a terminal.
pub fn compute(spec: &MapSpec) -> Result<Vec<MapCell>, CliError> {
    let cells = spec.kernels.len() * spec.spacings.len() * spec.stresses.len();
    if cells > MAX_CELLS {
        return Err(CliError::BadInput(format!(
            "the map has {cells} cells (kernels × spacings × stresses); the limit is {MAX_CELLS}"
        )));
    }
    let rows = (spec.kernels.len() * spec.spacings.len()) as u64;
    let bar = progress(rows);
    let out = growth_map(spec, &|| bar.inc(1)).map_err(|e| CliError::BadInput(e.to_string()));
    bar.finish_and_clear();
    out
}

/// A part of a shard: a sub-map of whole (kernel, spacing) rows, of which the cells
/// `skip..skip + take` (in its own order) belong to the shard.
struct Piece {
    spec: MapSpec,
    skip: usize,
    take: usize,
}

/// Computes the CSV rows `cells` (0-based, half-open, row-major kernel × spacing × stress) of
/// a map, each bit-identical to the unsharded map's: whole (kernel, spacing) rows go to
/// [`growth_map`] as sub-maps of the same kernel, lattice, k-samples and branch (the lattice
/// sums, k-samples and modal parts of a row depend on nothing else); a partial row is a
/// sub-map of its stresses on the square, hexagonal and 3D lattices, where each stress's cell
/// is computed on its own, and of all stresses, trimmed, on the chain, whose row is the lower
/// envelope over the row's stresses. The pieces run in parallel.
pub fn compute_cells(spec: &MapSpec, cells: Range<usize>) -> Result<Vec<MapCell>, CliError> {
    if cells.len() > MAX_CELLS {
        return Err(CliError::BadInput(format!(
            "the shard has {} cells; the limit is {MAX_CELLS} (use more shards)",
            cells.len()
        )));
    }
    let (nq, ns) = (spec.spacings.len(), spec.stresses.len());
    let sub = |k: usize, q: Range<usize>, s: Range<usize>| MapSpec {
        kernels: vec![spec.kernels[k]],
        spacings: spec.spacings[q].to_vec(),
        stresses: spec.stresses[s].to_vec(),
        ..spec.clone()
    };
    let mut pieces = Vec::new();
    let mut g = cells.start;
    while g < cells.end {
        let (row, s0) = (g / ns, g % ns);
        let (k, q) = (row / nq, row % nq);
        if s0 == 0 && cells.end - g >= ns {
            let q1 = (q + (cells.end - g) / ns).min(nq);
            let take = (q1 - q) * ns;
            pieces.push(Piece {
                spec: sub(k, q..q1, 0..ns),
                skip: 0,
                take,
            });
            g += take;
        } else {
            let s1 = ns.min(s0 + cells.end - g);
            pieces.push(if spec.lattice.dim() == 1 {
                Piece {
                    spec: sub(k, q..q + 1, 0..ns),
                    skip: s0,
                    take: s1 - s0,
                }
            } else {
                Piece {
                    spec: sub(k, q..q + 1, s0..s1),
                    skip: 0,
                    take: s1 - s0,
                }
            });
            g += s1 - s0;
        }
    }
    let rows: usize = pieces.iter().map(|p| p.spec.spacings.len()).sum();
    let bar = progress(rows as u64);
    let parts: Result<Vec<Vec<MapCell>>, _> = pieces
        .par_iter()
        .map(|p| {
            growth_map(&p.spec, &|| bar.inc(1))
                .map(|c| c.into_iter().skip(p.skip).take(p.take).collect())
        })
        .collect();
    bar.finish_and_clear();
    Ok(parts
        .map_err(|e| CliError::BadInput(e.to_string()))?
        .into_iter()
        .flatten()
        .collect())
}

/// The CSV header line of a map (with its newline).
pub fn csv_header(lattice: LatticeName) -> String {
    let mut out = String::from("kernel,lattice,spacing,stress,growth_rate");
    for i in 1..=lattice.dim() {
        let _ = write!(out, ",k{i}");
    }
    out + ",omega2_min\n"
}

/// The CSV text of a map.
pub fn csv(spec: &MapSpec, cells: &[MapCell]) -> String {
    let d = spec.lattice.dim();
    let mut out = csv_header(spec.lattice);
    for c in cells {
        let _ = write!(
            out,
            "{},{},{},{},{}",
            c.kernel, spec.lattice, c.spacing, c.stress, c.growth_rate
        );
        for x in &c.k[..d] {
            let _ = write!(out, ",{x}");
        }
        let _ = writeln!(out, ",{}", c.omega2_min);
    }
    out
}

/// Runs `sphstab map --shard I/N`: the shard's rows, written as a shard file.
fn run_shard(a: &Args, spec: &MapSpec, shard: Shard) -> Result<(), CliError> {
    if a.plot.is_some() {
        return Err(CliError::BadInput(format!(
            "--plot cannot be used with --shard {}/{} (the figure needs the whole map): \
             plot when merging, with `sphstab merge PARTS... --out FILE.csv --plot FILE.png`",
            shard.index, shard.count
        )));
    }
    let total = (spec.kernels.len() as u64)
        .checked_mul(spec.spacings.len() as u64)
        .and_then(|r| r.checked_mul(spec.stresses.len() as u64))
        .ok_or_else(|| CliError::BadInput("the map has more than 2^64 rows".into()))?;
    if shard.count > total {
        return Err(CliError::BadInput(format!(
            "--shard {}/{}: the map has only {total} rows (kernels × spacings × stresses), \
             so N must be in 1..={total}",
            shard.index, shard.count
        )));
    }
    let rows = shard_rows(shard, total);
    let text = spec_text(
        &a.kernel.0,
        a.lattice,
        &a.spacing,
        &a.stress,
        a.k_samples,
        a.branch,
    );
    let line = ShardLine {
        shard,
        rows: rows.clone(),
        total,
        fingerprint: fnv1a(text.as_bytes()),
        spec: text,
    };
    let cells = compute_cells(spec, rows.start as usize..rows.end as usize)?;
    write_atomic(&a.out, (line.text() + "\n" + &csv(spec, &cells)).as_bytes())?;
    eprintln!(
        "wrote {} (shard {}/{}: rows {}..{} of {total})",
        a.out.display(),
        shard.index,
        shard.count,
        rows.start + 1,
        rows.end
    );
    Ok(())
}

/// Runs `sphstab map`.
pub fn run(a: &Args) -> Result<(), CliError> {
    a.check()?;
    let spec = a.spec();
    if let Some(shard) = a.shard {
        return run_shard(a, &spec, shard);
    }
    let cells = compute(&spec)?;
    write_atomic(&a.out, csv(&spec, &cells).as_bytes())?;
    eprintln!("wrote {}", a.out.display());
    if let Some(p) = &a.plot {
        for f in save(&MapFigure::new(&spec, &cells), &p.with_extension(""))? {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}
