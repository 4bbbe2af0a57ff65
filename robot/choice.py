"""Which move the arm makes, and how: the grasp of a planned move, ties broken by geometry, and view recovery.

The planners in :mod:`moves` are symbolic: they see a diagram, not the rope. Often several first moves start
equally cheap plans (either end of a rope, any of several loops), and the arm does some of them much better
than others. :func:`ranked_moves` lists every first move of a cheapest plan (by :func:`moves.optimal_plan`
on each move's result) and orders them by what the move asks of the arm: a grasp and target in reach and in
view first, then the least rope moved (the pull length, plus for an end pull the rope drawn through the
crossing, for R1 the loop carried over). :func:`grasp_for` is the one place that turns a move into the
grasp the loop executes (the seed's construction, then the loop's flip, end-pull, view and reach
adjustments).

:func:`view_recovery` is the move that is not in the diagram: when a carry has dragged part of a rope out
of the camera's view, the rope is taken just inside the border where it leaves and drawn back toward the
middle of the view, so that the camera sees its end again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from knotcore.diagram import Diagram, End
from knotcore.primitives import MoveKind, find_moves
from moves.abstract import AbstractMove
from moves.costs import Costs
from perception.scene import Scene
from robot.errors import RobotError
from robot.grasp import GraspPlan, TablePlan, grasp_yaw, plan_grasp, table_points

__all__ = [
    "Candidate",
    "Drag",
    "grasp_for",
    "first_moves",
    "ranked_moves",
    "view_recovery",
    "RECOVERY_PULL_PX",
    "ARM_COSTS",
    "parse_costs",
]

#: the move costs for this arm and rope, as measured (docs/untangling.md): end pulls first, then R2 (dearer
#: than two end pulls), R1 last; the loop's default with the optimal strategy
ARM_COSTS = "r1=4,r2=2.5"
#: how far (px) a view recovery draws the rope back toward the middle of the view
RECOVERY_PULL_PX = 120.0
#: where along the rope (px from the border) a view recovery grasps it, tried in this order
RECOVERY_GRASP_PX = (40.0, 70.0, 100.0)
#: how much a px of pull lost to the view or reach limits counts against a move, against a px of rope moved
SHORTFALL_WEIGHT = 2.0
#: end pulls whose pull the limits shorten try directions this far (degrees) either side of the seed's
END_TURNS_DEG = (20.0, 40.0, 60.0)
#: diagrams with more crossings than this are not ranked (the plan's own first move is taken): a cheapest
#: plan per candidate costs too much there, and so many crossings usually mean a misread frame
RANK_MAX_CROSSINGS = 12
_REDUCING = (MoveKind.R2, MoveKind.R1, MoveKind.END)
_EPS = 1e-6


@dataclass(frozen=True)
class Candidate:
    """A first move with its grasp: ``plan_cost`` is the move's cost plus the cheapest plan after it;
    ``in_reach`` whether the grasp and target are where the arm reaches them; ``kept`` the fraction of the
    planned pull left after the view and reach limits; ``drag_px`` the rope the move moves (lower is easier);
    ``error`` why no grasp could be planned (then ``gplan`` and ``table`` are None)."""

    move: AbstractMove
    plan_cost: float
    gplan: GraspPlan | None = None
    table: TablePlan | None = None
    in_reach: bool = False
    kept: float = 0.0
    drag_px: float = math.inf
    error: str | None = None

    def sort_key(self) -> tuple[float, ...]:
        """Cheapest plan first, then a plannable grasp, in reach, then the least :attr:`effort`."""
        return (round(self.plan_cost, 6), float(self.error is not None), float(not self.in_reach), self.effort)

    @property
    def effort(self) -> float:
        """The rope moved (px) plus twice the pull the view and reach limits cut off (a short pull often
        leaves the crossing in place)."""
        if self.gplan is None:
            return math.inf
        planned = self.gplan.pull_px / self.kept if self.kept > 1e-9 else math.inf
        return self.drag_px + SHORTFALL_WEIGHT * (planned - self.gplan.pull_px)


@dataclass(frozen=True)
class Drag:
    """A carry that is not a diagram move (a view recovery): grasp and target in pixels and on the table."""

    strand: int
    grasp: tuple[float, float]
    target: tuple[float, float]
    grasp_xy: tuple[float, float]
    target_xy: tuple[float, float]
    yaw: float
    rotation: None = None

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (the step record's ``grasp``)."""
        return {
            "rule": "view-recovery",
            "grasp_px": [round(float(v), 1) for v in self.grasp],
            "target_px": [round(float(v), 1) for v in self.target],
            "grasp_xy": [round(float(v), 4) for v in self.grasp_xy],
            "target_xy": [round(float(v), 4) for v in self.target_xy],
            "yaw_deg": round(math.degrees(self.yaw), 1),
            "rotation_deg": None,
            "warnings": [],
            "summary": (
                f"draw rope {self.strand + 1} back into view: grasp at ({self.grasp[0]:.0f}, {self.grasp[1]:.0f}), "
                f"take it to ({self.target[0]:.0f}, {self.target[1]:.0f})"
            ),
        }


