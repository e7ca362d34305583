//! Particle snapshots written by other codes (and by sphstab itself), read into one validated
//! [`Snapshot`]: positions, masses, densities, the isotropic stress and, where the file has
//! them, the stress tensor and per-particle smoothing lengths.
//!
//! The formats, by the file's extension ([`read`]):
//! - `.hdf5`, `.h5`: PySPH's HDF5 output ([`pysph`]): `particles/<name>/arrays/<prop>`, one
//!   dataset per property;
//! - `.vtk` (legacy, ASCII or binary), `.vtp`, `.vtu` (XML): VTK files as DualSPHysics,
//!   ParaView and sphstab's own solver write them ([`vtk`]), positions from the points;
//! - `.csv`: a header naming the columns, one particle a row ([`csv`]).
//!
//! PySPH's `.npz` output holds pickled Python dictionaries; the Python package unpickles it and
//! passes its arrays to [`from_named_arrays`], which applies the same field map and checks.
//!
//! **Quantities and their arrays.** A [`FieldMap`] names, for each quantity, the array that
//! holds it (`--field density=Rhop` on the command line); without one, the defaults are tried
//! in order ([`Quantity::defaults`]):
//!
//! | quantity | default arrays |
//! |---|---|
//! | `x`, `y`, `z` | `x`, `y`, `z` (a VTK file's positions are its points) |
//! | `mass` | `mass`, `m`, `Mass` |
//! | `density` | `density`, `rho`, `Rhop`, `Rho` |
//! | `stress` | `stress` |
//! | `pressure` | `p`, `pressure`, `Press`, `Pressure` |
//! | `h` | `h` |
//! | `s00` … `s22` | `s00`, `s01`, `s02`, `s11`, `s12`, `s22` |
//!
//! The isotropic stress σ (positive in tension, docs/conventions.md) is the `stress` array
//! where there is one; else σ = −p + tr(S)/d from the pressure p and the deviatoric stress S
//! of the components present (the trace over the first d axes), and then the full Cauchy
//! stress −p I + S is kept as [`Snapshot::stress_tensor`] where the file has S. Units are the
//! file's own: the snapshot converts nothing.
//!
//! **Checks.** Every array used must have one value per particle, finite; masses, densities
//! and smoothing lengths must be positive. A refusal is one line naming the file, the array
//! and what is accepted ([`SnapshotError`]).
//!
//! **Dimension.** A CSV's from its columns (`y`, `z`); otherwise from the positions: 3 where
//! some z ≠ 0, else 2 where some y ≠ 0, else 1.

pub mod csv;
mod error;
mod fields;
pub mod pysph;
pub mod vtk;

use std::collections::BTreeMap;
use std::path::Path;

pub use error::SnapshotError;
pub use fields::{FieldMap, Quantity};

/// A particle snapshot: positions and the per-particle state, validated (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Dimension: 1, 2 or 3.
    pub dim: usize,
    /// Positions (the file's length unit; unused axes 0).
    pub x: Vec<[f64; 3]>,
    /// Masses (> 0).
    pub m: Vec<f64>,
    /// Densities (> 0).
    pub rho: Vec<f64>,
    /// Isotropic stress, positive in tension: the file's `stress`, or σ = −p + tr(S)/d.
    pub sigma: Vec<f64>,
    /// The full Cauchy stress −p I + S, where the file has deviatoric components S
    /// (PySPH's `s00, s01, s02, s11, s12, s22`); else `None`.
    pub stress_tensor: Option<Vec<[[f64; 3]; 3]>>,
    /// Per-particle smoothing length (> 0), if the file has it.
    pub h: Option<Vec<f64>>,
    /// The file (for messages).
    pub source: String,
}

/// How to read a snapshot: the field map and, for PySPH's HDF5 with several particle arrays,
/// which one.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReadOptions {
    /// Which array holds each quantity (defaults where it names none).
    pub fields: FieldMap,
    /// The PySPH particle-array group (`particles/<name>`): required where the file has
    /// several, optional where it has one.
    pub particles: Option<String>,
}

