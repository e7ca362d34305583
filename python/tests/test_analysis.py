"""dispersion, onset and growth_map: closed forms, the CLI's JSON, shapes and dtypes."""

import numpy as np
import pytest

import sphstab


@pytest.mark.parametrize("s", [0.01, 0.1, 0.5])
def test_cubic_spline_at_q1_grows_at_sqrt_8s(s):
    # Closed form (Swegle; docs/verification.md): on the chain at q = 1 the zone-boundary mode
    # of the cubic spline has omega^2 = -8 s, gamma = sqrt(8 s). f64 sums: 1e-13.
    r = sphstab.dispersion(np.pi, kernel="cubic-spline", spacing=1.0, stress=s)
    assert r["growth_rate"].shape == ()
    assert abs(r["growth_rate"] - np.sqrt(8 * s)) < 1e-13
    assert abs(r["omega2"][0] + 8 * s) < 1e-13


def test_k_arrays_broadcast_and_omega2_has_shape_n_d():
    k = np.stack(np.meshgrid(np.linspace(0.1, 3, 4), np.linspace(0.2, 2, 3)), axis=-1)
    r = sphstab.dispersion(k, kernel="wendland-c2", lattice="square", spacing=0.8, stress=0.05)
    assert r["k"].shape == (3, 4, 2)
    assert r["omega2"].shape == (3, 4, 2) and r["omega2"].dtype == np.float64
    assert r["growth_rate"].shape == (3, 4)
    assert r["lattice"] == "square" and r["spacing"] == 0.8
    # omega^2 ascending per k, as the CLI reports it.
    assert np.all(np.diff(r["omega2"], axis=-1) >= 0)


def test_each_row_equals_the_cli_json(cli):
    ks = np.array([[0.7, 0.3], [2.0, -1.1], [np.pi, np.pi / 3]])
    r = sphstab.dispersion(ks, kernel="cubic-spline", lattice="hexagonal", spacing=0.9,
                           stress=-0.2, dt=0.1, integrator="rk4")
    for i, k in enumerate(ks):
        j = cli("dispersion", "--kernel", "cubic-spline", "--lattice", "hexagonal",
                "--spacing", "0.9", "--stress=-0.2", "--k", f"{float(k[0])!r},{float(k[1])!r}",
                "--dt", "0.1", "--integrator", "rk4", "--format", "json")
        # The same library call on the same inputs: equal to the last bit.
        np.testing.assert_array_equal(r["omega2"][i], j["omega2"])
        np.testing.assert_array_equal(r["amplification"][i], j["amplification"])
        assert r["growth_per_step"][i] == j["growth_per_step"]
    assert r["integrator"] == "rk4" and r["dt"] == 0.1


def test_non_symmetric_schemes_give_complex_omega2(cli):
    k = np.array([[1.0], [2.5]])
    r = sphstab.dispersion(k, kernel="cubic-spline", spacing=0.8, stress=0.1, scheme="corrected")
    assert r["omega2"].dtype == np.complex128 and r["omega2"].shape == (2, 1)
    j = cli("dispersion", "--kernel", "cubic-spline", "--spacing", "0.8", "--stress", "0.1",
            "--k", "2.5", "--scheme", "corrected", "--format", "json")
    np.testing.assert_array_equal(r["omega2"][1].real, j["omega2"])
    np.testing.assert_array_equal(r["omega2"][1].imag, j["omega2_imag"])


def test_viscosity_reports_damping_rates():
    r = sphstab.dispersion([[np.pi]], kernel="cubic-spline", spacing=1.0, stress=0.0,
                           viscosity=0.5)
    # Hand value (docs/guide.md): C(pi) = 2 alpha / 1.01 on the cubic chain at q = 1; the two
    # state-space modes of a damped oscillator have damping rates summing to C.
    assert r["damping_rate"].shape == (1, 2)
    assert abs(r["damping_rate"].sum() - 2 * 0.5 / 1.01) < 1e-12


