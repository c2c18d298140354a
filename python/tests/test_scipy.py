"""from_scipy keeps scipy's parameter: evaluate(from_scipy(s), x) equals s(x) (and its
derivatives) by scipy's own evaluation, and to_ppoly gives scipy's piecewise polynomial back."""

import numpy as np
import pytest
from scipy import interpolate as si

import splinetess

RNG = np.random.default_rng(2027)


def close(a, b, rel=1e-9):
    scale = max(1.0, float(np.abs(b).max()))
    assert np.abs(np.asarray(a) - np.asarray(b)).max() <= rel * scale, np.abs(a - b).max()


def queries(x, n=400):
    """Random parameters inside the breakpoints, and the breakpoints themselves."""
    inside = RNG.uniform(x[0], x[-1], n)
    return np.sort(np.concatenate([inside, x]))


def check_round_trip(s, deriv=2, dim=None):
    c = splinetess.from_scipy(s, samples=4)
    x = s.x if hasattr(s, "x") else np.unique(s.t[s.k: len(s.t) - s.k])
    q = queries(np.asarray(x, dtype=float))
    expected = [np.asarray(s(q, nu)).reshape(len(q), -1) for nu in range(deriv + 1)]
    got = splinetess.evaluate(c, q, derivatives=deriv, backend="cpu")
    assert got.shape == (deriv + 1, len(q), expected[0].shape[1])
    for nu in range(deriv + 1):
        close(got[nu], expected[nu])
    # The power form, back through scipy.
    p = c.to_ppoly()
    for nu in range(deriv + 1):
        close(np.asarray(p(q, nu)).reshape(len(q), -1), expected[nu])
    # The GPU kernel: the same answers in f32 (positions within 1e-5 of the extent).
    gpu = splinetess.evaluate(c, q, backend="gpu")
    extent = float(np.ptp(expected[0])) + 1.0
    assert np.abs(gpu - expected[0]).max() <= 2e-5 * extent
    return c


@pytest.mark.parametrize(
    "bc",
    ["not-a-knot", "clamped", "natural", "periodic", ((1, 0.5), (2, -1.0)), ((2, 3.0), (1, 0.0))],
)
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_cubic_spline_every_bc_type(bc, dim):
    x = np.cumsum(RNG.uniform(0.2, 1.5, 9))
    y = RNG.normal(size=(9, dim)) * 5
    if dim == 1:
        y = y[:, 0]
    if bc == "periodic":
        y[-1] = y[0]
    if isinstance(bc, tuple) and dim > 1:
        bc = tuple((order, np.full(dim, value)) for order, value in bc)
    s = si.CubicSpline(x, y, bc_type=bc)
    c = check_round_trip(s)
    assert c.kind == "hermite" and c.dim == dim
    # Exact also as coefficients: scipy's own c, up to rounding.
    p = c.to_ppoly()
    assert np.allclose(p.x, s.x, rtol=0, atol=0)
    close(p.c.reshape(s.c.shape), s.c, rel=1e-8)


@pytest.mark.parametrize("k", [1, 2, 3])
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_bspline_of_degree(k, dim):
    inner = np.sort(RNG.uniform(0.5, 9.5, 7))
    t = np.concatenate([[0.0] * (k + 1), inner, [10.0] * (k + 1)])
    n = len(t) - k - 1
    c = RNG.normal(size=(n, dim)) * 3
    if dim == 1:
        c = c[:, 0]
    s = si.BSpline(t, c, k)
    curve = check_round_trip(s, deriv=min(k, 2))
    assert curve.kind == ("linear" if k == 1 else "hermite")


def test_interpolating_bspline_and_pchip():
    x = np.linspace(0, 6, 13)
    y = np.column_stack([np.sin(x), np.cos(2 * x)])
    check_round_trip(si.make_interp_spline(x, y, k=3))
    check_round_trip(si.PchipInterpolator(x, y[:, 0]), deriv=1)
    check_round_trip(si.PPoly.from_spline(si.splrep(x, y[:, 0], k=3)))


def test_refused_with_one_line():
    x = np.linspace(0, 1, 6)
    with pytest.raises(ValueError, match="degree 4") as e:
        splinetess.from_scipy(si.make_interp_spline(x, x**2, k=4) if False else
                              si.BSpline(np.r_[[0] * 5, 0.5, [1] * 5], np.ones(6), 4))
    assert "\n" not in str(e.value)
    # A triple knot leaves a cubic C⁰: no tangent per point.
    t = np.r_[[0.0] * 4, 0.5, 0.5, 0.5, [1.0] * 4]
    with pytest.raises(ValueError, match="multiplicity 3") as e:
        splinetess.from_scipy(si.BSpline(t, RNG.normal(size=7), 3))
    assert "\n" not in str(e.value)
    kink = si.PPoly(np.array([[1.0, -1.0], [0.0, 1.0]]), np.array([0.0, 1.0, 2.0]))
    splinetess.from_scipy(kink)  # degree 1 and continuous: linear
    jump = si.PPoly(np.array([[1.0, 1.0], [0.0, 5.0]]), np.array([0.0, 1.0, 2.0]))
    with pytest.raises(ValueError, match="jumps"):
        splinetess.from_scipy(jump)
    with pytest.raises(TypeError):
        splinetess.from_scipy(si.interp1d(x, x))


def test_to_ppoly_of_every_cubic_kind_matches_evaluate():
    curves = [
        splinetess.Curve("catmull-rom", RNG.normal(size=(6, 2)), ends="extend"),
        splinetess.Curve("bezier", RNG.normal(size=(7, 3))),
        splinetess.Curve("natural", RNG.normal(size=(5, 2)), times=[0, 1, 2.5, 3, 5]),
        splinetess.Curve("kochanek-bartels", RNG.normal(size=(6, 2)), tension=0.3,
                         continuity=0.5, ends="extend", times=[0, 1, 2, 4, 5, 7]),
        splinetess.Curve("quadratic", RNG.normal(size=(5, 2))),
    ]
    for c in curves:
        p = c.to_ppoly()
        q = np.linspace(p.x[0], p.x[-1], 101)
        got = splinetess.evaluate(c, q, derivatives=1, backend="cpu")
        close(p(q), got[0])
        close(p(q, 1), got[1])
    with pytest.raises(ValueError, match="lagrange"):
        splinetess.Curve("lagrange", RNG.normal(size=(5, 2))).to_ppoly()
