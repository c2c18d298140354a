#!/usr/bin/env python3
"""Convert a splinetess 2D scene + its tessellated vertices into cairo-stroke's input.

    splinetess tessellate SCENE.json --columns curve,x,y -o verts.npy   [--backend cpu]
    scene_to_cairo.py SCENE.json verts.npy out.bin [--fill-closed COLOR] [--fill-rule nonzero|evenodd]

World -> pixels exactly as splinetess's orthographic 2D view (src/gpu/camera.rs):
    ndc = p * 2/(max-min) + (-1 - min*2/(max-min));  x_px = (ndc_x+1)/2*W,  y_px = (1-ndc_y)/2*H
i.e. x_px = (x-min_x)/(max_x-min_x)*W,  y_px = (max_y-y)/(max_y-min_y)*H (computed in f64;
splinetess composes it in f64 relative to the view centre, then rounds to f32: < 1e-4 px).

Defaults (src/scene/mod.rs, src/style.rs, docs/scene-format.md): width/height 512, background #101018,
colour = PALETTE[index % 8], width 1.5 px, join round, cap round, miter limit 4.
Widths below 1 px: splinetess draws them 1 px wide with alpha x width (shaders/stroke.wgsl);
we do the same so the two are comparable.

The view: the scene's "view", else an approximation of splinetess's default view (src/view.rs
view_around) from the tessellated vertices' bounding box instead of the exact curve extremes
(within the sampling tolerance, 0.1 px by default); scenes with a title or legend labels and
no explicit view are refused (the band needs the text metrics). 3D scenes ("camera") are refused.
Not reproduced (warned): gradient / color_by speed curves (skipped), markers, control polygons,
title, legend, msaa, antialias:false.
"""
import argparse
import json
import struct
import sys

import numpy as np

PALETTE = [
    [1.0, 0.533, 0.0, 1.0],
    [0.259, 0.647, 0.961, 1.0],
    [0.4, 0.733, 0.416, 1.0],
    [0.937, 0.325, 0.314, 1.0],
    [0.671, 0.278, 0.737, 1.0],
    [1.0, 0.933, 0.345, 1.0],
    [0.149, 0.776, 0.855, 1.0],
    [0.925, 0.251, 0.478, 1.0],
]
DEFAULT_BACKGROUND = "#101018"
DEFAULT_WIDTH = 1.5
DEFAULT_MITER = 4.0
VIEW_MARGIN = 0.05
JOIN = {"miter": 0, "bevel": 1, "round": 2}
CAP = {"butt": 0, "square": 1, "round": 2}
FILL = {"none": 0, "nonzero": 1, "evenodd": 2}