def test_density_diffusion_damping_is_the_molteni_long_wave_limit(cli):
    # docs/schemes.md: on the chain at zero stress the acoustic pair decays at kappa/2, and
    # at long waves (h/dx = 4, kh = 0.01) that is (delta/2)(k^2 - M2 k^4/4) with M2 = 1/3 for
    # the cubic spline; the next terms are 1e-9 relative, the lattice sums' error 1e-5.
    kh = 0.01
    r = sphstab.dispersion([[kh * 0.25]], kernel="cubic-spline", spacing=0.25,
                           density="continuity", density_diffusion=0.1,
                           diffusion_form="molteni")
    assert r["damping_rate"].shape == (1, 3)
    wave = r["damping_rate"][0][r["frequency"][0] > 0]
    expect = 0.05 * (kh**2 - kh**4 / 12)
    np.testing.assert_allclose(wave, [expect, expect], rtol=1e-4)
    j = cli("dispersion", "--kernel", "cubic-spline", "--spacing", "0.25", "--k", "0.0025",
            "--density", "continuity", "--density-diffusion", "0.1", "--diffusion-form",
            "molteni", "--format", "json")
    np.testing.assert_array_equal(r["damping_rate"][0], j["damping_rate"])
    with pytest.raises(ValueError, match=r"density_diffusion=2: .*\[0, 1\]"):
        sphstab.dispersion(1.0, kernel="cubic-spline", spacing=1, density="continuity",
                           density_diffusion=2)
    with pytest.raises(ValueError, match=r"--density continuity"):
        sphstab.dispersion(1.0, kernel="cubic-spline", spacing=1, density_diffusion=0.1)


def test_transport_velocity_zone_boundary_growth_is_the_quadratic_root():
    # docs/schemes.md: cubic chain, q = 1, k = pi: lambda^2 + (dt/2) pb M2 lambda - s M2 = 0
    # with M2 = 8, so gamma = sqrt(8 s + a^2) - a, a = dt pb 8 / 4. A 2 x 2 eigen-solve: 1e-12.
    s, pb, dt = 0.1, 3.0, 0.1
    r = sphstab.dispersion(np.pi, kernel="cubic-spline", spacing=1.0, stress=s,
                           transport_velocity=pb, dt=dt)
    a = dt * pb * 2
    assert abs(r["growth_rate"] - (np.sqrt(8 * s + a * a) - a)) < 1e-12
    with pytest.raises(ValueError, match=r"--transport-velocity needs --dt"):
        sphstab.dispersion(np.pi, kernel="cubic-spline", spacing=1.0, transport_velocity=1.0)


def test_grad_h_matches_its_closed_form_and_the_cli(cli):
    # docs/schemes.md ("grad-h"): on the cubic chain at q = 1, k = pi, s(k) = s_h(k) = 0 and
    # S_h = m(-W(0) + 2(-W(1) - W'(1))) = -2/3 + 2/3 = 0, so Omega0 = 1, rho0 = 1, eta = 1 and
    # omega^2 = -8 s as at fixed h. Lattice sums and a Newton solve: 1e-12.
    s = 0.2
    r = sphstab.dispersion(np.pi, kernel="cubic-spline", spacing=1.0, stress=s,
                           smoothing="grad-h")
    assert r["smoothing"] == "grad-h" and abs(r["eta"] - 1.0) < 1e-12
    assert abs(r["growth_rate"] - np.sqrt(8 * s)) < 1e-12
    ks = np.array([[0.4], [1.7]])
    r = sphstab.dispersion(ks, kernel="quintic-spline", spacing=0.6, stress=0.3,
                           smoothing="grad-h")
    for i, k in enumerate(ks):
        j = cli("dispersion", "--kernel", "quintic-spline", "--spacing", "0.6", "--stress",
                "0.3", "--k", f"{float(k[0])!r}", "--smoothing", "grad-h", "--format", "json")
        # The linearised path's omega2 is complex (its imaginary parts, round-off, as the
        # CLI's omega2_imag).
        np.testing.assert_array_equal(r["omega2"][i].real, j["omega2"])
        np.testing.assert_array_equal(r["omega2"][i].imag, j["omega2_imag"])
    with pytest.raises(ValueError, match=r"smoothing"):
        sphstab.dispersion(1.0, kernel="cubic-spline", spacing=1, smoothing="variable")
    with pytest.raises(ValueError, match=r"--density continuity"):
        sphstab.dispersion(1.0, kernel="cubic-spline", spacing=1, smoothing="grad-h",
                           density="continuity")


