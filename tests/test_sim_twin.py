"""The twin of a perceived scene (robot.sim.twin) and the rehearsal of moves on it (robot.rehearsal)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pybullet")

from robot.loop import same_diagram, scene_from_world  # noqa: E402
from robot.rehearsal import VIEW_MOVE_CROSSINGS, Outcome, best, rehearse  # noqa: E402
from robot.sim.tangles import make_tangle  # noqa: E402
from robot.sim.twin import TwinError, build_twin  # noqa: E402
from robot.sim.world import World  # noqa: E402


@pytest.fixture(scope="module")
def tangle():
    world = World(seed=4)
    make_tangle(world, 1, ropes=1, ends="free", seed=4)
    yield world
    world.close()


def test_the_twin_lays_the_seen_ropes_where_they_lie(tangle):
    scene = scene_from_world(tangle)
    twin = build_twin(scene, tangle)
    try:
        assert twin.arm is None and len(twin.ropes) == 1
        assert same_diagram(scene_from_world(twin).diagram, scene.diagram)
        real, copy = tangle.ropes[0].points(), twin.ropes[0].points()
        t = np.linspace(0.0, 1.0, 20)[:, None, None]  # the real rope's centreline, a point every mm or so
        dense = (real[:-1, None] * (1 - t.transpose(1, 0, 2)) + real[1:, None] * t.transpose(1, 0, 2)).reshape(-1, 3)
        gap = np.linalg.norm(copy[:, None, :2] - dense[None, :, :2], axis=2).min(axis=1)
        assert np.median(gap) < 0.003 and gap.max() < 0.01  # within a few mm of the real rope, seen from above
        length = tangle.ropes[0].spec.length
        assert twin.ropes[0].spec.length == pytest.approx(length, rel=0.05)
    finally:
        twin.close()


def test_a_strand_too_short_for_the_twin_is_refused_with_its_number(tangle):
    from perception.scene import Scene

    stub = np.array([[300.0, 160.0, 0.0], [310.0, 160.0, 0.0], [318.0, 161.0, 0.0]])  # 18 px: 2 cm of rope
    with pytest.raises(TwinError, match="strand 1 is .* mm long: too short"):
        build_twin(Scene.from_polylines([stub], widths=[9.0]), tangle)


def test_rehearsals_start_from_the_same_state_and_the_best_is_picked(tangle):
    scene = scene_from_world(tangle)
    seen = []

    def run(twin, option):
        seen.append(twin.ropes[0].points().copy())
        if option == "fail":
            from robot.sim.world import Problem, SimulationError

            raise SimulationError("the rope went through the table", [Problem("penetration", 0, 0, "in the table")])
        if option == "shift":  # drag the whole rope 3 cm sideways: still one crossing
            import pybullet as pb

            for body in twin.ropes[0].bodies:
                pos, orn = pb.getBasePositionAndOrientation(body, physicsClientId=twin.client)
                pb.resetBasePositionAndOrientation(body, [pos[0] + 0.03, pos[1], pos[2]], orn,
                                                   physicsClientId=twin.client)  # fmt: skip
        twin.settle(1.0)

    outcomes = rehearse(scene, tangle, ["fail", "shift", "stay"], run)
    assert [o.problem for o in outcomes] == ["penetration", None, None]
    assert [o.crossings for o in outcomes] == [None, 1, 1]
    assert all(np.allclose(s, seen[0], atol=1e-9) for s in seen)  # every rehearsal from the twin as built
    assert best(outcomes) == 1  # no problem first; of equals, the first
    assert best([Outcome(2), Outcome(0, left_view=True), Outcome(1), Outcome(1)]) == 2
    assert outcomes[1].to_json()["crossings"] == 1


def test_a_rope_dragged_out_of_view_counts_its_whole_crossings_and_the_move_that_draws_it_back(tangle):
    import pybullet as pb

    scene = scene_from_world(tangle)

    def run(twin, option):  # the whole rope 22 cm along the table's y: about 170 px left, past the view's edge
        for body in twin.ropes[0].bodies:
            pos, orn = pb.getBasePositionAndOrientation(body, physicsClientId=twin.client)
            pb.resetBasePositionAndOrientation(body, [pos[0], pos[1] + 0.22, pos[2]], orn, physicsClientId=twin.client)
        twin.settle(0.5)

    [out] = rehearse(scene, tangle, ["shift out"], run)
    assert out.left_view and out.whole_crossings == 1 and out.to_json()["whole_crossings"] == 1
    assert out.left() == 1 + VIEW_MOVE_CROSSINGS and out.reached(2) and not out.reached(1)


def test_an_outcome_is_judged_by_the_crossings_it_leaves_the_loop_to_remove():
    cleared_out_of_view = Outcome(0, left_view=True, whole_crossings=0)
    assert cleared_out_of_view.left() == 0 and cleared_out_of_view.reached(0)
    assert best([Outcome(3), Outcome(1), cleared_out_of_view]) == 2  # no crossing left beats any in view
    # crossings out of view, or not counted: one more for the move that draws the rope back into view
    assert Outcome(0, left_view=True, whole_crossings=2).left() == 2 + VIEW_MOVE_CROSSINGS
    assert Outcome(0, left_view=True).left() == VIEW_MOVE_CROSSINGS and not Outcome(0, left_view=True).reached(0)
    assert best([Outcome(2, left_view=True, whole_crossings=1), Outcome(2)]) == 1  # of equals, the one in view
    assert Outcome(None, left_view=True).left() == Outcome(0, problem="slip").left() == float("inf")


def test_rehearsals_stop_at_the_first_outcome_that_is_enough_and_draw_no_further_options(tangle):
    scene = scene_from_world(tangle)
    drawn = []

    def options():
        for name in ("stay", "enough", "never"):
            drawn.append(name)
            yield name

    def run(twin, option):
        twin.settle(0.2)

    outcomes = rehearse(scene, tangle, options(), run, enough=lambda option, o: option == "enough" and o.reached(1))
    assert drawn == ["stay", "enough"] and len(outcomes) == 2  # "never" was not even planned
    assert outcomes[1].reached(1) and not outcomes[1].reached(0)
    assert not Outcome(2, left_view=True).reached(2) and not Outcome(None, problem="slip").reached(5)


def test_the_rehearsal_picture_puts_three_twins_a_row_and_frames_the_one_made():
    from robot.rehearsal import draw_rehearsals

    image = np.full((320, 640, 3), 200, dtype=np.uint8)
    four = [Outcome(k, image=image) for k in range(4)]
    strip = draw_rehearsals(four, ["a", "b", "c", "d"], made=3)
    tile = (160 + 6, 320 + 6)  # half size, a 3 px frame
    assert strip.shape == (2 * tile[0], 3 * tile[1], 3)
    assert tuple(strip[tile[0] + 1, 1]) == (40, 170, 40)  # the fourth, first in the second row, framed green
    assert tuple(strip[1, 1]) == (200, 200, 200)
    assert draw_rehearsals(four[:2], ["a", "b"], made=0).shape == (tile[0], 2 * tile[1], 3)
    assert draw_rehearsals([Outcome(1)], ["a"], made=0) is None  # no image, no picture


def test_a_trace_that_turns_back_sharper_than_the_links_is_smoothed_before_it_is_laid():
    from perception.scene import Scene
    from robot.sim.rope import RopeSpec
    from robot.sim.twin import _lay, twin_centrelines

    with World(seed=1) as world:
        line = np.column_stack([np.full(30, 0.5), np.linspace(-0.2, 0.2, 30), np.full(30, 0.006)])
        world.add_rope(line, RopeSpec(length=0.39))
        spec, link = world.ropes[0].spec, world.ropes[0].link_length
        # the trace runs right, turns back 10 px, and runs right again (a tracer's hook at a stop)
        hook = np.array([[150.0, 160.0, 0.0], [320.0, 160.0, 0.0], [310.0, 162.0, 0.0], [500.0, 163.0, 0.0]])
        scene = Scene.from_polylines([hook], widths=[9.0])
        with World(seed=1, arm=False) as bare, pytest.raises(ValueError, match="folds too sharply"):
            _lay(bare, *twin_centrelines(scene, world.camera, spec.diameter)[0], spec, link)
        twin = build_twin(scene, world)  # smoothed, then laid
        try:
            assert len(twin.ropes) == 1 and len(scene_from_world(twin).diagram) == 0
        finally:
            twin.close()
