"""robot.choice: the first moves of the cheapest plans, their ranking for the arm, end pulls kept in view,
and drawing a rope back into the camera's view."""

import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

import moves
from knotcore.notation import parse
from knotcore.primitives import MoveKind, find_moves
from perception.scene import Scene
from robot import choice
from robot.choice import Candidate, _clearest_end_pull, first_moves, pull_crossings
from robot.grasp import GraspError, plan_grasp
from robot.loop import _in_view_target, end_target
from tests.grasp_scenes import loop_scene


def test_first_moves_are_those_of_the_cheapest_plans():
    loop = parse("U1- O1-")  # one kink of a rope with free ends: R1 or either end pull
    kinds = sorted((m.kind.value, m.end) for m, _ in first_moves(loop))
    assert kinds == [("END", (0, "head")), ("END", (0, "tail")), ("R1", None)]
    assert all(cost == 1.0 for _, cost in first_moves(loop))
    dear = first_moves(loop, moves.Costs(r1=4.0))  # R1 priced out: only the end pulls are left
    assert sorted(m.end for m, _ in dear) == [(0, "head"), (0, "tail")]


def test_first_moves_with_slack_take_dearer_plans_too_cheapest_first():
    loop = parse("U1- O1-")
    dear = moves.Costs(r1=4.0)
    assert sorted(m.end for m, _ in first_moves(loop, dear, slack=2.0)) == [(0, "head"), (0, "tail")]
    every = first_moves(loop, dear, slack=math.inf)
    assert [(m.kind.value, cost) for m, cost in every] == [("END", 1.0), ("END", 1.0), ("R1", 4.0)]


def test_move_key_tells_moves_apart_and_names_the_same_move_alike():
    d = parse("U1- O1-")
    keys = [choice.move_key(m) for m, _ in first_moves(d)]
    assert len(set(keys)) == 3
    assert keys == [choice.move_key(m) for m, _ in first_moves(parse("U1- O1-"))]


def test_the_memory_counts_moves_that_made_no_progress_from_a_diagram():
    d = parse("U1+ O2+ O3+ U3+ O4- O1+ U2+ U4-")
    ends = {m.end: m for m, _ in first_moves(d, moves.Costs.parse("r1=4,r2=2.5")) if m.end is not None}
    head, tail = ends[(0, "head")], ends[(0, "tail")]
    memory = choice.MoveMemory()
    assert memory.observed(4) is False and memory.failed("x") == {}  # nothing was made yet
    memory.made("x", head, 4)
    assert memory.observed(2) is False and memory.failed("x") == {}  # two fewer crossings: progress
    memory.made("x", head, 4)
    assert memory.observed(4) is True  # as many crossings as before
    memory.made("x", head, 4)
    assert memory.observed(6) is True  # more
    memory.made("x", tail, 4)
    assert memory.observed(3, dragged_out=True) is True  # fewer, but a rope was dragged out of view
    assert memory.failed("x") == {choice.move_key(head): 2, choice.move_key(tail): 1}
    assert memory.failed("y") == {}
    assert memory.observed(1) is False  # judged once only


def test_a_move_that_failed_from_a_diagram_counts_dearer_there():
    step = SimpleNamespace(kind=MoveKind.END)
    assert choice.FAILURE_COST == 1.0
    tried = Candidate(step, 2.0, None, None, True, 1.0, 10.0, failures=1)  # as dear as a 3.0 plan now
    same = Candidate(step, 2.0, None, None, True, 1.0, 500.0)  # the same plan cost, more effort, not tried
    dear = Candidate(step, 5.0, None, None, True, 1.0, 1.0)  # a dearer plan (an R1 flip, say)
    twice = Candidate(step, 2.0, None, None, True, 1.0, 10.0, failures=2)
    often = Candidate(step, 2.0, None, None, True, 1.0, 10.0, failures=4)
    assert sorted([often, twice, dear, tried, same], key=Candidate.sort_key) == [same, tried, twice, dear, often]


@pytest.mark.parametrize("code", ["O1- U1- O2+ U2+", "U1+ U2- O3- O2- O1+ U3-", "O1+ U2+ O3+ U1+ O2+ U3+"])
@pytest.mark.parametrize("costs", [None, "r1=4,r2=2.5"])
def test_every_first_move_starts_a_plan_of_the_least_cost(code, costs):
    d = parse(code)
    c = moves.Costs.parse(costs) if costs else moves.Costs()
    best = moves.plan(d, "optimal", costs=c).cost
    found = first_moves(d, c)
    assert found
    for step, cost in found:
        assert cost == pytest.approx(best)
        rest = moves.plan(step.result, "optimal", costs=c)
        assert rest.reached_zero and c.of(step.kind) + rest.cost == pytest.approx(best)
    every = {(m.kind, m.end, tuple(m.crossings)) for m in find_moves(d, [MoveKind.R2, MoveKind.R1, MoveKind.END])}
    assert {(s.kind, s.end, tuple(s.crossings)) for s, _ in found} <= every


