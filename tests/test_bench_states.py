"""The state benchmark (bench/bench_states.py): variants, the states it starts from, run identity, the table."""

from __future__ import annotations

import pytest
from bench_module import load_bench


@pytest.fixture(scope="module")
def bench():
    return load_bench("bench_states")


def test_a_variant_is_a_name_with_constants_and_loop_options(bench):
    v = bench.parse_variant("arc:opt.end_arc=1.2,robot.grasp.TIP_MAX_PX=400,opt.costs=unit")
    assert v == {
        "name": "arc",
        "settings": ["robot.grasp.TIP_MAX_PX=400"],
        "options": {"end_arc": 1.2, "costs": "unit"},
    }
    assert bench.parse_variant("default:") == {"name": "default", "settings": [], "options": {}}
    assert bench.parse_variant("seed:opt.end_arc=none")["options"] == {"end_arc": None}
    for bad, why in (("arc", "expected NAME:ITEM"), (":opt.end_arc=1", "expected NAME:ITEM"), ("a:opt.x", "no '='")):
        with pytest.raises(ValueError, match=why):
            bench.parse_variant(bad)


def test_states_are_the_first_after_a_move_with_that_many_crossings(bench):
    recs = [
        {"key": "a", "crossings_seen": [4, 2, 1, 2, 1, 0]},
        {"key": "b", "crossings_seen": [1, 0]},  # starts there: no move of the loop brought it there
        {"key": "c", "crossings_seen": [5, 3, 2]},
        {"key": "d"},
    ]
    assert [(s["key"], s["replay"]) for s in bench.states_from(recs, 1)] == [("a", 2)]
    assert [(s["key"], s["replay"]) for s in bench.states_from(recs, 2)] == [("a", 1), ("c", 2)]


def test_runs_are_known_by_source_state_variant_and_repeat(bench):
    v = bench.parse_variant("arc:opt.end_arc=1.2,robot.grasp.TIP_MAX_PX=400")
    key = bench.run_key({"key": "1r-4c-s1000"}, 1, 3, v, 0)
    assert key == "1r-4c-s1000|at1|m3|arc:robot.grasp.TIP_MAX_PX=400,opt.end_arc=1.2|r0"
    assert bench.run_key({"key": "1r-4c-s1000"}, 1, 3, v, 1) != key


def test_the_table_pools_the_moves_made_from_the_state(bench):
    recs = [
        {"variant": "default", "source": "a", "success": False, "seen": [1, 1, 2, 1]},
        {"variant": "default", "source": "b", "success": True, "seen": [1, 0]},
        {"variant": "arc", "source": "a", "success": True, "seen": [1, 2, 1, 0]},
        {"variant": "arc", "source": "c", "skipped": True},
    ]
    rows = bench.table(recs, 1).splitlines()
    assert rows[2] == "| default | 2 | 2 | 1 | 3 | 1 (33%) | 1 |"
    assert rows[3] == "| arc | 1 | 1 | 1 | 2 | 1 (50%) | 1 |"
    assert "1 source episode(s) did not reach the state" in rows[-1]


def test_a_bad_variant_or_source_is_refused_by_name(bench, tmp_path, capsys):
    src = tmp_path / "src.jsonl"
    src.write_text("")
    assert bench.main(["--source", str(src), "--variant", "x:robot.loop.NO_SUCH=1"]) == 2
    assert "NO_SUCH" in capsys.readouterr().err
    assert bench.main(["--source", str(tmp_path / "none.jsonl")]) == 2
    assert "no such file" in capsys.readouterr().err


@pytest.mark.slow
def test_a_state_is_replayed_and_each_variant_run_from_it(bench, tmp_path):
    import json

    rbench = load_bench("bench_untangle")
    job = {"ropes": 1, "crossings": 2, "strategy": "optimal", "perception": "oracle", "seed": 1000,
           "options": {"costs": "arm", "max_steps": 2}}  # fmt: skip
    rec = rbench.run_job(job)
    src = tmp_path / "src.jsonl"
    src.write_text(json.dumps(rec) + "\n")
    at = rec["crossings_seen"][1]
    out = tmp_path / "states.jsonl"
    args = ["--source", str(src), "--at", str(at), "--moves", "1", "--results", str(out)]
    assert bench.main([*args, "--variant", "default:", "--variant", "low:opt.lift=0.03"]) == 0
    runs = [json.loads(line) for line in out.read_text().splitlines()]
    assert [r["variant"] for r in runs] == ["default", "low"]
    assert all(r["reached"] == at and r["seen"][0] == at for r in runs)


def test_a_variants_constants_are_put_back_after_its_runs(bench):
    import bench_settings

    from robot import grasp

    before = grasp.TIP_MAX_PX
    with bench_settings.applied(["robot.grasp.TIP_MAX_PX=400"]):
        assert grasp.TIP_MAX_PX == 400.0
    assert before == grasp.TIP_MAX_PX
    with pytest.raises(RuntimeError), bench_settings.applied(["robot.grasp.TIP_MAX_PX=400"]):
        raise RuntimeError  # a run that fails
    assert before == grasp.TIP_MAX_PX
    with pytest.raises(ValueError, match="NO_SUCH"), bench_settings.applied(["robot.grasp.NO_SUCH=1"]):
        pass
