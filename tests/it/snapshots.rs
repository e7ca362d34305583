//! Snapshots of other codes (`sphstab::snapshot`): the fixtures of
//! tests/fixtures/snapshots/make_fixtures.py (PySPH 1.0b2's own `dump`, DualSPHysics- and
//! ParaView-style VTK) read back to the values of the script's formulas, recomputed here in
//! the same float64 order; `modes` on a PySPH file equal to `modes` on the CSV of the same
//! formulas; and every refusal one line naming the file and the array, exit code 2.
//!
//! Tolerances: float64 arrays exactly (the formulas are evaluated left to right in IEEE
//! arithmetic by numpy and here alike, and the files store the bits); float32 arrays to 1e-7
//! relative (the script rounds each float64 value to the nearest float32, a relative error of
//! at most 2⁻²⁴ ≈ 6e-8, and the reader widens it exactly).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use hdf5_pure::FileBuilder;
use sphstab::snapshot::{
    FieldMap, Quantity, ReadOptions, Snapshot, SnapshotError, from_named_arrays, read,
};

use crate::common::binary::{fresh, sphstab, sphstab_json};

const NX: usize = 8;
const NY: usize = 6;
const DX: f64 = 0.1;
const H: f64 = 0.13;
const M: f64 = 0.01;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/snapshots")
        .join(name)
}

/// The lattice of make_fixtures.py: particle k = j·NX + i at (DX·i, DX·j).
fn lattice() -> Vec<(f64, f64)> {
    (0..NY)
        .flat_map(|j| (0..NX).map(move |i| (DX * i as f64, DX * j as f64)))
        .collect()
}

/// ρ and p of the script, in its evaluation order.
fn rho_p(x: f64, y: f64) -> (f64, f64) {
    (
        1.0 + 0.05 * x - 0.02 * y + 0.01 * x * y,
        0.5 * x * x - 0.3 * y + 0.1,
    )
}

/// S₀₀, S₀₁, S₀₂, S₁₁, S₁₂, S₂₂ of the script.
fn deviatoric(x: f64, y: f64) -> [f64; 6] {
    [
        0.02 * x,
        0.01 * y - 0.005,
        0.0,
        0.003 - 0.02 * x,
        0.0,
        0.004,
    ]
}

