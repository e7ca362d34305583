//! One writer per output: a lock held by another process (here the test itself, through the
//! library) stops `cost`, `reproduce` and `map --shard` with exit code 2 and one line naming
//! the holder's process id and the lock file; the lock of a SIGKILLed holder is taken over, and
//! the takeover is said.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::binary::{fresh, sphstab};
use sphstab::lock::{DirLock, LockError};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A small shard run: 1 kernel × 3 spacings × 3 stresses on the chain.
fn small_shard(out: &Path) -> Output {
    sphstab(&[
        "map",
        "--kernel",
        "cubic-spline",
        "--lattice",
        "chain",
        "--spacing",
        "0.5:1.5:3",
        "--stress",
        "-0.1:0.1:3",
        "--k-samples",
        "4",
        "--shard",
        "1/2",
        "--out",
        s(out),
    ])
}

/// Asserts a refusal by a held lock: exit code 2, one line naming the target, the holder (this
/// process) and the lock file.
fn refused_by_holder(o: &Output, target: &Path, lock: &Path) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    let holder = format!("in use by sphstab process {} ", std::process::id());
    assert!(err.contains(&holder), "'{err}' should name {holder}");
    assert!(
        err.contains(s(lock)),
        "'{err}' should name {}",
        lock.display()
    );
    assert!(
        err.contains(s(target)),
        "'{err}' should name {}",
        target.display()
    );
}

#[test]
fn a_held_directory_lock_stops_cost_and_reproduce_with_exit_code_2_before_any_work() {
    let d = fresh("lock", "held_dir");
    let held = DirLock::acquire(&d).unwrap();
    assert_eq!(held.took_over, None);
    let lock = d.join(".sphstab.lock");
    let o = sphstab(&["cost", "--quick", "--out", s(&d)]);
    refused_by_holder(&o, &d, &lock);
    let report = d.join("REPORT.md");
    let o = sphstab(&[
        "reproduce",
        "--quick",
        "--out",
        s(&d),
        "--report",
        s(&report),
    ]);
    refused_by_holder(&o, &d, &lock);
    let left: Vec<PathBuf> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(
        left,
        std::slice::from_ref(&lock),
        "nothing written but the lock"
    );
    assert_eq!(
        std::fs::read_to_string(&lock).unwrap(),
        format!("{}\n", std::process::id()),
        "the refused runs leave the holder's id"
    );
    drop(held);
}

#[test]
fn a_held_file_lock_stops_a_shard_and_its_release_lets_it_run() {
    let d = fresh("lock", "held_file");
    let out = d.join("part.csv");
    let lock = d.join(".part.csv.lock");
    let held = DirLock::acquire_file(&out).unwrap();
    refused_by_holder(&small_shard(&out), &out, &lock);
    assert!(!out.exists());
    drop(held);
    assert_eq!(std::fs::read_to_string(&lock).unwrap(), "", "released");
    let o = small_shard(&out);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    assert!(!err.contains("took over"), "a released lock is free: {err}");
    assert!(out.exists());
}

#[test]
fn two_open_files_of_one_process_conflict() {
    // flock belongs to the open file description: a second open of the lock file, even in the
    // same process, does not get it.
    let d = fresh("lock", "in_process");
    let a = DirLock::acquire_file(&d.join("x.csv")).unwrap();
    match DirLock::acquire_file(&d.join("x.csv")) {
        Err(LockError::Held { pid, lock, .. }) => {
            assert_eq!(pid, Some(std::process::id()));
            assert_eq!(lock, d.join(".x.csv.lock"));
        }
        other => panic!("{other:?}"),
    }
    // Another file of the same directory is another lock.
    let b = DirLock::acquire_file(&d.join("y.csv")).unwrap();
    drop((a, b));
}

#[test]
fn a_lock_file_holding_a_pid_without_a_holder_is_taken_over() {
    let d = fresh("lock", "stale_file");
    std::fs::write(d.join(".sphstab.lock"), "4242\n").unwrap();
    let a = DirLock::acquire(&d).unwrap();
    assert_eq!(a.took_over, Some(4242));
    assert_eq!(
        std::fs::read_to_string(d.join(".sphstab.lock")).unwrap(),
        format!("{}\n", std::process::id())
    );
}

#[test]
fn the_lock_of_a_sigkilled_holder_is_taken_over_and_the_takeover_is_said() {
    let d = fresh("lock", "sigkill");
    let out = d.join("part.csv");
    let lock = d.join(".part.csv.lock");
    // A shard of many minutes (fcc, 80³ wavevectors per cell), killed once it holds the lock.
    let mut child = Command::new(env!("CARGO_BIN_EXE_sphstab"))
        .args([
            "map",
            "--kernel",
            "cubic-spline",
            "--lattice",
            "fcc",
            "--spacing",
            "0.8:1.5:50",
            "--stress",
            "-0.1:0.1:50",
            "--k-samples",
            "80",
            "--shard",
            "1/2",
            "--out",
            s(&out),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let pid = child.id();
    let deadline = Instant::now() + Duration::from_secs(120);
    while std::fs::read_to_string(&lock).ok().as_deref() != Some(&format!("{pid}\n")) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the long shard ended before it was killed"
        );
        assert!(Instant::now() < deadline, "no lock with pid {pid}");
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(
        std::fs::read_to_string(&lock).unwrap(),
        format!("{pid}\n"),
        "SIGKILL leaves the dead holder's id"
    );
    assert!(!out.exists());
    let o = small_shard(&out);
    let err = stderr(&o);
    assert!(o.status.success(), "{err}");
    let said: Vec<&str> = err.lines().filter(|l| l.contains("took over")).collect();
    assert_eq!(said.len(), 1, "{err}");
    assert!(
        said[0].contains(&format!("sphstab process {pid}")) && said[0].contains(s(&lock)),
        "{err}"
    );
    assert!(out.exists());
    assert_eq!(std::fs::read_to_string(&lock).unwrap(), "", "released");
}
