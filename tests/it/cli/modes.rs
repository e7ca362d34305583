//! `sphstab modes` through the binary: contract keys, ParaView output, the sparse path,
//! snapshots and CSV.

use super::json;
use crate::common;
use common::binary::{assert_no_temporaries, sphstab};
use std::path::PathBuf;

/// `modes` on a periodic chain of 16 sites in tension (cubic spline, q = 1, s = 0.1).
const CHAIN_MODES: &[&str] = &[
    "modes",
    "--from-lattice",
    "chain",
    "--kernel",
    "cubic-spline",
    "--spacing",
    "1",
    "--stress",
    "0.1",
    "--cells",
    "16",
];

/// `modes --from-lattice ... --format json` has the contract keys, and on the periodic chain in
/// tension its fastest mode is the lattice's zone-boundary rate (cubic spline, q = 1, s = 0.1:
/// γ = √0.8, DESIGN's nearest-neighbour closed form), to 1e-12.
#[test]
fn modes_json_has_the_contract_keys_and_the_lattice_rate() {
    let v = json(&[CHAIN_MODES, &["--top", "3", "--format", "json"]].concat());
    for key in ["n_particles", "matrix_size", "seconds", "modes"] {
        assert!(!v[key].is_null(), "{key}");
    }
    assert_eq!(v["n_particles"], 16);
    assert_eq!(v["matrix_size"], 16);
    let first = &v["modes"][0];
    for key in ["growth_rate", "omega2", "participation", "void_fraction"] {
        assert!(first[key].is_number(), "{key}");
    }
    // A periodic block has no surface: every mode sits in the interior.
    assert_eq!(first["location"], "interior");
    let g = first["growth_rate"].as_f64().unwrap();
    assert!((g - 0.8f64.sqrt()).abs() < 1e-12, "{g}");
    let o = sphstab(&[
        "modes",
        "--from-lattice",
        "square",
        "--kernel",
        "cubic-spline",
        "--spacing",
        "1",
        "--cells",
        "80",
        "--top",
        "60",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("dense limit"));
}

/// `modes --out DIR` writes the figures and, for ParaView, `modes.vtu`: read back by vtkio, the
/// periodic chain in tension (16 sites, q = 1, s = 0.1) has all 16 particles in the interior
/// (region 0) and as its fastest mode the zone-boundary mode k = π, u_i = ±(−1)^i/4 along the
/// chain (unit norm), to 1e-8: the sparse path's residual is ≤ 1e-11 of ‖S‖ ≈ 4 and the gap to
/// the next ω² is 0.21, so by Davis–Kahan the shape is within 2e-10.
#[test]
fn modes_out_writes_the_mode_shapes_for_paraview() {
    let dir = common::binary::fresh("modes_out", "chain");
    let o = sphstab(&[CHAIN_MODES, &["--top", "2", "--out", dir.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for file in ["modes.png", "modes.svg", "modes.vtu"] {
        assert!(dir.join(file).is_file(), "{file}");
    }
    let (points, arrays) = common::read_vtu(&dir.join("modes.vtu"));
    assert_eq!(points.len(), 16);
    let keys: Vec<&str> = arrays.keys().map(String::as_str).collect();
    assert_eq!(keys, ["mass", "mode_1", "mode_2", "region"]);
    assert!(
        arrays["region"].iter().all(|&r| r == 0.0),
        "{:?}",
        arrays["region"]
    );
    let mut order: Vec<usize> = (0..16).collect();
    order.sort_by(|&i, &j| points[i][0].total_cmp(&points[j][0]));
    let u = &arrays["mode_1"];
    let sign = u[3 * order[0]].signum();
    for (rank, &i) in order.iter().enumerate() {
        let expected = sign * if rank % 2 == 0 { 0.25 } else { -0.25 };
        assert!(
            (u[3 * i] - expected).abs() < 1e-8,
            "particle {i}: {}",
            u[3 * i]
        );
        assert!(u[3 * i + 1].abs() < 1e-12 && u[3 * i + 2].abs() < 1e-12);
    }
    assert_no_temporaries(&dir);
}

/// `modes` above the dense limit takes the sparse path: an 80 × 80 periodic square block in
/// tension (a 12 800 × 12 800 matrix) gives as its fastest mode the fastest of the lattice's
/// closed-form spectra over the block's commensurate wavevectors (Bloch; to 1e-9 relative:
/// the sparse path's ω² is within 1e-11 ‖S‖ of the truth), and says it took that path.
/// `--path sparse` below the limit gives `--path dense`'s rates (to 1e-9); more than 50
/// modes, or a scheme whose mass-weighted matrix is not symmetric, is refused on the sparse
/// path with exit 2 and the accepted range, while `--path auto` takes the dense path for it.
#[test]
fn modes_takes_the_sparse_path_above_the_dense_limit() {
    use sphstab::kernel::{Kernel, KernelName};
    use sphstab::lattice::{Lattice, LatticeName};
    use sphstab::stability::dispersion::LatticeDispersion;
    let block = [
        "modes",
        "--from-lattice",
        "square",
        "--kernel",
        "cubic-spline",
        "--spacing",
        "1",
        "--stress",
        "0.1",
    ];
    let mut args = block.to_vec();
    args.extend(["--cells", "80", "--top", "2", "--format", "json"]);
    let v = json(&args);
    assert_eq!(v["matrix_size"], 12_800);
    assert_eq!(v["path"], "sparse");
    assert_eq!(v["certified"], true);
    let rate = v["modes"][0]["growth_rate"].as_f64().unwrap();
    let kernel = Kernel::new(KernelName::CubicSpline, 2).unwrap();
    let closed = LatticeDispersion::new(&kernel, &Lattice::new(LatticeName::Square), 1.0).unwrap();
    let lowest = common::bloch_spectrum(&closed, 2, 80, 0.1)[0];
    let expected = (-lowest).sqrt();
    assert!(
        (rate - expected).abs() <= 1e-9 * expected,
        "{rate} vs {expected}"
    );
    let rates = |extra: &[&str]| -> Vec<f64> {
        let mut args = block.to_vec();
        args.extend(["--cells", "12", "--top", "4", "--format", "json"]);
        args.extend(extra);
        json(&args)["modes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["growth_rate"].as_f64().unwrap())
            .collect()
    };
    let (dense, sparse) = (rates(&["--path", "dense"]), rates(&["--path", "sparse"]));
    for (d, s) in dense.iter().zip(&sparse) {
        assert!((d - s).abs() <= 1e-9 * d, "{d} vs {s}");
    }
    // A free body: at its boundary the corrected scheme's matrix is not symmetric (on a
    // perfect periodic lattice the correction is the identity).
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("modes_sparse");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("body.toml");
    std::fs::write(
        &scene,
        "kernel = \"cubic-spline\"\n[lattice]\nname = \"square\"\ndx = 1.0\nh_over_dx = 1.3\n\n[[body]]\nshape = \"box\"\nlo = [0.0, 0.0]\nhi = [12.0, 9.0]\n\n[material]\nsound_speed = 1.0\nstress = 0.1\n\n[time]\ndt = 0.02\nend = 1.0\n",
    )
    .unwrap();
    let scene = scene.to_str().unwrap();
    let auto = json(&["modes", scene, "--scheme", "corrected", "--format", "json"]);
    assert_eq!(
        (
            auto["path"].as_str(),
            auto["self_adjoint"].as_bool(),
            auto["certified"].as_bool()
        ),
        (Some("dense"), Some(false), Some(true))
    );
    for (args, says) in [
        (
            [
                &block[..],
                &["--cells", "12", "--path", "sparse", "--top", "51"],
            ]
            .concat(),
            "expected 1..=50",
        ),
        (
            vec!["modes", scene, "--path", "sparse", "--scheme", "corrected"],
            "not symmetric",
        ),
    ] {
        let o = sphstab(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// `modes` reads the solver's own snapshot (.vtu) and a particle CSV: a free 12² body's t = 0
/// snapshot and its CSV give the same modes as the scene itself (the growth rates to 1e-12:
/// the same pair forces about the same state; only the file's round trip of the stresses
/// differs), and a snapshot without --kernel is refused naming the flag.
#[test]
fn modes_reads_snapshots_and_csv_like_the_scene() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("modes_inputs");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("body.toml");
    std::fs::write(
        &scene,
        "kernel = \"cubic-spline\"\n[lattice]\nname = \"square\"\ndx = 1.0\nh_over_dx = 1.2\n\n[[body]]\nshape = \"box\"\nlo = [0.0, 0.0]\nhi = [12.0, 12.0]\n\n[material]\nsound_speed = 1.0\nstress = 0.1\n\n[time]\ndt = 0.02\nend = 0.02\n\n[output]\nsnapshot_every = 1\n",
    )
    .unwrap();
    let out = dir.join("run");
    let o = sphstab(&[
        "simulate",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let vtu = out.join("snapshot_00000000.vtu");
    let c = sphstab::snapshot::read(&vtu, &Default::default()).unwrap();
    assert_eq!((c.dim, c.x.len()), (2, 144));
    let mut csv = String::from("x,y,mass,density,stress,h\n");
    for i in 0..c.x.len() {
        csv += &format!(
            "{:e},{:e},{:e},{:e},{:e},1.2\n",
            c.x[i][0], c.x[i][1], c.m[i], c.rho[i], c.sigma[i]
        );
    }
    let csv_path = dir.join("body.csv");
    std::fs::write(&csv_path, csv).unwrap();
    let rates = |args: &[&str]| -> Vec<f64> {
        let mut all = vec!["modes"];
        all.extend(args);
        all.extend(["--top", "6", "--format", "json"]);
        json(&all)["modes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["growth_rate"].as_f64().unwrap())
            .collect()
    };
    let from_scene = rates(&[scene.to_str().unwrap()]);
    let from_vtu = rates(&[
        vtu.to_str().unwrap(),
        "--kernel",
        "cubic-spline",
        "--h",
        "1.2",
    ]);
    let from_csv = rates(&[csv_path.to_str().unwrap(), "--kernel", "cubic-spline"]);
    assert!(from_scene[0] > 0.5);
    for (a, (b, c)) in from_scene.iter().zip(from_vtu.iter().zip(&from_csv)) {
        assert!(
            (a - b).abs() < 1e-12 * a && (a - c).abs() < 1e-12 * a,
            "{a} {b} {c}"
        );
    }
    let o = sphstab(&["modes", vtu.to_str().unwrap(), "--h", "1.2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--kernel"));
}
