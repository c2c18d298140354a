"""splinetess: spline curves from numpy arrays, tessellated, evaluated and drawn on the GPU.

Every curve kind is one computation, ``f(u) = [1 u u² u³] · B · G``, with ``B`` the kind's basis
matrix and ``G`` a window of control values; the same library as the ``splinetess`` command
line tool does the work, with the GIL released, on one GPU opened per process (the first call
that needs it opens it) or on the CPU's f64 reference.

>>> import numpy as np, splinetess
>>> c = splinetess.Curve("catmull-rom", [[0, 0], [1, 2], [3, 2], [4, 0]], ends="extend",
...                      samples=8)
>>> v = splinetess.tessellate(c, backend="cpu")        # the .npy fields of the CLI
>>> v.dtype.names
('curve', 'vertex', 't', 'x', 'y', 'z')
>>> p = splinetess.evaluate(c, np.linspace(0, 3, 7), backend="cpu")   # (7, 2) float64

Errors are the CLI's one-line messages: bad input raises ``ValueError``, a machine failure
(no GPU adapter, a lost device, a full disk) ``RuntimeError``.
"""

from __future__ import annotations

import io as _io
import json as _json

import numpy as np

from . import _native


def _quiet_mesa() -> None:
    """Mesa's drivers print ``error: XDG_RUNTIME_DIR is invalid or not set`` while probing when
    the variable is unset (headless machines, CI): as the CLI does, a private runtime directory,
    0700 and ours, before the first GPU instance exists."""
    import os
    import stat
    import tempfile

    if "XDG_RUNTIME_DIR" in os.environ:
        return
    path = os.path.join(tempfile.gettempdir(), f"splinetess-runtime-{os.getuid()}")
    try:
        os.mkdir(path, 0o700)
    except FileExistsError:
        pass
    except OSError:
        return
    info = os.lstat(path)
    if stat.S_ISDIR(info.st_mode) and info.st_uid == os.getuid() and info.st_mode & 0o777 == 0o700:
        os.environ["XDG_RUNTIME_DIR"] = path


_quiet_mesa()

__all__ = [
    "COLUMNS",
    "KINDS",
    "Curve",
    "Scene",
    "animate",
    "evaluate",
    "from_scipy",
    "gpu_name",
    "load",
    "render",
    "tessellate",
]

#: The curve kinds, as scene files and ``Curve`` name them.
KINDS = tuple(_native.KINDS)

#: The columns of the vertex files (``tessellate(columns=...)``), in the default order.
COLUMNS = ("curve", "vertex", "t", "x", "y", "z", "dx", "dy", "dz", "ddx", "ddy", "ddz", "s")


def _one_line(e: Exception) -> str:
    text = str(e).strip()
    return text.splitlines()[0] if text else type(e).__name__