def _end_plan(a, b):
    scene = Scene.from_polylines([np.array(a, float), np.array(b, float)], widths=[8.0, 8.0])
    pull = [m for m in find_moves(scene.diagram, ["END"]) if m.end == (0, "head")][0]
    return scene, plan_grasp(scene, pull)


def test_candidates_rank_by_plan_cost_then_reach_then_effort():
    scene, gplan = _end_plan([[200, 160, 0], [500, 160, 0]], [[300, 60, 1], [300, 260, 1]])
    step = SimpleNamespace(kind=MoveKind.END)
    near = Candidate(step, 2.0, gplan, None, True, 1.0, 100.0)
    far = Candidate(step, 2.0, gplan, None, True, 1.0, 300.0)
    cut = Candidate(step, 2.0, gplan, None, True, 0.5, 100.0)  # half its pull lost to the limits
    out = Candidate(step, 2.0, gplan, None, False, 1.0, 10.0)
    dear = Candidate(step, 3.0, gplan, None, True, 1.0, 1.0)
    failed = Candidate(step, 2.0, error="no grasp")
    assert cut.effort == pytest.approx(100.0 + 2 * gplan.pull_px)
    ranked = sorted([dear, failed, out, cut, far, near], key=Candidate.sort_key)
    assert ranked == [near, far, cut, out, failed, dear]


def test_an_end_pull_cut_by_the_border_is_turned_to_keep_more_of_it(monkeypatch):
    from robot import loop

    monkeypatch.setattr(loop, "VIEW_MARGIN_PX", 50.0)  # the view margin this scene was drawn for
    scene, gplan = _end_plan([[420, 160, 0], [630, 160, 0]], [[520, 60, 1], [520, 260, 1]])
    assert gplan.target[0] > 640 - loop.VIEW_MARGIN_PX  # the seed's pull runs to the right, out of the view
    camera = SimpleNamespace(width=640, height=320)
    world = SimpleNamespace(camera=camera)
    straight = _in_view_target(gplan, camera).pull_px
    turned = _clearest_end_pull(scene, gplan, world, "head")
    assert _in_view_target(turned, camera).pull_px > straight + 20
    assert turned.pull_px == pytest.approx(gplan.pull_px)  # the same pull, in another direction
    away = np.subtract(turned.target, turned.grasp) @ np.subtract(gplan.grasp, scene.crossings[1].centre)
    assert away > 0  # still away from the crossing
    assert any("turned" in w for w in turned.warnings)
    inside, _ = _end_plan([[200, 160, 0], [500, 160, 0]], [[300, 60, 1], [300, 260, 1]])
    pull = [m for m in find_moves(inside.diagram, ["END"]) if m.end == (0, "head")][0]
    kept = _clearest_end_pull(inside, plan_grasp(inside, pull), world, "head")
    assert not any("turned" in w for w in kept.warnings)  # nothing to gain: left as the seed planned it


def test_an_end_pull_across_another_strand_is_turned_clear_of_it_when_asked(monkeypatch):
    # rope 1 runs right from its head under rope 2 (x = 300) and under rope 3 (x = 420, y 100-220): the seed's
    # pull from the grasp (336, 160) runs along rope 1 to (499, 160), across rope 3
    a, b, c = [[200, 160, 0], [500, 160, 0]], [[300, 60, 1], [300, 260, 1]], [[420, 100, 1], [420, 220, 1]]
    scene = Scene.from_polylines([np.array(v, float) for v in (a, b, c)], widths=[8.0, 8.0, 8.0])
    pull = [m for m in find_moves(scene.diagram, ["END"]) if m.end == (0, "head")][0]
    gplan = plan_grasp(scene, pull)
    assert gplan.grasp == pytest.approx((336.0, 160.0)) and pull_crossings(scene, gplan, "head") == 1
    world = SimpleNamespace(camera=SimpleNamespace(width=640, height=320))
    assert _clearest_end_pull(scene, gplan, world, "head") == gplan  # by default crossings do not turn a pull
    monkeypatch.setattr(choice, "CROSSED_PX", 100.0)
    turned = _clearest_end_pull(scene, gplan, world, "head")
    assert pull_crossings(scene, turned, "head") == 0
    d = np.subtract(turned.target, turned.grasp)
    assert math.degrees(abs(math.atan2(d[1], d[0]))) == pytest.approx(40.0)  # the least turn that clears rope 3
    assert turned.pull_px == pytest.approx(gplan.pull_px)
    assert any("cross less rope" in w for w in turned.warnings)
    # the tail's pull (grasp (384, 160), left along rope 1) crosses rope 2; rope 1 itself is not counted
    tail = [m for m in find_moves(scene.diagram, ["END"]) if m.end == (0, "tail")][0]
    assert pull_crossings(scene, plan_grasp(scene, tail), "tail") == 1
    alone = Scene.from_polylines([np.array(v, float) for v in (a, b)], widths=[8.0, 8.0])
    head = [m for m in find_moves(alone.diagram, ["END"]) if m.end == (0, "head")][0]
    assert pull_crossings(alone, plan_grasp(alone, head), "head") == 0


