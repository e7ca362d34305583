//! Joining the shard files of a map ([`super::shard`]) into the map's CSV.
//!
//! [`merge`] checks that every part is a shard file of the same spec (the fingerprint of the
//! first line), that each of the shards 1..N is given exactly once, and that each part holds
//! its rows (count, and the kernel, lattice, spacing and stress of each); then it writes the
//! rows in shard order under the CSV header, atomically: the file the unsharded map gives, byte
//! for byte. On any problem nothing is written.
//!
//! [`existing_shard`] applies the same checks to one file, to tell whether a shard already
//! written (by an earlier, interrupted sweep) is complete and can be kept.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

use super::map::{MAX_CELLS, MapCell, MapSpec};
use super::shard::{SHARD_PREFIX, Shard, ShardError, ShardLine, csv_header, shard_rows};
use crate::io::{OutputError, write_with};

/// What is wrong with one part.
#[derive(Debug, thiserror::Error)]
pub enum PartError {
    /// A line that is not UTF-8.
    #[error("line {line} is not UTF-8 text")]
    NotUtf8 {
        /// 1-based line number.
        line: u64,
    },
    /// The file cannot be read.
    #[error("cannot read: {0}")]
    Read(std::io::Error),
    /// The first line is not a shard line.
    #[error(
        "not a shard of `sphstab map --shard I/N` (its first line is not '{SHARD_PREFIX}I/N ...')"
    )]
    NotAShard,
    /// The shard line is damaged.
    #[error("bad shard line: {0}")]
    BadLine(ShardError),
    /// Line 2 is not the CSV header.
    #[error("line 2 is not the map's CSV header '{header}'")]
    Header {
        /// The header expected.
        header: String,
    },
    /// More rows than the first line announces.
    #[error("has more than the {expected} rows its first line announces")]
    TooManyRows {
        /// Rows announced.
        expected: u64,
    },
    /// Fewer rows than the first line announces.
    #[error("has {found} rows, its first line announces {expected}")]
    TooFewRows {
        /// Rows found.
        found: u64,
        /// Rows announced.
        expected: u64,
    },
    /// A row that is not the map's row at its place.
    #[error("line {line} is not the map's row {row} ({fields} fields starting '{prefix}')")]
    NotTheRow {
        /// 1-based line number.
        line: u64,
        /// 1-based row of the map.
        row: u64,
        /// Fields a row has.
        fields: usize,
        /// How the row starts.
        prefix: String,
    },
    /// A row with a field that is not a number.
    #[error("line {line} has a field that is not a number")]
    NotANumber {
        /// 1-based line number.
        line: u64,
    },
    /// The last line has no newline: the file was cut short.
    #[error("line {line}, its last, ends without a newline (the file was cut short)")]
    NoNewline {
        /// 1-based line number.
        line: u64,
    },
    /// A shard of another map than the first part's.
    #[error(
        "spec {fingerprint:016x} differs from {}'s spec {first_fingerprint:016x} (shards of \
         different maps: '{spec}' against '{first_spec}')",
        first.display()
    )]
    OtherMap {
        /// This part's fingerprint.
        fingerprint: u64,
        /// The first part.
        first: PathBuf,
        /// The first part's fingerprint.
        first_fingerprint: u64,
        /// This part's spec.
        spec: String,
        /// The first part's spec.
        first_spec: String,
    },
    /// A part of a split into another number of shards.
    #[error(
        "shard {}/{}, but {} is shard {}/{} (the parts split the map into different numbers of \
         shards)",
        shard.index, shard.count, first.display(), first_shard.index, first_shard.count
    )]
    OtherCount {
        /// This part's shard.
        shard: Shard,
        /// The first part.
        first: PathBuf,
        /// The first part's shard.
        first_shard: Shard,
    },
    /// A shard given twice.
    #[error(
        "duplicate shard {}/{} (also given as {})",
        shard.index, shard.count, other.display()
    )]
    Duplicate {
        /// The shard.
        shard: Shard,
        /// The other part holding it.
        other: PathBuf,
    },
}

