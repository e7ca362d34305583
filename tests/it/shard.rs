//! Sharded maps through the binary: `sphstab map --shard I/N` and `sphstab merge` give the
//! unsharded CSV byte for byte, and every bad shard or bad set of parts is refused in one line
//! (exit code 2) without writing anything.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::binary::{assert_no_temporaries, fresh, sphstab};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh directory for one test.
fn dir(name: &str) -> PathBuf {
    fresh("shard", name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// 2 kernels × 7 spacings × 5 stresses = 70 rows, not divisible by 3.
fn spec(lattice: &str, k_samples: &str) -> Vec<String> {
    [
        "--kernel",
        "cubic-spline,wendland-c2",
        "--lattice",
        lattice,
        "--spacing",
        "0.5:1.5:7",
        "--stress",
        "-0.2:0.2:5",
        "--k-samples",
        k_samples,
    ]
    .map(String::from)
    .to_vec()
}

fn map(spec: &[String], extra: &[&str]) -> Output {
    let mut args = vec!["map"];
    args.extend(spec.iter().map(String::as_str));
    args.extend(extra);
    sphstab(&args)
}

/// Writes shards 1..=n of `spec` into `dir` and returns their paths.
fn shards(dir: &Path, tag: &str, spec: &[String], n: usize) -> Vec<PathBuf> {
    (1..=n)
        .map(|i| {
            let p = dir.join(format!("{tag}_{i}.csv"));
            let o = map(spec, &["--shard", &format!("{i}/{n}"), "--out", s(&p)]);
            assert!(o.status.success(), "shard {i}/{n}: {}", stderr(&o));
            p
        })
        .collect()
}

fn merge(parts: &[&Path], out: &Path) -> Output {
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(|p| s(p)));
    args.extend(["--out", s(out)]);
    sphstab(&args)
}

#[test]
fn three_shards_merge_to_the_unsharded_csv_byte_for_byte_on_every_kind_of_lattice() {
    // The chain (lower envelope over the stresses), the square lattice (the vectorised 2 × 2
    // path) and fcc (3 × 3 eigen-solves); shard boundaries fall inside (kernel, spacing) rows.
    for lattice in ["chain", "square", "fcc"] {
        let d = dir(&format!("three_{lattice}"));
        let spec = spec(lattice, "3");
        let full = d.join("full.csv");
        let o = map(&spec, &["--out", s(&full)]);
        assert!(o.status.success(), "{}", stderr(&o));
        let parts = shards(&d, "part", &spec, 3);
        let mut rows = Vec::new();
        for (i, p) in parts.iter().enumerate() {
            let text = std::fs::read_to_string(p).unwrap();
            let first = text.lines().next().unwrap();
            let prefix = format!("# sphstab map shard {}/3 rows ", i + 1);
            assert!(first.starts_with(&prefix), "{first}");
            assert!(first.contains(" of 70, spec "), "{first}");
            rows.push(text.lines().count() - 2);
        }
        assert_eq!(rows, [23, 23, 24], "contiguous, balanced slices");
        // Given in any order.
        let merged = d.join("merged.csv");
        let o = merge(&[&parts[2], &parts[0], &parts[1]], &merged);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(
            std::fs::read(&merged).unwrap(),
            std::fs::read(&full).unwrap(),
            "{lattice}: merged shards against the unsharded map"
        );
    }
}

#[test]
fn one_shard_is_the_whole_map() {
    let d = dir("one");
    let spec = spec("square", "3");
    let full = d.join("full.csv");
    let o = map(&spec, &["--out", s(&full)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let parts = shards(&d, "part", &spec, 1);
    let text = std::fs::read_to_string(&parts[0]).unwrap();
    assert!(
        text.starts_with("# sphstab map shard 1/1 rows 1..70 of 70, spec "),
        "{text}"
    );
    let full_text = std::fs::read_to_string(&full).unwrap();
    assert_eq!(text.split_once('\n').unwrap().1, full_text);
    let merged = d.join("merged.csv");
    let o = merge(&[&parts[0]], &merged);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&merged).unwrap(), full_text);
}

#[test]
fn merge_draws_the_same_figure_as_the_unsharded_map() {
    let d = dir("plot");
    let spec = spec("chain", "8");
    let (full, png) = (d.join("full.csv"), d.join("full.png"));
    let o = map(&spec, &["--out", s(&full), "--plot", s(&png)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let parts = shards(&d, "part", &spec, 2);
    let (merged, mpng) = (d.join("merged.csv"), d.join("merged.png"));
    let o = sphstab(&[
        "merge",
        s(&parts[0]),
        s(&parts[1]),
        "--out",
        s(&merged),
        "--plot",
        s(&mpng),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(&merged).unwrap(),
        std::fs::read(&full).unwrap()
    );
    assert_eq!(
        std::fs::read(d.join("merged.svg")).unwrap(),
        std::fs::read(d.join("full.svg")).unwrap()
    );
    assert!(std::fs::read(&mpng).unwrap().starts_with(b"\x89PNG"));
}

/// Asserts a refused merge: exit code 2, one line on stderr naming `names`, no output.
fn refused(parts: &[&Path], out: &Path, names: &str, problem: &str) {
    let o = merge(parts, out);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{parts:?}: {err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.contains(names), "'{err}' should name {names}");
    assert!(err.contains(problem), "'{err}' should say {problem}");
    assert!(!out.exists(), "{parts:?}: nothing may be written");
    assert_no_temporaries(out.parent().unwrap());
}

#[test]
fn merge_refuses_missing_duplicate_foreign_and_non_shard_parts_without_writing() {
    let d = dir("refused");
    let spec_a = spec("chain", "4");
    let spec_b = spec("chain", "5");
    let a = shards(&d, "a", &spec_a, 3);
    let b = shards(&d, "b", &spec_b, 3);
    let out = d.join("merged.csv");

    refused(&[&a[0], &a[2]], &out, "a_1.csv", "shard 2/3");
    refused(
        &[&a[0], &a[1], &a[2], &a[1]],
        &out,
        "a_2.csv",
        "duplicate shard 2/3",
    );
    refused(&[&a[0], &b[1], &a[2]], &out, "b_2.csv", "different maps");

    let plain = d.join("plain.csv");
    let o = map(&spec_a, &["--out", s(&plain)]);
    assert!(o.status.success(), "{}", stderr(&o));
    refused(&[&a[0], &plain], &out, "plain.csv", "not a shard");

    let binary = d.join("binary.csv");
    std::fs::write(&binary, b"\xff\xfe# sphstab map shard\n").unwrap();
    refused(&[&binary], &out, "binary.csv", "not UTF-8");

    let absent = d.join("absent.csv");
    refused(&[&a[0], &absent], &out, "absent.csv", "cannot read");

    // A part cut short after its header: the row count no longer matches its first line.
    let text = std::fs::read_to_string(&a[1]).unwrap();
    let short = d.join("short.csv");
    std::fs::write(
        &short,
        text.lines().take(3).collect::<Vec<_>>().join("\n") + "\n",
    )
    .unwrap();
    refused(&[&a[0], &short, &a[2]], &out, "short.csv", "rows");

    // An edited spec no longer matches the fingerprint.
    let edited = d.join("edited.csv");
    std::fs::write(&edited, text.replacen("0.5:1.5:7", "0.5:1.6:7", 1)).unwrap();
    refused(&[&a[0], &edited, &a[2]], &out, "edited.csv", "fingerprint");
}

#[test]
fn bad_shards_are_refused_in_one_line_naming_the_flag() {
    let d = dir("bad");
    let out = d.join("x.csv");
    let spec = spec("chain", "4");
    for (shard, fragment) in [
        ("0/3", "1 <= I <= N"),
        ("4/3", "1 <= I <= N"),
        ("x", "1 <= I <= N"),
        ("1/0", "1 <= I <= N"),
        ("3", "1 <= I <= N"),
        // 70 rows: at most 70 shards.
        ("1/71", "1..=70"),
    ] {
        let o = map(&spec, &["--shard", shard, "--out", s(&out)]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "--shard {shard}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("--shard") && err.contains(shard), "{err}");
        assert!(err.contains(fragment), "'{err}' should list {fragment}");
        assert!(!out.exists());
    }
    let png = d.join("x.png");
    let o = map(
        &spec,
        &["--shard", "1/3", "--out", s(&out), "--plot", s(&png)],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("--plot") && err.contains("sphstab merge"),
        "{err}"
    );
    assert!(!out.exists() && !png.exists());
}

/// 64-bit FNV-1a (offset basis 0xcbf29ce484222325, prime 0x100000001b3), written here again
/// from its definition.
fn fnv1a(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The canonical spec text of [`spec`] on the chain with `k` k-samples.
fn chain_spec_text(k: &str) -> String {
    format!(
        "--kernel cubic-spline,wendland-c2 --lattice chain --spacing 0.5:1.5:7 --stress \
         -0.2:0.2:5 --k-samples {k} --branch all"
    )
}

#[test]
fn a_complete_shard_is_kept_and_a_cut_or_foreign_one_is_recomputed() {
    let d = dir("resume");
    let spec_a = spec("chain", "4");
    let a = shards(&d, "a", &spec_a, 3);
    let b = shards(&d, "b", &spec("chain", "5"), 3);
    let (fp_a, fp_b) = (fnv1a(&chain_spec_text("4")), fnv1a(&chain_spec_text("5")));
    let original = std::fs::read_to_string(&a[1]).unwrap();
    assert!(
        original.starts_with(&format!(
            "# sphstab map shard 2/3 rows 24..46 of 70, spec {fp_a}: {}\n",
            chain_spec_text("4")
        )),
        "{original}"
    );
    let rerun = || {
        let o = map(&spec_a, &["--shard", "2/3", "--out", s(&a[1])]);
        assert!(o.status.success(), "{}", stderr(&o));
        stderr(&o)
    };

    // Complete: kept as it is. The edit of one growth rate (still a number) shows that the
    // file was not recomputed.
    let row = original.lines().nth(2).unwrap();
    let fields: Vec<&str> = row.split(',').collect();
    let with_rate = |rate: &str| {
        let edited = [&fields[..4], &[rate], &fields[5..]].concat().join(",");
        original.replacen(&format!("\n{row}\n"), &format!("\n{edited}\n"), 1)
    };
    let kept = with_rate("12345");
    assert_ne!(kept, original);
    std::fs::write(&a[1], &kept).unwrap();
    let err = rerun();
    let skipped = format!(
        "{}: shard 2/3 of spec {fp_a} already complete; skipped",
        a[1].display()
    );
    assert_eq!(err.trim_end(), skipped);
    assert_eq!(std::fs::read_to_string(&a[1]).unwrap(), kept);

    // Cut short: a row missing, or the last row's newline missing.
    for (cut, says) in [
        (
            original.lines().take(20).collect::<Vec<_>>().join("\n") + "\n",
            "has 18 rows, its first line announces 23",
        ),
        (original[..original.len() - 1].to_string(), "cut short"),
        (with_rate("x"), "not a number"),
    ] {
        std::fs::write(&a[1], &cut).unwrap();
        let err = rerun();
        assert!(
            err.contains(&format!("shard 2/3 of spec {fp_a} is incomplete"))
                && err.contains(says)
                && err.contains("recomputing"),
            "'{err}' should say {says}"
        );
        assert_eq!(std::fs::read_to_string(&a[1]).unwrap(), original);
    }

    // Another map's shard, another shard of this map, and a file that is no shard.
    std::fs::copy(&b[1], &a[1]).unwrap();
    let err = rerun();
    assert!(
        err.contains(&format!(
            "holds shard 2/3 of spec {fp_b}, not shard 2/3 of spec {fp_a}; recomputing"
        )),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&a[1]).unwrap(), original);
    std::fs::copy(&a[0], &a[1]).unwrap();
    let err = rerun();
    assert!(err.contains("holds shard 1/3"), "{err}");
    assert_eq!(std::fs::read_to_string(&a[1]).unwrap(), original);
    std::fs::write(&a[1], "x,y\n1,2\n").unwrap();
    let err = rerun();
    assert!(err.contains("not a complete shard file"), "{err}");
    assert_eq!(std::fs::read_to_string(&a[1]).unwrap(), original);
}

#[test]
fn merge_of_shards_of_two_maps_names_both_files_and_both_fingerprints() {
    let d = dir("two_maps");
    let a = shards(&d, "a", &spec("chain", "4"), 2);
    let b = shards(&d, "b", &spec("chain", "5"), 2);
    let out = d.join("merged.csv");
    let (fp_a, fp_b) = (fnv1a(&chain_spec_text("4")), fnv1a(&chain_spec_text("5")));
    for (parts, first, second) in [
        ([&a[0], &b[1]], (&a[0], &fp_a), (&b[1], &fp_b)),
        ([&b[0], &a[1]], (&b[0], &fp_b), (&a[1], &fp_a)),
    ] {
        let o = merge(&parts.map(PathBuf::as_path), &out);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        for (file, fp) in [first, second] {
            assert!(
                err.contains(s(file)),
                "'{err}' should name {}",
                file.display()
            );
            assert!(err.contains(fp.as_str()), "'{err}' should name {fp}");
        }
        assert!(!out.exists());
    }
}
