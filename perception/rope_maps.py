"""Local rope maps: what the tracing pipeline's network predicts and its decoder reads.

The seed's gradient map asks a network for a global quantity (the position along the rope, from the head
to the tail), which a compact convolutional network learns poorly from little data. The four maps here are
all *local*, so a small network with a small receptive field can learn them, and the global structure is
recovered by tracing (:mod:`perception.tracer`):

- ``rope`` (H, W): probability that the pixel shows rope;
- ``direction`` (H, W, 2): ``(cos 2φ, sin 2φ)`` of the *top* rope at the pixel, φ its image angle (x right,
  y down). Doubling the angle makes the map ignore which way the rope runs. Where two passages cross, the
  map follows the upper one, so it says both where the rope goes and which passage is over;
- ``overlap`` (H, W): probability that two passages overlap at the pixel (the seed's overlap map);
- ``ends`` (H, W): probability of a disc around an in-view rope end.

:func:`direction_map` and :func:`overlap_map` render the true maps of a :class:`~perception.scene.Scene`;
:meth:`RopeMaps.from_truth` makes all four from a synthetic sample.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from perception.errors import PerceptionError
from perception.scene import Scene, arc_lengths

__all__ = ["RopeMaps", "direction_map", "overlap_map", "doubled_angle", "draw_rope", "flip_direction"]


def flip_direction(
    direction: np.ndarray, *, horizontal: bool = False, vertical: bool = False, transpose: bool = False
) -> np.ndarray:
    """The direction map ``(..., 2)`` = (cos 2φ, sin 2φ) of an image flipped or transposed (the map's pixels
    must be moved the same way separately). A flip negates φ (so sin 2φ); a transpose sends φ to 90° - φ."""
    d = np.array(direction, dtype=np.float32, copy=True)
    if horizontal != vertical:
        d[..., 1] *= -1
    if transpose:
        d[..., 0] *= -1
    return d


def doubled_angle(tangent: np.ndarray) -> np.ndarray:
    """``(cos 2φ, sin 2φ)`` of tangents ``(..., 2)`` (any length but zero): the same for ``t`` and ``-t``."""
    t = np.asarray(tangent, dtype=np.float64)
    n = np.hypot(t[..., 0], t[..., 1])
    c, s = t[..., 0] / n, t[..., 1] / n
    return np.stack([c * c - s * s, 2.0 * c * s], axis=-1)


def draw_rope(canvas: np.ndarray, points: np.ndarray, width: float) -> None:
    """Draw a polyline (n, 2) px into an (H, W, 3) float canvas as ``(cos 2φ, sin 2φ, 1)``, ``width`` px wide."""
    import cv2

    thick = max(1, int(round(width)))
    d = np.diff(points, axis=0)
    keep = np.flatnonzero(np.any(d != 0, axis=1))
    values = doubled_angle(d[keep])
    ends = np.round(points * 8).astype(np.int64)  # cv2 draws with 3 fractional bits (shift=3)
    for k, (c, s) in zip(keep.tolist(), values.tolist()):
        cv2.line(canvas, tuple(ends[k]), tuple(ends[k + 1]), (c, s, 1.0), thick, lineType=cv2.LINE_8, shift=3)


def direction_map(scene: Scene, shape: tuple[int, int] | None = None) -> np.ndarray:
    """The true direction map (H, W, 3) float32 of ``scene``: ``cos 2φ``, ``sin 2φ`` and a 0/1 channel that
    says where a rope was drawn. Ropes are drawn with their widths; at each crossing the over passage
    (``1.5`` rope widths either side of the crossing) is drawn again on top."""
    h, w = shape if shape is not None else (scene.image_size[1], scene.image_size[0])
    canvas = np.zeros((h, w, 3), np.float32)
    for rope in scene.ropes:
        draw_rope(canvas, np.asarray(rope.polyline, float), rope.width)
    for c in scene.crossings.values():
        rope = scene.ropes[c.over.strand]
        reach = 1.5 * max(rope.width, scene.ropes[c.under.strand].width)
        draw_rope(canvas, _piece(np.asarray(rope.polyline, float), c.over.arc_length, reach), rope.width)
    return canvas


def _piece(points: np.ndarray, at: float, reach: float, n: int = 13) -> np.ndarray:
    """The polyline between arc lengths ``at - reach`` and ``at + reach``, as ``n`` points."""
    cum = arc_lengths(points)
    t = np.linspace(max(0.0, at - reach), min(cum[-1], at + reach), n)
    return np.stack([np.interp(t, cum, points[:, 0]), np.interp(t, cum, points[:, 1])], axis=1)


def overlap_map(scene: Scene, shape: tuple[int, int] | None = None) -> np.ndarray:
    """The true overlap map (H, W) float32 0/1 of ``scene``: where the two passages of a crossing, drawn
    with their widths, cover each other."""
    h, w = shape if shape is not None else (scene.image_size[1], scene.image_size[0])
    out = np.zeros((h, w), np.float32)
    for c in scene.crossings.values():
        planes = []
        for q in (c.over, c.under):
            rope = scene.ropes[q.strand]
            canvas = np.zeros((h, w, 3), np.float32)
            draw_rope(canvas, _piece(np.asarray(rope.polyline, float), q.arc_length, 2.0 * rope.width), rope.width)
            planes.append(canvas[..., 2] > 0)
        out[planes[0] & planes[1]] = 1.0
    return out


@dataclass(frozen=True)
class RopeMaps:
    """The four local maps of one image (see the module docstring), float arrays at the image's size."""

    rope: np.ndarray
    direction: np.ndarray
    overlap: np.ndarray
    ends: np.ndarray

    def __post_init__(self) -> None:
        shape = np.shape(self.rope)
        if len(shape) != 2:
            raise PerceptionError(f"the rope map must be (H, W), got shape {shape}")
        if np.shape(self.direction) != shape + (2,):
            raise PerceptionError(
                f"the direction map must be (H, W, 2) = {shape + (2,)}, got {np.shape(self.direction)}"
            )
        for name in ("overlap", "ends"):
            if np.shape(getattr(self, name)) != shape:
                raise PerceptionError(f"the {name} map must be (H, W) = {shape}, got {np.shape(getattr(self, name))}")

    @property
    def shape(self) -> tuple[int, int]:
        """(H, W)."""
        return tuple(np.shape(self.rope))  # type: ignore[return-value]

    @classmethod
    def from_truth(cls, scene: Scene, mask: np.ndarray, overlap: np.ndarray, ends: np.ndarray) -> RopeMaps:
        """The true maps of a synthetic sample: its scene, instance mask (visible rope > 0), overlap and end
        maps (uint8 0/255 or floats in [0, 1])."""
        m = np.asarray(mask) > 0
        d = direction_map(scene, m.shape)
        direction = np.where(m[..., None], d[..., :2], 0.0).astype(np.float32)

        def unit(a: np.ndarray) -> np.ndarray:
            a = np.asarray(a, dtype=np.float32)
            return a / 255.0 if a.max(initial=0) > 1 else a

        return cls(m.astype(np.float32), direction, unit(overlap), unit(ends))

    def flipped(self, *, horizontal: bool = False, vertical: bool = False) -> RopeMaps:
        """The maps of the image flipped left-right and/or upside down: every map's pixels moved, and the
        direction map turned with them (:func:`flip_direction`). Flipping twice gives the maps back."""

        def move(a: np.ndarray) -> np.ndarray:
            a = a[:, ::-1] if horizontal else a
            return np.ascontiguousarray(a[::-1] if vertical else a)

        direction = flip_direction(self.direction, horizontal=horizontal, vertical=vertical)
        return RopeMaps(move(self.rope), move(direction), move(self.overlap), move(self.ends))

    @classmethod
    def mean(cls, maps: Sequence[RopeMaps]) -> RopeMaps:
        """The pixel-wise mean of maps of one image (the probabilities and the direction vectors averaged; a
        direction the maps disagree on comes out short, as an uncertain one should)."""
        if not maps:
            raise PerceptionError("the mean of no rope maps is undefined")
        shapes = {m.shape for m in maps}
        if len(shapes) > 1:
            raise PerceptionError(f"rope maps of different shapes cannot be averaged: {sorted(shapes)}")

        def avg(name: str) -> np.ndarray:
            return np.mean([np.asarray(getattr(m, name), dtype=np.float32) for m in maps], axis=0)

        return cls(avg("rope"), avg("direction"), avg("overlap"), avg("ends"))

    def picture(self) -> np.ndarray:
        """An (H, W, 3) uint8 RGB view: hue is the rope's direction (φ mod 180°), brightness the rope
        probability, overlaps white and rope ends yellow; the background is black."""
        import cv2

        d = np.asarray(self.direction, dtype=np.float32)
        hue = (np.degrees(np.arctan2(d[..., 1], d[..., 0])) % 360.0) / 2.0  # OpenCV hue runs 0..180
        value = np.clip(np.asarray(self.rope, np.float32), 0, 1) * 255.0
        hsv = np.dstack([hue, np.full_like(hue, 220.0), value]).astype(np.uint8)
        rgb = cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)
        rgb[np.asarray(self.overlap) > 0.5] = (255, 255, 255)
        rgb[np.asarray(self.ends) > 0.5] = (255, 220, 0)
        return rgb
