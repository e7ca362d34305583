"""sphstab: linear stability of SPH and meshless particle methods, from Python.

Every function calls the Rust library (the same code as the ``sphstab`` command line) and
returns a dict whose keys are the CLI's JSON keys, with numpy arrays wherever the JSON has lists
of numbers (``kernel`` returns a :class:`Kernel` object). Conventions: h = c = rho_ref = 1,
stress positive in tension, spacing q = dx/h, wavevectors in units of 1/dx (docs/conventions.md).
Bad arguments raise ``ValueError`` with the CLI's one-line message. Long calls (``growth_map``,
``modes``, ``confirm``, ``simulate``) release the GIL, accept ``progress=callable(done, total)``
and stop on Ctrl-C (``KeyboardInterrupt``).

See docs/python.md for the whole API.
"""

from __future__ import annotations

import numpy as np

from . import _sphstab
from ._sphstab import Kernel, __version__, kernel, kernels

__all__ = [
    "Kernel",
    "__version__",
    "confirm",
    "dispersion",
    "growth_map",
    "kernel",
    "kernels",
    "modes",
    "onset",
    "read_snapshot",
    "simulate",
]

_LATTICE_DIM = {"chain": 1, "square": 2, "hexagonal": 2, "sc": 3, "bcc": 3, "fcc": 3}


def _float_array(name, x, ndim=None):
    """``x`` as a C-contiguous float64 array, or ``ValueError`` naming ``name``."""
    try:
        a = np.ascontiguousarray(np.asarray(x, dtype=np.float64))
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: expected an array of numbers ({e})") from None
    if ndim is not None and a.ndim != ndim:
        raise ValueError(f"{name}: expected a {ndim}-D array, got shape {a.shape}")
    return a


def dispersion(k, *, spacing, kernel=None, lattice="chain", stress=0.0, **options):
    """omega^2 of every branch of D(k), as ``sphstab dispersion --format json``, at many k.

    ``k`` is a wavevector of shape ``(d,)`` (or a float on the chain), or an array of them of
    shape ``(..., d)``; every per-k key (``omega2``, ``growth_rate``, ``amplification``, ...)
    then has that leading shape: ``omega2`` ``(..., d)``, ``growth_rate`` ``(...)``. ``omega2``
    is complex (real part + 1j * ``omega2_imag``) where the report has imaginary parts (the
    linearised method, which also handles non-symmetric schemes), float otherwise.
    Options are the CLI's flags: ``kernel_file``, ``form``, ``density``, ``dt``, ``integrator``,
    ``viscosity``, ``method``, ``scheme``, ``artificial_stress=(eps, n)``, ``potential``.
    """
    if lattice not in _LATTICE_DIM:
        # The library's message lists the valid lattices.
        _sphstab.dispersion(np.zeros((1, 1)), kernel=kernel, lattice=lattice, spacing=spacing)
    d = _LATTICE_DIM[lattice]
    ka = _float_array("k", k)
    if d == 1 and (ka.ndim == 0 or ka.shape[-1] != 1):
        ka = ka[..., None]
    if ka.ndim == 0 or ka.shape[-1] != d:
        raise ValueError(
            f"k has shape {ka.shape}: the {lattice} lattice needs {d} components in the last axis"
        )
    batch = ka.shape[:-1]
    flat = np.ascontiguousarray(ka.reshape(-1, d))
    if flat.shape[0] == 0:
        raise ValueError("k is empty: give at least one wavevector")
    out = _sphstab.dispersion(
        flat, kernel=kernel, lattice=lattice, spacing=spacing, stress=stress, **options
    )
    per_k = (
        "k", "omega2", "omega2_imag", "growth_rate", "damping_rate", "frequency",
        "amplification", "growth_per_step", "stable_dt", "stable_dt_damped",
    )
    for key in per_k:
        v = out.get(key)
        if isinstance(v, np.ndarray):
            out[key] = v.reshape(batch + v.shape[1:])
        elif isinstance(v, list):
            out[key] = np.asarray(v, dtype=object).reshape(batch + np.asarray(v, dtype=object).shape[1:])
    if "omega2_imag" in out:
        out["omega2"] = out["omega2"] + 1j * out["omega2_imag"]
    return out


