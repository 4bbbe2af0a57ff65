"""The seed's decoder on gradient maps painted from known ropes (tests/paint.py): diagrams, signs, geometry."""

from __future__ import annotations

import numpy as np
import pytest
from paint import loop_rope, paint, random_painted, two_ropes

from knotcore.diagram import End
from perception.decoder import DecodeResult, SeedDecoder, decode
from perception.encoding import BACKGROUND, colour
from perception.errors import PerceptionError
from perception.protocols import Box


def _same(result: DecodeResult, truth) -> bool:
    return result.scene is not None and result.scene.diagram.canonical() == truth.diagram.canonical()


def _scenes(kind: str, seed: int, want: int) -> list:
    """``want`` well-posed painted scenes of one kind: "one", "two-in" (4 ends in view) or "two-out"."""
    return random_painted(kind, seed, want)


def test_loop_is_read_exactly_with_geometry():
    p = paint([loop_rope()])
    r = decode(p.gradient, p.boxes, 1)
    assert r.ok and not r.warnings
    assert r.scene.code == p.scene.code == "U1- O1-"
    assert r.scene.seed_code == "1(0); 1 1"
    assert r.scene.source == "seed-decoder"
    st = r.scene.diagram.strands[0]
    assert (st.head, st.tail) == (End.FREE, End.FREE)
    truth, got = p.scene.crossings[1], r.scene.crossings[1]
    assert np.hypot(truth.centre[0] - got.centre[0], truth.centre[1] - got.centre[1]) < 3.0
    for a, b in ((truth.over, got.over), (truth.under, got.under)):
        assert np.dot(a.tangent, b.tangent) > 0.98
        assert abs(a.arc_length - b.arc_length) < 0.02 * p.scene.ropes[0].length
    rope = r.scene.ropes[0]
    assert abs(rope.width - 10.0) < 2.0
    assert abs(rope.length - p.scene.ropes[0].length) < 0.03 * p.scene.ropes[0].length
    assert np.hypot(*(rope.polyline[0] - p.scene.ropes[0].polyline[0])) < 6.0  # head at the head


def test_two_ropes_out_of_view():
    p = paint(two_ropes())
    r = decode(p.gradient, p.boxes, 2)
    assert _same(r, p.scene), (p.scene.code, r.scene and r.scene.code, r.warnings)
    assert r.scene.diagram.n_strands == 2
    for st in r.scene.diagram.strands:
        assert (st.head, st.tail) == (End.OUT_OF_VIEW, End.OUT_OF_VIEW)
    assert r.scene.seed_code.count("X") == 2


@pytest.mark.parametrize("kind, seed", [("one", 1), ("two-in", 2), ("two-out", 3)])
def test_random_scenes_recovered_exactly(kind, seed):
    scenes = _scenes(kind, seed, 6)
    got = [decode(p.gradient, p.boxes, 1 if kind == "one" else 2) for p in scenes]
    good = sum(_same(r, p.scene) for r, p in zip(got, scenes))
    assert good == len(scenes), [(p.scene.code, r.scene and r.scene.code, r.warnings) for r, p in zip(got, scenes)]
    assert sum(len(p.scene.crossings) for p in scenes) > 0


def test_box_order_does_not_matter_and_labels_map_boxes():
    p = _scenes("one", 4, 1)[0]
    boxes = list(reversed(p.boxes))
    r = decode(p.gradient, boxes, 1)
    assert _same(r, p.scene)
    assert sorted(r.labels) == list(range(len(boxes)))
    for i, label in r.labels.items():
        assert r.scene.crossings[label].box == boxes[i].xyxy


def test_noisy_gradient_map_still_reads():
    rng = np.random.default_rng(0)
    p = paint([loop_rope()])
    noisy = np.clip(p.gradient + rng.normal(0, 3.0, p.gradient.shape), 0, 255).astype(np.uint8)
    r = decode(noisy, p.boxes, 1)
    assert _same(r, p.scene)


def test_empty_table_gives_no_scene():
    g = np.empty((320, 640, 3), np.uint8)
    g[:] = BACKGROUND
    r = decode(g, [Box(10, 10, 40, 40)], 1)
    assert r.scene is None and "empty" in r.warnings[0]