/// Reads the snapshot at `path`, by its extension: `.hdf5`/`.h5` (PySPH), `.vtk`, `.vtp`,
/// `.vtu` (VTK) or `.csv`.
pub fn read(path: &Path, options: &ReadOptions) -> Result<Snapshot, SnapshotError> {
    let source = path.display().to_string();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("hdf5" | "h5") => pysph::read_hdf5(path, options),
        Some("vtk" | "vtp" | "vtu") => vtk::read(path, &options.fields),
        Some("csv") => csv::read(path, &options.fields),
        Some("npz") => Err(SnapshotError::Unreadable {
            file: source,
            message: "a PySPH .npz holds pickled Python dictionaries, which only Python reads: \
                      read it with the Python package, or write PySPH's .hdf5 output"
                .into(),
        }),
        _ => Err(SnapshotError::UnknownFormat { file: source }),
    }
}

/// The same mapping and validation as [`read`] from named 1-D arrays, with PySPH's array names
/// (`x, y, z, m, rho, h, p, s00` …; [`Quantity::defaults`]): for PySPH's `.npz`, which Python
/// unpickles and passes in. Positions from `x` and, where present, `y` and `z` (else 0); the
/// dimension from which of y, z are non-zero.
pub fn from_named_arrays(
    source: &str,
    arrays: &BTreeMap<String, Vec<f64>>,
    fields: &FieldMap,
) -> Result<Snapshot, SnapshotError> {
    let named = NamedArrays {
        source,
        arrays,
        others: &[],
        fields,
    };
    let x = named.positions()?;
    let dim = dim_of_points(&x);
    named.assemble(dim, x)
}

impl Snapshot {
    /// The validated snapshot of plain arrays: `dim` in 1..=3, at least one particle, one value
    /// of `m`, `rho`, `sigma` (and `h`) per position, every value finite, m, ρ and h > 0.
    /// [`Snapshot::stress_tensor`] is `None` ([`Snapshot::with_stress_tensor`] sets it).
    pub fn new(
        source: &str,
        dim: usize,
        x: Vec<[f64; 3]>,
        m: Vec<f64>,
        rho: Vec<f64>,
        sigma: Vec<f64>,
        h: Option<Vec<f64>>,
    ) -> Result<Snapshot, SnapshotError> {
        if !(1..=3).contains(&dim) {
            return Err(SnapshotError::Dimension {
                file: source.into(),
                dim,
            });
        }
        if x.is_empty() {
            return Err(SnapshotError::Empty {
                file: source.into(),
            });
        }
        let check = |name: &str, q: Quantity, v: &[f64]| {
            check_values(source, name, q, v, x.len(), q.positive())
        };
        for (i, p) in x.iter().enumerate() {
            if let Some(&bad) = p.iter().find(|c| !c.is_finite()) {
                return Err(SnapshotError::NotFinite {
                    file: source.into(),
                    array: "positions".into(),
                    quantity: "position".into(),
                    index: i,
                    value: bad,
                });
            }
        }
        check("mass", Quantity::Mass, &m)?;
        check("density", Quantity::Density, &rho)?;
        check("stress", Quantity::Stress, &sigma)?;
        if let Some(h) = &h {
            check("h", Quantity::H, h)?;
        }
        Ok(Snapshot {
            dim,
            x,
            m,
            rho,
            sigma,
            stress_tensor: None,
            h,
            source: source.into(),
        })
    }

    /// The snapshot with its full stress tensor (one finite 3×3 matrix per particle).
    pub fn with_stress_tensor(
        mut self,
        tensor: Vec<[[f64; 3]; 3]>,
    ) -> Result<Snapshot, SnapshotError> {
        let flat: Vec<f64> = tensor.iter().flatten().flatten().copied().collect();
        if tensor.len() != self.x.len() {
            return Err(SnapshotError::Length {
                file: self.source.clone(),
                array: "stress tensor".into(),
                quantity: "stress tensor".into(),
                len: tensor.len(),
                expected: self.x.len(),
            });
        }
        if let Some(i) = flat.iter().position(|v| !v.is_finite()) {
            return Err(SnapshotError::NotFinite {
                file: self.source.clone(),
                array: "stress tensor".into(),
                quantity: "stress tensor".into(),
                index: i / 9,
                value: flat[i],
            });
        }
        self.stress_tensor = Some(tensor);
        Ok(self)
    }

