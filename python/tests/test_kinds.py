"""Every kind tessellated by the package equals the CLI's vertex file of the same scene, byte for
byte, on both backends; and the scene survives JSON both ways."""

import json

import numpy as np
import pytest

import splinetess

RNG = np.random.default_rng(27)


def pts(n, d=2, scale=10.0):
    return RNG.uniform(-scale, scale, size=(n, d))


def curves_of(kind):
    """A few curves of `kind`: 2-D and 3-D, default and explicit sampling, its ends and fields."""
    C = splinetess.Curve
    if kind == "linear":
        return [C(kind, pts(5)), C(kind, pts(4, 3), ends="closed", samples=3),
                C(kind, pts(4), times=[0, 0.5, 2, 2.5], samples=5)]
    if kind == "quadratic":
        return [C(kind, pts(5)), C(kind, pts(6, 3), ends="closed", samples=7)]
    if kind == "quadratic-derivatives":
        return [C(kind, pts(6)), C(kind, pts(9, 3), samples=4)]
    if kind == "hermite":
        return [C(kind, pts(4), tangents=pts(4)),
                C(kind, pts(3, 3), tangents=pts(3, 3), times=[0, 1, 3], samples=6)]
    if kind == "cardinal":
        return [C(kind, pts(6), tension=0.3, bias=0.2, ends="extend"),
                C(kind, pts(5, 3), tension=-0.2, alpha=0.5, samples=9)]
    if kind == "catmull-rom":
        return [C(kind, pts(6), ends="extend", alpha=0.5),
                C(kind, pts(5), ends="closed", samples=8, spacing="arc-length"),
                C(kind, pts(4, 3), ends="extend", times=[0, 1, 1.5, 4], samples=5)]
    if kind == "kochanek-bartels":
        return [C(kind, pts(6), tension=0.1, bias=-0.3, continuity=0.4, ends="extend"),
                C(kind, pts(5), tcb=RNG.uniform(-0.5, 0.5, (5, 3)), samples=6)]
    if kind == "bezier":
        return [C(kind, pts(7)), C(kind, pts(6, 3), ends="closed", samples=10)]
    if kind == "bspline":
        return [C(kind, pts(6)), C(kind, pts(5, 3), ends="extend", samples=4)]
    if kind == "natural":
        return [C(kind, pts(5)), C(kind, pts(4), ends="clamped", start_tangent=[1, 0],
                                   end_tangent=[0, 2], samples=6),
                C(kind, pts(5, 3), ends="closed", times=[0, 1, 2, 4, 5, 6])]
    if kind == "lagrange":
        return [C(kind, pts(5), samples=8), C(kind, pts(7, 3), samples=6)]
    if kind == "nurbs":
        return [C(kind, pts(6)),
                C(kind, pts(5, 3), degree=2, knots=[0, 0, 0, 1, 2, 3, 3, 3],
                  weights=[1, 0.5, 2, 1, 0.7], samples=6)]
    raise AssertionError(f"no curves for {kind}")


def test_every_kind_has_curves_here():
    for kind in splinetess.KINDS:
        assert curves_of(kind), kind


@pytest.mark.parametrize("backend", ["cpu", "gpu"])
@pytest.mark.parametrize("kind", splinetess.KINDS)
def test_kind_equals_the_cli_vertex_file(kind, backend, cli, tmp_path):
    # The scene as the CLI reads it: its JSON text parsed (the parser's last bit may differ from
    # the numbers in memory, see docs/command-line.md, Scene files).
    text = splinetess.Scene(curves_of(kind), width=300, height=200).to_json()
    scene = splinetess.Scene.from_json(text)
    path = tmp_path / "scene.json"
    path.write_text(text)
    out = tmp_path / "v.npy"
    cli("tessellate", path, "-o", out, "--backend", backend)
    expected = np.load(out)
    got = splinetess.tessellate(scene, backend=backend, derivatives=True)
    assert got.dtype == expected.dtype
    assert got.shape == expected.shape and len(got) > 0
    assert got.tobytes() == expected.tobytes()
    # A subset of columns in another order, as --columns writes it.
    cli("tessellate", path, "-o", out, "--backend", backend, "--columns", "s,x,curve,ddy")
    expected = np.load(out)
    got = splinetess.tessellate(scene, backend=backend, columns=["s", "x", "curve", "ddy"])
    assert got.dtype.names == ("s", "x", "curve", "ddy")
    assert got.tobytes() == expected.tobytes()


def test_default_columns_are_the_positions(cli, tmp_path):
    scene = splinetess.Scene(curves_of("catmull-rom"))
    v = splinetess.tessellate(scene, backend="cpu")
    assert v.dtype.names == splinetess.COLUMNS[:6]
    assert v.dtype["x"] == np.dtype("<f8") and v.dtype["curve"] == np.dtype("<u4")
    assert v.dtype["t"] == np.dtype("<f4")
    full = splinetess.tessellate(scene, backend="cpu", derivatives=True)
    assert full.dtype.names == splinetess.COLUMNS
    for name in v.dtype.names:
        assert np.array_equal(v[name], full[name])
    # Curve numbers run in scene order, vertices from 0 within each curve.
    assert list(np.unique(v["curve"])) == [0, 1, 2]
    assert all(v["vertex"][v["curve"] == c][0] == 0 for c in range(3))


def test_scene_json_round_trip_and_curves():
    scene = splinetess.Scene(curves_of("natural") + curves_of("hermite"), width=64, height=32,
                             title="t", background="#102030")
    again = splinetess.Scene.from_json(scene.to_json())
    assert json.loads(splinetess.Scene.from_json(again.to_json()).to_json()) == \
        json.loads(again.to_json())
    assert (again.width, again.height, len(again)) == (64, 32, 5)
    kinds = [c.kind for c in again.curves]
    assert kinds == ["natural"] * 3 + ["hermite"] * 2
    assert np.allclose(again.curves[1].points, scene.curves[1].points, rtol=1e-15, atol=0)
    assert again.curves[2].dim == 3
    rebuilt = splinetess.Scene(again.curves, width=64, height=32, title="t",
                               background="#102030")
    assert json.loads(rebuilt.to_json()) == json.loads(again.to_json())
