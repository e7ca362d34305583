//! ParaView output: particles as a VTK unstructured grid of vertex cells (`.vtu`, VTK XML,
//! through vtkio) with per-particle point data, written atomically (a failed write leaves any
//! earlier file untouched). The solver's snapshots and `modes`' mode shapes are both written
//! through it.

use std::path::{Path, PathBuf};

use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataArray, DataSet, ElementType, Piece,
    UnstructuredGridPiece, Version, VertexNumbers, Vtk,
};

use crate::io::{OutputError, write_atomic};
use crate::lattice::Vec3;

/// A `.vtu` file that could not be encoded or written.
#[derive(Debug, thiserror::Error)]
pub enum VtuError {
    /// vtkio failed to encode.
    #[error("cannot encode the VTK file {path}: {message}")]
    Encode { path: PathBuf, message: String },
    /// The file could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// A point-data array of one number per particle.
pub fn scalars(name: &str, data: Vec<f64>) -> Attribute {
    Attribute::DataArray(DataArray {
        name: name.to_string(),
        elem: ElementType::Scalars {
            num_comp: 1,
            lookup_table: None,
        },
        data: data.into(),
    })
}

/// A point-data array of one 3-vector per particle (ParaView's Glyph and Warp By Vector take
/// it).
pub fn vectors(name: &str, data: &[Vec3]) -> Attribute {
    Attribute::DataArray(DataArray {
        name: name.to_string(),
        elem: ElementType::Vectors,
        data: data.iter().flatten().copied().collect::<Vec<f64>>().into(),
    })
}

/// A point-data array of one 3 × 3 tensor per particle (9 numbers each, row-major).
pub fn tensors(name: &str, data: Vec<f64>) -> Attribute {
    Attribute::DataArray(DataArray {
        name: name.to_string(),
        elem: ElementType::Tensors,
        data: data.into(),
    })
}

/// The unstructured grid of one vertex cell per particle at `points`, with `point` data.
pub fn vertex_grid(title: &str, points: &[Vec3], point: Vec<Attribute>) -> Vtk {
    let n = points.len() as u64;
    Vtk {
        version: Version { major: 1, minor: 0 },
        title: title.to_string(),
        byte_order: ByteOrder::LittleEndian,
        file_path: None,
        data: DataSet::UnstructuredGrid {
            meta: None,
            pieces: vec![Piece::Inline(Box::new(UnstructuredGridPiece {
                points: points
                    .iter()
                    .flatten()
                    .copied()
                    .collect::<Vec<f64>>()
                    .into(),
                cells: Cells {
                    cell_verts: VertexNumbers::XML {
                        connectivity: (0..n).collect(),
                        offsets: (1..=n).collect(),
                    },
                    types: vec![CellType::Vertex; n as usize],
                },
                data: Attributes {
                    point,
                    cell: vec![],
                },
            }))],
        },
    }
}

/// Encodes `vtk` as VTK XML and writes it to `path` atomically.
pub fn write(path: &Path, vtk: Vtk) -> Result<(), VtuError> {
    let mut bytes = Vec::new();
    vtk.write_xml(&mut bytes).map_err(|e| VtuError::Encode {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_atomic(path, &bytes)?;
    Ok(())
}