    /// Particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there are no particles (never, for a validated snapshot).
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The one smoothing length of the file: `None` where it has no h, the common value where
    /// every h is the same, the mean where the spread max − min is within [`H_TOLERANCE`] of the
    /// largest, else the refusal naming the extremes.
    pub fn uniform_h(&self) -> Result<Option<f64>, SnapshotError> {
        let Some(h) = &self.h else { return Ok(None) };
        let (lo, hi) = h.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
        if hi - lo > H_TOLERANCE * hi {
            return Err(SnapshotError::VaryingH {
                file: self.source.clone(),
                min: lo,
                max: hi,
            });
        }
        Ok(Some(if lo == hi {
            lo
        } else {
            h.iter().sum::<f64>() / h.len() as f64
        }))
    }
}

/// The relative spread of a file's h within which [`Snapshot::uniform_h`] takes it as one h.
pub const H_TOLERANCE: f64 = 1e-9;

/// Dimension of points: 3 where some z ≠ 0, else 2 where some y ≠ 0, else 1.
pub fn dim_of_points(x: &[[f64; 3]]) -> usize {
    if x.iter().any(|p| p[2] != 0.0) {
        3
    } else if x.iter().any(|p| p[1] != 0.0) {
        2
    } else {
        1
    }
}

/// Refuses `values` of array `name` (for quantity `q`) unless it has `n` values, each finite
/// and, where `positive`, > 0.
fn check_values(
    source: &str,
    name: &str,
    q: Quantity,
    values: &[f64],
    n: usize,
    positive: bool,
) -> Result<(), SnapshotError> {
    if values.len() != n {
        return Err(SnapshotError::Length {
            file: source.into(),
            array: name.into(),
            quantity: q.name().into(),
            len: values.len(),
            expected: n,
        });
    }
    for (i, &v) in values.iter().enumerate() {
        if !v.is_finite() {
            return Err(SnapshotError::NotFinite {
                file: source.into(),
                array: name.into(),
                quantity: q.name().into(),
                index: i,
                value: v,
            });
        }
        if positive && v <= 0.0 {
            return Err(SnapshotError::NotPositive {
                file: source.into(),
                array: name.into(),
                quantity: q.name().into(),
                index: i,
                value: v,
            });
        }
    }
    Ok(())
}

/// A file's named 1-D arrays (one value per particle, as f64) and the quantities drawn from
/// them through the field map: what every reader hands over.
struct NamedArrays<'a> {
    /// The file.
    source: &'a str,
    /// The arrays, by name.
    arrays: &'a BTreeMap<String, Vec<f64>>,
    /// The file's arrays that are not one number per particle, each with why (`3
    /// components`, `empty`, `not numbers`), for the messages.
    others: &'a [(String, String)],
    /// The field map.
    fields: &'a FieldMap,
}

