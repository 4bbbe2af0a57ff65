"""robot.loop: the oracle's view of the world, prediction checks, and one short episode end to end."""

import json

import numpy as np
import pytest

from knotcore.notation import parse
from robot.loop import (
    FLIP_MIN_PX,
    VIEW_MARGIN_PX,
    _border_cut,
    _in_view_runs,
    _in_view_target,
    _landing_floor,
    _mismatch_kind,
    flip_target,
    same_diagram,
    step_budget,
    world_crossings,
)


def test_in_view_runs_cut_at_the_border():
    uv = np.array([[-10.0, 50.0], [10.0, 50.0], [50.0, 50.0], [50.0, 400.0], [60.0, 100.0], [70.0, 100.0]])
    z = np.arange(len(uv), dtype=float)
    runs = _in_view_runs(uv, z, 640, 320)
    assert len(runs) == 2  # the rope leaves through the bottom border and comes back
    np.testing.assert_allclose(runs[0][0, :2], [0.0, 50.0])
    assert runs[0][-1, 1] == pytest.approx(319.0)
    assert runs[1][0, 1] == pytest.approx(319.0) and runs[1][-1, 0] == 70.0
    np.testing.assert_allclose(_border_cut(np.array([700.0, 10, 0]), np.array([600.0, 10, 0]), 640, 320)[0], 639.0)


def test_same_diagram_ignores_labels_strand_order_and_orientation():
    a = parse("O1+ U2- | U1+ O2-")
    assert same_diagram(a, parse("U2+ O1- | O2+ U1-"))
    assert same_diagram(a, parse("U1+ O2- | O1+ U2-"))
    assert not same_diagram(a, parse("O1+ U2+ | U1+ O2+"))


def test_flip_target_mirrors_the_loop_through_its_crossing():
    from types import SimpleNamespace

    scene = SimpleNamespace(crossings={3: SimpleNamespace(centre=(100.0, 100.0))}, image_size=(640, 320))
    plan = SimpleNamespace(crossings=(3,), grasp=(100.0, 20.0))
    assert flip_target(scene, plan, beyond=1.0) == (100.0, 180.0)
    assert flip_target(scene, plan, beyond=0.5) == pytest.approx((100.0, 100.0 + FLIP_MIN_PX))  # at least 50 px
    plan = SimpleNamespace(crossings=(3,), grasp=(100.0, 300.0))
    assert flip_target(scene, plan, beyond=1.0) == (100.0, 5.0)  # kept inside the image
    mask = np.zeros((320, 640), dtype=bool)
    mask[:, :] = True
    mask[:30] = False  # out of reach above row 30: the tip comes back toward the crossing
    assert 30 <= flip_target(scene, plan, beyond=1.0, mask=mask)[1] < 40


def test_budget_in_view_targets_and_mismatch_kinds():
    from types import SimpleNamespace

    assert step_budget(None) == 12 and step_budget(2) == 12 and step_budget(5) == 15
    cam = SimpleNamespace(width=640, height=320)
    plan = SimpleNamespace(grasp=(100.0, 160.0), target=(700.0, 160.0), warnings=())
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class P:
        grasp: tuple
        target: tuple
        warnings: tuple = ()

    out = _in_view_target(P(plan.grasp, plan.target), cam)
    assert out.target == pytest.approx((639 - VIEW_MARGIN_PX, 160.0)) and "shortened" in out.warnings[0]
    inside = P((100.0, 160.0), (200.0, 100.0))
    assert _in_view_target(inside, cam) is inside
    assert _mismatch_kind(parse("O1 U1"), parse("-")) == "fewer crossings than predicted"
    assert _mismatch_kind(parse("-"), parse("O1 U1")) == "more crossings than predicted"
    assert _mismatch_kind(parse("O1+ U1+"), parse("O1- U1-")) == "same crossing count, other diagram"


def test_a_carried_rope_is_put_down_on_rope_lying_at_the_target_not_into_it():
    from types import SimpleNamespace

    xs = np.linspace(0.3, 0.7, 21)  # links 2 cm long along x at rest height 6 mm
    rope = SimpleNamespace(points=lambda: np.column_stack([xs, np.zeros(21), np.full(21, 0.006)]))
    world = SimpleNamespace(ropes=[rope], hand=SimpleNamespace(grasped=None))
    assert _landing_floor(world, np.array([0.41, 0.0]), 0.012) == pytest.approx(0.018)  # on top: 6 + 12 mm
    assert _landing_floor(world, np.array([0.41, 0.05]), 0.012) is None  # nothing there
    world.hand.grasped = SimpleNamespace(rope=0, link=5)  # the held link and its neighbours do not count
    assert _landing_floor(world, np.array([0.41, 0.0]), 0.012) is None


