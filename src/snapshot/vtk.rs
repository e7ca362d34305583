//! VTK particle files, read through `vtkio`: legacy `.vtk` (ASCII or big-endian binary, as
//! DualSPHysics' PartVTK writes them: `POLYDATA` with `VERTICES`, or `UNSTRUCTURED_GRID`) and
//! XML `.vtp` (PolyData) and `.vtu` (UnstructuredGrid), ASCII, inline base64 or appended raw or
//! base64 data, uncompressed (as ParaView writes them with compression off, and as sphstab's
//! solver writes its snapshots).
//!
//! Positions are the points (one piece); the quantities are point-data arrays of one
//! component (legacy `SCALARS` and `FIELD` arrays, XML `DataArray`s), any numeric type widened
//! to f64, found through the field map and its defaults ([`super::Quantity::defaults`]):
//! DualSPHysics' `Mass`, `Rhop`, `Press`; sphstab's `mass`, `density`, `stress`. Vector arrays
//! (`Vel`) are listed in messages but not read. Units are the file's own.

use std::collections::BTreeMap;
use std::path::Path;

use vtkio::model::{Attribute, Attributes, DataSet, IOBuffer, Piece};

use super::{FieldMap, NamedArrays, Quantity, Snapshot, SnapshotError, dim_of_points};

/// Reads the VTK file at `path` (module docs).
pub fn read(path: &Path, fields: &FieldMap) -> Result<Snapshot, SnapshotError> {
    let source = path.display().to_string();
    let unreadable = |message: String| SnapshotError::Unreadable {
        file: source.clone(),
        message,
    };
    if let Some((q, _)) = fields
        .iter()
        .find(|(q, _)| matches!(q, Quantity::X | Quantity::Y | Quantity::Z))
    {
        return Err(SnapshotError::PositionsArePoints {
            file: source,
            quantity: q.name().into(),
        });
    }
    if compressed_xml(path) {
        return Err(unreadable(
            "a compressed XML VTK file (its VTKFile element names a compressor), which is not \
             read: save it with the compressor set to none (ParaView: Data Mode appended or \
             ascii, Compressor Type None)"
                .into(),
        ));
    }
    let vtk = vtkio::Vtk::import(path)
        .map_err(|e| unreadable(format!("not a readable VTK file: {e}")))?;
    let (points, data) = match vtk.data {
        DataSet::PolyData { pieces, .. } => {
            let p = one_piece(pieces).map_err(&unreadable)?;
            (p.points, p.data)
        }
        DataSet::UnstructuredGrid { pieces, .. } => {
            let p = one_piece(pieces).map_err(&unreadable)?;
            (p.points, p.data)
        }
        _ => {
            return Err(unreadable(
                "not particles (expected POLYDATA or UNSTRUCTURED_GRID points, .vtp or .vtu)"
                    .into(),
            ));
        }
    };
    let coords = numbers(points).ok_or_else(|| unreadable("points are not numbers".into()))?;
    if coords.len() % 3 != 0 {
        return Err(unreadable(format!(
            "{} point coordinates, not a multiple of 3",
            coords.len()
        )));
    }
    let x: Vec<[f64; 3]> = coords.chunks(3).map(|p| [p[0], p[1], p[2]]).collect();
    let (arrays, others) = point_arrays(data);
    let named = NamedArrays {
        source: &source,
        arrays: &arrays,
        others: &others,
        fields,
    };
    let dim = dim_of_points(&x);
    named.assemble(dim, x)
}

/// Whether the file is XML VTK whose `VTKFile` element names a compressor (`vtkio` is built
/// without its `compression` feature, which would need liblzma).
fn compressed_xml(path: &Path) -> bool {
    use std::io::Read;
    let mut head = Vec::new();
    let read = std::fs::File::open(path).and_then(|f| f.take(4096).read_to_end(&mut head));
    if read.is_err() {
        return false;
    }
    let text = String::from_utf8_lossy(&head);
    text.find("<VTKFile").is_some_and(|at| {
        let element = &text[at..text[at..].find('>').map_or(text.len(), |e| at + e)];
        element.contains("compressor=")
    })
}

/// The single inline piece of a data set.
fn one_piece<P>(pieces: Vec<Piece<P>>) -> Result<P, String> {
    let n = pieces.len();
    let mut it = pieces.into_iter();
    match (it.next(), n) {
        (Some(Piece::Inline(p)), 1) => Ok(*p),
        (None, _) => Err("no pieces".into()),
        (Some(_), 1) => Err("the piece is not inline (a parallel file: read its pieces)".into()),
        _ => Err(format!("{n} pieces (expected one)")),
    }
}

/// The buffer as f64, where it holds numbers.
fn numbers(b: IOBuffer) -> Option<Vec<f64>> {
    b.cast_into::<f64>()
}

/// The one-component numeric point arrays as f64, and the names of the others with why.
#[allow(clippy::type_complexity)]
fn point_arrays(data: Attributes) -> (BTreeMap<String, Vec<f64>>, Vec<(String, String)>) {
    let (mut arrays, mut others) = (BTreeMap::new(), Vec::new());
    let mut take = |name: String, comps: usize, data: IOBuffer| {
        match (comps, numbers(data)) {
            (1, Some(v)) => {
                arrays.insert(name, v);
            }
            (1, None) => others.push((name, "not numbers".to_string())),
            (n, _) => others.push((name, format!("{n} components"))),
        };
    };
    for a in data.point {
        match a {
            Attribute::DataArray(d) => {
                let comps = d.num_comp();
                take(d.name, comps, d.data);
            }
            Attribute::Field { data_array, .. } => {
                for f in data_array {
                    let comps = f.num_comp();
                    take(f.name, comps, f.data);
                }
            }
        }
    }
    (arrays, others)
}
