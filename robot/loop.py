"""The perceive-plan-act loop in simulation: the project's main job.

One step: park the arm, render the overhead camera, perceive a :class:`~perception.scene.Scene` (the vision
pipeline on the rendered image, or the oracle: the ropes' own joint points seen through the camera model),
plan with a :mod:`moves` strategy, take the plan's first move (with the optimal strategy: the first move of
a cheapest plan that is best for the arm, :mod:`robot.choice`), turn it into an image-space grasp
(:func:`robot.grasp.plan_grasp`), then table-frame numbers (:meth:`~robot.grasp.GraspPlan.to_table`), a
Cartesian path and its inverse kinematics (:func:`robot.paths.plan_primitive`), and execute it in the
:class:`~robot.sim.world.World`. The next observation is compared with the diagram the move predicts
(equal up to relabelling, strand order and orientation); a mismatch is recorded and the loop replans from
what it sees. It stops at 0 crossings, when the planner says 0 cannot be reached, on a failure (the rope
left the table, a grasp missed, the arm could not reach, the simulation went unstable, perception failed)
or at the step budget. Failures are reported in the :class:`Episode`, never hidden.
"""

from __future__ import annotations

import functools
import itertools
import json
import math
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from knotcore.diagram import Diagram
from knotcore.notation import format as format_code
from knotcore.primitives import MoveKind
from perception.encoding import canonical_order
from perception.scene import Scene, arc_lengths
from robot import iiwa, paths
from robot.errors import JointLimitError, RobotError, UnreachableError

__all__ = [
    "Perceiver",
    "OraclePerceiver",
    "VisionPerceiver",
    "COUNT_ROPES",
    "REMEMBER_FAILURES",
    "WATCH_PULLS",
    "R1_MODE",
    "PerceptionFailure",
    "StepRecord",
    "Episode",
    "scene_from_world",
    "world_crossings",
    "world_end",
    "end_clearance",
    "same_diagram",
    "run_episode",
]


class PerceptionFailure(RobotError):
    """Perception gave no usable scene (a decoder failure, an invalid diagram)."""


def _in_view_runs(uv: np.ndarray, z: np.ndarray, width: int, height: int) -> list[np.ndarray]:
    """The maximal runs of a polyline inside the image, cut exactly at the border, as (n, 3) (u, v, z)."""
    inside = (uv[:, 0] >= 0) & (uv[:, 0] <= width - 1) & (uv[:, 1] >= 0) & (uv[:, 1] <= height - 1)
    pts = np.column_stack([uv, z])
    runs: list[list[np.ndarray]] = []
    current: list[np.ndarray] | None = None
    for i in range(len(pts)):
        if inside[i]:
            if current is None:
                current = [] if i == 0 else [_border_cut(pts[i - 1], pts[i], width, height)]
            current.append(pts[i])
        elif current is not None:
            current.append(_border_cut(pts[i], pts[i - 1], width, height))
            runs.append(current)
            current = None
    if current is not None:
        runs.append(current)
    return [np.array(r) for r in runs if len(r) >= 2]


def _border_cut(outside: np.ndarray, inside: np.ndarray, width: int, height: int) -> np.ndarray:
    """The point where the segment from ``inside`` to ``outside`` leaves the image."""
    t_max = 1.0
    d = outside - inside
    for axis, hi in ((0, width - 1), (1, height - 1)):
        if d[axis] > 0:
            t_max = min(t_max, (hi - inside[axis]) / d[axis])
        elif d[axis] < 0:
            t_max = min(t_max, (0 - inside[axis]) / d[axis])
    return inside + t_max * d


def scene_from_world(world: Any, *, jitter_seed: int = 0) -> Scene:
    """The oracle's scene: each rope's joint points seen through the world's camera, cut to the image.

    A rope that leaves the view and comes back is seen as several strands (each with out-of-view ends),
    as a camera would see it. Strands follow the documented orientation rule
    (:func:`perception.encoding.canonical_order`). Heights above the table decide over and under.
    """
    cam = world.camera
    runs = []
    widths = []
    for rope in world.ropes:
        pts = rope.points()
        uv = cam.pixel_from_table(pts)
        for run in _in_view_runs(uv, pts[:, 2], cam.width, cam.height):
            runs.append(run)
            widths.append(rope.spec.diameter / cam.metres_per_pixel(0.0))
    if not runs:
        raise PerceptionFailure("no rope is in the camera's view")
    # the documented rule (perception.encoding.canonical_order), applied to (run, width) pairs together
    oriented = [(canonical_order([r])[0], w) for r, w in zip(runs, widths)]
    oriented.sort(key=lambda rw: (rw[0][0, 0], rw[0][0, 1]))
    ordered = [r for r, _ in oriented]
    by_key = [w for _, w in oriented]
    rng = np.random.default_rng(jitter_seed)
    jittered = [p + np.column_stack([rng.normal(0, 1e-6, (len(p), 2)), np.zeros(len(p))]) for p in ordered]
    return Scene.from_polylines(jittered, widths=by_key, image_size=(cam.width, cam.height), source="oracle")


def world_crossings(world: Any) -> int:
    """How many times the ropes cross, seen from straight above: every link, in the camera's view or out of
    it (the simulation's ground truth, which a rope dragged partly out of view can hide from a camera)."""
    from knotcore.layout import find_intersections

    lines = _top_view(world)
    return len(find_intersections(lines)) if lines else 0


def _top_view(world: Any) -> list[np.ndarray]:
    """Each rope's joints seen from straight above (table x, y), in or out of the camera's view."""
    return [rope.points()[:, :2] for rope in world.ropes]


def _true_crossings(world: Any, perceiver: Any, *, whole: bool = True) -> int:
    """How many crossings the ropes really have: with ``whole``, of the whole ropes, in view or out of it
    (:func:`world_crossings`; for ropes that lie wholly in view at the start); else those in view (ropes that
    run out of view by design), which only a perceiver other than the oracle can miss."""
    if whole:
        return world_crossings(world)
    if isinstance(perceiver, OraclePerceiver):
        return 0
    try:
        return len(scene_from_world(world).diagram)
    except PerceptionFailure:  # no rope in view: nothing crosses in view
        return 0


def _truth(world: Any, scene: Scene) -> tuple[str | None, bool | None]:
    """The diagram the camera would see if it read the ropes' links (the oracle's), in Gauss code, and whether
    ``scene`` has it; (None, None) when the oracle sees no rope in view or cannot make a diagram of it."""
    try:
        true = scene_from_world(world).diagram
    except ValueError:  # PerceptionFailure (no rope in view), a knotcore error on degenerate geometry
        return None, None
    return format_code(true, "gauss"), same_diagram(true, scene.diagram)


def same_diagram(a: Diagram, b: Diagram) -> bool:
    """Whether two diagrams are the same up to relabelling, strand order and strand orientation."""
    return a.canonical(strand_order=True, reversal=True) == b.canonical(strand_order=True, reversal=True)


class Perceiver(Protocol):
    """Turns the world's present camera frame into a Scene (see :class:`OraclePerceiver`)."""

    name: str

    def __call__(self, world: Any, frame: Any) -> tuple[Scene, np.ndarray | None]:
        """The scene, and an annotated recognition picture (or None)."""
        ...


class OraclePerceiver:
    """Ground truth from the ropes' links (the ``--oracle`` mode)."""

    name = "oracle"

    def __call__(self, world: Any, frame: Any) -> tuple[Scene, np.ndarray | None]:
        return scene_from_world(world), None

    def watch(self, world: Any, predicted: Diagram, end: tuple[int, int] | None = None) -> bool:
        """Whether the ropes, seen now (mid-carry: the held rope is seen where it hangs), already lie as
        ``predicted`` or have fewer crossings than it, and, for an end pull, the pulled ``end`` (a world rope
        and its first or last joint, :func:`world_end`) lies at least :data:`WATCH_END_CLEAR_PX` of rope
        from any crossing, so that the next move finds a tail to grasp. A perceiver without this method does
        not watch carries (the vision pipeline: the arm hides the rope from the overhead camera while it pulls)."""
        try:
            now = scene_from_world(world).diagram
        except PerceptionFailure:
            return False
        if not (len(now) < len(predicted) or same_diagram(now, predicted)):
            return False
        if end is None or WATCH_END_CLEAR_PX <= 0:
            return True
        return end_clearance(world, end) >= WATCH_END_CLEAR_PX * world.camera.metres_per_pixel(0.0)