def test_end_target_pulls_by_the_arc_length_of_a_curled_end():
    straight, gplan = _end_plan([[200, 160, 0], [500, 160, 0]], [[300, 60, 1], [300, 260, 1]])
    assert end_target(straight, gplan, "head", factor=1.2) == pytest.approx(gplan.target)  # arc = chord here
    curl = [[240, 150, 0], [240, 100, 0], [170, 100, 0], [170, 170, 0], [500, 170, 0]]  # the end curls back
    scene, gplan = _end_plan(curl, [[300, 60, 1], [300, 260, 1]])
    arc = gplan.arc_length
    t = end_target(scene, gplan, "head", factor=1.2)
    assert math.dist(t, gplan.grasp) == pytest.approx(1.2 * arc)
    assert math.dist(t, gplan.grasp) > gplan.pull_px + 100  # the seed's straight distance is far shorter
    direction = np.subtract(t, gplan.grasp) / math.dist(t, gplan.grasp)
    seed = np.subtract(gplan.target, gplan.grasp) / gplan.pull_px
    assert direction == pytest.approx(seed)


pytest.importorskip("pybullet")


def test_a_rope_dragged_out_of_view_is_drawn_back_toward_the_middle():
    from knotcore.diagram import End
    from robot.choice import RECOVERY_GRASP_PX, view_recovery
    from robot.loop import scene_from_world
    from robot.sim.rope import RopeSpec
    from robot.sim.world import World

    with World(seed=1) as world:
        y = np.linspace(-0.1, 0.5, 40)  # the view ends at y = 0.42 m: the rope's tail lies out of it
        world.add_rope(np.column_stack([np.full(40, 0.5), y, np.full(40, 0.006)]), RopeSpec(length=0.59))
        world.settle(0.5)
        scene = scene_from_world(world)
        strand = scene.diagram.strands[0]
        assert End.OUT_OF_VIEW in (strand.head, strand.tail)
        drag = view_recovery(scene, world, mask=None, lift=0.1)
        w, h = scene.image_size
        border = scene.ropes[0].polyline[0 if strand.head is End.OUT_OF_VIEW else -1][:2]
        assert drag is not None and drag.strand == 0
        assert math.dist(drag.grasp, border) == pytest.approx(RECOVERY_GRASP_PX[0], abs=2.0)
        centre = np.array([(w - 1) / 2, (h - 1) / 2])
        assert np.linalg.norm(np.subtract(drag.target, centre)) < np.linalg.norm(np.subtract(drag.grasp, centre)) - 50
        assert drag.to_json()["rule"] == "view-recovery"
        yy, xx = np.mgrid[0:h, 0:w]
        reach = np.hypot(xx - border[0], yy - border[1]) > 120.0  # the arm reaches no rope near the border
        far = view_recovery(scene, world, mask=reach, lift=0.1)
        assert far is not None and math.dist(far.grasp, border) == pytest.approx(150.0, abs=3.0)
        world.remove_ropes()
        inside = np.column_stack([np.full(40, 0.5), np.linspace(-0.2, 0.2, 40), np.full(40, 0.006)])
        world.add_rope(inside, RopeSpec(length=0.39))
        world.settle(0.5)
        assert view_recovery(scene_from_world(world), world, mask=None, lift=0.1) is None  # all in view