pytest.importorskip("pybullet")


def test_oracle_scene_matches_the_ground_truth():
    from robot.loop import scene_from_world
    from robot.sim.tangles import make_tangle
    from robot.sim.world import World

    with World(seed=3, arm=False) as world:
        tangle = make_tangle(world, 2, seed=3)
        scene = scene_from_world(world)
    assert len(scene.diagram) == 2
    assert same_diagram(scene.diagram, tangle.settled.diagram)
    assert scene.scene_type == "one-rope"
    head = scene.ropes[0].polyline[0]
    assert head[0] <= scene.ropes[0].polyline[-1][0]  # the documented rule: the head is the left end


def test_cli_untangles_one_crossing_with_the_oracle(tmp_path, capsys):
    from robot.cli import main

    code = main(["untangle", "--oracle", "--seed", "4", "--crossings", "1", "--out", str(tmp_path), "--json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["success"] is True and report["final_code"] == "-"
    assert 1 <= report["moves"] <= 3 and report["steps"][0]["move"]["kind"] in ("R1", "END")
    from robot.loop import LIFT

    assert report["steps"][0]["grasp"]["lift_m"] == LIFT  # the height the loop carried it at
    choice = report["steps"][0]["choice"]  # why the move ranked first
    assert choice["doubt"] in (0, 1, 2) and 0.0 <= choice["kept"] <= 1.0 and choice["plan_cost"] >= 1.0
    if report["steps"][0]["move"]["kind"] == "END":
        assert choice["end_passes"] in ("over", "under") and choice["end_px"] > 0
    assert report["stop"] == "success" and report["max_steps"] == report["default_budget"] == 12
    tried = choice["rehearsal"]  # at one crossing the candidates were rehearsed on a twin first
    assert len(tried) >= 1 and sum(t["made"] for t in tried) == 1
    made = next(t for t in tried if t["made"])
    fine = [t for t in tried if t["problem"] is None and not t["left_view"]]
    cleared = [k for k, t in enumerate(fine) if t["crossings"] == 0]
    assert cleared in ([], [len(fine) - 1])  # the rehearsals stop at the first that clears the crossing
    assert not fine or made["crossings"] == min(t["crossings"] for t in fine)  # the one that did best
    assert report["steps"][0]["rehearsal"] == "rehearsal-00.png" and (tmp_path / "rehearsal-00.png").exists()
    assert (tmp_path / "summary.gif").exists() and (tmp_path / "step-00.png").exists()
    assert json.loads((tmp_path / "report.json").read_text())["success"] is True


def test_cli_refuses_bad_arguments(capsys):
    from robot.cli import main

    assert main(["untangle", "--crossings", "9"]) == 2
    assert "--crossings must be 1-8" in capsys.readouterr().err
    assert main(["untangle", "--strategy", "nope", "--oracle"]) == 2
    assert "unknown strategy" in capsys.readouterr().err
    assert main(["untangle", "--rehearse", "-1", "--oracle"]) == 2
    assert "--rehearse must be 0 or more" in capsys.readouterr().err


def test_vision_perceiver_averages_over_flips_unless_told_not_to(monkeypatch):
    from perception.averaging import FlipAveraged
    from robot import loop
    from robot.loop import VisionPerceiver

    assert isinstance(VisionPerceiver().pipeline.model, FlipAveraged)  # AVERAGE_FLIPS, the default
    assert not isinstance(VisionPerceiver(average_flips=False).pipeline.model, FlipAveraged)
    monkeypatch.setattr(loop, "AVERAGE_FLIPS", False)
    assert not isinstance(VisionPerceiver().pipeline.model, FlipAveraged)


def test_vision_perceiver_takes_a_pipeline_or_a_method():
    from perception.decoder import DecodeResult
    from robot.loop import PerceptionFailure, VisionPerceiver

    with pytest.raises(ValueError, match="'trace' or 'seed'"):
        VisionPerceiver(method="yolo")

    class Frame:
        rgb = np.zeros((320, 640, 3), np.uint8)

    empty = VisionPerceiver(lambda image: DecodeResult(None, ("no rope is visible",)), count_ropes=False)
    with pytest.raises(PerceptionFailure, match="no rope is visible"):
        empty(None, Frame())


def test_vision_perceiver_tells_the_pipeline_how_many_ropes_lie_on_the_table():
    from perception.decoder import DecodeResult
    from robot.loop import PerceptionFailure, VisionPerceiver

    class Counting:  # a pipeline that records the rope count it was told
        ropes_in_view = None

        def __call__(self, image):
            return DecodeResult(None, (f"told {self.ropes_in_view}",))

    class World:
        ropes = [object(), object()]

    class Frame:
        rgb = np.zeros((320, 640, 3), np.uint8)

    with pytest.raises(PerceptionFailure, match="told 2"):
        VisionPerceiver(Counting())(World(), Frame())
    with pytest.raises(PerceptionFailure, match="told None"):
        VisionPerceiver(Counting(), count_ropes=False)(World(), Frame())


def test_vision_perceiver_doubts_a_trace_that_stops_at_no_rope_end_finds_too_many_ropes_or_draws_too_much():
    from perception.decoder import DecodeResult
    from perception.scene import Scene
    from robot.loop import VisionPerceiver

    line = np.array([[100.0, 160.0, 0.0], [500.0, 161.0, 0.0]])
    scene = Scene.from_polylines([line, line + [0.0, 60.0, 0.0]], widths=[10.0, 10.0])

    class Frame:
        rgb = np.zeros((320, 640, 3), np.uint8)

    class World:
        ropes = [object()]

    def seeing(**details):
        return VisionPerceiver(lambda image: DecodeResult(scene, (), details=details), count_ropes=False)

    sure = seeing(dangling=())
    sure(type("Two", (), {"ropes": [object(), object()]})(), Frame())
    assert sure.doubts() == ()
    lost = seeing(dangling=(((100.0, 160.0), (300.5, 161.0)),), retrace={"step": 2.5})
    lost(World(), Frame())
    assert lost.doubts() == (
        "the rope traced from (100, 160) stops at (300, 161), at no rope end",
        "the first trace found another number of ropes than lie on the table",
        "traced 2 rope(s) where 1 lie on the table",
    )
    odd = seeing(unexplained=((300.4, 183.0),), untraced=((120.0, 90.0),))
    odd(type("Two", (), {"ropes": [object(), object()]})(), Frame())
    assert odd.doubts() == (
        "the traced rope encloses the table at (300, 183) where its diagram bounds no region",
        "rope at (120, 90) lies on no traced rope",
    )


def test_a_perceiver_that_sees_no_crossing_is_checked_against_the_simulation(tmp_path):
    from knotcore.notation import parse
    from perception.scene import Scene
    from robot.loop import run_episode, scene_from_world
    from robot.sim.tangles import make_tangle
    from robot.sim.world import World

    class Blind:  # sees a straight rope whatever lies on the table
        name = "blind"

        def __call__(self, world, frame):
            line = np.array([[100.0, 160.0, 0.0], [500.0, 161.0, 0.0]])
            return Scene.from_polylines([line], widths=[10.0]), None

    class Sighted:  # reads the links as the oracle does, but is not the oracle: its frames are checked too
        name = "sighted"

        def __call__(self, world, frame):
            return scene_from_world(world), None

    with World(seed=4) as world:
        make_tangle(world, 1, ropes=1, ends="free", seed=4)
        episode = run_episode(world, Blind(), out=tmp_path)
        right = run_episode(world, Sighted(), max_steps=0)
    assert not episode.success and episode.stop == "perception" and episode.moves == 0
    assert "still cross 1 time(s)" in episode.reason
    # the frame was misread (the simulation's diagram has the crossing), with no prediction to check it against
    (step,) = episode.steps
    assert step.seen_right is False and step.truth is not None and len(parse(step.truth)) == 1
    assert episode.perception_errors() == {
        "frames": 1, "misread": 1, "caught": 0, "unchecked": 1, "missed": 0, "right_but_mismatched": 0
    }  # fmt: skip
    assert episode.to_json()["perception_errors"]["misread"] == 1
    assert right.stop == "budget" and right.steps[0].seen_right is True
    assert right.steps[0].truth == right.steps[0].observed
    assert right.perception_errors()["misread"] == 0


def test_perception_errors_count_how_the_check_met_each_misread_frame():
    from robot.loop import Episode, StepRecord

    def step(seen_right, matched):
        return StepRecord(0, "-", matched_prediction=matched, seen_right=seen_right)

    steps = [step(False, None), step(False, False), step(False, False), step(False, True), step(True, False),
             step(True, True), step(None, None)]  # fmt: skip
    episode = Episode(False, "", "", "", "vision", "optimal", steps=steps)
    assert episode.perception_errors() == {
        "frames": 6, "misread": 4, "caught": 2, "unchecked": 1, "missed": 1, "right_but_mismatched": 1
    }  # fmt: skip


def test_the_cli_says_what_each_rehearsal_left():
    from robot.cli import _rehearsed

    entry = {"problem": None, "crossings": 2, "left_view": False}
    assert _rehearsed(entry) == "2"
    assert _rehearsed({**entry, "crossings": 0, "left_view": True, "whole_crossings": 1}) == "1, rope out of view"
    assert _rehearsed({**entry, "left_view": True}) == "2, rope out of view"  # the whole ropes not counted
    assert _rehearsed({**entry, "crossings": None, "left_view": True}) == "no rope in view"
    assert _rehearsed({**entry, "problem": "penetration"}) == "penetration"


def test_sim_dataset_writes_the_synthetic_layout(tmp_path, capsys):
    from perception.rope_maps import RopeMaps
    from perception.training.data import open_source
    from robot.cli import main

    assert main(["sim-dataset", "--out", str(tmp_path), "--count", "1", "--seed", "3", "--no-progress"]) == 0
    assert "1 scene(s)" in capsys.readouterr().out
    src = open_source(tmp_path)
    sample, scene = src.sample(src.ids[0], gradient=False), src.scene(src.ids[0])
    assert sample.image.shape == (320, 640, 3) and len(scene.crossings) >= 1
    maps = RopeMaps.from_truth(scene, sample.mask, sample.overlap, sample.ends)
    drawn = np.linalg.norm(maps.direction, axis=-1) > 0.5
    assert (drawn & (maps.rope > 0)).sum() > 0.8 * (maps.rope > 0).sum()  # the scene lies on the rendered rope
    assert maps.overlap.sum() > 0 and maps.ends.sum() > 0
    from perception.nets import RopeNet
    from perception.training.evaluate import evaluate_rope, tune_tracer

    net = RopeNet(base_width=4, depth=2)  # validation on a folder without gradient maps
    assert set(evaluate_rope(net, src, src.ids)) >= {"rope_iou", "exact"}
    assert tune_tracer(net, src, src.ids)
    assert main(["sim-dataset", "--out", str(tmp_path), "--count", "1", "--crossings", "3", "1"]) == 2


def test_sim_dataset_with_moves_writes_the_loops_frames_too(tmp_path, capsys):
    import json

    from perception.training.data import open_source
    from robot.cli import main

    args = ["sim-dataset", "--out", str(tmp_path), "--count", "1", "--crossings", "1", "1", "--seed", "3"]
    assert main([*args, "--moves", "1", "--no-progress"]) == 0
    src = open_source(tmp_path)
    assert src.ids[0] == "000000" and src.ids[1:] and all(i.startswith("000000-") for i in src.ids[1:])
    assert json.loads((tmp_path / "manifest.json").read_text())["moves"] == 1
    assert len(src.scene("000000").crossings) == 1
    first, after = (src.sample(i, gradient=False) for i in ("000000", src.ids[-1]))
    assert after.mask.shape == (320, 640) and not np.array_equal(first.image, after.image)  # the rope was moved
    stamp = (tmp_path / "scenes" / f"{src.ids[-1]}.json").stat().st_mtime_ns
    assert main([*args, "--moves", "1", "--no-progress"]) == 0  # done: resumed, nothing rewritten
    assert (tmp_path / "scenes" / f"{src.ids[-1]}.json").stat().st_mtime_ns == stamp
    assert main([*args, "--moves", "-1"]) == 2
    assert "moves must be a non-negative integer" in capsys.readouterr().err


def test_sim_dataset_with_the_vision_loop_records_the_oracles_truth(tmp_path, monkeypatch, capsys):
    """``--loop vision``: the loop moves on what the vision pipeline reads, and each frame is written with the
    oracle's scene (the ground truth), whatever the pipeline read."""
    import json

    import robot.sim.dataset as dataset
    from perception.training.data import open_source
    from robot.cli import main

    read = []

    class Counting:  # the shipped pipeline, counting the frames it reads
        def __init__(self, inner):
            self.inner, self.ropes_in_view = inner, None

        def __call__(self, rgb):
            self.inner.ropes_in_view = self.ropes_in_view
            result = self.inner(rgb)
            read.append(result.scene.code if result.scene is not None else None)
            return result

    shipped = dataset._vision_pipeline
    monkeypatch.setattr(dataset, "_vision_pipeline", lambda: Counting(shipped()))
    args = ["sim-dataset", "--out", str(tmp_path), "--count", "1", "--crossings", "1", "1", "--seed", "3"]
    assert main([*args, "--moves", "1", "--loop", "vision", "--no-progress"]) == 0
    src = open_source(tmp_path)
    assert json.loads((tmp_path / "manifest.json").read_text())["loop"] == "vision"
    assert src.ids[0] == "000000" and len(read) >= len(src.ids) >= 2  # the pipeline read every frame
    assert all(src.scene(i).source == "oracle" for i in src.ids)  # written with the ground truth
    with pytest.raises(SystemExit):
        main([*args, "--moves", "1", "--loop", "camera"])
    assert "invalid choice: 'camera'" in capsys.readouterr().err
    with pytest.raises(ValueError, match="loop must be one of oracle, vision"):
        dataset.write_sim_dataset(tmp_path, 1, moves=1, loop="camera")


def _crossing_ropes(world):
    """Two straight ropes in view, one across the other: one crossing."""
    from robot.sim.rope import RopeSpec

    n = 30
    world.add_rope(
        np.column_stack([np.full(n, 0.5), np.linspace(-0.15, 0.15, n), np.full(n, 0.006)]), RopeSpec(length=0.3)
    )
    world.add_rope(
        np.column_stack([np.linspace(0.4, 0.6, n), np.full(n, 0.05), np.full(n, 0.018)]), RopeSpec(length=0.2)
    )
    world.settle(1.0)


def test_the_oracle_watches_whether_the_rope_lies_as_predicted():
    from robot.loop import OraclePerceiver, scene_from_world
    from robot.sim.world import World

    oracle = OraclePerceiver()
    with World(seed=1, arm=False) as world:
        _crossing_ropes(world)
        seen = scene_from_world(world).diagram
        assert len(seen) == 1
        assert oracle.watch(world, seen)  # as predicted
        assert not oracle.watch(world, parse("-"))  # predicted none, one is left
        assert oracle.watch(world, parse("O1 U1 O2 U2"))  # fewer crossings than predicted
        assert world_crossings(world) == 1


def test_a_watched_end_pull_is_done_only_once_the_end_lies_clear_of_every_crossing(monkeypatch):
    from robot import loop
    from robot.loop import OraclePerceiver, end_clearance, scene_from_world, world_end
    from robot.sim.world import World

    with World(seed=1, arm=False) as world:
        _crossing_ropes(world)  # rope 1 crosses rope 2 0.2 m from its first joint, 0.1 m from its last
        assert end_clearance(world, (0, 0)) == pytest.approx(0.2, abs=0.01)
        assert end_clearance(world, (0, -1)) == pytest.approx(0.1, abs=0.01)
        assert end_clearance(world, (1, 0)) == pytest.approx(0.1, abs=0.01)
        scene = scene_from_world(world)
        for strand, rope in enumerate(scene.ropes):  # each end the camera sees is a world rope's end
            for side, point in (("head", rope.polyline[0]), ("tail", rope.polyline[-1])):
                r, k = world_end(world, scene, (strand, side))
                uv = world.camera.pixel_from_table(world.ropes[r].points()[[k]])[0]
                assert np.hypot(*(uv[:2] - point[:2])) < 2.0
        seen = scene.diagram
        monkeypatch.setattr(loop, "WATCH_END_CLEAR_PX", 0.15 / world.camera.metres_per_pixel(0.0))
        oracle = OraclePerceiver()
        assert oracle.watch(world, seen, end=(0, 0))  # 0.2 m of rope before the crossing
        assert not oracle.watch(world, seen, end=(0, -1))  # only 0.1 m: pull on
        assert not oracle.watch(world, parse("-"), end=(0, 0))  # and never before the rope lies as predicted
        monkeypatch.setattr(loop, "WATCH_END_CLEAR_PX", 0.0)
        assert oracle.watch(world, seen, end=(0, -1))


def test_world_crossings_counts_rope_out_of_the_cameras_view_too():
    from robot.loop import scene_from_world
    from robot.sim.rope import RopeSpec
    from robot.sim.world import World

    with World(seed=1, arm=False) as world:
        n = 30  # two ropes crossing at table y = 0.6 m, beyond the view's edge at 0.42 m
        world.add_rope(
            np.column_stack([np.full(n, 0.5), np.linspace(0.3, 0.7, n), np.full(n, 0.006)]), RopeSpec(length=0.4)
        )
        world.add_rope(
            np.column_stack([np.linspace(0.4, 0.6, n), np.full(n, 0.6), np.full(n, 0.018)]), RopeSpec(length=0.2)
        )
        world.settle(1.0)
        assert len(scene_from_world(world).diagram) == 0  # the camera sees no crossing
        assert world_crossings(world) == 1


def test_a_watched_carry_stops_once_the_rope_lies_as_predicted():
    from types import SimpleNamespace

    from robot import loop
    from robot.loop import _execute
    from robot.sim.rope import RopeSpec
    from robot.sim.world import World

    assert loop.WATCH_MARGIN_M == 0.04
    table = SimpleNamespace(grasp_xy=(0.55, 0.0), target_xy=(0.55, 0.12), yaw=0.0, rotation=None)
    moved = {}
    for done_after in (3, None):  # "done" on the third step of the carry; never done
        with World(seed=1) as world:
            n = 30
            line = np.column_stack([np.full(n, 0.55), np.linspace(-0.15, 0.15, n), np.full(n, 0.006)])
            world.add_rope(line, RopeSpec(length=0.3))
            world.settle(1.0)
            calls = []

            def watch(calls=calls, world=world, done_after=done_after):
                calls.append(world.hand.grasped is not None)
                return done_after is not None and len(calls) >= done_after

            before = world.ropes[0].points()
            middle = int(np.argmin(np.abs(before[:, 1])))
            cut = _execute(world, "END", table, 0.012, lift=0.03, watch=watch)
            assert cut is (done_after is not None)
            assert all(calls) and world.hand.grasped is None  # asked only while holding; let go at the end
            after = world.ropes[0].points()
            moved[done_after] = float(after[middle, 1] - before[middle, 1])
            assert after[:, 2].max() < 0.02  # put down, not dropped from above
    assert 0.03 < moved[3] < 0.09  # about 2 + 4 cm of the 12 cm carry
    assert moved[None] > 0.10  # the whole carry


def test_a_small_loop_pulled_tight_turns_over_and_is_gone():
    """The rope carries no torsion, so a kink loop drawn into its leg turns over: R1 by tightening."""
    from knotcore.primitives import MoveKind, find_moves
    from robot.choice import grasp_for
    from robot.loop import _execute, scene_from_world
    from robot.sim.rope import RopeSpec
    from robot.sim.tangles import kink_centreline
    from robot.sim.world import World

    line = kink_centreline(0.04, 0.3)  # one kink loop on a rope along the table's y axis, legs 30 cm long
    length = float(np.sum(np.linalg.norm(np.diff(line, axis=0), axis=1)))
    with World(seed=1) as world:
        world.add_rope(line, RopeSpec(length=0.999 * length))
        world.settle(2.0)
        scene = scene_from_world(world)
        assert len(scene.diagram) == 1
        (move,) = [m for m in find_moves(scene.diagram, [MoveKind.R1]) if not m.inverse]
        gplan, table, kept = grasp_for(scene, move, world, mask=None, lift=0.03, r1="tighten")
        assert gplan.rule.value == "r1-tighten" and table.rotation is None and kept > 0.9
        _execute(world, move.kind, table, 0.012, r1="tighten", lift=0.03)
        world.settle(3.0)
        assert len(scene_from_world(world).diagram) == 0


def _rope_laid_across(world):
    """Two 0.2 m ropes, the second laid across the first (it slides a while before it rests)."""
    from robot.sim.rope import RopeSpec

    x = np.linspace(0.40, 0.60, 30)
    world.add_rope(np.column_stack([x, np.zeros(30), np.full(30, 0.006)]), RopeSpec(length=0.2))
    y = np.linspace(-0.08, 0.12, 30)
    world.add_rope(np.column_stack([np.full(30, 0.5), y, 0.006 + 0.0125 * np.exp(-((y / 0.03) ** 2))]),
                   RopeSpec(length=0.2))  # fmt: skip


def test_the_loop_looks_only_once_the_rope_has_come_to_rest():
    from robot.loop import SETTLE_SPEED, _settle
    from robot.sim.world import World

    with World(seed=1) as world:
        _rope_laid_across(world)
        lax = world.settle(4.0)  # the world's own default: 10 mm/s
    assert lax.settled and lax.max_speed > SETTLE_SPEED  # it calls the rope settled while it still slides
    with World(seed=1) as world:
        _rope_laid_across(world)
        done = _settle(world)
        assert done.settled and world.max_link_speed() < SETTLE_SPEED and done.seconds > lax.seconds


class _Seen(BaseException):
    """Raised by a spy to stop an episode once it has seen what the test asks about."""


@pytest.mark.parametrize("at_most, expected", [(1, "factor"), (0, None)])
def test_at_one_crossing_an_end_pull_is_as_long_as_the_rope_it_draws_through(monkeypatch, at_most, expected):
    from robot import choice, loop
    from robot.sim.rope import RopeSpec
    from robot.sim.tangles import kink_centreline
    from robot.sim.world import World

    seen = []

    def spy(*args, **kwargs):
        seen.append(kwargs["end_arc"])
        raise _Seen

    monkeypatch.setattr(choice, "ranked_moves", spy)
    monkeypatch.setattr(loop, "ARC_PULL_CROSSINGS", at_most)
    line = kink_centreline(0.04, 0.3)  # one crossing
    with World(seed=1) as world:
        world.add_rope(line, RopeSpec(length=0.999 * float(np.sum(np.linalg.norm(np.diff(line, axis=0), axis=1)))))
        world.settle(2.0)
        with pytest.raises(_Seen):
            loop.run_episode(world, loop.OraclePerceiver(), strategy="optimal", costs="arm", max_steps=1)
        assert seen == [loop.END_ARC_FACTOR if expected == "factor" else None]
        with pytest.raises(_Seen):  # an explicit end_arc is used in every diagram
            loop.run_episode(world, loop.OraclePerceiver(), strategy="optimal", costs="arm", max_steps=1, end_arc=1.5)
        assert seen[-1] == 1.5


@pytest.mark.parametrize("looks", [1, 0])
def test_a_perceiver_in_doubt_at_no_crossing_spreads_the_rope_and_looks_again(monkeypatch, looks):
    import robot.loop as loop
    from robot.loop import OraclePerceiver, run_episode
    from robot.sim.rope import RopeSpec
    from robot.sim.world import World

    class Doubting(OraclePerceiver):  # the oracle's scene, but never sure that it saw all the rope
        name = "doubting"

        def doubts(self):
            return ("the rope traced from (1, 2) stops at (3, 4), at no rope end",)

    monkeypatch.setattr(loop, "SPREAD_LOOKS", looks)
    with World(seed=1) as world:
        line = np.column_stack([np.full(30, 0.5), np.linspace(-0.15, 0.15, 30), np.full(30, 0.006)])
        world.add_rope(line, RopeSpec(length=0.29))
        world.settle(0.5)
        before = world.ropes[0].points()[[0, -1]].copy()
        episode = run_episode(world, Doubting(), strategy="optimal")
        after = world.ropes[0].points()[[0, -1]]
    assert episode.success and episode.stop == "success" and episode.moves == looks
    if looks:
        step = episode.steps[0]
        assert step.move["kind"] == "SPREAD" and step.grasp["rule"] == "spread"
        assert "at no rope end" in step.move["note"]
        assert np.linalg.norm(after[:, :2] - before[:, :2], axis=1).max() > 0.03  # an end was carried away
    last = episode.steps[-1]  # trusted all the same, and the report says so
    assert last.note == f"0 crossings trusted after {looks} spread(s), in doubt: " + Doubting().doubts()[0]


def _fake_rehearse(outcomes_by_name, drawn):
    """A stand-in for robot.rehearsal.rehearse: each option's outcome by its name, the options drawn noted."""

    def rehearse(scene, world, options, run, *, pictures=False, enough=None):
        out = []
        for option in options:
            drawn.append(option[1])
            out.append(outcomes_by_name[option[1]])
            if enough is not None and enough(option, out[-1]):
                break
        return out

    return rehearse


@pytest.mark.parametrize(
    "move_leaves, expected, drawn_names",
    [
        (0, "move", ["move"]),  # the move cleared the crossing in the twin: nothing else is rehearsed
        (1, "room", ["move", "variant", "room"]),  # no move made progress, the carry did no harm: the carry
        (2, "room", ["move", "variant", "room"]),
    ],
)
def test_a_room_carry_is_made_only_when_no_rehearsed_move_made_progress(monkeypatch, move_leaves, expected,
                                                                       drawn_names):  # fmt: skip
    from types import SimpleNamespace

    from knotcore.primitives import MoveKind
    from robot import rehearsal
    from robot.choice import Drag
    from robot.loop import _rehearse
    from robot.rehearsal import Outcome

    scene = SimpleNamespace(diagram=parse("O1+ U1+"))
    move = SimpleNamespace(kind=MoveKind.R1, crossings=[1], end=None, result=parse("-"))
    cand = SimpleNamespace(move=move, variant="")
    var = SimpleNamespace(move=move, variant="pull x1.5")
    drag = Drag(0, (60.0, 60.0), (150.0, 120.0), (0.5, 0.2), (0.55, 0.15), 0.0, rule="room-recovery")
    outcomes = {"move": Outcome(move_leaves), "variant": Outcome(move_leaves + 1), "room": Outcome(1)}
    drawn = []
    monkeypatch.setattr(rehearsal, "rehearse", _fake_rehearse(outcomes, drawn))
    pick, pairs, tried, _ = _rehearse(
        scene, None, [(cand, "move")], 0.012, pictures=False, variants=iter([(var, "variant")]),
        rooms=iter([(drag, "room")]),
    )  # fmt: skip
    assert drawn == drawn_names and pairs[pick][1] == expected
    assert [t["move"] for t in tried] == ["R1 1", "R1 1 (pull x1.5)", "ROOM"][: len(drawn_names)]
    assert sum(t["made"] for t in tried) == 1
    outcomes["room"] = Outcome(2)  # a carry that added a crossing is not made: the least bad move is
    drawn.clear()
    pick, pairs, _, _ = _rehearse(
        scene, None, [(cand, "move")], 0.012, pictures=False, variants=iter([(var, "variant")]),
        rooms=iter([(drag, "room")]),
    )  # fmt: skip
    assert pairs[pick][1] == "move"  # of the moves, the one that left fewest crossings


def test_a_rope_dragged_out_of_view_gets_view_recoveries_in_a_row_then_the_episode_stops(monkeypatch):
    import dataclasses

    import robot.loop as loop
    from knotcore.diagram import End
    from robot.loop import OraclePerceiver, run_episode, scene_from_world
    from robot.sim.tangles import make_tangle
    from robot.sim.world import World

    with World(seed=1) as world:
        make_tangle(world, 1, seed=1000)
        seen = scene_from_world(world)  # one crossing, all in view
        points, spec = world.ropes[0].points(), world.ropes[0].spec
        assert len(seen.diagram) == 1
        world.remove_ropes()
        laid = float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
        shifted = points - np.array([0.0, 0.47 + points[:, 1].min(), 0.0])  # along table -y, partly out of view
        world.add_rope(shifted, dataclasses.replace(spec, length=laid))
        world.settle(0.5)
        out = scene_from_world(world)
        assert any(End.OUT_OF_VIEW in (s.head, s.tail) for s in out.diagram.strands) and len(out.diagram)

        class DraggedOut(OraclePerceiver):  # the first frame as the tangle lay, every later one dragged out
            def __init__(self):
                self.frames = 0

            def __call__(self, world, frame):
                self.frames += 1
                return (seen if self.frames == 1 else out), None

        made = []
        monkeypatch.setattr(loop, "_execute", lambda world, kind, *a, **kw: made.append(str(kind)))
        monkeypatch.setattr(loop, "_settle", lambda world: None)
        monkeypatch.setattr(loop, "VIEW_RECOVERIES", 3)
        episode = run_episode(world, DraggedOut(), strategy="optimal", rehearse=0)
    kinds = [s.move["kind"] for s in episode.steps if s.move is not None]
    assert kinds[1:] == ["VIEW"] * 3 and kinds[0] != "VIEW"  # the move, then three carries back into view
    assert all(s.grasp["rule"] == "view-recovery" for s in episode.steps[1:4])
    assert episode.stop == "left_view" and not episode.success and len(made) == 4
