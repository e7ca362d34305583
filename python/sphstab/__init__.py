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
    ``viscosity``, ``method``, ``scheme``, ``artificial_stress=(eps, n)``, ``potential``,
    ``density_diffusion`` (δ-SPH's δ, with ``density="continuity"``), ``diffusion_form``,
    ``transport_velocity`` (the background pressure, with ``dt``), ``smoothing``, and with
    ``scheme="total-lagrangian"`` ``hourglass`` (Ganzenmüller's C, 0 by default),
    ``constitutive`` ("saint-venant-kirchhoff" or "hooke") and ``poisson_ratio`` (0.25);
    ``stress`` is then the stretched solid's, in units of its P-wave modulus. ``mode_kind``
    names each branch "growing", "neutral" or "oscillating" (linearised method, total
    Lagrangian SPH).
    """
    d = _sphstab.lattice_dim(lattice)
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
    for key in _sphstab.DISPERSION_PER_K:
        v = out.get(key)
        if isinstance(v, np.ndarray):
            out[key] = v.reshape(batch + v.shape[1:])
        elif isinstance(v, list) and len(batch) != 1:
            # Entries holding None (no stable step): a list per k, nested to the batch shape.
            out[key] = np.array(v + [None], dtype=object)[:-1].reshape(batch).tolist()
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


def modes(positions, masses, densities, stresses, *, kernel=None, h=None, sound_speed=None,
          scheme=None, top=5, path="auto", kernel_file=None, progress=None):
    """The ``top`` fastest-growing modes of a particle configuration, as ``sphstab modes FILE
    --format json``: free boundaries, summation density, each particle's stress linearised
    about its own value. ``positions`` is ``(N, d)``; ``masses``, ``densities`` and
    ``stresses`` (isotropic, positive in tension) are ``(N,)``; ``h`` is one smoothing length
    or an ``(N,)`` array of equal ones (the analysis takes one h). Besides the JSON's keys
    (``n_particles``, ``matrix_size``, ``path``, ``certified``, ``self_adjoint``,
    ``asymmetry``, ``seconds``, ``modes``: one dict per mode), the dict has ``growth_rate`` and
    ``omega2`` ``(top,)``, ``location`` (per mode: interior, boundary or void), ``shapes``
    ``(top, N, d)`` (each mode's displacement, unit norm) and ``regions`` (per particle).
    """
    x = _float_array("positions", positions)
    if x.ndim == 1:
        x = x[:, None]
    if x.ndim != 2:
        raise ValueError(f"positions has shape {x.shape}: expected (N, d)")
    hs = None if h is None else np.atleast_1d(_float_array("h", h))
    return _sphstab.modes(
        x,
        _float_array("masses", masses, ndim=1),
        _float_array("densities", densities, ndim=1),
        _float_array("stresses", stresses, ndim=1),
        kernel=kernel,
        kernel_file=kernel_file,
        h=hs,
        sound_speed=sound_speed,
        scheme=scheme,
        top=top,
        path=path,
        progress=progress,
    )


def read_snapshot(path, fields=None, *, particles=None):
    """The particles of another code's output file (docs/snapshots.md): PySPH ``.hdf5`` and
    ``.npz``, VTK ``.vtk`` (legacy, as DualSPHysics writes), ``.vtp`` and ``.vtu`` (as ParaView
    writes), and ``.csv``. Returns ``positions`` ``(N, d)``, ``masses``, ``densities``,
    ``stresses`` (isotropic, positive in tension), ``h`` (``(N,)`` or None), ``stress_tensor``
    (``(N, 3, 3)`` or None), ``dim`` and ``source``: the first four and ``h`` go straight into
    :func:`modes`. ``fields`` maps quantities to the file's array names where the defaults do
    not find them (``{"mass": "Mass", "density": "Rhop"}``); ``particles`` picks one of
    several PySPH particle arrays.
    """
    import os

    path = os.fspath(path)
    if path.lower().endswith(".npz"):
        return _read_pysph_npz(path, fields, particles)
    return _sphstab.read_snapshot(path, fields, particles=particles)


def _read_pysph_npz(path, fields, particles):
    """PySPH's ``.npz`` output: ``particles`` is a pickled dict {name: {"arrays": {...}, ...}}."""
    try:
        with np.load(path, allow_pickle=True) as f:
            if "particles" not in f:
                raise ValueError(f"{path}: no `particles` entry (not a PySPH output file)")
            groups = f["particles"][()]
    except (OSError, ValueError, EOFError) as e:
        if str(e).startswith(path):
            raise
        raise ValueError(f"{path}: not a readable .npz file ({e})") from None
    if not isinstance(groups, dict) or not groups:
        raise ValueError(f"{path}: `particles` holds no particle arrays (not a PySPH output file)")
    names = sorted(groups)
    if particles is None:
        if len(names) > 1:
            raise ValueError(
                f"{path}: holds {len(names)} particle arrays ({', '.join(names)}): "
                "pass particles=NAME"
            )
        particles = names[0]
    if particles not in groups:
        raise ValueError(
            f"{path}: no particle array {particles!r} (the file has {', '.join(names)})"
        )
    arrays = groups[particles].get("arrays", {})
    numeric = {
        k: np.ascontiguousarray(np.asarray(v, dtype=np.float64).ravel())
        for k, v in arrays.items()
        if np.asarray(v).dtype.kind in "fiu" and np.asarray(v).size > 0
    }
    return _sphstab.snapshot_from_arrays(path, numeric, fields)