def test_box_without_a_crossing_is_dropped_by_name():
    p = paint([loop_rope()])
    on_plain_rope = Box(60, 60, 100, 100)  # the head's straight stretch: one passage
    nowhere = Box(600, 280, 630, 310)
    outside = Box(700, 10, 730, 40)
    r = decode(p.gradient, [*p.boxes, on_plain_rope, nowhere, outside], 1)
    assert r.scene is not None and r.scene.code == "U1- O1-"
    assert r.dropped == (1, 2, 3)
    assert any(w.startswith("box 2 ") for w in r.warnings)
    assert any(w.startswith("box 3 ") and "no rope" in w for w in r.warnings)
    assert any(w.startswith("box 4 ") and "outside" in w for w in r.warnings)


def test_same_colour_cross_is_not_made_up():
    # two strips of one colour crossing: no W tells the passages apart, so no crossing is invented
    g = np.empty((320, 640, 3), np.uint8)
    g[:] = BACKGROUND
    g[150:160, 100:500] = colour(0.5, rope=0, n_ropes=1)
    g[60:250, 300:310] = colour(0.5, rope=0, n_ropes=1)
    g[150:160, 20:100] = colour(0.1, rope=0, n_ropes=1)
    r = decode(g, [Box(290, 140, 320, 170)], 1)
    assert r.dropped == (0,)
    assert r.scene is None or not r.scene.diagram.crossings


def test_tied_w_values_drop_the_crossings():
    p = paint([loop_rope()])
    r = SeedDecoder(tie=1e6)(p.gradient, p.boxes, 1)  # everything "ties"
    assert r.dropped == (0,)
    assert any(w.startswith("box 1: both passages have W") for w in r.warnings)
    assert r.scene is not None and not r.scene.diagram.crossings


def test_bad_input_raises():
    p = paint([loop_rope()])
    with pytest.raises(PerceptionError, match="uint8"):
        decode(p.gradient.astype(float), p.boxes, 1)
    with pytest.raises(PerceptionError, match="1 or 2 ropes"):
        decode(p.gradient, p.boxes, 3)
    with pytest.raises(PerceptionError, match="overlap"):
        decode(p.gradient, p.boxes, 1, overlap=np.zeros((5, 5)))


# ---------------------------------------------------------------------- on the synthetic generator's scenes
def _synth_case(kind: str, seed: int, crossings):
    synth = pytest.importorskip("perception.synth")
    s = synth.generate_scene(seed, kind=kind, crossings=crossings, split="test")
    return s, decode(s.gradient, [Box(*b) for b in s.boxes], 1 if kind == "one" else 2, overlap=s.overlap / 255.0)


@pytest.mark.parametrize("kind, seed", [("one", 11), ("two-out", 12), ("two-in", 13)])
def test_synthetic_ground_truth_decodes_exactly(kind, seed):
    s, r = _synth_case(kind, seed, (3, 6))
    assert r.ok, r.warnings
    assert r.scene.diagram.canonical() == s.scene.diagram.canonical(), (s.scene.code, r.scene.code, r.warnings)
    for st_true, st in zip(s.scene.diagram.strands, r.scene.diagram.strands):
        assert (st.head, st.tail) == (st_true.head, st_true.tail)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["one", "two-out", "two-in"])
def test_synthetic_ground_truth_many(kind):
    good = 0
    for seed in range(20):
        s, r = _synth_case(kind, 500 + seed, (0, 8))
        good += r.scene is not None and r.scene.diagram.canonical() == s.scene.diagram.canonical()
    assert good >= 19


def test_an_end_hidden_under_something_is_out_of_view():
    p = paint([loop_rope()])
    g = p.gradient.copy()
    g[:, :140] = BACKGROUND  # an occluder over the head: the rope's colour now starts well past s = 0
    r = decode(g, p.boxes, 1)
    st = r.scene.diagram.strands[0]
    assert (st.head, st.tail) == (End.OUT_OF_VIEW, End.FREE)
    assert any("head is away from the border" in w for w in r.warnings)
    assert r.scene.code == "... U1- O1-"
