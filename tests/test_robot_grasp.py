"""Grasp planning in image space (robot.grasp): every rule checked against the scenes' own polylines."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from knotcore.primitives import Move, MoveKind, Turn, Which, find_moves, find_r1_creations
from moves.abstract import AbstractMove
from perception.scene import Scene
from robot import grasp
from robot.grasp import (
    FALLBACK_GRASP_MIN_PX,
    FALLBACK_GRASP_WIDTHS,
    IMAGE_MARGIN_PX,
    LIFT_M,
    PULL_FACTOR,
    RING_RADIUS_PX,
    TIGHTEN_EXTRA_PX,
    TIGHTEN_GRASP_PX,
    GraspError,
    GraspPlan,
    GraspRule,
    grasp_yaw,
    plan_grasp,
    plan_r1_tighten,
    rope_mask,
)
from robot.grasp_draw import draw_grasp, save_grasp_picture
from tests import grasp_scenes as gs

# -- ground truth from the scene, computed independently of robot.grasp --------------------------------


def edge_points(scene: Scene, strand: int, edge: int) -> np.ndarray:
    """Points along edge ``edge`` of an open strand (between passages edge-1 and edge), from the scene."""
    st = scene.diagram.strands[strand]
    rope = scene.ropes[strand]
    arcs = []
    for p in st.passages:
        c = scene.crossings[p.label]
        arcs.append((c.over if p.over else c.under).arc_length)
    lo = arcs[edge - 1] if edge > 0 else 0.0
    hi = arcs[edge] if edge < len(arcs) else rope.length
    return np.array([rope.point_at(s) for s in np.linspace(lo, hi, 200)])


def distance_to_edge(scene: Scene, strand: int, edge: int, point) -> float:
    pts = edge_points(scene, strand, edge)
    return float(np.min(np.hypot(pts[:, 0] - point[0], pts[:, 1] - point[1])))


def assert_on_segment(scene: Scene, plan: GraspPlan, strand: int, edge: int) -> None:
    """The grasp lies within the rope width of the edge, and no other edge of any rope is nearer."""
    width = scene.ropes[strand].width
    d = distance_to_edge(scene, strand, edge, plan.grasp)
    assert d <= width, f"grasp {plan.grasp} is {d:.1f} px from rope {strand + 1} edge {edge}"
    for s, st in enumerate(scene.diagram.strands):
        for e in range(len(st.passages) + 1):
            if (s, e) != (strand, edge):
                assert distance_to_edge(scene, s, e, plan.grasp) >= d - 0.5, (s, e, plan.grasp)
    assert plan.strand == strand and plan.segment.edge == edge


def cross(a: np.ndarray, b: np.ndarray) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def moves_of(scene: Scene, kind: str) -> list[Move]:
    return find_moves(scene.diagram, [kind])


# -- (d) end pull ---------------------------------------------------------------------------------------


def test_end_pull_ring_grasps_beyond_the_crossing_and_pulls_1_2_times():
    scene = gs.cross_scene()
    pulls = moves_of(scene, "END")
    assert len(pulls) == 4
    for m in pulls:
        plan = plan_grasp(scene, m)
        assert plan.rule is GraspRule.SEED_RING
        assert len(plan.construction.hits) == 4
        assert_on_segment(scene, plan, m.grasp.strand, m.grasp.edge)
        strand, side = m.end
        end = scene.ropes[strand].polyline[0 if side == "head" else -1]
        o = np.array(scene.crossings[m.crossings[0]].centre)
        g, t = np.array(plan.grasp), np.array(plan.target)
        # the farthest ring intersection from the end: on the ring, on the far side of the crossing
        assert math.isclose(float(np.hypot(*(g - o))), RING_RADIUS_PX, abs_tol=1.0)
        assert float(np.dot(g - o, end - o)) < 0
        # the pull runs from the crossing through the grasp point, away from the crossing
        u = (g - o) / np.hypot(*(g - o))
        assert float(np.dot(t - g, u)) > 0
        assert abs(float(cross(t - g, u))) < 1e-6 * plan.pull_px + 0.01
        if plan.construction.unclipped_target is None:
            assert plan.pull_px == pytest.approx(PULL_FACTOR * float(np.hypot(*(g - end))), rel=1e-3)
        else:
            assert plan.pull_px < PULL_FACTOR * float(np.hypot(*(g - end)))
        assert plan.lift_m == LIFT_M == 0.1
        assert plan.rotation is None


def test_end_pull_falls_back_when_the_ring_meets_the_rope_twice():
    scene = gs.short_ends_scene()  # both ropes end inside the ring
    for m in moves_of(scene, "END"):
        plan = plan_grasp(scene, m)
        assert len(plan.construction.hits) == 2
        assert plan.rule is GraspRule.POLYLINE_FALLBACK
        assert any("meets the rope in 2 places" in w for w in plan.warnings)
        assert_on_segment(scene, plan, m.grasp.strand, m.grasp.edge)


def test_end_pull_fallback_near_grasps_near_the_crossing_and_pulls_by_the_arc_from_the_end(monkeypatch):
    # rope 1's head curls within the ring (which meets the rope 3 times): 55 px of rope, end to crossing
    a = np.array([[310.0, 145.0, 0.0], [295.0, 145.0, 0.0], [295.0, 160.0, 0.0], [500.0, 160.0, 0.0]])
    b = np.array([[320.0, 60.0, 1.0], [320.0, 260.0, 1.0]])
    scene = Scene.from_polylines([a, b], widths=[gs.WIDTH, gs.WIDTH])
    m = next(m for m in moves_of(scene, "END") if m.end == (0, "head"))
    # the default: the ring-radius point, the straight distance
    old = plan_grasp(scene, m)
    assert old.rule is GraspRule.POLYLINE_FALLBACK
    assert old.grasp == pytest.approx((320.0 + RING_RADIUS_PX, 160.0), abs=0.5)
    end = np.array([310.0, 145.0])
    assert old.pull_px == pytest.approx(PULL_FACTOR * float(np.hypot(*(np.array(old.grasp) - end))), rel=1e-3)
    monkeypatch.setattr(grasp, "FALLBACK_NEAR", True)
    plan = plan_grasp(scene, m)
    assert plan.rule is GraspRule.POLYLINE_FALLBACK and any("3 places" in w for w in plan.warnings)
    reach = max(FALLBACK_GRASP_WIDTHS * gs.WIDTH, FALLBACK_GRASP_MIN_PX)
    crossing = scene.crossings[m.crossings[0]]
    assert plan.arc_length == pytest.approx(crossing.under.arc_length + reach, abs=0.5)
    assert plan.grasp == pytest.approx((320.0 + reach, 160.0), abs=0.5)
    assert_on_segment(scene, plan, 0, m.grasp.edge)
    # pulled straight away from the crossing by 1.2 x the 55 + reach px of rope from the end (the straight
    # distance, end to grasp, is 34 px)
    assert plan.target == pytest.approx((320.0 + reach + PULL_FACTOR * (55.0 + reach), 160.0), abs=0.5)
    # the nearer grasp alone: the same point, pulled by the straight distance from the end
    monkeypatch.setattr(grasp, "FALLBACK_ARC_PULL", False)
    alone = plan_grasp(scene, m)
    assert alone.grasp == pytest.approx(plan.grasp, abs=1e-9)
    straight = float(np.hypot(*(np.array(alone.grasp) - end)))
    assert alone.pull_px == pytest.approx(PULL_FACTOR * straight, rel=1e-3)
    assert alone.pull_px < plan.pull_px


def test_end_pull_fallback_near_grasps_the_middle_of_a_short_segment(monkeypatch):
    # rope 1 crosses rope 2 at x = 320 and rope 3 at x = 340: its segment between them is 20 px, under 2 x 20
    a = np.array([[300.0, 160.0, 0.0], [500.0, 160.0, 0.0]])
    b = np.array([[320.0, 60.0, 1.0], [320.0, 260.0, 1.0]])
    c = np.array([[340.0, 60.0, 1.0], [340.0, 260.0, 1.0]])
    scene = Scene.from_polylines([a, b, c], widths=[gs.WIDTH] * 3)
    m = next(m for m in moves_of(scene, "END") if m.end == (0, "head"))
    monkeypatch.setattr(grasp, "FALLBACK_NEAR", True)
    plan = plan_grasp(scene, m)
    assert plan.rule is GraspRule.POLYLINE_FALLBACK
    assert plan.grasp == pytest.approx((330.0, 160.0), abs=0.5)
    assert any("grasping its middle" in w for w in plan.warnings)


def test_end_pull_falls_back_with_a_mask_that_meets_the_ring_twice():
    scene = gs.cross_scene()
    m = next(m for m in moves_of(scene, "END") if m.end == (0, "head"))
    only_rope_1 = np.zeros((320, 640), np.uint8)
    pts = np.round(scene.ropes[0].polyline).astype(np.int32).reshape(-1, 1, 2)
    cv2.polylines(only_rope_1, [pts], False, 1, thickness=8)
    plan = plan_grasp(scene, m, rope_mask=only_rope_1)
    assert plan.rule is GraspRule.POLYLINE_FALLBACK and "2 places" in plan.warnings[0]
    assert_on_segment(scene, plan, 0, m.grasp.edge)
    assert plan_grasp(scene, m).rule is GraspRule.SEED_RING


def test_end_pull_at_a_loop_crossing_refuses_the_farthest_intersection():
    # the end's successive segment is the loop; the ring point farthest from the end is on the far leg
    scene = gs.loop_scene()
    for m in moves_of(scene, "END"):
        plan = plan_grasp(scene, m)
        assert plan.rule is GraspRule.POLYLINE_FALLBACK
        assert any("farthest from the end" in w for w in plan.warnings)
        assert_on_segment(scene, plan, m.grasp.strand, m.grasp.edge)


def test_pull_out_of_the_image_turns_along_the_rope():
    scene = gs.border_pull_scene()
    m = next(m for m in moves_of(scene, "END") if m.end == (0, "head"))
    plan = plan_grasp(scene, m)
    assert plan.rule is GraspRule.SEED_RING
    assert any("pulling along the rope instead" in w for w in plan.warnings)
    assert plan.construction.unclipped_target is None
    end = scene.ropes[0].polyline[0]
    g, t = np.array(plan.grasp), np.array(plan.target)
    assert plan.pull_px == pytest.approx(PULL_FACTOR * float(np.hypot(*(g - end))), rel=1e-3)
    radial = g - np.array(scene.crossings[m.crossings[0]].centre)
    assert float(np.dot(t - g, radial)) > 0 and t[0] > g[0] + 100  # off to the right, where the rope goes
    assert_on_segment(scene, plan, m.grasp.strand, m.grasp.edge)


def test_target_out_of_the_image_is_pulled_back_with_a_warning():
    scene = gs.straight_up_scene()
    m = next(m for m in moves_of(scene, "END") if m.end == (0, "head"))
    plan = plan_grasp(scene, m)
    assert plan.rule is GraspRule.SEED_RING
    assert any("outside the 640 x 320 image" in w for w in plan.warnings)
    far = plan.construction.unclipped_target
    assert far is not None and far[1] < 0
    x, y = plan.target
    assert IMAGE_MARGIN_PX - 1e-6 <= y <= 320 - 1 - IMAGE_MARGIN_PX and IMAGE_MARGIN_PX <= x <= 640 - IMAGE_MARGIN_PX
    g = np.array(plan.grasp)
    a, b = np.array(plan.target) - g, np.array(far) - g
    assert abs(float(cross(a, b))) < 1e-3 * float(np.hypot(*b)) and float(np.dot(a, b)) > 0


# -- (b) R2 ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "scene",
    [gs.bigon_scene(), gs.bigon_scene(u_over=False), gs.self_bigon_scene(), gs.self_bigon_scene(second_over=False)],
    ids=["U-over", "U-under", "self-second", "self-first"],
)
def test_r2_grasps_the_named_segment_on_the_bisector_and_drags_it_across(scene):
    (m,) = moves_of(scene, "R2")
    plan = plan_grasp(scene, m)
    assert plan.rule is GraspRule.SEED_BISECTOR and not plan.warnings
    assert_on_segment(scene, plan, m.grasp.strand, m.grasp.edge)
    p1, p2 = (np.array(scene.crossings[c].centre) for c in m.crossings)
    chord = (p2 - p1) / np.hypot(*(p2 - p1))
    g, t = np.array(plan.grasp), np.array(plan.target)
    mid = 0.5 * (p1 + p2)
    assert abs(float(np.dot(g - mid, chord))) < 1.0  # on the perpendicular bisector
    assert abs(float(np.dot(t - g, chord))) < 1e-6 * plan.pull_px + 0.01  # dragged along it
    first, second = plan.construction.segment_hits
    other = np.array(second if m.grasp.which is Which.FIRST else first)
    assert np.allclose(g, first if m.grasp.which is Which.FIRST else second)
    # the other segment's point lies between the grasp and the target, well clear of the target
    u = (t - g) / plan.pull_px
    assert 0 < float(np.dot(other - g, u)) < plan.pull_px - 1.5 * scene.ropes[0].width


def test_r2_which_segment_follows_the_seed_rule():
    (first,) = moves_of(gs.self_bigon_scene(second_over=False), "R2")
    (second,) = moves_of(gs.self_bigon_scene(second_over=True), "R2")
    assert first.grasp.which is Which.FIRST and second.grasp.which is Which.SECOND
    assert plan_grasp(gs.self_bigon_scene(second_over=False), first).segment.which is Which.FIRST


# -- (a) R1 ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("over_first", [True, False])
@pytest.mark.parametrize("mirror", [False, True])
@pytest.mark.parametrize("angle", [0.0, 0.7, 2.0])
def test_r1_grasps_the_far_side_of_the_loop_and_turns_as_the_move_says(over_first, mirror, angle):
    scene = gs.loop_scene(over_first=over_first, mirror=mirror, angle=angle)
    (m,) = moves_of(scene, "R1")
    plan = plan_grasp(scene, m)
    assert plan.rule is GraspRule.SEED_HOUGH
    assert_on_segment(scene, plan, m.grasp.strand, m.grasp.edge)
    o = np.array(scene.crossings[m.crossings[0]].centre)
    loop = edge_points(scene, m.grasp.strand, m.grasp.edge)
    reach = float(np.max(np.hypot(loop[:, 0] - o[0], loop[:, 1] - o[1])))
    assert float(np.hypot(*(np.array(plan.grasp) - o))) >= 0.85 * reach
    assert plan.target == plan.grasp and plan.rotation is not None
    assert plan.rotation.angle_deg == 180.0
    assert plan.rotation.sense is m.turn and plan.rotation.source == "move"
    # the seed's rule, as written, turns anticlockwise exactly when the upper passage is the first one
    assert (plan.rotation.seed_sense is Turn.COUNTERCLOCKWISE) is scene.diagram.first_is_over(m.crossings[0])
    disagree = any("the seed's rule" in w for w in plan.warnings)
    assert disagree is (plan.rotation.seed_sense is not plan.rotation.sense)


@pytest.mark.parametrize("over_first", [True, False])
@pytest.mark.parametrize("angle", [0.0, 2.0])
def test_r1_tighten_pulls_a_leg_away_from_the_crossing_by_the_loop_length(over_first, angle, monkeypatch):
    import robot.grasp

    scene = gs.loop_scene(over_first=over_first, angle=angle)
    (m,) = moves_of(scene, "R1")
    crossing = scene.crossings[m.crossings[0]]
    a, b = sorted((crossing.over.arc_length, crossing.under.arc_length))
    assert math.isinf(robot.grasp.TIGHTEN_MAX_LOOP_PX)  # no limit by default
    monkeypatch.setattr(robot.grasp, "TIGHTEN_MAX_LOOP_PX", 0.9 * (b - a))
    with pytest.raises(GraspError, match="too long to pull tight"):  # a loop longer than the limit
        plan_r1_tighten(scene, m)
    monkeypatch.setattr(robot.grasp, "TIGHTEN_MAX_LOOP_PX", math.inf)
    legs = plan_r1_tighten(scene, m)
    assert [p.arc_length for p in legs] == pytest.approx([a - TIGHTEN_GRASP_PX, b + TIGHTEN_GRASP_PX])
    o = np.array(crossing.centre)
    for plan in legs:
        assert plan.rule is GraspRule.R1_TIGHTEN and plan.kind is MoveKind.R1 and plan.rotation is None
        assert plan.pull_px == pytest.approx(b - a + TIGHTEN_EXTRA_PX, abs=0.01)  # the loop's length and a little
        g, t = np.array(plan.grasp), np.array(plan.target)
        away = (g - o) / np.linalg.norm(g - o)
        assert (t - g) @ away == pytest.approx(plan.pull_px, abs=0.01)  # straight away from the crossing
        assert np.linalg.norm(g - o) > 0.5 * TIGHTEN_GRASP_PX  # on the leg, past the crossing
    end = [x for x in moves_of(scene, "END")][0]
    assert plan_r1_tighten(scene, end) == []  # only for an R1 removal


def test_r1_on_an_unsigned_diagram_takes_the_sense_from_the_crossing_tangents():
    scene = gs.loop_scene(mirror=True)
    (signed,) = moves_of(scene, "R1")
    unsigned = Scene(scene.diagram.with_signs(None), scene.ropes, scene.crossings, image_size=scene.image_size)
    (m,) = moves_of(unsigned, "R1")
    assert m.turn is None
    plan = plan_grasp(unsigned, m)
    assert plan.rotation.source == "crossing-sign" and plan.rotation.sense is signed.turn


def test_r1_falls_back_on_a_least_squares_circle_without_rope_pixels():
    scene = gs.loop_scene()
    (m,) = moves_of(scene, "R1")
    plan = plan_grasp(scene, m, rope_mask=np.zeros((320, 640), np.uint8))
    assert plan.rule is GraspRule.POLYLINE_CIRCLE and "HoughCircles found no circle" in plan.warnings[0]
    assert_on_segment(scene, plan, m.grasp.strand, m.grasp.edge)


# -- (c) R3 ---------------------------------------------------------------------------------------------


def test_r3_takes_the_top_edge_across_the_opposite_crossing():
    scene = gs.triangle_scene()
    (m,) = moves_of(scene, "R3")
    plan = plan_grasp(scene, m)
    assert plan.rule is GraspRule.R3_MIRROR
    assert_on_segment(scene, plan, m.grasp.strand, m.grasp.edge)
    opposite = np.array(scene.crossings[3].centre)  # ropes 2 and 3 cross at crossing 3, below rope 1
    assert np.allclose(np.array(plan.grasp) + np.array(plan.target), 2 * opposite, atol=1.0)


# -- the API --------------------------------------------------------------------------------------------


def test_abstract_moves_plan_like_knotcore_moves():
    scene = gs.self_bigon_scene()
    for m in find_moves(scene.diagram):
        a, b = plan_grasp(scene, m), plan_grasp(scene, AbstractMove.from_move(m))
        assert a.to_json() == b.to_json()


def test_bad_requests_name_the_problem():
    scene = gs.cross_scene()
    m = moves_of(scene, "END")[0]
    with pytest.raises(GraspError, match=r"expected shape \(320, 640\).*got \(10, 10\)"):
        plan_grasp(scene, m, rope_mask=np.zeros((10, 10)))
    with pytest.raises(GraspError, match="creation"):
        plan_grasp(scene, find_r1_creations(scene.diagram)[0])


def test_yaw_is_across_the_rope():
    scene = gs.cross_scene()
    for s, rope in enumerate(scene.ropes):
        t = rope.tangent_at(rope.length / 3)
        yaw = grasp_yaw(scene, s, rope.length / 3)
        assert -math.pi / 2 < yaw <= math.pi / 2
        assert abs(math.cos(yaw) * t[0] + math.sin(yaw) * t[1]) < 1e-6


def test_rope_mask_prefers_the_scene_maps():
    scene = gs.cross_scene()
    drawn = rope_mask(scene)
    assert drawn.shape == (320, 640) and 0.01 < drawn.mean() < 0.1
    gradient = np.zeros((320, 640, 3), np.uint8)
    gradient[..., 0] = 255
    gradient[100:110, :] = (0, 255, 0)  # one rope pixel band painted green, the rest red background
    with_map = Scene(scene.diagram, scene.ropes, scene.crossings, maps={"gradient": gradient})
    assert rope_mask(with_map).sum() == 10 * 640


def test_plan_to_table_through_the_default_camera():
    from robot.camera import Camera

    cam = Camera.default()
    scene = gs.loop_scene(mirror=True)  # a counter-clockwise loop turn
    (m,) = moves_of(scene, "R1")
    plan = plan_grasp(scene, m)
    table = plan.to_table(cam)
    assert np.allclose(table.grasp_xy, cam.table_from_pixel(plan.grasp)[:2])
    assert table.lift_m == 0.1 and table.rule is plan.rule
    expected = math.pi if plan.rotation.sense is Turn.COUNTERCLOCKWISE else -math.pi
    assert table.rotation == pytest.approx(expected)
    # the table yaw is across the rope as the table sees it
    rope = scene.ropes[plan.strand]
    a, b = cam.table_from_pixel([rope.point_at(plan.arc_length - 3), rope.point_at(plan.arc_length + 3)])[:, :2]
    d = (b - a) / np.hypot(*(b - a))
    assert abs(math.cos(table.yaw) * d[0] + math.sin(table.yaw) * d[1]) < 0.05


# -- random scenes and pictures -------------------------------------------------------------------------


def test_every_move_of_random_scenes_is_grasped_on_its_segment():
    rules: dict[str, int] = {}
    for seed in range(12):
        scene = gs.random_scene(seed)
        for m in find_moves(scene.diagram):
            if m.kind is MoveKind.R3 or scene.diagram.strands[m.grasp.strand].closed:
                continue
            plan = plan_grasp(scene, m)
            rules[plan.rule.value] = rules.get(plan.rule.value, 0) + 1
            assert_on_segment(scene, plan, m.grasp.strand, m.grasp.edge)
            assert all(v >= IMAGE_MARGIN_PX - 1e-6 for v in plan.target)
            if plan.rule is GraspRule.POLYLINE_FALLBACK:
                assert plan.warnings
    assert rules.get("seed-ring", 0) > 0 and rules.get("seed-hough", 0) + rules.get("seed-bisector", 0) > 0


def test_every_move_of_generated_scenes_is_grasped_on_its_segment():
    from perception import synth

    for seed in range(6):
        scene = synth.generate_scene(seed, kind="one", crossings=3 + seed % 3).scene
        for m in find_moves(scene.diagram):
            if not scene.diagram.strands[m.grasp.strand].closed:
                plan = plan_grasp(scene, m)
                assert_on_segment(scene, plan, m.grasp.strand, m.grasp.edge)


def test_pictures_mark_the_grasp(tmp_path):
    scene = gs.bigon_scene()
    (m,) = moves_of(scene, "R2")
    plan = plan_grasp(scene, m)
    pic = draw_grasp(scene, plan)
    assert pic.shape == (640, 1280, 3) and pic.dtype == np.uint8
    gx, gy = (int(round(2 * v)) for v in plan.grasp)
    assert tuple(pic[gy, gx]) != (185, 185, 185)
    path = save_grasp_picture(tmp_path / "r2.png", scene, plan, scale=1)
    assert cv2.imread(str(path)).shape == (320, 640, 3)


# -- the tip carry (not in the seed) ---------------------------------------------------------------------


def _head_pull(lines, widths=8.0):
    scene = Scene.from_polylines([np.array(v, float) for v in lines], widths=[widths] * len(lines))
    return scene, [m for m in find_moves(scene.diagram, ["END"]) if m.end == (0, "head")][0]


def test_an_end_passing_over_is_carried_by_its_tip_over_the_strand_to_lie_taut_beyond_it():
    from robot.grasp import TIP_BEYOND_PX, TIP_GRASP_PX, path_crossings, plan_tip_carry

    # rope 1 from its head at (200, 160) over rope 2 (x = 300) and on to the right
    scene, pull = _head_pull([[[200, 160, 1], [500, 160, 1]], [[300, 60, 0], [300, 260, 0]]])
    plan = plan_tip_carry(scene, pull)
    assert plan is not None and plan.rule is GraspRule.TIP_CARRY and plan.kind is MoveKind.END
    assert plan.grasp == pytest.approx((200 + TIP_GRASP_PX, 160.0)) and plan.arc_length == TIP_GRASP_PX
    c = np.array(scene.crossings[1].centre)
    reach = np.subtract(plan.target, c)
    assert np.hypot(*reach) == pytest.approx(100 + TIP_BEYOND_PX)  # the end segment's length, and a little
    assert math.degrees(abs(math.atan2(reach[1], reach[0]))) == pytest.approx(30.0)  # beside the rope's own way
    assert plan.target[0] > 300  # beyond the strand it passed over
    assert path_crossings(scene, plan.grasp, plan.target, [(0, 0.0, 1e9)]) == 1  # rope 1 aside: over rope 2 once
    assert plan.segment.edge == 0 and plan.to_json()["rule"] == "tip-carry"


def test_no_tip_carry_under_a_strand_along_a_long_end_or_across_other_rope():
    from robot.grasp import TIP_MAX_PX, plan_tip_carry

    under, pull = _head_pull([[[200, 160, 0], [500, 160, 0]], [[300, 60, 1], [300, 260, 1]]])
    assert plan_tip_carry(under, pull) is None  # the end must slide under: the seed's ring pull
    assert plan_grasp(under, pull).rule is not GraspRule.TIP_CARRY
    start = 300 - TIP_MAX_PX - 20
    long, pull = _head_pull([[[start, 160, 1], [500, 160, 1]], [[300, 60, 0], [300, 260, 0]]])
    assert plan_tip_carry(long, pull) is None
    # a third rope at x = 360 across every way the tip could go beyond rope 2
    walled, pull = _head_pull(
        [[[200, 160, 1], [500, 160, 1]], [[300, 60, 0], [300, 260, 0]], [[360, 10, 0], [360, 310, 0]]]
    )
    assert plan_tip_carry(walled, pull) is None


def test_the_bold_tip_carry_takes_a_long_end_and_lands_short_of_taut_inside_the_image():
    from robot.grasp import TIP_BOLD_MIN_PX, TIP_MAX_PX, plan_tip_carry

    start = 300 - TIP_MAX_PX - 20  # rope 1's head passes over rope 2 (x = 300) 220 px from its end
    long, pull = _head_pull([[[start, 160, 1], [500, 160, 1]], [[300, 60, 0], [300, 260, 0]]])
    assert plan_tip_carry(long, pull) is None
    plan = plan_tip_carry(long, pull, bold=True)
    c = np.array(long.crossings[1].centre)
    assert plan is not None and plan.target[0] > 300
    assert np.hypot(*np.subtract(plan.target, c)) == pytest.approx(220 + 20)  # taut: it fits in the image
    # the same crossing 120 px from the right border: no taut landing fits in the image, so the tip lands inside it
    right, pull = _head_pull([[[start + 220, 160, 1], [620, 160, 1]], [[520, 60, 0], [520, 260, 0]]])
    assert plan_tip_carry(right, pull) is None
    plan = plan_tip_carry(right, pull, bold=True, margin=5.0)
    reach = float(np.hypot(*np.subtract(plan.target, right.crossings[1].centre)))
    assert TIP_BOLD_MIN_PX <= reach < 220 and plan.target[0] == pytest.approx(640 - 1 - 5.0)
    under, pull = _head_pull([[[start, 160, 0], [500, 160, 0]], [[300, 60, 1], [300, 260, 1]]])
    assert plan_tip_carry(under, pull, bold=True) is None  # an end that passes under is never carried by its tip


def test_where_no_turn_of_the_ropes_own_way_is_clear_the_tip_is_carried_straight_across(monkeypatch):
    from robot import grasp
    from robot.grasp import TIP_BEYOND_PX, plan_tip_carry

    # rope 1's head end passes over rope 2 (x = 300); with no turn of its own way to try, only the directions
    # across rope 2 are left: square across it lands on rope 1 itself, 5 deg off within two widths of it, 10 deg
    # off is clear (the end segment's length and a little from the crossing)
    scene, pull = _head_pull([[[200, 160, 1], [500, 160, 1]], [[300, 60, 0], [300, 260, 0]]])
    monkeypatch.setattr(grasp, "TIP_TURNS_DEG", ())
    assert plan_tip_carry(scene, pull) is None  # off by default: no direction left
    monkeypatch.setattr(grasp, "TIP_NORMAL_TURNS_DEG", tuple(float(a) for a in range(0, 70, 5)))
    plan = plan_tip_carry(scene, pull)
    reach = np.subtract(plan.target, scene.crossings[1].centre)
    assert np.hypot(*reach) == pytest.approx(100 + TIP_BEYOND_PX)
    assert math.degrees(abs(math.atan2(reach[1], reach[0]))) == pytest.approx(10.0, abs=0.01)
    assert reach[1] > 0  # turned toward +y first
    # a third rope lying beside rope 1 on that side, from x = 380 on: the carry turns to the other side
    scene, pull = _head_pull(
        [[[200, 160, 1], [500, 160, 1]], [[300, 60, 0], [300, 260, 0]], [[380, 182, 0], [600, 182, 0]]]
    )
    plan = plan_tip_carry(scene, pull)
    assert plan is not None and plan.target[0] > 300 and plan.target[1] < 160


def test_no_tip_carry_around_or_in_and_out_of_the_strand_passed_over():
    from robot.grasp import path_crossings, plan_tip_carry

    # rope 2 passes under rope 1's end at x = 300 and turns right below it into a U that walls off the way on:
    # the one direction that misses the U's far side clips its corner, in and out (in session 6 such a carry
    # went in and out of a loop of the strand and dragged the whole rope along)
    corner = [[[160, 160, 1], [330, 160, 1], [340, 120, 1], [340, 80, 1]]]
    corner += [[[300, 40, 0], [300, 200, 0], [380, 200, 0], [380, 40, 0], [340, 20, 0]]]
    scene, pull = _head_pull(corner)
    assert plan_tip_carry(scene, pull) is None
    assert path_crossings(scene, (170, 160), (438, 240), [(0, 0.0, 160.0)]) == 2  # that carry: in, out


def test_no_tip_carry_that_sweeps_its_end_segment_over_other_rope(monkeypatch):
    from robot import grasp
    from robot.grasp import plan_tip_carry, swept_rope

    # rope 3 lies where rope 1's end segment sweeps when carried down and to the right; neither the tip's path
    # nor the segment's new line touches it (in session 13 such a carry swept a 180 px end over a loop and made
    # two crossings of one)
    scene = gs.tip_sweep_scene()
    pull = [m for m in find_moves(scene.diagram, ["END"]) if m.end == (0, "head")][0]
    monkeypatch.setattr(grasp, "TIP_SWEEP_CHECK", False)
    blind = plan_tip_carry(scene, pull)
    assert blind is not None and blind.target[1] > 160  # down: the path clears rope 3
    assert swept_rope(scene, 0, "head", 1, blind.target) > 0
    monkeypatch.setattr(grasp, "TIP_SWEEP_CHECK", True)
    plan = plan_tip_carry(scene, pull)
    assert plan is not None and plan.target[1] < 160 and plan.target[0] > 300  # the other side, still beyond
    assert swept_rope(scene, 0, "head", 1, plan.target) == 0
    # rope 2, which the segment passes over, lies in both regions from the crossing on: it is not counted
    assert swept_rope(gs.tip_sweep_scene(bystander=False), 0, "head", 1, blind.target) == 0
