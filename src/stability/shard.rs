//! Shards of a growth-rate map: a map's CSV rows split into N contiguous, balanced parts that
//! can be computed apart (on several machines) and joined by [`super::merge`] into the
//! unsharded CSV, byte for byte.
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
//! map's sweep ([`MapSweep::text`], the `sphstab map` flags that reproduce it; a sweep of one
//! point is written `A:A:1`) and the fingerprint its 64-bit FNV-1a hash ([`fnv1a`]), so a merge
//! can check that the parts are of one map and rebuild the spec (for the figure).

use crate::scheme::grad_h::Smoothing;
use crate::scheme::total_lagrangian::Constitutive;
use crate::stability::total_lagrangian::TotalLagrangianChoice;
use std::fmt::Write as _;
use std::ops::Range;
use std::str::FromStr;
use std::sync::atomic::{AtomicU64, Ordering};

use clap::ValueEnum as _;
use rayon::prelude::*;

use super::eigen::Branch;
use super::map::{MAX_CELLS, MapCell, MapError, MapSpec, growth_map_rows};
use super::sweep::{Sweep, ValueError};
use crate::kernel::{KernelError, KernelName};
use crate::lattice::{LatticeName, UnknownLattice};
use crate::progress::Progress;
use crate::scheme::{DensityDiffusion, DiffusionForm};

/// Largest k-sample resolution of a map.
pub const MAX_K_RESOLUTION: u32 = 4096;

/// Shard I of N (1-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// I, in 1..=N.
    pub index: u64,
    /// N ≥ 1.
    pub count: u64,
}

const SHARD_RANGE: &str = "expected I/N, shard I of N, with integers 1 <= I <= N";

