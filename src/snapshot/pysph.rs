//! PySPH's HDF5 output (`pysph.solver.utils.dump` with `output_format='hdf5'`, PySPH's
//! default where h5py is installed).
//!
//! Layout, as PySPH's `HDFOutput` writes it (h5py, one file a dump): a group
//! `particles/<name>` for each particle array (`fluid`, `boundary`, `solid`, …) with
//! `arrays/<property>` one 1-D dataset per property (`x y z u v w m rho h p`, and
//! `s00 s01 s02 s11 s12 s22` for solid mechanics; float64 by default, any numeric type read
//! and widened to f64) and `constants/<name>`; the solver's time and step are attributes of
//! `solver_data`. A property not in the array's output list is an empty dataset (attribute
//! `stored = False`): read as absent. Datasets may be contiguous or chunked and gzip-compressed
//! (PySPH's `compress=True`, level 6). Units are the simulation's own.
//!
//! [`ReadOptions::particles`] picks the particle array; without it, a file with one takes it
//! and a file with several is refused, naming them.
//!
//! **The HDF5 crate.** `hdf5-pure` (pure Rust, no libhdf5, read and write; its default
//! features `std`, `checksum`, `deflate`, the last through `flate2` on `miniz_oxide`, which the
//! tree already has for PNG). Weighed against `hdf5-reader` (pure Rust, read-only; it widens
//! nothing, so each stored type needs its own read, and it pulls in `ndarray`, `memmap2`, `lru`
//! and `parking_lot`), `rust-hdf5` (pure Rust; its typed read checks only the element size, so
//! a uint32 dataset read as f32 returns reinterpreted bits; 178 s for a clean release build of
//! it alone) and `hdf5-metno` (bindings to libhdf5, a system library the default build must
//! not need). Measured on this project's 2-core builder, clean release builds of each crate
//! alone: `hdf5-pure` 83 s, `hdf5-reader` 63 s, `rust-hdf5` 178 s; within sphstab's release
//! build `hdf5-pure` takes 102 s of one core (cargo `--timings`), built alongside the other
//! dependencies (docs/snapshots.md).

use std::collections::BTreeMap;
use std::path::Path;

use hdf5_pure::{DType, File};

use super::{NamedArrays, ReadOptions, Snapshot, SnapshotError, dim_of_points};

/// Reads the particle array `options.particles` (or the only one) of PySPH's HDF5 file at
/// `path` (module docs).
pub fn read_hdf5(path: &Path, options: &ReadOptions) -> Result<Snapshot, SnapshotError> {
    let source = path.display().to_string();
    let unreadable = |message: String| SnapshotError::Unreadable {
        file: source.clone(),
        message,
    };
    let file =
        File::open(path).map_err(|e| unreadable(format!("not a readable HDF5 file: {e}")))?;
    let names = particle_arrays_of(&file).map_err(&unreadable)?;
    let name = match (&options.particles, names.as_slice()) {
        (Some(chosen), _) if names.contains(chosen) => chosen.clone(),
        (Some(chosen), _) => {
            return Err(SnapshotError::NoSuchParticleArray {
                file: source,
                name: chosen.clone(),
                names,
            });
        }
        (None, [one]) => one.clone(),
        (None, []) => {
            return Err(unreadable(
                "no particle arrays in the group `particles` (expected PySPH's output)".into(),
            ));
        }
        (None, _) => {
            return Err(SnapshotError::SeveralParticleArrays {
                file: source,
                names,
            });
        }
    };
    let (arrays, others) = read_arrays(&file, &name).map_err(unreadable)?;
    let named = NamedArrays {
        source: &source,
        arrays: &arrays,
        others: &others,
        fields: &options.fields,
    };
    let x = named.positions()?;
    let dim = dim_of_points(&x);
    named.assemble(dim, x)
}

/// The names of the particle arrays (`particles/<name>`) of PySPH's HDF5 file at `path`,
/// sorted.
pub fn particle_arrays(path: &Path) -> Result<Vec<String>, SnapshotError> {
    let source = path.display().to_string();
    let file = File::open(path).map_err(|e| SnapshotError::Unreadable {
        file: source.clone(),
        message: format!("not a readable HDF5 file: {e}"),
    })?;
    particle_arrays_of(&file).map_err(|message| SnapshotError::Unreadable {
        file: source,
        message,
    })
}

fn particle_arrays_of(file: &File) -> Result<Vec<String>, String> {
    let group = file.group("particles").map_err(|e| {
        format!(
            "no group `particles` ({e}; expected PySPH's output, particles/<name>/arrays/<property>)"
        )
    })?;
    let mut names = group
        .groups()
        .map_err(|e| format!("the group `particles` cannot be listed: {e}"))?;
    names.sort();
    Ok(names)
}

/// The numeric 1-D datasets of `particles/<name>/arrays` as f64, and the names of the others
/// with why (empty, multi-dimensional or not numbers), for the messages.
#[allow(clippy::type_complexity)]
fn read_arrays(
    file: &File,
    name: &str,
) -> Result<(BTreeMap<String, Vec<f64>>, Vec<(String, String)>), String> {
    let prefix = format!("particles/{name}/arrays");
    let group = file
        .group(&prefix)
        .map_err(|e| format!("no group `{prefix}` ({e}; expected PySPH's output)"))?;
    let listed = group
        .datasets()
        .map_err(|e| format!("the group `{prefix}` cannot be listed: {e}"))?;
    let (mut arrays, mut others) = (BTreeMap::new(), Vec::new());
    for prop in listed {
        let path = format!("{prefix}/{prop}");
        let ds = file
            .dataset(&path)
            .map_err(|e| format!("dataset `{path}`: {e}"))?;
        let shape = ds.shape().map_err(|e| format!("dataset `{path}`: {e}"))?;
        let numeric = matches!(
            ds.dtype().map_err(|e| format!("dataset `{path}`: {e}"))?,
            DType::F32
                | DType::F64
                | DType::I8
                | DType::I16
                | DType::I32
                | DType::I64
                | DType::U8
                | DType::U16
                | DType::U32
                | DType::U64
        );
        let why = if !numeric {
            "not numbers".to_string()
        } else if shape.len() != 1 {
            format!("{}-D", shape.len())
        } else if shape[0] == 0 {
            "empty".to_string()
        } else {
            String::new()
        };
        if !why.is_empty() {
            others.push((prop, why));
            continue;
        }
        let values = ds
            .read_f64()
            .map_err(|e| format!("dataset `{path}` cannot be read: {e}"))?;
        arrays.insert(prop, values);
    }
    Ok((arrays, others))
}
