"""The primitive-move benchmark (bench/bench_primitives.py): its table, and one end pull in the simulation."""

from __future__ import annotations

import json

import pytest
from bench_module import load_bench


@pytest.fixture(scope="module")
def bench():
    return load_bench("bench_primitives")


def test_the_table_counts_predicted_progress_worse_and_failed(bench):
    rows = [
        {"kind": "END", "outcome": "done", "before": 3, "after": 2, "as_predicted": True, "left_view": False},
        {"kind": "END", "outcome": "done", "before": 3, "after": 1, "as_predicted": False, "left_view": False},
        {"kind": "END", "outcome": "done", "before": 3, "after": 2, "as_predicted": False, "left_view": True},
        {"kind": "END", "outcome": "failed", "error": "slip"},
        {"kind": "R1", "outcome": "done", "before": 2, "after": 3, "as_predicted": False, "left_view": False},
        {"kind": "R2", "outcome": "no such move"},
    ]
    lines = bench.table(rows).splitlines()
    assert lines[2] == "| default | END | 4 | 1 | 2 | 0 | 1 |"  # out of view is no progress
    assert lines[3] == "| default | R1 | 1 | 0 | 0 | 1 | 0 |"
    assert len(lines) == 4  # a kind with no move on the tangle is not counted


pytest.importorskip("pybullet")


def test_one_end_pull_is_run_recorded_and_resumed(bench, tmp_path, capsys):
    out = tmp_path / "p.jsonl"
    args = ["--seeds", "4-4", "--crossings", "1", "--kinds", "END", "--results", str(out)]
    assert bench.main(args) == 0
    (rec,) = [json.loads(line) for line in out.read_text().splitlines()]
    assert rec["outcome"] == "done" and rec["before"] == 1 and rec["kind"] == "END" and rec["pull_px"] > 0
    assert "| default | END | 1 |" in capsys.readouterr().out
    assert bench.main(args) == 0 and len(out.read_text().splitlines()) == 1  # resumed: nothing run twice
    assert bench.main([*args, "--set", "robot.nope.X=1"]) == 2