/// Why shards cannot be merged.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// One part is bad.
    #[error("{}: {problem}", path.display())]
    Part {
        /// The part.
        path: PathBuf,
        /// What is wrong with it.
        problem: PartError,
    },
    /// A shard is not among the parts.
    #[error(
        "shard {}/{} (rows {}..{} of {total}) is missing: {given} part(s) given for the {} \
         shards of {}'s map",
        shard.index, shard.count, rows.start + 1, rows.end, shard.count, first.display()
    )]
    Missing {
        /// The missing shard.
        shard: Shard,
        /// Its rows (0-based, half-open).
        rows: std::ops::Range<u64>,
        /// Rows of the map.
        total: u64,
        /// Parts given.
        given: usize,
        /// The first part.
        first: PathBuf,
    },
    /// The cells were asked for, but the map has more than [`MAX_CELLS`].
    #[error("the map has {rows} rows, more than the limit {MAX_CELLS} of cells held in memory")]
    TooManyCells {
        /// Rows of the map.
        rows: u64,
    },
    /// No parts.
    #[error("no parts to merge")]
    NoParts,
    /// The merged file cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// A merged map.
#[derive(Debug, Clone)]
pub struct Merged {
    /// Number of shards joined.
    pub shards: u64,
    /// Rows written.
    pub rows: u64,
    /// The map's spec, rebuilt from the shard lines.
    pub spec: MapSpec,
    /// The cells, when asked for.
    pub cells: Option<Vec<MapCell>>,
}

fn bad(path: &Path, problem: PartError) -> MergeError {
    MergeError::Part {
        path: path.to_path_buf(),
        problem,
    }
}

/// Reads one line (without its `\n`); `None` at the end of the file. A line without its
/// `\n` (the last line of a file cut short) is refused.
fn next_line(
    path: &Path,
    reader: &mut impl BufRead,
    buf: &mut String,
    line: u64,
) -> Result<Option<usize>, MergeError> {
    buf.clear();
    match reader.read_line(buf) {
        Ok(0) => Ok(None),
        Ok(n) => {
            if buf.pop() != Some('\n') {
                return Err(bad(path, PartError::NoNewline { line }));
            }
            Ok(Some(n))
        }
        Err(e) if e.kind() == std::io::ErrorKind::InvalidData => {
            Err(bad(path, PartError::NotUtf8 { line }))
        }
        Err(e) => Err(bad(path, PartError::Read(e))),
    }
}

fn open(path: &Path) -> Result<BufReader<File>, MergeError> {
    File::open(path)
        .map(BufReader::new)
        .map_err(|e| bad(path, PartError::Read(e)))
}

/// A part's first two lines, checked: its shard line and its spec.
fn head(path: &Path) -> Result<(ShardLine, MapSpec), MergeError> {
    let mut r = open(path)?;
    let mut buf = String::new();
    if next_line(path, &mut r, &mut buf, 1)?.is_none() || !buf.starts_with(SHARD_PREFIX) {
        return Err(bad(path, PartError::NotAShard));
    }
    let (line, spec) = ShardLine::parse(&buf).map_err(|e| bad(path, PartError::BadLine(e)))?;
    let header = csv_header(spec.lattice);
    let header = header.trim_end();
    if next_line(path, &mut r, &mut buf, 2)?.is_none() || buf != header {
        return Err(bad(
            path,
            PartError::Header {
                header: header.to_string(),
            },
        ));
    }
    Ok((line, spec))
}

/// The start of the CSV row of cell `g` (row-major kernel × spacing × stress):
/// `kernel,lattice,spacing,stress,`.
fn row_prefix(spec: &MapSpec, g: u64) -> String {
    let (nq, ns) = (spec.spacings.len() as u64, spec.stresses.len() as u64);
    let (k, q, s) = (g / (nq * ns), g / ns % nq, g % ns);
    format!(
        "{},{},{},{},",
        spec.kernels[k as usize],
        spec.lattice,
        spec.spacings[q as usize],
        spec.stresses[s as usize]
    )
}