fn read_ok(name: &str, options: &ReadOptions) -> Snapshot {
    read(&fixture(name), options).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Positions, m, ρ and σ = −p of the fluid lattice, to `rtol` relative (0: exactly).
fn assert_fluid(s: &Snapshot, rtol: f64) {
    let close = |a: f64, b: f64| {
        if rtol == 0.0 {
            a == b
        } else {
            (a - b).abs() <= rtol * b.abs()
        }
    };
    let lat = lattice();
    assert_eq!((s.dim, s.len()), (2, NX * NY), "{}", s.source);
    for (k, &(x, y)) in lat.iter().enumerate() {
        let (rho, p) = rho_p(x, y);
        let what = format!("{} particle {k}", s.source);
        assert!(
            close(s.x[k][0], x) && close(s.x[k][1], y),
            "{what}: {:?}",
            s.x[k]
        );
        assert_eq!(s.x[k][2], 0.0, "{what}");
        assert!(close(s.m[k], M), "{what}: m {}", s.m[k]);
        assert!(close(s.rho[k], rho), "{what}: rho {} vs {rho}", s.rho[k]);
        assert!(
            close(s.sigma[k], -p),
            "{what}: sigma {} vs {}",
            s.sigma[k],
            -p
        );
    }
}

#[test]
fn pysph_hdf5_reads_the_lattice_exactly_uncompressed_and_gzip_compressed() {
    for name in ["pysph_fluid.hdf5", "pysph_fluid_gzip.hdf5"] {
        let s = read_ok(name, &ReadOptions::default());
        assert_fluid(&s, 0.0);
        assert_eq!(s.h, Some(vec![H; NX * NY]), "{name}");
        assert_eq!(s.stress_tensor, None, "{name}: no s00..s22 in the file");
        assert_eq!(s.uniform_h().unwrap(), Some(H));
    }
}

#[test]
fn pysph_float32_array_reads_to_float32_rounding_and_not_exactly() {
    let options = ReadOptions {
        fields: FieldMap::parse(&["density=rho32".into()]).unwrap(),
        particles: None,
    };
    let s = read_ok("pysph_fluid.hdf5", &options);
    assert_fluid(&s, 1e-7);
    // Negative control: the float32 copy is not the float64 array.
    let exact = read_ok("pysph_fluid.hdf5", &ReadOptions::default());
    assert!(s.rho.iter().zip(&exact.rho).any(|(a, b)| a != b));
}

#[test]
fn pysph_solid_gives_the_isotropic_stress_and_the_full_tensor() {
    let options = ReadOptions {
        fields: FieldMap::new(),
        particles: Some("solid".into()),
    };
    let s = read_ok("pysph_solid.hdf5", &options);
    assert_eq!((s.dim, s.len()), (2, NX * NY));
    let tensor = s.stress_tensor.as_ref().expect("s00..s22 in the file");
    for (k, &(x, y)) in lattice().iter().enumerate() {
        let (_, p) = rho_p(x, y);
        let [s00, s01, s02, s11, s12, s22] = deviatoric(x, y);
        // 2D: the trace over the first two axes; s22 enters only the tensor.
        assert_eq!(s.sigma[k], -p + (s00 + s11) / 2.0, "particle {k}");
        let want = [
            [-p + s00, s01, s02],
            [s01, -p + s11, s12],
            [s02, s12, -p + s22],
        ];
        assert_eq!(tensor[k], want, "particle {k}");
    }
    // The wall has no pressure: refused, listing what it has.
    let e = read(
        &fixture("pysph_solid.hdf5"),
        &ReadOptions {
            particles: Some("wall".into()),
            ..Default::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.ends_with(
            "pysph_solid.hdf5: no array for pressure (tried stress, p, pressure, Press, \
             Pressure; the file has m, rho, x, y): pass --field pressure=NAME"
        ),
        "{e}"
    );
}

#[test]
fn several_particle_arrays_without_a_choice_are_refused_naming_them() {
    let e = read(&fixture("pysph_solid.hdf5"), &ReadOptions::default()).unwrap_err();
    assert!(
        matches!(e, SnapshotError::SeveralParticleArrays { .. }),
        "{e}"
    );
    let msg = e.to_string();
    for says in ["pysph_solid.hdf5", "solid, wall", "--particles"] {
        assert!(msg.contains(says), "{msg}");
    }
    let e = read(
        &fixture("pysph_solid.hdf5"),
        &ReadOptions {
            particles: Some("fluid".into()),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("no particle array `fluid`"), "{e}");
}

#[test]
fn dualsphysics_legacy_vtk_reads_mass_rhop_press_to_float32_rounding() {
    let s = read_ok("dualsphysics.vtk", &ReadOptions::default());
    assert_fluid(&s, 1e-7);
    assert_eq!(s.h, None);
}

#[test]
fn paraview_vtp_and_vtu_read_exactly() {
    let vtp = read_ok("paraview.vtp", &ReadOptions::default());
    assert_fluid(&vtp, 0.0);
    let vtu = read_ok("paraview.vtu", &ReadOptions::default());
    assert_fluid(&vtu, 0.0);
    assert_eq!(vtu.h, Some(vec![H; NX * NY]));
}

#[test]
fn a_field_map_renames_and_its_missing_array_is_named() {
    // Pressure as the stress array's name: σ = −(the named array).
    let mut fields = FieldMap::new();
    fields.insert(Quantity::Pressure, "Rho");
    let s = read_ok(
        "paraview.vtp",
        &ReadOptions {
            fields,
            particles: None,
        },
    );
    assert!(s.sigma.iter().zip(&s.rho).all(|(s, r)| *s == -r));
    let fields = FieldMap::parse(&["density=Rhop".into()]).unwrap();
    let e = read(
        &fixture("paraview.vtp"),
        &ReadOptions {
            fields,
            particles: None,
        },
    )
    .unwrap_err()
    .to_string();
    for says in [
        "paraview.vtp",
        "`Rhop`",
        "density",
        "Mass, Pressure, Rho, Velocity (3 components)",
    ] {
        assert!(e.contains(says), "{e}");
    }
}

#[test]
fn named_arrays_take_pysph_names_and_the_same_checks() {
    let lat = lattice();
    let col = |f: &dyn Fn(f64, f64) -> f64| lat.iter().map(|&(x, y)| f(x, y)).collect::<Vec<_>>();
    let mut arrays = BTreeMap::new();
    arrays.insert("x".to_string(), col(&|x, _| x));
    arrays.insert("y".to_string(), col(&|_, y| y));
    arrays.insert("m".to_string(), col(&|_, _| M));
    arrays.insert("rho".to_string(), col(&|x, y| rho_p(x, y).0));
    arrays.insert("p".to_string(), col(&|x, y| rho_p(x, y).1));
    arrays.insert("h".to_string(), col(&|_, _| H));
    arrays.insert("u".to_string(), col(&|_, _| 0.0));
    let s = from_named_arrays("run_0.npz", &arrays, &FieldMap::new()).unwrap();
    assert_fluid(&s, 0.0);
    assert_eq!(s.source, "run_0.npz");
    let mut short = arrays.clone();
    short.get_mut("rho").unwrap().pop();
    let e = from_named_arrays("run_0.npz", &short, &FieldMap::new())
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "run_0.npz: array `rho` (density) has 47 values, the positions 48"
    );
    let mut varying = arrays.clone();
    varying.get_mut("h").unwrap()[3] = 0.14;
    let s = from_named_arrays("run_0.npz", &varying, &FieldMap::new()).unwrap();
    let e = s.uniform_h().unwrap_err().to_string();
    for says in ["run_0.npz", "0.13", "0.14", "--h"] {
        assert!(e.contains(says), "{e}");
    }
}

#[test]
fn field_specs_are_checked() {
    for (spec, says) in [
        ("density", "expected QUANTITY=ARRAY"),
        ("densty=Rhop", "unknown quantity `densty`"),
        ("mass=", "empty"),
    ] {
        let e = FieldMap::parse(&[spec.to_string()])
            .unwrap_err()
            .to_string();
        assert!(e.contains(spec) && e.contains(says), "{spec}: {e}");
    }
    let e = FieldMap::parse(&["mass=Mass".into(), "mass=m".into()]).unwrap_err();
    assert!(e.to_string().contains("named twice"), "{e}");
}

/// The CSV of make_fixtures.py's formulas: x, y, mass, density, stress = −p, h.
fn formula_csv(path: &Path) {
    let mut csv = String::from("x,y,mass,density,stress,h\n");
    for (x, y) in lattice() {
        let (rho, p) = rho_p(x, y);
        csv += &format!("{x},{y},{M},{rho},{},{H}\n", -p);
    }
    std::fs::write(path, csv).unwrap();
}

#[test]
fn modes_of_the_pysph_file_equal_modes_of_the_csv_of_its_formulas() {
    let dir = fresh("snapshots", "modes_equal");
    let csv = dir.join("lattice.csv");
    formula_csv(&csv);
    let modes = |file: &Path| -> Vec<(f64, f64)> {
        sphstab_json(&[
            "modes",
            file.to_str().unwrap(),
            "--kernel",
            "cubic-spline",
            "--top",
            "6",
            "--format",
            "json",
        ])["modes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| {
                (
                    m["growth_rate"].as_f64().unwrap(),
                    m["omega2"].as_f64().unwrap(),
                )
            })
            .collect()
    };
    let from_csv = modes(&csv);
    assert_eq!(from_csv.len(), 6);
    for name in ["pysph_fluid.hdf5", "pysph_fluid_gzip.hdf5", "paraview.vtu"] {
        let from_file = modes(&fixture(name));
        for (a, b) in from_file.iter().zip(&from_csv) {
            for (u, v) in [(a.0, b.0), (a.1, b.1)] {
                assert!(
                    (u - v).abs() <= 1e-12 * v.abs().max(1.0),
                    "{name}: {a:?} vs {b:?}"
                );
            }
        }
    }
}

/// Runs `modes` on `file` with `extra` flags and returns its one-line refusal (exit code 2).
fn refusal(file: &Path, extra: &[&str]) -> String {
    let mut args = vec!["modes", file.to_str().unwrap(), "--kernel", "cubic-spline"];
    args.extend(extra);
    let o = sphstab(&args);
    let err = String::from_utf8_lossy(&o.stderr).trim().to_string();
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    err
}

/// A PySPH-layout HDF5 file of particle array `fluid` with `arrays`.
fn pysph_file(path: &Path, arrays: &[(&str, Vec<f64>)]) {
    let mut b = FileBuilder::new();
    let mut particles = b.create_group("particles");
    let mut fluid = particles.create_group("fluid");
    let mut group = fluid.create_group("arrays");
    for (name, v) in arrays {
        group.create_dataset(name).with_f64_data(v);
    }
    fluid.add_group(group.finish());
    particles.add_group(fluid.finish());
    b.add_group(particles.finish());
    b.write(path).unwrap();
}

#[test]
fn bad_files_are_refused_in_one_line_naming_the_file_and_the_array() {
    let dir = fresh("snapshots", "bad_files");
    let lat = lattice();
    let n = lat.len();
    let x: Vec<f64> = lat.iter().map(|p| p.0).collect();
    let y: Vec<f64> = lat.iter().map(|p| p.1).collect();
    let rho: Vec<f64> = lat.iter().map(|&(x, y)| rho_p(x, y).0).collect();
    let p: Vec<f64> = lat.iter().map(|&(x, y)| rho_p(x, y).1).collect();
    let good = |rho: Vec<f64>| {
        vec![
            ("x", x.clone()),
            ("y", y.clone()),
            ("m", vec![M; n]),
            ("rho", rho),
            ("p", p.clone()),
            ("h", vec![H; n]),
        ]
    };
    // The writer itself is sound: the good file runs.
    let ok = dir.join("good.hdf5");
    pysph_file(&ok, &good(rho.clone()));
    assert!(
        sphstab(&["modes", ok.to_str().unwrap(), "--kernel", "cubic-spline"])
            .status
            .success()
    );

    let missing = dir.join("missing.hdf5");
    let mut arrays = good(rho.clone());
    arrays.retain(|(name, _)| *name != "rho");
    pysph_file(&missing, &arrays);
    let e = refusal(&missing, &[]);
    for says in [
        "missing.hdf5",
        "no array for density",
        "tried density, rho, Rhop, Rho",
    ] {
        assert!(e.contains(says), "{e}");
    }
    assert!(e.contains("--field density=NAME"), "{e}");

    let short = dir.join("short.hdf5");
    pysph_file(&short, &good(rho[..n - 1].to_vec()));
    let e = refusal(&short, &[]);
    assert!(
        e.ends_with("short.hdf5: array `rho` (density) has 47 values, the positions 48"),
        "{e}"
    );

    let nan = dir.join("nan.hdf5");
    let mut with_nan = rho.clone();
    with_nan[5] = f64::NAN;
    pysph_file(&nan, &good(with_nan));
    let e = refusal(&nan, &[]);
    for says in ["nan.hdf5", "`rho`", "NaN", "particle 5"] {
        assert!(e.contains(says), "{e}");
    }

    let negative = dir.join("negative.vtu");
    let text = std::fs::read_to_string(fixture("paraview.vtu"))
        .unwrap()
        .replacen(
            "Name=\"m\" format=\"ascii\">\n          0.01",
            "Name=\"m\" format=\"ascii\">\n          -0.01",
            1,
        );
    std::fs::write(&negative, text).unwrap();
    let e = refusal(&negative, &[]);
    for says in ["negative.vtu", "`m` (mass)", "-0.01", "> 0"] {
        assert!(e.contains(says), "{e}");
    }

    let e = refusal(&fixture("pysph_solid.hdf5"), &[]);
    for says in ["pysph_solid.hdf5", "solid, wall", "--particles NAME"] {
        assert!(e.contains(says), "{e}");
    }
    let e = refusal(&fixture("pysph_fluid.hdf5"), &["--field", "dens=rho"]);
    assert!(
        e.contains("--field dens=rho") && e.contains("unknown quantity"),
        "{e}"
    );
    let e = refusal(&fixture("dualsphysics.vtk"), &["--field", "density=Rho"]);
    for says in [
        "dualsphysics.vtk",
        "`Rho`",
        "Idp, Mass, Press, Rhop, Vel (3 components)",
    ] {
        assert!(e.contains(says), "{e}");
    }
    let e = refusal(&fixture("dualsphysics.vtk"), &["--field", "density=Vel"]);
    assert!(e.contains("`Vel`") && e.contains("3 components"), "{e}");
    // PySPH's unused property is an empty dataset: named as such.
    let e = refusal(&fixture("pysph_fluid.hdf5"), &["--field", "pressure=au"]);
    assert!(e.contains("`au`") && e.contains("empty"), "{e}");

    let varying = dir.join("varying.hdf5");
    let mut arrays = good(rho.clone());
    arrays[5].1[7] = 0.15;
    pysph_file(&varying, &arrays);
    let e = refusal(&varying, &[]);
    for says in ["varying.hdf5", "0.13", "0.15", "--h"] {
        assert!(e.contains(says), "{e}");
    }
    let o = sphstab(&[
        "modes",
        varying.to_str().unwrap(),
        "--kernel",
        "cubic-spline",
        "--h",
        "0.13",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let compressed = dir.join("compressed.vtp");
    let text = std::fs::read_to_string(fixture("paraview.vtp"))
        .unwrap()
        .replacen(
            "header_type=\"UInt64\"",
            "header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\"",
            1,
        );
    std::fs::write(&compressed, text).unwrap();
    let e = refusal(&compressed, &["--h", "0.13"]);
    assert!(
        e.contains("compressed.vtp") && e.contains("compressor"),
        "{e}"
    );

    let e = refusal(&fixture("pysph_fluid.npz"), &[]);
    assert!(e.contains("pysph_fluid.npz") && e.contains("Python"), "{e}");
}
