#!/usr/bin/env python3
"""Writes the small test scenes under scenes/: hairpin, figure8, far_cross, seam (translucent,
50 % alpha, 12 px) and glyphs (DejaVu Sans outlines, 1.5 px and 8 px). All 2D, explicit view
= pixel coordinates (view [0,0]-[W,H], y up)."""
import json, math, os
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "scenes")
BG = "#101018"
HALF = "#ff880080"   # 50 % alpha (128/255)


def scene(curves, w=512, h=512):
    return {"width": w, "height": h, "background": BG,
            "view": {"min": [0, 0], "max": [w, h]}, "curves": curves}


def write(name, s):
    with open(os.path.join(OUT, name), "w") as f:
        json.dump(s, f, indent=None, separators=(",", ":"))


def r(p):
    return [round(float(p[0]), 3), round(float(p[1]), 3)]


# hairpin: right along y=300, a tight U-turn (radius 4 px < width 12), back left along y=292.
pts = [[60, 300], [150, 300], [250, 300], [350, 300], [420, 300]]
for k in range(1, 8):
    a = math.pi / 2 - k * math.pi / 8
    pts.append([420 + 4 * math.cos(a), 296 + 4 * math.sin(a)])
pts += [[350, 292], [250, 292], [150, 292], [60, 292]]
write("hairpin.json", scene([{"kind": "catmull-rom", "ends": "extend", "points": [r(p) for p in pts],
                              "width": 12, "color": HALF}]))

# figure8: closed lemniscate of Gerono, 24 points, crossing itself at the centre.
t = np.linspace(0, 2 * math.pi, 24, endpoint=False)
p = np.stack([256 + 200 * np.sin(t), 256 + 180 * np.sin(t) * np.cos(t)], 1)
write("figure8.json", scene([{"kind": "catmull-rom", "ends": "closed", "points": [r(q) for q in p],
                              "width": 12, "color": HALF}]))

# far_cross: a long wiggling curve, 1200 points, 4 samples/segment: right along y≈120,
# up along x≈460, left along y≈400, then down along x≈250, crossing the first leg
# ~4000 segments after it passed there.
legs = []
def leg(a, b, n):
    s = np.linspace(0, 1, n, endpoint=False)[:, None]
    base = np.asarray(a) + (np.asarray(b) - np.asarray(a)) * s
    d = np.asarray(b, float) - a; nrm = np.array([-d[1], d[0]]) / np.linalg.norm(d)
    return base + nrm * (6 * np.sin(s * n * 0.9))
p = np.concatenate([leg([40, 120], [460, 120], 400), leg([460, 120], [460, 400], 250),
                    leg([460, 400], [250, 400], 200), leg([250, 400], [250, 40], 350)])
write("far_cross.json", scene([{"kind": "catmull-rom", "ends": "extend", "samples_per_segment": 4,
                                "points": [r(q) for q in p], "width": 12, "color": HALF}]))

# seam: closed circle-ish curve (10 points, slightly irregular radius), seam at point 0.
t = np.linspace(0, 2 * math.pi, 10, endpoint=False)
rad = 180 + 15 * np.cos(3 * t)
p = np.stack([256 + rad * np.cos(t), 256 + rad * np.sin(t)], 1)
write("seam.json", scene([{"kind": "catmull-rom", "ends": "closed", "points": [r(q) for q in p],
                           "width": 12, "color": HALF}]))

# glyphs: DejaVu Sans 'a', 'g', 'S', '&' as closed quadratic chains (TrueType quadratic
# Béziers, converted exactly: splinetess's quadratic passes p0, B(1/2), p2 at u = 0, 1/2, 1;
# straight segments get their midpoint). Top row 1.5 px white, bottom row 8 px blue.
from fontTools.ttLib import TTFont
from fontTools.pens.basePen import BasePen

class Quads(BasePen):
    def __init__(self, gs):
        super().__init__(gs); self.contours = []; self.cur = None
    def _moveTo(self, p): self.cur = [tuple(p)]
    def _lineTo(self, p):
        a = self.cur[-1]; self.cur += [((a[0] + p[0]) / 2, (a[1] + p[1]) / 2), tuple(p)]
    def _qCurveToOne(self, c, p):
        a = self.cur[-1]
        self.cur += [((a[0] + 2 * c[0] + p[0]) / 4, (a[1] + 2 * c[1] + p[1]) / 4), tuple(p)]
    def _curveToOne(self, c1, c2, p):
        raise ValueError("cubic in a TrueType font?")
    def _closePath(self):
        c = self.cur
        if c[-1] != c[0]:
            self._lineTo(c[0]); c = self.cur
        self.contours.append(c[:-1])  # closed: 2k points, the last segment returns to p0
        self.cur = None
    _endPath = _closePath

font = TTFont("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf")
gs, cmap = font.getGlyphSet(), font.getBestCmap()
upem = font["head"].unitsPerEm
curves = []
for row, (size, width, color, y0) in enumerate([(200, 1.5, "#ffffff", 300), (200, 8, "#4aa5f5", 60)]):
    x = 20
    for ch in "agS&":
        name = cmap[ord(ch)]
        pen = Quads(gs); gs[name].draw(pen)
        k = size / upem
        for c in pen.contours:
            curves.append({"kind": "quadratic", "ends": "closed", "width": width, "color": color,
                           "points": [[round(x + px * k, 3), round(y0 + py * k, 3)] for px, py in c]})
        x += gs[name].width * k + 8
write("glyphs.json", scene(curves, 1024, 512))
