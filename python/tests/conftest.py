"""Shared fixtures: the sphstab binary (for comparisons with the CLI's JSON) and the repository."""

import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    """Runs ``sphstab ARGS --format json`` and returns the parsed JSON.

    The binary is ``$SPHSTAB_BIN`` or the release build of this checkout
    (``cargo build --release``); `.ci/run` builds it before the suite."""
    exe = os.environ.get("SPHSTAB_BIN") or str(REPO / "target" / "release" / "sphstab")
    if not os.path.exists(exe):
        pytest.fail(f"no sphstab binary at {exe}: run `cargo build --release` or set SPHSTAB_BIN")

    def run(*args):
        out = subprocess.run([exe, *args], check=True, capture_output=True, text=True)
        return json.loads(out.stdout)

    run.exe = exe
    return run
