//! `sphstab merge`: joins the shard files of `sphstab map --shard I/N` into the map's CSV.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

use super::CliError;
use super::map::{SHARD_PREFIX, ShardLine, csv_header};
use crate::io::{OutputError, write_with};
use crate::plot::{map::MapFigure, save};
use crate::stability::map::{MapCell, MapSpec};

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
}

fn bad(path: &Path, problem: impl std::fmt::Display) -> CliError {
    CliError::BadInput(format!("{}: {problem}", path.display()))
}

/// Reads one line (without its `\n`); `None` at the end of the file.
fn next_line(
    path: &Path,
    reader: &mut impl BufRead,
    buf: &mut String,
    line: u64,
) -> Result<Option<usize>, CliError> {
    buf.clear();
    match reader.read_line(buf) {
        Ok(0) => Ok(None),
        Ok(n) => {
            if buf.ends_with('\n') {
                buf.pop();
            }
            Ok(Some(n))
        }
        Err(e) if e.kind() == std::io::ErrorKind::InvalidData => {
            Err(bad(path, format!("line {line} is not UTF-8 text")))
        }
        Err(e) => Err(bad(path, format!("cannot read: {e}"))),
    }
}

fn open(path: &Path) -> Result<BufReader<File>, CliError> {
    File::open(path)
        .map(BufReader::new)
        .map_err(|e| bad(path, format!("cannot read: {e}")))
}

