"""A small painter of ground-truth gradient maps for the decoder tests (no dependence on perception.synth).

Ropes are (n, 3) polylines ``(x, y, height)`` in pixels; each segment is drawn as a thick line in the seed's
colour for its arc-length fraction, all segments of all ropes in painter's order by height, so the upper
passage at a crossing hides the lower one. :func:`paint` returns the gradient map, the mask, the true
:class:`~perception.scene.Scene` and the crossing boxes.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from perception.encoding import BACKGROUND, canonical_order, colours
from perception.protocols import Box
from perception.scene import IMAGE_SIZE, Scene, arc_lengths

__all__ = ["Painted", "paint", "resample", "random_rope", "random_painted", "loop_rope", "two_ropes", "well_posed"]


@dataclass(frozen=True)
class Painted:
    """A painted scene: gradient map (H, W, 3) uint8, mask (H, W) int (rope + 1), the true scene, its boxes,
    a stand-in photograph (grey ropes on a dark table) and an end map (H, W) uint8 (discs of 255 at in-view ends)."""

    gradient: np.ndarray
    mask: np.ndarray
    scene: Scene
    boxes: list[Box]
    image: np.ndarray
    ends: np.ndarray


def resample(points: np.ndarray, step: float = 2.0) -> np.ndarray:
    """The polyline resampled every ``step`` pixels of 2D arc length (z interpolated too)."""
    p = np.asarray(points, dtype=float)
    cum = arc_lengths(p)
    t = np.linspace(0.0, cum[-1], max(2, int(cum[-1] / step) + 1))
    return np.stack([np.interp(t, cum, p[:, k]) for k in range(p.shape[1])], axis=1)


def paint(ropes: list[np.ndarray], *, width: int = 10, size: tuple[int, int] = IMAGE_SIZE) -> Painted:
    """Paint ropes (polylines (x, y, height), any orientation) in the seed's encoding; see the module docstring."""
    w, h = size
    ropes = [resample(p) for p in ropes]
    ordered = canonical_order([p[:, :2] for p in ropes])
    # keep the heights with the orientation canonical_order chose
    full = []
    for q in ordered:
        for p in ropes:
            if np.array_equal(p[:, :2], q):
                full.append(p)
                break
            if np.array_equal(p[::-1, :2], q):
                full.append(p[::-1].copy())
                break
    n = len(full)
    segments = []
    colour_of: dict[int, list[tuple[int, int, int]]] = {}
    for r, p in enumerate(full):
        cum = arc_lengths(p)
        mid = 0.5 * (cum[1:] + cum[:-1]) / cum[-1]
        cols = np.rint(colours(mid, rope=r, n_ropes=n)).astype(int)
        colour_of[r] = [tuple(int(c) for c in col) for col in cols]
        for k in range(len(p) - 1):
            segments.append((0.5 * (p[k, 2] + p[k + 1, 2]), r, p[k, :2], p[k + 1, :2], tuple(int(c) for c in cols[k])))
    segments.sort(key=lambda t: t[0])
    gradient = np.empty((h, w, 3), np.uint8)
    gradient[:] = BACKGROUND
    mask = np.zeros((h, w), np.int32)
    for _, r, a, b, col in segments:
        pa = (int(round(a[0])), int(round(a[1])))
        pb = (int(round(b[0])), int(round(b[1])))
        cv2.line(gradient, pa, pb, col, width, lineType=cv2.LINE_8)
        cv2.line(mask, pa, pb, r + 1, width, lineType=cv2.LINE_8)
    scene = Scene.from_polylines(full, widths=[float(width)] * n, image_size=size)
    # a fast-varying height can let a segment near a crossing cover the over passage: redraw each over
    # passage near its crossing on top, so the picture agrees with the diagram
    for c in scene.crossings.values():
        p = full[c.over.strand]
        cum = arc_lengths(p)
        near = np.nonzero(np.abs(0.5 * (cum[1:] + cum[:-1]) - c.over.arc_length) < 2.0 * width)[0]
        for k in near:
            r, a, b, col = c.over.strand, p[k, :2], p[k + 1, :2], colour_of[c.over.strand][k]
            pa = (int(round(a[0])), int(round(a[1])))
            pb = (int(round(b[0])), int(round(b[1])))
            cv2.line(gradient, pa, pb, col, width, lineType=cv2.LINE_8)
            cv2.line(mask, pa, pb, r + 1, width, lineType=cv2.LINE_8)
    boxes = [Box(*c.box, confidence=1.0) for c in sorted(scene.crossings.values(), key=lambda c: c.label)]
    image = np.where(mask[..., None] > 0, np.uint8(200), np.uint8(60)).repeat(3, axis=2)
    ends = np.zeros((h, w), np.uint8)
    for p in full:
        for q in (p[0], p[-1]):
            if 0 <= q[0] < w and 0 <= q[1] < h:
                cv2.circle(ends, (int(round(q[0])), int(round(q[1]))), 6, 255, -1)
    return Painted(gradient, mask, scene, boxes, image, ends)


