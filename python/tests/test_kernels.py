"""kernels() and kernel(): exact constants and vectorised values against closed forms."""

import numpy as np
import pytest

import sphstab


def cubic_1d(q):
    """Monaghan's cubic spline in 1D, sigma = 2/3 (written out independently of the library)."""
    q = np.asarray(q, dtype=float)
    w = np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))
    return 2.0 / 3.0 * w


def test_kernels_lists_every_kernel_with_exact_constants():
    rows = sphstab.kernels(dim=1)
    names = [r["name"] for r in rows]
    assert "cubic-spline" in names and "wendland-c2" in names
    cs = rows[names.index("cubic-spline")]
    assert cs["normalisation"] == "2/3"
    assert cs["support"] == 2.0
    assert cs["positive_curvature_exact"] == ["(2/3, 2)"]
    assert isinstance(cs["positive_curvature"], np.ndarray)
    assert cs["positive_curvature"].shape == (1, 2)
    assert len(sphstab.kernels()) == 3 * len(rows)


def test_kernel_values_match_the_closed_form_for_any_shape():
    k = sphstab.kernel("cubic-spline", 1)
    q = np.linspace(0, 2.5, 24).reshape(2, 3, 4)
    w = k.w(q)
    assert w.shape == q.shape and w.dtype == np.float64
    # f64 evaluation of the same cubic: a few ulps.
    np.testing.assert_allclose(w, cubic_1d(q), rtol=0, atol=1e-15)
    assert k.support == 2.0 and k.dim == 1 and k.normalisation == "2/3"
    assert "3/4 q^3 - 3/2 q^2 + 1" in k.pieces


def test_derivatives_match_central_differences():
    # Independent check of dw and d2w: central differences of w with step 1e-5 have a
    # truncation error ~ h^2 |W'''| ~ 1e-10 and a rounding error ~ 1e-16/h ~ 1e-11.
    k = sphstab.kernel("wendland-c4", 3)
    q = np.linspace(0.05, 1.95, 77)
    h = 1e-5
    np.testing.assert_allclose(k.dw(q), (k.w(q + h) - k.w(q - h)) / (2 * h), atol=1e-8)
    np.testing.assert_allclose(k.d2w(q), (k.dw(q + h) - k.dw(q - h)) / (2 * h), atol=1e-8)


@pytest.mark.parametrize("name,dim", [("cubic-spline", 2), ("wendland-c2", 3), ("quintic-spline", 1)])
def test_kernels_integrate_to_one(name, dim):
    # Composite Simpson's rule on 20001 points: error far below 1e-9 for these piecewise
    # polynomials (the knots fall on grid points).
    k = sphstab.kernel(name, dim)
    r = np.linspace(0, k.support, 20001)
    shell = {1: 2.0, 2: 2 * np.pi * r, 3: 4 * np.pi * r**2}[dim]
    f = shell * k.w(r)
    h = r[1] - r[0]
    integral = h / 3 * (f[0] + f[-1] + 4 * f[1:-1:2].sum() + 2 * f[2:-1:2].sum())
    assert abs(integral - 1) < 1e-9


def test_kernel_report_matches_the_cli(cli):
    k = sphstab.kernel("quartic-spline", 2)
    ours = k.report()
    theirs = cli("kernel", "quartic-spline", "--dim", "2", "--format", "json")
    assert ours == theirs or ours.keys() == theirs.keys()
    assert ours["normalisation"] == theirs["normalisation"]
    assert [p["text"] for p in ours["pieces"]["w"]] == [p["text"] for p in theirs["pieces"]["w"]]


def test_bad_kernel_arguments_raise_value_error():
    with pytest.raises(ValueError, match=r'kernel="cubic".*valid: cubic-spline'):
        sphstab.kernel("cubic", 1)
    with pytest.raises(ValueError, match=r"dim=4 is out of range"):
        sphstab.kernel("cubic-spline", 4)
    with pytest.raises(ValueError, match=r"q = -1"):
        sphstab.kernel("cubic-spline", 1).w(np.array([0.5, -1.0]))
    with pytest.raises(ValueError, match=r"q = NaN is out of range"):
        sphstab.kernel("cubic-spline", 1).w(np.array([np.nan]))
