//! Runs that survive a hard kill and a full disk, and checkpoints that cannot lie.
//!
//! - A run writes its checkpoint as it goes, at the cadence it is given.
//! - SIGKILLed at random moments, several times, and resumed each time, it ends bit for bit as
//!   the run that was never killed (diagnostics, snapshots, index, summary but its wall time).
//! - A write that fails for want of room (a file-size limit, EFBIG) stops the run with one line
//!   naming the file; the last checkpoint stays intact and the resumed run is again the
//!   uninterrupted one.
//! - A truncated, edited, other-version, non-sphstab or other run's checkpoint is refused in
//!   one line with exit code 2, and nothing is changed.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use sha2::{Digest, Sha256};
use sphstab::progress::Progress;
use sphstab::scene::checkpoint::{Checkpoint, RunManifest, SceneSource};
use sphstab::scene::run::{RunControl, run_controlled};

use super::checkpoint::{FLUID, SOLID, resume_cli, same_run, scene_file, scratch};
use super::common::Rng;

const BIN: &str = env!("CARGO_BIN_EXE_sphstab");

/// FLUID with a row every step (so the diagnostics outgrow a checkpoint), a snapshot every 50
/// steps, and a long end: runs are stopped by --max-steps.
fn long_fluid() -> String {
    FLUID
        .replace("end = 6.0", "end = 1000.0")
        .replace("diagnostics_every = 10", "diagnostics_every = 1")
        .replace("snapshot_every = 100", "snapshot_every = 50")
}

const STEPS: &str = "1500";

fn simulate(args: &[&str], scene: Option<&Path>, out: &Path) -> Command {
    let mut c = Command::new(BIN);
    c.arg("simulate");
    match scene {
        Some(s) => c.arg(s).arg("--out").arg(out),
        None => c.arg("--resume").arg(out),
    };
    c.args(["--max-steps", STEPS]).args(args);
    c
}

/// Complete rows of a diagnostics file (header excluded).
fn rows(csv: &Path) -> usize {
    std::fs::read(csv).map_or(0, |t| {
        t.iter().filter(|&&b| b == b'\n').count().saturating_sub(1)
    })
}

/// An observer that reads the run directory's checkpoint each time it is told a step.
struct Watch {
    dir: PathBuf,
    seen: Mutex<Vec<(u64, u64)>>,
}

impl Progress for Watch {
    fn advance(&self, done: u64, _total: Option<u64>) {
        if done > 0 {
            let at = Checkpoint::load(&self.dir).unwrap().sim.step;
            self.seen.lock().unwrap().push((done, at));
        }
    }
}

/// With `checkpoint_every = 7` the checkpoint on disk when step k (k >= 1) is reported, before
/// that step's outputs, is the one of the last multiple of 7 below k; step 0's is written
/// before the first step.
#[test]
fn a_run_writes_its_checkpoint_as_it_goes_at_its_cadence() {
    let root = scratch("cadence");
    let file = scene_file(&root, FLUID);
    let (source, scene) = SceneSource::read(&file, false).unwrap();
    let dir = root.join("run");
    let watch = Watch {
        dir: dir.clone(),
        seen: Mutex::new(Vec::new()),
    };
    let control = RunControl {
        progress: &watch,
        source: Some(&source),
        checkpoint_every: Some(7),
        ..RunControl::default()
    };
    let s = run_controlled(&scene, &source.file, &dir, control).unwrap();
    assert_eq!((s.status, s.steps), ("ok", 300));
    let seen = watch.seen.lock().unwrap();
    assert_eq!(seen.len(), 300);
    for &(k, at) in seen.iter() {
        assert_eq!(at, (k - 1) / 7 * 7, "step {k}");
    }
    assert!(
        !Checkpoint::path(&dir).exists(),
        "a finished run removes its checkpoint"
    );
    assert_eq!(
        std::fs::read_to_string(RunManifest::path(&dir)).unwrap(),
        serde_json::to_string_pretty(&RunManifest::of(&source)).unwrap() + "\n"
    );
    std::fs::remove_dir_all(&root).ok();
}

fn wait_for_rows(child: &mut Child, csv: &Path, target: usize) {
    let start = Instant::now();
    while rows(csv) < target {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before {target} rows"
        );
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "the run stalled"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
}

