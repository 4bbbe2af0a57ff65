"""Annotated pictures in the style of the seed's Fig. 8/9: the image with the recognised state beside the gradient map.

Left panel: the image with each crossing's box and label, the crossings' states in the upper left (``1(1)``:
the first passage is over; ``1(X0)``/``1(Z1)`` for two ropes, X mutual, Z self) and the passage sequence in
the lower left. Right panel: the gradient map with the same boxes, each rope's traced polyline and its head
(a ring) and tail (a dot). Warnings, if any, go in a strip under both panels.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from perception.decoder import DecodeResult
from perception.errors import PerceptionError
from perception.scene import Scene

__all__ = ["annotate", "save_annotated"]

_FONT_SCALE = 0.45
_BOX = (255, 255, 0)  # RGB yellow
_TEXT = (255, 255, 255)
_ROPE = [(255, 255, 255), (255, 140, 0)]
_DOUBT = (255, 60, 200)  # RGB magenta: what the traced ropes draw but their diagram cannot hold


def _text(img: np.ndarray, text: str, org: tuple[int, int], colour=_TEXT, scale: float = _FONT_SCALE) -> int:
    """Text with a dark backing box at ``org`` (its top-left); returns the height used."""
    import cv2

    (w, h), base = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, scale, 1)
    x, y = org
    overlay = img.copy()
    cv2.rectangle(overlay, (x - 2, y - 2), (x + w + 2, y + h + base + 1), (0, 0, 0), -1)
    cv2.addWeighted(overlay, 0.6, img, 0.4, 0, dst=img)
    cv2.putText(img, text, (x, y + h), cv2.FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv2.LINE_AA)
    return h + base + 4


def _split_seed(code: str) -> tuple[list[str], str]:
    states, _, seq = code.partition(";")
    return states.split(), seq.strip()


def _panel_boxes(img: np.ndarray, scene: Scene, *, labels: bool) -> None:
    import cv2

    for c in scene.crossings.values():
        x0, y0, x1, y1 = (int(round(v)) for v in c.box)
        cv2.rectangle(img, (x0, y0), (x1, y1), _BOX, 1)
        if labels:
            cv2.putText(img, str(c.label), (x1 + 2, y0 + 10), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 3, cv2.LINE_AA)
            cv2.putText(img, str(c.label), (x1 + 2, y0 + 10), cv2.FONT_HERSHEY_SIMPLEX, 0.45, _BOX, 1, cv2.LINE_AA)


def annotate(
    image: np.ndarray,
    result: DecodeResult | Scene,
    *,
    gradient: np.ndarray | None = None,
    warnings: Sequence[str] = (),
) -> np.ndarray:
    """The annotated picture (H', 2 W, 3) uint8 RGB of an image and what was recognised in it; a magenta ring
    marks each place where a tracing reading draws what its diagram cannot hold (``details["unexplained"]``,
    ``details["untraced"]``, ``details["eyes"]``: :mod:`perception.consistency`)."""
    import cv2

    if isinstance(result, Scene):
        scene, warns = result, list(warnings)
    else:
        scene, warns = result.scene, list(result.warnings) + list(warnings)
        if gradient is None:
            gradient = result.details.get("gradient")
        if gradient is None and result.details.get("rope_maps") is not None:  # the tracing pipeline
            gradient = result.details["rope_maps"].picture()
    img = np.ascontiguousarray(np.asarray(image, dtype=np.uint8)[..., :3]).copy()
    if img.ndim != 3:
        raise PerceptionError(f"annotate needs an (H, W, 3) image, got shape {img.shape}")
    h, w = img.shape[:2]
    if gradient is None and scene is not None:
        gradient = scene.maps.get("gradient")
    grad = np.zeros_like(img) if gradient is None else np.ascontiguousarray(gradient, dtype=np.uint8).copy()
    if grad.shape != img.shape:
        grad = cv2.resize(grad, (w, h), interpolation=cv2.INTER_NEAREST)
    doubts = [] if isinstance(result, Scene) else [
        (tuple(int(round(v)) for v in centre), mark)
        for key, mark in (("unexplained", "enclosed"), ("untraced", "untraced"), ("eyes", "eye"))
        for centre in (result.details or {}).get(key, ())
    ]  # fmt: skip
    for panel in (img, grad):  # perception.consistency: a ring where the reading is in doubt
        for (x, y), mark in doubts:
            cv2.circle(panel, (x, y), 12, _DOUBT, 2, cv2.LINE_AA)
            cv2.putText(panel, mark, (x + 14, y + 4), cv2.FONT_HERSHEY_SIMPLEX, 0.4, _DOUBT, 1, cv2.LINE_AA)
    if scene is None:
        _text(img, "no diagram", (6, 6), (255, 80, 80))
    else:
        _panel_boxes(img, scene, labels=True)
        _panel_boxes(grad, scene, labels=True)
        for r, rope in enumerate(scene.ropes):
            pts = np.round(rope.polyline).astype(np.int32).reshape(-1, 1, 2)
            col = _ROPE[r % len(_ROPE)]
            cv2.polylines(grad, [pts], False, col, 1, cv2.LINE_AA)
            head, tail = tuple(int(v) for v in pts[0, 0]), tuple(int(v) for v in pts[-1, 0])
            cv2.circle(grad, head, 5, col, 2, cv2.LINE_AA)
            cv2.circle(grad, tail, 3, col, -1, cv2.LINE_AA)
            if scene.diagram.n_strands > 1:
                _text(grad, f"L{r + 1}", (min(head[0] + 6, w - 24), max(head[1] - 18, 2)), col)
        states, seq = _split_seed(scene.seed_code) if scene.diagram.crossings else ([], "no crossings")
        y = 6
        per_col = max(1, (h // 2 - 6) // 18)
        for k, st in enumerate(states):
            _text(img, st, (6 + 62 * (k // per_col), 6 + 18 * (k % per_col)))
        y = h - 22
        for part in reversed(seq.split(" | ")):
            _text(img, part, (6, y))
            y -= 18
        _text(grad, scene.code if len(scene.code) < 80 else scene.code[:77] + "...", (6, h - 22))
    out = np.concatenate([img, np.full((h, 4, 3), 255, np.uint8), grad], axis=1)
    if warns:
        lines = [f"warning: {m}" for m in warns][:6]
        strip = np.zeros((18 * len(lines) + 6, out.shape[1], 3), np.uint8)
        for k, line in enumerate(lines):
            cv2.putText(
                strip, line[:160], (6, 16 + 18 * k), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (255, 200, 80), 1, cv2.LINE_AA
            )
        out = np.concatenate([out, strip], axis=0)
    return out


def save_annotated(path: str | Path, image: np.ndarray, result: DecodeResult | Scene, **kwargs) -> Path:
    """Write :func:`annotate`'s picture to ``path`` (PNG)."""
    import cv2

    path = Path(path)
    pic = annotate(image, result, **kwargs)
    if path.parent and not path.parent.exists():
        raise PerceptionError(f"cannot write {path}: the folder {path.parent} does not exist")
    if not cv2.imwrite(str(path), cv2.cvtColor(pic, cv2.COLOR_RGB2BGR)):
        raise PerceptionError(f"cannot write {path}: OpenCV refused it (use a .png name)")
    return path
