"""The Python call's overhead over the CLI for the same growth-rate map, measured side by side.

    python python/bench/map_overhead.py [--sphstab target/release/sphstab] [--repeat 5]

Times, in one run and alternating, (a) the CLI process `sphstab map` on a 400 x 400 x 512 chain
map (400 spacings, 400 stresses, 512 k-samples; the CSV written to a temporary file), (b) the
same map as `sphstab.growth_map` inside this Python process, and (c) a whole Python process
that imports sphstab and computes it. Prints the medians and the overheads (b)/(a) - 1 and
(c)/(a) - 1. This is a benchmark, not a test: the figure goes in docs/performance.md.
"""

import argparse
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import sphstab

REPO = pathlib.Path(__file__).resolve().parents[2]
SPACING = (0.3, 2.0, 400)
STRESS = (-1.0, 1.0, 400)
K_SAMPLES = 512


def cli_map(exe, out):
    subprocess.run(
        [exe, "map", "--kernel", "cubic-spline", "--lattice", "chain",
         "--spacing", "{}:{}:{}".format(*SPACING), "--stress={}:{}:{}".format(*STRESS),
         "--k-samples", str(K_SAMPLES), "--out", out],
        check=True, capture_output=True)


def python_map(spacing, stress):
    return sphstab.growth_map("cubic-spline", spacing=spacing, stress=stress,
                              k_samples=K_SAMPLES)


PROCESS = (
    "import numpy as np, sphstab; sphstab.growth_map('cubic-spline', "
    f"spacing=np.linspace{SPACING}, stress=np.linspace{STRESS}, k_samples={K_SAMPLES})"
)


def timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sphstab", default=str(REPO / "target" / "release" / "sphstab"))
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    out = os.path.join(tempfile.mkdtemp(), "map.csv")
    # The same map both ways (checked once, cell for cell, before timing).
    cli_map(a.sphstab, out)
    rows = np.genfromtxt(out, delimiter=",", names=True, dtype=None, encoding="utf-8")
    # The CLI's sweep values (A + i (B - A)/(N - 1)), so that both compute the same cells.
    spacing = np.unique(rows["spacing"])
    stress = np.unique(rows["stress"])
    assert np.array_equal(python_map(spacing, stress)["growth_rate"].ravel(), rows["growth_rate"])
    t_cli, t_call, t_proc = [], [], []
    for _ in range(a.repeat):
        t_cli.append(timed(lambda: cli_map(a.sphstab, out)))
        t_call.append(timed(lambda: python_map(spacing, stress)))
        t_proc.append(timed(lambda: subprocess.run([sys.executable, "-c", PROCESS], check=True)))
    cli, call, proc = (statistics.median(t) for t in (t_cli, t_call, t_proc))
    print(f"map {SPACING[2]} x {STRESS[2]} x {K_SAMPLES} (chain, cubic spline), "
          f"median of {a.repeat}, {os.cpu_count()} cores")
    print(f"  CLI process `sphstab map`:          {cli:8.3f} s")
    print(f"  sphstab.growth_map (the call):      {call:8.3f} s   overhead {call / cli - 1:+.1%}")
    print(f"  python process (import + call):     {proc:8.3f} s   overhead {proc / cli - 1:+.1%}")


if __name__ == "__main__":
    main()