/// A part's first two lines, checked: its shard line and its spec.
fn head(path: &Path) -> Result<(ShardLine, MapSpec), CliError> {
    let mut r = open(path)?;
    let mut buf = String::new();
    if next_line(path, &mut r, &mut buf, 1)?.is_none() || !buf.starts_with(SHARD_PREFIX) {
        return Err(bad(
            path,
            format!(
                "not a shard of `sphstab map --shard I/N` (its first line is not \
                 '{SHARD_PREFIX}I/N ...')"
            ),
        ));
    }
    let (line, spec) =
        ShardLine::parse(&buf).map_err(|e| bad(path, format!("bad shard line: {e}")))?;
    let header = csv_header(spec.lattice);
    let header = header.trim_end();
    if next_line(path, &mut r, &mut buf, 2)?.is_none() || buf != header {
        return Err(bad(
            path,
            format!("line 2 is not the map's CSV header '{header}'"),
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

/// Copies the rows of one part to `out`, checking their count and prefixes (and keeping the
/// cells when `cells` is given).
fn copy_rows(
    path: &Path,
    line: &ShardLine,
    spec: &MapSpec,
    out: &mut impl Write,
    tmp: &Path,
    mut cells: Option<&mut Vec<MapCell>>,
) -> Result<(), CliError> {
    let mut r = open(path)?;
    let mut buf = String::new();
    for n in 1..=2 {
        next_line(path, &mut r, &mut buf, n)?;
    }
    let fields = 6 + spec.lattice.dim();
    let write_err = |source| {
        CliError::from(OutputError {
            path: tmp.to_path_buf(),
            source,
        })
    };
    let expected = line.rows.end - line.rows.start;
    let (mut g, mut n) = (line.rows.start, 3);
    while next_line(path, &mut r, &mut buf, n)?.is_some() {
        if g == line.rows.end {
            return Err(bad(
                path,
                format!("has more than the {expected} rows its first line announces"),
            ));
        }
        let prefix = row_prefix(spec, g);
        let parts: Vec<&str> = buf.split(',').collect();
        if !buf.starts_with(&prefix) || parts.len() != fields {
            return Err(bad(
                path,
                format!(
                    "line {n} is not the map's row {} ({fields} fields starting '{prefix}')",
                    g + 1
                ),
            ));
        }
        if let Some(c) = cells.as_deref_mut() {
            c.push(
                cell(spec, g, &parts).ok_or_else(|| {
                    bad(path, format!("line {n} has a field that is not a number"))
                })?,
            );
        }
        out.write_all(buf.as_bytes()).map_err(write_err)?;
        out.write_all(b"\n").map_err(write_err)?;
        g += 1;
        n += 1;
    }
    if g != line.rows.end {
        return Err(bad(
            path,
            format!(
                "has {} rows, its first line announces {expected}",
                g - line.rows.start
            ),
        ));
    }
    Ok(())
}

/// Runs `sphstab merge`.
pub fn run(a: &Args) -> Result<(), CliError> {
    // Every part's first lines, then the set of shards, before anything is written.
    let mut first: Option<(&Path, ShardLine, MapSpec)> = None;
    let mut by_index: BTreeMap<u64, (&Path, ShardLine)> = BTreeMap::new();
    for path in &a.parts {
        let (line, spec) = head(path)?;
        if let Some((p0, l0, _)) = &first {
            if line.fingerprint != l0.fingerprint {
                return Err(bad(
                    path,
                    format!(
                        "spec {:016x} differs from {}'s spec {:016x} (shards of different maps: \
                         '{}' against '{}')",
                        line.fingerprint,
                        p0.display(),
                        l0.fingerprint,
                        line.spec,
                        l0.spec
                    ),
                ));
            }
            if line.shard.count != l0.shard.count {
                return Err(bad(
                    path,
                    format!(
                        "shard {}/{}, but {} is shard {}/{} (the parts split the map into \
                         different numbers of shards)",
                        line.shard.index,
                        line.shard.count,
                        p0.display(),
                        l0.shard.index,
                        l0.shard.count
                    ),
                ));
            }
        }
        if let Some((other, _)) = by_index.get(&line.shard.index) {
            return Err(bad(
                path,
                format!(
                    "duplicate shard {}/{} (also given as {})",
                    line.shard.index,
                    line.shard.count,
                    other.display()
                ),
            ));
        }
        if first.is_none() {
            first = Some((path, line.clone(), spec));
        }
        by_index.insert(line.shard.index, (path, line));
    }
    let (p0, l0, spec) = first.expect("clap requires at least one part");
    // The figure holds every cell in memory: at most as many as one unsharded map.
    if a.plot.is_some() && l0.total > super::map::MAX_CELLS as u64 {
        return Err(CliError::BadInput(format!(
            "--plot: the map has {} rows, more than the limit {} of one figure (merge without \
             --plot)",
            l0.total,
            super::map::MAX_CELLS
        )));
    }
    let n = l0.shard.count;
    if let Some(missing) = (1..=n).find(|i| !by_index.contains_key(i)) {
        let rows = super::map::shard_rows(
            super::map::Shard {
                index: missing,
                count: n,
            },
            l0.total,
        );
        return Err(CliError::BadInput(format!(
            "shard {missing}/{n} (rows {}..{} of {}) is missing: {} part(s) given for the {n} \
             shards of {}'s map",
            rows.start + 1,
            rows.end,
            l0.total,
            by_index.len(),
            p0.display()
        )));
    }
    let mut cells = a.plot.as_ref().map(|_| Vec::new());
    write_with(&a.out, |tmp| -> Result<(), CliError> {
        let file = File::create(tmp).map_err(|source| OutputError {
            path: tmp.to_path_buf(),
            source,
        })?;
        let mut out = BufWriter::new(file);
        let to_output = |source| OutputError {
            path: tmp.to_path_buf(),
            source,
        };
        out.write_all(csv_header(spec.lattice).as_bytes())
            .map_err(to_output)?;
        for (path, line) in by_index.values() {
            copy_rows(path, line, &spec, &mut out, tmp, cells.as_mut())?;
        }
        out.into_inner()
            .map_err(|e| to_output(e.into_error()))?
            .sync_all()
            .map_err(to_output)?;
        Ok(())
    })?;
    eprintln!("wrote {} ({n} shards, {} rows)", a.out.display(), l0.total);
    if let (Some(p), Some(cells)) = (&a.plot, &cells) {
        for f in save(&MapFigure::new(&spec, cells), &p.with_extension(""))? {
            eprintln!("wrote {}", f.display());
        }
    }
    Ok(())
}
