"""Seeded tangles in the simulated world, and the ground-truth diagram read from the ropes."""

from __future__ import annotations

import numpy as np
import pytest

pb = pytest.importorskip("pybullet")

from knotcore.curve import from_curves  # noqa: E402
from knotcore.diagram import Diagram, End  # noqa: E402
from knotcore.primitives import find_moves  # noqa: E402
from robot import iiwa  # noqa: E402
from robot.camera import Camera  # noqa: E402
from robot.sim.tangles import TangleError, ground_truth, make_tangle, plan_tangle  # noqa: E402
from robot.sim.world import SimulationError, World  # noqa: E402


def _end_pull_closure(d: Diagram) -> set[Diagram]:
    """Every diagram reachable from ``d`` by end pulls alone (canonical forms)."""
    seen, todo = {d.canonical()}, [d]
    while todo:
        for move in find_moves(todo.pop(), ["END"]):
            key = move.result.canonical()
            if key not in seen:
                seen.add(key)
                todo.append(move.result)
    return seen


@pytest.mark.parametrize(
    ("crossings", "ropes", "ends", "seed"),
    [(1, 1, "free", 0), (4, 1, "free", 1), (8, 1, "free", 2), (2, 2, "free", 1), (6, 2, "out_of_view", 0),
     (1, 2, "free", 1002), (5, 2, "free", 1001)],  # (the last two: no plan in 3000 tries with one second rope a try)
)  # fmt: skip
def test_plans_have_the_requested_crossings(crossings, ropes, ends, seed):
    cam = Camera.default()
    plan = plan_tangle(crossings, rng=np.random.default_rng(seed), camera=cam, ropes=ropes, ends=ends)
    d = plan.diagram.diagram
    assert len(d) == crossings and d.n_strands == ropes
    if ropes == 2:
        assert any(g.over.strand != g.under.strand for g in plan.diagram.crossings.values())
    for line, rest in zip(plan.centrelines, plan.rests):
        length = np.linalg.norm(np.diff(line[:, :2], axis=0), axis=1).sum()
        assert 0.8 <= length <= 1.6 + 1e-6
        assert np.allclose(rest[:, :2], line[:, :2]) and np.ptp(rest[:, 2]) == 0
        inside = cam.in_image(cam.pixel_from_table(line[[0, -1]]))
        assert inside.all() if ends == "free" else not inside.any()
    for g in plan.diagram.crossings.values():  # every over passage lifted by (nearly) a diameter
        assert g.over.z - g.under.z > 0.85 * 0.012


def test_a_tangle_rare_to_plan_is_planned(monkeypatch):
    # six crossings of one rope, seed 1007: no plan in the first 3000 tries (the limit until session 27, when the
    # loop's benchmark could not make this tangle), one within PLAN_TRIES
    from robot.sim import tangles

    drawn = []
    free_rope = tangles._free_rope
    monkeypatch.setattr(tangles, "_free_rope", lambda *a, **k: drawn.append(1) or free_rope(*a, **k))
    plan = plan_tangle(6, rng=np.random.default_rng(1007), camera=Camera.default())
    assert len(plan.diagram.diagram) == 6
    assert 3000 < len(drawn) <= tangles.PLAN_TRIES


def test_plan_arguments_are_checked():
    cam, rng = Camera.default(), np.random.default_rng(0)
    with pytest.raises(ValueError, match="1 to 8 crossings"):
        plan_tangle(9, rng=rng, camera=cam)
    with pytest.raises(ValueError, match="1 to 6 crossings"):
        plan_tangle(7, rng=rng, camera=cam, ropes=2)
    with pytest.raises(ValueError, match="ends"):
        plan_tangle(2, rng=rng, camera=cam, ends="loose")


def test_tangles_are_deterministic_by_seed():
    made = []
    for _ in range(2):
        with World(arm=False) as world:
            tangle = make_tangle(world, 3, seed=11)
            made.append((tangle, world.points()[0]))
    (a, pa), (b, pb_) = made
    assert len(a.settled.diagram) == 3 and a.settled.diagram == a.requested.diagram
    assert a.settled.diagram == b.settled.diagram and a.attempts == b.attempts
    assert np.array_equal(pa, pb_)
    with World(arm=False) as world:
        other = make_tangle(world, 3, seed=12)
    assert other.settled.diagram != a.settled.diagram


