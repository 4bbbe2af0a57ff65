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

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from knotcore.diagram import Diagram, End
from knotcore.primitives import MoveKind, find_moves
from moves.abstract import AbstractMove
from moves.costs import Costs
from perception.scene import RopeGeometry, Scene
from robot.errors import RobotError
from robot.grasp import (
    GraspError,
    GraspPlan,
    GraspRule,
    TablePlan,
    end_passage,
    grasp_yaw,
    path_crossings,
    plan_grasp,
    plan_r1_tighten,
    plan_tip_carry,
    samples_along,
    table_points,
    turned,
)

__all__ = [
    "Candidate",
    "Drag",
    "grasp_for",
    "grasp_variants",
    "first_moves",
    "move_key",
    "MoveMemory",
    "ranked_moves",
    "pull_crossings",
    "doubtful_pull",
    "OVER_FALLBACK_DOUBT",
    "pull_doubt",
    "view_recovery",
    "view_recoveries",
    "reach_recoveries",
    "room_recoveries",
    "spread_moves",
    "RECOVERY_PULL_PX",
    "ARM_COSTS",
    "parse_costs",
]

#: the move costs for this arm and rope, as measured (docs/untangling.md): an R1 pulled tight
#: (``robot.loop.R1_MODE = "tighten"``) as cheap as an end pull, R2 dearer than two end pulls; the loop's default
#: with the optimal strategy. With the R1 flip (``R1_MODE = "flip"``, which seldom removes its loop) sessions 4-8
#: used ``r1=4,r2=2.5``
ARM_COSTS = "r1=1,r2=2.5"
#: how far (px) a view recovery draws the rope back toward the middle of the view
RECOVERY_PULL_PX = 120.0
#: where along the rope (px from the border) a view recovery grasps it, tried in this order: the farther ones when
#: the rope runs out of view where the arm does not reach (a tail leaving the bottom border in front of the
#: robot's base stopped a session-16 episode at 4 crossings with every point up to 100 px out of reach)
RECOVERY_GRASP_PX = (40.0, 70.0, 100.0, 150.0, 200.0)
#: a view recovery may also turn its carry this far (degrees) to either side of the way to the middle of the
#: view, and then goes the way whose path crosses the fewest strands (:func:`view_recoveries`): the rope behind
#: the hand comes in along the path. () (the default) carries toward the middle only. Straight to the middle,
#: 47 view carries in session 28's 108 episodes (seeds 1000-1017, 1-6 crossings) added 0.51 crossings each (16 more,
#: 12 fewer; one 1 -> 6 across a loop, 6 crossings seed 1010). Turned by (30, 60, 90), the 23 of those episodes
#: with a view carry made 41 at +0.10 each (30 at +0.43 before) but won 14 against 17 (session 29,
#: docs/untangling.md), so it is off
RECOVERY_TURNS_DEG: tuple[float, ...] = ()
#: a reach recovery grasps rope at least this far (px) inside the reach mask, ...
REACH_INSET_PX = 20.0
#: ... at points this far apart along the rope (px)
REACH_SPACING_PX = 30.0
#: how much a px of pull lost to the view or reach limits counts against a move, against a px of rope moved
SHORTFALL_WEIGHT = 2.0
#: end pulls try directions this far (degrees) either side of the seed's, when its pull line crosses rope or
#: the limits shorten it
END_TURNS_DEG = (20.0, 40.0, 60.0)
#: end pulls of an end that passes over at its crossing carry the tip over it where they can
#: (:func:`robot.grasp.plan_tip_carry`) instead of the seed's ring pull
TIP_CARRIES = True
#: how much a strand crossed by an end pull's path counts against the pull, in px of rope moved: the end is
#: drawn along the pull and laid over the strands it crosses, and each is a new crossing. 0, the default, turns
#: this off: turning pulls clear of rope (100 px a strand, session 6) cost episodes at 1-3 crossings and won
#: none at 4-6 (docs/untangling.md): a pull turned off the rope's own line drags more than it draws through
CROSSED_PX = 0.0
#: ... and each degree the pull is turned from the seed's direction, in px
TURN_PX_PER_DEG = 0.5
#: a move that made no progress from a diagram counts this much dearer there for each time it did (the loop's
#: memory, :class:`MoveMemory`), in the moves' own costs: an end pull's price, so that after it failed once an
#: equally cheap move is tried first, and a dear one (an R1 flip) only after more failures
FAILURE_COST = 1.0
#: diagrams with more crossings than this are not ranked (the plan's own first move is taken): a cheapest
#: plan per candidate costs too much there, and so many crossings usually mean a misread frame
RANK_MAX_CROSSINGS = 12
#: among equally cheap first moves, those whose grasp construction made progress reliably come first
#: (:attr:`Candidate.doubtful`): session 10 counted, over 409 end pulls in 4-6 crossing episodes, the tip carry
#: removing 1.4 crossings a pull and the seed's ring pull of an end that passes under 1.1, while the ring pull of
#: an end that passes over and every polyline-fallback pull removed 0.04-0.1, and an R1 pulled tight 0.1-0.4
#: (docs/untangling.md); False turns the preference off
PREFER_SURE = True
#: ... a sure construction whose pull the view and reach limits cut below this fraction counts as doubtful (a
#: ring pull cut to nothing at the border ranked first as sure in session 10)
SURE_KEPT_MIN = 0.5
#: ... and an R1 loop longer than this (px of rope between its two passages) pulled tight comes after every other
#: doubtful move. No limit by default: at 120 px (session 11) a one-crossing kink whose 163 px loop session 10's
#: loop pulled tight at once was instead pulled by its ends, by the polyline fallback, until the budget ran out;
#: in session 9's episodes pulls of such loops made progress 4 times in 16, but the fallback pulls they would
#: give way to removed fewer crossings still (docs/untangling.md)
LONG_LOOP_PX = math.inf
#: ... and a polyline-fallback pull of an end that passes *over* at its crossing (the ring met other rope: a
#: crowded crossing, where the tip carry found no clear way either) counts this doubtful: in the step logs of
#: sessions 20-24 (from 3 or more true crossings) such pulls added crossings, +0.31 a pull with vision (48 pulls,
#: 20 of them adding) and -0.10 with the oracle (71, 22 adding), against -0.67 and -0.59 for the fallback pull of
#: an end that passes under and -0.7 for an R1 pulled tight. With 2, the oracle loop untangled 34 of 36 tangles of
#: 1-6 crossings against 33, vision at 4-6 crossings 10 of 18 against 9 (session 25, docs/untangling.md). 1 ranks
#: it with the other doubtful moves
OVER_FALLBACK_DOUBT = 2
#: a grasp variant's pull is this many times the construction's own (:func:`grasp_variants`): a loop pulled
#: tight that stays a small kink, or an end drawn back short of its crossing, often goes with more pull
VARIANT_PULL = 1.5
#: ... and a variant whose pull the view and reach limits leave shorter than this (px) is not rehearsed (a leg by
#: the border pulled 2 px was rehearsed, left its loop in place, and was made as the least bad)
VARIANT_MIN_PULL_PX = 30.0
#: the first grasp variant of an end pull whose end passes over where the tip carry does not apply is the bold
#: tip carry (``robot.grasp.plan_tip_carry``'s ``bold``): in the end game the end segments are long (a median
#: 392 px from end to crossing for the 14 ends over at 1-2 crossings in 161 simulated scenes, where the tip carry
#: stops at ``TIP_MAX_PX`` = 200; docs/untangling.md, session 28), and the twin, not the sweep check, judges what
#: the segment sweeps. False: not tried
BOLD_TIP_VARIANT = True
_REDUCING = (MoveKind.R2, MoveKind.R1, MoveKind.END)
_EPS = 1e-6


