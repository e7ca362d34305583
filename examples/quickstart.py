"""sphstab from Python in two minutes: a growth-rate map, and the modes of a PySPH snapshot.

    pip install ./python matplotlib
    python examples/quickstart.py --out quickstart

writes quickstart/growth_map.png and prints the fastest-growing modes of the PySPH fixture.
"""

import argparse
import pathlib

import matplotlib.pyplot as plt
import numpy as np

import sphstab

HERE = pathlib.Path(__file__).resolve().parent
SNAPSHOT = HERE.parent / "tests" / "fixtures" / "snapshots" / "pysph_fluid.hdf5"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=pathlib.Path, default=pathlib.Path("quickstart"))
    out = ap.parse_args().out
    out.mkdir(parents=True, exist_ok=True)

    # 1. Where does the cubic spline go unstable? Growth rate over spacing x stress on a
    #    chain; the white line is the exact onset in tension, (2/3, 2).
    q = np.linspace(0.4, 2.0, 161)
    s = np.linspace(-0.5, 0.5, 101)
    kernels = ["cubic-spline", "wendland-c2"]
    m = sphstab.growth_map(kernels, spacing=q, stress=s, k_samples=128)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True, constrained_layout=True)
    for ax, name, g in zip(axes, kernels, m["growth_rate"]):
        im = ax.pcolormesh(q, s, g.T, shading="auto", cmap="magma")
        ax.set(title=name, xlabel="spacing q = Δx/h", xlim=(q[0], q[-1]))
        for lo, hi in sphstab.onset(name)["tension"]:
            ax.plot([lo, hi], [0.02, 0.02], color="white", lw=2)
    axes[0].set_ylabel("stress s = σ/(ρc²), tension > 0")
    fig.colorbar(im, ax=axes, label="growth rate γ (c/h)")
    fig.savefig(out / "growth_map.png", dpi=120)
    print(f"wrote {out / 'growth_map.png'}")

    # 2. The modes of a real snapshot: a PySPH output file, read and analysed as it is.
    snap = sphstab.read_snapshot(SNAPSHOT)
    h = float(snap["h"][0])
    r = sphstab.modes(snap["positions"], snap["masses"], snap["densities"], snap["stresses"],
                      kernel="cubic-spline", h=h, top=3)
    print(f"{SNAPSHOT.name}: {len(snap['masses'])} particles, h = {h}")
    for i, g in enumerate(r["growth_rate"]):
        print(f"  mode {i + 1}: growth rate {g:.4f} c/h, omega^2 = {r['omega2'][i]:.4f}, "
              f"sits: {r['location'][i]}")


if __name__ == "__main__":
    main()
