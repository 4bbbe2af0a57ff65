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