def test_a_view_recovery_can_turn_its_carry_off_rope_that_lies_across_the_way_to_the_middle(monkeypatch):
    from robot import choice
    from robot.choice import view_recoveries, view_recovery
    from robot.grasp import path_crossings
    from robot.loop import scene_from_world
    from robot.sim.rope import RopeSpec
    from robot.sim.world import World

    def table(u, v):  # the default camera: 768.75 px a metre, image x along table -y, image y along table -x
        return 0.5 + (160.0 - v) / 768.75, (320.0 - u) / 768.75

    with World(seed=1) as world:
        out = np.array([table(u, 100.0) for u in np.linspace(-80.0, 300.0, 40)])  # leaves the view on the left
        world.add_rope(np.column_stack([out, np.full(40, 0.006)]), RopeSpec(length=float(380 / 768.75)))
        across = np.array([table(110.0, v) for v in np.linspace(80.0, 150.0, 12)])  # across the way to the middle
        world.add_rope(np.column_stack([across, np.full(12, 0.018)]), RopeSpec(length=float(70 / 768.75)))
        world.settle(0.5)
        scene = scene_from_world(world)
        rope = scene.ropes[0]
        head_out = math.dist(rope.point_at(0.0), (0.0, 100.0)) < math.dist(rope.point_at(rope.length), (0.0, 100.0))
        behind = [(0, 0.0, 80.0)] if head_out else [(0, rope.length - 80.0, rope.length)]

        def crossed(drag):
            return path_crossings(scene, drag.grasp, drag.target, behind)

        assert choice.RECOVERY_TURNS_DEG == ()  # the default: toward the middle only
        straight = view_recovery(scene, world, mask=None, lift=0.1)
        assert straight is not None and crossed(straight) == 1  # toward the middle: over the short rope
        monkeypatch.setattr(choice, "RECOVERY_TURNS_DEG", (30.0, 60.0, 90.0))
        turned = view_recovery(scene, world, mask=None, lift=0.1)
        assert turned is not None and turned.grasp == pytest.approx(straight.grasp)
        assert crossed(turned) == 0
        assert turned.target[0] > turned.grasp[0] + 50  # still drawn well into the view
        assert math.dist(turned.grasp, turned.target) > choice.RECOVERY_PULL_PX / 2
        first = [d for d in view_recoveries(scene, world, mask=None, lift=0.1) if d.grasp == turned.grasp]
        short = [math.dist(d.grasp, d.target) < choice.RECOVERY_PULL_PX / 2 for d in first]
        assert len(first) == 1 + 2 * len(choice.RECOVERY_TURNS_DEG) and any(short)  # the border cuts some short
        assert short == sorted(short)  # ... and those come last, however clear their paths


def test_rope_out_of_the_arms_reach_is_grasped_where_it_reaches_and_drawn_toward_the_middle():
    from robot.choice import REACH_INSET_PX, REACH_SPACING_PX, reach_recoveries
    from robot.loop import scene_from_world
    from robot.sim.reach import in_reach, reach_mask
    from robot.sim.rope import RopeSpec
    from robot.sim.world import World

    with World(seed=1) as world:
        # along x at y = 0, from 0.31 m (nearer the base than the arm reaches, 0.39 m) to 0.55 m
        x = np.linspace(0.31, 0.55, 30)
        world.add_rope(np.column_stack([x, np.zeros(30), np.full(30, 0.006)]), RopeSpec(length=0.24))
        world.settle(0.5)
        scene = scene_from_world(world)
        mask = reach_mask(world.camera, tool=world.tool, heights=(0.006, 0.106))
        near = tuple(world.camera.pixel_from_table(np.array([0.32, 0.0, 0.0]))[:2])
        assert not in_reach(mask, np.array([near]))[0]
        drags = reach_recoveries(scene, world, mask=mask, lift=0.1, strand=0, near=near)
        assert 1 <= len(drags) <= 4
        grasps = np.array([d.grasp for d in drags])
        assert in_reach(mask, grasps).all()
        assert np.all(np.diff(np.hypot(*(grasps - near).T)) > 0)  # nearest the wanted grasp first
        assert np.all(np.hypot(*np.diff(grasps, axis=0).T) >= REACH_SPACING_PX - 2.0)
        assert min(np.hypot(*(p - np.array(near))) for p in grasps) > REACH_INSET_PX
        w, h = scene.image_size
        away = np.array([(w - 1) / 2, (h - 1) / 2]) - near  # from the wanted grasp toward the middle of the view
        for d in drags:
            pull = np.subtract(d.target, d.grasp)
            assert pull @ away / np.linalg.norm(away) > 0.9 * np.linalg.norm(pull) > 50
        assert drags[0].to_json()["rule"] == "reach-recovery" and "reach" in drags[0].to_json()["summary"]
        nowhere = np.zeros_like(mask)
        assert reach_recoveries(scene, world, mask=nowhere, lift=0.1, strand=0, near=near) == []


def test_costs_from_text():
    from robot.choice import ARM_COSTS, parse_costs

    assert parse_costs(None) is None and parse_costs("unit") is None
    assert parse_costs("arm") == moves.Costs.parse(ARM_COSTS)
    arm = parse_costs("arm")
    assert arm.end <= arm.r1 and 2 * arm.end < arm.r2  # end pulls first (R1 as cheap when it is pulled tight)
    assert parse_costs("r2=3") == moves.Costs(r2=3.0)
    with pytest.raises(moves.MovesError, match="name=value"):
        parse_costs("fast")