/// The cell of a row already checked to start with its prefix.
fn cell(spec: &MapSpec, g: u64, fields: &[&str]) -> Option<MapCell> {
    let (nq, ns) = (spec.spacings.len() as u64, spec.stresses.len() as u64);
    let d = spec.lattice.dim();
    let num = |i: usize| fields.get(i)?.parse::<f64>().ok();
    let mut k = [0.0; 3];
    for (a, x) in k.iter_mut().enumerate().take(d) {
        *x = num(5 + a)?;
    }
    Some(MapCell {
        kernel: spec.kernels[(g / (nq * ns)) as usize],
        spacing: spec.spacings[(g / ns % nq) as usize],
        stress: spec.stresses[(g % ns) as usize],
        growth_rate: num(4)?,
        omega2_min: num(5 + d)?,
        k,
    })
}

/// Copies the rows of one part to `out` (the temporary file `tmp`), checking their count and
/// prefixes, and with `numbers` or `cells` that every field after the prefix is a number
/// (keeping the cells when `cells` is given).
fn copy_rows(
    path: &Path,
    line: &ShardLine,
    spec: &MapSpec,
    out: &mut impl Write,
    tmp: &Path,
    numbers: bool,
    mut cells: Option<&mut Vec<MapCell>>,
) -> Result<(), MergeError> {
    let mut r = open(path)?;
    let mut buf = String::new();
    for n in 1..=2 {
        next_line(path, &mut r, &mut buf, n)?;
    }
    let fields = 6 + spec.lattice.dim();
    let write_err = |source| {
        MergeError::from(OutputError {
            path: tmp.to_path_buf(),
            source,
        })
    };
    let expected = line.rows.end - line.rows.start;
    let (mut g, mut n) = (line.rows.start, 3);
    while next_line(path, &mut r, &mut buf, n)?.is_some() {
        if g == line.rows.end {
            return Err(bad(path, PartError::TooManyRows { expected }));
        }
        let prefix = row_prefix(spec, g);
        let parts: Vec<&str> = buf.split(',').collect();
        if !buf.starts_with(&prefix) || parts.len() != fields {
            return Err(bad(
                path,
                PartError::NotTheRow {
                    line: n,
                    row: g + 1,
                    fields,
                    prefix,
                },
            ));
        }
        if numbers || cells.is_some() {
            let c = cell(spec, g, &parts)
                .ok_or_else(|| bad(path, PartError::NotANumber { line: n }))?;
            if let Some(cells) = cells.as_deref_mut() {
                cells.push(c);
            }
        }
        out.write_all(buf.as_bytes()).map_err(write_err)?;
        out.write_all(b"\n").map_err(write_err)?;
        g += 1;
        n += 1;
    }
    if g != line.rows.end {
        return Err(bad(
            path,
            PartError::TooFewRows {
                found: g - line.rows.start,
                expected,
            },
        ));
    }
    Ok(())
}

