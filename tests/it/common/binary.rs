//! Running the `sphstab` binary from the integration tests, their scratch directories, and the
//! valid chain scene that the bad-scene tables edit one line of.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the binary with `args` and collects its output.
pub fn sphstab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sphstab"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Runs the binary with `args`, asserts that it succeeded, and parses its standard output as
/// JSON.
pub fn sphstab_json(args: &[&str]) -> serde_json::Value {
    let out = sphstab(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

/// A fresh, empty directory `group/name` under the target's temporary directory.
pub fn fresh(group: &str, name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(group)
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Asserts that `dir` holds none of `io::write_atomic`'s temporary siblings (`.tmp-`).
pub fn assert_no_temporaries(dir: &Path) {
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(Result::ok)
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

/// A valid periodic chain scene; the bad-scene tables replace one line of it (line numbers as
/// in this text).
pub const CHAIN_SCENE: &str = r#"kernel = "cubic-spline"

[lattice]
name = "chain"
cells = [16]
spacing = 1.0

[material]
stress = 0.1

[initial]
mode = [3.141592653589793]
amplitude = 1e-7
grow = true

[time]
dt = 0.02
end = 2.0

[output]
diagnostics_every = 5
snapshot_every = 50
"#;
