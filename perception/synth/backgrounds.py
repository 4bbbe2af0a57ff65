"""Procedural tablecloths in families, and user photos cropped to the frame.

Training uses :data:`TRAIN_FAMILIES` (the ``"train-wide"`` split adds :data:`WIDE_FAMILIES`), the benchmark
:data:`TEST_FAMILIES`; the sets are disjoint so the benchmark measures unseen backgrounds. Every procedural
cloth gets a fabric weave, wrinkles and a soft light gradient. Images are float32 (H, W, 3) RGB in [0, 1].
"""

from __future__ import annotations

import colorsys
import math
from pathlib import Path

import cv2
import numpy as np

from perception.errors import ImageError

__all__ = [
    "TRAIN_FAMILIES",
    "TEST_FAMILIES",
    "WIDE_FAMILIES",
    "WIDER_FAMILIES",
    "FAMILIES",
    "procedural",
    "smooth_noise",
    "load_photos",
    "photo_background",
]

TRAIN_FAMILIES = ("plain", "checks", "stripes", "wood")
TEST_FAMILIES = ("plaid", "floral", "noise")
WIDE_FAMILIES = ("pinstripe",)  # thin lines, one way, irregularly spaced: cloth that looks like rope in a window
#: ``"train-wider"`` (session 15): cloth of a training family printed with flat painted curves and bands of a
#: rope's width (no shading across them, no strands): lines that are not rope, wherever they run
WIDER_FAMILIES = ("doodle",)
FAMILIES = TRAIN_FAMILIES + WIDE_FAMILIES + WIDER_FAMILIES + TEST_FAMILIES
_PHOTO_EXT = {".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp"}


def _colour(rng: np.random.Generator, sat: tuple[float, float] = (0.1, 0.8), val: tuple[float, float] = (0.3, 0.95)):
    return np.array(colorsys.hsv_to_rgb(rng.uniform(0, 1), rng.uniform(*sat), rng.uniform(*val)), dtype=np.float32)


def smooth_noise(rng: np.random.Generator, size: tuple[int, int], scale: float, octaves: int = 4) -> np.ndarray:
    """Fractal value noise (H, W) in about [-1, 1]: upsampled random grids, halving in size per octave."""
    w, h = size
    out = np.zeros((h, w), dtype=np.float32)
    amp, total = 1.0, 0.0
    for o in range(octaves):
        cell = max(scale / 2**o, 2.0)
        gw, gh = int(math.ceil(w / cell)) + 2, int(math.ceil(h / cell)) + 2
        grid = rng.standard_normal((gh, gw)).astype(np.float32)
        up = cv2.resize(grid, (int(gw * cell), int(gh * cell)), interpolation=cv2.INTER_CUBIC)
        out += amp * up[:h, :w]
        total += amp
        amp *= 0.5
    return out / total


def _rotated_coords(rng: np.random.Generator, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray, float]:
    w, h = size
    ang = rng.uniform(-0.6, 0.6) if rng.random() < 0.7 else rng.uniform(0, math.pi)
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    c, s = math.cos(ang), math.sin(ang)
    return c * x + s * y, -s * x + c * y, ang


