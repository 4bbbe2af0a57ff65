"""Write the example pictures of docs/synthetic.md to docs/img/synth/ (.venv/bin/python docs/make_synth_pictures.py)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from perception.synth import generate_scene

OUT = Path(__file__).parent / "img" / "synth"
EXAMPLES = [
    ("one-train", dict(kind="one", crossings=3, split="train"), 4),
    ("two-out-train", dict(kind="two-out", crossings=3, split="train"), 2),
    ("one-wider", dict(kind="one", crossings=3, split="train-wider"), 4),
    ("two-in-test", dict(kind="two-in", crossings=4, split="test"), 3),
    ("one-test", dict(kind="one", crossings=5, split="test"), 8),
]


def panel(sc) -> np.ndarray:
    """Image and gradient map on top; overlap map with the crossing boxes and the instance mask below."""
    ov = np.dstack([sc.overlap] * 3).copy()
    ov[sc.ends > 0] = (255, 200, 0)
    for x0, y0, x1, y1 in sc.boxes:
        cv2.rectangle(ov, (int(x0), int(y0)), (int(x1), int(y1)), (0, 255, 255), 1)
    mask = np.zeros_like(sc.image)
    for k, col in enumerate([(230, 230, 230), (120, 160, 255)], start=1):
        mask[sc.mask == k] = col
    top = np.hstack([sc.image, sc.gradient])
    bottom = np.hstack([ov, mask])
    return np.vstack([top, bottom])


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    for name, opts, seed in EXAMPLES:
        sc = generate_scene(seed, **opts)
        cv2.imwrite(str(OUT / f"{name}.png"), panel(sc)[..., ::-1])
        print(name, sc.scene.code, sc.meta["background"], sc.meta["distractors"])


if __name__ == "__main__":
    main()
