"""The tracing pipeline (beyond the seed): image -> local rope maps (one network) -> traced diagram.

:class:`TracePipeline` runs a rope-maps model (:class:`~perception.protocols.RopeMapper`, the shipped
:class:`~perception.nets.RopeNet` by default) and the :class:`~perception.tracer.TraceDecoder`. One model
serves one and two ropes: the rope count comes out of the tracing, and the scene-type rules of
:mod:`perception.pipeline` are still reported (on the rope and end maps) in ``details["scene_type"]``.
The result has the same form as :class:`~perception.pipeline.Pipeline`'s, so the benchmark, the
annotated pictures and the robot loop take either: ``details["boxes"]`` holds each decoded crossing's box
(confidence 1) and ``labels`` maps box index to crossing label.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from perception.decoder import DecodeResult
from perception.errors import PerceptionError
from perception.images import check_image
from perception.pipeline import RULES, decide_scene_type
from perception.protocols import RopeMapper
from perception.rope_maps import RopeMaps
from perception.tracer import TraceDecoder, check_rope_count

__all__ = ["TracePipeline", "decoder_for"]


def decoder_for(config: dict[str, Any]) -> TraceDecoder:
    """The tracing decoder with the settings a rope-maps model's config names (``decoder``), else the defaults."""
    from perception.errors import WeightsError

    settings = config.get("decoder") or {}
    try:
        return TraceDecoder(**settings)
    except TypeError as e:
        raise WeightsError(f"the rope-maps config's decoder settings {settings} do not fit TraceDecoder: {e}") from e


class TracePipeline:
    """Image -> :class:`~perception.decoder.DecodeResult` by the rope maps and tracing.

    Parameters
    ----------
    model
        A :class:`~perception.protocols.RopeMapper` (image -> :class:`~perception.rope_maps.RopeMaps`).
    decoder
        The tracing decoder; :class:`~perception.tracer.TraceDecoder` with its defaults when omitted.
    rule
        The scene-type rule reported (``"extended"`` or ``"seed"``); it chooses nothing here.
    size
        The (width, height) images must have; ``None`` (default) accepts any size.
    ropes_in_view
        How many ropes are in view, when the caller knows it (a robot knows what lies on its table); the
        decoder then traces again with other settings when it finds another number
        (:meth:`~perception.tracer.TraceDecoder.__call__`). ``None`` (default): the tracing finds the count.
    """

    def __init__(
        self,
        model: RopeMapper,
        decoder: TraceDecoder | None = None,
        *,
        rule: str = "extended",
        size: tuple[int, int] | None = None,
        ropes_in_view: int | None = None,
    ) -> None:
        if rule not in RULES:
            raise PerceptionError(f"unknown scene-type rule {rule!r}; expected one of {RULES}")
        check_rope_count(ropes_in_view, "ropes_in_view")
        self.ropes_in_view = ropes_in_view
        self.model = model
        self.decoder = decoder if decoder is not None else TraceDecoder()
        self.rule = rule
        self.size = size

    @classmethod
    def default(
        cls, *, rule: str = "extended", weights: str | Path | None = None, average_flips: bool = False
    ) -> TracePipeline:
        """The shipped rope-maps model (``perception/weights/rope.pt``, or the ``weights`` file given) and the
        decoder settings tuned with it on the validation images (its JSON's ``decoder``); raises WeightsError
        if missing or bad. ``average_flips``: read the mean of the model's maps of four flips of the image
        (:class:`~perception.averaging.FlipAveraged`; slower, better on the simulated camera's frames)."""
        from perception.averaging import FlipAveraged
        from perception.models import load_rope_model

        model = load_rope_model(weights)
        decoder = decoder_for(model.config)
        return cls(FlipAveraged(model) if average_flips else model, decoder, rule=rule)

    def maps(self, image: np.ndarray) -> RopeMaps:
        """The model's maps of an image, checked."""
        maps = self.model(image)
        if not isinstance(maps, RopeMaps):
            raise PerceptionError(f"the rope-maps model returned {type(maps).__name__}, expected RopeMaps")
        if maps.shape != np.shape(image)[:2]:
            raise PerceptionError(f"the rope maps are {maps.shape}, the image {np.shape(image)[:2]}")
        return maps

    def __call__(self, image: np.ndarray) -> DecodeResult:
        """Recognise the scene in an (H, W, 3) uint8 RGB image."""
        image, notes = check_image(image, size=self.size)
        maps = self.maps(image)
        decision = decide_scene_type(maps.rope > self.decoder.threshold, maps.ends, rule=self.rule)
        known = self.ropes_in_view
        result = self.decoder(maps, ropes=known) if known is not None else self.decoder(maps)
        details: dict[str, Any] = dict(result.details)
        labels: dict[int, int] = {}
        boxes: list[tuple[float, ...]] = []
        if result.scene is not None:
            for k, c in enumerate(sorted(result.scene.crossings.values(), key=lambda c: c.label)):
                labels[k] = c.label
                boxes.append(tuple(float(v) for v in c.box) + (1.0,))
            details["n_ropes"] = result.scene.diagram.n_strands
        details.update(scene_type=decision.to_json(), boxes=boxes, rope_maps=maps)
        return dataclasses.replace(result, warnings=tuple(notes) + result.warnings, labels=labels, details=details)