def parse_color(c):
    """splinetess's parse_color: '#rrggbb', '#rrggbbaa', or 3/4 floats (f32 in splinetess)."""
    if isinstance(c, str):
        h = c[1:] if c.startswith("#") else None
        if h is None or len(h) not in (6, 8):
            raise ValueError(f"bad colour {c!r}")
        out = [1.0] * 4
        for i in range(len(h) // 2):
            out[i] = int(h[2 * i:2 * i + 2], 16) / 255.0
        return [float(np.float32(v)) for v in out]
    v = list(c) + [1.0] * (4 - len(c))
    return [float(np.float32(x)) for x in v]


def default_view(scene, curves_xy, width, height):
    """src/view.rs view_around with min_reach 0, boxes from the vertices (approximation)."""
    lo = np.array([np.inf, np.inf])
    hi = -lo
    reach = 0.0
    for i, c in enumerate(scene["curves"]):
        xy = curves_xy.get(i)
        if xy is not None and len(xy):
            lo = np.minimum(lo, xy.min(axis=0))
            hi = np.maximum(hi, xy.max(axis=0))
        hw = max(c.get("width") or DEFAULT_WIDTH, 1.0) / 2.0
        join, cap = c.get("join") or "round", c.get("cap") or "round"
        if join == "miter":
            r = hw * (c.get("miter_limit") or DEFAULT_MITER)
        elif cap == "square":
            r = hw * 2 ** 0.5
        else:
            r = hw
        markers = c.get("markers") or "none"
        if markers != "none":
            r = max(r, (c.get("marker_size") or 7.0) / 2.0)
        if markers in ("points", "both") or c.get("control_polygon"):
            step = 3 if c["kind"] == "quadratic-derivatives" else 1
            p = np.array([q[:2] for q in c["points"][::step]], dtype=float)
            lo = np.minimum(lo, p.min(axis=0))
            hi = np.maximum(hi, p.max(axis=0))
        reach = max(reach, r + 1.0)
    if not np.all(np.isfinite(lo)):
        lo, hi = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    centre = (lo + hi) * 0.5
    size = (hi - lo) * (1.0 + 2.0 * VIEW_MARGIN)
    aspect = width / height
    if size[0] <= 0 and size[1] <= 0:
        size[:] = 1.0
    size[0] /= max(1.0 - 2.0 * reach / width, 0.1)
    size[1] /= max(1.0 - 2.0 * reach / height, 0.1)
    if size[0] < size[1] * aspect:
        size[0] = size[1] * aspect
    else:
        size[1] = size[0] / aspect
    return ([centre[0] - size[0] / 2, centre[1] - size[1] / 2],
            [centre[0] + size[0] / 2, centre[1] + size[1] / 2])


def split_vertices(verts):
    """{curve index: (n, 2) float64 world x, y}, vertex order kept."""
    cur = np.asarray(verts["curve"])
    xy = np.stack([np.asarray(verts["x"], dtype=np.float64),
                   np.asarray(verts["y"], dtype=np.float64)], axis=1)
    if len(cur) and np.any(np.diff(cur.astype(np.int64)) < 0):
        order = np.argsort(cur, kind="stable")
        cur, xy = cur[order], xy[order]
    ids, starts = np.unique(cur, return_index=True)
    ends = list(starts[1:]) + [len(cur)]
    return {int(i): xy[s:e] for i, s, e in zip(ids, starts, ends)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("vertices", help=".npy from `splinetess tessellate --columns curve,x,y`")
    ap.add_argument("output", help="cairo-stroke input (.bin)")
    ap.add_argument("--fill-closed", metavar="COLOR", help="also fill closed curves (under the stroke)")
    ap.add_argument("--fill-rule", choices=["nonzero", "evenodd"], default="nonzero")
    ap.add_argument("--print-view", action="store_true", help="print the view used on stderr")
    a = ap.parse_args()

    scene = json.load(open(a.scene))
    if scene.get("camera") is not None:
        sys.exit("scene_to_cairo: 3D scenes (camera) are not supported")
    W = scene.get("width") or 512
    H = scene.get("height") or 512
    bg = parse_color(scene.get("background") or DEFAULT_BACKGROUND)
    curves_xy = split_vertices(np.load(a.vertices))
    warn = []
    labels = [c.get("label") for c in scene["curves"] if c.get("label")]
    if scene.get("view"):
        vmin, vmax = scene["view"]["min"], scene["view"]["max"]
    else:
        if scene.get("title") or labels:
            sys.exit("scene_to_cairo: a scene with a title or labels needs an explicit view")
        vmin, vmax = default_view(scene, curves_xy, W, H)
        warn.append("no view in the scene: default view approximated from the vertices' box")
    if a.print_view:
        print(f"view min={vmin} max={vmax}", file=sys.stderr)
    sx, sy = W / (vmax[0] - vmin[0]), H / (vmax[1] - vmin[1])

    fill = parse_color(a.fill_closed) if a.fill_closed else None
    skipped = 0
    unsupported = {}
    recs = []
    for i, c in enumerate(scene["curves"]):
        if c.get("gradient") is not None or c.get("color_by") is not None:
            skipped += 1
            continue
        for k in ("markers", "control_polygon", "mover"):
            if c.get(k) not in (None, False, "none"):
                unsupported[k] = unsupported.get(k, 0) + 1
        xy = curves_xy.get(i)
        if xy is None or len(xy) == 0:
            continue
        closed = (c.get("ends") == "closed")
        if closed and len(xy) > 1 and np.array_equal(xy[0], xy[-1]):
            xy = xy[:-1]  # splinetess repeats the first vertex last; close_path does that
        px = np.empty_like(xy)
        px[:, 0] = (xy[:, 0] - vmin[0]) * sx
        px[:, 1] = (vmax[1] - xy[:, 1]) * sy
        rgba = parse_color(c["color"]) if c.get("color") is not None else list(PALETTE[i % 8])
        w = c.get("width") or DEFAULT_WIDTH
        if w < 1.0:  # splinetess: drawn 1 px wide with alpha x width
            rgba[3] *= w
            w = 1.0
        join = JOIN[c.get("join") or "round"]
        cap = CAP[c.get("cap") or "round"]
        f_rule, f_rgba = 0, [0.0] * 4
        if fill is not None and closed:
            f_rule, f_rgba = FILL[a.fill_rule], fill
        flags = (1 if closed else 0) | (join << 4) | (cap << 8) | (f_rule << 12)
        head = struct.pack("<IIdd4f4f", len(px), flags, float(w),
                           float(c.get("miter_limit") or DEFAULT_MITER), *rgba, *f_rgba)
        recs.append(head + np.ascontiguousarray(px, dtype="<f8").tobytes())

    with open(a.output, "wb") as f:
        f.write(b"CSTK" + struct.pack("<III4fI", 1, W, H, *bg, len(recs)))
        for r in recs:
            f.write(r)
    if skipped:
        print(f"scene_to_cairo: warning: {skipped} curve(s) with gradient/color_by skipped", file=sys.stderr)
    for k, n in unsupported.items():
        print(f"scene_to_cairo: warning: {k} of {n} curve(s) not drawn by Cairo", file=sys.stderr)
    for k in ("title",):
        if scene.get(k):
            print(f"scene_to_cairo: warning: {k} not drawn by Cairo", file=sys.stderr)
    if labels:
        print("scene_to_cairo: warning: legend not drawn by Cairo", file=sys.stderr)
    if (scene.get("msaa") or 1) != 1 or scene.get("antialias") is False:
        print("scene_to_cairo: warning: msaa/antialias settings ignored (Cairo default AA)", file=sys.stderr)
    for w_ in warn:
        print(f"scene_to_cairo: warning: {w_}", file=sys.stderr)


if __name__ == "__main__":
    main()