def test_total_lagrangian_zero_energy_mode_and_its_hourglass_control(cli):
    # docs/schemes.md ("Total Lagrangian SPH"): at the chain's k = pi, gamma = 0, so the mode
    # is neutral; hourglass control gives omega^2 = 4 C E V sum_{n odd} W(nq)/(nq)^2. On the
    # cubic chain at q = 1 only n = 1 counts, W(1) = (2/3)(1/4) = 1/6, E = V = 1:
    # omega^2 = 2C/3. Lattice sums: 1e-12.
    r = sphstab.dispersion(np.pi, kernel="cubic-spline", spacing=1.0, stress=0.1,
                           scheme="total-lagrangian")
    assert r["mode_kind"] == ["neutral"] and r["growth_rate"] == 0.0
    ks = np.array([[np.pi], [1.0]])
    r = sphstab.dispersion(ks, kernel="cubic-spline", spacing=1.0, stress=0.1,
                           scheme="total-lagrangian", hourglass=1.5)
    assert abs(r["omega2"][0][0] - 2 * 1.5 / 3) < 1e-12
    assert r["mode_kind"] == [["oscillating"], ["oscillating"]]
    j = cli("dispersion", "--kernel", "cubic-spline", "--spacing", "1", "--stress", "0.1",
            "--k", "1.0", "--scheme", "total-lagrangian", "--hourglass", "1.5",
            "--format", "json")
    np.testing.assert_array_equal(r["omega2"][1], j["omega2"])
    assert abs(r["stretch"] - j["stretch"]) == 0.0
    with pytest.raises(ValueError, match=r"hourglass= applies to scheme"):
        sphstab.dispersion(1.0, kernel="cubic-spline", spacing=1, hourglass=1.0)
    with pytest.raises(ValueError, match=r"poisson_ratio=0.7"):
        sphstab.dispersion([1.0, 0.5], kernel="cubic-spline", lattice="square", spacing=1,
                           scheme="total-lagrangian", poisson_ratio=0.7)


def test_bad_dispersion_arguments_name_the_key_and_the_range():
    with pytest.raises(ValueError, match=r"spacing=0: .*expected a finite number > 0"):
        sphstab.dispersion(1.0, kernel="cubic-spline", spacing=0)
    with pytest.raises(ValueError, match=r"stress=1000: .*out of range"):
        sphstab.dispersion(1.0, kernel="cubic-spline", spacing=1, stress=1000)
    with pytest.raises(ValueError, match=r'lattice="cubic"'):
        sphstab.dispersion(1.0, kernel="cubic-spline", lattice="cubic", spacing=1)
    with pytest.raises(ValueError, match=r"k has shape \(3,\)"):
        sphstab.dispersion([1.0, 2.0, 3.0], kernel="cubic-spline", lattice="square", spacing=1)
    with pytest.raises(ValueError, match=r'form="x" is not valid \(valid: symmetric, paper\)'):
        sphstab.dispersion(1.0, kernel="cubic-spline", spacing=1, form="x")
    with pytest.raises(ValueError, match=r"--dt .* need --method closed-form"):
        sphstab.dispersion(1.0, kernel="cubic-spline", spacing=1, scheme="mls", dt=0.1)
    with pytest.raises(ValueError, match=r"k=\[NaN\]: .*finite numbers in \[-1000, 1000\]"):
        sphstab.dispersion(np.nan, kernel="cubic-spline", spacing=1)


def test_onset_of_the_cubic_spline_is_two_thirds_to_two():
    # Swegle's criterion: at the zone boundary s * sum_{n odd} W''(n q) > 0, exactly (2/3, 2)
    # in tension for q past 1/2 (below, the third neighbour adds (1/4, 1/2)).
    r = sphstab.onset("cubic-spline", interval=(0.55, 2.0))
    assert r["tension_exact"] == ["(2/3, 2)"]
    np.testing.assert_allclose(r["tension"], [[2 / 3, 2.0]], rtol=0, atol=1e-15)
    assert r["compression_exact"] == []
    assert "(2/3, 2)" in sphstab.onset("cubic-spline")["tension_exact"]


