//! Solver output: diagnostics rows (streamed, flushed after every row so that a stopped run
//! leaves a complete file), VTK snapshots (`.vtu`, one per snapshot, written atomically with
//! vtkio) and the ParaView time series (`.pvd`, rewritten atomically after every snapshot).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use vtkio::model::Vtk;

use super::particles::Particles;
use crate::io::{OutputError, write_atomic};
use crate::lattice::Vec3;
use crate::vtu::{self, VtuError};

/// One diagnostics row.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Diagnostics {
    /// Time.
    pub time: f64,
    /// Step.
    pub step: u64,
    /// Kinetic energy.
    pub kinetic: f64,
    /// Internal energy.
    pub internal: f64,
    /// Linear momentum.
    pub momentum: Vec3,
    /// Angular momentum about the origin.
    pub angular: Vec3,
    /// The seeded mode's amplitude (if a mode was seeded).
    pub mode_amplitude: Option<f64>,
    /// Smallest pair distance (if any pair interacts).
    pub min_pair_distance: Option<f64>,
}

/// The streamed `diagnostics.csv`.
pub struct DiagnosticsCsv {
    file: BufWriter<File>,
    path: PathBuf,
    dim: usize,
}

fn err(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError {
        path: path.to_path_buf(),
        source,
    }
}

impl DiagnosticsCsv {
    /// Creates the file and writes the header:
    /// `time,step,kinetic,internal,total,momentum_x[,momentum_y[,momentum_z]],`
    /// `angular_z (2D) | angular_x,angular_y,angular_z (3D),mode_amplitude,min_pair_distance`.
    pub fn create(path: &Path, dim: usize) -> Result<Self, OutputError> {
        let mut file = BufWriter::new(File::create(path).map_err(err(path))?);
        let axes = ["x", "y", "z"];
        let mut head = String::from("time,step,kinetic,internal,total");
        for a in &axes[..dim] {
            head += &format!(",momentum_{a}");
        }
        match dim {
            2 => head += ",angular_z",
            3 => head += ",angular_x,angular_y,angular_z",
            _ => {}
        }
        head += ",mode_amplitude,min_pair_distance\n";
        file.write_all(head.as_bytes()).map_err(err(path))?;
        Ok(DiagnosticsCsv {
            file,
            path: path.to_path_buf(),
            dim,
        })
    }

    /// The part of an interrupted run's file to keep: its header and the complete rows (ending
    /// in a newline, with the header's number of fields) whose step `keep(step)` accepts, the
    /// rows an uninterrupted run would have written up to the checkpoint. A row torn by a kill
    /// or a full disk is never complete, so never kept. Returns the text and its row count;
    /// nothing is written.
    pub fn kept(path: &Path, keep: impl Fn(u64) -> bool) -> Result<(String, usize), OutputError> {
        let text = std::fs::read_to_string(path).map_err(err(path))?;
        let mut lines = text.split_inclusive('\n');
        let Some(head) = lines.next().filter(|h| h.ends_with('\n')) else {
            return Ok((String::new(), 0));
        };
        let fields = head.split(',').count();
        let mut kept = head.to_string();
        let mut rows = 0;
        for line in lines {
            let complete = line.ends_with('\n') && line.split(',').count() == fields;
            let step = line.split(',').nth(1).and_then(|s| s.parse::<u64>().ok());
            if complete && step.is_some_and(&keep) {
                kept += line;
                rows += 1;
            }
        }
        Ok((kept, rows))
    }

    /// Reopens the file of an interrupted run for appending, after rewriting it atomically as
    /// `kept` ([`DiagnosticsCsv::kept`]).
    pub fn resume(path: &Path, dim: usize, kept: &str) -> Result<Self, OutputError> {
        write_atomic(path, kept.as_bytes())?;
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(err(path))?;
        Ok(DiagnosticsCsv {
            file: BufWriter::new(file),
            path: path.to_path_buf(),
            dim,
        })
    }

    /// Flushes the rows written so far to disk (`fsync`), so that a checkpoint written next
    /// never refers to rows a power cut could lose.
    pub fn sync(&mut self) -> Result<(), OutputError> {
        self.file.flush().map_err(err(&self.path))?;
        self.file.get_ref().sync_data().map_err(err(&self.path))
    }

