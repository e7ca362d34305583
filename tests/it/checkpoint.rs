//! Nothing lost: a run stopped with a checkpoint (after --max-steps, or by SIGTERM through the
//! binary) and resumed is bit for bit the run that was never stopped: the same diagnostics
//! rows, snapshots and summary (but for the wall time).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

use sphstab::progress::Progress;
use sphstab::scene::checkpoint::{Checkpoint, SceneSource};
use sphstab::scene::run::{RunControl, resume, run_controlled, run_scene};

/// A periodic fluid block under compression (summation density).
pub const FLUID: &str = r#"
kernel = "wendland-c2"
[lattice]
name = "square"
cells = [16, 16]
spacing = 0.8
[material]
stress = -0.05
[initial]
jitter = 0.02
seed = 7
[time]
dt = 0.02
end = 6.0
[output]
diagnostics_every = 10
snapshot_every = 100
"#;

/// Two free elastic boxes colliding (continuity density, the deviatoric stress, artificial
/// viscosity and stress, XSPH): every integrated field, and particles that move far enough to
/// rebuild the Verlet list.
pub const SOLID: &str = r#"
kernel = "cubic-spline"
[lattice]
name = "square"
dx = 1.0
h_over_dx = 1.3
[[body]]
shape = "box"
lo = [0.0, 0.0]
hi = [8.0, 8.0]
velocity = [0.1, 0.0]
[[body]]
shape = "box"
lo = [9.5, 0.0]
hi = [17.5, 8.0]
velocity = [-0.1, 0.0]
[material]
kind = "solid"
youngs_modulus = 1.0
poisson_ratio = 0.3
density = 1.0
[effects]
density = "continuity"
viscosity = { alpha = 1.0, beta = 1.0 }
xsph = 0.5
artificial_stress = { epsilon = 0.3, n = 4 }
[time]
dt = 0.05
end = 30.0
[output]
diagnostics_every = 10
snapshot_every = 200
"#;

pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sphstab-ckpt-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every file of `a` but summary.json has the same bytes in `b` and neither has others (but
/// their checkpoints and run manifests, which a run without a source does not write); the
/// summaries agree but for the wall time and the checkpoint's path.
pub fn same_run(a: &Path, b: &Path) {
    let names = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n != "checkpoint.json" && n != "run.json")
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(a), names(b));
    for n in names(a) {
        let (x, y) = (
            std::fs::read(a.join(&n)).unwrap(),
            std::fs::read(b.join(&n)).unwrap(),
        );
        if n == "summary.json" {
            let strip = |t: &[u8]| -> String {
                String::from_utf8_lossy(t)
                    .lines()
                    .filter(|l| !l.contains("wall_seconds") && !l.contains("\"checkpoint\""))
                    .collect::<Vec<_>>()
                    .join("\n")
            };
            assert_eq!(strip(&x), strip(&y), "{n}");
        } else {
            assert!(
                x == y,
                "{n} differs between {} and {}",
                a.display(),
                b.display()
            );
        }
    }
}

