#!/usr/bin/env python3
"""Compare two PNGs of the same size over their "lit" pixels.

    compare.py A.png B.png [--background '#rrggbb'] [--region x0,y0,x1,y1] [--json]

Lit pixels: where either image differs from the background colour (given, else the most common
colour of A). Both images are composited over the background first when they have alpha
(so a straight-alpha PNG compares as it displays), and compared in RGB, 0..255 units.
Printed:
  lit            number of lit pixels
  mean_abs       mean |A-B| over the RGB channels of lit pixels (1/255 units)
  max_abs        largest |A-B| of any channel of any pixel in the region
  off64          pixels with some channel off by more than 64/255
  ink_a, ink_b   sum over pixels of sum_c |pixel_c - background_c| / 255 (coverage-like)
  ink_ratio      ink_a / ink_b
The region is x0 <= x < x1, y0 <= y < y1 in pixels (origin top-left).
"""
import argparse
import json
import sys

import numpy as np
from PIL import Image


def load(path, bg=None):
    im = Image.open(path)
    im.load()
    a = np.asarray(im.convert("RGBA"), dtype=np.float64)
    return a


def flatten(rgba, bg):
    alpha = rgba[..., 3:4] / 255.0
    if np.all(alpha == 1.0):
        return rgba[..., :3]
    return rgba[..., :3] * alpha + np.asarray(bg, dtype=np.float64)[None, None, :] * (1 - alpha)


def parse_bg(s):
    h = s.lstrip("#")
    return [int(h[i:i + 2], 16) for i in (0, 2, 4)]


def compare(a_path, b_path, background=None, region=None):
    A, B = load(a_path), load(b_path)
    if A.shape != B.shape:
        raise SystemExit(f"compare: sizes differ: {A.shape[1]}x{A.shape[0]} vs {B.shape[1]}x{B.shape[0]}")
    if region:
        x0, y0, x1, y1 = region
        A, B = A[y0:y1, x0:x1], B[y0:y1, x0:x1]
    if background is None:
        flat = A[..., :3].astype(np.uint8).reshape(-1, 3)
        keys = (flat[:, 0].astype(np.uint32) << 16) | (flat[:, 1].astype(np.uint32) << 8) | flat[:, 2]
        vals, counts = np.unique(keys, return_counts=True)
        k = int(vals[np.argmax(counts)])
        background = [(k >> 16) & 255, (k >> 8) & 255, k & 255]
    bg = np.asarray(background, dtype=np.float64)
    a, b = flatten(A, bg), flatten(B, bg)
    da = np.abs(a - bg).sum(axis=2)
    db = np.abs(b - bg).sum(axis=2)
    lit = (da > 0) | (db > 0)
    d = np.abs(a - b)
    n = int(lit.sum())
    r = {
        "background": "#%02x%02x%02x" % tuple(int(round(v)) for v in bg),
        "pixels": int(lit.size),
        "lit": n,
        "mean_abs": float(d[lit].mean()) if n else 0.0,
        "max_abs": float(d.max()) if d.size else 0.0,
        "off64": int((d.max(axis=2) > 64).sum()),
        "ink_a": float(da.sum() / 255.0),
        "ink_b": float(db.sum() / 255.0),
    }
    r["ink_ratio"] = r["ink_a"] / r["ink_b"] if r["ink_b"] else float("nan")
    return r


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--background", help="#rrggbb (default: the most common colour of A)")
    ap.add_argument("--region", help="x0,y0,x1,y1")
    ap.add_argument("--json", action="store_true")
    o = ap.parse_args()
    region = [int(v) for v in o.region.split(",")] if o.region else None
    r = compare(o.a, o.b, parse_bg(o.background) if o.background else None, region)
    if o.json:
        print(json.dumps(r))
    else:
        print("lit={lit} mean_abs={mean_abs:.3f} max_abs={max_abs:.0f} off64={off64} "
              "ink_a={ink_a:.1f} ink_b={ink_b:.1f} ink_ratio={ink_ratio:.4f} bg={background}".format(**r))


if __name__ == "__main__":
    main()
