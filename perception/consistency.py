"""Checks of a decoded scene against its own picture: what a reading draws that its diagram cannot hold.

*Enclosed regions.* A diagram bounds a known number of regions of the plane: ``n - k + c`` for ``n``
crossings of ``k`` open ropes in ``c`` connected groups (Euler's formula: ``n`` crossings of degree 4 and
``2k`` ends of degree 1, ``2n + k`` edges), so one rope with ``n`` crossings bounds ``n``. The ropes of a
scene, drawn at their widths, cannot enclose more regions of the table than that unless two traced passages
touch without crossing: rope that lies against rope (a rope end resting against the rope), or a crossing
that the tracing read as two passages that meet and turn back (a 0-crossing reading of a rope that loops).
:func:`unexplained_regions` finds the regions beyond the count, so that a robot looks again before it trusts
such a reading (:class:`robot.loop.VisionPerceiver`'s doubts).

*Untraced rope.* Rope that the rope map sees but no traced rope covers (:func:`untraced_rope`): most often the
curls of a knot pulled tight, which the tracing passes straight through, so the reading misses their
crossings.

*Eyes passed by.* Holes of the rope map that no traced rope goes round (:func:`passed_eyes`): rope encloses
that spot of the table, the reading does not; most often a loop the tracing skipped at a crossing, or a curl it
passed along one side of.

>>> import numpy as np
>>> from perception.scene import Scene
>>> up = np.array([[100.0, 200.0, 0.0], [150.0, 100.0, 0.0], [200.0, 200.0, 0.0]])   # a rope's A shape
>>> down = np.array([[100.0, 100.0, 5.0], [150.0, 200.0, 5.0], [200.0, 100.0, 5.0]])  # a V over it
>>> scene = Scene.from_polylines([up, down], widths=[8.0, 8.0])
>>> len(scene.diagram), bounded_regions(scene.diagram), len(enclosed_regions(scene))
(2, 1, 1)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from knotcore.diagram import Diagram
from perception.scene import Scene

__all__ = [
    "MIN_EYE",
    "MIN_REGION",
    "MIN_UNTRACED",
    "Region",
    "bounded_regions",
    "enclosed_regions",
    "passed_eyes",
    "unexplained_regions",
    "untraced_rope",
]

#: the least area, in squared rope widths, of an enclosed region counted (smaller ones are gaps that the
#: drawing leaves where two passages meet at a shallow angle)
MIN_REGION = 4.0
#: the least area, in squared rope widths, of a patch of untraced rope counted (the rope map's edges stand a
#: little beyond the traced rope's drawn width everywhere; a tight curl that the tracing skipped leaves some 3.5)
MIN_UNTRACED = 2.0
#: the least area, in squared rope widths, of a hole of the rope map counted (the eye of a curl pulled tight
#: is about one)
MIN_EYE = 0.3


@dataclass(frozen=True)
class Region:
    """A region of the image (enclosed by the drawn ropes, or rope left untraced): its ``area`` (px) and
    ``centre`` (x, y) px."""

    area: int
    centre: tuple[float, float]


def bounded_regions(diagram: Diagram) -> int:
    """How many bounded regions a diagram of open ropes cuts the plane into: crossings - ropes + groups."""
    return len(diagram) - diagram.n_strands + len(diagram.components())


def enclosed_regions(scene: Scene, *, min_area: float = MIN_REGION) -> list[Region]:
    """The regions of the image that the scene's ropes, drawn at their widths, enclose (touching no image
    border), of at least ``min_area`` squared rope widths (the median width), largest first."""
    canvas = _drawn(scene)
    h, w = canvas.shape
    regions = _patches(1 - canvas, min_area * _width(scene) ** 2)
    return [r for r, box in regions if _inner(box, w, h)]


def unexplained_regions(scene: Scene, *, min_area: float = MIN_REGION) -> list[Region]:
    """The enclosed regions (:func:`enclosed_regions`) beyond the number the scene's diagram bounds
    (:func:`bounded_regions`), the smallest; empty when the reading can enclose all that it draws."""
    return enclosed_regions(scene, min_area=min_area)[bounded_regions(scene.diagram) :]


def untraced_rope(scene: Scene, rope: np.ndarray, *, min_area: float = MIN_UNTRACED, grow: float = 1.0) -> list[Region]:
    """The patches of the rope mask ``rope`` ((H, W), nonzero on rope) that the scene's ropes, drawn at their
    widths plus ``grow`` rope widths, do not cover but touch (rope that runs on from traced rope; a patch
    apart from it, a rim or a speck the tracing dropped, is not counted), of at least ``min_area`` squared
    rope widths (the median width), largest first."""
    import cv2

    width = _width(scene)
    covered = _drawn(scene, 2 * grow * width)
    if np.shape(rope) != covered.shape:
        raise ValueError(f"the rope mask must be the scene's image size {covered.shape}, got {np.shape(rope)}")
    left = ((np.asarray(rope) > 0) & (covered == 0)).astype(np.uint8)
    edge = cv2.dilate(covered, np.ones((3, 3), np.uint8)) > covered  # the pixels just outside the covered rope
    return [r for r, _ in _patches(left, min_area * width**2, touching=edge)]


def passed_eyes(scene: Scene, rope: np.ndarray, *, min_area: float = MIN_EYE) -> list[Region]:
    """The holes of the rope mask ``rope`` ((H, W), nonzero on rope) that the scene's ropes, drawn at their
    widths, do not go round: holes of at least ``min_area`` squared rope widths (the median width), touching no
    image border, whose pixels lie mostly in a region of the drawing that touches the border or is far larger
    than the hole (over four times its area and 20 squared widths: a traced loop round a whole knot does not
    go round each eye in it), in rope the scene holds (a ring the reading dropped is not its eye). Largest first."""
    import cv2

    canvas = _drawn(scene)
    if np.shape(rope) != canvas.shape:
        raise ValueError(f"the rope mask must be the scene's image size {canvas.shape}, got {np.shape(rope)}")
    width = _width(scene)
    on = (np.asarray(rope) > 0).astype(np.uint8)
    # the holes: the inner contours of the rope mask (quicker than labelling the table round it)
    contours, hierarchy = cv2.findContours(on, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_SIMPLE)
    holes = [c for c, (_, _, _, parent) in zip(contours, hierarchy[0] if hierarchy is not None else ()) if parent >= 0]
    least = max(min_area * width**2, 1.0)
    holes = [c for c in holes if cv2.contourArea(c) >= 0.5 * least]  # (the contour runs on the rope round it)
    if not holes:
        return []
    n, drawn = cv2.connectedComponents(1 - canvas, connectivity=4)
    drawn_area, drawn_border = np.bincount(drawn.ravel(), minlength=n), _at_border(drawn)
    _, pieces = cv2.connectedComponents(on, connectivity=8)
    traced = np.zeros(int(pieces.max()) + 1, bool)
    traced[pieces[(canvas > 0) & (on > 0)]] = True  # the pieces of rope map the reading holds
    out = []
    for c in holes:
        x, y, dx, dy = cv2.boundingRect(c)
        inside = np.zeros((dy, dx), np.uint8)
        cv2.drawContours(inside, [c - np.array([x, y])], -1, 1, -1)
        hole = (inside > 0) & (on[y : y + dy, x : x + dx] == 0)
        area = int(hole.sum())
        px, py = (int(v) for v in c[0, 0])
        if area < least or not traced[pieces[py, px]]:  # (a hole in rope the reading dropped: a can's rim)
            continue
        under = drawn[y : y + dy, x : x + dx][hole]
        under = under[under > 0]
        if not len(under):
            continue  # all under the drawn rope: too small to tell
        j = int(np.bincount(under).argmax())
        if j in drawn_border or drawn_area[j] > 4 * area + 20 * width**2:
            ys, xs = np.nonzero(hole)
            out.append(Region(area, (float(xs.mean() + x), float(ys.mean() + y))))
    return sorted(out, key=lambda r: -r.area)


def _at_border(label: np.ndarray) -> set[int]:
    """The labels of a label image found on its border."""
    return set(np.unique(np.concatenate([label[0], label[-1], label[:, 0], label[:, -1]])).tolist())


def _inner(box: tuple[int, int, int, int], w: int, h: int) -> bool:
    """Whether a box ``(x, y, dx, dy)`` touches no border of a ``w`` x ``h`` image."""
    x, y, dx, dy = box
    return x > 0 and y > 0 and x + dx < w and y + dy < h


def _width(scene: Scene) -> float:
    """The median rope width of a scene (px; 0 without ropes)."""
    return float(np.median([rope.width for rope in scene.ropes])) if scene.ropes else 0.0


def _drawn(scene: Scene, wider: float = 0.0) -> np.ndarray:
    """The scene's ropes drawn at their widths (plus ``wider`` px): (H, W) uint8, 1 on rope."""
    import cv2

    w, h = scene.image_size
    canvas = np.zeros((h, w), np.uint8)
    for rope in scene.ropes:
        pts = np.round(np.asarray(rope.polyline, float)[:, :2] * 8).astype(np.int32).reshape(-1, 1, 2)
        cv2.polylines(canvas, [pts], False, 1, max(1, round(rope.width + wider)), cv2.LINE_8, 3)
    return canvas


def _patches(
    mask: np.ndarray, min_area: float, *, touching: np.ndarray | None = None
) -> list[tuple[Region, tuple[int, int, int, int]]]:
    """The 4-connected patches of a 0/1 mask of at least ``min_area`` px (with ``touching``, a bool mask, only
    those with a pixel on it), largest first, each with its box."""
    import cv2

    n, label, stats, centres = cv2.connectedComponentsWithStats(mask, connectivity=4)
    keep = None if touching is None else set(np.unique(label[touching & (mask > 0)]).tolist())
    out = []
    for k in range(1, n):
        x, y, dx, dy, area = (int(v) for v in stats[k])
        if area >= min_area and (keep is None or k in keep):
            out.append((Region(area, (float(centres[k][0]), float(centres[k][1]))), (x, y, dx, dy)))
    return sorted(out, key=lambda item: -item[0].area)
