"""perception.synth: scenes by seed, exact crossing counts, ends, gradient maps, occlusion, boxes, splits."""

import time

import numpy as np
import pytest

from knotcore.diagram import End
from perception.encoding import TWO_ROPE_SPLIT, position_of_w, w_value
from perception.errors import ImageError, PerceptionError
from perception.scene import arc_lengths
from perception.synth import generate_scene
from perception.synth.backgrounds import TEST_FAMILIES, TRAIN_FAMILIES, WIDE_FAMILIES, WIDER_FAMILIES, procedural
from perception.synth.curves import footprint_half_length
from perception.synth.distractors import ROUND_DISTRACTORS, TEST_DISTRACTORS, TRAIN_DISTRACTORS, WIDE_DISTRACTORS
from perception.synth.truth import read_yolo, yolo_lines

CASES = [("one", 0, 1), ("one", 3, 2), ("two-out", 2, 3), ("two-in", 4, 4), ("two-out", 1, 5), ("one", 5, 6)]


@pytest.fixture(scope="module")
def scenes():
    return {(k, n, s): generate_scene(s, kind=k, crossings=n) for k, n, s in CASES}


def test_same_seed_same_scene():
    a, b = generate_scene(11, kind="two-in", crossings=2), generate_scene(11, kind="two-in", crossings=2)
    for f in ("image", "gradient", "overlap", "mask", "ends"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f
    assert a.scene.to_json() == b.scene.to_json() and a.meta == b.meta
    c = generate_scene(12, kind="two-in", crossings=2)
    assert not np.array_equal(a.image, c.image)


@pytest.mark.parametrize("case", CASES)
def test_crossing_count_and_ends(scenes, case):
    kind, n, _ = case
    sc = scenes[case]
    assert len(sc.scene.crossings) == n == len(sc.scene.diagram.crossings) == sc.meta["crossings"]
    assert sc.image.shape == (320, 640, 3) and sc.image.dtype == np.uint8
    assert sc.scene.diagram.n_strands == (1 if kind == "one" else 2)
    for rope, strand in zip(sc.scene.ropes, sc.scene.diagram.strands):
        p = rope.polyline
        if kind == "two-out":
            assert strand.head is End.OUT_OF_VIEW and strand.tail is End.OUT_OF_VIEW
            for q in (p[0], p[-1]):
                assert min(q[0], q[1], 639 - q[0], 319 - q[1]) < 1e-6
        else:
            assert strand.head is End.FREE and strand.tail is End.FREE
            assert min(p[:, 0].min(), p[:, 1].min(), 639 - p[:, 0].max(), 319 - p[:, 1].max()) >= 10
            for q in (p[0], p[-1]):
                assert sc.ends[int(round(q[1])), int(round(q[0]))] == 255
    if kind == "two-out":
        assert not sc.ends.any()


def _away_from_crossings(sc, r, s):
    for c in sc.scene.crossings.values():
        for ps in (c.over, c.under):
            ang = np.degrees(np.arccos(min(1.0, abs(np.dot(c.over.tangent, c.under.tangent)))))
            reach = footprint_half_length(16, 16, 90 - ang if ang > 90 else ang) + 8
            if ps.strand == r and abs(ps.arc_length - s) < reach:
                return False
    return True


@pytest.mark.parametrize("case", CASES)
def test_gradient_falls_from_head_to_tail(scenes, case):
    sc = scenes[case]
    n_enc = 1 if case[0] == "one" else 2
    w_map = w_value(sc.gradient, n_ropes=n_enc)
    for r, rope in enumerate(sc.scene.ropes):
        p = rope.polyline
        cum = arc_lengths(p)
        samples = np.arange(8.0, cum[-1] - 8.0, 16.0)
        ws = []
        for s in samples:
            x, y = np.interp(s, cum, p[:, 0]), np.interp(s, cum, p[:, 1])
            xi, yi = int(round(x)), int(round(y))
            if sc.mask[yi, xi] == r + 1 and _away_from_crossings(sc, r, s):
                ws.append(w_map[yi, xi])
        assert len(ws) >= 3
        assert np.all(np.diff(ws) < 0), ws
    if n_enc == 2:
        assert w_map[sc.mask == 1].min() > TWO_ROPE_SPLIT > w_map[sc.mask == 2].max()


@pytest.mark.parametrize("case", [c for c in CASES if c[1] > 0])
def test_over_rope_on_top_and_boxes(scenes, case):
    sc = scenes[case]
    n_enc = 1 if case[0] == "one" else 2
    lengths = [r.length for r in sc.scene.ropes]
    boxes = sc.boxes
    for c in sc.scene.crossings.values():
        x, y = c.centre
        xi, yi = int(round(x)), int(round(y))
        assert sc.mask[yi, xi] == c.over.strand + 1
        w = w_value(sc.gradient[yi, xi], n_ropes=n_enc)
        frac = position_of_w(w, rope=c.over.strand, n_ropes=n_enc)
        assert abs(frac - c.over.arc_length / lengths[c.over.strand]) < 0.03
        assert sc.overlap[yi, xi] == 255
        x0, y0, x1, y1 = c.box
        assert x0 <= x <= x1 and y0 <= y <= y1
    ys, xs = np.nonzero(sc.overlap)
    inside = (
        (xs[:, None] >= boxes[None, :, 0])
        & (xs[:, None] <= boxes[None, :, 2])
        & (ys[:, None] >= boxes[None, :, 1])
        & (ys[:, None] <= boxes[None, :, 3])
    )
    assert inside.any(axis=1).all()
    assert np.allclose(read_yolo(yolo_lines(sc.scene), (640, 320)), boxes, atol=1e-3)


def test_masks_agree(scenes):
    for sc in scenes.values():
        rope_px = sc.gradient[..., 0] < np.maximum(sc.gradient[..., 1], sc.gradient[..., 2])
        assert np.array_equal(rope_px, sc.mask > 0)
        assert set(np.unique(sc.overlap)) <= {0, 255}
        assert (sc.mask[sc.overlap > 0] > 0).all()


def test_splits_are_disjoint():
    assert not set(TRAIN_FAMILIES) & set(TEST_FAMILIES)
    assert not set(TRAIN_DISTRACTORS) & set(TEST_DISTRACTORS)
    for s in range(4):
        sc = generate_scene(100 + s, kind="one", crossings=(0, 1), split="test")
        assert sc.meta["background"] in TEST_FAMILIES
        assert set(sc.meta["distractors"]) <= set(TEST_DISTRACTORS)
        tr = generate_scene(200 + s, kind="one", crossings=(0, 1), split="train")
        assert tr.meta["background"] in TRAIN_FAMILIES
        assert set(tr.meta["distractors"]) <= set(TRAIN_DISTRACTORS)


def test_the_wide_training_split_adds_pinstripes_and_trays_and_nothing_held_out():
    wide_f, wide_d = set(TRAIN_FAMILIES + WIDE_FAMILIES), set(TRAIN_DISTRACTORS + WIDE_DISTRACTORS)
    assert not wide_f & set(TEST_FAMILIES) and not wide_d & set(TEST_DISTRACTORS)
    seen_f, seen_d = set(), set()
    for s in range(16):
        sc = generate_scene(300 + s, kind="one", crossings=(0, 1), split="train-wide")
        seen_f.add(sc.meta["background"])
        seen_d.update(sc.meta["distractors"])
    assert seen_f <= wide_f and seen_d <= wide_d
    assert set(WIDE_FAMILIES) & seen_f and set(WIDE_DISTRACTORS) & seen_d  # the additions are drawn
    # the plain training split is unchanged by them (its datasets reproduce)
    assert generate_scene(200, kind="one", crossings=(0, 1), split="train").meta["background"] in TRAIN_FAMILIES
    with pytest.raises(PerceptionError, match="split must be one of"):
        generate_scene(1, split="wide")


def test_the_round_training_split_adds_plates_and_tape_and_nothing_held_out():
    """Round objects with rims (not cans, not mugs) on the train-wide cloths, both drawn; a roll of tape shows
    the cloth in its hole (no coverage at its centre), a plate covers its middle."""
    from perception.synth.distractors import draw_object

    allowed = set(TRAIN_DISTRACTORS + WIDE_DISTRACTORS + ROUND_DISTRACTORS)
    assert not allowed & set(TEST_DISTRACTORS)
    seen = []
    for s in range(10):
        sc = generate_scene(400 + s, kind="one", crossings=(0, 1), split="train-round")
        assert sc.meta["background"] in TRAIN_FAMILIES + WIDE_FAMILIES
        seen += sc.meta["distractors"]
    assert set(seen) <= allowed and set(ROUND_DISTRACTORS) <= set(seen)
    rng = np.random.default_rng(0)
    rgb, cov, _ = draw_object(rng, "tape")
    c = cov.shape[0] // 2
    assert cov[c, c] == 0 and cov.max() == 1 and rgb.shape == cov.shape + (3,)
    _, cov, _ = draw_object(rng, "plate")
    assert cov[cov.shape[0] // 2, cov.shape[0] // 2] == 1


def test_photo_backgrounds(tmp_path):
    import cv2

    photo = np.zeros((200, 300, 3), np.uint8)
    photo[:, :150] = (0, 0, 255)
    cv2.imwrite(str(tmp_path / "red_blue.png"), photo)
    (tmp_path / "notes.txt").write_text("not an image")
    sc = generate_scene(3, kind="one", crossings=1, backgrounds=tmp_path)
    assert sc.meta["background"] == "photo:red_blue.png"
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "broken.png").write_bytes(b"not a png")
    with pytest.raises(ImageError, match="no readable image"):
        generate_scene(3, kind="one", crossings=1, backgrounds=empty)


def test_bad_options_are_refused():
    with pytest.raises(PerceptionError, match="kind"):
        generate_scene(0, kind="three")
    with pytest.raises(PerceptionError, match="0..8"):
        generate_scene(0, crossings=9)
    with pytest.raises(PerceptionError, match="split"):
        generate_scene(0, split="val")


def test_speed_report(capsys):
    t = time.perf_counter()
    n = 4
    for s in range(n):
        generate_scene(300 + s, kind="one" if s % 2 else "two-out", crossings=(0, 4))
    ms = (time.perf_counter() - t) / n * 1000
    with capsys.disabled():
        print(f"\nsynth: {ms:.0f} ms per scene (0-4 crossings)")
    assert ms > 0


def test_the_wider_split_adds_doodled_cloth_half_the_time_and_nothing_held_out():
    wider = set(TRAIN_FAMILIES + WIDE_FAMILIES + WIDER_FAMILIES)
    assert not wider & set(TEST_FAMILIES)
    fams = [generate_scene(400 + s, kind="one", crossings=(0, 1), split="train-wider").meta["background"]
            for s in range(16)]  # fmt: skip
    assert set(fams) <= wider and 4 <= fams.count("doodle") <= 12
    a, b = (
        procedural(np.random.default_rng(5), "doodle", (160, 80)),
        procedural(np.random.default_rng(5), "doodle", (160, 80)),
    )
    assert np.array_equal(a, b) and a.shape == (80, 160, 3) and a.dtype == np.float32
    # painted lines over a cloth: the doodled cloth is the plain one with strokes on it
    from perception.synth.backgrounds import _doodle

    grey = np.full((80, 160, 3), 0.5, np.float32)
    d = _doodle(np.random.default_rng(1), grey)
    changed = np.abs(d - grey).max(-1) > 0.05
    assert 0.01 < changed.mean() < 0.8
