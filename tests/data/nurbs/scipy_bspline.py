"""Reference values of NURBS curves from scipy.interpolate.BSpline, for tests/it/kinds/nurbs.rs.

Run from the repository root (scipy 1.17.1 wrote the committed file):

    python3 tests/data/nurbs/scipy_bspline.py > tests/data/nurbs/scipy_bspline.json

Each case is a curve as a scene gives it (degree, points, knots, weights, closed) and the
positions and first derivatives d/dt at the parameters t where splinetess puts its vertices:
per non-empty knot span [a, b] of the domain, t = a + (k/S)·(b − a) for k = 0 … S−1, and the
domain's end. Non-rational curves are BSpline(t, c, k) itself; rational ones are the rational
formula Σ wᵢNᵢPᵢ / Σ wᵢNᵢ, numerator and denominator each a BSpline, differentiated by the
quotient rule. Closed curves take the periodic knot vector τ_{k+i} = t_{i mod n} + P·⌊i/n⌋
(i = −k … n+k, P = t_n − t_0) over the points P_0 … P_{n−1}, P_0 … P_{k−1}.
"""

import json

import numpy as np
from scipy.interpolate import BSpline

S = 8

CASES = [
    # name, degree, points, knots, weights, closed
    ("linear clamped", 1, [[0, 0], [1, 2], [3, 1], [4, 3]], [0, 0, 1, 2.5, 3, 3], None, False),
    ("quadratic unclamped", 2, [[0, 0], [1, 2], [3, 1], [4, 3], [6, 0]],
     [0, 0.5, 1, 2, 2.5, 3.5, 4, 5], None, False),
    ("cubic clamped", 3, [[0, 0], [1, 3], [3, 4], [5, 1], [6, 2], [8, 0]],
     [0, 0, 0, 0, 1, 1.5, 3, 3, 3, 3], None, False),
    ("cubic unclamped", 3, [[0, 0], [1, 3], [3, 4], [5, 1], [6, 2], [8, 0], [9, 3]],
     [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10], None, False),
    ("cubic repeated interior knots", 3, [[0, 0], [1, 3], [3, 4], [5, 1], [6, 2], [8, 0], [9, 3]],
     [0, 0, 0, 0, 2, 2, 3, 5, 5, 5, 5], None, False),
    ("quadratic double interior knot", 2, [[0, 0], [2, 3], [4, 0], [6, 3], [8, 0]],
     [0, 0, 0, 1, 1, 2, 2, 2], None, False),
    ("cubic 3d", 3, [[0, 0, 0], [1, 3, 1], [3, 4, -2], [5, 1, 0.5], [6, 2, 3]],
     [0, 0, 0, 0, 0.4, 1, 1, 1, 1], None, False),
    ("rational quadratic clamped", 2, [[0, 0], [1, 2], [3, 1], [4, 3], [6, 0]],
     [0, 0, 0, 1, 2, 3, 3, 3], [1, 0.5, 2, 1.5, 1], False),
    ("rational cubic unclamped", 3, [[0, 0], [1, 3], [3, 4], [5, 1], [6, 2], [8, 0]],
     [0, 0.5, 1, 2, 2.5, 3.5, 4, 5, 6, 7], [1, 3, 0.4, 2, 1, 0.7], False),
    ("periodic cubic", 3, [[0, 0], [2, -1], [4, 1], [3, 4], [0, 3]],
     [0, 1, 2.5, 3, 4, 6], None, True),
    ("periodic rational quadratic", 2, [[0, 0], [2, -1], [4, 1], [3, 4], [0, 3], [-1, 1]],
     [0, 1, 2, 3, 4, 5, 6], [1, 2, 0.5, 1, 3, 1], True),
    ("periodic linear", 1, [[0, 0], [2, -1], [4, 1], [3, 4]], [0, 1, 3, 4, 4.5], None, True),
]


def full(k, knots, n, closed):
    if not closed:
        return np.array(knots, float)
    period = knots[n] - knots[0]
    return np.array([knots[i % n] + period * (i // n) for i in range(-k, n + k + 1)], float)


def case(name, k, points, knots, weights, closed):
    p = np.array([q + [0.0] * (3 - len(q)) for q in points], float)
    n = len(p)
    w = np.ones(n) if weights is None else np.array(weights, float)
    t = full(k, knots, n, closed)
    idx = [i % n for i in range(n + k if closed else n)]
    num = BSpline(t, p[idx] * w[idx, None], k)
    den = BSpline(t, w[idx], k)
    m = len(idx)
    ts = []
    for j in range(k, m):
        a, b = t[j], t[j + 1]
        if b > a:
            ts += [a + (q / S) * (b - a) for q in range(S)]
    ts.append(t[m])
    ts = np.array(ts)
    if weights is None:
        # The non-rational curve is scipy's B-spline itself.
        f = BSpline(t, p[idx], k)
        pos, vel = f(ts), f.derivative(1)(ts)
    else:
        nv, dn = num(ts), num.derivative(1)(ts)
        wv, dw = den(ts), den.derivative(1)(ts)
        pos = nv / wv[:, None]
        vel = (dn - dw[:, None] * pos) / wv[:, None]
    return {
        "name": name,
        "degree": k,
        "points": points,
        "knots": knots,
        "weights": weights,
        "closed": closed,
        "samples": S,
        "t": ts.tolist(),
        "position": pos.tolist(),
        "velocity": vel.tolist(),
    }


print(json.dumps({"cases": [case(*c) for c in CASES]}, indent=1))
