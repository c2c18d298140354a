# Type stubs of the splinetess Python package (see __init__.py for the documentation).
from os import PathLike
from typing import Any, Literal, Sequence, overload

import numpy as np
import numpy.typing as npt

__all__ = [
    "COLUMNS", "KINDS", "Curve", "Scene", "animate", "evaluate", "from_scipy", "gpu_name",
    "load", "render", "tessellate",
]

KINDS: tuple[str, ...]
COLUMNS: tuple[str, ...]

Backend = Literal["gpu", "cpu"]
ArrayLike = npt.ArrayLike
Color = str | Sequence[float]
View = tuple[tuple[float, float], tuple[float, float]]

class Curve:
    def __init__(
        self,
        kind: str,
        points: ArrayLike,
        *,
        ends: Literal["open", "extend", "closed", "natural", "clamped"] | None = ...,
        times: ArrayLike | None = ...,
        tangents: ArrayLike | None = ...,
        samples: int | None = ...,
        tolerance: float | None = ...,
        color: Color | None = ...,
        width: float | None = ...,
        **fields: Any,
    ) -> None: ...
    @property
    def kind(self) -> str: ...
    @property
    def points(self) -> npt.NDArray[np.float64]: ...
    @property
    def dim(self) -> int: ...
    def to_json(self) -> str: ...
    def to_ppoly(self) -> Any: ...  # scipy.interpolate.PPoly

class Scene:
    def __init__(
        self,
        curves: Curve | Sequence[Curve],
        *,
        width: int | None = ...,
        height: int | None = ...,
        view: View | dict[str, Sequence[float]] | None = ...,
        background: Color | None = ...,
        **fields: Any,
    ) -> None: ...
    @classmethod
    def from_json(cls, text: str) -> Scene: ...
    @classmethod
    def from_tracks(
        cls,
        ids: ArrayLike,
        points: ArrayLike,
        times: ArrayLike | None = ...,
        kind: str = ...,
        *,
        width: int | None = ...,
        height: int | None = ...,
        view: View | None = ...,
        background: Color | None = ...,
        title: str | None = ...,
        ends: str | None = ...,
        samples: int | None = ...,
        tolerance: float | None = ...,
        color: Color | None = ...,
        **fields: Any,
    ) -> Scene: ...
    def to_json(self) -> str: ...
    @property
    def curves(self) -> list[Curve]: ...
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def view(self) -> View: ...
    def __len__(self) -> int: ...

Scenelike = Scene | Curve | Sequence[Curve]

def load(
    path: str | PathLike[str],
    *,
    from_: Literal["gpx", "gltf", "csv", "geojson"] | None = ...,
    kind: str | None = ...,
    alpha: float | None = ...,
    samples: int | None = ...,
    line_width: float | None = ...,
    origin: tuple[float, float] | None = ...,
    flat: bool = ...,
    speedup: float | None = ...,
    no_times: bool = ...,
    no_mover: bool = ...,
    no_waypoints: bool = ...,
    id: str | None = ...,
    x: str | None = ...,
    y: str | None = ...,
    z: str | None = ...,
    t: str | None = ...,
    geo: bool = ...,
    camera: str | None = ...,
) -> Scene: ...
def tessellate(
    scene_or_curves: Scenelike,
    backend: Backend = ...,
    columns: str | Sequence[str] | None = ...,
    derivatives: bool = ...,
) -> np.ndarray: ...
@overload
def evaluate(
    curves: Scenelike,
    t: ArrayLike,
    curve: ArrayLike | None = ...,
    derivatives: Literal[0] = ...,
    backend: Backend | None = ...,
) -> npt.NDArray[np.float64]: ...
@overload
def evaluate(
    curves: Scenelike,
    t: ArrayLike,
    curve: ArrayLike | None = ...,
    derivatives: int = ...,
    backend: Backend | None = ...,
) -> npt.NDArray[np.float64]: ...
def render(scene: Scenelike) -> npt.NDArray[np.uint8]: ...
@overload
def animate(
    scene: Scenelike, fps: int = ..., duration: float | None = ..., path: None = ...
) -> npt.NDArray[np.uint8]: ...
@overload
def animate(
    scene: Scenelike, fps: int = ..., duration: float | None = ..., *,
    path: str | PathLike[str],
) -> None: ...
def from_scipy(spline: Any, **fields: Any) -> Curve: ...
def gpu_name() -> str: ...