def test_onset_curve_is_arrays_and_matches_the_cli(cli):
    q = np.linspace(0.5, 1.5, 5)
    r = sphstab.onset("cubic-spline", spacing=q)
    c = r["curve"]
    assert c["spacing"].shape == (5,) and c["tension"].dtype == np.float64
    j = cli("onset", "--kernel", "cubic-spline", "--spacing", "0.5:1.5:5", "--format", "json")
    assert r["tension_exact"] == j["tension_exact"]
    for i, row in enumerate(j["curve"]):
        assert c["spacing"][i] == row["spacing"]
        for key in ("tension", "compression"):
            if row[key] is None:
                assert np.isnan(c[key][i])
            else:
                assert c[key][i] == row[key]


def test_growth_map_is_indexed_kernel_spacing_stress_and_matches_the_cli(cli, tmp_path):
    q = np.linspace(0.6, 1.4, 5)
    s = np.linspace(-0.2, 0.2, 3)
    m = sphstab.growth_map(["cubic-spline", "wendland-c2"], spacing=q, stress=s, k_samples=16)
    assert m["growth_rate"].shape == (2, 5, 3) and m["k"].shape == (2, 5, 3, 1)
    # At q = 1 and s = 0.2 the cubic spline grows at sqrt(8 s) at k = pi (closed form above).
    assert abs(m["growth_rate"][0, 2, 2] - np.sqrt(1.6)) < 1e-12
    assert abs(m["k"][0, 2, 2, 0] - np.pi) < 1e-12
    # Without stress the pressure term alone remains, omega^2 = c^2 (m/rho0)^2 (sum_R W'(R)
    # sin(k R))^2 >= 0 (docs/conventions.md): no growth for any kernel.
    assert np.all(m["growth_rate"][:, :, 1] == 0)
    out = tmp_path / "map.csv"
    import subprocess
    subprocess.run([cli.exe, "map", "--kernel", "cubic-spline,wendland-c2", "--lattice", "chain",
                    "--spacing", "0.6:1.4:5", "--stress=-0.2:0.2:3", "--k-samples", "16",
                    "--out", str(out)], check=True, capture_output=True)
    rows = np.genfromtxt(out, delimiter=",", names=True, dtype=None, encoding="utf-8")
    np.testing.assert_array_equal(m["growth_rate"].ravel(), rows["growth_rate"])
    np.testing.assert_array_equal(m["k"][..., 0].ravel(), rows["k1"])


def test_growth_map_progress_callback_counts_rows():
    seen = []
    sphstab.growth_map("cubic-spline", spacing=np.linspace(0.5, 1.5, 7), stress=[0.1],
                       k_samples=8, progress=lambda done, total: seen.append((done, total)))
    assert sorted(d for d, _ in seen) == list(range(1, 8))
    assert all(t == 7 for _, t in seen)


def test_an_exception_in_the_callback_stops_the_map():
    def boom(done, total):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        sphstab.growth_map("cubic-spline", spacing=np.linspace(0.5, 1.5, 50), stress=[0.1],
                           k_samples=64, progress=boom)


def test_stable_dt_keeps_the_batch_shape_and_is_two_over_omega():
    # Kick-drift-kick is stable for omega dt <= 2 (closed form); in compression every mode of
    # the chain oscillates, so each k has one limit 2/omega.
    k = np.linspace(0.5, 3.0, 6).reshape(2, 3, 1)
    r = sphstab.dispersion(k, kernel="cubic-spline", spacing=0.9, stress=-0.1, dt=0.05)
    limits = r["stable_dt"]
    assert len(limits) == 2 and all(len(row) == 3 for row in limits)
    for i in range(2):
        for j in range(3):
            (lim,) = limits[i][j]
            assert abs(lim - 2 / np.sqrt(r["omega2"][i, j, 0])) < 1e-12 * lim
