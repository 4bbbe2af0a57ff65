"""The enclosure check: the regions a scene's drawn ropes enclose against the regions its diagram bounds."""

from __future__ import annotations

import numpy as np
import pytest

from knotcore.notation import parse
from perception.consistency import Region, bounded_regions, enclosed_regions, unexplained_regions, untraced_rope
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
