"""Torch data sets over a synthetic data folder, with augmentation that is a pure function of (seed, epoch, index).

A *source* is anything with ``ids`` (a sequence of sample ids) and ``sample(id)`` returning an object with
the fields ``image`` (H, W, 3) uint8 RGB, ``gradient`` (H, W, 3) uint8, ``overlap`` (H, W) uint8 0/255,
``mask`` (H, W) uint8 instance ids, ``ends`` (H, W) uint8 0/255 and ``boxes`` (n, 4) float xyxy pixels:
:class:`perception.dataset.SynthDataset` is one, :class:`FolderSource` (a fast reader of the same folder
layout that skips the scene files) another.

Augmentation (``augment=True``) changes the photograph, not the labels: per-channel gain, brightness,
contrast, gamma and Gaussian noise; plus flips that keep the labels valid: a vertical flip for the
gradient task (the head of a rope is its end nearer the *left* edge, which a vertical flip keeps), vertical
and horizontal flips for the detector.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import torch
from torch.utils.data import Dataset

from perception.errors import PerceptionError
from perception.rope_maps import flip_direction

__all__ = [
    "Arrays",
    "Source",
    "FolderSource",
    "open_source",
    "GradientSamples",
    "DetectorSamples",
    "RopeSamples",
    "flip_direction",
    "collate_detector",
    "photometric",
]


@dataclass(frozen=True)
class Arrays:
    """One sample's arrays (see the module docstring for shapes)."""

    image: np.ndarray
    gradient: np.ndarray
    overlap: np.ndarray
    mask: np.ndarray
    ends: np.ndarray
    boxes: np.ndarray


class Source(Protocol):
    ids: Any

    def sample(self, sample_id: str) -> Any: ...


class FolderSource:
    """Reads DIR/images/{id}.png, gradient/, overlap/, masks/, ends/ and labels/{id}.txt (YOLO rows
    ``0 cx cy w h`` normalised) without parsing the scene files."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        if not (self.root / "images").is_dir():
            raise PerceptionError(f"{self.root} is not a data folder: it has no images/ folder")
        scenes = self.root / "scenes"  # a scene file is written last: it marks a complete sample
        listed = scenes.glob("*.json") if scenes.is_dir() else (self.root / "images").glob("*.png")
        self.ids = sorted(p.stem for p in listed)
        if not self.ids:
            raise PerceptionError(f"{self.root / 'images'} holds no .png images")

    def __len__(self) -> int:
        return len(self.ids)

    def _read(self, folder: str, sample_id: str, colour: bool) -> np.ndarray:
        import cv2

        path = self.root / folder / f"{sample_id}.png"
        a = cv2.imread(str(path), cv2.IMREAD_COLOR if colour else cv2.IMREAD_GRAYSCALE)
        if a is None:
            raise PerceptionError(f"cannot read {path}")
        return cv2.cvtColor(a, cv2.COLOR_BGR2RGB) if colour else a

    def scene(self, sample_id: str):
        """The true :class:`~perception.scene.Scene` of a sample (from scenes/{id}.json)."""
        from perception.scene import Scene

        path = self.root / "scenes" / f"{sample_id}.json"
        try:
            return Scene.from_json(path)
        except (OSError, ValueError) as e:
            raise PerceptionError(f"cannot read the scene {path}: {e}") from e

    def sample(self, sample_id: str, *, gradient: bool = True) -> Arrays:
        """One sample's arrays; ``gradient=False`` skips reading the gradient map (it is then all zeros)."""
        image = self._read("images", sample_id, True)
        h, w = image.shape[:2]
        boxes = np.zeros((0, 4))
        label = self.root / "labels" / f"{sample_id}.txt"
        if label.exists():
            rows = [r.split() for r in label.read_text().splitlines() if r.strip()]
            if rows:
                a = np.array([[float(v) for v in r[1:5]] for r in rows]).reshape(-1, 4)
                cx, cy, bw, bh = a[:, 0] * w, a[:, 1] * h, a[:, 2] * w, a[:, 3] * h
                boxes = np.stack([cx - bw / 2, cy - bh / 2, cx + bw / 2, cy + bh / 2], axis=1)
        return Arrays(
            image=image,
            gradient=self._read("gradient", sample_id, True) if gradient else np.zeros_like(image),
            overlap=self._read("overlap", sample_id, False),
            mask=self._read("masks", sample_id, False),
            ends=self._read("ends", sample_id, False),
            boxes=boxes,
        )


