"""The loop benchmark (bench/bench_untangle.py): its results' identity, its table, and --set."""

from __future__ import annotations

import pytest
from bench_module import load_bench


@pytest.fixture(scope="module")
def bench():
    return load_bench("bench_untangle")


def _job():
    return {"ropes": 1, "crossings": 3, "strategy": "optimal", "perception": "oracle", "seed": 1000, "options": {}}


def test_settings_are_part_of_an_episodes_identity(bench):
    plain = _job()
    lower = {**_job(), "settings": ["robot.loop.LIFT=0.1"]}
    assert bench.episode_key(plain) == "1r-3c-optimal-oracle-s1000-"
    assert bench.episode_key(lower) == "1r-3c-optimal-oracle-s1000-,set:robot.loop.LIFT=0.1"


def test_crossings_are_counted_from_the_observed_codes(bench):
    assert [bench._crossings(c) for c in ("-", "O1+ U1+ U2- O2-", "U1+ ... | ... O1+ ...")] == [0, 2, 1]
    assert bench._crossings("O1+ U7") is None  # not a diagram: counted as unknown, not as a crash


def test_the_table_counts_success_over_the_tangles_made(bench):
    recs = [
        {"ropes": 1, "crossings": 3, "strategy": "optimal", "perception": "oracle", "stop": "success", "success": True,
         "moves": 4, "optimal": 2, "mismatches": 2, "wall_s": 30.0},
        {"ropes": 1, "crossings": 3, "strategy": "optimal", "perception": "oracle", "stop": "budget", "success": False,
         "moves": 12, "optimal": 2, "mismatches": 9, "wall_s": 90.0},
        {"ropes": 1, "crossings": 3, "strategy": "optimal", "perception": "oracle", "stop": "tangle", "success": False,
         "wall_s": 1.0},
    ]  # fmt: skip
    (row,) = bench.table(recs).splitlines()[2:]
    assert row.startswith(
        "| 1 | 3 | optimal | oracle | 3 | 1/2 (50%) | 4.00 | 2.00 | 5.50 | budget 1, tangle 1 | 1/2 |"
    )
    # with a larger budget (--max-steps), a success after more than the default budget's 12 moves counts apart
    late = {**recs[0], "moves": 13}
    (row,) = bench.table([late, recs[1]]).splitlines()[2:]
    assert "| 1/2 (50%) |" in row and "| budget 1 | 0/2 |" in row
    # the loop's own default budget counts where the record keeps it (the plan it follows may be longer than the
    # optimal one), and so does the budget of a run made with the default
    kept = {**late, "default_budget": 15, "options": {"max_steps": 30}}
    assert "| 1/1 |" in bench.table([kept]).splitlines()[2]
    default_run = {**late, "max_steps": 15, "options": {"costs": "arm"}}
    assert "| 1/1 |" in bench.table([default_run]).splitlines()[2]
    longer_run = {**late, "max_steps": 30, "options": {"costs": "arm", "max_steps": 30}}
    assert "| 0/1 |" in bench.table([longer_run]).splitlines()[2]


def test_a_step_budget_is_an_option_of_the_episode(bench, tmp_path, capsys):
    import json

    rec = {"ropes": 1, "crossings": 1, "strategy": "optimal", "perception": "oracle", "stop": "success",
           "success": True, "moves": 1, "optimal": 1, "mismatches": 0, "wall_s": 5.0}  # fmt: skip
    budget = {**_job(), "crossings": 1, "options": {"costs": "arm", "max_steps": 30}}
    results = tmp_path / "r.jsonl"
    results.write_text(
        json.dumps({**rec, "key": bench.episode_key(budget)}) + "\n"
        + json.dumps({**rec, "moves": 2, "key": bench.episode_key({**budget, "options": {"costs": "arm"}})}) + "\n"
    )  # fmt: skip
    args = ["--episodes", "1", "--one", "1", "--two", "none", "--strategies", "optimal", "--table-only"]
    assert bench.main([*args, "--max-steps", "30", "--results", str(results)]) == 0
    assert "| 1/1 (100%) | 1.00 |" in capsys.readouterr().out  # the run with the budget, not the other
    assert bench.main([*args, "--results", str(results)]) == 0
    assert "| 1/1 (100%) | 2.00 |" in capsys.readouterr().out


def test_a_bad_setting_is_refused_with_its_name(bench, capsys):
    assert bench.main(["--set", "robot.loop.NO_SUCH=1", "--table-only"]) == 2
    assert "robot.loop.NO_SUCH=1" in capsys.readouterr().err
    assert bench.main(["--set", "robot.loop.LIFT", "--table-only"]) == 2
    assert "expected MODULE.NAME=VALUE" in capsys.readouterr().err


def test_perception_errors_are_tabled_per_setting_for_the_episodes_that_recorded_them(bench):
    errors = {"frames": 10, "misread": 4, "caught": 2, "unchecked": 1, "missed": 1, "right_but_mismatched": 3}
    vision = {"ropes": 1, "crossings": 2, "perception": "vision", "perception_errors": errors}
    oracle = {**vision, "perception": "oracle", "perception_errors": {k: 0 for k in errors}}
    (row,) = bench.perception_table([vision, vision, oracle]).splitlines()[2:]
    # 8 misread in 20 frames; of the 6 with a prediction the check caught 4; 2 were read as predicted
    assert row == "| 1 | 2 | vision | 20 | 8 (40%) | 4 (67%) | 2 | 2 | 6 |"
    assert bench.perception_table([oracle]) == ""  # the oracle is never misread: no table
