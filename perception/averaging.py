"""Test-time averaging of a rope-maps model over flips of the image.

The rope maps are local and the shipped networks were trained on flipped images
(:class:`~perception.training.data.RopeSamples`), so a network's maps of a flipped image, flipped back, are
another honest reading of the same image. :class:`FlipAveraged` averages the readings of the image as it is,
mirrored left-right, upside down and both: a passage that one reading blurs at a tight crossing is often
clear in the others. It costs one network run per flip (about 2x the latency of the tracing pipeline).
On the simulated camera's frames it read more diagrams right (docs/tracing.md, "Averaging over flips"); on
the synthetic benchmark scenes it did not, so the perception benchmark's ``trace`` does not use it.
Transposes are left out: they change how a 640x320 image meets the network's 2x pooling and read worse.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from perception.errors import PerceptionError
from perception.protocols import RopeMapper
from perception.rope_maps import RopeMaps

__all__ = ["FlipAveraged", "FLIPS"]

#: the (horizontal, vertical) flips :class:`FlipAveraged` reads by default: the image as it is, mirrored
#: left-right, upside down and both
FLIPS: tuple[tuple[bool, bool], ...] = ((False, False), (True, False), (False, True), (True, True))


class FlipAveraged:
    """A :class:`~perception.protocols.RopeMapper` that runs ``model`` on flips of the image and returns
    the mean of its maps, each flipped back (:meth:`RopeMaps.flipped`, :meth:`RopeMaps.mean`).

    ``flips`` are (horizontal, vertical) pairs, :data:`FLIPS` by default. ``config`` passes the model's
    (the weights' JSON), so the pipeline still finds the decoder settings tuned with it."""

    def __init__(self, model: RopeMapper, flips: Sequence[tuple[bool, bool]] = FLIPS) -> None:
        flips = tuple((bool(h), bool(v)) for h, v in flips)
        if not flips:
            raise PerceptionError("FlipAveraged needs at least one flip, got none")
        if len(set(flips)) != len(flips):
            raise PerceptionError(f"FlipAveraged's flips repeat: {flips}")
        self.model = model
        self.flips = flips
        self.config = getattr(model, "config", {})

    def __call__(self, image: np.ndarray) -> RopeMaps:
        """The mean of the model's maps of the flipped images, flipped back to ``image``."""
        image = np.asarray(image)
        readings = []
        for horizontal, vertical in self.flips:
            view = image[:, ::-1] if horizontal else image
            view = np.ascontiguousarray(view[::-1] if vertical else view)
            maps = self.model(view)
            if not isinstance(maps, RopeMaps):
                raise PerceptionError(f"the rope-maps model returned {type(maps).__name__}, expected RopeMaps")
            if maps.shape != image.shape[:2]:
                raise PerceptionError(f"the rope maps are {maps.shape}, the image {image.shape[:2]}")
            readings.append(maps.flipped(horizontal=horizontal, vertical=vertical))
        return RopeMaps.mean(readings)

    def __repr__(self) -> str:
        return f"FlipAveraged({self.model!r}, flips={self.flips})"
