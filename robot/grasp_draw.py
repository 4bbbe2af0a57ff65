"""Pictures of grasp plans in the style of the seed's Fig. 13 (PNG through OpenCV).

The background is the given image, else the scene's gradient map, else the ropes drawn from their
polylines (light grey on dark grey). On it, by move:

- (d) END: the ring (yellow) round the crossing, its intersections with the rope (cyan dots), the end
  point ``e``, the grasp ``o1`` and the target ``o11`` (the seed's labels) with the pull arrow;
- (b) R2: the segment between the two crossing centres, its perpendicular bisector, the points ``e1`` and
  ``e2`` where it meets the first and the second segment, the target ``e22`` and the drag arrow;
- (a) R1: the fitted circle, its centre ``x``, the grasp ``ee`` (blue) and an arrow for the turn (pulled tight
  by a leg, ``r1-tighten``: the pull to ``t``);
- (c) R3: the grasp ``g``, the target ``t`` and the arrow across the opposite crossing.

Every picture also shows the finger-closing direction (magenta bar) at the grasp, the crossings (``c1``...),
a dashed grey line to a target that was pulled back into the image, and a title line with the move, the rule
and the number of warnings.
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import numpy.typing as npt

from knotcore.primitives import MoveKind, Turn
from perception.scene import Scene
from robot.grasp import GraspError, GraspPlan, rope_mask

__all__ = ["draw_grasp", "save_grasp_picture"]

YELLOW = (0, 220, 255)
CYAN = (255, 230, 0)
GREEN = (60, 220, 60)
BLUE = (255, 120, 0)
MAGENTA = (255, 0, 255)
WHITE = (255, 255, 255)
GREY = (150, 150, 150)


def draw_grasp(scene: Scene, plan: GraspPlan, *, image: npt.ArrayLike | None = None, scale: int = 2) -> np.ndarray:
    """The picture of ``plan`` on ``scene`` as a BGR uint8 array of ``scale`` times the image size.

    ``image``: an (H, W, 3) BGR uint8 image to draw on (by default the gradient map or the rope mask).
    """
    if not (isinstance(scale, int) and scale >= 1):
        raise GraspError(f"scale must be a positive integer, got {scale!r}")
    w, h = scene.image_size
    if image is not None:
        base = np.asarray(image)
        if base.shape != (h, w, 3) or base.dtype != np.uint8:
            raise GraspError(f"image: expected a ({h}, {w}, 3) uint8 BGR array, got {base.shape} {base.dtype}")
        base = base.copy()
    elif "gradient" in scene.maps:
        base = cv2.cvtColor(np.asarray(scene.maps["gradient"], dtype=np.uint8)[..., :3], cv2.COLOR_RGB2BGR)
        base = (base * 0.6).astype(np.uint8)
    else:
        m = rope_mask(scene)
        base = np.where(m[..., None], np.uint8(185), np.uint8(45)).repeat(3, axis=2)
        if "mask" not in scene.maps:
            _show_over_passages(base, scene)
    pic = cv2.resize(base, (w * scale, h * scale), interpolation=cv2.INTER_NEAREST)

    def P(p: tuple[float, float] | np.ndarray) -> tuple[int, int]:  # noqa: N802 - a short name for a pixel
        return int(round(float(p[0]) * scale)), int(round(float(p[1]) * scale))

    k = plan.construction
    for label, c in sorted(scene.crossings.items()):
        cv2.drawMarker(pic, P(c.centre), WHITE, cv2.MARKER_CROSS, 6 * scale, 1)
        _text(pic, f"c{label}", (P(c.centre)[0] + 4 * scale, P(c.centre)[1] - 4 * scale), WHITE, scale)
    g = np.array(plan.grasp)
    if plan.kind is MoveKind.END:
        if k.ring is not None:
            cx, cy, r, rw = k.ring
            cv2.circle(pic, P((cx, cy)), int(round(r * scale)), YELLOW, max(1, int(round(rw * scale))), cv2.LINE_AA)
        for hit in k.hits:
            cv2.circle(pic, P(hit), 3 * scale, CYAN, -1, cv2.LINE_AA)
        if k.end_point is not None:
            cv2.circle(pic, P(k.end_point), 4 * scale, YELLOW, 2, cv2.LINE_AA)
            _text(pic, "e", _off(P(k.end_point), scale), YELLOW, scale)
        _pull(pic, P, plan, scale, "o1", "o11")
    elif plan.kind is MoveKind.R2:
        p1, p2 = k.crossing_centres[:2]
        cv2.line(pic, P(p1), P(p2), WHITE, 1, cv2.LINE_AA)
        if k.line is not None:
            cv2.line(pic, P(k.line[0]), P(k.line[1]), YELLOW, max(1, scale // 2 + 1), cv2.LINE_AA)
        for name, q in zip(("e1", "e2"), k.segment_hits):
            if q is not None:
                cv2.circle(pic, P(q), 4 * scale, YELLOW, 2, cv2.LINE_AA)
                _text(pic, name, _off(P(q), scale, left=True), YELLOW, scale)
        _pull(pic, P, plan, scale, None, "e22")
    elif plan.kind is MoveKind.R1:
        if k.circle is not None:
            cx, cy, r = k.circle
            cv2.circle(pic, P((cx, cy)), int(round(r * scale)), YELLOW, 2, cv2.LINE_AA)
            cv2.drawMarker(pic, P((cx, cy)), YELLOW, cv2.MARKER_TILTED_CROSS, 8 * scale, 2)
            _text(pic, "x", _off(P((cx, cy)), scale), YELLOW, scale)
            cv2.line(pic, P(k.crossing_centres[0]), P(g), YELLOW, 1, cv2.LINE_AA)
        if plan.rotation is None:  # pulled tight by a leg (r1-tighten): the pull, as for an end pull
            _pull(pic, P, plan, scale, None, "t")
        cv2.circle(pic, P(g), 4 * scale, BLUE, -1, cv2.LINE_AA)
        _text(pic, "ee", _off(P(g), scale), BLUE, scale)
        if plan.rotation is not None:
            _turn_arrow(pic, P(g), 14 * scale, plan.rotation.sense, GREEN)
            sense = "ccw" if plan.rotation.sense is Turn.COUNTERCLOCKWISE else "cw"
            label = f"{plan.rotation.angle_deg:.0f} deg {sense}"
            _text(pic, label, (P(g)[0] + 16 * scale, P(g)[1] + 16 * scale), GREEN, scale)
    else:
        _pull(pic, P, plan, scale, "g", "t")
    yaw = np.array([math.cos(plan.yaw), math.sin(plan.yaw)])
    cv2.line(pic, P(g - 7 * yaw), P(g + 7 * yaw), MAGENTA, 2, cv2.LINE_AA)
    title = f"{plan.kind.value} c{','.join(map(str, plan.crossings))}  rope {plan.strand + 1}  rule: {plan.rule.value}"
    if plan.warnings:
        title += f"  {len(plan.warnings)} warning(s)"
    _text(pic, title, (6 * scale, 12 * scale), WHITE, scale)
    return pic


def save_grasp_picture(path: str | Path, scene: Scene, plan: GraspPlan, **kwargs: object) -> Path:
    """Draw ``plan`` (see :func:`draw_grasp`) and write it as a PNG; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), draw_grasp(scene, plan, **kwargs)):  # type: ignore[arg-type]
        raise GraspError(f"could not write the picture to {path}")
    return path


