"""The plug-in protocol: the three parts of the pipeline a user's model may replace, and their value types.

- a :class:`GradientMapper` turns an RGB image into a :class:`GradientOutput` (the seed's network 1);
- a :class:`CrossingDetector` turns an RGB image into a list of :class:`Box` (the seed's network 2);
- a :class:`SceneRecognizer` turns an RGB image straight into a :class:`~perception.scene.Scene` or a
  :class:`~perception.decoder.DecodeResult` (a whole replacement of the pipeline).

Images are ``(H, W, 3)`` uint8 RGB arrays (see :func:`perception.images.load_image`). The protocols are
structural (:class:`typing.Protocol`): any object with a matching ``__call__`` fits, no base class needed.

>>> class Fixed:
...     def __call__(self, image):
...         return [Box(10, 10, 40, 40, 0.9)]
>>> isinstance(Fixed(), CrossingDetector)
True
>>> Box.from_array([1, 2, 3, 4]).xyxy
(1.0, 2.0, 3.0, 4.0)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from perception.errors import PerceptionError

if TYPE_CHECKING:
    from perception.decoder import DecodeResult
    from perception.scene import Scene

__all__ = [
    "Box",
    "GradientOutput",
    "GradientMapper",
    "CrossingDetector",
    "RopeMapper",
    "SceneRecognizer",
    "boxes_from_array",
]


@dataclass(frozen=True)
class Box:
    """A crossing box ``(x0, y0, x1, y1)`` in image pixels (x right, y down) and a confidence in [0, 1]."""

    x0: float
    y0: float
    x1: float
    y1: float
    confidence: float = 1.0

    def __post_init__(self) -> None:
        vals = (self.x0, self.y0, self.x1, self.y1, self.confidence)
        if not all(isinstance(v, (int, float, np.floating, np.integer)) and math.isfinite(float(v)) for v in vals):
            raise PerceptionError(f"a box needs finite numbers (x0, y0, x1, y1, confidence), got {vals}")
        for name in ("x0", "y0", "x1", "y1", "confidence"):
            object.__setattr__(self, name, float(getattr(self, name)))
        if self.x1 <= self.x0 or self.y1 <= self.y0:
            raise PerceptionError(f"a box needs x0 < x1 and y0 < y1, got {self.xyxy}")

    @property
    def xyxy(self) -> tuple[float, float, float, float]:
        """The corners ``(x0, y0, x1, y1)``."""
        return (self.x0, self.y0, self.x1, self.y1)

    @property
    def centre(self) -> tuple[float, float]:
        """The centre ``(x, y)``."""
        return (0.5 * (self.x0 + self.x1), 0.5 * (self.y0 + self.y1))

    @classmethod
    def from_array(cls, row: Sequence[float]) -> Box:
        """A box from ``(x0, y0, x1, y1)`` or ``(x0, y0, x1, y1, confidence)``."""
        vals = [float(v) for v in row]
        if len(vals) not in (4, 5):
            raise PerceptionError(f"a box row needs 4 or 5 numbers (x0, y0, x1, y1[, confidence]), got {len(vals)}")
        return cls(*vals)


def boxes_from_array(array: object) -> list[Box]:
    """Boxes from an (n, 4) or (n, 5) array-like of ``x0, y0, x1, y1[, confidence]`` rows (n may be 0)."""
    a = np.asarray(array, dtype=float)
    if a.size == 0:
        return []
    if a.ndim != 2 or a.shape[1] not in (4, 5):
        raise PerceptionError(f"expected boxes of shape (n, 4) or (n, 5) as x0, y0, x1, y1[, conf], got {a.shape}")
    return [Box.from_array(row) for row in a]


@dataclass(frozen=True)
class GradientOutput:
    """What a gradient mapper returns for one image.

    ``gradient``: (H, W, 3) uint8 in the seed's encoding (:mod:`perception.encoding`). ``overlap``: optional
    (H, W) float in [0, 1], where one rope lies over another. ``ends``: optional (H, W) float heatmap in
    [0, 1] of rope ends (probabilities, not logits).
    """

    gradient: np.ndarray
    overlap: np.ndarray | None = None
    ends: np.ndarray | None = None

    def __post_init__(self) -> None:
        g = np.asarray(self.gradient)
        if g.ndim != 3 or g.shape[2] != 3 or g.dtype != np.uint8:
            raise PerceptionError(f"a gradient map must be (H, W, 3) uint8, got shape {g.shape} dtype {g.dtype}")
        for name in ("overlap", "ends"):
            m = getattr(self, name)
            if m is None:
                continue
            m = np.asarray(m, dtype=float)
            if m.shape != g.shape[:2]:
                raise PerceptionError(f"the {name} map has shape {m.shape}, the gradient map {g.shape[:2]}")
            object.__setattr__(self, name, m)
        object.__setattr__(self, "gradient", g)


@runtime_checkable
class GradientMapper(Protocol):
    """Image (H, W, 3) uint8 RGB to the seed's gradient map (and optional overlap and end maps)."""

    def __call__(self, image: np.ndarray) -> GradientOutput: ...


@runtime_checkable
class CrossingDetector(Protocol):
    """Image (H, W, 3) uint8 RGB to the crossing boxes, in any order."""

    def __call__(self, image: np.ndarray) -> list[Box]: ...


@runtime_checkable
class RopeMapper(Protocol):
    """Image (H, W, 3) uint8 RGB to the tracing pipeline's local maps, a
    :class:`~perception.rope_maps.RopeMaps` (rope, direction, overlap and end maps)."""

    def __call__(self, image: np.ndarray) -> Any: ...


@runtime_checkable
class SceneRecognizer(Protocol):
    """Image (H, W, 3) uint8 RGB to a scene: a :class:`Scene`, or a :class:`DecodeResult` with warnings."""

    def __call__(self, image: np.ndarray) -> Scene | DecodeResult: ...