@dataclass(frozen=True)
class Candidate:
    """A first move with its grasp: ``plan_cost`` is the move's cost plus the cheapest plan after it;
    ``in_reach`` whether the grasp and target are where the arm reaches them; ``kept`` the fraction of the
    planned pull left after the view and reach limits; ``drag_px`` the rope the move moves (lower is easier);
    ``error`` why no grasp could be planned (then ``gplan`` and ``table`` are None); ``crossed`` the strands
    an end pull's path crosses (:func:`pull_crossings`); ``failures`` how often the same move made no
    progress from the same diagram earlier in the episode (:func:`ranked_moves`' ``failed``); ``doubt`` how
    little its grasp can be trusted to make progress (:func:`pull_doubt`: 0 sure, 1 doubtful, 2 a long
    tightening or the fallback pull of an end that passes over); ``variant`` names a grasp other than the move's
    own (:func:`grasp_variants`), empty for its own."""

    move: AbstractMove
    plan_cost: float
    gplan: GraspPlan | None = None
    table: TablePlan | None = None
    in_reach: bool = False
    kept: float = 0.0
    drag_px: float = math.inf
    error: str | None = None
    crossed: int = 0
    failures: int = 0
    doubt: int = 0
    variant: str = ""

    @property
    def doubtful(self) -> bool:
        """Whether the grasp is not a sure one (:attr:`doubt` above 0)."""
        return self.doubt > 0

    def sort_key(self) -> tuple[float, ...]:
        """The cheapest plan first, a move that failed here counting :data:`FAILURE_COST` dearer for each
        time, then a plannable grasp, (with :data:`PREFER_SURE`) the least :attr:`doubt`, in reach, the least
        :attr:`effort`."""
        return (
            round(self.plan_cost + FAILURE_COST * self.failures, 6),
            float(self.error is not None),
            float(self.doubt if PREFER_SURE else 0),
            float(not self.in_reach),
            self.effort,
        )

    def to_json(self, scene: Scene | None = None) -> dict[str, Any]:
        """Why this move ranked where it did, JSON-ready (a step record's ``choice``): the plan's cost, failures,
        doubt, reach, the fraction of the pull kept, the rope moved and the effort; for an end pull with the
        ``scene`` also whether its end passes over or under at its crossing and how much rope lies between them
        (px: what the pull draws through)."""
        out: dict[str, Any] = {
            "plan_cost": round(self.plan_cost, 3),
            "failures": self.failures,
            "doubt": self.doubt,
            "in_reach": self.in_reach,
            "kept": round(self.kept, 3),
            "drag_px": round(self.drag_px, 1) if math.isfinite(self.drag_px) else None,
            "effort": round(self.effort, 1) if math.isfinite(self.effort) else None,
        }
        if self.variant:
            out["variant"] = self.variant
        end = self.move.end
        if scene is not None and self.move.kind is MoveKind.END and end is not None:
            strand, side = end
            label = self.move.crossings[0]
            own = end_passage(scene, strand, side, label)
            rope = scene.ropes[strand]
            out["end_passes"] = "over" if own is scene.crossings[label].over else "under"
            out["end_px"] = round(own.arc_length if side == "head" else rope.length - own.arc_length, 1)
        return out

    @property
    def effort(self) -> float:
        """The rope moved (px) plus twice the pull the view and reach limits cut off (a short pull often
        leaves the crossing in place) plus :data:`CROSSED_PX` per strand an end pull lays its end over."""
        if self.gplan is None:
            return math.inf
        planned = self.gplan.pull_px / self.kept if self.kept > 1e-9 else math.inf
        return self.drag_px + SHORTFALL_WEIGHT * (planned - self.gplan.pull_px) + CROSSED_PX * self.crossed