/// Merges the shard files `parts` (any order) into the map's CSV at `out`, written atomically;
/// with `keep_cells` (at most [`MAX_CELLS`] rows) also returns the cells, e.g. for a figure.
/// Every part's first lines and the set of shards are checked before anything is written.
pub fn merge(parts: &[PathBuf], out: &Path, keep_cells: bool) -> Result<Merged, MergeError> {
    let mut first: Option<(&Path, ShardLine, MapSpec)> = None;
    let mut by_index: BTreeMap<u64, (&Path, ShardLine)> = BTreeMap::new();
    for path in parts {
        let (line, spec) = head(path)?;
        if let Some((p0, l0, _)) = &first {
            if line.fingerprint != l0.fingerprint {
                return Err(bad(
                    path,
                    PartError::OtherMap {
                        fingerprint: line.fingerprint,
                        first: p0.to_path_buf(),
                        first_fingerprint: l0.fingerprint,
                        spec: line.spec,
                        first_spec: l0.spec.clone(),
                    },
                ));
            }
            if line.shard.count != l0.shard.count {
                return Err(bad(
                    path,
                    PartError::OtherCount {
                        shard: line.shard,
                        first: p0.to_path_buf(),
                        first_shard: l0.shard,
                    },
                ));
            }
        }
        if let Some((other, _)) = by_index.get(&line.shard.index) {
            return Err(bad(
                path,
                PartError::Duplicate {
                    shard: line.shard,
                    other: other.to_path_buf(),
                },
            ));
        }
        if first.is_none() {
            first = Some((path, line.clone(), spec));
        }
        by_index.insert(line.shard.index, (path, line));
    }
    let (p0, l0, spec) = first.ok_or(MergeError::NoParts)?;
    // The cells are held in memory: at most as many as one unsharded map.
    if keep_cells && l0.total > MAX_CELLS as u64 {
        return Err(MergeError::TooManyCells { rows: l0.total });
    }
    let n = l0.shard.count;
    if let Some(missing) = (1..=n).find(|i| !by_index.contains_key(i)) {
        let shard = Shard {
            index: missing,
            count: n,
        };
        return Err(MergeError::Missing {
            shard,
            rows: shard_rows(shard, l0.total),
            total: l0.total,
            given: by_index.len(),
            first: p0.to_path_buf(),
        });
    }
    let mut cells = keep_cells.then(Vec::new);
    write_with(out, |tmp| -> Result<(), MergeError> {
        let to_output = |source| OutputError {
            path: tmp.to_path_buf(),
            source,
        };
        let file = File::create(tmp).map_err(to_output)?;
        let mut w = BufWriter::new(file);
        w.write_all(csv_header(spec.lattice).as_bytes())
            .map_err(to_output)?;
        for (path, line) in by_index.values() {
            copy_rows(path, line, &spec, &mut w, tmp, false, cells.as_mut())?;
        }
        w.into_inner()
            .map_err(|e| to_output(e.into_error()))?
            .sync_all()
            .map_err(to_output)?;
        Ok(())
    })?;
    Ok(Merged {
        shards: n,
        rows: l0.total,
        spec,
        cells,
    })
}

/// What the file at a shard's output path holds.
#[derive(Debug)]
pub enum Existing {
    /// No file.
    Absent,
    /// The shard, complete: its first line is the expected one, line 2 the CSV header, then
    /// exactly its rows, each the map's row at its place with numbers in every field, and a
    /// newline at the end.
    Complete,
    /// The expected first line, but the rest is not the complete shard.
    Incomplete(PartError),
    /// A shard file of another shard or another map.
    Other(ShardLine),
    /// Not a shard file (or one that cannot be read, or whose first lines are damaged).
    NotAShard(PartError),
}

/// Checks the file at `path` against the shard `expected` (its first line, e.g.
/// [`ShardLine::new`]): whether it is that shard, complete ([`Existing::Complete`]), with the
/// checks of [`merge`] and every field a number.
pub fn existing_shard(path: &Path, expected: &ShardLine) -> Existing {
    let problem = |e: MergeError| match e {
        MergeError::Part { problem, .. } => problem,
        e => PartError::Read(std::io::Error::other(e.to_string())),
    };
    match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Existing::Absent,
        Err(e) => return Existing::NotAShard(PartError::Read(e)),
        Ok(_) => {}
    }
    let (line, spec) = match head(path) {
        Ok(h) => h,
        Err(e) => return Existing::NotAShard(problem(e)),
    };
    if line != *expected {
        return Existing::Other(line);
    }
    let sink = &mut std::io::sink();
    match copy_rows(path, &line, &spec, sink, path, true, None) {
        Ok(()) => Existing::Complete,
        Err(e) => Existing::Incomplete(problem(e)),
    }
}
