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
    # A knot k + 1 times inside the domain is a jump: no single curve.
    for k in (1, 2, 3):
        t = np.r_[[0.0] * (k + 1), [0.5] * (k + 1), [1.0] * (k + 1)]
        with pytest.raises(ValueError, match=f"multiplicity {k + 1} breaks") as e:
            splinetess.from_scipy(si.BSpline(t, RNG.normal(size=(2 * k + 2, 2)), k))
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


def c0_queries(s, knots, n=400):
    """Random parameters over the domain, every knot, both f64 neighbours of each and points
    1e-6 of the domain either side (the derivatives' left and right limits)."""
    t, k = s.t, s.k
    lo, hi = t[k], t[len(t) - k - 1]
    eps = 1e-6 * (hi - lo)
    near = [knots, np.nextafter(knots, -np.inf), np.nextafter(knots, np.inf),
            knots - eps, knots + eps]
    q = np.sort(np.concatenate([RNG.uniform(lo, hi, n)] + near))
    return q[(q >= lo) & (q <= hi)]


def random_repeated_knots(k, mults, clamped=True):
    """Knots over [0, 10] with interior knots of the given multiplicities: clamped, or with
    k distinct knots outside the domain at each end."""
    inner = np.sort(RNG.uniform(0.5, 9.5, len(mults)))
    middle = np.repeat(inner, mults)
    if clamped:
        ends = [0.0] * (k + 1), [10.0] * (k + 1)
    else:
        ends = np.r_[-np.arange(k, 0, -1) * 0.7, 0.0], np.r_[10.0, 10.0 + np.arange(1, k + 1) * 0.6]
    return np.concatenate([ends[0], middle, ends[1]]), inner


def check_against_scipy(s, knots, curve):
    d = min(s.k, 2)
    q = c0_queries(s, knots)
    expected = [np.asarray(s(q, nu)).reshape(len(q), -1) for nu in range(d + 1)]
    got = splinetess.evaluate(curve, q, derivatives=d, backend="cpu")
    for nu in range(d + 1):
        close(got[nu], expected[nu])
    p = curve.to_ppoly()
    for nu in range(d + 1):
        close(np.asarray(p(q, nu)).reshape(len(q), -1), expected[nu])
    # The GPU kernel in f32: positions everywhere (continuous at C⁰ knots), velocities away
    # from the knots (f32 parameters next to a knot may fall on either side).
    # The parameter itself is rounded to f32: a point moves by up to |f′|·ulp(t) more.
    extent = float(np.ptp(expected[0])) + 1.0
    speed = float(np.abs(expected[1]).max()) + 1.0
    rounding = speed * float(np.abs(q).max()) * 2.0**-23
    gpu = splinetess.evaluate(curve, q, derivatives=1, backend="gpu")
    assert np.abs(gpu[0] - expected[0]).max() <= 2e-5 * extent + rounding
    span = s.t[len(s.t) - s.k - 1] - s.t[s.k]
    away = np.abs(q[:, None] - knots[None, :]).min(axis=1) > 1e-3 * span
    assert away.sum() > 100
    assert np.abs(gpu[1][away] - expected[1][away]).max() <= 1e-4 * speed
    # Tessellated vertices on both backends lie on scipy's curve at their t.
    for backend in ("cpu", "gpu"):
        v = splinetess.tessellate([curve], backend=backend)
        tv = v["t"].astype(np.float64)
        xy = np.column_stack([v["x"], v["y"], v["z"]])
        want = np.asarray(s(tv)).reshape(len(tv), -1)
        if want.shape[1] == 1:
            want = np.column_stack([tv, want])
        # t is stored as f32: the point at the rounded t moves by up to |f′|·ulp(t).
        tol = 2e-5 * extent + speed * np.abs(tv).max() * 2.0**-23 + rounding
        assert np.abs(xy[:, : want.shape[1]] - want).max() <= tol


@pytest.mark.parametrize("clamped", [True, False])
@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("k", [1, 2, 3])
def test_bspline_with_repeated_interior_knots(k, dim, clamped):
    # Every multiplicity 1 … k, each twice; C⁰ (multiplicity k) only where k > 1 needs nurbs.
    mults = [m for m in range(1, k + 1) for _ in range(2)]
    t, inner = random_repeated_knots(k, RNG.permutation(mults), clamped)
    n = len(t) - k - 1
    c = RNG.normal(size=(n, dim)) * 3
    s = si.BSpline(t, c[:, 0] if dim == 1 else c, k)
    curve = splinetess.from_scipy(s, samples=16)
    assert curve.kind == ("linear" if k == 1 else "nurbs")
    assert curve.dim == dim
    if k > 1 and dim > 1:
        # The B-spline itself: scipy's knots and coefficients.
        data = __import__("json").loads(curve.to_json())
        assert data["knots"] == t.tolist() and data["degree"] == k
        assert np.array_equal(curve.points[:, :dim], c)
    check_against_scipy(s, inner, curve)


