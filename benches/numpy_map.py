"""Vectorised NumPy implementation of the reference growth-rate maps, for `sphstab bench map
--numpy`: the same D(k) = (1 + 2s) M1 - s M2 (src/stability/dispersion.rs), the same lattice
sums, k-samples and maps, vectorised over k and stress. Prints the median wall time of
`repeat` runs of the named map ("chain" or "square").

Usage: python3 benches/numpy_map.py chain|square REPEAT
"""

import sys
import time

import numpy as np


def cubic(q):
    """Cubic spline shape f, f', f'' (unnormalised) for an array q."""
    q = np.asarray(q, dtype=float)
    f = np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))
    d1 = np.where(q < 1, -3 * q + 2.25 * q**2, np.where(q < 2, -0.75 * (2 - q) ** 2, 0.0))
    d2 = np.where(q < 1, -3 + 4.5 * q, np.where(q < 2, 1.5 * (2 - q), 0.0))
    return f, d1, d2


def half_shell(dim, radius):
    n = int(np.ceil(radius))
    rng = np.arange(-n, n + 1)
    if dim == 1:
        pts = rng[rng > 0][:, None].astype(float)
    else:
        x, y = np.meshgrid(rng, rng, indexing="ij")
        pts = np.stack([x.ravel(), y.ravel()], axis=1).astype(float)
        keep = (pts[:, 0] > 0) | ((pts[:, 0] == 0) & (pts[:, 1] > 0))
        pts = pts[keep]
    return pts[np.linalg.norm(pts, axis=1) < radius]


def chain_map(spacings, stresses, nk):
    sigma = 2.0 / 3.0
    ks = np.pi * np.arange(1, nk + 1) / nk
    out = np.empty((len(spacings), len(stresses)))
    for i, q in enumerate(spacings):
        n = half_shell(1, 2.0 / q)[:, 0]
        f, d1, d2 = (sigma * x for x in cubic(n * q))
        mor = 1.0 / (sigma + 2 * f.sum())
        g = np.sin(np.outer(ks, n)) @ d1
        h = np.sin(0.5 * np.outer(ks, n)) ** 2 @ d2
        a = 4 * mor * mor * g * g
        b = 8 * mor * h
        w2 = a[:, None] + stresses[None, :] * (2 * a - b)[:, None]
        out[i] = np.sqrt(np.maximum(0.0, -w2.min(axis=0)))
    return out


def square_map(spacings, stresses, nk):
    sigma = 10.0 / (7.0 * np.pi)
    j = np.arange(nk + 1) * np.pi / nk
    kx, ky = np.meshgrid(j, j, indexing="ij")
    k = np.stack([kx.ravel(), ky.ravel()], axis=1)[1:]
    out = np.empty((len(spacings), len(stresses)))
    for i, q in enumerate(spacings):
        r = half_shell(2, 2.0 / q)
        x = r * q
        d = np.linalg.norm(x, axis=1)
        f, d1, d2 = (sigma * v for v in cubic(d))
        nrm = x / d[:, None]
        grad = nrm * d1[:, None]
        nn = nrm[:, :, None] * nrm[:, None, :]
        hess = d2[:, None, None] * nn + (d1 / d)[:, None, None] * (np.eye(2)[None] - nn)
        mass = q * q
        mor = mass / (mass * (sigma + 2 * f.sum()))
        phase = k @ r.T
        g = np.sin(phase) @ grad
        h = np.einsum("kn,nij->kij", np.sin(0.5 * phase) ** 2, hess)
        m1 = 4 * mor * mor * g[:, :, None] * g[:, None, :]
        m2 = 8 * mor * h
        s = stresses[:, None, None, None]
        dm = (1 + 2 * s) * m1[None] - s * m2[None]
        a, b, c = dm[..., 0, 0], dm[..., 0, 1], dm[..., 1, 1]
        lam = 0.5 * (a + c) - np.hypot(0.5 * (a - c), b)
        out[i] = np.sqrt(np.maximum(0.0, -lam.min(axis=1)))
    return out


def main():
    name, repeat = sys.argv[1], int(sys.argv[2])
    if name == "chain":
        run = lambda: chain_map(np.linspace(0.3, 1.9, 400), np.linspace(-0.5, 0.5, 400), 512)
    else:
        run = lambda: square_map(np.linspace(0.4, 1.6, 60), np.linspace(-0.3, 0.3, 60), 32)
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        run()
        times.append(time.perf_counter() - t)
    print(sorted(times)[len(times) // 2])


if __name__ == "__main__":
    main()
