"""scipy interop: ``from_scipy`` turns scipy's piecewise polynomials into splinetess curves over
scipy's own parameter, exactly (up to rounding)."""

from __future__ import annotations

import numpy as np

from . import Curve


def _as_points(values: np.ndarray, first_column: np.ndarray):
    """Values ``(n,)`` or ``(n, d)`` as points: a function's values as its graph
    ``(first_column, s)`` (with ``x`` for positions, ones for slopes), 2 or 3 coordinates as
    they are; and whether it is a graph."""
    if values.ndim == 1 or values.shape[1] == 1:
        return np.column_stack([first_column, values.reshape(len(values))]), True
    if values.shape[1] in (2, 3):
        return np.ascontiguousarray(values, dtype=np.float64), False
    raise ValueError(
        f"from_scipy: values of {values.shape[1]} coordinates; splinetess curves have 1 "
        "(a function), 2 or 3"
    )


def _curve(kind, x, values, slopes, fields) -> Curve:
    pts, graph = _as_points(values, x)
    tangents = None if slopes is None else _as_points(slopes, np.ones_like(x))[0]
    c = Curve(kind, pts, times=x, tangents=tangents, **fields)
    c._graph = graph
    return c


def _check_order(x: np.ndarray):
    if len(x) < 2 or not np.all(np.diff(x) > 0):
        raise ValueError("from_scipy: the breakpoints must increase (splinetess keys increase)")


def _trailing(shape, what):
    if len(shape) > 1:
        raise ValueError(f"from_scipy: {what} of shape {shape}: one axis of coordinates at most")


def _from_ppoly(p, fields) -> Curve:
    x = np.asarray(p.x, dtype=np.float64)
    c = np.asarray(p.c, dtype=np.float64)
    if len(x) > 1 and np.all(np.diff(x) >= 0):
        # Empty intervals (PPoly.from_spline repeats the end knots) hold no piece.
        keep = np.diff(x) > 0
        x = np.concatenate([x[:-1][keep], x[-1:]])
        c = c[:, keep]
    _check_order(x)
    _trailing(c.shape[2:], "coefficients")
    degree = c.shape[0] - 1
    if degree > 3:
        raise ValueError(
            f"from_scipy: a piecewise polynomial of degree {degree}; splinetess segments are "
            "cubic at most"
        )
    h = np.diff(x)
    m = len(h)
    k = np.arange(degree, -1, -1).reshape((-1, 1) + (1,) * (c.ndim - 2))
    hh = h.reshape((1, m) + (1,) * (c.ndim - 2))
    # Each piece at its own end (the left limit at the next breakpoint) and at its start.
    ends = (c * hh**k).sum(axis=0)
    starts = c[-1]
    slope_k = np.maximum(k - 1, 0)
    d_ends = (c[:-1] * k[:-1] * hh ** slope_k[:-1]).sum(axis=0) if degree > 0 else 0 * ends
    d_starts = c[-2] if degree > 0 else 0 * starts
    scale = max(np.abs(c).max() * max(1.0, h.max() ** degree), 1e-300)
    if m > 1 and np.abs(ends[:-1] - starts[1:]).max() > 1e-9 * scale:
        raise ValueError("from_scipy: the piecewise polynomial jumps at a breakpoint")
    values = np.concatenate([starts, ends[-1:]])
    if degree <= 1:
        return _curve("linear", x, values, None, fields)
    if m > 1 and np.abs(d_ends[:-1] - d_starts[1:]).max() > 1e-9 * scale / max(h.min(), 1e-300):
        # Hermite takes one tangent per point: the pieces as a B-spline with every interior
        # breakpoint repeated `degree` times (C⁰), each piece's Bézier points its coefficients.
        return _ppoly_nurbs(x, c, h, degree, fields)
    slopes = np.concatenate([d_starts, d_ends[-1:]])
    return _curve("hermite", x, values, slopes, fields)


def _ppoly_nurbs(x, c, h, degree, fields) -> Curve:
    from math import comb

    m = len(h)
    hh = h.reshape((m,) + (1,) * (c.ndim - 2))
    # The power coefficients over u = (x − x_i)/h_i, lowest first: A_j = a_j·h_iʲ.
    a = [c[degree - j] * hh**j for j in range(degree + 1)]
    bez = [
        sum(comb(r, j) / comb(degree, j) * a[j] for j in range(r + 1)) for r in range(degree + 1)
    ]
    # Bézier point r ≥ 1 of piece i at row 1 + i·degree + r − 1: the pieces share their ends.
    inner = np.stack(bez[1:], axis=1).reshape((m * degree,) + c.shape[2:])
    coeffs = np.concatenate([bez[0][:1], inner])
    ends = [x[0]] * (degree + 1), [x[-1]] * (degree + 1)
    knots = np.concatenate([ends[0], np.repeat(x[1:-1], degree), ends[1]])
    return _nurbs(knots, coeffs, degree, len(coeffs), fields)


