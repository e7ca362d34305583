//! Why a snapshot was refused: one line naming the file, the array and what is accepted.

/// A snapshot that cannot be read or does not pass the checks. Its `Display` is one line that
/// names the file (or the field spec) and the offending array or key.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SnapshotError {
    /// The file could not be opened or parsed as its format.
    #[error("{file}: {}", one_line(.message))]
    Unreadable { file: String, message: String },
    /// An extension no reader takes.
    #[error(
        "{file}: unknown kind of snapshot (expected .hdf5 or .h5 from PySPH, .vtk, .vtp, .vtu or \
         .csv)"
    )]
    UnknownFormat { file: String },
    /// A `--field` spec that does not parse.
    #[error("--field {spec}: {message}")]
    FieldSpec { spec: String, message: String },
    /// No array for a quantity under any default name.
    #[error(
        "{file}: no array for {quantity} (tried {}; the file has {}): pass --field {quantity}=NAME",
        .tried.join(", "), list(.available)
    )]
    Missing {
        file: String,
        quantity: String,
        tried: Vec<String>,
        available: Vec<String>,
    },
    /// The field map names an array the file does not have.
    #[error(
        "{file}: no array `{array}` for {quantity} (from --field {quantity}={array}; the file has \
         {})",
        list(.available)
    )]
    MappedMissing {
        file: String,
        quantity: String,
        array: String,
        available: Vec<String>,
    },
    /// The field map names an array that is not one number per particle.
    #[error(
        "{file}: array `{array}` for {quantity} (from --field {quantity}={array}) is not one \
         number per particle ({why})"
    )]
    NotScalar {
        file: String,
        quantity: String,
        array: String,
        why: String,
    },
    /// An array whose length is not the number of particles.
    #[error("{file}: array `{array}` ({quantity}) has {len} values, the positions {expected}")]
    Length {
        file: String,
        array: String,
        quantity: String,
        len: usize,
        expected: usize,
    },
    /// A NaN or infinite value.
    #[error(
        "{file}: array `{array}` ({quantity}) has {value} at particle {index} (expected finite \
         numbers)"
    )]
    NotFinite {
        file: String,
        array: String,
        quantity: String,
        index: usize,
        value: f64,
    },
    /// A mass, density or smoothing length ≤ 0.
    #[error("{file}: array `{array}` ({quantity}) has {value} at particle {index} (expected > 0)")]
    NotPositive {
        file: String,
        array: String,
        quantity: String,
        index: usize,
        value: f64,
    },
    /// No particles.
    #[error("{file}: no particles")]
    Empty { file: String },
    /// A dimension other than 1, 2 or 3.
    #[error("{file}: dimension {dim} (expected 1, 2 or 3)")]
    Dimension { file: String, dim: usize },
    /// A PySPH file with several particle arrays and none chosen.
    #[error(
        "{file}: the file has {} particle arrays ({}): pass --particles NAME",
        .names.len(), .names.join(", ")
    )]
    SeveralParticleArrays { file: String, names: Vec<String> },
    /// A chosen particle array the file does not have.
    #[error("{file}: no particle array `{name}` (the file has {})", list(.names))]
    NoSuchParticleArray {
        file: String,
        name: String,
        names: Vec<String>,
    },
    /// A field map naming positions in a file whose positions are its points.
    #[error(
        "{file}: --field {quantity}=…: a VTK file's positions are its points (map only mass, \
         density, pressure, stress, h and s00…s22)"
    )]
    PositionsArePoints { file: String, quantity: String },
    /// A CSV row or cell that does not parse.
    #[error("{file}:{line}: {message}")]
    Csv {
        file: String,
        line: usize,
        message: String,
    },
    /// Smoothing lengths that differ where one h is needed ([`super::Snapshot::uniform_h`]).
    #[error(
        "{file}: h varies from {min} to {max} across the particles (the analysis takes one h): \
         pass --h H"
    )]
    VaryingH { file: String, min: f64, max: f64 },
}

/// A message of another crate on one line.
fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// A list of names for a message (`none` where empty).
fn list(names: &[String]) -> String {
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}