def test_c1_bspline_stays_hermite_and_double_knots_of_a_quadratic_become_nurbs():
    # Cubic with double knots: C¹, hermite as before; a quadratic with double knots is C⁰.
    t3, inner3 = random_repeated_knots(3, [2, 2, 1])
    s3 = si.BSpline(t3, RNG.normal(size=(len(t3) - 4, 2)), 3)
    assert splinetess.from_scipy(s3).kind == "hermite"
    check_against_scipy(s3, inner3, splinetess.from_scipy(s3, samples=16))
    t2, inner2 = random_repeated_knots(2, [2, 1, 2])
    s2 = si.BSpline(t2, RNG.normal(size=(len(t2) - 3, 3)), 2)
    assert splinetess.from_scipy(s2).kind == "nurbs"
    check_against_scipy(s2, inner2, splinetess.from_scipy(s2, samples=16))


def test_periodic_and_over_repeated_end_knots():
    # A periodic B-spline (scipy extrapolates periodically; inside one period it is the same
    # spline) with a C⁰ knot: unclamped nurbs over the base interval.
    k = 3
    base = np.array([0.0, 1.0, 2.0, 2.0, 2.0, 3.5, 5.0])
    period = base[-1] - base[0]
    t = np.r_[base[-k - 1:-1] - period, base, base[1:k + 1] + period]
    n = len(t) - k - 1
    c = RNG.normal(size=(n - k, 2))
    c = np.concatenate([c, c[:k]])
    s = si.BSpline(t, c, k, extrapolate="periodic")
    curve = splinetess.from_scipy(s, samples=16)
    assert curve.kind == "nurbs"
    check_against_scipy(s, np.array([1.0, 2.0, 3.5]), curve)
    # k + 2 equal end knots: the first and last basis functions vanish; left out. (scipy
    # gives 0 at the right end, the vanishing function's span; the curve its left limit.)
    t = np.r_[[0.0] * 4, 0.4, 0.4, 0.4, [1.0] * 4]
    tt = np.r_[0.0, t, 1.0]
    s = si.BSpline(tt, RNG.normal(size=len(tt) - 4), 3)
    curve = splinetess.from_scipy(s, samples=16)
    assert curve.kind == "nurbs" and len(curve.points) == len(t) - 4
    q = c0_queries(s, np.array([0.4]))
    q = q[q < 1.0]
    close(splinetess.evaluate(curve, q, backend="cpu")[:, 0], s(q))
    check_against_scipy(si.BSpline(t, s.c[1:-1], 3), np.array([0.4]), curve)


@pytest.mark.parametrize("degree", [2, 3])
@pytest.mark.parametrize("dim", [1, 2])
def test_continuous_ppoly_with_slope_jumps_becomes_nurbs(degree, dim):
    x = np.cumsum(RNG.uniform(0.3, 1.5, 6))
    h = np.diff(x)
    c = RNG.normal(size=(degree + 1, 5, dim))
    for i in range(1, 5):  # continuous: each piece starts where the last ended
        c[degree, i] = sum(c[j, i - 1] * h[i - 1] ** (degree - j) for j in range(degree + 1))
    p = si.PPoly(c[..., 0] if dim == 1 else c, x)
    curve = splinetess.from_scipy(p, samples=16)
    assert curve.kind == "nurbs" and curve.dim == dim
    # As a BSpline, for check_against_scipy's domain.
    b = si.BSpline(np.r_[[x[0]] * degree, x, [x[-1]] * degree], np.zeros(4 * degree + 2), degree)
    b = si.BSpline(b.t, np.zeros(len(b.t) - degree - 1), degree)
    q = c0_queries(b, x[1:-1])
    for nu in range(3):
        got = splinetess.evaluate(curve, q, derivatives=2, backend="cpu")[nu]
        close(got, np.asarray(p(q, nu)).reshape(len(q), -1))
    close(np.asarray(curve.to_ppoly()(q)).reshape(len(q), -1), np.asarray(p(q)).reshape(len(q), -1))
    gpu = splinetess.evaluate(curve, q, backend="gpu")
    extent = float(np.ptp(p(q))) + 1.0
    assert np.abs(gpu - np.asarray(p(q)).reshape(len(q), -1)).max() <= 2e-5 * extent


def test_to_ppoly_refuses_a_rational_nurbs_with_one_line():
    c = splinetess.Curve("nurbs", RNG.normal(size=(5, 2)), weights=[1, 2, 1, 1, 1])
    with pytest.raises(ValueError, match="rational") as e:
        c.to_ppoly()
    assert "\n" not in str(e.value)
