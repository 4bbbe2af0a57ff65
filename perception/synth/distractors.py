"""Objects on the table seen from above: bottles and boxes for training (the ``"train-wide"`` split adds slatted
trays, the ``"train-round"`` split plates and rolls of tape as well), cans, mugs and books held out.

Each object is drawn as an RGB layer with a coverage mask; it is placed where it covers no crossing and
no rope end (a keep-out mask), so the ground truth stays true. It may cover plain rope, and the caller
then removes those pixels from the rope masks.
"""

from __future__ import annotations

import colorsys
import math

import cv2
import numpy as np

__all__ = [
    "TRAIN_DISTRACTORS", "WIDE_DISTRACTORS", "ROUND_DISTRACTORS", "TEST_DISTRACTORS", "draw_object", "place_objects"
]  # fmt: skip

TRAIN_DISTRACTORS = ("bottle", "box")
WIDE_DISTRACTORS = ("tray",)  # a box with dark slats across it
#: session 16: round things with rims and rings (a plate, a roll of tape whose hole shows the cloth), none of
#: them a can or a mug: the rim of a round object is an arc a rope map can take for rope
ROUND_DISTRACTORS = ("plate", "tape")
TEST_DISTRACTORS = ("can", "mug", "book")


def _rgb(rng: np.random.Generator, sat=(0.2, 0.9), val=(0.3, 0.95)) -> np.ndarray:
    return np.array(colorsys.hsv_to_rgb(rng.uniform(0, 1), rng.uniform(*sat), rng.uniform(*val)), dtype=np.float32)


