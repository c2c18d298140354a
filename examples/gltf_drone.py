"""Writes examples/drone.gltf: two animated nodes and two cameras, made for splinetess's docs/importing.md
(`python3 examples/gltf_drone.py`; standard library only).

- `drone`: a figure eight over the ground (glTF is y-up), CUBICSPLINE translation with its
  tangents the path's velocity, and a LINEAR rotation turning its +Z (glTF's forward) along
  the path (a yaw about +Y);
- `balloon`: a LINEAR translation rising across the field, a STEP rotation a quarter turn at
  each key;
- `top`: an orthographic camera 10 units up looking down; `chase`: a perspective one behind and
  above the field.
"""

import base64
import json
import math
import struct
from pathlib import Path

T = 8.0  # seconds for one figure eight
KEYS = 12


def drone(t):
    a = 2 * math.pi * t / T
    da = 2 * math.pi / T
    p = (4 * math.sin(a), 1 + 0.3 * math.sin(a), 2 * math.sin(2 * a))
    v = (4 * math.cos(a) * da, 0.3 * math.cos(a) * da, 4 * math.cos(2 * a) * da)
    return p, v


def yaw(angle):
    """The quaternion [x, y, z, w] of a turn by `angle` about +Y."""
    return (0.0, math.sin(angle / 2), 0.0, math.cos(angle / 2))


def floats(values):
    return b"".join(struct.pack("<f", x) for v in values for x in (v if isinstance(v, tuple) else (v,)))


def main():
    times = [T * k / KEYS for k in range(KEYS + 1)]
    cubic, turns = [], []
    for t in times:
        p, v = drone(t)
        cubic += [v, p, v]  # in-tangent, value, out-tangent
        turns.append(yaw(math.atan2(v[0], v[2])))
    rise_t = [0.0, T]
    rise = [(-5.0, 0.5, -3.0), (5.0, 3.0, 3.0)]
    step_t = [0.0, 2.0, 4.0, 6.0]
    steps = [yaw(k * math.pi / 2) for k in range(4)]
    parts = [
        (floats(times), "SCALAR", len(times)),
        (floats(cubic), "VEC3", len(cubic)),
        (floats(turns), "VEC4", len(turns)),
        (floats(rise_t), "SCALAR", 2),
        (floats(rise), "VEC3", 2),
        (floats(step_t), "SCALAR", 4),
        (floats(steps), "VEC4", 4),
    ]
    blob, views, accessors = b"", [], []
    for i, (data, kind, count) in enumerate(parts):
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data)})
        a = {"bufferView": i, "componentType": 5126, "count": count, "type": kind}
        if kind == "SCALAR":
            vals = struct.unpack(f"<{count}f", data)
            a["min"], a["max"] = [min(vals)], [max(vals)]
        accessors.append(a)
        blob += data
    s = math.sqrt(0.5)
    gltf = {
        "asset": {"version": "2.0", "generator": "splinetess examples/gltf_drone.py"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2, 3]}],
        "nodes": [
            {"name": "drone"},
            {"name": "balloon"},
            {"name": "top", "camera": 0, "translation": [0, 10, 0], "rotation": [-s, 0, 0, s]},
            {"name": "chase", "camera": 1, "translation": [0, 7, 11],
             "rotation": [-0.2588190, 0, 0, 0.9659258]},
        ],
        "cameras": [
            {"name": "top", "type": "orthographic",
             "orthographic": {"xmag": 6, "ymag": 4, "znear": 0.1, "zfar": 100}},
            {"name": "chase", "type": "perspective",
             "perspective": {"yfov": 0.8, "aspectRatio": 1.5, "znear": 0.1}},
        ],
        "animations": [
            {
                "name": "flight",
                "samplers": [
                    {"input": 0, "output": 1, "interpolation": "CUBICSPLINE"},
                    {"input": 0, "output": 2, "interpolation": "LINEAR"},
                    {"input": 3, "output": 4, "interpolation": "LINEAR"},
                    {"input": 5, "output": 6, "interpolation": "STEP"},
                ],
                "channels": [
                    {"sampler": 0, "target": {"node": 0, "path": "translation"}},
                    {"sampler": 1, "target": {"node": 0, "path": "rotation"}},
                    {"sampler": 2, "target": {"node": 1, "path": "translation"}},
                    {"sampler": 3, "target": {"node": 1, "path": "rotation"}},
                ],
            }
        ],
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
        "bufferViews": views,
        "accessors": accessors,
    }
    out = Path(__file__).with_name("drone.gltf")
    out.write_text(json.dumps(gltf, indent=1) + "\n")
    print(f"wrote {out} ({out.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