impl NamedArrays<'_> {
    /// Every array name of the file, sorted, for the messages.
    fn names(&self) -> Vec<String> {
        let mut all: Vec<String> = self.arrays.keys().cloned().collect();
        all.extend(self.others.iter().map(|(n, why)| format!("{n} ({why})")));
        all.sort();
        all.dedup();
        all
    }

    /// The array holding `q`: the field map's, or the first default present; `Ok(None)` where
    /// the map names none and no default is present.
    fn find(&self, q: Quantity) -> Result<Option<(&str, &[f64])>, SnapshotError> {
        if let Some(name) = self.fields.get(q) {
            if let Some((_, why)) = self.others.iter().find(|(n, _)| n == name) {
                return Err(SnapshotError::NotScalar {
                    file: self.source.into(),
                    quantity: q.name().into(),
                    array: name.into(),
                    why: why.clone(),
                });
            }
            return match self.arrays.get_key_value(name) {
                Some((k, v)) => Ok(Some((k.as_str(), v.as_slice()))),
                None => Err(SnapshotError::MappedMissing {
                    file: self.source.into(),
                    quantity: q.name().into(),
                    array: name.into(),
                    available: self.names(),
                }),
            };
        }
        Ok(q.defaults().iter().find_map(|d| {
            self.arrays
                .get_key_value(*d)
                .map(|(k, v)| (k.as_str(), v.as_slice()))
        }))
    }

    /// The array holding `q`, refused where there is none.
    fn need(&self, q: Quantity) -> Result<(&str, &[f64]), SnapshotError> {
        self.find(q)?.ok_or_else(|| self.missing(q, q.defaults()))
    }

    fn missing(&self, q: Quantity, tried: &[&str]) -> SnapshotError {
        SnapshotError::Missing {
            file: self.source.into(),
            quantity: q.name().into(),
            tried: tried.iter().map(|s| s.to_string()).collect(),
            available: self.names(),
        }
    }

    /// Positions from the arrays `x` and, where present, `y` and `z` (else 0).
    fn positions(&self) -> Result<Vec<[f64; 3]>, SnapshotError> {
        let (xn, xs) = self.need(Quantity::X)?;
        let mut x: Vec<[f64; 3]> = xs.iter().map(|&v| [v, 0.0, 0.0]).collect();
        check_values(self.source, xn, Quantity::X, xs, xs.len(), false)?;
        for (axis, q) in [(1, Quantity::Y), (2, Quantity::Z)] {
            if let Some((name, v)) = self.find(q)? {
                check_values(self.source, name, q, v, x.len(), false)?;
                for (p, &c) in x.iter_mut().zip(v) {
                    p[axis] = c;
                }
            }
        }
        Ok(x)
    }

    /// The snapshot of positions `x` in dimension `dim` and the quantities of the arrays.
    fn assemble(&self, dim: usize, x: Vec<[f64; 3]>) -> Result<Snapshot, SnapshotError> {
        let n = x.len();
        if n == 0 {
            return Err(SnapshotError::Empty {
                file: self.source.into(),
            });
        }
        let get = |q: Quantity| -> Result<Vec<f64>, SnapshotError> {
            let (name, v) = self.need(q)?;
            check_values(self.source, name, q, v, n, q.positive())?;
            Ok(v.to_vec())
        };
        let m = get(Quantity::Mass)?;
        let rho = get(Quantity::Density)?;
        let h = match self.find(Quantity::H)? {
            Some((name, v)) => {
                check_values(self.source, name, Quantity::H, v, n, true)?;
                Some(v.to_vec())
            }
            None => None,
        };
        let (sigma, tensor) = self.stress(dim, n)?;
        let s = Snapshot::new(self.source, dim, x, m, rho, sigma, h)?;
        match tensor {
            Some(t) => s.with_stress_tensor(t),
            None => Ok(s),
        }
    }

    /// σ and the tensor (module docs): the `stress` array, else −p + tr(S)/d with −p I + S.
    #[allow(clippy::type_complexity)]
    fn stress(
        &self,
        dim: usize,
        n: usize,
    ) -> Result<(Vec<f64>, Option<Vec<[[f64; 3]; 3]>>), SnapshotError> {
        if let Some((name, v)) = self.find(Quantity::Stress)? {
            check_values(self.source, name, Quantity::Stress, v, n, false)?;
            return Ok((v.to_vec(), None));
        }
        let Some((pname, p)) = self.find(Quantity::Pressure)? else {
            let mut tried: Vec<&str> = Quantity::Stress.defaults().to_vec();
            tried.extend(Quantity::Pressure.defaults());
            return Err(self.missing(Quantity::Pressure, &tried));
        };
        check_values(self.source, pname, Quantity::Pressure, p, n, false)?;
        let mut components = Vec::new();
        for q in Quantity::DEVIATORIC {
            if let Some((name, v)) = self.find(q)? {
                check_values(self.source, name, q, v, n, false)?;
                components.push((q, v));
            }
        }
        if components.is_empty() {
            return Ok((p.iter().map(|&p| -p).collect(), None));
        }
        let mut tensor: Vec<[[f64; 3]; 3]> = p
            .iter()
            .map(|&p| {
                let mut t = [[0.0; 3]; 3];
                for (a, row) in t.iter_mut().enumerate() {
                    row[a] = -p;
                }
                t
            })
            .collect();
        let mut trace = vec![0.0; n];
        for (q, v) in components {
            let (a, b) = q.component().expect("a deviatoric component");
            for (i, &s) in v.iter().enumerate() {
                tensor[i][a][b] += s;
                if a != b {
                    tensor[i][b][a] += s;
                } else if a < dim {
                    trace[i] += s;
                }
            }
        }
        let sigma = p
            .iter()
            .zip(&trace)
            .map(|(&p, &tr)| -p + tr / dim as f64)
            .collect();
        Ok((sigma, Some(tensor)))
    }
}
