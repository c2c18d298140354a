#!/usr/bin/env python3
"""gen_track.py N SEED [OUT.json] [--size PX]: an N-point random-walk track as one catmull-rom
curve (default sampling, default width/colour), explicit square view around it, PX x PX
(default 1024). Correlated walk: the heading turns by N(0, 0.3) rad per step, unit steps.
Without OUT the JSON goes to standard output."""
import argparse, json, sys
import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("n", type=int); ap.add_argument("seed", type=int); ap.add_argument("out", nargs="?")
ap.add_argument("--size", type=int, default=1024)
a = ap.parse_args()
rng = np.random.default_rng(a.seed)
heading = np.cumsum(rng.normal(0.0, 0.3, a.n))
xy = np.cumsum(np.stack([np.cos(heading), np.sin(heading)], 1), axis=0)
xy = np.round(xy, 3)
lo, hi = xy.min(0), xy.max(0)
c, half = (lo + hi) / 2, (hi - lo).max() / 2 * 1.05
scene = {
    "width": a.size, "height": a.size,
    "view": {"min": [round(c[0] - half, 3), round(c[1] - half, 3)],
             "max": [round(c[0] + half, 3), round(c[1] + half, 3)]},
    "curves": [{"kind": "catmull-rom", "points": xy.tolist()}],
}
text = json.dumps(scene, separators=(",", ":"))
(open(a.out, "w") if a.out else sys.stdout).write(text)