@dataclass(frozen=True)
class Drag:
    """A carry that is not a diagram move (a view or reach recovery, ``rule``): grasp and target in pixels and
    on the table."""

    strand: int
    grasp: tuple[float, float]
    target: tuple[float, float]
    grasp_xy: tuple[float, float]
    target_xy: tuple[float, float]
    yaw: float
    rotation: None = None
    rule: str = "view-recovery"

    @property
    def purpose(self) -> str:
        """Where the carry takes the rope, in words (by :attr:`rule`)."""
        return {
            "view-recovery": "back into view",
            "reach-recovery": "back into the arm's reach",
            "room-recovery": "toward the middle, away from the border",
            "spread": "away from the middle of the rope, to look again",
        }.get(self.rule, self.rule)

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (the step record's ``grasp``)."""
        purpose = self.purpose
        return {
            "rule": self.rule,
            "grasp_px": [round(float(v), 1) for v in self.grasp],
            "target_px": [round(float(v), 1) for v in self.target],
            "grasp_xy": [round(float(v), 4) for v in self.grasp_xy],
            "target_xy": [round(float(v), 4) for v in self.target_xy],
            "yaw_deg": round(math.degrees(self.yaw), 1),
            "rotation_deg": None,
            "warnings": [],
            "summary": (
                f"draw rope {self.strand + 1} {purpose}: grasp at ({self.grasp[0]:.0f}, {self.grasp[1]:.0f}), "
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
    alternative: int = 0,
    pull: float = 1.0,
) -> tuple[GraspPlan, TablePlan, float]:
    """The grasp the loop executes for a knotcore ``move`` on ``scene``: for an end pull whose end passes over,
    the tip carry where it applies (:data:`TIP_CARRIES`), else the seed's construction
    (:func:`robot.grasp.plan_grasp`); then for R1 the flip target, for the seed's end pull the arc-length pull
    (``end_arc``, None keeps the seed's) turned clear of other rope and the view border
    (:func:`_clearest_end_pull`); the target kept in view and shortened until the arm reaches it. With
    ``r1="tighten"`` an R1 is pulled tight by a leg (:func:`robot.grasp.plan_r1_tighten`; flipped when neither
    leg is long enough; a loop longer than ``robot.grasp.TIGHTEN_MAX_LOOP_PX`` raises GraspError, so that the
    loop prefers another move, and its last resort flips it).
    ``alternative`` 1 asks for the other construction where a move has two (:func:`grasp_variants`): the
    other leg of a tightened R1, the seed's ring pull instead of a tip carry; 2 the bold tip carry of an end that
    passes over where the tip carry does not apply (``robot.grasp.plan_tip_carry``'s ``bold``: its end segment
    may be long and sweep over rope; for rehearsal on a twin); ``pull`` scales the pull (grasp to
    target) before the view and reach limits (not a flip's or a tip carry's, which are placed, not pulled).
    Returns the plan in pixels, in table numbers and the fraction of the pull kept. Raises RobotError or
    ValueError when no grasp can be planned (GraspError when the move has no such alternative)."""
    from robot import loop

    if alternative not in (0, 1, 2):
        raise ValueError(f"alternative must be 0, 1 or 2, got {alternative}")
    diameter = world.ropes[0].spec.diameter if world.ropes else 0.012
    tip = plan_tip_carry(scene, move, margin=loop.TIP_VIEW_MARGIN_PX) if TIP_CARRIES else None
    if alternative == 2:
        if tip is not None or move.kind is not MoveKind.END:
            raise GraspError(f"{move!r}: no bold tip carry (not an end pull, or its tip carry applies)")
        tip = plan_tip_carry(scene, move, margin=loop.TIP_VIEW_MARGIN_PX, bold=True)
        if tip is None:
            raise GraspError(f"{move!r}: no bold tip carry (the end passes under, or no clear way for its tip)")
        alternative = 0
    tightened = None
    if r1 == "tighten" and move.kind is MoveKind.R1:  # the leg with most of its pull in view; no leg: the flip
        legs = sorted(plan_r1_tighten(scene, move), key=lambda p: -loop._in_view_target(p, world.camera).pull_px)
        if alternative >= len(legs) > 0:
            raise GraspError(f"{move!r}: the loop has no other leg to pull tight")
        tightened = legs[alternative] if legs else None
    if alternative and tightened is None:
        if tip is None:
            raise GraspError(f"{move!r}: no other grasp construction for this move")
        tip = None  # the seed's ring pull instead
    gplan = replace(tightened or tip or plan_grasp(scene, move), lift_m=lift)  # the height the loop carries it at
    planned = gplan.pull_px
    if r1 in ("flip", "tighten") and gplan.rotation is not None:
        beyond = loop.FLIP_BEYOND if flip_beyond is None else flip_beyond
        gplan = replace(gplan, target=loop.flip_target(scene, gplan, beyond=beyond, mask=mask))
        planned = gplan.pull_px
    seed_end = tip is None and move.kind is MoveKind.END and move.end is not None
    if end_arc is not None and seed_end:
        gplan = replace(gplan, target=loop.end_target(scene, gplan, move.end[1], factor=end_arc))
        planned = gplan.pull_px
    if seed_end:
        gplan = _clearest_end_pull(scene, gplan, world, move.end[1])
    if pull != 1.0 and gplan.rotation is None and gplan.rule is not GraspRule.TIP_CARRY:
        g, t = np.array(gplan.grasp, dtype=float), np.array(gplan.target, dtype=float)
        t = g + pull * (t - g)
        note = f"the pull scaled x{pull:g}"
        gplan = replace(gplan, target=(float(t[0]), float(t[1])), warnings=(*gplan.warnings, note))
        planned = gplan.pull_px
    gplan = loop._in_view_target(gplan, world.camera, margin=loop.TIP_VIEW_MARGIN_PX if tip is not None else None)
    table = gplan.to_table(world.camera)
    target, kept = loop.reachable_target(world, table.grasp_xy, table.target_xy, height=lift + diameter / 2)
    if kept < 1.0 and (table.rotation is None or r1 in ("flip", "tighten")):
        px = world.camera.pixel_from_table(np.array([*target, 0.0]))
        note = f"target out of the arm's reach: pull shortened to {kept:.0%}"
        gplan = replace(gplan, target=(float(px[0]), float(px[1])), warnings=(*gplan.warnings, note))
        table = replace(table, target_xy=target, warnings=(*table.warnings, note))
    total = gplan.pull_px / planned if planned > 1e-9 else 1.0
    return gplan, table, float(min(total, 1.0))


def pull_crossings(scene: Scene, gplan: GraspPlan, side: str) -> int:
    """How many times an end pull's path, grasp point to target, crosses rope: the rope it will lay the drawn
    end over. The grasped rope from its end (``side``: "head" or "tail") to two widths past the grasp point
    is not counted: that is the rope the pull draws along."""
    rope = scene.ropes[gplan.strand]
    past = 2.0 * rope.width
    arc = (0.0, gplan.arc_length + past) if side == "head" else (gplan.arc_length - past, rope.length)
    return path_crossings(scene, gplan.grasp, gplan.target, [(gplan.strand, *arc)])


def _clearest_end_pull(scene: Scene, gplan: GraspPlan, world: Any, side: str) -> GraspPlan:
    """An end pull turned by up to :data:`END_TURNS_DEG` about its grasp point when that lays the drawn end
    over fewer strands (:func:`pull_crossings`, :data:`CROSSED_PX` each) or keeps more of the pull in view
    (:data:`SHORTFALL_WEIGHT` per px lost), at :data:`TURN_PX_PER_DEG` a degree: pulling the grasp point in
    any direction away from the crossing draws the end back through it, but a pull across the rest of the
    tangle lays the end on it, and one cut short by the border leaves the crossing in place."""
    from robot import loop

    g = np.array(gplan.grasp, dtype=float)
    d = np.array(gplan.target, dtype=float) - g
    full = float(np.hypot(*d))
    if full < 1e-9:
        return gplan

    def score(cand: GraspPlan) -> tuple[int, float]:
        """The strands the pull crosses and the px of it the view cuts off."""
        kept = loop._in_view_target(cand, world.camera)
        return (pull_crossings(scene, kept, side) if CROSSED_PX else 0), full - kept.pull_px

    crossed0, lost0 = score(gplan)
    best_cost, best = CROSSED_PX * crossed0 + SHORTFALL_WEIGHT * lost0, gplan
    for turn in END_TURNS_DEG:
        for sign in (1.0, -1.0):
            t = g + turned(d, sign * turn)
            cand = replace(gplan, target=(float(t[0]), float(t[1])))
            crossed, lost = score(cand)
            c = CROSSED_PX * crossed + SHORTFALL_WEIGHT * lost + TURN_PX_PER_DEG * turn
            if c < best_cost - 1e-6:
                why = [
                    w
                    for w, better in (
                        ("cross less rope", crossed < crossed0),
                        ("keep more of it in view", lost < lost0 - 0.5),
                    )
                    if better
                ]
                note = f"the pull turned {sign * turn:+.0f} deg to {' and '.join(why) or 'cost less'}"
                best_cost, best = c, replace(cand, warnings=(*gplan.warnings, note))
    return best


def first_moves(
    diagram: Diagram, costs: Costs | None = None, *, slack: float = 0.0
) -> list[tuple[AbstractMove, float]]:
    """Every reducing first move (R2, R1, end pull) of a cheapest plan of ``diagram`` under ``costs``, with
    that plan's cost: each move's cost plus :func:`moves.optimal_plan`'s cost from its result; with
    ``slack``, also those of plans that cost at most that much more (``math.inf``: every reducing move that
    starts a plan reaching 0). Empty when no reducing move starts a plan that reaches 0 crossings, or the
    diagram has more than :data:`RANK_MAX_CROSSINGS` crossings."""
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
    return sorted(((s, c) for s, c in found if c <= best + slack + _EPS), key=lambda sc: sc[1])


def move_key(move: AbstractMove) -> str:
    """A move's identity within the diagram it acts on (its kind, crossings, darts, end and rule), as text:
    the loop's memory of the moves that made no progress from a diagram is keyed by it."""
    fields = move.to_json()
    fields.pop("result", None)
    return json.dumps(fields, sort_keys=True)


@dataclass
class MoveMemory:
    """What the loop remembers within an episode: per diagram seen (its code), how often each move made from
    it made no progress (the next look saw no fewer crossings, or a rope dragged out of view).
    :meth:`made` notes a move, :meth:`observed` judges it on the next look; :meth:`failed` is what
    :func:`ranked_moves` takes."""

    failures: dict[str, dict[str, int]] = field(default_factory=dict)
    last: tuple[str, str, int] | None = None

    def made(self, code: str, move: AbstractMove, crossings: int) -> None:
        """Note that ``move`` was made from the diagram ``code`` of ``crossings`` crossings."""
        self.last = (code, move_key(move), crossings)

    def observed(self, crossings: int, *, dragged_out: bool = False) -> bool:
        """Judge the last move noted by the diagram seen after it; True when it made no progress."""
        if self.last is None:
            return False
        code, key, before = self.last
        self.last = None
        if crossings < before and not dragged_out:
            return False
        tried = self.failures.setdefault(code, {})
        tried[key] = tried.get(key, 0) + 1
        return True

    def failed(self, code: str) -> dict[str, int]:
        """The moves that made no progress from diagram ``code``, by :func:`move_key`, with how often."""
        return dict(self.failures.get(code, {}))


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
    failed: Mapping[str, int] | None = None,
) -> list[Candidate]:
    """The first moves of the cheapest plans of ``scene``'s diagram, best for the arm first
    (:meth:`Candidate.sort_key`); see the module docstring.

    ``failed`` counts, by :func:`move_key`, the moves that made no progress when they were made from this same
    diagram before (the loop's memory): each such time counts :data:`FAILURE_COST` against the move, and the
    first moves of plans up to that much dearer become candidates too, so that a move that failed here gives
    way to an equally cheap one, then to dearer ones, rather than being made again and again."""
    failed = failed or {}
    slack = FAILURE_COST * max(failed.values(), default=0)
    options = {"mask": mask, "lift": lift, "r1": r1, "flip_beyond": flip_beyond, "end_arc": end_arc}
    out = []
    for step, cost in first_moves(scene.diagram, costs, slack=slack):
        out.append(_candidate(scene, world, step, cost, failed.get(move_key(step), 0), options))
    return sorted(out, key=Candidate.sort_key)


def grasp_variants(
    scene: Scene,
    world: Any,
    cand: Candidate,
    *,
    mask: np.ndarray | None,
    lift: float,
    r1: str = "flip",
    flip_beyond: float | None = None,
    end_arc: float | None = None,
) -> list[Candidate]:
    """Other grasps for ``cand``'s move, for the loop to rehearse when the candidates' own grasps all fail on
    the twin (:mod:`robot.rehearsal`): for an end that passes over where the tip carry does not apply, the bold
    tip carry (:data:`BOLD_TIP_VARIANT`); the move's other construction (:func:`grasp_for`'s ``alternative``),
    then each construction with its pull :data:`VARIANT_PULL` times as long, each labelled (``variant``);
    those that cannot be planned, that grasp and pull as another already does, or whose pull the limits cut
    below :data:`SURE_KEPT_MIN` of it or :data:`VARIANT_MIN_PULL_PX` are left out."""
    options = {"mask": mask, "lift": lift, "r1": r1, "flip_beyond": flip_beyond, "end_arc": end_arc}
    out: list[Candidate] = []
    seen = [cand.gplan]
    tries = ((2, 1.0),) if BOLD_TIP_VARIANT else ()
    for alternative, pull in (*tries, (1, 1.0), (0, VARIANT_PULL), (1, VARIANT_PULL)):
        grasp = {0: "", 1: "other grasp", 2: "bold tip carry"}[alternative]
        name = ", ".join(filter(None, [grasp, f"pull x{pull:g}" if pull != 1 else ""]))
        var = _candidate(scene, world, cand.move, cand.plan_cost, cand.failures, options, alternative, pull, name)
        if var.gplan is None or any(_same_grasp(var.gplan, g) for g in seen):
            continue
        if var.gplan.rotation is None and (var.kept < SURE_KEPT_MIN or var.gplan.pull_px < VARIANT_MIN_PULL_PX):
            continue  # the view or the arm's reach leaves too little of the pull
        seen.append(var.gplan)
        out.append(var)
    return out


def _same_grasp(a: GraspPlan, b: GraspPlan | None, tol: float = 2.0) -> bool:
    """Whether two grasp plans grasp and put down the rope within ``tol`` px of each other."""
    if b is None:
        return False
    near = [math.dist(p, q) <= tol for p, q in ((a.grasp, b.grasp), (a.target, b.target))]
    return all(near) and a.rotation == b.rotation


def _candidate(
    scene: Scene,
    world: Any,
    step: AbstractMove,
    cost: float,
    failures: int,
    options: Mapping[str, Any],
    alternative: int = 0,
    pull: float = 1.0,
    variant: str = "",
) -> Candidate:
    """``step`` with its grasp by :func:`grasp_for` and the numbers the ranking weighs (:class:`Candidate`)."""
    from robot.sim.reach import in_reach

    try:
        move = step.to_move(scene.diagram)
        gplan, table, kept = grasp_for(scene, move, world, alternative=alternative, pull=pull, **options)
    except (RobotError, ValueError) as e:
        return Candidate(step, cost, error=str(e), failures=failures, variant=variant)
    mask = options.get("mask")
    points = np.array([gplan.grasp, gplan.target])
    reach = bool(np.all(in_reach(mask, points))) if mask is not None else True
    drag, crossed = gplan.pull_px, 0
    rope = scene.ropes[gplan.strand]
    if move.kind is MoveKind.END and move.end is not None:
        drag += gplan.arc_length if move.end[1] == "head" else rope.length - gplan.arc_length
        if gplan.rule is not GraspRule.TIP_CARRY:  # a tip carry's path crosses nothing by construction
            crossed = pull_crossings(scene, gplan, move.end[1])
    elif move.kind is MoveKind.R1 and gplan.construction.circle is not None:
        drag += 2 * math.pi * gplan.construction.circle[2]
    doubt = pull_doubt(scene, move, gplan, kept)
    return Candidate(
        step, cost, gplan, table, reach, kept, float(drag), crossed=crossed, failures=failures, doubt=doubt,
        variant=variant,
    )  # fmt: skip


def doubtful_pull(scene: Scene, move: Any, gplan: GraspPlan) -> bool:
    """Whether ``gplan`` is a grasp by a construction that did not make progress reliably (:data:`PREFER_SURE`):
    the seed's ring pull of an end that passes over at its crossing, any polyline-fallback end pull, and an R1
    (pulled tight it removed 0.1-0.4 crossings a move). The tip carry, the ring pull of an end that passes
    under and R2 (the seed's bisector drag) are sure."""
    if move.kind is MoveKind.R1:
        return True
    if move.kind is not MoveKind.END or move.end is None:
        return False
    if gplan.rule is GraspRule.TIP_CARRY:
        return False
    if gplan.rule is not GraspRule.SEED_RING:
        return True
    strand, side = move.end
    crossing = scene.crossings[move.crossings[0]]
    return end_passage(scene, strand, side, move.crossings[0]) is crossing.over


def pull_doubt(scene: Scene, move: Any, gplan: GraspPlan, kept: float) -> int:
    """How little a grasp can be trusted to make progress, for :data:`PREFER_SURE`: 0 for a sure construction
    (:func:`doubtful_pull`) that keeps at least :data:`SURE_KEPT_MIN` of its pull, 2 for an R1 pulled tight whose
    loop is longer than :data:`LONG_LOOP_PX`, :data:`OVER_FALLBACK_DOUBT` for a polyline-fallback pull of an end
    that passes over at its crossing, 1 for every other grasp."""
    if move.kind is MoveKind.R1 and gplan.rule is GraspRule.R1_TIGHTEN:
        crossing = scene.crossings[move.crossings[0]]
        if abs(crossing.over.arc_length - crossing.under.arc_length) > LONG_LOOP_PX:
            return 2
    if move.kind is MoveKind.END and move.end is not None and gplan.rule is GraspRule.POLYLINE_FALLBACK:
        strand, side = move.end
        if end_passage(scene, strand, side, move.crossings[0]) is scene.crossings[move.crossings[0]].over:
            return OVER_FALLBACK_DOUBT
    return int(doubtful_pull(scene, move, gplan) or kept < SURE_KEPT_MIN)


def view_recovery(scene: Scene, world: Any, *, mask: np.ndarray | None, lift: float) -> Drag | None:
    """The first of :func:`view_recoveries`, or None when there is none."""
    options = view_recoveries(scene, world, mask=mask, lift=lift)
    return options[0] if options else None


def view_recoveries(scene: Scene, world: Any, *, mask: np.ndarray | None, lift: float) -> list[Drag]:
    """Carries that draw a rope whose end has left the view back in: grasp the strand just inside the border
    where it leaves (at each of :data:`RECOVERY_GRASP_PX` in reach, in that order) and take it
    :data:`RECOVERY_PULL_PX` toward the middle of the view (kept in view and in reach); the loop takes the
    first the arm can do. With :data:`RECOVERY_TURNS_DEG`, each grasp point also has the carries turned that far
    to either side, and the carries of every end are ranked together: the grasp nearest the border, then at
    least half the pull kept (the view and the reach cut a turned carry short), then the fewest strands crossed
    by the path (the rope behind the hand follows it in and lies over them), then the least turned. Empty when
    no strand has an end out of view, or no grasp point is in reach."""
    ranked: list[tuple[int, bool, int, float, int, Drag]] = []
    for k, strand in enumerate(scene.diagram.strands):
        if strand.closed:
            continue
        rope = scene.ropes[k]
        behind_px = 2.0 * rope.width  # the rope the hand draws along: from the end to two widths past the grasp
        for side, end in (("head", strand.head), ("tail", strand.tail)):
            if end is not End.OUT_OF_VIEW:
                continue
            for order, s in enumerate(_end_grasps(rope, side, mask, rope.length)):
                behind = [(k, 0.0, s + behind_px) if side == "head" else (k, s - behind_px, rope.length)]
                toward = _middle(scene) - rope.point_at(s)
                for turn in (0.0, *RECOVERY_TURNS_DEG):
                    for sign in (1.0, -1.0) if turn else (1.0,):
                        drag = _drag(scene, world, k, s, turned(toward, sign * turn), lift)
                        short = math.dist(drag.grasp, drag.target) < RECOVERY_PULL_PX / 2
                        crossed = path_crossings(scene, drag.grasp, drag.target, behind) if RECOVERY_TURNS_DEG else 0
                        ranked.append((order, short, crossed, turn, len(ranked), drag))
    if RECOVERY_TURNS_DEG:
        ranked.sort(key=lambda r: r[:5])
    return [r[-1] for r in ranked]


def _end_grasps(rope: RopeGeometry, side: str, mask: np.ndarray | None, below: float) -> list[float]:
    """Arc lengths :data:`RECOVERY_GRASP_PX` in from the rope's ``side`` end ("head" or "tail"), those under
    ``below`` px in and in reach (``mask``; None: all), in that order: where a recovery or a spread grasps."""
    from robot.sim.reach import in_reach

    out = []
    for along in RECOVERY_GRASP_PX:
        if along >= below:
            break
        s = along if side == "head" else rope.length - along
        if mask is None or in_reach(mask, rope.point_at(s)[None])[0]:
            out.append(s)
    return out


def reach_recoveries(
    scene: Scene, world: Any, *, mask: np.ndarray, lift: float, strand: int, near: tuple[float, float], count: int = 4
) -> list[Drag]:
    """Carries that bring rope the arm cannot reach back into reach: grasp rope ``strand`` at the points of it
    nearest ``near`` (the grasp the loop wanted, px) that lie :data:`REACH_INSET_PX` inside the reach mask,
    at least :data:`REACH_SPACING_PX` apart along the rope, and take each :data:`RECOVERY_PULL_PX` the way from
    ``near`` to the middle of the view (kept in view and in reach), nearest first; the loop takes the first the
    arm can do. Empty when no point of the rope lies that far in reach."""
    import cv2

    inner = cv2.erode(mask.astype(np.uint8), np.ones((2 * int(REACH_INSET_PX) + 1,) * 2, np.uint8)).astype(bool)
    pts, ss = samples_along(scene.ropes[strand], 2.0)
    ij = np.round(pts).astype(int)
    h, w = inner.shape
    ok = (ij[:, 0] >= 0) & (ij[:, 0] < w) & (ij[:, 1] >= 0) & (ij[:, 1] < h)
    ok[ok] = inner[ij[ok, 1], ij[ok, 0]]
    order = np.argsort(np.hypot(*(pts - np.asarray(near, dtype=float)).T))
    chosen: list[float] = []
    for i in order:
        if not ok[i] or any(abs(ss[i] - c) < REACH_SPACING_PX for c in chosen):
            continue
        chosen.append(float(ss[i]))
        if len(chosen) == count:
            break
    away = _middle(scene) - np.asarray(near, dtype=float)
    return [replace(_drag(scene, world, strand, s, away, lift), rule="reach-recovery") for s in chosen]


def room_recoveries(
    scene: Scene, world: Any, *, mask: np.ndarray, lift: float, strand: int, near: tuple[float, float], count: int = 4
) -> list[Drag]:
    """Carries that give a pull room: the view border or the arm's reach would cut the pull at ``near`` (the
    grasp the loop wants, px) short, so rope ``strand`` is first taken where :func:`reach_recoveries` takes it
    (the points nearest ``near`` well inside the reach) and carried toward the middle of the view; rule
    ``room-recovery``."""
    drags = reach_recoveries(scene, world, mask=mask, lift=lift, strand=strand, near=near, count=count)
    return [replace(d, rule="room-recovery") for d in drags]


def spread_moves(scene: Scene, world: Any, *, mask: np.ndarray | None, lift: float, turn: int = 0) -> list[Drag]:
    """Carries that spread a rope out when the camera reads no crossing but may have missed rope (a trace
    lost where no rope end is, :meth:`robot.loop.VisionPerceiver.doubts`): grasp a free end of a rope
    :data:`RECOVERY_GRASP_PX` in from its tip (those in reach) and take it :data:`RECOVERY_PULL_PX` away from
    the middle of that rope (kept in view and in reach). The ends are taken farthest from their rope's middle
    first; ``turn`` (the spreads made in a row before) starts the list that many ends on, so that a second
    spread pulls another end. Rule ``spread``; empty when no free end has a grasp point in reach."""
    ends: list[tuple[float, list[Drag]]] = []
    for k, strand in enumerate(scene.diagram.strands):
        if strand.closed:
            continue
        rope = scene.ropes[k]
        middle = rope.polyline.mean(axis=0)
        for side, end in (("head", strand.head), ("tail", strand.tail)):
            if end is not End.FREE:
                continue
            tip = rope.point_at(0.0 if side == "head" else rope.length)
            drags = [replace(_drag(scene, world, k, s, rope.point_at(s) - middle, lift), rule="spread")
                     for s in _end_grasps(rope, side, mask, rope.length / 2)]  # fmt: skip
            if drags:
                ends.append((float(np.hypot(*(tip - middle))), drags))
    ends.sort(key=lambda e: -e[0])
    if ends:
        first = turn % len(ends)
        ends = ends[first:] + ends[:first]
    return [d for _, drags in ends for d in drags]


def _middle(scene: Scene) -> np.ndarray:
    w, h = scene.image_size
    return np.array([(w - 1) / 2, (h - 1) / 2])


def _drag(scene: Scene, world: Any, strand: int, s: float, direction: np.ndarray, lift: float) -> Drag:
    """Grasp rope ``strand`` at arc length ``s`` and take it :data:`RECOVERY_PULL_PX` in ``direction`` (px),
    the target kept in view and shortened until the arm reaches it."""
    from robot import loop

    g = scene.ropes[strand].point_at(s)
    u = np.asarray(direction, dtype=float) / max(float(np.hypot(*direction)), 1e-9)
    grasp = (float(g[0]), float(g[1]))
    kept_view = loop._in_view_target(_Probe(grasp, tuple(g + RECOVERY_PULL_PX * u)), world.camera)
    grasp_xy, target_xy, yaw, _ = table_points(world.camera, grasp, kept_view.target, grasp_yaw(scene, strand, s))
    diameter = world.ropes[0].spec.diameter if world.ropes else 0.012
    target_xy, _ = loop.reachable_target(world, grasp_xy, target_xy, height=lift + diameter / 2)
    px = world.camera.pixel_from_table(np.array([*target_xy, 0.0]))
    return Drag(strand, grasp, (float(px[0]), float(px[1])), grasp_xy, target_xy, yaw)


@dataclass(frozen=True)
class _Probe:
    """The two fields of a grasp plan that :func:`robot.loop._in_view_target` reads and replaces."""

    grasp: tuple[float, float]
    target: tuple[float, float]
    warnings: tuple[str, ...] = ()
