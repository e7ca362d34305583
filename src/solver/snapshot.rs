//! Particle configurations read back: the solver's `.vtu` snapshots (point data `mass`,
//! `density`, `stress`, as [`super::output`] writes them) and CSV files with a header naming
//! the columns `x`, `y`, `z` (the ones the dimension needs), `mass`, `density`, `stress` (the
//! isotropic stress, positive in tension) and optionally `h` (one value for every particle).

use std::path::Path;

use crate::lattice::Vec3;

/// A configuration: positions and the per-particle state.
#[derive(Clone, Debug, PartialEq)]
pub struct Configuration {
    /// Dimension (from the CSV's columns, or the extent of a snapshot's points).
    pub dim: usize,
    /// Positions.
    pub x: Vec<Vec3>,
    /// Masses.
    pub m: Vec<f64>,
    /// Densities.
    pub rho: Vec<f64>,
    /// Isotropic stresses.
    pub sigma: Vec<f64>,
    /// The smoothing length, if the file gives one.
    pub h: Option<f64>,
}

/// A file that cannot be read as a configuration: one line naming the file and the cause.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {message}")]
pub struct ReadError {
    /// The file.
    pub file: String,
    /// What is wrong.
    pub message: String,
}

/// Reads a `.vtu` snapshot or a `.csv` file (by extension).
pub fn read_configuration(path: &Path) -> Result<Configuration, ReadError> {
    let err = |message: String| ReadError {
        file: path.display().to_string(),
        message,
    };
    let c = match path.extension().and_then(|e| e.to_str()) {
        Some("vtu") => read_vtu(path).map_err(err)?,
        Some("csv") => {
            let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
            parse_csv(&text).map_err(err)?
        }
        _ => {
            return Err(err(
                "unknown kind of input (expected a scene .toml, a snapshot .vtu or a .csv)".into(),
            ));
        }
    };
    if c.x.is_empty() {
        return Err(err("no particles".into()));
    }
    for (i, ((&m, &r), &s)) in c.m.iter().zip(&c.rho).zip(&c.sigma).enumerate() {
        if !(m.is_finite() && m > 0.0 && r.is_finite() && r > 0.0 && s.is_finite()) {
            return Err(err(format!(
                "particle {i}: mass {m}, density {r}, stress {s} (expected mass > 0, density > 0, finite stress)"
            )));
        }
    }
    Ok(c)
}

/// Parses the CSV text (module docs).
pub fn parse_csv(text: &str) -> Result<Configuration, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or("empty file")?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let col = |n: &str| names.iter().position(|c| *c == n);
    let need = |n: &str| col(n).ok_or(format!("line 1: no column `{n}` (header: {header})"));
    let dim = match (col("y"), col("z")) {
        (None, _) => 1,
        (Some(_), None) => 2,
        _ => 3,
    };
    let axes: Vec<usize> = ["x", "y", "z"][..dim]
        .iter()
        .map(|a| need(a))
        .collect::<Result<_, _>>()?;
    let (cm, cr, cs) = (need("mass")?, need("density")?, need("stress")?);
    let ch = col("h");
    let mut c = Configuration {
        dim,
        x: Vec::new(),
        m: Vec::new(),
        rho: Vec::new(),
        sigma: Vec::new(),
        h: None,
    };
    for (n, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let num = |k: usize| -> Result<f64, String> {
            let cell = cells
                .get(k)
                .ok_or(format!("line {}: too few columns", n + 1))?;
            cell.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or(format!(
                    "line {}: `{cell}` in column `{}` is not a finite number",
                    n + 1,
                    names[k]
                ))
        };
        let mut x = [0.0; 3];
        for (a, &k) in axes.iter().enumerate() {
            x[a] = num(k)?;
        }
        c.x.push(x);
        c.m.push(num(cm)?);
        c.rho.push(num(cr)?);
        c.sigma.push(num(cs)?);
        if let Some(k) = ch {
            let h = num(k)?;
            if c.h.is_some_and(|h0| h0 != h) || h <= 0.0 {
                return Err(format!(
                    "line {}: h = {h} (the solver takes one h > 0 for every particle)",
                    n + 1
                ));
            }
            c.h = Some(h);
        }
    }
    Ok(c)
}

fn read_vtu(path: &Path) -> Result<Configuration, String> {
    use vtkio::model::{Attribute, DataSet, Piece};
    let vtk = vtkio::Vtk::import(path).map_err(|e| format!("not a readable VTK file: {e}"))?;
    let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
        return Err("not an unstructured grid (expected a sphstab snapshot)".into());
    };
    let Some(Piece::Inline(piece)) = pieces.into_iter().next() else {
        return Err("no inline piece (expected a sphstab snapshot)".into());
    };
    let points: Vec<f64> = piece
        .points
        .cast_into::<f64>()
        .ok_or("points are not numbers")?;
    let field = |name: &str| -> Result<Vec<f64>, String> {
        piece
            .data
            .point
            .iter()
            .find_map(|a| match a {
                Attribute::DataArray(d) if d.name == name => d.data.clone().cast_into::<f64>(),
                _ => None,
            })
            .ok_or(format!(
                "no point data `{name}` (expected a sphstab snapshot)"
            ))
    };
    let x: Vec<Vec3> = points.chunks(3).map(|p| [p[0], p[1], p[2]]).collect();
    let dim = if x.iter().any(|p| p[2] != 0.0) {
        3
    } else if x.iter().any(|p| p[1] != 0.0) {
        2
    } else {
        1
    };
    let (m, rho, sigma) = (field("mass")?, field("density")?, field("stress")?);
    if m.len() != x.len() || rho.len() != x.len() || sigma.len() != x.len() {
        return Err("point data and points differ in length".into());
    }
    Ok(Configuration {
        dim,
        x,
        m,
        rho,
        sigma,
        h: None,
    })
}
