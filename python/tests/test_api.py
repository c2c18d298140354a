"""load (scene JSON and the importers' files) against `splinetess import`, render and animate
against the CLI's images, evaluation on both backends, and the GIL released while work runs."""

import json
import struct
import threading
import time
import zlib

import numpy as np
import pytest

import splinetess

RNG = np.random.default_rng(7)


def write_png(path, rgba):
    """A straight RGBA8 PNG of `rgba` (h, w, 4): filter 0 rows, one IDAT."""
    h, w, _ = rgba.shape
    raw = b"".join(b"\x00" + rgba[y].tobytes() for y in range(h))

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    header = struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
                     + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


TRACK_CSV = "id,x,y,t\n" + "".join(
    f"{i % 3},{x:.3f},{y:.3f},{t}\n"
    for t, (i, x, y) in enumerate((i, np.cos(i * 0.7) * i, np.sin(i * 0.4) * 3) for i in range(30))
)

GEOJSON = json.dumps({"type": "FeatureCollection", "features": [
    {"type": "Feature", "properties": {"name": "road"},
     "geometry": {"type": "LineString",
                  "coordinates": [[13.40, 52.52], [13.41, 52.525], [13.42, 52.52], [13.43, 52.53]]}},
]})

GPX = """<?xml version="1.0"?>
<gpx version="1.1" creator="test" xmlns="http://www.topografix.com/GPX/1/1"><trk><name>run</name><trkseg>
<trkpt lat="47.0" lon="8.0"><ele>400</ele><time>2024-05-01T10:00:00Z</time></trkpt>
<trkpt lat="47.001" lon="8.001"><ele>405</ele><time>2024-05-01T10:00:10Z</time></trkpt>
<trkpt lat="47.002" lon="8.0015"><ele>410</ele><time>2024-05-01T10:00:25Z</time></trkpt>
<trkpt lat="47.003" lon="8.003"><ele>408</ele><time>2024-05-01T10:00:40Z</time></trkpt>
</trkseg></trk></gpx>
"""


@pytest.mark.parametrize(
    "name,text,options,flags",
    [
        ("tracks.csv", TRACK_CSV, {}, []),
        ("tracks.csv", TRACK_CSV, {"kind": "natural", "no_times": True, "samples": 5},
         ["--kind", "natural", "--no-times", "--samples", "5"]),
        ("roads.geojson", GEOJSON, {"origin": (52.5, 13.4), "line_width": 3},
         ["--origin", "52.5,13.4", "--line-width", "3"]),
        ("run.gpx", GPX, {"flat": True, "speedup": 10}, ["--2d", "--speedup", "10"]),
        ("run.data", GPX, {"from_": "gpx"}, ["--from", "gpx"]),
    ],
)
def test_load_is_the_cli_import(name, text, options, flags, cli, tmp_path):
    path = tmp_path / name
    path.write_text(text)
    out = tmp_path / "scene.json"
    cli("import", path, "-o", out, *flags)
    scene = splinetess.load(path, **options)
    assert json.loads(scene.to_json()) == json.loads(out.read_text())
    # The imported scene tessellates as the CLI tessellates the file itself.
    npy = tmp_path / "v.npy"
    cli("tessellate", path, "-o", npy, "--backend", "cpu", *flags)
    assert splinetess.tessellate(scene, backend="cpu", derivatives=True).tobytes() == \
        np.load(npy).tobytes()


def gltf_with_camera():
    """A glTF (buffer as a data: URI) with one animated node and an orthographic camera `top`
    looking down from (0, 0, 10)."""
    import base64

    data = struct.pack("<2f", 0, 1) + struct.pack("<6f", 0, 0, 0, 1, 2, 0)
    return json.dumps({
        "asset": {"version": "2.0"},
        "buffers": [{"uri": "data:application/octet-stream;base64,"
                     + base64.b64encode(data).decode(), "byteLength": len(data)}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 8},
                        {"buffer": 0, "byteOffset": 8, "byteLength": 24}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 2, "type": "SCALAR",
                       "min": [0], "max": [1]},
                      {"bufferView": 1, "componentType": 5126, "count": 2, "type": "VEC3"}],
        "nodes": [{"name": "mover"}, {"name": "overhead", "translation": [0, 0, 10], "camera": 0}],
        "cameras": [{"name": "top", "type": "orthographic",
                     "orthographic": {"xmag": 3, "ymag": 2, "znear": 0.1, "zfar": 50}}],
        "animations": [{"channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}],
                        "samplers": [{"input": 0, "output": 1, "interpolation": "LINEAR"}]}],
    })


def test_load_takes_a_gltf_camera(cli, tmp_path):
    path = tmp_path / "cam.gltf"
    path.write_text(gltf_with_camera())
    out = tmp_path / "scene.json"
    cli("import", path, "-o", out, "--camera", "top")
    scene = json.loads(splinetess.load(path, camera="top").to_json())
    assert scene == json.loads(out.read_text())
    assert scene["camera"]["projection"] == "orthographic" and scene["camera"]["height"] == 4
    assert (scene["width"], scene["height"]) == (768, 512)
    assert "camera" not in json.loads(splinetess.load(path).to_json())


def test_load_scene_json(tmp_path):
    scene = splinetess.Scene([splinetess.Curve("bezier", RNG.normal(size=(7, 2)))], width=40,
                             height=30)
    path = tmp_path / "s.json"
    path.write_text(scene.to_json())
    again = splinetess.load(path)
    assert json.loads(again.to_json()) == \
        json.loads(splinetess.Scene.from_json(scene.to_json()).to_json())
    assert (again.width, again.height) == (40, 30)