def _pull(pic: np.ndarray, P, plan: GraspPlan, scale: int, grasp_name: str | None, target_name: str) -> None:  # noqa: N803
    g, t = P(plan.grasp), P(plan.target)
    if plan.construction.unclipped_target is not None:
        _dashed(pic, t, P(plan.construction.unclipped_target), GREY, scale)
    cv2.arrowedLine(pic, g, t, GREEN, 2, cv2.LINE_AA, tipLength=min(0.3, 12 * scale / max(1.0, math.dist(g, t))))
    cv2.circle(pic, g, 4 * scale, BLUE, -1, cv2.LINE_AA)
    cv2.circle(pic, t, 4 * scale, GREEN, 2, cv2.LINE_AA)
    if grasp_name:
        _text(pic, grasp_name, _off(g, scale), BLUE, scale)
    _text(pic, target_name, _off(t, scale), GREEN, scale)


def _show_over_passages(base: np.ndarray, scene: Scene) -> None:
    """Dark lines along both sides of the over strand at each crossing, so the under strand looks broken."""
    for c in scene.crossings.values():
        rope = scene.ropes[c.over.strand]
        s = np.linspace(c.over.arc_length - 2 * rope.width, c.over.arc_length + 2 * rope.width, 12)
        pts = np.array([rope.point_at(v) for v in s])
        t = np.gradient(pts, axis=0)
        n = np.column_stack([-t[:, 1], t[:, 0]]) / np.maximum(np.hypot(t[:, 0], t[:, 1]), 1e-9)[:, None]
        for side in (-1.0, 1.0):
            edge = np.round(pts + side * (rope.width / 2 + 1.0) * n).astype(np.int32).reshape(-1, 1, 2)
            cv2.polylines(base, [edge], False, (45, 45, 45), 2)


