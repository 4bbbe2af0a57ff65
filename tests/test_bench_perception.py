"""The perception benchmark's metrics (bench/bench_perception.py) on a few synthetic scenes with the oracles."""

from __future__ import annotations

import numpy as np
import pytest
from bench_module import load_bench

from perception.oracle import OracleDetector, OracleGradient, OracleRopeMaps


@pytest.fixture(scope="module")
def bench():
    return load_bench("bench_perception")


@pytest.fixture(scope="module")
def scenes():
    synth = pytest.importorskip("perception.synth")
    return [
        ("one", synth.generate_scene(21, kind="one", crossings=2, split="test")),
        ("two-in", synth.generate_scene(22, kind="two-in", crossings=2, split="test")),
    ]


def test_matching_is_greedy_by_confidence(bench):
    truth = np.array([[0, 0, 10, 10], [20, 0, 30, 10]], float)
    pred = np.array([[1, 0, 11, 10], [0, 0, 10, 10], [50, 50, 60, 60]], float)
    assert bench.match_boxes(pred, [0.5, 0.9, 0.99], truth) == {1: 0}  # the better box takes truth 0 first
    assert bench.match_boxes(pred[:0], [], truth) == {}
    assert bench.over_is_right((1.0, 0.1), (-1.0, 0.0), (0.0, 1.0))  # direction, not orientation, counts
    assert not bench.over_is_right((0.1, 1.0), (1.0, 0.0), (0.0, -1.0))


def test_oracle_and_mixed_configurations_are_exact(bench, scenes):
    rows = {c: [] for c in bench.CONFIGS}
    for kind, s in scenes:
        truth = bench._Truth(s)
        runs = {"oracle": bench.run_oracle_timed(truth)}
        oracle = OracleGradient(truth)
        runs.update(bench.run_networks({"g1": oracle, "g2": oracle, "det": OracleDetector(truth)}, truth))
        runs["trace-oracle"] = bench.run_trace_oracle_timed(truth)
        runs["trace"] = bench.run_trace(OracleRopeMaps(truth), truth)
        for config, (res, timing) in runs.items():
            m = bench.scene_metrics(res, truth.scene, kind)
            assert m["exact"] and m["exact_loose"], (config, m)
            assert m["det_tp"] == m["kept_tp"] == m["true"] == m["boxes"] == 2
            assert m["ou_right"] == m["ou_total"] == 2
            assert m["type_extended"]
            rows[config].append({"kind": kind, **m, **timing})
    assert rows["pipeline"][0]["ms"] > 0 and rows["pipeline"][0]["cpu_ms"] >= 0
    assert rows["trace"][0]["net_ms"] >= 0 and rows["trace"][0]["decoder_ms"] > 0
    assert "ropes right" in bench.diagnosis(rows)
    text = bench.table(rows["pipeline"], latency=True)
    assert "| **all** | **all** | **2** |" in text and "ms median" in text
    lines = bench.targets(rows)
    assert any("oracle: exact match, one rope" in t and "met" in t for t in lines)
    assert any("over/under" in t and "100.0%" in t for t in lines)


def test_a_swapped_in_true_map_repairs_only_what_it_replaces(bench, scenes):
    """The trace+true-* configurations replace the named maps of the network's by the true ones: with a rope
    map that also paints a wavy cloth line and an end map with a false end in the middle of the rope, only the
    configuration that swaps both in is exact."""
    import dataclasses

    import cv2

    from perception.rope_maps import draw_rope

    _, s = scenes[0]
    truth = bench._Truth(s)
    true = OracleRopeMaps(truth)(truth.image)
    assert not (true.rope[:80] > 0.5).any()  # the scene's rope keeps below y = 80
    x = np.linspace(0, 639, 200)
    line = np.column_stack([x, 40 + 30 * np.sin(x / 70.0)])  # border to border, not straight: not the rope
    rope, direction = true.rope.copy(), np.dstack([true.direction, true.rope]).astype(np.float32)
    draw_rope(direction, line, 10)
    rope[direction[..., 2] > 0] = 1.0
    ends = true.ends.copy()
    mid = np.asarray(truth.scene.ropes[0].polyline, float)
    mid = mid[len(mid) // 2]
    cv2.circle(ends, (int(mid[0]), int(mid[1])), 6, 1.0, -1)  # an end where the rope runs on
    bad = dataclasses.replace(true, rope=rope, direction=direction[..., :2].copy(), ends=ends)
    runs = bench.run_trace_swaps(bad, truth, bench.decoder_for({}), list(bench.TRACE_SWAPS))
    exact = {c: bench.scene_metrics(res, truth.scene, "one")["exact"] for c, (res, _) in runs.items()}
    assert exact == {"trace+true-rope": False, "trace+true-ends": False, "trace+true-rope+ends": True,
                     "trace+true-direction+overlap": False}  # fmt: skip