def test_render_is_the_cli_png(cli, tmp_path):
    curves = [splinetess.Curve("catmull-rom", RNG.normal(size=(6, 2)), ends="extend", width=3,
                               color="#ff8800", label="a"),
              splinetess.Curve("bspline", RNG.normal(size=(6, 2)), fill="#2040ff80")]
    scene = splinetess.Scene(curves, width=160, height=96, title="Python")
    image = splinetess.render(scene)
    assert image.shape == (96, 160, 4) and image.dtype == np.uint8
    assert len(np.unique(image.reshape(-1, 4), axis=0)) > 10
    path = tmp_path / "s.json"
    path.write_text(scene.to_json())
    cli("render", path, "-o", tmp_path / "cli.png")
    write_png(tmp_path / "py.png", image)
    cli("compare", tmp_path / "py.png", tmp_path / "cli.png", "--max-channel-diff", "0",
        "--max-pixels", "0")


def test_animate_frames_and_file(cli, tmp_path):
    c = splinetess.Curve("catmull-rom", [[0, 0], [1, 1], [2, 0], [3, 1]], ends="extend",
                         times=[0, 0.5, 1, 1.5], mover={"shape": "arrow"})
    text = splinetess.Scene([c], width=64, height=48).to_json()
    scene = splinetess.Scene.from_json(text)
    frames = splinetess.animate(scene, fps=10)
    assert frames.shape == (16, 48, 64, 4) and frames.dtype == np.uint8
    assert not np.array_equal(frames[0], frames[-1])  # the mover moved
    gif = tmp_path / "a.gif"
    assert splinetess.animate(scene, fps=10, path=gif) is None
    path = tmp_path / "s.json"
    path.write_text(text)
    cli("animate", path, "-o", tmp_path / "cli.gif", "--fps", "10")
    assert gif.read_bytes() == (tmp_path / "cli.gif").read_bytes()


def test_evaluate_gpu_and_cpu_agree_on_random_curves():
    kinds = ["catmull-rom", "bspline", "natural", "hermite", "linear", "bezier"]
    curves = []
    for i in range(40):
        kind = kinds[i % len(kinds)]
        n = 7 if kind == "bezier" else 6
        kw = {"tangents": RNG.normal(size=(n, 3))} if kind == "hermite" else {}
        if kind in ("catmull-rom", "natural", "linear") and i % 2:
            kw["times"] = np.cumsum(RNG.uniform(0.1, 1, n))
        curves.append(splinetess.Curve(kind, RNG.normal(size=(n, 3)) * 4, **kw))
    scene = splinetess.Scene(curves)
    idx = RNG.integers(0, len(curves), 5000)
    spans = np.array([c.to_ppoly().x[[0, -1]] for c in curves])
    t = RNG.uniform(spans[idx, 0], spans[idx, 1])
    cpu = splinetess.evaluate(scene, t, curve=idx, derivatives=2, backend="cpu")
    gpu = splinetess.evaluate(scene, t, curve=idx, derivatives=2, backend="gpu")
    assert cpu.shape == gpu.shape == (3, 5000, 3)
    for d, tol in enumerate([1e-4, 1e-3, 1e-2]):
        scale = np.abs(cpu[d]).max() + 1
        assert np.abs(cpu[d] - gpu[d]).max() <= tol * scale, d
    # Each query equals its curve evaluated alone (an independent path: the PPoly).
    for i in range(0, 5000, 97):
        p = curves[idx[i]].to_ppoly()
        assert np.allclose(p(t[i]), cpu[0, i], rtol=1e-9, atol=1e-9)
    # The default backend answers too.
    auto = splinetess.evaluate(scene, t, curve=idx)
    assert np.abs(auto - cpu[0]).max() <= 1e-4 * (np.abs(cpu[0]).max() + 1)


@pytest.mark.parametrize("call", ["tessellate-cpu", "tessellate-gpu", "evaluate-cpu"])
def test_the_gil_is_released_while_the_work_runs(call):
    curves = [splinetess.Curve("catmull-rom", RNG.normal(size=(200, 2)), samples=200)
              for _ in range(40)]
    scene = splinetess.Scene(curves)
    t = RNG.uniform(0, 197, 2_000_000)
    idx = RNG.integers(0, 40, len(t))
    work = {
        "tessellate-cpu": lambda: splinetess.tessellate(scene, backend="cpu", derivatives=True),
        "tessellate-gpu": lambda: splinetess.tessellate(scene, backend="gpu", derivatives=True),
        "evaluate-cpu": lambda: splinetess.evaluate(scene, t, curve=idx, backend="cpu"),
    }[call]
    work()  # the GPU opened, the curves planned
    ticks = [0]
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks[0] += 1

    counter = threading.Thread(target=count)
    counter.start()
    time.sleep(0.02)
    before = ticks[0]
    start = time.perf_counter()
    work()
    took = time.perf_counter() - start
    during = ticks[0] - before
    stop.set()
    counter.join()
    # A call that held the GIL would leave the counter no turn until it returned.
    assert took > 0.01, took
    assert during > 1000, (during, took)


def test_one_gpu_per_process():
    name = splinetess.gpu_name()
    assert name and name == splinetess.gpu_name()