/// Four SIGKILLs at random rows (the checkpoint every 7 steps, the rows every step, the
/// snapshots every 50: a kill mostly lands after rows and sometimes snapshots that the last
/// checkpoint does not cover), each followed by `--resume`: the finished run is the one that
/// was never killed, byte for byte.
#[cfg(unix)]
#[test]
fn sigkill_at_random_steps_then_resume_is_the_uninterrupted_run_bit_for_bit() {
    let root = scratch("sigkill");
    let file = scene_file(&root, &long_fluid());
    let every = ["--checkpoint-every", "7"];
    let whole = root.join("whole");
    let status = simulate(&every, Some(&file), &whole).status().unwrap();
    assert_eq!(status.code(), Some(0));
    let cut = root.join("cut");
    let csv = cut.join("diagnostics.csv");
    let mut rng = Rng::new(26);
    let mut child = simulate(&every, Some(&file), &cut).spawn().unwrap();
    let mut beyond = 0;
    let mut killed: Option<u32> = None;
    for kill in 0..4 {
        // Kill k lands in rows 300k + [50, 300).
        let target = 300 * kill + 50 + rng.below(250) as usize;
        wait_for_rows(&mut child, &csv, target);
        child.kill().unwrap();
        child.wait().unwrap();
        took_over(&mut child, killed);
        let ckpt = Checkpoint::load(&cut).unwrap();
        let seen = rows(&csv);
        assert!(ckpt.sim.step as usize <= seen, "kill {kill}");
        beyond += seen - 1 - ckpt.sim.step as usize;
        killed = Some(child.id());
        child = simulate(&every, None, &cut)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
    }
    assert!(
        beyond > 0,
        "no kill left a row after its checkpoint: the cut was not tested"
    );
    assert_eq!(child.wait().unwrap().code(), Some(0));
    took_over(&mut child, killed);
    same_run(&whole, &cut);
    std::fs::remove_dir_all(&root).ok();
}

/// A resumed run (stderr piped) said it took over the lock of the killed process `killed`.
fn took_over(child: &mut Child, killed: Option<u32>) {
    use std::io::Read;
    if let Some(pid) = killed {
        let mut err = String::new();
        child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut err)
            .unwrap();
        assert!(
            err.contains(&format!(
                "from sphstab process {pid}, which ended without releasing it"
            )),
            "{err}"
        );
    }
}

/// A run directory held by another process (here the test itself, through the library's
/// lock) is refused to a new run and to a resume with exit code 2, in one line naming the
/// holder's process id, and nothing in it is touched.
#[test]
fn a_second_simulate_on_a_held_directory_is_refused_naming_the_holder() {
    use sphstab::lock::DirLock;
    let root = scratch("held");
    let file = scene_file(&root, FLUID);
    let dir = root.join("run");
    let (source, scene) = SceneSource::read(&file, false).unwrap();
    let control = RunControl {
        max_steps: Some(23),
        source: Some(&source),
        ..RunControl::default()
    };
    run_controlled(&scene, &source.file, &dir, control).unwrap();
    let before = std::fs::read(Checkpoint::path(&dir)).unwrap();
    let held = DirLock::acquire(&dir).unwrap();
    let pid = std::process::id();
    for args in [
        vec![file.as_os_str(), "--out".as_ref(), dir.as_os_str()],
        vec!["--resume".as_ref(), dir.as_os_str()],
    ] {
        let out = Command::new(BIN)
            .arg("simulate")
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(&format!("in use by sphstab process {pid}")) && err.lines().count() == 1,
            "{args:?}: {err}"
        );
        assert_eq!(std::fs::read(Checkpoint::path(&dir)).unwrap(), before);
    }
    drop(held);
    let (code, err) = resume_cli(&dir);
    assert_eq!(code, Some(0), "{err}");
    std::fs::remove_dir_all(&root).ok();
}

