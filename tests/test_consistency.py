"""The enclosure check: the regions a scene's drawn ropes enclose against the regions its diagram bounds."""

from __future__ import annotations

import numpy as np
import pytest

from knotcore.notation import parse
from perception.consistency import (
    Region,
    bounded_regions,
    enclosed_regions,
    passed_eyes,
    unexplained_regions,
    untraced_rope,
)
from perception.scene import Scene


def _loop(a: float = 30.0, b: float = 80.0, *, crossing: bool = True, gap: float = 0.02) -> np.ndarray:
    """A rope with one curl (a prolate trochoid about (300, 160)); with ``crossing`` False the curl is gone
    round the other way, so the rope comes to the crossing twice and turns back each time (a touch), ``gap``
    (in the curve's parameter) short of it."""
    t = np.linspace(-np.pi, np.pi, 400)
    p = np.column_stack([300 + a * t - b * np.sin(t), 160 + b * np.cos(t), 5.0 * (t + np.pi)])
    if crossing:
        return p
    lo, hi = 1.0, 3.0  # where a t = b sin t: the crossing's parameter
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if a * mid < b * np.sin(mid) else (lo, mid)
    return np.vstack([p[t < -lo - gap], p[np.abs(t) < lo - gap][::-1], p[t > lo + gap]])


def test_bounded_regions_is_eulers_count():
    assert bounded_regions(parse("-")) == 0
    assert bounded_regions(parse("O1+ U1+")) == 1  # a loop
    assert bounded_regions(parse("U1+ O2+ U3+ O1+ U2+ O3+")) == 3  # a trefoil's three lobes
    assert bounded_regions(parse("O1- O2+ | U1- U2+")) == 1  # two ropes, an R2 bigon
    assert bounded_regions(parse("O1+ U1+ | -")) == 1  # a loop beside a rope that crosses nothing


def test_a_loop_read_as_a_crossing_is_explained():
    scene = Scene.from_polylines([_loop()], widths=[10.0])
    assert len(scene.diagram) == 1
    regions = enclosed_regions(scene)
    assert len(regions) == bounded_regions(scene.diagram) >= 1
    assert unexplained_regions(scene) == []


def test_a_loop_traced_as_a_touch_is_unexplained():
    scene = Scene.from_polylines([_loop(crossing=False)], widths=[10.0])
    assert len(scene.diagram) == 0
    found = unexplained_regions(scene)
    assert len(found) == 1
    region = found[0]
    assert isinstance(region, Region)
    assert region.area == enclosed_regions(Scene.from_polylines([_loop()], widths=[10.0]))[0].area
    assert region.centre == pytest.approx((300.0, 183.0), abs=3.0)


def test_small_regions_and_regions_at_the_border_are_not_counted():
    scene = Scene.from_polylines([_loop(10.0, 24.0, crossing=False)], widths=[10.0])
    assert len(scene.diagram) == 0
    assert len(enclosed_regions(scene, min_area=0.0)) == 1
    assert enclosed_regions(scene) == []  # smaller than MIN_REGION rope widths squared
    # a rope that runs out of view at the top and comes back: what it holds touches the border
    u = np.array([[100.0, -10.0, 0.0], [100.0, 150.0, 0.0], [200.0, 150.0, 0.0], [200.0, -10.0, 0.0]])
    assert enclosed_regions(Scene.from_polylines([u], widths=[10.0])) == []


def test_an_untraced_rope_mask_of_another_size_is_refused():
    scene = Scene.from_polylines([_loop()], widths=[10.0])
    with pytest.raises(ValueError, match="image size"):
        untraced_rope(scene, np.zeros((100, 100), bool))
    assert untraced_rope(scene, np.zeros((320, 640), bool)) == []


def _mask(polyline: np.ndarray, width: int = 10) -> np.ndarray:
    """The rope mask of a polyline drawn ``width`` px wide on a 640 x 320 image."""
    import cv2

    mask = np.zeros((320, 640), np.uint8)
    cv2.polylines(mask, [np.round(polyline[:, :2]).astype(np.int32)], False, 1, width)
    return mask


def test_an_eye_no_trace_goes_round_is_reported():
    """The rope map of a curl has a hole (its eye); a reading whose rope runs straight past it does not go round
    it, the curl's own reading does."""
    curl = _loop()
    mask = _mask(curl)
    straight = Scene.from_polylines([curl[[0, -1]]], widths=[10.0])  # from the curl's start to its end
    found = passed_eyes(straight, mask)
    assert len(found) == 1
    assert found[0].centre == pytest.approx((300.0, 170.0), abs=15.0)
    assert found[0].area > 1000  # the eye: the curl's 2 x 80 px loop less the rope
    assert passed_eyes(Scene.from_polylines([curl], widths=[10.0]), mask) == []
    assert passed_eyes(straight, mask, min_area=found[0].area / 100 + 1) == []  # smaller than asked for
    with pytest.raises(ValueError, match="image size"):
        passed_eyes(straight, mask[:100])


def test_a_hole_in_rope_the_reading_does_not_hold_is_not_its_eye():
    """A ring of rope map apart from the traced rope (a can's rim the reading dropped) has a hole, not an eye."""
    import cv2

    line = np.array([[100.0, 250.0, 0.0], [500.0, 250.0, 0.0]])
    mask = _mask(line)
    cv2.circle(mask, (300, 100), 30, 1, 10)
    assert passed_eyes(Scene.from_polylines([line], widths=[10.0]), mask) == []


def test_the_tracer_reports_an_eye_it_passed_by():
    """A small curl's loop cut out as a waver (``min_loop`` set above its length): the eye is left, reported."""
    from perception.rope_maps import RopeMaps
    from perception.tracer import TraceDecoder

    curl = _loop(10.0, 24.0)
    truth = Scene.from_polylines([curl], widths=[10.0])
    mask = _mask(curl).astype(np.float32)
    maps = RopeMaps.from_truth(truth, mask, np.zeros_like(mask), np.zeros_like(mask))
    read = TraceDecoder()(maps)
    assert len(read.scene.crossings) == 1 and read.details["eyes"] == ()
    cut = TraceDecoder(min_loop=15.0)(maps)
    assert len(cut.scene.crossings) == 0
    assert len(cut.details["eyes"]) == 1
    assert cut.details["eyes"][0] == pytest.approx((300.0, 169.0), abs=5.0)
    assert any("no traced rope goes round it" in w for w in cut.warnings)
    assert TraceDecoder(min_loop=15.0, min_eye=0)(maps).details["eyes"] == ()  # not checked


def test_the_annotated_picture_rings_the_doubts():
    from perception.annotate import annotate
    from perception.decoder import DecodeResult

    line = np.array([[100.0, 200.0, 0.0], [500.0, 200.0, 0.0]])
    scene = Scene.from_polylines([line], widths=[10.0])
    image = np.full((320, 640, 3), 90, np.uint8)
    plain = annotate(image, DecodeResult(scene, ()))
    ringed = annotate(image, DecodeResult(scene, (), details={"unexplained": ((300.0, 100.0),), "untraced": ()}))
    assert plain.shape == ringed.shape
    for x0 in (0, 644):  # both panels, the ring 12 px round the centre
        assert tuple(ringed[100, x0 + 312]) == (255, 60, 200) and tuple(plain[100, x0 + 312]) != (255, 60, 200)
