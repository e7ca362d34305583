"""read_snapshot and modes on the fixtures of tests/fixtures/snapshots (PySPH, DualSPHysics-
and ParaView-style VTK): the values of the formulas the fixtures were written from, the CLI's
modes on the same file, and the refusals."""

import importlib.util
import pathlib

import numpy as np
import pytest

import sphstab

from conftest import REPO

FIXTURES = REPO / "tests" / "fixtures" / "snapshots"
spec = importlib.util.spec_from_file_location("make_fixtures", FIXTURES / "make_fixtures.py")
make_fixtures = importlib.util.module_from_spec(spec)
spec.loader.exec_module(make_fixtures)

# float64 files hold the formulas' values exactly; DualSPHysics' legacy VTK is float32, so
# those values are the formulas' rounded to float32 (relative 6e-8).
FILES = {
    "pysph_fluid.hdf5": 0.0,
    "pysph_fluid_gzip.hdf5": 0.0,
    "pysph_fluid.npz": 0.0,
    "dualsphysics.vtk": 6e-8,
    "paraview.vtp": 0.0,
    "paraview.vtu": 0.0,
}


def expected():
    x, y = make_fixtures.lattice()
    rho, p, s = make_fixtures.fields(x, y)
    return np.stack([x, y], axis=1), rho, p, s


@pytest.mark.parametrize("name,rtol", FILES.items())
def test_each_fixture_reads_as_its_formulas(name, rtol):
    snap = sphstab.read_snapshot(FIXTURES / name)
    pos, rho, p, _ = expected()
    assert snap["dim"] == 2 and snap["positions"].shape == (48, 2)
    assert snap["positions"].dtype == np.float64
    np.testing.assert_allclose(snap["positions"], pos, rtol=rtol, atol=0)
    np.testing.assert_allclose(snap["masses"], np.full(48, make_fixtures.M), rtol=rtol, atol=0)
    np.testing.assert_allclose(snap["densities"], rho, rtol=rtol, atol=0)
    # Isotropic stress, positive in tension: sigma = -p (no deviatoric stress in these files).
    np.testing.assert_allclose(snap["stresses"], -p, rtol=rtol, atol=1e-17)


def test_the_solid_array_gives_the_cauchy_stress():
    snap = sphstab.read_snapshot(FIXTURES / "pysph_solid.hdf5", particles="solid")
    _, _, p, s = expected()
    t = snap["stress_tensor"]
    assert t.shape == (48, 3, 3)
    np.testing.assert_array_equal(t[:, 0, 0], -p + s["s00"])
    np.testing.assert_array_equal(t[:, 0, 1], s["s01"])
    np.testing.assert_array_equal(t[:, 1, 0], s["s01"])
    np.testing.assert_array_equal(t[:, 1, 1], -p + s["s11"])
    # 2D: sigma = -p + (s00 + s11)/2, to rounding.
    np.testing.assert_allclose(snap["stresses"], -p + (s["s00"] + s["s11"]) / 2, atol=1e-16)
    # The wall array has no pressure: refused by name, not read as zero stress.
    with pytest.raises(ValueError, match=r"no array for pressure"):
        sphstab.read_snapshot(FIXTURES / "pysph_solid.hdf5", particles="wall")


def test_modes_of_a_snapshot_equal_the_cli(cli):
    f = FIXTURES / "pysph_fluid.hdf5"
    snap = sphstab.read_snapshot(f)
    r = sphstab.modes(snap["positions"], snap["masses"], snap["densities"], snap["stresses"],
                      kernel="cubic-spline", h=snap["h"], top=4)
    j = cli("modes", str(f), "--kernel", "cubic-spline", "--top", "4", "--format", "json")
    assert r["n_particles"] == j["n_particles"] == 48
    assert r["certified"] and r["path"] == j["path"]
    # The same matrix and the same solve: equal to rounding of the iteration (1e-12).
    np.testing.assert_allclose(r["growth_rate"], [m["growth_rate"] for m in j["modes"]], rtol=1e-12)
    assert r["location"] == [m["location"] for m in j["modes"]]
    shapes = r["shapes"]
    assert shapes.shape == (4, 48, 2)
    np.testing.assert_allclose(np.linalg.norm(shapes.reshape(4, -1), axis=1), 1.0, rtol=1e-12)
    assert len(r["regions"]) == 48


def test_npz_and_hdf5_give_the_same_particles():
    a = sphstab.read_snapshot(FIXTURES / "pysph_fluid.npz")
    b = sphstab.read_snapshot(FIXTURES / "pysph_fluid.hdf5")
    for key in ("positions", "masses", "densities", "stresses", "h"):
        np.testing.assert_array_equal(a[key], b[key])


def test_field_maps_pick_other_arrays():
    snap = sphstab.read_snapshot(FIXTURES / "pysph_fluid.hdf5", {"density": "rho32"})
    _, rho, _, _ = expected()
    np.testing.assert_array_equal(snap["densities"], rho.astype(np.float32).astype(np.float64))


def test_bad_snapshots_and_arrays_raise_one_line(tmp_path):
    with pytest.raises(ValueError, match=r"pysph_solid.hdf5: .*2 particle arrays \(solid, wall\)"):
        sphstab.read_snapshot(FIXTURES / "pysph_solid.hdf5")
    with pytest.raises(ValueError, match=r"no array `Rhop` for density .*the file has"):
        sphstab.read_snapshot(FIXTURES / "pysph_fluid.npz", {"density": "Rhop"})
    with pytest.raises(ValueError, match=r"no particle array 'gas'"):
        sphstab.read_snapshot(FIXTURES / "pysph_fluid.npz", particles="gas")
    bad = tmp_path / "bad.npz"
    pos, rho, p, _ = expected()
    arrays = {"x": pos[:, 0], "y": pos[:, 1], "m": np.full(48, 0.01), "rho": rho[:47], "p": p}
    np.savez(bad, particles=np.array({"fluid": {"arrays": arrays}}, dtype=object))
    with pytest.raises(ValueError, match=r"bad.npz: .*`rho`.*47"):
        sphstab.read_snapshot(bad)
    arrays["rho"] = np.where(np.arange(48) == 5, np.nan, rho)
    np.savez(bad, particles=np.array({"fluid": {"arrays": arrays}}, dtype=object))
    with pytest.raises(ValueError, match=r"bad.npz: .*`rho`"):
        sphstab.read_snapshot(bad)
    with pytest.raises(ValueError, match=r"positions has shape \(48, 4\)"):
        sphstab.modes(np.zeros((48, 4)), np.ones(48), np.ones(48), np.zeros(48),
                      kernel="cubic-spline", h=1.0)
    with pytest.raises(ValueError, match=r"h=0"):
        sphstab.modes(pos, np.ones(48), np.ones(48), np.zeros(48), kernel="cubic-spline", h=0.0)


def test_the_fixtures_regenerate_with_pysph(tmp_path):
    # Where PySPH is installed, make_fixtures.py writes the same arrays again.
    pytest.importorskip("pysph")
    make_fixtures.write_all(tmp_path)
    for name in FILES:
        a = sphstab.read_snapshot(tmp_path / name)
        b = sphstab.read_snapshot(FIXTURES / name)
        for key in ("positions", "masses", "densities", "stresses"):
            np.testing.assert_array_equal(a[key], b[key])
