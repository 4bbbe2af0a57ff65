"""Averaging a rope-maps model over flips of the image (perception.averaging) and the map algebra it uses."""

from __future__ import annotations

import numpy as np
import pytest
from paint import loop_rope, paint

from perception.averaging import FLIPS, FlipAveraged
from perception.cli import main
from perception.errors import PerceptionError
from perception.rope_maps import RopeMaps, doubled_angle, flip_direction
from perception.trace_pipeline import TracePipeline

H, W = 6, 10


def _maps(seed: int = 0) -> RopeMaps:
    rng = np.random.default_rng(seed)
    angle = rng.uniform(0, np.pi, (H, W))
    direction = doubled_angle(np.stack([np.cos(angle), np.sin(angle)], axis=-1)).astype(np.float32)
    rope, overlap, ends = rng.random((3, H, W)).astype(np.float32)
    return RopeMaps(rope, direction, overlap, ends)


def _local(image: np.ndarray) -> RopeMaps:
    """A rope-maps 'model' that reads each pixel's neighbourhood only, the same way in every orientation:
    rope, overlap and ends from the three channels, direction from the image gradient (structure tensor)."""
    f = image.astype(np.float32) / 255.0
    gy, gx = np.gradient(f[..., 0])
    jxx, jyy, jxy = gx * gx, gy * gy, gx * gy
    norm = jxx + jyy + 1e-6
    direction = np.stack([(jxx - jyy) / norm, 2 * jxy / norm], axis=-1)
    return RopeMaps(f[..., 0], direction, f[..., 1], f[..., 2])


def test_flipped_moves_every_map_and_turns_the_direction():
    m = _maps()
    h = m.flipped(horizontal=True)
    assert np.array_equal(h.rope, m.rope[:, ::-1]) and np.array_equal(h.ends, m.ends[:, ::-1])
    assert np.allclose(h.direction, flip_direction(m.direction, horizontal=True)[:, ::-1])
    v = m.flipped(vertical=True)
    assert np.array_equal(v.overlap, m.overlap[::-1])
    assert np.allclose(v.direction[0, 0], flip_direction(m.direction[-1, 0], vertical=True))
    both = m.flipped(horizontal=True, vertical=True)
    assert np.allclose(both.direction[0, 0], m.direction[-1, -1])  # a half turn keeps the axis
    for hf, vf in FLIPS:  # flipping twice gives the maps back
        again = m.flipped(horizontal=hf, vertical=vf).flipped(horizontal=hf, vertical=vf)
        assert all(np.allclose(getattr(again, k), getattr(m, k)) for k in ("rope", "direction", "overlap", "ends"))


def test_mean_averages_pixelwise_and_checks_its_input():
    a, b = _maps(1), _maps(2)
    m = RopeMaps.mean([a, b])
    assert np.allclose(m.rope, (a.rope + b.rope) / 2) and np.allclose(m.direction, (a.direction + b.direction) / 2)
    with pytest.raises(PerceptionError, match="no rope maps"):
        RopeMaps.mean([])
    small = RopeMaps(np.zeros((2, 3)), np.zeros((2, 3, 2)), np.zeros((2, 3)), np.zeros((2, 3)))
    with pytest.raises(PerceptionError, match="different shapes"):
        RopeMaps.mean([a, small])


def test_a_model_that_reads_alike_in_every_orientation_is_unchanged():
    image = paint([loop_rope()]).image.copy()
    image[..., 1] = np.arange(image.shape[1], dtype=np.uint8)[None, :] // 3  # something that is not symmetric
    direct, averaged = _local(image), FlipAveraged(_local)(image)
    for k in ("rope", "direction", "overlap", "ends"):
        assert np.allclose(getattr(averaged, k), getattr(direct, k), atol=1e-5), k


def test_what_depends_on_the_orientation_averages_out():
    def slanted(image: np.ndarray) -> RopeMaps:  # rope grows to the right; every rope at 45 degrees
        h, w = image.shape[:2]
        ramp = np.tile(np.linspace(0, 1, w, dtype=np.float32), (h, 1))
        direction = np.zeros((h, w, 2), np.float32)
        direction[..., 1] = 1.0  # (cos 90, sin 90): the axis at 45 degrees
        return RopeMaps(ramp, direction, ramp, ramp)

    m = FlipAveraged(slanted)(np.zeros((H, W, 3), np.uint8))
    assert np.allclose(m.rope, 0.5)
    assert np.allclose(m.direction, 0.0)  # the flips disagree: no direction left
    left_right = FlipAveraged(slanted, flips=[(False, False), (False, True)])(np.zeros((H, W, 3), np.uint8))
    assert np.allclose(left_right.rope, slanted(np.zeros((H, W, 3), np.uint8)).rope)  # an up-down flip keeps x


def test_bad_models_and_flips_are_refused():
    with pytest.raises(PerceptionError, match="at least one flip"):
        FlipAveraged(_local, flips=[])
    with pytest.raises(PerceptionError, match="repeat"):
        FlipAveraged(_local, flips=[(True, False), (True, False)])
    with pytest.raises(PerceptionError, match="returned ndarray"):
        FlipAveraged(lambda image: np.zeros(image.shape[:2]))(np.zeros((H, W, 3), np.uint8))
    with pytest.raises(PerceptionError, match=r"the rope maps are \(3, 5\)"):
        FlipAveraged(lambda image: _local(image[:3, :5]))(np.zeros((H, W, 3), np.uint8))


def test_the_default_pipeline_averages_the_shipped_model_with_its_decoder():
    plain = TracePipeline.default()
    averaged = TracePipeline.default(average_flips=True)
    assert isinstance(averaged.model, FlipAveraged) and not isinstance(plain.model, FlipAveraged)
    assert averaged.decoder == plain.decoder and averaged.model.config == plain.model.config
    image = paint([loop_rope()]).image
    maps = averaged.maps(image)
    assert maps.shape == image.shape[:2] and maps.rope.min() >= 0 and maps.rope.max() <= 1


def test_recognize_flips_needs_the_trace_method(tmp_path, capsys):
    import cv2

    path = tmp_path / "loop.png"
    cv2.imwrite(str(path), cv2.cvtColor(paint([loop_rope()]).image, cv2.COLOR_RGB2BGR))
    assert main(["recognize", str(path), "--method", "seed", "--flips"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--flips" in err[0] and "--method trace" in err[0]
    assert main(["recognize", str(path), "--flips", "--json"]) in (0, 1)  # runs; whatever it reads, it says
    assert '"code"' in capsys.readouterr().out