def onset(kernel=None, *, spacing=None, interval=None, lattice="chain", kernel_file=None):
    """The q-intervals where an infinitesimal stress destabilises the chain (exact ends as text
    in ``tension_exact``/``compression_exact``, floats in ``tension``/``compression``), as
    ``sphstab onset --format json``. With ``spacing`` (an increasing array of q), also the
    critical-stress curve: ``curve`` is a dict of arrays ``spacing``, ``tension`` (s_t(q)) and
    ``compression`` (s_c(q)), NaN where the JSON has null (no critical stress of that sign).
    """
    sp = None if spacing is None else _float_array("spacing", spacing, ndim=1)
    out = _sphstab.onset(
        kernel, kernel_file=kernel_file, lattice=lattice, interval=interval, spacing=sp
    )
    curve = out.get("curve")
    if isinstance(curve, list):
        out["curve"] = {
            key: np.array(
                [np.nan if row[key] is None else row[key] for row in curve], dtype=np.float64
            )
            for key in ("spacing", "tension", "compression")
        }
    return out


def growth_map(kernels, *, spacing, stress, lattice="chain", k_samples=64, branch="all", progress=None):
    """The growth-rate map: ``growth_rate[i, j, l]`` is the largest growth rate (units c/h, 0 if
    stable) of kernel ``kernels[i]`` at ``spacing[j]`` and ``stress[l]`` over the k-sample set of
    resolution ``k_samples``; ``k[i, j, l]`` (d components) is where it peaks and
    ``omega2_min[i, j, l]`` the smallest omega^2 there. ``kernels`` is a name or a list of names.
    """
    if isinstance(kernels, str):
        kernels = [kernels]
    return _sphstab.growth_map(
        list(kernels),
        lattice=lattice,
        spacing=_float_array("spacing", np.atleast_1d(spacing), ndim=1),
        stress=_float_array("stress", np.atleast_1d(stress), ndim=1),
        k_samples=k_samples,
        branch=branch,
        progress=progress,
    )


def confirm(kernel=None, *, spacing, **options):
    """The analysis' growth rate against the solver's on a periodic block, as ``sphstab confirm
    --format json``. Options are the CLI's flags: ``lattice``, ``stress``, ``cells``, ``mode``,
    ``dt``, ``form``, ``density``, ``material`` ("fluid" or "bar"), ``scheme``,
    ``artificial_stress=(eps, n)``, ``integrator``, ``step_limit=True`` (the integrator's stable
    step, measured at 0.99 and 1.01 of it), ``sweep_stress`` (an increasing array of stresses:
    the predicted and simulated onsets), ``kernel_file``, ``progress``.
    """
    sweep = options.pop("sweep_stress", None)
    if sweep is not None:
        sweep = [float(s) for s in np.atleast_1d(_float_array("sweep_stress", sweep))]
    mode = options.pop("mode", None)
    if mode is not None:
        mode = [float(m) for m in np.atleast_1d(_float_array("mode", mode))]
    return _sphstab.confirm(kernel, spacing=spacing, sweep_stress=sweep, mode=mode, **options)


def simulate(scene, *, out=None, coarse=False, max_steps=None, progress=None):
    """Runs a scene (a path to a ``.toml`` scene file, or the same as a dict) as ``sphstab
    simulate``. Returns the keys of ``summary.json``, ``diagnostics`` (a dict of arrays, the
    columns of ``diagnostics.csv``: ``time``, ``step``, ``kinetic``, ``internal``, ``total``,
    ``momentum_x``, ..., NaN where a row has no value), ``final_state`` (``positions`` (N, d),
    ``velocities`` (N, d), ``masses``, ``densities``, ``stresses``) and ``out`` (the run
    directory, or None when the run went to a temporary directory, removed afterwards).
    """
    if not isinstance(scene, dict):
        import os

        scene = os.fspath(scene)
    return _sphstab.simulate(scene, out=out, coarse=coarse, max_steps=max_steps, progress=progress)