def test_a_diagram_with_too_many_crossings_is_not_ranked():
    from robot.choice import RANK_MAX_CROSSINGS

    n = RANK_MAX_CROSSINGS + 1  # a rope coiled n + 1 times: a long chain of kinks
    code = " ".join(f"U{i}- O{i}-" for i in range(1, n + 1))
    assert len(parse(code)) == n and first_moves(parse(code)) == []
    small = " ".join(f"U{i}- O{i}-" for i in range(1, 4))
    assert first_moves(parse(small))


def test_ranked_moves_put_a_move_that_failed_here_last_and_widen_the_choice():
    from robot.loop import scene_from_world
    from robot.sim.reach import reach_mask
    from robot.sim.tangles import make_tangle
    from robot.sim.world import World

    with World(seed=2) as world:
        make_tangle(world, 2, seed=2)
        scene = scene_from_world(world)
        mask = reach_mask(world.camera, tool=world.tool, heights=(0.006, 0.106))
        costs = choice.parse_costs("arm")
        first = choice.ranked_moves(scene, world, costs, mask=mask, lift=0.1)
        assert first and all(c.failures == 0 for c in first)
        best = choice.move_key(first[0].move)
        again = choice.ranked_moves(scene, world, costs, mask=mask, lift=0.1, failed={best: 1})
        assert choice.move_key(again[-1].move) == best and again[-1].failures == 1
        assert choice.move_key(again[0].move) != best
        # the first moves of plans up to FAILURE_COST dearer are candidates now, not only the cheapest
        wider = first_moves(scene.diagram, costs, slack=choice.FAILURE_COST)
        assert {choice.move_key(c.move) for c in again} == {choice.move_key(m) for m, _ in wider}
        thrice = choice.ranked_moves(scene, world, costs, mask=mask, lift=0.1, failed={best: 3})
        assert len(thrice) == len(first_moves(scene.diagram, costs, slack=3 * choice.FAILURE_COST))


def test_rope_near_the_border_is_carried_toward_the_middle_to_make_room():
    from robot.choice import room_recoveries
    from robot.loop import scene_from_world
    from robot.sim.reach import reach_mask
    from robot.sim.rope import RopeSpec
    from robot.sim.world import World

    with World(seed=1) as world:
        x = np.linspace(0.45, 0.6, 20)  # near the left border of the view (table y = +0.38 m)
        world.add_rope(np.column_stack([x, np.full(20, 0.38), np.full(20, 0.006)]), RopeSpec(length=0.15))
        world.settle(0.5)
        scene = scene_from_world(world)
        mask = reach_mask(world.camera, tool=world.tool, heights=(0.006, 0.106))
        near = tuple(scene.ropes[0].point_at(scene.ropes[0].length / 2))
        assert near[0] < 60  # in view, close to the border
        drags = room_recoveries(scene, world, mask=mask, lift=0.1, strand=0, near=near)
        assert drags and all(d.rule == "room-recovery" for d in drags)
        for d in drags:
            assert d.target[0] > d.grasp[0] + 50  # toward the middle of the view
        assert "toward the middle" in drags[0].to_json()["summary"]
        assert drags[0].purpose == "toward the middle, away from the border"


def test_end_pulls_by_constructions_that_seldom_made_progress_are_doubtful():
    from robot.choice import doubtful_pull
    from robot.grasp import GraspRule, plan_tip_carry

    # rope 1's head end passes under rope 2: the seed's ring pull slides it out; not doubtful
    under, gplan = _end_plan([[200, 160, 0], [500, 160, 0]], [[300, 60, 1], [300, 260, 1]])
    pull = [m for m in find_moves(under.diagram, ["END"]) if m.end == (0, "head")][0]
    assert gplan.rule is GraspRule.SEED_RING and not doubtful_pull(under, pull, gplan)
    # the same end passing over: the ring pull is doubtful, the tip carry is not
    over, ring = _end_plan([[200, 160, 1], [500, 160, 1]], [[300, 60, 0], [300, 260, 0]])
    pull = [m for m in find_moves(over.diagram, ["END"]) if m.end == (0, "head")][0]
    assert ring.rule is GraspRule.SEED_RING and doubtful_pull(over, pull, ring)
    tip = plan_tip_carry(over, pull)
    assert tip is not None and not doubtful_pull(over, pull, tip)
    # a polyline-fallback pull is doubtful, and so is an R1; an R2 is not
    fallback = replace(gplan, rule=GraspRule.POLYLINE_FALLBACK)
    assert doubtful_pull(under, [m for m in find_moves(under.diagram, ["END"]) if m.end == (0, "head")][0], fallback)
    assert doubtful_pull(under, SimpleNamespace(kind=MoveKind.R1, end=None), fallback)
    assert not doubtful_pull(under, SimpleNamespace(kind=MoveKind.R2, end=None), fallback)