def parse_costs(text: str | None) -> Costs | None:
    """Move costs from text: ``"arm"`` (:data:`ARM_COSTS`), ``"unit"`` or None (every move costs 1), or
    :meth:`moves.Costs.parse`'s ``"r1=4,r2=2"``."""
    if text is None or text.strip() == "unit":
        return None
    return Costs.parse(ARM_COSTS if text.strip() == "arm" else text)


def grasp_for(
    scene: Scene,
    move: Any,
    world: Any,
    *,
    mask: np.ndarray | None,
    lift: float,
    r1: str = "flip",
    flip_beyond: float | None = None,
    end_arc: float | None = None,
) -> tuple[GraspPlan, TablePlan, float]:
    """The grasp the loop executes for a knotcore ``move`` on ``scene``: the seed's construction
    (:func:`robot.grasp.plan_grasp`), then for R1 the flip target, for an end pull the arc-length pull
    (``end_arc``, None keeps the seed's), the target kept in view and shortened until the arm reaches it.
    Returns the plan in pixels, in table numbers and the fraction of the pull kept. Raises RobotError or
    ValueError when no grasp can be planned."""
    from robot import loop

    diameter = world.ropes[0].spec.diameter if world.ropes else 0.012
    gplan = plan_grasp(scene, move)
    planned = gplan.pull_px
    if r1 == "flip" and gplan.rotation is not None:
        beyond = loop.FLIP_BEYOND if flip_beyond is None else flip_beyond
        gplan = replace(gplan, target=loop.flip_target(scene, gplan, beyond=beyond, mask=mask))
        planned = gplan.pull_px
    if end_arc is not None and move.kind is MoveKind.END and move.end is not None:
        gplan = replace(gplan, target=loop.end_target(scene, gplan, move.end[1], factor=end_arc))
        planned = gplan.pull_px
    if move.kind is MoveKind.END:
        gplan = _roomiest_end_pull(gplan, world)
    gplan = loop._in_view_target(gplan, world.camera)
    table = gplan.to_table(world.camera)
    target, kept = loop.reachable_target(world, table.grasp_xy, table.target_xy, height=lift + diameter / 2)
    if kept < 1.0 and (table.rotation is None or r1 == "flip"):
        px = world.camera.pixel_from_table(np.array([*target, 0.0]))
        note = f"target out of the arm's reach: pull shortened to {kept:.0%}"
        gplan = replace(gplan, target=(float(px[0]), float(px[1])), warnings=(*gplan.warnings, note))
        table = replace(table, target_xy=target, warnings=(*table.warnings, note))
    total = gplan.pull_px / planned if planned > 1e-9 else 1.0
    return gplan, table, float(min(total, 1.0))


def _roomiest_end_pull(gplan: GraspPlan, world: Any) -> GraspPlan:
    """An end pull turned by up to :data:`END_TURNS_DEG` about its grasp point when the view limit would
    shorten it: pulling the grasp point in any direction away from the crossing draws the end back through
    it, and a pull cut short by the border does not. The least turn that keeps the most pull wins."""
    from robot import loop

    g = np.array(gplan.grasp, dtype=float)
    d = np.array(gplan.target, dtype=float) - g
    full = float(np.hypot(*d))
    if full < 1e-9:
        return gplan
    best, best_kept = gplan, loop._in_view_target(gplan, world.camera).pull_px
    for turn in END_TURNS_DEG:
        if best_kept >= full - 0.5:
            break
        for sign in (1.0, -1.0):
            a = math.radians(sign * turn)
            rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
            t = g + rot @ d
            cand = replace(gplan, target=(float(t[0]), float(t[1])))
            kept = loop._in_view_target(cand, world.camera).pull_px
            if kept > best_kept + 0.5:
                note = f"the pull turned {sign * turn:+.0f} deg to keep it in view"
                best, best_kept = replace(cand, warnings=(*gplan.warnings, note)), kept
    return best