def draw_object(rng: np.random.Generator, kind: str) -> tuple[np.ndarray, np.ndarray, float]:
    """One object on its own canvas: RGB (h, w, 3) float, coverage (h, w) float in [0, 1], and its height."""
    if kind == "bottle":
        length, rad = rng.uniform(110, 200), rng.uniform(16, 30)
        s = int(length + 20)
        cov = np.zeros((s, s), np.float32)
        c = s // 2
        body = (int(length * 0.62), int(rad))
        cv2.ellipse(cov, (c - int(length * 0.12), c), body, 0, 0, 360, 1.0, -1, cv2.LINE_AA)
        neck_l = int(length * 0.35)
        cv2.rectangle(cov, (c + int(length * 0.3), c - int(rad * 0.4)), (c + neck_l + 20, c + int(rad * 0.4)), 1.0, -1)
        y = (np.arange(s, dtype=np.float32) - c)[:, None] / rad
        shade = np.clip(1 - 0.6 * y**2, 0.2, 1) + 0.5 * np.exp(-(((y + 0.35) / 0.12) ** 2))
        base = _rgb(rng, (0.0, 0.8), (0.3, 0.9))
        rgb = base * shade[..., None] * np.ones((s, s, 1), np.float32)
        label = _rgb(rng)
        x0, x1 = c - int(length * 0.45), c + int(length * 0.05)
        rgb[:, x0:x1] = np.where(cov[:, x0:x1, None] > 0, label * np.clip(shade, 0.3, 1.1)[..., None], rgb[:, x0:x1])
        cap = _rgb(rng)
        rgb[:, c + neck_l + 5 : c + neck_l + 21] = cap * shade[..., None]
        height = 3.0
    elif kind in ("box", "book", "tray"):
        bw, bh = rng.uniform(60, 150), rng.uniform(40, 110)
        s = int(math.hypot(bw, bh) + 10)
        cov = np.zeros((s, s), np.float32)
        c = s / 2
        r = 1 if kind == "book" else 4
        cv2.rectangle(cov, (int(c - bw / 2) + r, int(c - bh / 2)), (int(c + bw / 2) - r, int(c + bh / 2)), 1.0, -1)
        cv2.rectangle(cov, (int(c - bw / 2), int(c - bh / 2) + r), (int(c + bw / 2), int(c + bh / 2) - r), 1.0, -1)
        base = _rgb(rng, (0.0, 0.3), (0.75, 0.98)) if kind == "book" else _rgb(rng)
        yy, xx = np.mgrid[0:s, 0:s].astype(np.float32)
        rgb = base * (0.9 + 0.15 * (xx - yy) / s)[..., None]
        edge = cv2.erode(cov, np.ones((5, 5), np.uint8))
        rgb = np.where((cov > 0)[..., None] & (edge < 0.5)[..., None], rgb * 1.2, rgb)
        canvas = (np.clip(rgb, 0, 1) * 255).astype(np.uint8)
        if kind == "box":
            col = tuple(int(v) for v in _rgb(rng) * 255)
            cv2.rectangle(canvas, (int(c - bw / 4), int(c - bh / 4)), (int(c + bw / 4), int(c + bh / 4)), col, -1)
            cv2.putText(canvas, "ABC", (int(c - bw / 5), int(c + 5)), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (20, 20, 20), 1)
            height = 4.0
        elif kind == "tray":  # slats: dark bars across the whole object, a few px wide
            col = tuple(int(v) for v in _rgb(rng, (0.0, 0.6), (0.1, 0.5)) * 255)
            gap, bar = rng.uniform(6, 20), int(rng.integers(1, 5))
            for ty in np.arange(c - bh / 2 + gap / 2, c + bh / 2 - 2, gap):
                cv2.line(canvas, (int(c - bw / 2) + 2, int(ty)), (int(c + bw / 2) - 2, int(ty)), col, bar, cv2.LINE_AA)
            height = 3.0
        else:
            for ty in range(int(c - bh / 2) + 8, int(c + bh / 2) - 6, 7):
                cv2.line(canvas, (int(c - bw / 2) + 8, ty), (int(c + bw / 2) - 8, ty), (70, 70, 80), 1, cv2.LINE_AA)
            height = 1.5
        rgb = canvas.astype(np.float32) / 255
    elif kind in ("plate", "tape"):
        rad = rng.uniform(40, 75) if kind == "plate" else rng.uniform(22, 42)
        s = int(2 * rad + 40)
        c = s // 2
        yy, xx = np.mgrid[0:s, 0:s].astype(np.float32)
        rr = np.hypot(xx - c, yy - c) / rad
        cov = np.zeros((s, s), np.float32)
        cv2.circle(cov, (c, c), int(rad), 1.0, -1, cv2.LINE_AA)
        if kind == "plate":  # a flat well, a raised rim (a bright band and a dark edge), sometimes a painted ring
            base = _rgb(rng, (0.0, 0.5), (0.6, 0.97))
            rgb = base * np.ones((s, s, 3), np.float32)
            well = rng.uniform(0.6, 0.8)
            rim = (rr > well) & (rr <= 1.0)
            rgb[rim] *= 1.0 + 0.25 * np.sin(np.pi * (rr[rim] - well) / (1.0 - well))[:, None]
            rgb[np.abs(rr - well) < 0.025] *= 0.7
            if rng.random() < 0.6:
                at, col = rng.uniform(well + 0.05, 0.95), _rgb(rng)
                band = np.abs(rr - at) < rng.uniform(0.01, 0.035)
                rgb[band] = col
            height = 1.0
        else:  # a roll of tape: an annulus of wound tape with faint turns, a cardboard core, the cloth in the hole
            hole = rng.uniform(0.55, 0.75)
            cov[rr < hole] = 0.0
            base = _rgb(rng, (0.0, 0.9), (0.4, 0.95))
            turns = 1.0 + 0.06 * np.sin(rr * rad * rng.uniform(1.0, 2.5))
            rgb = base * turns[..., None] * np.ones((1, 1, 3), np.float32)
            core = (rr >= hole) & (rr < hole + rng.uniform(0.06, 0.12))
            rgb[core] = np.array([0.55, 0.42, 0.28], np.float32) * rng.uniform(0.7, 1.1)
            height = 2.5
    else:  # can, mug: round, seen from above
        rad = rng.uniform(22, 40)
        s = int(2 * rad + 40)
        c = s // 2
        cov = np.zeros((s, s), np.float32)
        cv2.circle(cov, (c, c), int(rad), 1.0, -1, cv2.LINE_AA)
        yy, xx = np.mgrid[0:s, 0:s].astype(np.float32)
        rr = np.hypot(xx - c, yy - c) / rad
        base = _rgb(rng, (0.0, 0.3), (0.6, 0.9)) if kind == "can" else _rgb(rng)
        rgb = base * (0.55 + 0.45 * np.clip(1 - rr, 0, 1))[..., None] * np.ones((1, 1, 3), np.float32)
        ring = (np.abs(rr - 0.85) < 0.05) | (np.abs(rr - 0.5) < 0.03)
        rgb[ring] = rgb[ring] * 1.4 if kind == "can" else rgb[ring] * 0.6
        if kind == "mug":
            cv2.ellipse(cov, (c + int(rad), c), (int(rad * 0.5), int(rad * 0.3)), 0, -90, 90, 1.0, 6, cv2.LINE_AA)
            rgb[rr < 0.8] = np.array([0.25, 0.15, 0.08], np.float32) * 0.8 + 0.1 * base  # coffee
            rgb = np.where((rr > 1.0)[..., None], base * 0.9, rgb)
        height = 4.0
    ang = rng.uniform(0, 360)
    s = cov.shape[0]
    rot = cv2.getRotationMatrix2D((s / 2, s / 2), ang, 1.0)
    cov = cv2.warpAffine(cov, rot, (s, s))
    rgb = cv2.warpAffine(np.clip(rgb, 0, 1).astype(np.float32), rot, (s, s))
    return rgb, np.clip(cov, 0, 1), height


