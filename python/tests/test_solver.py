"""confirm and simulate: the solver against closed forms and the CLI, arrays out, bad scenes."""

import pathlib
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import sphstab

from conftest import REPO

SCENE = {
    "kernel": "cubic-spline",
    "lattice": {"name": "chain", "cells": [32], "spacing": 1.0},
    "material": {"sound_speed": 1.0, "stress": 0.1},
    "initial": {"mode": [np.pi], "amplitude": 1e-7, "grow": True},
    "effects": {"density": "summation", "momentum": "symmetric"},
    "time": {"dt": 0.02, "end": 12.0},
    "output": {"diagnostics_every": 5, "snapshot_every": 100},
}


def test_confirm_predicts_sqrt_8s_and_measures_it():
    r = sphstab.confirm("cubic-spline", spacing=1.0, stress=0.1)
    # Closed form gamma = sqrt(8 s) at q = 1; the solver's fit agrees to the leapfrog's
    # O((omega dt)^2) and the fit's window, about 1e-4 (docs/verification.md).
    assert abs(r["predicted_growth_rate"] - np.sqrt(0.8)) < 1e-12
    assert abs(r["measured_growth_rate"] / np.sqrt(0.8) - 1) < 1e-3


def test_confirm_equals_the_cli(cli):
    r = sphstab.confirm("wendland-c2", spacing=0.9, stress=0.3, cells=16)
    j = cli("confirm", "--kernel", "wendland-c2", "--spacing", "0.9", "--stress", "0.3",
            "--cells", "16", "--format", "json")
    for key in ("predicted_growth_rate", "measured_growth_rate", "dt", "steps"):
        assert r[key] == j[key], key


def test_confirm_sweep_and_step_limit():
    sw = sphstab.confirm("cubic-spline", spacing=0.8, sweep_stress=[-0.05, 0.0, 0.05, 0.1])
    assert len(sw["runs"]) == 4 and sw["k"].shape == (1,)
    sl = sphstab.confirm("cubic-spline", spacing=0.8, stress=-0.1, step_limit=True,
                         integrator="rk4")
    # Each run at 0.99 of the stable step is stable, each at 1.01 is not.
    stable = {run["fraction"]: run["stable"] for run in sl["runs"]}
    assert stable[0.99] and not stable[1.01]


def test_simulate_a_dict_equals_the_scene_file_and_conserves_momentum(tmp_path):
    a = sphstab.simulate(SCENE)
    b = sphstab.simulate(REPO / "analysis" / "scenes" / "chain_tension.toml", out=tmp_path / "run")
    assert a["measured_growth_rate"] == b["measured_growth_rate"]
    assert abs(a["measured_growth_rate"] / np.sqrt(0.8) - 1) < 1e-3
    # Symmetric SPH conserves momentum to rounding: |dP| / sum m|v| near 1e-16.
    assert a["momentum_drift"] < 1e-13
    d = a["diagnostics"]
    assert d["time"].shape == d["total"].shape == (12.0 / 0.02 / 5 + 1,)
    assert d["momentum_x"].dtype == np.float64
    s = a["final_state"]
    assert s["positions"].shape == (32, 1) and s["velocities"].shape == (32, 1)
    assert a["out"] is None and b["out"] == str(tmp_path / "run")
    assert (tmp_path / "run" / "summary.json").exists()


def test_bad_scenes_raise_one_line():
    with pytest.raises(ValueError, match=r"<scene dict>:.*missing field `lattice`"):
        sphstab.simulate({"kernel": "cubic-spline"})
    bad = {**SCENE, "time": {"dt": -1.0, "end": 1.0}}
    with pytest.raises(ValueError, match=r"time.dt"):
        sphstab.simulate(bad)
    with pytest.raises(ValueError, match=r"scene key lattice.cells\[0\]: .*not a TOML value"):
        sphstab.simulate({**SCENE, "lattice": {"name": "chain", "cells": [None]}})


def test_ctrl_c_stops_a_run_with_a_checkpoint(tmp_path):
    code = textwrap.dedent(
        f"""
        import os, signal, sphstab
        # Python installs KeyboardInterrupt only where SIGINT is not ignored at startup (a
        # background job of a shell without job control inherits SIG_IGN): install it here.
        signal.signal(signal.SIGINT, signal.default_int_handler)
        scene = {SCENE!r}
        scene["time"] = {{"dt": 0.02, "end": 2000.0}}
        def tick(done, total):
            if done == 50:
                os.kill(os.getpid(), signal.SIGINT)
        try:
            sphstab.simulate(scene, out={str(tmp_path / 'run')!r}, progress=tick)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted")
        """
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "interrupted"
    assert (tmp_path / "run" / "checkpoint.json").exists()


def test_confirm_density_diffusion_and_transport_wave_match_the_analysis():
    # docs/schemes.md: the seeded forward acoustic eigenmode decays (delta-SPH) or grows (the
    # transport velocity where 2 M1 > M2) at the first-order analysis' rate; the solver's
    # kick-drift-kick errs by O((omega dt)^2) ~ 4e-4 of the rate at the default step: 1 %.
    r = sphstab.confirm("cubic-spline", spacing=0.5, cells=32, density="continuity",
                        density_diffusion=0.1, diffusion_form="molteni")
    assert r["predicted_damping_rate"] > 0 and r["relative_error"] < 0.01
    w = sphstab.confirm("wendland-c2", spacing=1.0, cells=32, transport_velocity=1.0,
                        wave=5, dt=0.05)
    assert w["predicted_damping_rate"] < 0 and w["relative_error"] < 0.01
    with pytest.raises(ValueError, match=r"density=\"continuity\""):
        sphstab.confirm("cubic-spline", spacing=0.5, density_diffusion=0.1)