pub fn scene_file(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("scene.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs `text` whole and in three parts (stops at steps 37 and 151, neither a diagnostics nor
/// a snapshot step) and compares the two directories.
fn stop_twice_and_compare(name: &str, text: &str) -> u64 {
    let root = scratch(name);
    let file = scene_file(&root, text);
    let (source, scene) = SceneSource::read(&file, false).unwrap();
    let whole = root.join("whole");
    let s = run_scene(&scene, &source.file, &whole).unwrap();
    assert_eq!(s.status, "ok");
    let parts = root.join("parts");
    let control = |max| RunControl {
        max_steps: Some(max),
        source: Some(&source),
        ..RunControl::default()
    };
    let first = run_controlled(&scene, &source.file, &parts, control(37)).unwrap();
    assert_eq!((first.status, first.steps), ("interrupted", 37));
    assert!(Checkpoint::path(&parts).exists());
    let second = resume(&parts, control(151)).unwrap();
    assert_eq!((second.status, second.steps), ("interrupted", 151));
    let last = resume(&parts, RunControl::default()).unwrap();
    assert_eq!((last.status, last.steps), ("ok", s.steps));
    assert!(
        !Checkpoint::path(&parts).exists(),
        "a finished run leaves no checkpoint"
    );
    same_run(&whole, &parts);
    std::fs::remove_dir_all(&root).ok();
    s.neighbour_rebuilds
}

#[test]
fn max_steps_then_resume_is_the_uninterrupted_run_bit_for_bit() {
    stop_twice_and_compare("fluid", FLUID);
}

#[test]
fn a_resumed_elastic_collision_is_the_uninterrupted_one_bit_for_bit() {
    let rebuilds = stop_twice_and_compare("solid", SOLID);
    assert!(
        rebuilds > 2,
        "the bodies must move enough to rebuild the candidates ({rebuilds})"
    );
}

/// An observer that records what it is told and asks to stop once `at` steps are done.
struct StopAt {
    at: u64,
    seen: Mutex<Vec<(u64, Option<u64>)>>,
}

impl Progress for StopAt {
    fn advance(&self, done: u64, total: Option<u64>) {
        self.seen.lock().unwrap().push((done, total));
    }

    fn should_stop(&self) -> bool {
        self.seen
            .lock()
            .unwrap()
            .last()
            .is_some_and(|s| s.0 >= self.at)
    }
}

#[test]
fn an_observer_asking_to_stop_leaves_a_checkpoint_that_resumes_bit_for_bit() {
    let root = scratch("observer");
    let file = scene_file(&root, FLUID);
    let (source, scene) = SceneSource::read(&file, false).unwrap();
    let whole = root.join("whole");
    let s = run_scene(&scene, &source.file, &whole).unwrap();
    // end / dt = 6.0 / 0.02 steps, told one by one from 0, with their planned count.
    assert_eq!(s.steps, 300);
    let parts = root.join("parts");
    let stop = StopAt {
        at: 37,
        seen: Mutex::new(Vec::new()),
    };
    let control = RunControl {
        progress: &stop,
        source: Some(&source),
        ..RunControl::default()
    };
    let first = run_controlled(&scene, &source.file, &parts, control).unwrap();
    assert_eq!((first.status, first.steps), ("interrupted", 37));
    let told: Vec<(u64, Option<u64>)> = (0..=37).map(|d| (d, Some(300))).collect();
    assert_eq!(*stop.seen.lock().unwrap(), told);
    // Without a source to checkpoint, the run cannot stop early and goes to its end.
    let unstoppable = StopAt {
        at: 0,
        seen: Mutex::new(Vec::new()),
    };
    let control = RunControl {
        progress: &unstoppable,
        ..RunControl::default()
    };
    let alone = run_controlled(&scene, &source.file, &root.join("alone"), control).unwrap();
    assert_eq!((alone.status, alone.steps), ("ok", 300));
    let last = resume(&parts, RunControl::default()).unwrap();
    assert_eq!((last.status, last.steps), ("ok", 300));
    same_run(&whole, &parts);
    std::fs::remove_dir_all(&root).ok();
}

#[test]
fn a_checkpoint_keeps_every_bit_of_the_state() {
    let root = scratch("state");
    let file = scene_file(&root, FLUID);
    let (source, scene) = SceneSource::read(&file, false).unwrap();
    let control = RunControl {
        max_steps: Some(23),
        source: Some(&source),
        ..RunControl::default()
    };
    run_controlled(&scene, &source.file, &root.join("run"), control).unwrap();
    let ckpt = Checkpoint::load(&root.join("run")).unwrap();
    let mut running = scene.start().unwrap();
    for _ in 0..23 {
        running.sim.step(0.02).unwrap();
    }
    let direct = running.sim.state();
    let bits = |v: &[[f64; 3]]| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&ckpt.sim.particles.x), bits(&direct.particles.x));
    assert_eq!(bits(&ckpt.sim.particles.v), bits(&direct.particles.v));
    assert_eq!(bits(&ckpt.sim.accel), bits(&direct.accel));
    assert_eq!(ckpt.sim, direct);
    std::fs::remove_dir_all(&root).ok();
}

/// `sphstab simulate --resume DIR`: the exit code and stderr.
pub fn resume_cli(dir: &Path) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sphstab"))
        .args(["simulate", "--resume"])
        .arg(dir)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn resume_refuses_a_missing_or_damaged_checkpoint_in_one_line() {
    let root = scratch("bad");
    let (code, err) = resume_cli(&root);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("no checkpoint") && err.lines().count() == 1,
        "{err}"
    );
    std::fs::write(Checkpoint::path(&root), "{\"version\": 1}").unwrap();
    let (code, err) = resume_cli(&root);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("not a sphstab checkpoint") && err.lines().count() == 1,
        "{err}"
    );
    std::fs::remove_dir_all(&root).ok();
}