def place_objects(
    rng: np.random.Generator, kinds: list[str], keep_out: np.ndarray, rope: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Place objects of ``kinds`` clear of ``keep_out`` (bool (H, W)); sometimes next to the ``rope`` mask.

    Returns the objects' RGB (H, W, 3), coverage (H, W), height map (H, W) and the kinds placed.
    """
    h, w = keep_out.shape
    rgb = np.zeros((h, w, 3), np.float32)
    cov = np.zeros((h, w), np.float32)
    height = np.zeros((h, w), np.float32)
    placed = []
    ry, rx = np.nonzero(rope)
    for kind in kinds:
        o_rgb, o_cov, o_h = draw_object(rng, kind)
        s = o_cov.shape[0]
        for _ in range(8):
            if len(rx) and rng.random() < 0.5:  # near a rope, so it may touch or cover a little of it
                k = int(rng.integers(len(rx)))
                cx, cy = rx[k] + rng.uniform(-0.5, 0.5) * s, ry[k] + rng.uniform(-0.5, 0.5) * s
            else:
                cx, cy = rng.uniform(0, w), rng.uniform(0, h)
            x0, y0 = int(cx - s / 2), int(cy - s / 2)
            xa, ya, xb, yb = max(x0, 0), max(y0, 0), min(x0 + s, w), min(y0 + s, h)
            if xb - xa < 4 or yb - ya < 4:
                continue
            sub = o_cov[ya - y0 : yb - y0, xa - x0 : xb - x0]
            if (keep_out[ya:yb, xa:xb] & (sub > 0.01)).any() or (cov[ya:yb, xa:xb] * sub > 0.01).any():
                continue
            a = sub[..., None]
            rgb[ya:yb, xa:xb] = rgb[ya:yb, xa:xb] * (1 - a) + o_rgb[ya - y0 : yb - y0, xa - x0 : xb - x0] * a
            cov[ya:yb, xa:xb] = np.maximum(cov[ya:yb, xa:xb], sub)
            height[ya:yb, xa:xb] = np.maximum(height[ya:yb, xa:xb], o_h * (sub > 0.5))
            placed.append(kind)
            break
    return rgb, cov, height, placed