def _array(name: str, value, ndim: int, widths=None) -> np.ndarray:
    """``value`` as a C-contiguous float64 array of ``ndim`` dimensions (the last of a width in
    ``widths``). A numpy array must hold numbers and be C-contiguous already (it is read where it
    lies; ``np.ascontiguousarray`` makes a contiguous copy); other array-likes are converted."""
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in "iuf":
            raise ValueError(f"{name}: an array of numbers is needed, not dtype {value.dtype}")
        if not value.flags.c_contiguous:
            raise ValueError(
                f"{name}: the array is not C-contiguous "
                f"(np.ascontiguousarray({name}) makes a contiguous copy)"
            )
        a = value.astype(np.float64, copy=False)
    else:
        try:
            a = np.array(value, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise ValueError(f"{name}: not an array of numbers ({_one_line(e)})") from None
    if a.ndim != ndim or (widths is not None and a.shape[-1] not in widths):
        want = "a 1-D array" if ndim == 1 else " or ".join(f"an (n, {w}) array" for w in widths)
        raise ValueError(f"{name}: expected {want}, got shape {a.shape}")
    return a


def _plain(o):
    if isinstance(o, (np.ndarray, np.generic)):
        return o.tolist()
    if isinstance(o, tuple):
        return list(o)
    raise TypeError(f"a {type(o).__name__} is not a scene-format value")


def _dumps(fields: dict) -> str:
    """Scene-format fields as a JSON object (numpy values as plain numbers and lists)."""
    try:
        return _json.dumps(fields, default=_plain, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise ValueError(_one_line(e)) from None


class Curve:
    """One curve of ``kind`` through ``points``, any ``(n, 2)`` or ``(n, 3)`` array-like of
    numbers.

    ``ends``, ``times`` (one keyframe time per point, strictly increasing), ``tangents``
    (Hermite: one per point), ``samples`` (``samples_per_segment``), ``tolerance`` (adaptive
    sampling, in pixels), ``color`` (``"#rrggbb"`` or floats) and ``width`` (pixels) are the
    scene format's fields of the same names; any other field of a scene file's curve
    (``tension``, ``bias``, ``continuity``, ``tcb``, ``alpha``, ``spacing``, ``mover``,
    ``label``, …) is a keyword argument too; ``nurbs`` takes ``degree``, ``knots`` and
    ``weights``, the knots and weights read as float64 arrays bit for bit (not through JSON
    text). The curve is checked at once, as the CLI checks a scene's curve (``ValueError`` with
    its message).
    """

    __slots__ = ("_data", "_graph")

    def __init__(
        self,
        kind: str,
        points,
        *,
        ends: str | None = None,
        times=None,
        tangents=None,
        samples: int | None = None,
        tolerance: float | None = None,
        color=None,
        width: float | None = None,
        **fields,
    ):
        pts = _array("points", points, 2, (2, 3))
        tan = None if tangents is None else _array("tangents", tangents, 2, (2, 3))
        tim = None if times is None else _array("times", times, 1)
        named = {
            "ends": ends,
            "samples_per_segment": samples,
            "tolerance": tolerance,
            "color": color,
            "width": width,
        }
        fields.update({k: v for k, v in named.items() if v is not None})
        # NURBS knots and weights travel as arrays, bit for bit (not through JSON text).
        knots, weights = (
            None if fields.get(name) is None else _array(name, fields.pop(name), 1)
            for name in ("knots", "weights")
        )
        self._data = _native.curve_new(
            str(kind), pts, tan, tim, _dumps(fields), knots, weights
        )
        # A function y = s(x) from scipy, held as its graph (x, s(x)): evaluate gives s(x).
        self._graph = False

    @classmethod
    def _wrap(cls, data, graph: bool = False) -> "Curve":
        c = cls.__new__(cls)
        c._data = data
        c._graph = graph
        return c

    @property
    def kind(self) -> str:
        """The kind's name."""
        return self._data.kind

    @property
    def points(self) -> np.ndarray:
        """The control points, ``(n, 2)`` or ``(n, 3)`` float64 (a copy)."""
        return self._data.points

    @property
    def dim(self) -> int:
        """Columns ``evaluate`` gives for this curve: 2 or 3, or 1 for a function ``y = s(x)``
        made by ``from_scipy`` (its graph ``(x, s(x))`` is the curve drawn)."""
        return 1 if self._graph else self._data.dim

    def to_json(self) -> str:
        """The curve as a scene file's JSON object."""
        return self._data.to_json()

    def to_ppoly(self):
        """The curve as a ``scipy.interpolate.PPoly`` over its parameter: the time with
        ``times``, else segment index + u. Every segment is a polynomial of degree at most 3, so
        this is exact: scipy's local power basis, ``c[3 − k, i] = a_k / h_iᵏ`` with ``a_k`` the
        power coefficients of ``[1 u u² u³]·B·G_i`` and ``h_i`` the segment's duration. The
        coefficients' last axis has ``dim`` entries (none for a function from ``from_scipy``).
        Lagrange curves (one polynomial of degree n − 1) and rational ``nurbs`` curves (unequal
        weights) are refused."""
        from scipy.interpolate import PPoly

        x, c = _native.ppoly(self._data)
        m = len(x) - 1
        c = np.asarray(c, dtype=np.float64).reshape(4, m, 3)
        c = c[:, :, 1] if self._graph else c[:, :, : self._data.dim]
        return PPoly(np.ascontiguousarray(c), np.asarray(x, dtype=np.float64))

    def __repr__(self) -> str:
        return f"splinetess.Curve({self.kind!r}, {len(self._data.points)} points)"


class Scene:
    """A scene: ``curves`` (a ``Curve`` or a sequence of them) and the scene format's other
    fields: ``width``, ``height`` (pixels), ``view`` (``((xmin, ymin), (xmax, ymax))``, default:
    fitted to the curves), ``background``, ``camera``, ``msaa``, ``antialias``, ``title``.
    Validated at once, as the CLI validates a scene file."""

    __slots__ = ("_data", "_graphs")

    def __init__(
        self,
        curves,
        *,
        width: int | None = None,
        height: int | None = None,
        view=None,
        background=None,
        **fields,
    ):
        curves = [curves] if isinstance(curves, Curve) else list(curves)
        for i, c in enumerate(curves):
            if not isinstance(c, Curve):
                raise TypeError(f"curves[{i}] is a {type(c).__name__}, not a splinetess.Curve")
        if view is not None and not isinstance(view, dict):
            (x0, y0), (x1, y1) = view
            view = {"min": [x0, y0], "max": [x1, y1]}
        named = {"width": width, "height": height, "view": view, "background": background}
        fields.update({k: v for k, v in named.items() if v is not None})
        self._data = _native.scene_new([c._data for c in curves], _dumps(fields))
        self._graphs = [c._graph for c in curves]

    @classmethod
    def _wrap(cls, data, graphs=None) -> "Scene":
        s = cls.__new__(cls)
        s._data = data
        s._graphs = graphs if graphs is not None else [False] * len(data)
        return s

    @classmethod
    def from_tracks(
        cls,
        ids,
        points,
        times=None,
        kind: str = "catmull-rom",
        *,
        width: int | None = None,
        height: int | None = None,
        view=None,
        background=None,
        title: str | None = None,
        ends: str | None = None,
        samples: int | None = None,
        tolerance: float | None = None,
        color=None,
        **fields,
    ) -> "Scene":
        """The scene of a table of points, one row per point: a curve of ``kind`` through each
        run of consecutive rows with the same ``ids`` value (sort a frame by id first where a
        track's rows are apart), at its ``times`` when given. ``points`` is ``(n, 2)`` or
        ``(n, 3)``; ``ids`` and ``times`` have n entries. Every curve gets ``ends``,
        ``samples``, ``tolerance``, ``color`` and the curve fields in ``fields`` (``alpha``,
        ``width`` of the stroke as ``line_width``, …); ``width``, ``height``, ``view``,
        ``background`` and ``title`` are the scene's. Built in one call (no ``Curve`` object
        per track), for frames of many tracks."""
        pts = _array("points", points, 2, (2, 3))
        ids = np.asarray(ids)
        if ids.ndim != 1 or len(ids) != len(pts):
            raise ValueError(
                f"ids: expected one id per point ({len(pts)}), got shape {ids.shape}"
            )
        tim = None if times is None else _array("times", times, 1)
        change = np.flatnonzero(ids[1:] != ids[:-1]) + 1
        starts = np.concatenate([[0], change, [len(ids)]]).astype(np.int64)
        if len(ids) == 0:
            starts = np.zeros(1, dtype=np.int64)
        if "line_width" in fields:
            fields["width"] = fields.pop("line_width")
        named = {"ends": ends, "samples_per_segment": samples, "tolerance": tolerance,
                 "color": color}
        fields.update({k: v for k, v in named.items() if v is not None})
        if view is not None and not isinstance(view, dict):
            (x0, y0), (x1, y1) = view
            view = {"min": [x0, y0], "max": [x1, y1]}
        scene = {"width": width, "height": height, "view": view, "background": background,
                 "title": title}
        scene = {k: v for k, v in scene.items() if v is not None}
        data = _native.scene_from_tracks(str(kind), pts, starts, tim, _dumps(fields),
                                         _dumps(scene))
        return cls._wrap(data)

    @classmethod
    def from_json(cls, text: str) -> "Scene":
        """The scene of a scene JSON text (the CLI's format and messages)."""
        return cls._wrap(_native.scene_from_json(text))

    def to_json(self) -> str:
        """The scene as JSON, as ``splinetess import`` writes it."""
        return self._data.to_json()

    @property
    def curves(self) -> list:
        """The curves (new ``Curve`` objects each time)."""
        return [Curve._wrap(d, g) for d, g in zip(self._data.curves(), self._graphs)]

    @property
    def width(self) -> int:
        """Image width in pixels."""
        return self._data.width

    @property
    def height(self) -> int:
        """Image height in pixels."""
        return self._data.height

    @property
    def view(self):
        """The view rectangle ``((xmin, ymin), (xmax, ymax))``, fitted when the scene gives
        none."""
        return self._data.view

    def __len__(self) -> int:
        return len(self._data)

    def __repr__(self) -> str:
        return f"splinetess.Scene({len(self)} curves, {self.width}×{self.height})"


def _scene_of(obj) -> Scene:
    if isinstance(obj, Scene):
        return obj
    if isinstance(obj, Curve):
        return Scene([obj])
    if isinstance(obj, (list, tuple)):
        return Scene(obj)
    raise TypeError(f"expected a Scene, a Curve or a list of Curves, not a {type(obj).__name__}")


def load(path, **options) -> Scene:
    """The scene of the file ``path``: a scene JSON, or a file ``splinetess import`` reads
    (``.gpx``, ``.gltf``/``.glb``, ``.csv``, ``.geojson``; or name the format with
    ``from_="csv"``). ``options`` are the CLI's import flags: ``kind``, ``alpha``, ``samples``,
    ``line_width``, ``origin=(lat, lon)``, ``flat`` (``--2d``), ``speedup``, ``no_times``,
    ``no_mover``, ``no_waypoints``, ``id``, ``x``, ``y``, ``z``, ``t`` (table columns), ``geo``,
    ``camera`` (a glTF camera's name).
    """
    import os

    return Scene._wrap(_native.load(os.fspath(path), **options))


def tessellate(scene_or_curves, backend: str = "gpu", columns=None, derivatives: bool = False):
    """The vertices of every curve as a numpy structured array: the records of the ``.npy``
    file that ``splinetess tessellate -o v.npy --backend BACKEND --columns COLUMNS`` writes, with
    its dtype (``curve``, ``vertex`` ``<u4``; ``x``, ``y``, ``z`` ``<f8``; the rest ``<f4``), byte
    for byte. ``columns``: names (a list or ``"x,y,s"``) from ``COLUMNS``; default
    ``curve, vertex, t, x, y, z``, or all 13 with ``derivatives=True``. ``backend``: ``"gpu"``
    (the compute shader) or ``"cpu"`` (the f64 reference). The records are written straight
    into the array's memory."""
    s = _scene_of(scene_or_curves)
    if columns is not None and not isinstance(columns, str):
        columns = ",".join(columns)
    header, body = _native.tessellate(s._data, backend, columns, bool(derivatives))
    f = _io.BytesIO(header)
    np.lib.format.read_magic(f)
    _, _, dtype = np.lib.format.read_array_header_1_0(f)
    return body.view(dtype)


def evaluate(curves, t, curve=None, derivatives: int = 0, backend: str | None = None):
    """Positions (and derivatives) at parameters ``t``: one curve at every ``t``, or, with
    ``curve`` an integer array as long as ``t``, query ``i`` on ``curves[curve[i]]``.

    ``t`` is the curve's parameter as ``tessellate``'s ``t`` column: the time with ``times``,
    else segment index + u (for arc-length spacing, the mover's rule of ``splinetess animate``:
    constant speed over the curve's time span). Outside the span a curve holds still at its end.
    Returns ``(len(t), dim)`` float64, or with ``derivatives=k`` (1 or 2) a
    ``(k + 1, len(t), dim)`` array: position, velocity, acceleration (with respect to time with
    ``times``, else to u). ``backend``: ``"gpu"`` (the batched kernel animation uses, in f32),
    ``"cpu"`` (f64 on every thread), or ``None``: the GPU where one opens, else the CPU. Pass a
    ``Scene`` to evaluate the same curves again without planning them again."""
    s = _scene_of(curves)
    tt = _array("t", t, 1)
    idx = None
    if curve is not None:
        if isinstance(curve, np.ndarray):
            if curve.dtype.kind not in "iu":
                raise ValueError(f"curve: an array of integers is needed, not dtype {curve.dtype}")
            if not curve.flags.c_contiguous:
                raise ValueError(
                    "curve: the array is not C-contiguous "
                    "(np.ascontiguousarray(curve) makes a contiguous copy)"
                )
            idx = curve
        else:
            try:
                idx = np.array(curve)
            except (TypeError, ValueError) as e:
                raise ValueError(f"curve: not an array of integers ({_one_line(e)})") from None
            if idx.dtype.kind not in "iu":
                raise ValueError(f"curve: an array of integers is needed, not dtype {idx.dtype}")
        if idx.ndim != 1:
            raise ValueError(f"curve: expected a 1-D array, got shape {idx.shape}")
        if idx.dtype.kind == "u" and idx.size and idx.max() > np.iinfo(np.int64).max:
            raise ValueError("curve: an index beyond 2⁶³ names no curve")
        idx = idx.astype(np.int64, copy=False)
    out = _native.evaluate(s._data, tt, idx, int(derivatives), backend)
    dims = s._data.dims
    if curve is None:
        graphs, dims = s._graphs[:1], dims[:1]
    else:
        graphs = s._graphs
    if graphs and all(graphs):
        out = out[:, :, 1:2]
    else:
        out = out[:, :, : max(dims, default=2)]
    out = np.ascontiguousarray(out)
    return out[0] if derivatives == 0 else out


def render(scene):
    """The scene's image as ``(height, width, 4)`` uint8, straight-alpha RGBA: the pixels of the
    PNG ``splinetess render`` writes (title and legend included). Needs a GPU adapter (lavapipe
    will do)."""
    return _native.render(_scene_of(scene)._data)


def animate(scene, fps: int = 30, duration: float | None = None, path=None):
    """The animation of the scene's movers (curves with a ``mover``) at ``fps`` frames per
    second over ``duration`` seconds (default: to the last key). With ``path`` (``.gif`` or
    ``.png``) it is written as ``splinetess animate -o PATH`` writes it and ``None`` is
    returned; without, the frames come back as ``(frames, height, width, 4)`` uint8."""
    import os

    p = None if path is None else os.fspath(path)
    return _native.animate(_scene_of(scene)._data, int(fps), duration, p)


def gpu_name() -> str:
    """The adapter this process's GPU runs on (opening it: ``RuntimeError`` without one)."""
    return _native.gpu_name()


from ._scipy import from_scipy  # noqa: E402  (needs Curve)