def test_equally_cheap_moves_rank_a_doubtful_end_pull_after_a_sure_one(monkeypatch):
    scene, gplan = _end_plan([[200, 160, 0], [500, 160, 0]], [[300, 60, 1], [300, 260, 1]])
    step = SimpleNamespace(kind=MoveKind.END)
    doubtful = Candidate(step, 2.0, gplan, None, True, 1.0, 10.0, doubt=1)
    sure = Candidate(step, 2.0, gplan, None, True, 1.0, 300.0)
    dearer = Candidate(step, 3.0, gplan, None, True, 1.0, 1.0)
    assert sorted([dearer, doubtful, sure], key=Candidate.sort_key) == [sure, doubtful, dearer]
    long_loop = Candidate(step, 2.0, gplan, None, True, 1.0, 1.0, doubt=2)
    assert doubtful.doubtful and long_loop.doubtful and not sure.doubtful
    assert sorted([long_loop, dearer, doubtful, sure], key=Candidate.sort_key) == [sure, doubtful, long_loop, dearer]
    monkeypatch.setattr(choice, "PREFER_SURE", False)
    assert sorted([dearer, doubtful, sure], key=Candidate.sort_key) == [doubtful, sure, dearer]


def test_a_sure_pull_cut_short_is_doubtful_and_a_long_tightening_more_so(monkeypatch):
    from robot.choice import pull_doubt
    from robot.grasp import plan_r1_tighten

    under, gplan = _end_plan([[200, 160, 0], [500, 160, 0]], [[300, 60, 1], [300, 260, 1]])
    pull = [m for m in find_moves(under.diagram, ["END"]) if m.end == (0, "head")][0]
    assert pull_doubt(under, pull, gplan, 1.0) == 0
    assert pull_doubt(under, pull, gplan, choice.SURE_KEPT_MIN) == 0
    assert pull_doubt(under, pull, gplan, choice.SURE_KEPT_MIN - 0.01) == 1  # the border cut most of it off
    scene = loop_scene()
    r1 = [m for m in find_moves(scene.diagram, ["R1"]) if not m.inverse][0]
    tight = plan_r1_tighten(scene, r1)[0]
    crossing = scene.crossings[r1.crossings[0]]
    loop = abs(crossing.over.arc_length - crossing.under.arc_length)
    monkeypatch.setattr(choice, "LONG_LOOP_PX", loop + 1.0)
    assert pull_doubt(scene, r1, tight, 1.0) == 1
    monkeypatch.setattr(choice, "LONG_LOOP_PX", loop - 1.0)
    assert pull_doubt(scene, r1, tight, 1.0) == 2


def test_a_fallback_pull_of_an_end_that_passes_over_is_the_most_doubtful(monkeypatch):
    from robot.choice import pull_doubt
    from robot.grasp import GraspRule

    under, gplan = _end_plan([[200, 160, 0], [500, 160, 0]], [[300, 60, 1], [300, 260, 1]])
    over, ring = _end_plan([[200, 160, 1], [500, 160, 1]], [[300, 60, 0], [300, 260, 0]])
    head = [m for m in find_moves(under.diagram, ["END"]) if m.end == (0, "head")][0]
    over_head = [m for m in find_moves(over.diagram, ["END"]) if m.end == (0, "head")][0]
    fallback_under = replace(gplan, rule=GraspRule.POLYLINE_FALLBACK)
    fallback_over = replace(ring, rule=GraspRule.POLYLINE_FALLBACK)
    assert pull_doubt(under, head, fallback_under, 1.0) == 1
    assert pull_doubt(over, over_head, fallback_over, 1.0) == choice.OVER_FALLBACK_DOUBT == 2
    assert pull_doubt(over, over_head, ring, 1.0) == 1  # the seed's ring pull of the same end: doubtful only
    monkeypatch.setattr(choice, "OVER_FALLBACK_DOUBT", 1)
    assert pull_doubt(over, over_head, fallback_over, 1.0) == 1