/// A checkpoint that parses but cannot be its run's (a truncated file, a neighbour index past
/// the particles, row starts out of order, a field one entry short) is refused with exit 2 and
/// one line naming what is wrong, before anything is written: the run's diagnostics and the
/// damaged checkpoint itself are left as they were. Without the checks the first two would
/// panic on an index out of bounds in the neighbour filter.
#[test]
fn resume_refuses_a_checkpoint_inconsistent_with_its_particles() {
    let root = scratch("inconsistent");
    let file = scene_file(&root, FLUID);
    let (source, scene) = SceneSource::read(&file, false).unwrap();
    let run = root.join("run");
    let control = RunControl {
        max_steps: Some(23),
        source: Some(&source),
        ..RunControl::default()
    };
    run_controlled(&scene, &source.file, &run, control).unwrap();
    let good = Checkpoint::load(&run).unwrap();
    let diagnostics = std::fs::read(run.join("diagnostics.csv")).unwrap();
    let text = std::fs::read_to_string(Checkpoint::path(&run)).unwrap();
    let n = good.sim.particles.len();
    let edited = |edit: &dyn Fn(&mut Checkpoint)| {
        let mut c = Checkpoint::load(&run).unwrap();
        edit(&mut c);
        c.encode()
    };
    let cases: Vec<(&str, String, String)> = vec![
        (
            "truncated",
            text[..text.len() / 2].to_string(),
            "truncated checkpoint".into(),
        ),
        (
            "index past the particles",
            edited(&|c| c.sim.verlet.candidates[0].1[0] = n as u32 + 5),
            format!("name particle {} of {n}", n + 5),
        ),
        (
            "a pair in the row of its later particle",
            edited(&|c| c.sim.verlet.candidates[0].1[0] = 0),
            "pair particle 0 with 0, not with a later one".into(),
        ),
        (
            "row starts out of order",
            edited(&|c| c.sim.verlet.candidates[0].0[1] = usize::MAX / 2),
            "malformed row starts in chunk 0".into(),
        ),
        (
            "a short field",
            edited(&|c| {
                c.sim.particles.rho.pop();
            }),
            format!("`rho` has {} entries, not {n}", n - 1),
        ),
    ];
    for (name, damaged, expect) in cases {
        std::fs::write(Checkpoint::path(&run), &damaged).unwrap();
        let (code, err) = resume_cli(&run);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(
            err.contains(&expect) && err.lines().count() == 1,
            "{name}: {err}"
        );
        assert_eq!(
            std::fs::read(run.join("diagnostics.csv")).unwrap(),
            diagnostics,
            "{name}: the diagnostics are untouched"
        );
        assert_eq!(
            std::fs::read_to_string(Checkpoint::path(&run)).unwrap(),
            damaged,
            "{name}: the checkpoint is untouched"
        );
    }
    std::fs::remove_dir_all(&root).ok();
}

/// SIGTERM through the binary: the run finishes its step, writes the checkpoint and exits with
/// 130; resumed, it is the run that was not interrupted (both stopped at the same step by
/// --max-steps, so the comparison does not wait for the whole scene).
#[cfg(unix)]
#[test]
fn sigterm_checkpoints_and_resume_continues_bit_for_bit() {
    let root = scratch("sigterm");
    let file = scene_file(&root, &FLUID.replace("end = 6.0", "end = 1000.0"));
    let bin = env!("CARGO_BIN_EXE_sphstab");
    let stop = "2000";
    let whole = root.join("whole");
    let status = Command::new(bin)
        .args(["simulate"])
        .arg(&file)
        .arg("--out")
        .arg(&whole)
        .args(["--max-steps", stop])
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(0));
    let cut = root.join("cut");
    let mut child = Command::new(bin)
        .args(["simulate"])
        .arg(&file)
        .arg("--out")
        .arg(&cut)
        .spawn()
        .unwrap();
    // Wait for a few diagnostics rows (header, t = 0, then every 10 steps), then SIGTERM.
    let csv = cut.join("diagnostics.csv");
    let start = std::time::Instant::now();
    while std::fs::read_to_string(&csv).map_or(0, |t| t.lines().count()) < 4 {
        assert!(start.elapsed().as_secs() < 120, "the run never started");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let kill = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "interrupted runs exit with 130");
    let ckpt = Checkpoint::load(&cut).unwrap();
    assert!(
        ckpt.sim.step >= 20 && ckpt.sim.step < 2000,
        "{}",
        ckpt.sim.step
    );
    let summary = std::fs::read_to_string(cut.join("summary.json")).unwrap();
    assert!(summary.contains("\"status\": \"interrupted\""), "{summary}");
    let status = Command::new(bin)
        .args(["simulate", "--resume"])
        .arg(&cut)
        .args(["--max-steps", stop])
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(0));
    same_run(&whole, &cut);
    std::fs::remove_dir_all(&root).ok();
}
