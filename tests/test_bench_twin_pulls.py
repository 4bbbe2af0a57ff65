"""The twin pull benchmark (bench/bench_twin_pulls.py): the pulls it picks, run identity, the table, bad input."""

from __future__ import annotations

import json

import pytest
from bench_module import load_bench

from perception.scene import Scene
from tests import grasp_scenes as gs


@pytest.fixture(scope="module")
def bench():
    return load_bench("bench_twin_pulls")


def _write(path, scene: Scene) -> str:
    path.write_text(json.dumps(scene.to_json()))
    return str(path)


@pytest.fixture()
def scenes(tmp_path):
    """A one-rope loop (one crossing; both end pulls fall back), a two-rope cross (the seed's ring places its
    pulls) and a file that is not a scene."""
    loop = _write(tmp_path / "loop.json", gs.loop_scene())
    two = _write(tmp_path / "two.json", gs.cross_scene())
    (tmp_path / "junk.json").write_text("not json")
    return tmp_path, loop, two


def test_one_pull_is_picked_per_one_rope_scene_by_the_ends_and_the_rule(bench, scenes):
    tmp, loop, _ = scenes
    paths = sorted(str(p) for p in tmp.glob("*.json"))
    under = bench.cases(paths, 1, "under", True, 7)
    over = bench.cases(paths, 1, "over", True, 7)
    assert [c["scene"] for c in under] == [loop] == [c["scene"] for c in over]
    scene = gs.loop_scene()
    crossing = scene.crossings[under[0]["crossing"]]
    passes = {c["end"][1]: c for c in (under[0], over[0])}
    assert len(passes) == 2  # the head and the tail: one passes under, the other over
    # the end nearer the under passage passes under
    assert (crossing.under.arc_length < crossing.over.arc_length) == (under[0]["end"][1] == "head")
    assert bench.cases(paths, 2, "any", True, 7) == []  # one crossing only
    assert bench.cases(paths, 1, "any", True, 7) == bench.cases(paths, 1, "any", True, 7)  # seeded


def test_runs_are_known_by_scene_end_crossing_and_variant_settings(bench):
    case = {"scene": "s.json", "end": [0, "head"], "crossing": 2}
    ring = bench.parse_variant("ring:")
    near = bench.parse_variant("near:robot.grasp.FALLBACK_NEAR=true")
    assert bench.run_key(case, ring) == "s.json|0head|c2|ring:"
    assert bench.run_key(case, near) == "s.json|0head|c2|near:robot.grasp.FALLBACK_NEAR=true"
    assert bench.run_key({**case, "end": [0, "tail"]}, ring) != bench.run_key(case, ring)


def test_the_table_counts_each_variant_and_pairs_them_with_the_first(bench):
    def rec(variant, scene, after, **kw):
        return {"variant": variant, "scene": scene, "end": [0, "head"], "crossing": 1, "crossings": 4, "planned": 3,
                "crossings_after": after, "left_view": False, "problem": None, **kw}  # fmt: skip

    recs = [
        rec("a", "s1", 3), rec("a", "s2", 5), rec("a", "s3", 4),
        rec("b", "s1", 2), rec("b", "s2", 5, left_view=True), rec("b", "s3", 6),
        {"variant": "b", "scene": "s4", "end": [0, "head"], "crossing": 1, "crossings": 4, "planned": 3,
         "error": "not planned: out of reach"},
    ]  # fmt: skip
    rows = bench.table(recs, ["a", "b"]).splitlines()
    assert rows[2] == "| a | 3 | +0.00 | 1 | 1 | 0 | 0 | 0 |"
    assert rows[3] == "| b | 3 | +0.00 | 1 | 1 | 1 | 0 | 1 |"  # s2 left the view: not in the mean
    assert rows[-1] == "| b | 2 | 1 | 1 | +0.50 |"  # s1: 2 against 3, s3: 6 against 4


def test_bad_variants_and_missing_scenes_are_refused_by_name(bench, tmp_path, capsys):
    scenes = str(tmp_path / "*.json")
    (tmp_path / "a.json").write_text(json.dumps(gs.loop_scene().to_json()))
    assert bench.main(["--scenes", scenes, "--variant", "x:robot.grasp.NO_SUCH=1"]) == 2
    assert "NO_SUCH" in capsys.readouterr().err
    assert bench.main(["--scenes", scenes, "--variant", "x:opt.end_arc=1.2"]) == 2
    assert "only module constants" in capsys.readouterr().err
    assert bench.main(["--scenes", scenes, "--variant", "x:", "--variant", "x:robot.grasp.FALLBACK_NEAR=0"]) == 2
    assert "same name" in capsys.readouterr().err
    assert bench.main(["--scenes", str(tmp_path / "none-*.json")]) == 2
    assert "no files" in capsys.readouterr().err


@pytest.mark.slow
def test_each_variant_pulls_the_same_end_on_a_twin_of_the_scene(bench, tmp_path):
    _write(tmp_path / "loop.json", gs.loop_scene())
    out = tmp_path / "pulls.jsonl"
    args = ["--scenes", str(tmp_path / "*.json"), "--min-crossings", "1", "--results", str(out)]
    assert bench.main([*args, "--variant", "ring:", "--variant", "near:robot.grasp.FALLBACK_NEAR=true"]) == 0
    runs = [json.loads(line) for line in out.read_text().splitlines()]
    assert [r["variant"] for r in runs] == ["ring", "near"]
    assert all(r["rule"] == "polyline-fallback" and r["crossings"] == 1 for r in runs)
    assert runs[0]["grasp"] != runs[1]["grasp"]
    assert all("error" in r or r["crossings_after"] is not None or r["problem"] or r["left_view"] for r in runs)
    assert bench.main([*args, "--variant", "ring:"]) == 0  # resumed: nothing to run again
    assert len(out.read_text().splitlines()) == 2