def test_ground_truth_reads_the_ropes_points():
    with World(arm=False) as world:
        tangle = make_tangle(world, 2, ropes=2, ends="out_of_view", seed=3)
        truth = ground_truth(world)
        assert truth.diagram == tangle.settled.diagram and truth.diagram.n_strands == 2
        assert all(s.head is End.OUT_OF_VIEW and s.tail is End.OUT_OF_VIEW for s in truth.diagram.strands)
        cam = world.camera
        for g in truth.crossings.values():
            u, v = g.position[0], -g.position[1]  # the diagram plane is (image x, -image y)
            assert cam.in_image([u, v])
            for passage in (g.over, g.under):  # segment k of strand s is link k of rope s
                pts = world.ropes[passage.strand].points()[passage.segment : passage.segment + 2]
                uv = cam.pixel_from_table(pts)
                a, b = uv[0], uv[1]
                t = np.clip(np.dot([u, v] - a, b - a) / np.dot(b - a, b - a), 0, 1)
                assert np.linalg.norm(a + t * (b - a) - [u, v]) < 1e-6
            assert g.over.z - g.under.z > 0.008  # one rope resting on the other
        # seen from straight above in the table frame, the diagram is the same (a rotation of the image)
        above = from_curves([p[:, [1, 0, 2]] * [-1, 1, 1] for p in world.points()], ends=[("out_of_view",) * 2] * 2)
        assert above.diagram == truth.diagram


def test_a_slow_drag_of_an_end_changes_the_diagram_only_by_end_pulls():
    with World(arm=False) as world:
        make_tangle(world, 4, seed=3)  # seed 1 changed with the reach-limited generator: its end springs back 6 cm
        before = ground_truth(world).diagram
        pts = world.ropes[0].points()
        end, link = (pts[0], 0) if iiwa.reachable(iiwa.top_down_pose(*pts[0][:2], 0.05)) else (pts[-1], -1)
        away = end[:2] - pts[:, :2].mean(axis=0)
        target = end[:2] + 0.15 * away / np.linalg.norm(away)
        link = link % world.ropes[0].n_links
        centre = world.ropes[0].poses()[0][link]
        world.move_to(iiwa.top_down_pose(*centre[:2], 0.05), seconds=0.5)
        world.move_tcp_along([iiwa.top_down_pose(*centre)], speed=0.1)
        world.grasp(0, link)
        path = [
            iiwa.top_down_pose(*centre[:2], 0.03),
            iiwa.top_down_pose(*target, 0.03),
            iiwa.top_down_pose(*target, 0.01),
        ]
        world.move_tcp_along(path, speed=0.05)
        world.release()
        world.settle(3.0)
        after = ground_truth(world).diagram
        moved = world.ropes[0].points()[0 if link == 0 else -1][:2]
        assert np.linalg.norm(moved - end[:2]) > 0.1 and np.linalg.norm(moved - target) < 0.05  # it was dragged
    assert len(after) <= len(before)
    assert after.canonical() in _end_pull_closure(before), (before, after)


def test_make_tangle_needs_an_empty_world_and_reports_failure(monkeypatch):
    import robot.sim.tangles as tangles

    with World(arm=False) as world:
        make_tangle(world, 1, seed=0)
        with pytest.raises(SimulationError, match="without ropes"):
            make_tangle(world, 1, seed=0)
    unknotted = from_curves([[(0, 0, 0), (1, 0, 0)]])
    monkeypatch.setattr(tangles, "ground_truth", lambda world: unknotted)  # as if settling undid the crossings
    with World(arm=False) as world, pytest.raises(TangleError, match="in 2 attempts; the last: settling changed"):
        make_tangle(world, 2, seed=0, attempts=2, settle_seconds=0.1)
    assert world.ropes == []  # the failed attempts were cleared away


def test_the_reach_region_answers_one_point_as_it_answers_many():
    from robot.sim.tangles import reach_region, view_box

    region = reach_region(Camera.default(), margin=0.015)
    x0, x1, y0, y1 = view_box(Camera.default())
    rng = np.random.default_rng(5)
    pts = np.column_stack([rng.uniform(x0 - 0.05, x1 + 0.05, 2000), rng.uniform(y0 - 0.05, y1 + 0.05, 2000)])
    many = region(pts)
    assert 0 < many.sum() < len(pts)  # some in reach, some not (and some outside the grid)
    assert [region.point(float(x), float(y)) for x, y in pts] == many.tolist()