def first_moves(diagram: Diagram, costs: Costs | None = None) -> list[tuple[AbstractMove, float]]:
    """Every reducing first move (R2, R1, end pull) of a cheapest plan of ``diagram`` under ``costs``, with
    that plan's cost: each move's cost plus :func:`moves.optimal_plan`'s cost from its result. Empty when
    no reducing move starts a plan that reaches 0 crossings, or the diagram has more than
    :data:`RANK_MAX_CROSSINGS` crossings."""
    import moves

    if len(diagram) > RANK_MAX_CROSSINGS:
        return []
    costs = costs or Costs()
    found = []
    for m in find_moves(diagram, _REDUCING):
        step = AbstractMove.from_move(m)
        try:
            rest = moves.plan(step.result, "optimal", costs=costs)
        except moves.MovesError:
            continue
        if not rest.reached_zero:
            continue
        found.append((step, costs.of(m.kind) + rest.cost))
    if not found:
        return []
    best = min(c for _, c in found)
    return [(s, c) for s, c in found if c <= best + _EPS]


def ranked_moves(
    scene: Scene,
    world: Any,
    costs: Costs | None = None,
    *,
    mask: np.ndarray | None,
    lift: float,
    r1: str = "flip",
    flip_beyond: float | None = None,
    end_arc: float | None = None,
) -> list[Candidate]:
    """The first moves of the cheapest plans of ``scene``'s diagram, best for the arm first
    (:meth:`Candidate.sort_key`); see the module docstring."""
    from robot.sim.reach import in_reach

    out = []
    for step, cost in first_moves(scene.diagram, costs):
        try:
            move = step.to_move(scene.diagram)
            gplan, table, kept = grasp_for(
                scene, move, world, mask=mask, lift=lift, r1=r1, flip_beyond=flip_beyond, end_arc=end_arc
            )
        except (RobotError, ValueError) as e:
            out.append(Candidate(step, cost, error=str(e)))
            continue
        points = np.array([gplan.grasp, gplan.target])
        reach = bool(np.all(in_reach(mask, points))) if mask is not None else True
        drag = gplan.pull_px
        rope = scene.ropes[gplan.strand]
        if move.kind is MoveKind.END and move.end is not None:
            drag += gplan.arc_length if move.end[1] == "head" else rope.length - gplan.arc_length
        elif move.kind is MoveKind.R1 and gplan.construction.circle is not None:
            drag += 2 * math.pi * gplan.construction.circle[2]
        out.append(Candidate(step, cost, gplan, table, reach, kept, float(drag)))
    return sorted(out, key=Candidate.sort_key)


def view_recovery(scene: Scene, world: Any, *, mask: np.ndarray | None, lift: float) -> Drag | None:
    """A carry that draws a rope whose end has left the view back in: grasp the strand just inside the
    border where it leaves (the first of :data:`RECOVERY_GRASP_PX` in reach), and take it
    :data:`RECOVERY_PULL_PX` toward the middle of the view (kept in view and in reach). None when no strand
    has an end out of view, or no grasp point is in reach."""
    from robot import loop
    from robot.sim.reach import in_reach

    w, h = scene.image_size
    centre = np.array([(w - 1) / 2, (h - 1) / 2])
    for k, strand in enumerate(scene.diagram.strands):
        if strand.closed:
            continue
        rope = scene.ropes[k]
        for side, end in (("head", strand.head), ("tail", strand.tail)):
            if end is not End.OUT_OF_VIEW:
                continue
            for along in RECOVERY_GRASP_PX:
                if along >= rope.length:
                    break
                s = along if side == "head" else rope.length - along
                g = rope.point_at(s)
                if mask is not None and not in_reach(mask, g[None])[0]:
                    continue
                u = centre - g
                u = u / max(float(np.hypot(*u)), 1e-9)
                probe = _Probe(g, g + RECOVERY_PULL_PX * u)
                kept_view = loop._in_view_target(probe, world.camera)
                pose = table_points(world.camera, (float(g[0]), float(g[1])), kept_view.target, grasp_yaw(scene, k, s))
                grasp_xy, target_xy, yaw, _ = pose
                diameter = world.ropes[0].spec.diameter if world.ropes else 0.012
                target_xy, _ = loop.reachable_target(world, grasp_xy, target_xy, height=lift + diameter / 2)
                target_px = world.camera.pixel_from_table(np.array([*target_xy, 0.0]))
                return Drag(
                    k, (float(g[0]), float(g[1])), (float(target_px[0]), float(target_px[1])), grasp_xy, target_xy, yaw
                )
    return None


@dataclass(frozen=True)
class _Probe:
    """The two fields of a grasp plan that :func:`robot.loop._in_view_target` reads and replaces."""

    grasp: tuple[float, float]
    target: tuple[float, float]
    warnings: tuple[str, ...] = ()