def world_end(world: Any, scene: Scene, end: tuple[int, str]) -> tuple[int, int]:
    """The world rope and joint (0 or -1) of a scene's rope end (``end``: strand, "head" or "tail"): the rope
    end whose image point lies nearest the strand's end point."""
    strand, side = end
    line = scene.ropes[strand].polyline
    p = line[0, :2] if side == "head" else line[-1, :2]
    best, found = math.inf, (0, 0)
    for r, rope in enumerate(world.ropes):
        uv = world.camera.pixel_from_table(rope.points())
        for k in (0, -1):
            d = float(np.hypot(*(uv[k, :2] - p)))
            if d < best:
                best, found = d, (r, k)
    return found


def end_clearance(world: Any, end: tuple[int, int]) -> float:
    """How much rope (m, seen from above) lies between a world rope's end (rope, joint 0 or -1) and its first
    crossing with any rope; the whole rope's length when it crosses nothing."""
    from knotcore.layout import find_intersections

    lines = _top_view(world)
    r, k = end
    along = arc_lengths(lines[r])
    total = float(along[-1])
    arcs = [
        float(along[p.segment] + p.t * (along[p.segment + 1] - along[p.segment]))
        for a, b, _ in find_intersections(lines)
        for p in (a, b)
        if p.strand == r
    ]
    if not arcs:
        return total
    return min(arcs) if k == 0 else total - max(arcs)


def sim_weights() -> Path | None:
    """The shipped rope-maps weights fine-tuned on the simulated camera's images
    (``perception/weights/rope-sim.pt``), or None when they are not there (then the synthetic-scene weights
    ``rope.pt`` are used)."""
    from perception.models import WEIGHTS_DIR

    path = Path(WEIGHTS_DIR) / "rope-sim.pt"
    return path if path.exists() else None


#: whether the vision perceiver's tracing pipeline reads the mean of its network's maps of four flips of the
#: frame (:class:`perception.averaging.FlipAveraged`, read when the perceiver is made): on 160 simulated frames
#: of 1-5 crossings (two sets of 80) it read 109 diagrams right against 98 without (docs/tracing.md, session 22)
AVERAGE_FLIPS = True

#: whether the vision perceiver tells the tracing pipeline how many ropes lie on the table (read at call time,
#: so ``bench/bench_untangle.py --set robot.loop.COUNT_ROPES=false`` measures without it)
COUNT_ROPES = True


class VisionPerceiver:
    """The vision pipeline on the rendered image: the tracing pipeline
    (:class:`perception.trace_pipeline.TracePipeline`, ``method="trace"``, default) or the seed's
    (:class:`perception.pipeline.Pipeline`, ``method="seed"``), with the shipped weights; or any
    ``pipeline`` (image -> DecodeResult) given. The tracing pipeline takes the rope-maps weights
    fine-tuned on the simulated camera (:func:`sim_weights`) unless ``weights`` names others, averaged over
    four flips of each frame (``average_flips``, by default :data:`AVERAGE_FLIPS`).

    The robot knows how many ropes it put on the table: a pipeline with a ``ropes_in_view`` attribute (the
    tracing pipeline's) is told, before each image, how many ropes the world holds (``count_ropes``, by
    default :data:`COUNT_ROPES`; the seed's pipeline is not told, as its ``ropes`` is a scene type, not a count)."""

    name = "vision"

    def __init__(
        self,
        pipeline: Any | None = None,
        *,
        method: str = "trace",
        weights: str | Path | None = None,
        count_ropes: bool | None = None,
        average_flips: bool | None = None,
    ) -> None:
        if pipeline is None:
            if method == "trace":
                from perception.trace_pipeline import TracePipeline

                flips = AVERAGE_FLIPS if average_flips is None else average_flips
                pipeline = TracePipeline.default(
                    weights=weights if weights is not None else sim_weights(), average_flips=flips
                )
            elif method == "seed":
                from perception.pipeline import Pipeline

                pipeline = Pipeline.default()
            else:
                raise ValueError(f"method must be 'trace' or 'seed', got {method!r}")
        self.pipeline = pipeline
        self.count_ropes = count_ropes
        self._doubts: tuple[str, ...] = ()

    def __call__(self, world: Any, frame: Any) -> tuple[Scene, np.ndarray | None]:
        from perception.annotate import annotate

        count = COUNT_ROPES if self.count_ropes is None else self.count_ropes
        if count and hasattr(self.pipeline, "ropes_in_view"):
            self.pipeline.ropes_in_view = len(world.ropes)
        result = self.pipeline(frame.rgb)
        details = result.details or {}
        doubts = [f"the rope traced from ({a[0]:.0f}, {a[1]:.0f}) stops at ({b[0]:.0f}, {b[1]:.0f}), at no rope end"
                  for a, b in details.get("dangling", ())]  # fmt: skip
        if "retrace" in details:
            doubts.append("the first trace found another number of ropes than lie on the table")
        doubts += [f"the traced rope encloses the table at ({x:.0f}, {y:.0f}) where its diagram bounds no region"
                   for x, y in details.get("unexplained", ())]  # fmt: skip
        doubts += [f"rope at ({x:.0f}, {y:.0f}) lies on no traced rope" for x, y in details.get("untraced", ())]
        held = len(getattr(world, "ropes", None) or ())
        if result.scene is not None and held and len(result.scene.ropes) != held:
            doubts.append(f"traced {len(result.scene.ropes)} rope(s) where {held} lie on the table")
        self._doubts = tuple(doubts)
        if result.scene is None:
            raise PerceptionFailure("the vision pipeline gave no scene: " + "; ".join(result.warnings or ["no reason"]))
        return result.scene, annotate(frame.rgb, result)

    def doubts(self) -> tuple[str, ...]:
        """Why the last scene may miss rope, and so crossings (a perceiver without this method is sure): each
        traced rope that stops where the camera sees neither a rope end nor the border (the tracing
        pipeline's ``details["dangling"]``), a first trace that found another number of ropes than the world
        holds (``details["retrace"]``), a scene with another number, and what the traced ropes draw but their
        diagram cannot hold (``details["unexplained"]``, ``details["untraced"]``: :mod:`perception.consistency`).
        The loop looks again after a spread before it trusts 0 crossings."""
        return self._doubts


@dataclass
class StepRecord:
    """What one step saw, chose and did; ``choice`` is why the move ranked first for the arm
    (:meth:`robot.choice.Candidate.to_json`; None where the plan's own move was taken; for a ``ROOM`` carry
    chosen by rehearsal only its ``rehearsal`` list). For a perceiver other
    than the oracle, ``truth`` is the diagram the camera would see if it read the ropes' links (the oracle's,
    :func:`scene_from_world`) and ``seen_right`` whether ``observed`` is that diagram (:func:`same_diagram`):
    a perception error, whether or not the predicted/observed check caught it. ``rehearsal`` names the
    picture of the move's rehearsals (:mod:`robot.rehearsal`), when it was rehearsed in a run with pictures."""

    index: int
    observed: str
    move: dict[str, Any] | None = None
    grasp: dict[str, Any] | None = None
    predicted: str | None = None
    matched_prediction: bool | None = None
    picture: str | None = None
    recognition: str | None = None
    error: str | None = None
    mismatch: str | None = None
    note: str | None = None
    choice: dict[str, Any] | None = None
    wall_s: float = 0.0
    truth: str | None = None
    seen_right: bool | None = None
    rehearsal: str | None = None


