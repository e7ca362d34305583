//! Particle CSV: a header naming the columns, then one particle a row, every cell a number.
//!
//! sphstab's own column names are `x`, `y`, `z` (the ones the dimension needs: a file with a
//! `y` column is 2D, with a `z` column 3D), `mass`, `density`, `stress` (the isotropic stress,
//! positive in tension) and optionally `h`; any other names are read through the field map and
//! the defaults of [`super::Quantity::defaults`] (so PySPH-like `x,y,m,rho,p,h` works too).

use std::collections::BTreeMap;
use std::path::Path;

use super::{FieldMap, NamedArrays, Quantity, Snapshot, SnapshotError};

/// Reads the CSV file at `path` (module docs).
pub fn read(path: &Path, fields: &FieldMap) -> Result<Snapshot, SnapshotError> {
    let source = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| SnapshotError::Unreadable {
        file: source.clone(),
        message: e.to_string(),
    })?;
    parse(&source, &text, fields)
}

/// Parses CSV `text` of the file `source` (module docs).
pub fn parse(source: &str, text: &str, fields: &FieldMap) -> Result<Snapshot, SnapshotError> {
    let csv_err = |line: usize, message: String| SnapshotError::Csv {
        file: source.into(),
        line,
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or_else(|| {
        csv_err(
            1,
            "empty file (expected a header naming the columns)".into(),
        )
    })?;
    let names: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for (n, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err(csv_err(
                n + 1,
                format!(
                    "{} columns, the header {} ({header})",
                    cells.len(),
                    names.len()
                ),
            ));
        }
        for ((column, cell), name) in columns.iter_mut().zip(&cells).zip(&names) {
            let v = cell.parse::<f64>().map_err(|_| {
                csv_err(
                    n + 1,
                    format!("`{cell}` in column `{name}` is not a number"),
                )
            })?;
            column.push(v);
        }
    }
    let arrays: BTreeMap<String, Vec<f64>> = names.into_iter().zip(columns).collect();
    let named = NamedArrays {
        source,
        arrays: &arrays,
        others: &[],
        fields,
    };
    let x = named.positions()?;
    let dim = if named.find(Quantity::Z)?.is_some() {
        3
    } else if named.find(Quantity::Y)?.is_some() {
        2
    } else {
        1
    };
    named.assemble(dim, x)
}