/// What is wrong with a shard, a shard file's first line or its spec.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    /// Not `I/N` with integers.
    #[error("'{text}' is not I/N ({SHARD_RANGE})")]
    NotAShard {
        /// The text given.
        text: String,
    },
    /// `I/N` with I outside 1..=N.
    #[error("{text} is out of range ({SHARD_RANGE})")]
    OutOfRange {
        /// The text given.
        text: String,
    },
    /// More shards than the map has rows (a shard would be empty).
    #[error(
        "shard {}/{}: the map has only {rows} rows (kernels × spacings × stresses), so N must be \
         in 1..={rows}",
        shard.index,
        shard.count
    )]
    MoreShardsThanRows {
        /// The shard asked for.
        shard: Shard,
        /// Rows of the map.
        rows: u64,
    },
    /// kernels × spacings × stresses overflows 64 bits.
    #[error("the map has more than 2^64 rows")]
    RowsOverflow,
    /// A shard too large to hold in memory.
    #[error("the shard has {cells} cells; the limit is {MAX_CELLS} (use more shards)")]
    TooManyCells {
        /// Cells of the shard.
        cells: usize,
    },
    /// The line does not start with [`SHARD_PREFIX`].
    #[error("the line does not start with '{SHARD_PREFIX}'")]
    NoPrefix,
    /// The line is not of the shard-line form.
    #[error("'{line}' is not '{SHARD_PREFIX}I/N rows A..B of R, spec F: SPEC'")]
    Malformed {
        /// The line.
        line: String,
    },
    /// The line's `I/N` is bad.
    #[error("shard {0}")]
    BadShard(Box<ShardError>),
    /// The fingerprint is not the spec's hash.
    #[error("the fingerprint {given} is not that of its spec ({actual:016x}): the line is damaged")]
    Fingerprint {
        /// The fingerprint on the line.
        given: String,
        /// The spec's [`fnv1a`].
        actual: u64,
    },
    /// R is not the spec's number of rows.
    #[error("R = {given}, but the spec has {rows} rows")]
    RowCount {
        /// R on the line.
        given: u64,
        /// kernels × spacings × stresses of the spec.
        rows: u128,
    },
    /// The rows are not shard I of N's.
    #[error("rows {from}..{to} of {rows} are not shard {}/{}'s", shard.index, shard.count)]
    NotTheShardsRows {
        /// First row on the line (1-based).
        from: u64,
        /// Last row on the line (1-based, inclusive).
        to: u64,
        /// R.
        rows: u64,
        /// The shard on the line.
        shard: Shard,
    },
    /// The spec is not the six flags in order.
    #[error(
        "the spec is not '--kernel ... --lattice ... --spacing ... --stress ... --k-samples ... \
         --branch'"
    )]
    SpecFlags,
    /// An unknown kernel in the spec.
    #[error(transparent)]
    Kernel(#[from] KernelError),
    /// An unknown lattice in the spec.
    #[error(transparent)]
    Lattice(#[from] UnknownLattice),
    /// A bad sweep in the spec.
    #[error(transparent)]
    Sweep(#[from] ValueError),
    /// A k-sample resolution outside 1..=4096.
    #[error("--k-samples {text} is not in 1..={MAX_K_RESOLUTION}")]
    KSamples {
        /// The text given.
        text: String,
    },
    /// An unknown branch.
    #[error("--branch {text} is not all, longitudinal or transverse")]
    Branch {
        /// The text given.
        text: String,
    },
    /// A spec that parses but is not written canonically.
    #[error("the spec is not in canonical form ('{canonical}')")]
    NotCanonical {
        /// The canonical text of the same spec.
        canonical: String,
    },
}

impl FromStr for Shard {
    type Err = ShardError;

    /// Parses `I/N` with integers `1 <= I <= N`.
    fn from_str(s: &str) -> Result<Shard, ShardError> {
        let (i, n) = s
            .split_once('/')
            .and_then(|(i, n)| Some((i.trim().parse::<u64>().ok()?, n.trim().parse::<u64>().ok()?)))
            .ok_or_else(|| ShardError::NotAShard {
                text: s.to_string(),
            })?;
        if n == 0 || !(1..=n).contains(&i) {
            return Err(ShardError::OutOfRange {
                text: s.to_string(),
            });
        }
        Ok(Shard { index: i, count: n })
    }
}

/// The 0-based, half-open CSV rows `⌊(I−1)R/N⌋ .. ⌊IR/N⌋` of shard I of N of a map of R rows:
/// contiguous, in order, and balanced (⌊R/N⌋ or ⌈R/N⌉ rows; none empty when N ≤ R).
pub fn shard_rows(shard: Shard, rows: u64) -> Range<u64> {
    let at = |i: u64| (u128::from(i) * u128::from(rows) / u128::from(shard.count)) as u64;
    at(shard.index - 1)..at(shard.index)
}

/// 64-bit FNV-1a hash of `bytes` (offset basis 0xcbf29ce484222325, prime 0x100000001b3;
/// Fowler, Noll & Vo): the fingerprint of a map's spec text.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// A map given by its axes, as `sphstab map` takes them: the sweeps rather than their points,
/// so that it has a canonical text.
#[derive(Debug, Clone, PartialEq)]
pub struct MapSweep {
    /// Kernels.
    pub kernels: Vec<KernelName>,
    /// The lattice.
    pub lattice: LatticeName,
    /// Spacings q = Δx/h.
    pub spacing: Sweep,
    /// Stresses s = σ0/(ρ0c²).
    pub stress: Sweep,
    /// k-sample resolution (1..=[`MAX_K_RESOLUTION`]).
    pub k_samples: u32,
    /// Branches kept.
    pub branch: Branch,
    /// δ-SPH density diffusion, if any.
    pub diffusion: Option<DensityDiffusion>,
    /// The transport velocity's background pressure and step, if any.
    pub transport: Option<(f64, f64)>,
    /// Fixed h or grad-h.
    pub smoothing: Smoothing,
    /// Total Lagrangian SPH, if mapped.
    pub total_lagrangian: Option<TotalLagrangianChoice>,
}

/// The optional flags after [`SPEC_FLAGS`], in this order, each pair present or absent (the
/// last four together).
const OPTIONAL_FLAGS: [&str; 9] = [
    "--density-diffusion",
    "--diffusion-form",
    "--transport-velocity",
    "--dt",
    "--smoothing",
    "--scheme",
    "--hourglass",
    "--constitutive",
    "--poisson-ratio",
];

const SPEC_FLAGS: [&str; 6] = [
    "--kernel",
    "--lattice",
    "--spacing",
    "--stress",
    "--k-samples",
    "--branch",
];

impl MapSweep {
    /// The sweep's points.
    pub fn spec(&self) -> MapSpec {
        MapSpec {
            kernels: self.kernels.clone(),
            lattice: self.lattice,
            spacings: self.spacing.values(),
            stresses: self.stress.values(),
            k_samples: self.k_samples as usize,
            branch: self.branch,
            diffusion: self.diffusion,
            transport: self.transport,
            smoothing: self.smoothing,
            total_lagrangian: self.total_lagrangian,
        }
    }

    /// Rows of the map, kernels × spacings × stresses.
    pub fn rows(&self) -> Result<u64, ShardError> {
        (self.kernels.len() as u64)
            .checked_mul(self.spacing.n as u64)
            .and_then(|r| r.checked_mul(self.stress.n as u64))
            .ok_or(ShardError::RowsOverflow)
    }

    /// The canonical text of the sweep, as the flags that reproduce it:
    /// `--kernel K[,K...] --lattice L --spacing A:B:N --stress A:B:N --k-samples N --branch B`
    /// ([`Sweep::text`]: parsing the text gives the same grid), then
    /// `--density-diffusion D --diffusion-form F` when the map has density diffusion.
    pub fn text(&self) -> String {
        let kernels: Vec<&str> = self.kernels.iter().map(|k| k.as_str()).collect();
        let f = OPTIONAL_FLAGS;
        let mut optional = self.diffusion.map_or(String::new(), |d| {
            format!(" {} {:?} {} {}", f[0], d.delta, f[1], d.form)
        });
        if let Some((pb, dt)) = self.transport {
            optional += &format!(" {} {pb:?} {} {dt:?}", f[2], f[3]);
        }
        if self.smoothing == Smoothing::GradH {
            optional += &format!(" {} {}", f[4], self.smoothing);
        }
        if let Some(c) = &self.total_lagrangian {
            optional += &format!(
                " {} total-lagrangian {} {:?} {} {} {} {:?}",
                f[5], f[6], c.hourglass, f[7], c.law, f[8], c.poisson_ratio
            );
        }
        format!(
            "--kernel {} --lattice {} --spacing {} --stress {} --k-samples {} --branch {}",
            kernels.join(","),
            self.lattice,
            self.spacing.text(),
            self.stress.text(),
            self.k_samples,
            self.branch
                .to_possible_value()
                .expect("no branch is skipped")
                .get_name()
        ) + &optional
    }

    /// Parses a canonical text ([`Self::text`]); the text must be exactly canonical (each flag
    /// once, in order), so equal sweeps have equal texts.
    pub fn parse(text: &str) -> Result<MapSweep, ShardError> {
        let all: Vec<&str> = text.split(' ').collect();
        let n = 2 * SPEC_FLAGS.len();
        let (tokens, extra) = all.split_at(all.len().min(n));
        if tokens.len() != n || tokens.iter().step_by(2).ne(SPEC_FLAGS.iter()) {
            return Err(ShardError::SpecFlags);
        }
        let (diffusion, transport, smoothing, total_lagrangian) =
            parse_optional(extra).ok_or(ShardError::SpecFlags)?;
        let v = |i: usize| tokens[2 * i + 1];
        let kernels = v(0)
            .split(',')
            .map(|k| k.trim().parse())
            .collect::<Result<Vec<KernelName>, _>>()?;
        let lattice: LatticeName = v(1).parse()?;
        let (spacing, stress) = (Sweep::spacing(v(2))?, Sweep::stress(v(3))?);
        let k_samples: u32 = v(4)
            .parse()
            .ok()
            .filter(|k| (1..=MAX_K_RESOLUTION).contains(k))
            .ok_or_else(|| ShardError::KSamples {
                text: v(4).to_string(),
            })?;
        let branch = Branch::from_str(v(5), false).map_err(|_| ShardError::Branch {
            text: v(5).to_string(),
        })?;
        let sweep = MapSweep {
            kernels,
            lattice,
            spacing,
            stress,
            k_samples,
            branch,
            diffusion,
            transport,
            smoothing,
            total_lagrangian,
        };
        let canonical = sweep.text();
        if canonical != text {
            return Err(ShardError::NotCanonical { canonical });
        }
        Ok(sweep)
    }
}

/// A sweep's optional parts: δ-SPH's diffusion, the transport velocity's `(p_b, Δt)` and the
/// smoothing, total Lagrangian SPH's parameters.
type Optional = (
    Option<DensityDiffusion>,
    Option<(f64, f64)>,
    Smoothing,
    Option<TotalLagrangianChoice>,
);

/// The optional flag pairs of a sweep's text ([`OPTIONAL_FLAGS`], in order): δ-SPH's
/// `(δ, form)`, the transport velocity's `(p_b, Δt)`, then `--smoothing grad-h`; `None` for
/// anything else.
fn parse_optional(extra: &[&str]) -> Option<Optional> {
    let f = OPTIONAL_FLAGS;
    let mut rest = extra;
    let mut diffusion = None;
    if let [f0, delta, f1, form, tail @ ..] = rest
        && *f0 == f[0]
        && *f1 == f[1]
    {
        diffusion = Some(DensityDiffusion {
            delta: crate::limits::density_diffusion(delta).ok()?,
            form: DiffusionForm::from_str(form, false).ok()?,
        });
        rest = tail;
    }
    let mut transport = None;
    if let [f2, pb, f3, dt, tail @ ..] = rest
        && *f2 == f[2]
        && *f3 == f[3]
    {
        transport = Some((
            crate::limits::background_pressure(pb).ok()?,
            crate::limits::time_step(dt).ok()?,
        ));
        rest = tail;
    }
    let mut smoothing = Smoothing::Fixed;
    if let [f4, name, tail @ ..] = rest
        && *f4 == f[4]
        && *name == "grad-h"
    {
        smoothing = Smoothing::GradH;
        rest = tail;
    }
    let mut total_lagrangian = None;
    if let [f5, name, f6, c, f7, law, f8, nu, tail @ ..] = rest
        && (*f5, *name, *f6, *f7, *f8) == (f[5], "total-lagrangian", f[6], f[7], f[8])
    {
        total_lagrangian = Some(TotalLagrangianChoice {
            hourglass: crate::limits::hourglass(c).ok()?,
            law: Constitutive::from_str(law, false).ok()?,
            poisson_ratio: crate::limits::poisson_ratio(nu).ok()?,
        });
        rest = tail;
    }
    rest.is_empty()
        .then_some((diffusion, transport, smoothing, total_lagrangian))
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
    /// The canonical spec text ([`MapSweep::text`]).
    pub spec: String,
}

/// How a shard file's first line starts.
pub const SHARD_PREFIX: &str = "# sphstab map shard ";

impl ShardLine {
    /// The first line of shard `shard` of `sweep`, checking that the map has at least N rows.
    pub fn new(sweep: &MapSweep, shard: Shard) -> Result<ShardLine, ShardError> {
        let total = sweep.rows()?;
        if shard.count > total {
            return Err(ShardError::MoreShardsThanRows { shard, rows: total });
        }
        let spec = sweep.text();
        Ok(ShardLine {
            shard,
            rows: shard_rows(shard, total),
            total,
            fingerprint: fnv1a(spec.as_bytes()),
            spec,
        })
    }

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
    pub fn parse(line: &str) -> Result<(ShardLine, MapSpec), ShardError> {
        let rest = line
            .strip_prefix(SHARD_PREFIX)
            .ok_or(ShardError::NoPrefix)?;
        let malformed = || ShardError::Malformed {
            line: line.to_string(),
        };
        let (head, spec) = rest.split_once(": ").ok_or_else(malformed)?;
        let (head, fp) = head.split_once(", spec ").ok_or_else(malformed)?;
        let (i_n, rows) = head.split_once(" rows ").ok_or_else(malformed)?;
        let (range, total) = rows.split_once(" of ").ok_or_else(malformed)?;
        let (a, b) = range.split_once("..").ok_or_else(malformed)?;
        let num = |t: &str| t.parse::<u64>().map_err(|_| malformed());
        let shard: Shard = i_n.parse().map_err(|e| ShardError::BadShard(Box::new(e)))?;
        let (a, b, total) = (num(a)?, num(b)?, num(total)?);
        let fingerprint = (fp.len() == 16)
            .then(|| u64::from_str_radix(fp, 16).ok())
            .flatten()
            .ok_or_else(malformed)?;
        let actual = fnv1a(spec.as_bytes());
        if actual != fingerprint {
            return Err(ShardError::Fingerprint {
                given: fp.to_string(),
                actual,
            });
        }
        let map = MapSweep::parse(spec)?.spec();
        let cells = (map.kernels.len() as u128)
            * (map.spacings.len() as u128)
            * (map.stresses.len() as u128);
        if u128::from(total) != cells {
            return Err(ShardError::RowCount {
                given: total,
                rows: cells,
            });
        }
        let rows = shard_rows(shard, total);
        if shard.count > total || a != rows.start + 1 || b != rows.end {
            return Err(ShardError::NotTheShardsRows {
                from: a,
                to: b,
                rows: total,
                shard,
            });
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

/// A computed shard: its first line and its cells.
#[derive(Debug, Clone)]
pub struct ShardFile {
    /// The first line.
    pub line: ShardLine,
    /// The spec's points.
    pub spec: MapSpec,
    /// The shard's cells, in row order.
    pub cells: Vec<MapCell>,
}

impl ShardFile {
    /// The file's text: the first line, the CSV header and the rows.
    pub fn text(&self) -> String {
        self.line.text() + "\n" + &csv(&self.spec, &self.cells)
    }
}

/// Computes shard `shard` of `sweep` ([`compute_cells`] of its [`shard_rows`]), reporting
/// (kernel, spacing) rows finished to `progress`.
pub fn compute_shard(
    sweep: &MapSweep,
    shard: Shard,
    progress: &dyn Progress,
) -> Result<ShardFile, MapError> {
    let line = ShardLine::new(sweep, shard)?;
    let spec = sweep.spec();
    let cells = compute_cells(
        &spec,
        line.rows.start as usize..line.rows.end as usize,
        progress,
    )?;
    Ok(ShardFile { line, spec, cells })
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
/// [`super::map::growth_map`]'s row computation as sub-maps of the same kernel, lattice,
/// k-samples and branch (the lattice sums, k-samples and modal parts of a row depend on nothing
/// else); a partial row is a sub-map of its stresses on the square, hexagonal and 3D lattices,
/// where each stress's cell is computed on its own, and of all stresses, trimmed, on the chain,
/// whose row is the lower envelope over the row's stresses. The pieces run in parallel;
/// `progress` counts the sub-maps' (kernel, spacing) rows.
pub fn compute_cells(
    spec: &MapSpec,
    cells: Range<usize>,
    progress: &dyn Progress,
) -> Result<Vec<MapCell>, MapError> {
    if cells.len() > MAX_CELLS {
        return Err(ShardError::TooManyCells { cells: cells.len() }.into());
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
    let rows: u64 = pieces.iter().map(|p| p.spec.spacings.len() as u64).sum();
    let done = AtomicU64::new(0);
    let tick = || progress.advance(done.fetch_add(1, Ordering::Relaxed) + 1, Some(rows));
    let parts: Vec<Vec<MapCell>> = pieces
        .par_iter()
        .map(|p| {
            growth_map_rows(&p.spec, &tick, &|| true)
                .map(|c| c.into_iter().skip(p.skip).take(p.take).collect())
        })
        .collect::<Result<_, _>>()?;
    Ok(parts.into_iter().flatten().collect())
}

/// The CSV header line of a map (with its newline):
/// `kernel,lattice,spacing,stress,growth_rate,k1[,k2[,k3]],omega2_min`.
pub fn csv_header(lattice: LatticeName) -> String {
    let mut out = String::from("kernel,lattice,spacing,stress,growth_rate");
    for i in 1..=lattice.dim() {
        let _ = write!(out, ",k{i}");
    }
    out + ",omega2_min\n"
}

/// The CSV text of a map (numbers in Rust's shortest round-trip form).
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_published_test_vectors() {
        // From the FNV reference test suite (isthe.com/chongo/tech/comp/fnv): "" and "a".
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn shards_tile_the_rows_in_order_and_are_balanced() {
        for rows in [1u64, 7, 70, 1000] {
            for count in 1..=rows.min(13) {
                let mut next = 0;
                for index in 1..=count {
                    let r = shard_rows(Shard { index, count }, rows);
                    assert_eq!(r.start, next);
                    let len = r.end - r.start;
                    assert!(len == rows / count || len == rows.div_ceil(count));
                    next = r.end;
                }
                assert_eq!(next, rows);
            }
        }
    }

    #[test]
    fn a_shard_line_round_trips_and_a_damaged_one_is_refused() {
        let sweep = MapSweep {
            kernels: vec![KernelName::CubicSpline, KernelName::WendlandC2],
            lattice: LatticeName::Chain,
            spacing: Sweep::spacing("0.5:1.5:7").unwrap(),
            stress: Sweep::stress("-0.2:0.2:5").unwrap(),
            k_samples: 4,
            branch: Branch::All,
            diffusion: None,
            transport: None,
            smoothing: Smoothing::GradH,
            total_lagrangian: None,
        };
        let line = ShardLine::new(&sweep, Shard { index: 2, count: 3 }).unwrap();
        assert_eq!((line.rows.clone(), line.total), (23..46, 70));
        let (back, spec) = ShardLine::parse(&line.text()).unwrap();
        assert_eq!(back, line);
        assert_eq!(spec.spacings, sweep.spec().spacings);
        let damaged = line.text().replace("0.5:1.5:7", "0.5:1.6:7");
        assert!(matches!(
            ShardLine::parse(&damaged),
            Err(ShardError::Fingerprint { .. })
        ));
        assert_eq!(
            ShardLine::new(
                &sweep,
                Shard {
                    index: 1,
                    count: 71
                }
            ),
            Err(ShardError::MoreShardsThanRows {
                shard: Shard {
                    index: 1,
                    count: 71
                },
                rows: 70
            })
        );
        assert!(matches!(
            "0/3".parse::<Shard>(),
            Err(ShardError::OutOfRange { .. })
        ));
        assert!(matches!(
            "3".parse::<Shard>(),
            Err(ShardError::NotAShard { .. })
        ));
    }
}