    /// Appends one row and flushes it (numbers in Rust's shortest round-trip form, with an
    /// exponent outside [1e-4, 1e15)).
    pub fn write(&mut self, d: &Diagnostics) -> Result<(), OutputError> {
        let opt = |x: Option<f64>| x.map_or(String::new(), num);
        let mut row = format!(
            "{},{},{},{},{}",
            num(d.time),
            d.step,
            num(d.kinetic),
            num(d.internal),
            num(d.kinetic + d.internal)
        );
        for m in &d.momentum[..self.dim] {
            row += &format!(",{}", num(*m));
        }
        match self.dim {
            2 => row += &format!(",{}", num(d.angular[2])),
            3 => {
                row += &format!(
                    ",{},{},{}",
                    num(d.angular[0]),
                    num(d.angular[1]),
                    num(d.angular[2])
                )
            }
            _ => {}
        }
        row += &format!(",{},{}\n", opt(d.mode_amplitude), opt(d.min_pair_distance));
        self.file
            .write_all(row.as_bytes())
            .map_err(err(&self.path))?;
        self.file.flush().map_err(err(&self.path))
    }
}

/// A number for CSV: shortest round-trip digits, with an exponent when very small or large.
pub fn num(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-4..1e15).contains(&a) {
        x.to_string()
    } else {
        format!("{x:e}")
    }
}

/// The VTK unstructured grid of the particles (one vertex cell per particle) with velocity,
/// density, isotropic stress and mass as point data, and a solid's full stress tensor.
fn particles_vtk(p: &Particles) -> Vtk {
    let mut point = vec![
        vtu::vectors("velocity", &p.v),
        vtu::scalars("density", p.rho.clone()),
        vtu::scalars("stress", p.sigma.clone()),
        vtu::scalars("mass", p.m.clone()),
    ];
    if !p.dev.is_empty() {
        // A solid: the full stress tensor σ I + S (row-major, 9 components).
        let tensor: Vec<f64> = p
            .dev
            .iter()
            .zip(&p.sigma)
            .flat_map(|(s, iso)| {
                (0..9).map(move |k| s[k / 3][k % 3] + if k % 4 == 0 { *iso } else { 0.0 })
            })
            .collect();
        point.push(vtu::tensors("stress_tensor", tensor));
    }
    vtu::vertex_grid("sphstab particles", &p.x, point)
}

/// The `.vtu` snapshots of a run and their `.pvd` index.
pub struct Snapshots {
    dir: PathBuf,
    entries: Vec<(f64, String)>,
}

impl Snapshots {
    /// Snapshots under `dir`.
    pub fn new(dir: &Path) -> Self {
        Snapshots::with_entries(dir, Vec::new())
    }

    /// Snapshots under `dir` whose index already lists `entries` (time, file name): a resumed
    /// run's.
    pub fn with_entries(dir: &Path, entries: Vec<(f64, String)>) -> Self {
        Snapshots {
            dir: dir.to_path_buf(),
            entries,
        }
    }

    /// The snapshots of a run resumed at step `at` whose checkpoint lists `entries`: the index
    /// is rewritten with them alone and the snapshot files of later steps (written after the
    /// checkpoint by the run that was stopped) are removed; the resumed run writes them again.
    pub fn resume(dir: &Path, entries: Vec<(f64, String)>, at: u64) -> Result<Self, OutputError> {
        let later = |name: &str| {
            name.strip_prefix("snapshot_")
                .and_then(|n| n.strip_suffix(".vtu"))
                .and_then(|n| n.parse::<u64>().ok())
                .is_some_and(|step| step > at)
        };
        for entry in std::fs::read_dir(dir).map_err(err(dir))? {
            let path = entry.map_err(err(dir))?.path();
            if path
                .file_name()
                .is_some_and(|n| later(&n.to_string_lossy()))
            {
                std::fs::remove_file(&path).map_err(err(&path))?;
            }
        }
        let snaps = Snapshots::with_entries(dir, entries);
        if !snaps.entries.is_empty() {
            snaps.write_index()?;
        }
        Ok(snaps)
    }

    /// The index's entries: time and file name of every snapshot written.
    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }

    /// Writes `snapshot_STEP.vtu` and rewrites `snapshots.pvd`.
    pub fn write(&mut self, p: &Particles, time: f64, step: u64) -> Result<(), VtuError> {
        let name = format!("snapshot_{step:08}.vtu");
        let path = self.dir.join(&name);
        vtu::write(&path, particles_vtk(p))?;
        self.entries.push((time, name));
        self.write_index()?;
        Ok(())
    }

    /// Rewrites `snapshots.pvd` with the entries.
    fn write_index(&self) -> Result<(), OutputError> {
        let mut pvd = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n",
        );
        for (t, f) in &self.entries {
            pvd += &format!("    <DataSet timestep=\"{t}\" part=\"0\" file=\"{f}\"/>\n");
        }
        pvd += "  </Collection>\n</VTKFile>\n";
        write_atomic(&self.dir.join("snapshots.pvd"), pvd.as_bytes())
    }
}