def _turn_arrow(pic: np.ndarray, centre: tuple[int, int], radius: int, sense: Turn, colour: tuple) -> None:
    """A 270-degree arc round ``centre`` with an arrow head, counter-clockwise or clockwise on the screen."""
    # on the screen (y down) counter-clockwise means a decreasing pixel angle
    sign = -1.0 if sense is Turn.COUNTERCLOCKWISE else 1.0
    angles = np.radians(np.linspace(0, 270, 40)) * sign
    pts = np.column_stack([centre[0] + radius * np.cos(angles), centre[1] + radius * np.sin(angles)])
    pts = np.round(pts).astype(np.int32)
    cv2.polylines(pic, [pts.reshape(-1, 1, 2)], False, colour, 2, cv2.LINE_AA)
    tail, tip = pts[-5], pts[-1]
    cv2.arrowedLine(
        pic, (int(tail[0]), int(tail[1])), (int(tip[0]), int(tip[1])), colour, 2, cv2.LINE_AA, tipLength=1.0
    )


def _dashed(pic: np.ndarray, a: tuple[int, int], b: tuple[int, int], colour: tuple, scale: int) -> None:
    n = max(2, int(math.dist(a, b) / (6 * scale)))
    xs, ys = np.linspace(a[0], b[0], n + 1), np.linspace(a[1], b[1], n + 1)
    for i in range(0, n, 2):
        cv2.line(pic, (int(xs[i]), int(ys[i])), (int(xs[i + 1]), int(ys[i + 1])), colour, 1, cv2.LINE_AA)


def _off(p: tuple[int, int], scale: int, *, left: bool = False) -> tuple[int, int]:
    return (p[0] - 20 * scale if left else p[0] + 6 * scale), p[1] - 6 * scale


def _text(pic: np.ndarray, text: str, at: tuple[int, int], colour: tuple, scale: int) -> None:
    """Text with a dark outline so it reads on any background."""
    size, thick = 0.4 * scale, max(1, scale // 2)
    x, y = at
    for dx, dy in ((-1, -1), (-1, 1), (1, -1), (1, 1), (0, 2), (0, -2), (2, 0), (-2, 0)):
        cv2.putText(pic, text, (x + dx, y + dy), cv2.FONT_HERSHEY_SIMPLEX, size, (0, 0, 0), thick, cv2.LINE_AA)
    cv2.putText(pic, text, at, cv2.FONT_HERSHEY_SIMPLEX, size, colour, thick, cv2.LINE_AA)
