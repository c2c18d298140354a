"""Bad input is refused with one line (a ValueError, the CLI's message where the CLI has one)."""

import numpy as np
import pytest

import splinetess

GOOD = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [4.0, 0.0]])


def refused(fn, *args, match=None, error=ValueError, **kwargs):
    with pytest.raises(error, match=match) as e:
        fn(*args, **kwargs)
    message = str(e.value)
    assert message and "\n" not in message, repr(message)
    return message


def test_points_of_the_wrong_shape():
    refused(splinetess.Curve, "linear", np.zeros((4, 4)), match=r"points: expected an \(n, 2\)")
    refused(splinetess.Curve, "linear", np.zeros(4), match=r"got shape \(4,\)")
    refused(splinetess.Curve, "linear", [[0, 0], [1]], match="points: not an array of numbers")
    refused(splinetess.Curve, "hermite", GOOD, tangents=np.zeros((4, 5)), match="tangents")


def test_nan_and_infinity_get_the_cli_message():
    bad = GOOD.copy()
    bad[2, 1] = np.nan
    assert refused(splinetess.Curve, "catmull-rom", bad) == "curve 0: point 2 is not finite"
    bad[2, 1] = np.inf
    refused(splinetess.Curve, "catmull-rom", bad, match="point 2 is not finite")
    refused(splinetess.Curve, "linear", GOOD, times=[0, 1, np.nan, 3], match="not finite")
    refused(splinetess.evaluate, splinetess.Curve("linear", GOOD), [0.0, np.nan],
            match=r"t\[1\] is not finite")


def test_object_dtype_and_strings():
    refused(splinetess.Curve, "linear", GOOD.astype(object), match="dtype object")
    refused(splinetess.Curve, "linear", np.array([["a", "b"], ["c", "d"]]), match="dtype <U1")
    refused(splinetess.evaluate, splinetess.Curve("linear", GOOD), np.array([0.5], dtype=object),
            match="dtype object")


def test_non_contiguous_arrays():
    wide = np.zeros((4, 4))
    wide[:, 1] = [0, 1, 2, 3]
    refused(splinetess.Curve, "linear", wide[:, :2], match="not C-contiguous")
    refused(splinetess.Curve, "linear", np.asfortranarray(np.ones((4, 2))), match="C-contiguous")
    t = np.linspace(0, 3, 20)[::2]
    refused(splinetess.evaluate, splinetess.Curve("linear", GOOD), t, match="t: the array is not")
    # The copy numpy makes is accepted.
    splinetess.Curve("linear", np.ascontiguousarray(wide[:, :2]))


def test_kind_fields_and_counts_by_the_cli():
    refused(splinetess.Curve, "catmul-rom", GOOD, match="did you mean `catmull-rom`")
    refused(splinetess.Curve, "catmull-rom", GOOD, tensoin=0.5, match="did you mean `tension`")
    refused(splinetess.Curve, "bezier", GOOD[:3], match="needs at least")
    refused(splinetess.Curve, "linear", GOOD, times=[0, 1, 1, 2], match="times")
    refused(splinetess.Curve, "linear", GOOD, color="#zz0000", match="bad colour")
    refused(splinetess.Scene, [splinetess.Curve("linear", GOOD)], width=0, match="width")
    refused(splinetess.Scene.from_json, '{"curves": [], "widht": 3}', match="did you mean `width`")
    refused(splinetess.Scene.from_json, "[1, 2]", match="must be a JSON object")


def test_calls_refuse_bad_arguments():
    c = splinetess.Curve("linear", GOOD)
    two = splinetess.Scene([c, c])
    refused(splinetess.tessellate, c, backend="tpu", match='backend must be "gpu" or "cpu"')
    refused(splinetess.tessellate, c, backend="cpu", columns="x,q",
            match="unknown column `q`")
    refused(splinetess.tessellate, c, backend="cpu", columns=["x", "x"], match="given twice")
    refused(splinetess.evaluate, two, [0.5], match="pass curve=")
    refused(splinetess.evaluate, two, [0.5, 1.0], curve=[0, 2], match=r"curve\[1\] = 2 names no")
    refused(splinetess.evaluate, two, [0.5, 1.0], curve=[0, -1], match="names no curve")
    refused(splinetess.evaluate, two, [0.5, 1.0], curve=[0], match="one curve index per time")
    refused(splinetess.evaluate, two, [0.5], curve=[0.5], match="integers")
    refused(splinetess.evaluate, c, [0.5], derivatives=3, match="derivatives must be 0, 1 or 2")
    refused(splinetess.evaluate, c, [[0.5]], match="expected a 1-D array")
    with pytest.raises(TypeError):
        splinetess.tessellate("scene.json")


def test_load_errors(tmp_path):
    refused(splinetess.load, tmp_path / "missing.json", match="missing.json")
    scene = tmp_path / "s.json"
    scene.write_text('{"curves": []}')
    refused(splinetess.load, scene, kind="natural", match="import options")
    refused(splinetess.load, scene, from_="shp", match="unknown format `shp`")
    table = tmp_path / "t.csv"
    table.write_text("id,x,y\na,0,0\na,1,1\n")
    refused(splinetess.load, table, speedup=-1, match="--speedup must be a positive number")
    refused(splinetess.load, table, camera="top", match="--camera picks a camera of a glTF file")
