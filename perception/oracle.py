"""Oracles: the plug-in parts answered from synthetic ground truth, so each stage can be tested on its own.

A *sample* is anything with the fields of a :class:`perception.synth.SynthScene` or a
:class:`perception.dataset.SynthDataset` sample: ``image`` (H, W, 3) uint8, ``gradient`` (H, W, 3) uint8,
``overlap`` and ``ends`` (H, W) uint8 0/255 (or floats in [0, 1]), ``boxes`` (n, 4) xyxy and ``scene``
(the true :class:`~perception.scene.Scene`). An oracle holds one or many samples and finds the one an image
belongs to by its exact pixels, so ``OracleGradient(samples)`` serves a whole data set; an image it does not
know raises :class:`~perception.errors.PerceptionError`.

- :class:`OracleGradient` (a :class:`~perception.protocols.GradientMapper`): the true maps;
- :class:`OracleDetector` (a :class:`~perception.protocols.CrossingDetector`): the true boxes;
- :class:`OracleRopeMaps` (a :class:`~perception.protocols.RopeMapper`): the true local rope maps;
- :class:`OracleRecognizer` (a :class:`~perception.protocols.SceneRecognizer`): the true scene.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from perception.errors import PerceptionError
from perception.protocols import Box, GradientOutput, boxes_from_array
from perception.scene import Scene

__all__ = [
    "OracleGradient",
    "OracleDetector",
    "OracleRopeMaps",
    "OracleRecognizer",
    "image_key",
    "FolderSample",
    "load_folder_sample",
]


def image_key(image: np.ndarray) -> str:
    """A key for an image's exact pixels (shape and bytes)."""
    a = np.ascontiguousarray(np.asarray(image, dtype=np.uint8))
    return hashlib.sha1(repr(a.shape).encode() + a.tobytes()).hexdigest()


class _Oracle:
    def __init__(self, samples: Any | Iterable[Any]) -> None:
        items = [samples] if hasattr(samples, "image") else list(samples)
        if not items:
            raise PerceptionError("an oracle needs at least one ground-truth sample")
        self._by_key: dict[str, Any] = {}
        for s in items:
            for name in ("image", "gradient", "boxes", "scene"):
                if not hasattr(s, name):
                    raise PerceptionError(
                        f"a ground-truth sample needs the field {name!r}; {type(s).__name__} lacks it"
                    )
            self._by_key[image_key(s.image)] = s

    def __len__(self) -> int:
        return len(self._by_key)

    def sample_for(self, image: np.ndarray) -> Any:
        """The ground-truth sample whose image is exactly ``image``."""
        s = self._by_key.get(image_key(image))
        if s is None:
            raise PerceptionError(
                f"the oracle holds no ground truth for this image ({np.shape(image)}); it knows {len(self)} image(s)"
            )
        return s


def _unit(m: Any) -> np.ndarray | None:
    if m is None:
        return None
    a = np.asarray(m)
    return a.astype(float) / 255.0 if a.dtype == np.uint8 else a.astype(float)


class OracleGradient(_Oracle):
    """The true gradient, overlap and end maps of a known image."""

    def __call__(self, image: np.ndarray) -> GradientOutput:
        s = self.sample_for(image)
        return GradientOutput(
            np.asarray(s.gradient, dtype=np.uint8), _unit(getattr(s, "overlap", None)), _unit(getattr(s, "ends", None))
        )


class OracleDetector(_Oracle):
    """The true crossing boxes of a known image (confidence 1)."""

    def __call__(self, image: np.ndarray) -> list[Box]:
        return boxes_from_array(self.sample_for(image).boxes)


class OracleRopeMaps(_Oracle):
    """The true rope maps (:class:`~perception.rope_maps.RopeMaps`) of a known image, from the sample's
    ``scene`` and its ``mask`` (else the non-background pixels of its gradient map), ``overlap`` (else
    drawn from the scene) and ``ends`` (else empty)."""

    def __call__(self, image: np.ndarray):
        from perception.encoding import rope_pixels
        from perception.rope_maps import RopeMaps, overlap_map

        s = self.sample_for(image)
        mask = getattr(s, "mask", None)
        mask = rope_pixels(np.asarray(s.gradient, np.uint8)) if mask is None else mask
        shape = np.shape(mask)
        overlap, ends = (getattr(s, k, None) for k in ("overlap", "ends"))
        overlap = overlap_map(s.scene, shape) if overlap is None else overlap
        ends = np.zeros(shape, np.float32) if ends is None else ends
        return RopeMaps.from_truth(s.scene, mask, overlap, ends)


class OracleRecognizer(_Oracle):
    """The true scene of a known image."""

    def __call__(self, image: np.ndarray) -> Scene:
        return self.sample_for(image).scene


@dataclass(frozen=True)
class FolderSample:
    """One sample read from a synthetic data folder (the fields an oracle needs)."""

    id: str
    image: np.ndarray
    gradient: np.ndarray
    overlap: np.ndarray | None
    ends: np.ndarray | None
    boxes: np.ndarray
    scene: Scene
    mask: np.ndarray | None = None


def load_folder_sample(root: str | Path, sample_id: str) -> FolderSample:
    """Sample ``sample_id`` of a data folder: DIR/images/{id}.png, gradient/, overlap/, ends/, scenes/{id}.json.

    The boxes are the true scene's crossing boxes in label order.
    """
    import cv2

    root = Path(root)
    if not root.is_dir():
        raise PerceptionError(f"no data folder {root}")

    def read(folder: str, colour: bool, required: bool) -> np.ndarray | None:
        path = root / folder / f"{sample_id}.png"
        if not path.exists():
            if required:
                raise PerceptionError(f"the data folder has no {folder}/{sample_id}.png")
            return None
        a = cv2.imread(str(path), cv2.IMREAD_COLOR if colour else cv2.IMREAD_GRAYSCALE)
        if a is None:
            raise PerceptionError(f"cannot read {path}")
        return cv2.cvtColor(a, cv2.COLOR_BGR2RGB) if colour else a

    scene_path = root / "scenes" / f"{sample_id}.json"
    if not scene_path.exists():
        raise PerceptionError(f"the data folder {root} has no scenes/{sample_id}.json")
    scene = Scene.from_json(scene_path)
    boxes = np.array([c.box for c in sorted(scene.crossings.values(), key=lambda c: c.label)], float).reshape(-1, 4)
    return FolderSample(
        sample_id,
        read("images", True, True),
        read("gradient", True, True),
        read("overlap", False, False),
        read("ends", False, False),
        boxes,
        scene,
        read("masks", False, False),
    )