def random_rope(
    rng: np.random.Generator, *, n_points: int = 6, size: tuple[int, int] = IMAGE_SIZE, out_of_view: bool = False
) -> np.ndarray:
    """A smooth random rope: a Catmull-Rom curve through random points, its height a random wave.

    Inside the image, or with ``out_of_view`` from beyond the left edge to beyond the right one.
    """
    w, h = size
    pts = np.stack([rng.uniform(40, w - 40, n_points), rng.uniform(40, h - 40, n_points)], axis=1)
    if out_of_view:
        pts[0, 0], pts[-1, 0] = -30.0, w + 30.0
    curve = _catmull_rom(pts)
    t = np.linspace(0, 1, len(curve))
    z = np.sin(2 * np.pi * (rng.uniform(0.5, 3.0) * t + rng.uniform(0, 1)))
    return np.column_stack([curve, z])


def random_painted(kind: str, seed: int, want: int, keep=None) -> list[Painted]:
    """``want`` painted random scenes of one kind ("one", "two-in": 4 ends in view, "two-out") that are
    well posed for the seed's decoder (:func:`well_posed` at 30 degrees) and pass ``keep`` (if given)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < want:
        if kind == "one":
            ropes = [random_rope(rng, n_points=7)]
        else:
            ropes = [random_rope(rng, n_points=4, out_of_view=kind == "two-out") for _ in range(2)]
        try:
            p = paint(ropes)
        except Exception:  # a degenerate random curve (knotcore refuses it): draw another
            continue
        if well_posed(p.scene, min_angle=30.0, min_gap=1.5, end_gap=1.5) and (keep is None or keep(p.scene)):
            out.append(p)
    return out


def loop_rope() -> np.ndarray:
    """One rope with one R1 loop: left to right with a full turn in the middle."""
    t = np.linspace(0, 1, 400)
    x = 80 + 480 * t + 110 * np.sin(2 * np.pi * t)
    y = 170 - 90 * np.cos(2 * np.pi * t)
    return np.column_stack([x, y, t])


def two_ropes() -> list[np.ndarray]:
    """Two ropes that run out of view on both sides and cross each other twice (mutual crossings)."""
    t = np.linspace(0, 1, 400)
    a = np.column_stack([-5 + 650 * t, 160 + 80 * np.sin(2 * np.pi * t), np.zeros_like(t)])
    b = np.column_stack([-5 + 650 * t, 160 - 80 * np.sin(2 * np.pi * (t - 0.3)), np.ones_like(t)])
    return [a, b]


def _catmull_rom(pts: np.ndarray, per: int = 40) -> np.ndarray:
    p = np.vstack([pts[0], pts, pts[-1]])
    out = []
    for i in range(1, len(p) - 2):
        p0, p1, p2, p3 = p[i - 1], p[i], p[i + 1], p[i + 2]
        for t in np.linspace(0, 1, per, endpoint=False):
            t2, t3 = t * t, t * t * t
            out.append(
                0.5
                * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2 + (-p0 + 3 * p1 - 3 * p2 + p3) * t3)
            )
    out.append(pts[-1])
    return np.array(out)


def well_posed(
    scene: Scene, *, min_angle: float = 35.0, min_gap: float = 2.0, end_gap: float = 2.0, min_loop: float = 8.0
) -> bool:
    """Whether a painted scene is readable: crossings at >= ``min_angle`` degrees, boxes apart, ends clear.

    A loop (the rope between the two passages of a self crossing) must be at least ``min_loop`` widths long.
    Boxes must be ``min_gap`` box sides apart, rope ends ``end_gap`` box sides from any crossing, and no
    other part of a rope may come within a box side of a crossing: the seed's decoder reads two passages per
    box, so scenes outside these limits are not fair tests of it.
    """
    cs = list(scene.crossings.values())
    for c in cs:
        side = c.box[2] - c.box[0]
        width = scene.ropes[c.over.strand].width
        if c.over.strand == c.under.strand and abs(c.over.arc_length - c.under.arc_length) < min_loop * width:
            return False
        for k, rope in enumerate(scene.ropes):
            p = rope.polyline
            near = np.hypot(p[:, 0] - c.centre[0], p[:, 1] - c.centre[1]) < side
            arcs = arc_lengths(p)[near]
            own = [q.arc_length for q in (c.over, c.under) if q.strand == k]
            if any(min((abs(a - o) for o in own), default=np.inf) > 1.5 * side for a in arcs):
                return False
        cos = abs(float(np.dot(c.over.tangent, c.under.tangent)))
        if cos > np.cos(np.radians(min_angle)):
            return False
        for d in cs:
            if d.label < c.label and np.hypot(c.centre[0] - d.centre[0], c.centre[1] - d.centre[1]) < min_gap * side:
                return False
        for rope in scene.ropes:
            for end in (rope.polyline[0], rope.polyline[-1]):
                if np.hypot(end[0] - c.centre[0], end[1] - c.centre[1]) < end_gap * side:
                    return False
    return True