/// A file-size limit (RLIMIT_FSIZE, with SIGXFSZ ignored so a write fails with EFBIG, as on a
/// full disk) twice a checkpoint's size: the diagnostics outgrow it, the run stops with one
/// line naming diagnostics.csv and exit code 1, the last checkpoint loads, and the run
/// resumed without the limit is the uninterrupted one.
#[cfg(unix)]
#[test]
fn a_full_disk_stops_the_run_naming_the_file_and_resume_continues_once_there_is_room() {
    use std::os::unix::process::CommandExt;
    let root = scratch("full");
    let file = scene_file(&root, &long_fluid());
    let whole = root.join("whole");
    let every = ["--checkpoint-every", "100"];
    let status = simulate(&every, Some(&file), &whole).status().unwrap();
    assert_eq!(status.code(), Some(0));
    let size = |p: PathBuf| std::fs::metadata(p).unwrap().len();
    let limit = 2 * size(Checkpoint::path(&whole));
    let csv_size = size(whole.join("diagnostics.csv"));
    assert!(
        csv_size as f64 > 1.2 * limit as f64 && size(whole.join("snapshot_00000000.vtu")) < limit,
        "the scene must write diagnostics larger than the limit {limit} ({csv_size} bytes) \
         and snapshots smaller"
    );
    let cut = root.join("cut");
    let mut cmd = simulate(&every, Some(&file), &cut);
    // SAFETY: setrlimit and signal are async-signal-safe and touch only the child.
    unsafe {
        cmd.pre_exec(move || {
            let r = libc::rlimit {
                rlim_cur: limit,
                rlim_max: limit,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &r) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            Ok(())
        });
    }
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    let last = err.lines().last().unwrap_or_default();
    assert!(
        last.contains(&cut.join("diagnostics.csv").display().to_string())
            && last.contains("File too large"),
        "{err}"
    );
    assert!(size(cut.join("diagnostics.csv")) <= limit);
    let ckpt = Checkpoint::load(&cut).unwrap();
    assert!(
        ckpt.sim.step > 0 && ckpt.sim.step.is_multiple_of(100) && ckpt.sim.step < 1500,
        "{}",
        ckpt.sim.step
    );
    let status = simulate(&every, None, &cut).status().unwrap();
    assert_eq!(status.code(), Some(0));
    same_run(&whole, &cut);
    std::fs::remove_dir_all(&root).ok();
}

/// The checksum as docs/guide.md states it: SHA-256 of "VERSION\nFINGERPRINT\n" and the
/// state's bytes.
fn seal(version: u64, fingerprint: &str, state: &str) -> String {
    let mut h = Sha256::new();
    h.update(format!("{version}\n{fingerprint}\n"));
    h.update(state);
    let sum: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    format!(
        "{{\"format_version\":{version},\"scene_fingerprint\":\"{fingerprint}\",\
         \"checksum\":\"sha256:{sum}\",\"state\":{state}}}"
    )
}

/// The state's text in a checkpoint file: everything after `"state":` but the closing brace.
fn state_of(text: &str) -> &str {
    let at = text.find("\"state\":").unwrap() + "\"state\":".len();
    &text[at..text.len() - 1]
}

/// The scene fingerprint as documented: SHA-256 of "full\n" and the scene's text, 16 hex
/// digits.
fn fingerprint(text: &str) -> String {
    let mut h = Sha256::new();
    h.update("full\n");
    h.update(text);
    h.finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect::<String>()[..16]
        .to_string()
}