def _from_bspline(b, fields) -> Curve:
    t, c, k = b.tck
    t = np.asarray(t, dtype=np.float64)
    c = np.asarray(c)
    _trailing(c.shape[1:], "coefficients")
    if k < 1 or k > 3:
        raise ValueError(
            f"from_scipy: a B-spline of degree {k}; degrees 1, 2 and 3 map onto splinetess kinds"
        )
    n = len(t) - k - 1
    # scipy reads the first n coefficients and ignores the rest.
    c = np.asarray(c[:n], dtype=np.float64)
    x = np.unique(t[k : n + 1])
    _check_order(x)
    # A knot of multiplicity μ leaves the spline C^(k − μ) there: hermite needs C¹ (linear C⁰),
    # nurbs C⁰ (μ ≤ k); μ = k + 1 is a jump, which no single curve draws.
    hermite = True
    for knot in x[1:-1]:
        mu = int(np.count_nonzero(t == knot))
        if mu > k:
            raise ValueError(
                f"from_scipy: the knot {knot} of multiplicity {mu} breaks the degree-{k} spline "
                f"there (a jump); a knot may repeat at most {k} times inside the domain"
            )
        if k > 1 and mu >= k:
            hermite = False
    if not hermite:
        return _nurbs(t, c, k, n, fields)
    values = np.asarray(b(x), dtype=np.float64)
    if k == 1:
        return _curve("linear", x, values, None, fields)
    slopes = np.asarray(b(x, nu=1), dtype=np.float64)
    return _curve("hermite", x, values, slopes, fields)


def _nurbs(t: np.ndarray, c: np.ndarray, k: int, n: int, fields) -> Curve:
    """The B-spline itself as a ``nurbs`` curve (equal weights): its knots, degree and
    coefficients as control points; a function's graph takes the Greville abscissae
    ``(t_{i+1} + … + t_{i+k})/k`` as x, the B-spline of the identity."""
    # End knots repeated more than k + 1 times hold basis functions that vanish on the domain:
    # leave them out with their coefficients (the scene takes k + 1 at most).
    while t[0] == t[k + 1]:
        t, c, n = t[1:], c[1:], n - 1
    while t[-1] == t[-k - 2]:
        t, c, n = t[:-1], c[:-1], n - 1
    greville = np.convolve(t[1:-1], np.ones(k) / k, mode="valid")[:n]
    pts, graph = _as_points(c, greville)
    curve = Curve("nurbs", pts, degree=k, knots=t, **fields)
    curve._graph = graph
    return curve


def from_scipy(spline, **fields) -> Curve:
    """The curve of a scipy spline over scipy's own parameter, so that
    ``evaluate(from_scipy(s), x, backend="cpu")`` equals ``s(x)`` inside the breakpoints
    (outside, a splinetess curve holds still where scipy extrapolates, periodically too).

    - ``BSpline`` of degree 1: a ``linear`` curve keyed at the distinct knots (``times``);
    - ``BSpline`` of degree 2 or 3 that is C¹ (no interior knot repeated ``k`` times),
      ``CubicSpline`` (every ``bc_type``), ``PPoly`` of degree ≤ 3 and its other subclasses
      (``Akima1DInterpolator``, ``PchipInterpolator``): a ``hermite`` curve keyed at the
      breakpoints, its points the values there and its tangents the derivatives (Hermite
      tangents are velocities ``dp/dt`` with ``times``), which is the same cubic on every
      segment. A piecewise-linear PPoly becomes ``linear``.
    - ``BSpline`` of degree 2 or 3 with an interior knot repeated ``k`` times (C⁰ there: the
      slope jumps, which one tangent per point cannot hold): the B-spline itself as a ``nurbs``
      curve, its knots ``t``, degree ``k`` and coefficients ``c`` as control points (equal
      weights; ``t`` is the knot value, clamped or not). End knots repeated more than
      ``k + 1`` times are left out with the coefficients of their vanishing basis functions.
      A continuous ``PPoly`` of degree 2 or 3 whose slope jumps becomes ``nurbs`` too: every
      interior breakpoint repeated ``degree`` times, each piece's Bézier points as control
      points.

    Values of 2 or 3 coordinates are the curve's points; a function ``y = s(x)`` (one
    coordinate) becomes its graph ``(x, s(x))``, which ``render`` draws and ``evaluate`` answers
    as ``s(x)`` (for ``nurbs``, the control points' x are the Greville abscissae
    ``(t_{i+1} + … + t_{i+k})/k``, the B-spline of x itself). Refused (``ValueError``, one
    line): degrees above 3, decreasing breakpoints, a piecewise polynomial that jumps, and a
    B-spline knot repeated ``k + 1`` times inside the domain (a jump). ``fields`` are
    ``Curve``'s keyword arguments (``samples``, ``color``, …)."""
    import scipy.interpolate as si

    if isinstance(spline, si.BSpline):
        return _from_bspline(spline, fields)
    if isinstance(spline, si.PPoly):
        return _from_ppoly(spline, fields)
    raise TypeError(
        f"from_scipy takes a scipy.interpolate BSpline, CubicSpline or PPoly, "
        f"not a {type(spline).__name__}"
    )


__all__ = ["from_scipy"]