@dataclass
class Episode:
    """The report of one run of the loop (``to_json`` is what ``--json`` prints).

    ``reason`` says in words why it stopped; ``stop`` is its kind: ``success``, ``budget``, ``planner``
    (no plan reaches 0), ``perception``, ``grasp_planning``, ``unreachable``, ``left_view`` (a rope was
    dragged partly out of view), or a :class:`robot.sim.world.Problem` kind (``penetration``, ``slip``,
    ``grasp_miss``, ``explosion``, ``off_table``; a slip or a missed grasp is retried, up to
    :data:`MAX_MISSES` in a row, and listed in ``failures``). ``max_steps`` is the step budget used,
    ``default_budget`` the one :func:`step_budget` gives the first observation (the same unless ``max_steps``
    was given).
    """

    success: bool
    reason: str
    initial_code: str
    final_code: str
    perception: str
    strategy: str
    steps: list[StepRecord] = field(default_factory=list)
    optimal_moves: int | None = None
    mismatches: int = 0
    failures: list[str] = field(default_factory=list)
    wall_s: float = 0.0
    settings: dict[str, Any] = field(default_factory=dict)
    stop: str = ""
    max_steps: int | None = None
    default_budget: int | None = None

    @property
    def moves(self) -> int:
        """Moves executed."""
        return sum(1 for s in self.steps if s.move is not None and s.error is None)

    def perception_errors(self) -> dict[str, int]:
        """The frames misread (``seen_right`` False: the perceived diagram is not the simulation's) and what
        the predicted/observed check made of them: ``caught`` (it differed from the prediction), ``unchecked``
        (no prediction: the first frame, or one after a recovery carry), ``missed`` (the misread diagram was
        the one predicted); ``right_but_mismatched`` counts frames read right that differed from the
        prediction (the move did something else). All 0 for the oracle, which is never checked."""
        wrong = [s for s in self.steps if s.seen_right is False]
        return {
            "frames": sum(1 for s in self.steps if s.seen_right is not None),
            "misread": len(wrong),
            "caught": sum(1 for s in wrong if s.matched_prediction is False),
            "unchecked": sum(1 for s in wrong if s.matched_prediction is None),
            "missed": sum(1 for s in wrong if s.matched_prediction is True),
            "right_but_mismatched": sum(
                1 for s in self.steps if s.seen_right is True and s.matched_prediction is False
            ),
        }

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict with at least ``success``, ``steps`` and ``final_code``."""
        out = asdict(self)
        out["moves"] = self.moves
        out["perception_errors"] = self.perception_errors()
        return out


def _grasp_json(plan: Any, table: Any) -> dict[str, Any]:
    return {
        "rule": plan.rule.value,
        "grasp_px": [round(float(v), 1) for v in plan.grasp],
        "target_px": [round(float(v), 1) for v in plan.target],
        "grasp_xy": [round(float(v), 4) for v in table.grasp_xy],
        "target_xy": [round(float(v), 4) for v in table.target_xy],
        "lift_m": table.lift_m,
        "yaw_deg": round(math.degrees(table.yaw), 1),
        "rotation_deg": None if table.rotation is None else round(math.degrees(table.rotation), 1),
        "warnings": list(plan.warnings),
        "summary": plan.describe(),
    }


#: R1 flip: how far past the crossing the loop tip is put down, as a fraction of the tip's distance from it
FLIP_BEYOND = 0.6
#: R1 flip: the tip is put down at least this far (px) past the crossing (a small loop must still turn over)
FLIP_MIN_PX = 50.0
#: targets are kept this far (px) inside the image border, so that a carried rope stays in view. This cuts the
#: pulls of a tangle near the border to a fraction: at 20 px 17 of 18 tangles of 1-3 crossings were untangled
#: against 15, but with the tip carry's square-across directions as well 3 of the first 8 of 4-6 crossings
#: against 6 (docs/untangling.md, session 11), so it stays at 50 px
VIEW_MARGIN_PX = 50.0
#: the same for a tip carry's target (``robot.grasp.plan_tip_carry``): the carried tip is laid there, with
#: nothing dragged behind it toward the border, so it may land nearer. At 50 px the default scene of
#: ``make demo`` lost its tip carry (the end segment 105 px long, its target 47 px above the bottom border) to a
#: fallback pull that left the crossing, and the scene was not untangled (session 12)
TIP_VIEW_MARGIN_PX = 20.0
#: how high (m above the rope) the hand carries what it grasps: the seed's 100 mm (``paths.LIFT``). Lower carries
#: lay less of the rope hanging from the hand over other strands: single end pulls on 3-6 crossing tangles
#: carried at 30 mm removed crossings 31 times in 40 and added them once, at 100 mm 27 and 7 (docs/untangling.md,
#: session 7), but whole episodes came out the same (16 of 18 at 1-3 crossings, 7 of 18 at 4-6) and the
#: default scene of ``make demo`` was not untangled at 30 mm (2 moves at 100 mm)
LIFT = paths.LIFT
#: how the loop removes an R1 loop (``r1`` of :func:`run_episode`): ``"flip"`` carries the loop's tip over its
#: crossing; ``"tighten"`` pulls a leg so that the loop shrinks and turns over (:func:`robot.grasp.plan_r1_tighten`,
#: the flip where no leg is long enough; the default since session 10, docs/untangling.md); ``"turn"`` is the
#: seed's lift-and-turn (needs a rope with torsion)
R1_MODE = "tighten"
#: with :data:`WATCH_PULLS`, pulls are watched where the perceiver can watch them (the oracle:
#: :meth:`OraclePerceiver.watch`): the carry stops this far (m) after the rope first lies as the move predicts
#: (its diagram, or fewer crossings) instead of running the whole planned pull on
WATCH_MARGIN_M = 0.04
#: ... and, for an end pull, not before the pulled end lies this much rope (px) from any crossing
#: (:func:`end_clearance`): an end stopped just through its crossing leaves the next pull no tail to take
#: (the default scene of ``make demo``, session 10); 0 turns this off
WATCH_END_CLEAR_PX = 100.0
#: True: pulls are watched. Off by default: with it the loop did not untangle the default scene of ``make demo``
#: (an end stopped just through its crossing); without it, and with equally cheap moves ranked by how sure their
#: grasp is (``robot.choice.PREFER_SURE``), the loop untangled 25 of session 9's 36 benchmark tangles against 29
#: with it and room to pull, and the demo scene (docs/untangling.md, session 10)
WATCH_PULLS = False
#: when the best move keeps less than this fraction of its pull (the view border or the arm's reach cut it),
#: the loop first carries the rope there toward the middle of the view (:func:`robot.choice.room_recoveries`,
#: move kind ``ROOM``); 0, the default, turns this off: at 0.5 the 22 room carries of 18 episodes at 4-6
#: crossings added 0.45 crossings each on average, and one turned a one-crossing loop into three (session 10)
ROOM_KEPT = 0.0
#: True: the loop remembers, per diagram seen, the moves that made no progress from it (no fewer crossings, or
#: a rope dragged out of view) and counts them dearer when it sees that diagram again
#: (:func:`robot.choice.ranked_moves`' ``failed``); False turns the memory off
REMEMBER_FAILURES = True
#: spreads in a row (move kind ``SPREAD``, :func:`robot.choice.spread_moves`) before the loop trusts a frame
#: read as 0 crossings by a perceiver in doubt (:meth:`VisionPerceiver.doubts`: a traced rope stops at no rope
#: end); 0 trusts every such frame (docs/untangling.md, session 18)
SPREAD_LOOKS = 1
#: carries in a row that draw a rope dragged partly out of view back in (move kind ``VIEW``,
#: :func:`robot.choice.view_recoveries`, :data:`robot.choice.RECOVERY_PULL_PX` each) before the episode stops with
#: ``left_view``; until session 29 the loop's ``recoveries`` (2), which left 6 crossings seed 1010 out of view
#: after an end pull of 331 px, each of its two carries having drawn more rope in
VIEW_RECOVERIES = 4
#: after every carry the loop lets the rope come to rest before it looks again: every link slower than
#: SETTLE_SPEED (m/s) for SETTLE_HOLD (s), for at most SETTLE_MAX_S (s). At 10 mm/s for 0.25 s (until session
#: 12) a link resting on a crossing slid 41 mm off it while the arm came from park to grasp it (14 s), and the
#: grasp missed (the demo scene, step 1)
SETTLE_SPEED = 0.002
SETTLE_HOLD = 0.5
SETTLE_MAX_S = 6.0
#: ... and on a twin, after a rehearsed carry (:mod:`robot.rehearsal`), for at most this long (s)
REHEARSAL_SETTLE_S = 4.0
#: when no move rehearsed on the twin made progress and a candidate's pull was cut below this fraction (the view
#: border or the arm's reach), the loop also rehearses carrying that rope toward the middle (move kind ``ROOM``)
#: and makes the carry when it leaves no more crossings, in view (session 20: 23 of 103 moves at 1-2 crossings
#: were cut below half, and 18 of them made no progress); 0 turns this off. Unrehearsed, such carries added
#: crossings (:data:`ROOM_KEPT`)
REHEARSE_ROOM_KEPT = 0.5
#: ... trying at most this many of those carries (:func:`robot.choice.room_recoveries`' order)
REHEARSE_ROOMS = 2


def _settle(world: Any) -> Any:
    """Let the ropes come to rest (:data:`SETTLE_SPEED`, :data:`SETTLE_HOLD`, at most :data:`SETTLE_MAX_S`)."""
    return world.settle(SETTLE_MAX_S, speed=SETTLE_SPEED, hold=SETTLE_HOLD)


def flip_target(
    scene: Scene, gplan: Any, *, beyond: float = FLIP_BEYOND, margin: float = 5.0, mask: np.ndarray | None = None
) -> tuple[float, float]:
    """Where R1's loop tip goes when the loop is flipped over its crossing: the grasp point mirrored through
    the crossing centre, ``beyond`` times the tip's distance from it (at least :data:`FLIP_MIN_PX`), kept
    ``margin`` px inside the image
    (and, with a reach ``mask``, brought back toward the crossing until it is in reach)."""
    c = np.array(scene.crossings[gplan.crossings[0]].centre)
    g = np.array(gplan.grasp, dtype=float)
    w, h = scene.image_size
    lo, hi = np.array([margin, margin]), np.array([w - 1 - margin, h - 1 - margin])
    away = c - g
    dist = float(np.hypot(*away))
    reach = max(beyond * dist, FLIP_MIN_PX) if dist > 1e-9 else 0.0
    unit = away / dist if dist > 1e-9 else np.zeros(2)
    for f in np.linspace(1.0, 0.25, 16):
        t = np.clip(c + f * reach * unit, lo, hi)
        if mask is None:
            break
        from robot.sim.reach import in_reach

        if in_reach(mask, t[None])[0]:
            break
    return float(t[0]), float(t[1])


#: END pulls: the pull is this times the rope's arc length from the end to the grasp point (see end_target)
END_ARC_FACTOR = 1.2
#: ... in diagrams of at most this many crossings (with :func:`run_episode`'s ``end_arc=None``; 0: never): a
#: tangle brought down to one crossing has long, curled end segments, which the seed's pull (1.2 x the straight
#: distance) draws taut without drawing the end through its crossing. In session 13's replayed one-crossing
#: states (the method of bench/bench_states.py) 14 of 43 moves then removed the crossing, against 6 of 49 with the
#: seed's pull; with it in every diagram 3 of 18 episodes at 4-6 crossings ended in a penetration
#: (docs/untangling.md)
ARC_PULL_CROSSINGS = 1


def end_target(scene: Scene, gplan: Any, side: str, *, factor: float = END_ARC_FACTOR) -> tuple[float, float]:
    """Where an end pull takes its grasp point: along the seed's pull line, ``factor`` times the rope's *arc
    length* from the end (``side``: "head" or "tail") to the grasp point, never less than the seed's pull. The
    seed's straight distance is shorter when the end curls, and a chain pulled by that much is drawn taut
    without its end passing the crossing. The target is then kept in view and in reach as any other."""
    g, t = np.array(gplan.grasp, dtype=float), np.array(gplan.target, dtype=float)
    rope = scene.ropes[gplan.strand]
    arc = gplan.arc_length if side == "head" else rope.length - gplan.arc_length
    d = t - g
    now = float(np.hypot(*d))
    if now < 1e-9:
        return float(t[0]), float(t[1])
    new = g + max(now, factor * arc) / now * d
    return float(new[0]), float(new[1])


def reachable_target(
    world: Any, grasp_xy: Sequence[float], target_xy: Sequence[float], *, height: float
) -> tuple[tuple[float, float], float]:
    """The target shortened along the pull, as little as needed, until the hand reaches it top-down at ``height``.

    Returns the target and the fraction of the pull kept (1.0 when the target was reachable as planned).
    """
    g, t = np.asarray(grasp_xy, dtype=float), np.asarray(target_xy, dtype=float)
    for frac in np.linspace(1.0, 0.2, 17):
        p = g + frac * (t - g)
        if all(iiwa.reachable(iiwa.top_down_pose(p[0], p[1], z, 0.0), tool=world.tool) for z in (0.006, height)):
            return (float(p[0]), float(p[1])), float(frac)
    return (float(t[0]), float(t[1])), 1.0


def _motion(
    world: Any, kind: Any, table: Any, rope_diameter: float, *, r1: str = "flip", lift: float | None = None
) -> Any:
    """The Cartesian path and joint plan of one primitive from the arm's present joints (see :func:`_execute`);
    raises UnreachableError or JointLimitError when the arm cannot do it. ``lift`` None is :data:`LIFT`."""
    options: dict[str, Any] = {"rope_diameter": rope_diameter, "lift": LIFT if lift is None else lift}
    target = None
    if r1 in ("flip", "tighten") and table.rotation is not None:
        kind, target = "R2", table.target_xy  # the same carry as a bigon's: grasp, lift, move, lower, release
    elif table.rotation is not None:
        options["angle"] = abs(table.rotation)
        options["sense"] = "counterclockwise" if table.rotation > 0 else "clockwise"
    else:
        target = table.target_xy
        if getattr(kind, "value", kind) == "R1":  # an R1 without a turn (tightened): a carry like an end pull's
            kind = "END"
    return paths.plan_primitive(kind, table.grasp_xy, target, yaw=table.yaw, q_start=world.q, **options)


def _execute(
    world: Any,
    kind: Any,
    table: Any,
    rope_diameter: float,
    *,
    r1: str = "flip",
    lift: float | None = None,
    carry_speed: float = paths.CARRY,
    motion: Any = None,
    watch: Callable[[], bool] | None = None,
    rehearsal: bool = False,
) -> bool:
    """Carry out one primitive in the world: the Cartesian path with grasp and release at their waypoints.

    ``r1="flip"`` carries an R1 loop's tip, raised, over its crossing to the far side (``table.target_xy``);
    ``r1="turn"`` is the seed's lift-and-rotate in place, which needs a rope that carries torsion. ``motion``
    is :func:`_motion`'s plan when the caller made it already. ``watch``, when given, is asked after every
    step of the carry whether the rope already lies as the move means it to; once it has said so and the hand
    has carried on :data:`WATCH_MARGIN_M` more, the hand lets go where it is (the rest of the carry is not
    made). ``rehearsal`` puts the arm at once where the path has come down to the grasp and stops once the
    hand has let go (no flight from park and back is simulated: :mod:`robot.rehearsal`). Returns True when
    the carry was cut short so.
    """
    waypoints, joints = motion if motion is not None else _motion(world, kind, table, rope_diameter, r1=r1, lift=lift)
    # follow the planned joint path (its IK is continuous through R1's half turn), row by row; the hand acts
    # on arrival at the grasp and release waypoints
    tcp = [iiwa.forward_tcp(q, world.tool) for q in joints.path]
    floor: float | None = None  # put the held rope down on top of rope lying at the target, not into it
    last = 0
    if rehearsal:  # start at the last row of the descent, at the grasp
        at = [r for r in range(1, len(joints.path)) if waypoints[int(joints.segment[r])].name == "grasp"]
        last = at[0] - 1 if at else 0
        world.put_arm(joints.path[last])
    seen: np.ndarray | None = None  # where the TCP was when ``watch`` first said the move was done
    for row in range(last + 1, len(joints.path)):
        wp = waypoints[int(joints.segment[row])]
        if rehearsal and wp.name == "retreat":
            break
        if wp.name == "lower" and world.hand.grasped is not None:  # the rope below may move while lowering
            below = _landing_floor(world, tcp[row][:3, 3], rope_diameter)
            if below is not None and tcp[row][2, 3] < below - 1e-9:
                floor = below
        if floor is not None and wp.name in ("lower", "release", "retreat") and tcp[row][2, 3] < floor - 1e-9:
            if wp.name != "lower" and world.hand.grasped is not None:
                world.release()  # on top of the rope there
            continue
        dist, angle = iiwa.pose_error(tcp[last], tcp[row])
        speed = carry_speed if wp.name == "move" else (wp.speed if wp.speed > 0 else 0.05)
        seconds = max(dist / speed, angle / 1.0, 2 * world.time_step)
        world.move_joints(joints.path[row], seconds=seconds)
        last = row
        last_of_segment = row + 1 == len(joints.path) or joints.segment[row + 1] != joints.segment[row]
        if last_of_segment and wp.name == "grasp":
            rope, link = _nearest_link(world, wp.base2tcp[:3, 3])
            world.grasp(rope, link, tolerance=max(0.02, 2 * rope_diameter))
        elif last_of_segment and wp.name == "release":
            world.release()
        if watch is not None and wp.name == "move" and world.hand.grasped is not None:
            here = tcp[row][:3, 3]
            if seen is None and watch():
                seen = here
            if seen is not None and float(np.linalg.norm(here - seen)) >= WATCH_MARGIN_M - 1e-9:
                # done: put the rope down here (on top of rope lying below), let go, lift the open hand clear
                down = tcp[row].copy()
                below = _landing_floor(world, here, rope_diameter)
                down[2, 3] = max(rope_diameter / 2, below if below is not None else 0.0)
                world.move_to(down, seconds=max(float(here[2] - down[2, 3]), 0.0) / paths.SLOW + 2 * world.time_step)
                world.release()
                down[2, 3] += paths.APPROACH
                world.move_to(down, seconds=paths.APPROACH / paths.SLOW)
                world.park(seconds=1.5)
                return True
    world.release()
    if not rehearsal:
        world.park(seconds=1.5)
    return False


#: execution failures after which the loop looks again and replans: the hand lost the rope or missed it
RETRIED = ("slip", "grasp_miss")
#: ... at most this many times in a row
MAX_MISSES = 3


def _let_go(world: Any) -> bool:
    """Open the hand, park the arm and let the rope settle after a lost or missed grasp; False when the
    simulation fails while doing so."""
    try:
        world.release()
        world.park(seconds=1.5)
        _settle(world)
    except RobotError:
        return False
    return True


def _landing_floor(world: Any, point: np.ndarray, rope_diameter: float, *, skip: int = 4) -> float | None:
    """The lowest TCP height (m) at which the held link lies on the rope already at ``point`` (x, y) rather
    than in it: one diameter above the highest link within 1.5 diameters of it, not counting the held link and
    its ``skip`` neighbours each side; None when no rope lies there."""
    held = world.hand.grasped
    top = None
    for k, rope in enumerate(world.ropes):
        pts = rope.points()
        centres = 0.5 * (pts[1:] + pts[:-1])
        near = np.linalg.norm(centres[:, :2] - point[:2], axis=1) < 1.5 * rope_diameter
        if held is not None and held.rope == k:
            near[max(0, held.link - skip) : held.link + skip + 1] = False
        if near.any():
            z = float(centres[near, 2].max())
            top = z if top is None else max(top, z)
    return None if top is None else top + rope_diameter


def _nearest_link(world: Any, point: np.ndarray) -> tuple[int, int]:
    best = (math.inf, 0, 0)
    for k, rope in enumerate(world.ropes):
        pts = rope.points()
        centres = 0.5 * (pts[1:] + pts[:-1])
        d = np.linalg.norm(centres[:, :2] - point[:2], axis=1)
        i = int(np.argmin(d))
        if d[i] < best[0]:
            best = (float(d[i]), k, i)
    return best[1], best[2]


def step_budget(optimal: int | None, *, floor: int = 12, factor: int = 3) -> int:
    """The default step budget: ``max(floor, factor x the optimal plan's length)`` (``floor`` when unknown)."""
    return max(floor, factor * optimal) if optimal else floor


def run_episode(
    world: Any,
    perceiver: Perceiver,
    *,
    strategy: str = "paper",
    max_steps: int | None = None,
    out: str | Path | None = None,
    on_step: Callable[[StepRecord], None] | None = None,
    settings: dict[str, Any] | None = None,
    r1: str | None = None,
    flip_beyond: float = FLIP_BEYOND,
    lift: float | None = None,
    carry_speed: float = paths.CARRY,
    costs: Any = None,
    choose: str = "geometry",
    end_arc: float | None = None,
    recoveries: int = 2,
    rehearse: int | None = None,
) -> Episode:
    """Run the loop on ``world`` until 0 crossings, a failure, or the step budget; see the module docstring.

    ``max_steps`` is the budget in moves (default :func:`step_budget` of the first observation's plans:
    max(12, 3 x the longer of the optimal plan and the plan the strategy follows with ``costs``)).
    ``costs`` (a :class:`moves.Costs`, or text for :func:`robot.choice.parse_costs`) prices the moves for the
    strategy (the optimal planner then prefers the cheap kinds). ``choose="geometry"`` (with the ``optimal``
    strategy) takes, among the first moves of all cheapest plans, the one best for the arm
    (:func:`robot.choice.ranked_moves`) that it can plan a joint path for; ``"plan"`` takes the plan's own
    first move. ``r1`` chooses how an R1 loop is removed (see :func:`_execute`; ``flip_beyond`` is
    :func:`flip_target`'s ``beyond``); ``lift`` (m above the rope; None: :data:`LIFT`) and ``carry_speed`` (m/s) shape
    every carry; ``end_arc`` sets the end pull's length from the rope's arc length (:func:`end_target`; None:
    :data:`END_ARC_FACTOR` in diagrams of at most :data:`ARC_PULL_CROSSINGS` crossings, the seed's elsewhere).
    When a carry drags a rope partly out of view, up to :data:`VIEW_RECOVERIES` carries in a row draw it back
    (:func:`robot.choice.view_recoveries`) before the episode stops with ``left_view``; when the grasps of all
    the cheapest first moves are out of the arm's reach, up to ``recoveries`` carries in a row bring that rope
    back into reach (:func:`robot.choice.reach_recoveries`, move kind ``REACH``); when a perceiver in doubt
    (its ``doubts()``, :meth:`VisionPerceiver.doubts`) reads 0 crossings, up to :data:`SPREAD_LOOKS` carries
    in a row spread a rope out (:func:`robot.choice.spread_moves`, move kind ``SPREAD``) before 0 is
    trusted; a slipped or missed grasp is retried (:data:`RETRIED`, :data:`MAX_MISSES`). With the geometry
    choice, the first ``rehearse`` candidates the arm can do (None: :data:`robot.rehearsal.REHEARSE`) are tried
    on a twin of the scene and the one that did best there is made, in diagrams of at most
    :data:`robot.rehearsal.REHEARSE_CROSSINGS` crossings (:mod:`robot.rehearsal`). With ``out``, each
    step writes ``step-NN.png`` (the camera image with the grasp and target marked) and, for vision,
    ``recognition-NN.png``; the caller writes the summary (see :func:`write_run`). :attr:`Episode.reason` says
    why it stopped and :attr:`Episode.stop` names the kind.
    """
    import moves
    from robot.choice import (
        Drag,
        MoveMemory,
        grasp_for,
        ranked_moves,
        reach_recoveries,
        room_recoveries,
        spread_moves,
        view_recoveries,
    )
    from robot.grasp_draw import draw_grasp
    from robot.sim.render import render

    start = time.perf_counter()
    lift = LIFT if lift is None else lift
    r1 = R1_MODE if r1 is None else r1
    from robot import rehearsal

    rehearse = rehearsal.REHEARSE if rehearse is None else rehearse
    if isinstance(costs, str):
        from robot.choice import parse_costs

        costs = parse_costs(costs)
    out_dir = Path(out) if out is not None else None
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
    from robot.sim.reach import reach_mask

    diameter = world.ropes[0].spec.diameter if world.ropes else 0.012
    mask = reach_mask(world.camera, tool=world.tool, heights=(diameter / 2, diameter / 2 + lift))
    episode = Episode(False, "", "", "", perceiver.name, strategy, settings=dict(settings or {}))
    predicted: Diagram | None = None
    budget = max_steps
    had_out_of_view = False
    in_a_row = 0  # view recoveries since the last diagram move
    reaches = 0  # reach recoveries since the last diagram move
    rooms = 0  # room recoveries since the last diagram move
    spreads = 0  # spreads since the last diagram move
    misses = 0  # grasps lost or missed in a row
    index = 0
    memory = MoveMemory()  # the moves that made no progress, per diagram seen

    def recover(
        kind: str, note: str, drag: Any, motion: Any, record: StepRecord, frame: Any, scene: Scene, t0: float
    ) -> bool:
        """Carry out a recovery carry (not a diagram move, so no prediction) and record it; True when the
        episode must stop (a failure that is not retried)."""
        nonlocal misses
        record.move = {"kind": kind, "crossings": [], "note": note}
        record.grasp = drag.to_json()
        picture = _draw_drag(frame.rgb, drag)
        try:
            _execute(world, "R2", drag, diameter, r1=r1, lift=lift, carry_speed=carry_speed, motion=motion)
            _settle(world)
        except RobotError as e:
            record.error = f"execution failed: {e}"
            episode.failures.append(f"step {record.index}: {record.error}")
            failure = _failure_kind(e)
            if not (failure in RETRIED and misses < MAX_MISSES and _let_go(world)):
                episode.reason, episode.stop = record.error, failure
                _finish_record(record, t0, on_step, out_dir, frame, picture, None, scene)
                return True
            misses += 1  # the hand lost the rope or missed it: look again
        _finish_record(record, t0, on_step, out_dir, frame, picture, None, scene)
        return False

    while True:
        t0 = time.perf_counter()
        world.park(seconds=0.5)
        frame = render(world)
        try:
            scene, recognition = perceiver(world, frame)
        except (RobotError, ValueError) as e:
            episode.failures.append(f"step {index}: perception failed: {e}")
            episode.reason, episode.stop = f"perception failed: {e}", "perception"
            break
        code = format_code(scene.diagram, "gauss")
        record = StepRecord(index, code)
        if not isinstance(perceiver, OraclePerceiver):
            record.truth, record.seen_right = _truth(world, scene)
        episode.steps.append(record)
        out_of_view = _has_out_of_view_end(scene.diagram)
        memory.observed(len(scene.diagram), dragged_out=out_of_view and not had_out_of_view and index > 0)
        if index == 0:
            episode.initial_code = code
            had_out_of_view = out_of_view
            followed = None  # the length of the plan the loop follows (its strategy, its costs)
            try:
                best = moves.plan(scene.diagram, "optimal")
                episode.optimal_moves = len(best.steps) if best.reached_zero else None
                own = moves.plan(scene.diagram, strategy, costs=costs)
                followed = len(own.steps) if own.reached_zero else None
            except moves.MovesError:
                episode.optimal_moves = None
            episode.default_budget = step_budget(max(episode.optimal_moves or 0, followed or 0) or None)
            if budget is None:
                budget = episode.default_budget
            episode.max_steps = budget
        if predicted is not None:
            record.matched_prediction = same_diagram(predicted, scene.diagram)
            if not record.matched_prediction:
                episode.mismatches += 1
                record.mismatch = _mismatch_kind(predicted, scene.diagram)
        episode.final_code = code
        if out_dir is not None and recognition is not None:
            record.recognition = f"recognition-{index:02d}.png"
            _save_png(out_dir / record.recognition, recognition)
        hidden = out_of_view and not had_out_of_view  # a rope was dragged partly out of view
        left = _true_crossings(world, perceiver, whole=not had_out_of_view) if len(scene.diagram) == 0 else 0
        if len(scene.diagram) == 0 and not (left and hidden):  # (crossings out of view: draw the rope back first)
            doubts = perceiver.doubts() if hasattr(perceiver, "doubts") else ()
            if doubts and spreads < SPREAD_LOOKS and index < budget:  # rope may go on unseen: spread, look again
                options = spread_moves(scene, world, mask=mask, lift=lift, turn=spreads)
                drag, motion = _first_doable(world, options, diameter, lift)
                if drag is not None:
                    spreads += 1
                    predicted = None
                    if recover("SPREAD", "spread the rope and look again: " + "; ".join(doubts), drag, motion,
                               record, frame, scene, t0):  # fmt: skip
                        break
                    index += 1
                    continue
            if doubts:  # trusted all the same: say so, so that a run's report shows how often
                record.note = f"0 crossings trusted after {spreads} spread(s), in doubt: " + "; ".join(doubts)
            if left:  # a camera that sees no crossing may be wrong: the simulation says they still cross
                episode.reason = (f"perception saw no crossing, but the ropes still cross {left} time(s) "
                                  "(the simulation's ground truth)")  # fmt: skip
                episode.stop = "perception"
                episode.failures.append(f"step {index}: {episode.reason}")
            else:
                episode.success, episode.reason, episode.stop = True, "0 crossings", "success"
            _finish_record(record, t0, on_step, out_dir, frame, None, None, scene)
            break
        if hidden:
            options = view_recoveries(scene, world, mask=mask, lift=lift) if in_a_row < VIEW_RECOVERIES else []
            drag, motion = _first_doable(world, options, diameter, lift)
            if drag is None or index >= budget:
                episode.reason, episode.stop = "a rope was dragged partly out of the camera's view", "left_view"
                episode.failures.append(f"step {index}: {episode.reason}: {code}")
                _finish_record(record, t0, on_step, out_dir, frame, None, None, scene)
                break
            predicted = None
            in_a_row += 1
            if recover("VIEW", "draw the rope back into the camera's view", drag, motion, record, frame, scene, t0):
                break
            index += 1
            continue
        in_a_row = spreads = 0
        if index >= budget:
            episode.reason = f"step budget of {budget} moves used up with {len(scene.diagram)} crossing(s) left"
            episode.stop = "budget"
            _finish_record(record, t0, on_step, out_dir, frame, None, None, scene)
            break
        try:
            plan = moves.plan(scene.diagram, strategy, costs=costs)
        except moves.MovesError as e:
            record.error = f"planning failed: {e}"
            episode.failures.append(f"step {index}: {record.error}")
            episode.reason, episode.stop = record.error, "planner"
            _finish_record(record, t0, on_step, out_dir, frame, None, None, scene)
            break
        if not plan.steps:
            episode.reason = plan.reason or "the planner found no move"
            episode.stop = "planner"
            _finish_record(record, t0, on_step, out_dir, frame, None, None, scene)
            break
        step = plan.steps[0]
        arc = end_arc if end_arc is not None else END_ARC_FACTOR if len(scene.diagram) <= ARC_PULL_CROSSINGS else None
        options = {"mask": mask, "lift": lift, "r1": r1, "flip_beyond": flip_beyond, "end_arc": arc}
        chosen, motion, wanted = None, None, None
        if choose == "geometry" and strategy == "optimal":
            failed = memory.failed(code) if REMEMBER_FAILURES else None
            if failed:
                record.note = f"{len(failed)} move(s) made no progress from this diagram before: they count dearer"
            doable = []  # the first candidates that the arm can do (the reach mask is only a good guess of it)
            for cand in ranked_moves(scene, world, costs, failed=failed, **options):
                if cand.error is not None:
                    continue
                wanted = wanted or cand
                try:
                    doable.append((cand, _motion(world, cand.move.kind, cand.table, diameter, r1=r1, lift=lift)))
                except (UnreachableError, JointLimitError):
                    continue
                if len(doable) >= (max(1, rehearse) if len(scene.diagram) <= rehearsal.REHEARSE_CROSSINGS else 1):
                    break
            if doable:
                pick, tried = 0, None
                if len(doable) > 1:
                    more = _variants(scene, world, doable, diameter, options, rehearsal.REHEARSE_VARIANTS, r1=r1)
                    room = _room_carries(scene, world, doable, diameter, mask, lift) if rooms < recoveries else ()
                    pick, doable, tried, strip = _rehearse(
                        scene, world, doable, diameter, pictures=out_dir is not None, variants=more, rooms=room,
                        r1=r1, lift=lift, carry_speed=carry_speed,
                    )  # fmt: skip
                    if isinstance(tried, str):
                        record.note = "; ".join(filter(None, [record.note, tried]))
                    if strip is not None and out_dir is not None:
                        record.rehearsal = f"rehearsal-{index:02d}.png"
                        _save_png(out_dir / record.rehearsal, strip)
                if isinstance(doable[pick][0], Drag):  # no move made progress in the twin, a room carry did no harm
                    drag, motion = doable[pick]
                    predicted = None
                    rooms += 1
                    record.choice = {"rehearsal": tried}
                    note = "make room: no move tried on the twin made progress, and the view or reach cut a pull short"
                    if recover("ROOM", note, drag, motion, record, frame, scene, t0):
                        break
                    index += 1
                    continue
                chosen, motion = doable[pick]
                step = chosen.move
                record.choice = chosen.to_json(scene)
                if isinstance(tried, list):
                    record.choice["rehearsal"] = tried
        if chosen is None and wanted is not None and wanted.gplan is not None and reaches < recoveries:
            # every grasp is out of the arm's reach: bring the rope of the best one back into reach first
            strand, near = wanted.gplan.strand, wanted.gplan.grasp
            drags = reach_recoveries(scene, world, mask=mask, lift=lift, strand=strand, near=near)
            drag, motion = _first_doable(world, drags, diameter, lift)
            if drag is not None:
                predicted = None
                reaches += 1
                note = "bring the rope back into the arm's reach"
                if recover("REACH", note, drag, motion, record, frame, scene, t0):
                    break
                index += 1
                continue
        reaches = 0
        if chosen is not None and chosen.kept < ROOM_KEPT and rooms < recoveries and chosen.gplan is not None:
            # the view or the arm's reach cuts the pull short: first carry the rope there toward the middle
            drags = room_recoveries(
                scene, world, mask=mask, lift=lift, strand=chosen.gplan.strand, near=chosen.gplan.grasp
            )
            drag, motion = _first_doable(world, drags, diameter, lift)
            if drag is not None:
                predicted = None
                rooms += 1
                note = f"make room: the pull would keep {chosen.kept:.0%} of its length"
                record.choice = None  # this step is the carry, not the move
                if recover("ROOM", note, drag, motion, record, frame, scene, t0):
                    break
                index += 1
                continue
        rooms = 0
        record.move = step.to_json()
        record.predicted = format_code(step.result, "gauss")
        predicted = step.result
        try:
            move = step.to_move(scene.diagram)
            if chosen is not None and chosen.gplan is not None and chosen.table is not None:
                gplan, table = chosen.gplan, chosen.table
            else:
                fallback = {**options, "r1": "flip" if r1 == "tighten" else r1}  # any loop, when nothing else is left
                gplan, table, _ = grasp_for(scene, move, world, **fallback)
            record.grasp = _grasp_json(gplan, table)
            picture = draw_grasp(scene, gplan, image=frame.rgb, scale=1)
        except (RobotError, ValueError) as e:
            record.error = f"grasp planning failed: {e}"
            episode.failures.append(f"step {index}: {record.error}")
            episode.reason, episode.stop = record.error, "grasp_planning"
            _finish_record(record, t0, on_step, out_dir, frame, None, None, scene)
            break
        watch = None
        carry = move.kind is MoveKind.END or (move.kind is MoveKind.R1 and table.rotation is None)
        if WATCH_PULLS and carry and hasattr(perceiver, "watch"):
            pulled = world_end(world, scene, move.end) if move.kind is MoveKind.END and move.end else None
            watch = functools.partial(perceiver.watch, world, step.result, **({"end": pulled} if pulled else {}))
        try:
            cut = _execute(
                world, move.kind, table, diameter, r1=r1, lift=lift, carry_speed=carry_speed, motion=motion, watch=watch
            )
            if cut:
                record.note = "; ".join(filter(None, [record.note, "the carry stopped once the rope lay as predicted"]))
            _settle(world)
        except RobotError as e:
            record.error = f"execution failed: {e}"
            episode.failures.append(f"step {index}: {record.error}")
            kind = _failure_kind(e)
            if kind in RETRIED and misses < MAX_MISSES and _let_go(world):
                misses += 1  # the hand lost the rope or missed it: look again and replan
                predicted = None
                _finish_record(record, t0, on_step, out_dir, frame, picture, gplan, scene)
                index += 1
                continue
            episode.reason, episode.stop = record.error, kind
            _finish_record(record, t0, on_step, out_dir, frame, picture, gplan, scene)
            break
        misses = 0
        memory.made(code, step, len(scene.diagram))
        _finish_record(record, t0, on_step, out_dir, frame, picture, gplan, scene)
        index += 1
    episode.wall_s = round(time.perf_counter() - start, 2)
    return episode


def _rehearse(
    scene: Scene,
    world: Any,
    doable: Sequence[tuple[Any, Any]],
    diameter: float,
    *,
    pictures: bool,
    variants: Iterable[tuple[Any, Any]] = (),
    rooms: Iterable[tuple[Any, Any]] = (),
    **carry: Any,
) -> tuple[int, list[tuple[Any, Any]], list[dict[str, Any]] | str, np.ndarray | None]:
    """Rehearse the (candidate, joint plan) pairs on a twin of ``scene`` (:mod:`robot.rehearsal`), up to the
    first that leaves the twin with the crossings its move was planned to leave, then as far as needed the
    ``variants`` pairs, then the ``rooms`` pairs (a :class:`robot.choice.Drag` toward the middle and its plan)
    up to the first that leaves no more crossings than now, in view. The one to make is the best move
    (:func:`robot.rehearsal.best`) unless no move made progress and a room carry did no harm: then that carry.
    Returns the index of the one to make among the pairs rehearsed, those pairs, each one's outcome as JSON (the
    one made marked) and, with ``pictures``, the twin's images after each side by side; or index 0, ``doable``
    and why there was no rehearsal (no faithful twin)."""
    from robot.choice import Drag
    from robot.rehearsal import best, draw_rehearsals, rehearse
    from robot.sim.twin import TwinError

    now = len(scene.diagram)

    def run(twin: Any, pair: tuple[Any, Any]) -> None:
        cand, motion = pair
        if isinstance(cand, Drag):
            _execute(twin, "R2", cand, diameter, motion=motion, rehearsal=True, **carry)
        else:
            _execute(twin, cand.move.kind, cand.table, diameter, motion=motion, rehearsal=True, **carry)
        twin.settle(REHEARSAL_SETTLE_S, speed=SETTLE_SPEED, hold=SETTLE_HOLD)

    def enough(pair: tuple[Any, Any], outcome: Any) -> bool:
        return bool(outcome.reached(now if isinstance(pair[0], Drag) else len(pair[0].move.result)))

    pairs: list[tuple[Any, Any]] = []

    def drawn() -> Iterator[tuple[Any, Any]]:  # the pairs, noted as rehearse() takes them
        for pair in itertools.chain(doable, variants, rooms):
            pairs.append(pair)
            yield pair

    try:
        outcomes = rehearse(scene, world, drawn(), run, pictures=pictures, enough=enough)
    except TwinError as e:
        return 0, list(doable), f"not rehearsed: {e}", None
    moved = [k for k, (cand, _) in enumerate(pairs) if not isinstance(cand, Drag)]
    pick = moved[best([outcomes[k] for k in moved])]
    harmless = [k for k, (cand, _) in enumerate(pairs) if isinstance(cand, Drag) and outcomes[k].reached(now)]
    if harmless and not outcomes[pick].reached(now - 1):
        pick = harmless[0]
    labels = [
        "ROOM" if isinstance(cand, Drag) else _move_label(cand.move, cand.variant) for cand, _ in pairs
    ]  # fmt: skip
    tried = [{"move": label, **o.to_json(), "made": k == pick} for k, (label, o) in enumerate(zip(labels, outcomes))]
    return pick, pairs, tried, draw_rehearsals(outcomes, labels, pick) if pictures else None


def _variants(
    scene: Scene, world: Any, doable: Sequence[tuple[Any, Any]], diameter: float, options: dict[str, Any],
    limit: int, *, r1: str,
) -> Iterator[tuple[Any, Any]]:  # fmt: skip
    """Up to ``limit`` other grasps of the ``doable`` candidates' moves (:func:`robot.choice.grasp_variants`), in
    the candidates' order, each with its joint plan; those the arm has no path for are left out. Lazy: a
    variant is planned only when the rehearsal asks for it."""
    from robot.choice import grasp_variants

    variants = (var for cand, _ in doable for var in grasp_variants(scene, world, cand, **options))
    yield from itertools.islice(_planned(world, variants, diameter, lift=options["lift"], r1=r1), limit)


def _room_carries(
    scene: Scene, world: Any, doable: Sequence[tuple[Any, Any]], diameter: float, mask: Any, lift: float
) -> Iterator[tuple[Any, Any]]:
    """For the first of the ``doable`` candidates whose pull the view or the arm's reach cut below
    :data:`REHEARSE_ROOM_KEPT`: the carries that take its rope toward the middle
    (:func:`robot.choice.room_recoveries`), at most :data:`REHEARSE_ROOMS`, each with its joint plan; lazy, as
    :func:`_variants`. None when no candidate was cut so, or there is no reach mask."""
    from robot.choice import room_recoveries

    cut = [cand for cand, _ in doable if cand.gplan is not None and cand.kept < REHEARSE_ROOM_KEPT]
    if not cut or mask is None or REHEARSE_ROOMS <= 0:
        return
    drags = room_recoveries(scene, world, mask=mask, lift=lift, strand=cut[0].gplan.strand, near=cut[0].gplan.grasp)
    yield from itertools.islice(_planned(world, drags, diameter, lift=lift), REHEARSE_ROOMS)


def _planned(
    world: Any, items: Iterable[Any], diameter: float, *, lift: float, r1: str = "flip"
) -> Iterator[tuple[Any, Any]]:
    """Each of ``items`` (a :class:`robot.choice.Candidate` with its grasp, or a recovery
    :class:`robot.choice.Drag`) that the arm has a joint path for, with that path (:func:`_motion`); lazy, and
    those it has none for left out (the reach mask is only a good guess of it)."""
    from robot.choice import Drag

    for item in items:
        kind, table = ("R2", item) if isinstance(item, Drag) else (item.move.kind, item.table)
        try:
            motion = _motion(world, kind, table, diameter, r1=r1, lift=lift)
        except (UnreachableError, JointLimitError):
            continue
        yield item, motion


def _move_label(move: Any, variant: str = "") -> str:
    """A move in a few words: its kind, crossings and, for an end pull, which end (``END 2 tail``); a grasp
    variant in brackets (``R1 1 (pull x1.5)``)."""
    text = f"{move.kind.value} {','.join(str(c) for c in move.crossings)}"
    end = getattr(move, "end", None)
    return text + (f" {end[1]}" if end else "") + (f" ({variant})" if variant else "")


def _first_doable(world: Any, options: Sequence[Any], rope_diameter: float, lift: float) -> tuple[Any, Any]:
    """The first recovery carry in ``options`` the arm has a joint path for, with that path (see
    :func:`_planned`); (None, None) when it has none."""
    return next(_planned(world, options, rope_diameter, lift=lift), (None, None))


def _has_out_of_view_end(d: Diagram) -> bool:
    from knotcore.diagram import End

    return any(not s.closed and End.OUT_OF_VIEW in (s.head, s.tail) for s in d.strands)


def _mismatch_kind(predicted: Diagram, observed: Diagram) -> str:
    """Why an observation differs from the prediction, in words the benchmark counts."""
    if observed.n_strands != predicted.n_strands:
        return "strands differ"
    if len(observed) < len(predicted):
        return "fewer crossings than predicted"
    if len(observed) > len(predicted):
        return "more crossings than predicted"
    return "same crossing count, other diagram"


def _failure_kind(e: Exception) -> str:
    """A short name of what stopped an execution: unreachable, or the first simulation problem's kind."""
    if isinstance(e, (UnreachableError, JointLimitError)):
        return "unreachable"
    problems = getattr(e, "problems", ())
    if problems:
        return str(problems[0].kind)
    return "execution"


def _in_view_target(gplan: Any, camera: Any, margin: float | None = None) -> Any:
    """The grasp plan with its target pulled back along the pull, toward the grasp point, to at least
    ``margin`` px (None: :data:`VIEW_MARGIN_PX`) inside the image (a rope carried to the border is dragged out of
    the view)."""
    margin = VIEW_MARGIN_PX if margin is None else margin
    g, t = np.array(gplan.grasp, dtype=float), np.array(gplan.target, dtype=float)
    lo = np.array([margin, margin])
    hi = np.array([camera.width - 1 - margin, camera.height - 1 - margin])
    if np.all(t >= lo) and np.all(t <= hi):
        return gplan
    d = t - g
    f = 1.0
    for axis in (0, 1):
        if d[axis] > 0 and t[axis] > hi[axis]:
            f = min(f, max(0.0, (hi[axis] - g[axis]) / d[axis]))
        elif d[axis] < 0 and t[axis] < lo[axis]:
            f = min(f, max(0.0, (lo[axis] - g[axis]) / d[axis]))
    new = g + f * d
    note = f"target within {margin:.0f} px of the image border: pull shortened to {f:.0%}"
    return replace(gplan, target=(float(new[0]), float(new[1])), warnings=(*gplan.warnings, note))


def _draw_drag(rgb: np.ndarray, drag: Any) -> np.ndarray:
    """The camera image with a recovery carry's grasp (a ring) and its pull (an arrow) marked, captioned with
    its purpose (:attr:`robot.choice.Drag.purpose`)."""
    import cv2

    out = np.ascontiguousarray(rgb[..., :3]).copy()
    g = tuple(int(round(v)) for v in drag.grasp)
    t = tuple(int(round(v)) for v in drag.target)
    cv2.circle(out, g, 7, (255, 0, 255), 2, cv2.LINE_AA)
    cv2.arrowedLine(out, g, t, (40, 200, 40), 2, cv2.LINE_AA, tipLength=0.15)
    caption = getattr(drag, "purpose", "back into view")
    cv2.putText(out, caption, (5, 15), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    return out


def _finish_record(
    record: StepRecord,
    t0: float,
    on_step: Callable[[StepRecord], None] | None,
    out_dir: Path | None,
    frame: Any,
    picture: np.ndarray | None,
    gplan: Any,
    scene: Scene,
) -> None:
    if out_dir is not None:
        record.picture = f"step-{record.index:02d}.png"
        _save_png(out_dir / record.picture, picture if picture is not None else frame.rgb)
    record.wall_s = round(time.perf_counter() - t0, 2)
    if on_step is not None:
        on_step(record)


def _save_png(path: Path, rgb: np.ndarray) -> None:
    from PIL import Image

    Image.fromarray(np.ascontiguousarray(rgb[..., :3]).astype(np.uint8)).save(path)


def write_run(episode: Episode, out: str | Path, *, frame_ms: int = 900) -> Path:
    """Write ``report.json`` and ``summary.gif`` (one frame per step picture) into ``out``; returns ``out``."""
    from PIL import Image

    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "report.json").write_text(json.dumps(episode.to_json(), indent=2))
    frames = [Image.open(out_dir / s.picture).convert("RGB") for s in episode.steps if s.picture]
    if frames:
        size = frames[0].size
        frames = [f.resize(size) for f in frames]
        frames[0].save(out_dir / "summary.gif", save_all=True, append_images=frames[1:], duration=frame_ms, loop=0)
    return out_dir


def summarise(episodes: Sequence[Episode]) -> dict[str, float]:
    """Success rate and mean moves of a set of episodes (for the benchmark)."""
    n = len(episodes)
    ok = [e for e in episodes if e.success]
    return {
        "episodes": n,
        "success_rate": len(ok) / n if n else 0.0,
        "mean_moves": float(np.mean([e.moves for e in ok])) if ok else math.nan,
    }