def open_source(root: str | Path) -> FolderSource:
    """The fast reader of a data folder written by :func:`perception.synth.write_dataset`."""
    return FolderSource(root)


def photometric(image: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A randomly re-lit copy of an (H, W, 3) uint8 image: channel gains, brightness, contrast, gamma, noise."""
    x = image.astype(np.float32) / 255.0
    x = x * rng.uniform(0.85, 1.15, size=3).astype(np.float32)
    mean = x.mean()
    x = (x - mean) * rng.uniform(0.75, 1.25) + mean + rng.uniform(-0.1, 0.1)
    x = np.clip(x, 0.0, 1.0) ** rng.uniform(0.8, 1.25)
    x = x + rng.normal(0.0, rng.uniform(0.0, 0.03), size=x.shape).astype(np.float32)
    return np.clip(x * 255.0 + 0.5, 0, 255).astype(np.uint8)


class _Samples(Dataset):
    def __init__(self, source: Source, *, augment: bool = False, seed: int = 0) -> None:
        self.source, self.augment, self.seed, self.epoch = source, augment, int(seed), 0
        self.ids = list(source.ids)

    def __len__(self) -> int:
        return len(self.ids)

    def set_epoch(self, epoch: int) -> None:
        """Choose the augmentation of every sample for this epoch (it depends on seed, epoch and index only)."""
        self.epoch = int(epoch)

    def _rng(self, index: int) -> np.random.Generator:
        return np.random.default_rng([self.seed, self.epoch, index])


def _chw(a: np.ndarray) -> torch.Tensor:
    a = np.ascontiguousarray(a)
    t = torch.from_numpy(a).float() / 255.0
    return t.permute(2, 0, 1).contiguous() if t.ndim == 3 else t[None]


class GradientSamples(_Samples):
    """Items for network 1: dict of float tensors ``image`` (3, H, W), ``gradient`` (3, H, W) in [0, 1],
    ``rope`` (1, H, W) 0/1 (mask > 0), ``overlap`` (1, H, W) 0/1 and ``ends`` (1, H, W) 0/1."""

    def __getitem__(self, index: int) -> dict[str, torch.Tensor]:
        s = self.source.sample(self.ids[index])
        image, gradient = s.image, s.gradient
        rope = (np.asarray(s.mask) > 0).astype(np.uint8) * 255
        overlap = (np.asarray(s.overlap) > 127).astype(np.uint8) * 255
        ends = (np.asarray(s.ends) > 127).astype(np.uint8) * 255
        if image.shape[:2] != gradient.shape[:2]:
            raise PerceptionError(f"sample {self.ids[index]}: image {image.shape} and gradient {gradient.shape} differ")
        if self.augment:
            rng = self._rng(index)
            image = photometric(image, rng)
            if rng.random() < 0.5:
                image, gradient, rope, overlap, ends = (a[::-1] for a in (image, gradient, rope, overlap, ends))
        return {
            "image": _chw(image),
            "gradient": _chw(gradient),
            "rope": _chw(rope),
            "overlap": _chw(overlap),
            "ends": _chw(ends),
        }


class DetectorSamples(_Samples):
    """Items for network 2: ``image`` (3, H, W) float in [0, 1] and ``boxes`` (n, 4) float xyxy pixels."""

    def __getitem__(self, index: int) -> dict[str, torch.Tensor]:
        s = self.source.sample(self.ids[index])
        image = s.image
        boxes = np.asarray(s.boxes, dtype=np.float32).reshape(-1, 4).copy()
        if self.augment:
            rng = self._rng(index)
            image = photometric(image, rng)
            h, w = image.shape[:2]
            if rng.random() < 0.5:
                image = image[:, ::-1]
                boxes[:, [0, 2]] = w - boxes[:, [2, 0]]
            if rng.random() < 0.5:
                image = image[::-1]
                boxes[:, [1, 3]] = h - boxes[:, [3, 1]]
        return {"image": _chw(image), "boxes": torch.from_numpy(boxes)}


class RopeSamples(_Samples):
    """Items for the tracing pipeline's network (:class:`~perception.nets.RopeNet`): float tensors ``image``
    (3, h, w), ``rope`` (1, h, w) 0/1, ``direction`` (2, h, w), ``overlap`` and ``ends`` (1, h, w) 0/1.

    The source must also have ``scene(id)`` (:class:`FolderSource` has), for the true direction map. With
    ``crop`` (side in px) a square is cut, centred on a rope pixel 80% of the time. Augmentation adds a
    random permutation of the colour channels (unseen rope and cloth colours), flips and transposes (all the
    maps are local, so any of them keeps the labels valid once the direction map is turned with them).
    """

    def __init__(self, source: Source, *, augment: bool = False, seed: int = 0, crop: int | None = None) -> None:
        super().__init__(source, augment=augment, seed=seed)
        self.crop = crop

    def __getitem__(self, index: int) -> dict[str, torch.Tensor]:
        from perception.rope_maps import RopeMaps

        sid = self.ids[index]
        s = self.source.sample(sid, gradient=False)
        maps = RopeMaps.from_truth(self.source.scene(sid), s.mask, s.overlap, s.ends)
        image = s.image
        planes = [maps.rope, maps.overlap > 0.5, maps.ends > 0.5]
        direction = maps.direction
        rng = self._rng(index)
        if self.crop:
            image, direction, planes = _crop(image, direction, planes, self.crop, rng)
        if self.augment:
            image = photometric(image, rng)
            image = image[..., rng.permutation(3)]
            hf, vf, tr = rng.random(3) < 0.5
            tr = tr and image.shape[0] == image.shape[1]
            direction = flip_direction(direction, horizontal=hf, vertical=vf, transpose=tr)

            def move(a: np.ndarray) -> np.ndarray:
                a = a[:, ::-1] if hf else a
                a = a[::-1] if vf else a
                return np.swapaxes(a, 0, 1) if tr else a

            image, direction, planes = move(image), move(direction), [move(p) for p in planes]
        t = {"image": _chw(image)}
        for name, p in zip(("rope", "overlap", "ends"), planes):
            t[name] = torch.from_numpy(np.ascontiguousarray(p, dtype=np.float32))[None]
        t["direction"] = torch.from_numpy(np.ascontiguousarray(direction, dtype=np.float32)).permute(2, 0, 1)
        return t


def _crop(image: np.ndarray, direction: np.ndarray, planes: list[np.ndarray], side: int, rng: np.random.Generator):
    h, w = image.shape[:2]
    if side > min(h, w):
        raise PerceptionError(f"crop {side} px is larger than the {w} x {h} image")
    ys, xs = np.nonzero(planes[0] > 0)
    if len(xs) and rng.random() < 0.8:
        k = int(rng.integers(len(xs)))
        cx, cy = int(xs[k]), int(ys[k])
    else:
        cx, cy = int(rng.integers(w)), int(rng.integers(h))
    x0 = min(max(0, cx - side // 2), w - side)
    y0 = min(max(0, cy - side // 2), h - side)
    win = (slice(y0, y0 + side), slice(x0, x0 + side))
    return image[win], direction[win], [p[win] for p in planes]


def collate_detector(items: list[dict[str, torch.Tensor]]) -> dict[str, Any]:
    """Stack the images (N, 3, H, W); keep the boxes as a list of (n_i, 4) tensors."""
    return {"image": torch.stack([i["image"] for i in items]), "boxes": [i["boxes"] for i in items]}