def test_a_candidate_says_why_it_ranked_where_it_did():
    from moves.abstract import AbstractMove

    # rope 1's head runs from x=200 to the crossing with rope 2 at x=300, passing under it: 100 px drawn through
    scene, gplan = _end_plan([[200, 160, 0], [500, 160, 0]], [[300, 60, 1], [300, 260, 1]])
    pull = [m for m in find_moves(scene.diagram, ["END"]) if m.end == (0, "head")][0]
    cand = Candidate(AbstractMove.from_move(pull), 1.0, gplan, None, True, 0.5, 150.0, failures=1, doubt=1)
    out = cand.to_json(scene)
    assert out["end_passes"] == "under" and out["end_px"] == pytest.approx(100.0, abs=1.0)
    assert (out["plan_cost"], out["failures"], out["doubt"], out["kept"], out["drag_px"]) == (1.0, 1, 1, 0.5, 150.0)
    assert out["effort"] == pytest.approx(cand.effort, abs=0.1) and out["effort"] > 150.0  # half the pull was cut
    assert "end_passes" not in cand.to_json()  # without the scene: no end geometry
    assert Candidate(AbstractMove.from_move(pull), 1.0, error="no grasp").to_json()["effort"] is None


def test_a_tip_carry_lands_its_tip_nearer_the_border_than_a_pull_may_end():
    from robot import loop
    from robot.choice import grasp_for
    from robot.grasp import GraspRule, plan_tip_carry
    from robot.sim.world import World

    # rope 1's head passes over rope 2 at (360, 250), 60 px from the end; rope 3 (y = 222) blocks every carry
    # upward, so the tip can only be laid below, 29 px from the bottom border
    ropes = [[[300, 250, 1], [500, 250, 1]], [[360, 100, 0], [360, 300, 0]], [[330, 222, 2], [600, 222, 2]]]
    scene = Scene.from_polylines([np.array(r, float) for r in ropes], widths=[8.0, 8.0, 8.0])
    pull = [m for m in find_moves(scene.diagram, ["END"]) if m.end == (0, "head")][0]
    assert plan_tip_carry(scene, pull, margin=loop.VIEW_MARGIN_PX) is None
    tip = plan_tip_carry(scene, pull, margin=loop.TIP_VIEW_MARGIN_PX)
    assert tip is not None and loop.TIP_VIEW_MARGIN_PX <= 319 - tip.target[1] < loop.VIEW_MARGIN_PX
    camera = SimpleNamespace(width=640, height=320)
    assert _in_view_target(tip, camera, margin=loop.TIP_VIEW_MARGIN_PX) is tip
    assert _in_view_target(tip, camera).pull_px < tip.pull_px  # the margin of other pulls would cut it short
    with World(seed=1) as world:  # the loop's grasp: the tip carry, its target kept
        gplan, _, kept = grasp_for(scene, pull, world, mask=None, lift=0.1)
    assert gplan.rule is GraspRule.TIP_CARRY and gplan.target == pytest.approx(tip.target) and kept == 1.0


def test_a_spread_takes_the_outermost_free_end_away_from_the_middle_of_its_rope():
    from robot.choice import RECOVERY_GRASP_PX, spread_moves
    from robot.loop import scene_from_world
    from robot.sim.rope import RopeSpec
    from robot.sim.world import World

    with World(seed=1) as world:  # an L: the long leg's end lies farther from the rope's middle
        a = np.column_stack([np.full(30, 0.45), np.linspace(-0.25, 0.15, 30), np.full(30, 0.006)])
        b = np.column_stack([np.linspace(0.45, 0.6, 12)[1:], np.full(11, 0.15), np.full(11, 0.006)])
        world.add_rope(np.vstack([a, b]), RopeSpec(length=0.54))
        world.settle(0.5)
        scene = scene_from_world(world)
        rope = scene.ropes[0]
        tips = [rope.point_at(0.0), rope.point_at(rope.length)]
        middle = rope.polyline.mean(axis=0)
        far = int(np.argmax([np.hypot(*(t - middle)) for t in tips]))
        drags = spread_moves(scene, world, mask=None, lift=0.1)
        assert drags and all(d.rule == "spread" and d.strand == 0 for d in drags)
        first = drags[0]
        assert math.dist(first.grasp, tips[far]) == pytest.approx(RECOVERY_GRASP_PX[0], abs=3.0)
        out = np.subtract(first.grasp, middle)
        step = np.subtract(first.target, first.grasp)
        assert step @ out / np.linalg.norm(out) > 0.9 * np.linalg.norm(step) > 50  # straight away from the middle
        assert first.to_json()["summary"].startswith("draw rope 1 away from the middle")
        second = spread_moves(scene, world, mask=None, lift=0.1, turn=1)[0]  # a second spread: the other end
        assert math.dist(second.grasp, tips[1 - far]) == pytest.approx(RECOVERY_GRASP_PX[0], abs=3.0)
        w, h = scene.image_size
        assert spread_moves(scene, world, mask=np.zeros((h, w), bool), lift=0.1) == []  # nothing in reach


