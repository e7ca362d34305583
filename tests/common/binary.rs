//! Running the `sphstab` binary from the integration tests, and their scratch directories.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the binary with `args` and collects its output.
pub fn sphstab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sphstab"))
        .args(args)
        .output()
        .expect("the binary runs")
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