def procedural(rng: np.random.Generator, family: str, size: tuple[int, int]) -> np.ndarray:
    """A tablecloth of ``family`` (one of :data:`FAMILIES`) with weave, wrinkles and lighting."""
    if family not in FAMILIES:
        raise ImageError(f"unknown background family {family!r}: expected one of {', '.join(FAMILIES)}")
    if family == "doodle":
        base = TRAIN_FAMILIES + WIDE_FAMILIES
        return _doodle(rng, procedural(rng, base[int(rng.integers(len(base)))], size))
    w, h = size
    u, v, ang = _rotated_coords(rng, size)
    c1, c2 = _colour(rng), _colour(rng)
    if family == "plain":
        img = np.broadcast_to(c1, (h, w, 3)).copy()
    elif family == "checks":
        p = rng.uniform(14, 60)
        m = ((np.floor(u / p) + np.floor(v / p)) % 2).astype(np.float32)[..., None]
        img = c1 * m + c2 * (1 - m)
    elif family == "stripes":
        p = rng.uniform(10, 50)
        duty = rng.uniform(0.2, 0.6)
        m = (((u / p) % 1) < duty).astype(np.float32)[..., None]
        img = c1 * m + c2 * (1 - m)
    elif family == "wood":
        base = np.array(colorsys.hsv_to_rgb(rng.uniform(0.05, 0.11), rng.uniform(0.35, 0.7), rng.uniform(0.35, 0.8)))
        n = smooth_noise(rng, size, rng.uniform(40, 120), 3)
        rings = np.sin((v / rng.uniform(5, 14)) + 6 * n + 0.02 * u * rng.uniform(-1, 1))
        grain = smooth_noise(rng, size, 3, 1)
        t = (0.5 + 0.5 * rings) * 0.22 + 0.04 * grain
        img = base[None, None, :] * (0.85 + t[..., None]).astype(np.float32)
        # planks
        pw = rng.uniform(70, 160)
        seam = np.abs(((v / pw) % 1) - 0.5) > 0.49
        img[seam] *= 0.55
    elif family == "pinstripe":
        img = np.broadcast_to(c1, (h, w, 3)).copy()
        lo = float(u.min())
        pos = lo + np.cumsum(rng.uniform(15, 120, size=int((u.max() - lo) / 15) + 2))
        lw, alpha = rng.uniform(1.5, 10.0), rng.uniform(0.4, 1.0)
        near = np.abs(u[..., None] - pos[None, None, :]).min(-1)
        m = (alpha * np.clip(lw / 2 + 0.5 - near, 0, 1)).astype(np.float32)[..., None]
        img = img * (1 - m) + c2 * m
    elif family == "plaid":
        img = np.broadcast_to(c1, (h, w, 3)).copy()
        for _ in range(int(rng.integers(2, 4))):
            col = _colour(rng)
            p = rng.uniform(30, 90)
            bw = rng.uniform(0.1, 0.35)
            off = rng.uniform(0, 1)
            mu = ((((u / p) + off) % 1) < bw).astype(np.float32)[..., None]
            mv = ((((v / p) + off) % 1) < bw).astype(np.float32)[..., None]
            img = img * (1 - 0.5 * mu) + col * 0.5 * mu
            img = img * (1 - 0.5 * mv) + col * 0.5 * mv
    elif family == "floral":
        img = np.broadcast_to(c1, (h, w, 3)).copy()
        canvas = (img * 255).astype(np.uint8).copy()
        n = int(rng.integers(15, 60))
        petal_c = [tuple(int(x) for x in _colour(rng, (0.4, 0.9)) * 255) for _ in range(3)]
        leaf = tuple(int(x) for x in np.array(colorsys.hsv_to_rgb(rng.uniform(0.22, 0.4), 0.6, 0.5)) * 255)
        for _ in range(n):
            cx, cy = int(rng.uniform(0, w)), int(rng.uniform(0, h))
            r = int(rng.uniform(6, 22))
            col = petal_c[int(rng.integers(3))]
            k = int(rng.integers(4, 8))
            rot = rng.uniform(0, 360)
            lx, ly = int(cx + 1.6 * r * math.cos(rot)), int(cy + 1.6 * r * math.sin(rot))
            cv2.ellipse(canvas, (lx, ly), (r, max(r // 3, 2)), rot, 0, 360, leaf, -1, cv2.LINE_AA)
            for j in range(k):
                a = rot + 360 * j / k
                px = int(cx + 0.7 * r * math.cos(math.radians(a)))
                py = int(cy + 0.7 * r * math.sin(math.radians(a)))
                cv2.ellipse(canvas, (px, py), (max(r // 2, 2), max(r // 4, 1)), a, 0, 360, col, -1, cv2.LINE_AA)
            cv2.circle(canvas, (cx, cy), max(r // 4, 1), (230, 200, 60), -1, cv2.LINE_AA)
        img = canvas.astype(np.float32) / 255
    else:  # noise
        n1 = smooth_noise(rng, size, rng.uniform(8, 80), 5)[..., None]
        n2 = smooth_noise(rng, size, rng.uniform(4, 30), 3)[..., None]
        c3 = _colour(rng)
        t = np.clip(0.5 + 0.9 * n1, 0, 1)
        img = c1 * t + c2 * (1 - t) + 0.25 * (c3 - 0.5) * n2
    return _fabric(rng, np.clip(img, 0, 1).astype(np.float32), u, v, family)


def _doodle(rng: np.random.Generator, cloth: np.ndarray) -> np.ndarray:
    """``cloth`` printed with 4-14 flat painted lines 2-14 px wide: smooth curves, loops and straight bands,
    some crossing each other, of one colour across their width (rope is shaded across it and twisted)."""
    h, w = cloth.shape[:2]
    canvas = np.ascontiguousarray(cloth * 255).astype(np.uint8)
    for _ in range(int(rng.integers(4, 15))):
        col = tuple(int(x) for x in _colour(rng, (0.0, 0.9), (0.1, 0.95)) * 255)
        p = np.array([rng.uniform(-0.1, 1.1) * w, rng.uniform(-0.1, 1.1) * h])
        ang, n, step = rng.uniform(0, 2 * math.pi), int(rng.integers(15, 120)), 5.0
        bend = 0.0 if rng.random() < 0.3 else rng.uniform(0.005, 0.06)  # a straight band, or a curve
        turn, pts = 0.0, [p.copy()]
        for _ in range(n):
            turn = 0.9 * turn + rng.normal(0.0, bend)
            ang += turn
            p = p + step * np.array([math.cos(ang), math.sin(ang)])
            pts.append(p.copy())
        line = np.round(np.array(pts) * 8).astype(np.int32)  # 3 fractional bits
        ink = canvas.copy()
        cv2.polylines(ink, [line], False, col, int(rng.integers(2, 15)), cv2.LINE_AA, shift=3)
        a = rng.uniform(0.6, 1.0)  # printed ink lets some of the cloth through
        canvas = cv2.addWeighted(ink, a, canvas, 1.0 - a, 0.0)
    return canvas.astype(np.float32) / 255


def _fabric(rng: np.random.Generator, img: np.ndarray, u: np.ndarray, v: np.ndarray, family: str) -> np.ndarray:
    """Weave texture, wrinkles and a soft lighting gradient on a cloth."""
    h, w = img.shape[:2]
    if family != "wood":
        p = rng.uniform(2.5, 5.0)
        weave = np.sin(2 * np.pi * u / p) * np.sin(2 * np.pi * v / p)
        img = img * (1 + rng.uniform(0.02, 0.07) * weave[..., None])
        wr = smooth_noise(rng, (w, h), rng.uniform(40, 120), 3)
        img = img * (1 + rng.uniform(0.03, 0.12) * wr[..., None])
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    a = rng.uniform(0, 2 * np.pi)
    g = (math.cos(a) * (x - w / 2) + math.sin(a) * (y - h / 2)) / w
    img = img * (1 + rng.uniform(0.0, 0.3) * g[..., None])
    return np.clip(img, 0, 1).astype(np.float32)


def load_photos(folder: str | Path) -> list[Path]:
    """The image files in ``folder`` that OpenCV can read; raises :class:`ImageError` if there are none."""
    d = Path(folder)
    if not d.is_dir():
        raise ImageError(f"background folder {d} does not exist or is not a folder")
    files = sorted(p for p in d.iterdir() if p.suffix.lower() in _PHOTO_EXT and p.is_file())
    readable = [p for p in files if cv2.imread(str(p), cv2.IMREAD_COLOR) is not None]
    if not readable:
        raise ImageError(f"background folder {d} holds no readable image ({', '.join(sorted(_PHOTO_EXT))})")
    return readable


def photo_background(rng: np.random.Generator, photos: list[Path], size: tuple[int, int]) -> tuple[np.ndarray, str]:
    """A random crop of a random photo, resized to ``size``; returns the image and the photo's file name."""
    w, h = size
    path = photos[int(rng.integers(len(photos)))]
    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if bgr is None:
        raise ImageError(f"background photo {path} could not be read")
    ih, iw = bgr.shape[:2]
    scale = rng.uniform(0.5, 1.0)
    cw = max(8, int(min(iw, ih * w / h) * scale))
    ch = max(4, int(cw * h / w))
    x0 = int(rng.integers(0, max(iw - cw, 0) + 1))
    y0 = int(rng.integers(0, max(ih - ch, 0) + 1))
    crop = bgr[y0 : y0 + ch, x0 : x0 + cw]
    if rng.random() < 0.5:
        crop = crop[:, ::-1]
    img = cv2.resize(crop, (w, h), interpolation=cv2.INTER_AREA)
    return img[..., ::-1].astype(np.float32) / 255, path.name