def _kink_scene(dy: float = 60.0) -> Scene:
    """One rope, left to right at y = ``dy`` + 45, with a round kink loop above its crossing (x = 320) and
    straight legs 200 px long: room in the view to pull either leg."""
    t = np.linspace(-np.pi, np.pi, 300)
    x, y = 20 * t - 45 * np.sin(t), -45 * np.cos(t)
    left = np.column_stack([np.linspace(x[0] - 200, x[0], 60, endpoint=False), np.full(60, y[0])])
    right = np.column_stack([np.linspace(x[-1], x[-1] + 200, 60)[1:], np.full(59, y[-1])])
    pts = np.vstack([left, np.column_stack([x, y]), right])
    z = np.concatenate([np.full(60, -4.0), t, np.full(59, 4.0)])
    return Scene.from_polylines([np.column_stack([320 + pts[:, 0], dy + pts[:, 1], z])], widths=[9.0])


def test_grasp_variants_are_the_other_construction_and_longer_pulls(monkeypatch):
    pytest.importorskip("pybullet")
    from moves.abstract import AbstractMove
    from robot.grasp import GraspRule
    from robot.sim.world import World

    opts = {"mask": None, "lift": 0.1, "r1": "tighten"}
    kink = _kink_scene()
    r1 = AbstractMove.from_move([m for m in find_moves(kink.diagram, ["R1"]) if not m.inverse][0])
    two, _ = _end_plan([[200, 160, 1], [500, 160, 1]], [[300, 60, 0], [300, 260, 0]])  # rope 1's head passes over
    head = AbstractMove.from_move([m for m in find_moves(two.diagram, ["END"]) if m.end == (0, "head")][0])
    with World(seed=1) as world:
        own = choice._candidate(kink, world, r1, 1.0, 0, opts)
        out = choice.grasp_variants(kink, world, own, **opts)
        assert [v.variant for v in out] == ["other grasp", "pull x1.5", "other grasp, pull x1.5"]
        assert all(v.move is r1 and v.plan_cost == own.plan_cost for v in out)
        other, longer = out[0].gplan, out[1].gplan
        assert other.rule is GraspRule.R1_TIGHTEN and other.grasp[0] == pytest.approx(640 - own.gplan.grasp[0])
        assert longer.grasp == own.gplan.grasp and longer.pull_px > 1.4 * own.gplan.pull_px
        assert out[1].to_json()["variant"] == "pull x1.5" and "variant" not in own.to_json()
        tip = choice._candidate(two, world, head, 1.0, 0, opts)
        assert tip.gplan.rule is GraspRule.TIP_CARRY
        ring = choice.grasp_variants(two, world, tip, **opts)
        # a tip carry is placed, not pulled: its only variants are the seed's ring pull and that pulled longer
        assert [(v.variant, v.gplan.rule) for v in ring] == [
            ("other grasp", GraspRule.SEED_RING),
            ("other grasp, pull x1.5", GraspRule.SEED_RING),
        ]
        monkeypatch.setattr(choice, "VARIANT_MIN_PULL_PX", 1000.0)  # every pull too short: no variant
        assert choice.grasp_variants(kink, world, own, **opts) == []
        with pytest.raises(ValueError, match="alternative must be 0, 1 or 2"):
            choice.grasp_for(kink, r1.to_move(kink.diagram), world, alternative=3, **opts)
        with pytest.raises(GraspError, match="no bold tip carry"):
            choice.grasp_for(kink, r1.to_move(kink.diagram), world, alternative=2, **opts)


def test_an_end_too_long_for_the_tip_carry_gets_the_bold_one_as_its_first_variant(monkeypatch):
    pytest.importorskip("pybullet")
    from moves.abstract import AbstractMove
    from robot.grasp import TIP_MAX_PX, GraspRule
    from robot.sim.world import World

    opts = {"mask": None, "lift": 0.1, "r1": "tighten"}
    start = 300 - TIP_MAX_PX - 20  # rope 1's head passes over rope 2 (x = 300) 220 px from its end
    two, _ = _end_plan([[start, 160, 1], [500, 160, 1]], [[300, 60, 0], [300, 260, 0]])
    head = AbstractMove.from_move([m for m in find_moves(two.diagram, ["END"]) if m.end == (0, "head")][0])
    with World(seed=1) as world:
        own = choice._candidate(two, world, head, 1.0, 0, opts)
        assert own.gplan.rule is not GraspRule.TIP_CARRY
        out = choice.grasp_variants(two, world, own, **opts)
        assert out[0].variant == "bold tip carry" and out[0].gplan.rule is GraspRule.TIP_CARRY
        assert out[0].gplan.target[0] > 300 and out[0].doubt == 0  # beyond the strand, a sure construction
        monkeypatch.setattr(choice, "BOLD_TIP_VARIANT", False)
        assert "bold tip carry" not in [v.variant for v in choice.grasp_variants(two, world, own, **opts)]