/// Every kind of lying checkpoint, refused in one line with exit code 2, naming what is
/// wrong, with the run's files left as they were. A checkpoint sealed by the documented
/// formula (computed here with sha2, not by the crate) is accepted.
#[test]
fn a_checkpoint_that_is_truncated_edited_foreign_or_of_another_run_is_refused() {
    let root = scratch("lying");
    let start = |name: &str, text: &str| {
        let dir = root.join(name);
        std::fs::create_dir_all(&dir).unwrap();
        let file = scene_file(&dir, text);
        let (source, scene) = SceneSource::read(&file, false).unwrap();
        let control = RunControl {
            max_steps: Some(23),
            source: Some(&source),
            ..RunControl::default()
        };
        let run = dir.join("run");
        run_controlled(&scene, &source.file, &run, control).unwrap();
        let text = std::fs::read_to_string(Checkpoint::path(&run)).unwrap();
        (run, text)
    };
    let (run, good) = start("fluid", FLUID);
    let (_, solid) = start("solid", SOLID);
    let state = state_of(&good);
    let fp = fingerprint(FLUID);
    assert!(
        good.contains(&format!("\"scene_fingerprint\":\"{fp}\"")),
        "{good}"
    );
    assert_eq!(seal(2, &fp, state), good, "the documented seal");
    let from = state.find("\"x\":").unwrap();
    let digit = from
        + state[from..]
            .find(|c: char| ('1'..='9').contains(&c))
            .unwrap();
    let mut flipped = state.to_string();
    let d = flipped.as_bytes()[digit];
    assert!(d.is_ascii_digit(), "{}", &state[digit - 8..digit + 8]);
    flipped.replace_range(digit..=digit, if d == b'7' { "8" } else { "7" });
    let edited = good.replace(state, &flipped);
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "truncated",
            good[..good.len() * 2 / 3].to_string(),
            "truncated checkpoint",
        ),
        ("empty", String::new(), "truncated checkpoint"),
        (
            "a digit edited",
            edited,
            "edited or damaged checkpoint: its checksum",
        ),
        (
            "the fingerprint edited",
            good.replace(&fp, "0123456789abcdef"),
            "edited or damaged checkpoint: its checksum",
        ),
        (
            "the fingerprint forged with a valid checksum",
            seal(2, "0123456789abcdef", state),
            "its scene_fingerprint 0123456789abcdef is not that of the scene it holds",
        ),
        (
            "an older format",
            seal(1, &fp, state),
            "checkpoint format_version 1; this build reads format_version 2",
        ),
        (
            "not sphstab's",
            "{\"a\": 1}".into(),
            "not a sphstab checkpoint",
        ),
        (
            "not JSON",
            "checkpoint".into(),
            "not a sphstab checkpoint: not JSON",
        ),
        ("another run's", solid, "the checkpoint of another run"),
    ];
    let csv = std::fs::read(run.join("diagnostics.csv")).unwrap();
    for (name, text, expect) in cases {
        std::fs::write(Checkpoint::path(&run), &text).unwrap();
        let (code, err) = resume_cli(&run);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(
            err.contains(expect) && err.lines().count() == 1,
            "{name}: {err}"
        );
        assert_eq!(
            std::fs::read(run.join("diagnostics.csv")).unwrap(),
            csv,
            "{name}"
        );
        assert_eq!(
            std::fs::read_to_string(Checkpoint::path(&run)).unwrap(),
            text,
            "{name}"
        );
    }
    // Without run.json nothing tells whose checkpoint it is.
    std::fs::write(Checkpoint::path(&run), &good).unwrap();
    std::fs::remove_file(RunManifest::path(&run)).unwrap();
    let (code, err) = resume_cli(&run);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("cannot tell which run this checkpoint is of") && err.lines().count() == 1,
        "{err}"
    );
    // A diagnostics file missing rows the checkpoint counts on.
    std::fs::write(
        RunManifest::path(&run),
        serde_json::to_string(&RunManifest::of(&Checkpoint::load(&run).unwrap().source)).unwrap(),
    )
    .unwrap();
    let text = String::from_utf8(csv).unwrap();
    let short: String = text.lines().take(2).map(|l| format!("{l}\n")).collect();
    std::fs::write(run.join("diagnostics.csv"), &short).unwrap();
    let (code, err) = resume_cli(&run);
    assert_eq!(code, Some(2), "{err}");
    // Rows at steps 0, 10, 20 up to step 23; one is left.
    assert!(
        err.contains("holds 1 of the 3 diagnostics rows up to the checkpoint's step 23"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(run.join("diagnostics.csv")).unwrap(),
        short
    );
    std::fs::remove_dir_all(&root).ok();
}

/// A torn last row (a kill or a full disk mid-write) is never kept, even when its step field
/// reads as a step the checkpoint covers.
#[test]
fn a_torn_row_is_dropped_when_the_diagnostics_are_cut() {
    use sphstab::solver::output::DiagnosticsCsv;
    let root = scratch("torn");
    let csv = root.join("diagnostics.csv");
    std::fs::write(&csv, "time,step,e\n0,0,1\n0.1,1,2\n0.2,2,3\n0.3,3").unwrap();
    let (kept, rows) = DiagnosticsCsv::kept(&csv, |s| s <= 3).unwrap();
    assert_eq!(
        (kept.as_str(), rows),
        ("time,step,e\n0,0,1\n0.1,1,2\n0.2,2,3\n", 3)
    );
    std::fs::write(&csv, "time,step,e\n0,0,1\n0.1,1\n").unwrap();
    let (kept, rows) = DiagnosticsCsv::kept(&csv, |s| s <= 3).unwrap();
    assert_eq!((kept.as_str(), rows), ("time,step,e\n0,0,1\n", 1));
    std::fs::remove_dir_all(&root).ok();
}

/// `output.checkpoint_every` is a step count of at least 1, named with its line when not.
#[test]
fn the_checkpoint_interval_is_checked_with_its_key_and_line() {
    let text = FLUID.replace(
        "snapshot_every = 100",
        "snapshot_every = 100\ncheckpoint_every = 0",
    );
    let err = sphstab::scene::Scene::parse(&text, "s.toml")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("s.toml:")
            && err.contains("output.checkpoint_every = 0 is out of range")
            && err.contains("expected an integer in 1..="),
        "{err}"
    );
}
