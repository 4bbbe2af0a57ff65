"""Image-space grasp planning: where to pinch the rope for a primitive move, and where to take it.

:func:`plan_grasp` turns a :class:`~perception.scene.Scene` and a move (a knotcore
:class:`~knotcore.primitives.Move` or a :class:`~moves.abstract.AbstractMove`) into a :class:`GraspPlan` in
image pixels (x right, y down): the grasp point, the target point, the lift (the seed's 100 mm, carried as
data), the hand yaw, for R1 the rotation, the rope and arc length grasped, the rule used and warnings.
The rules are the seed's (Section IV; docs/grasps.md has the pictures):

- (d) END pull, ``seed-ring``: a ring of radius 36 px and width 4 px centred at the crossing nearest the end
  meets the rope mask in about four places; the grasp point is the one farthest from the end point (on the
  end's successive segment). The target lies on the line from the crossing centre through the grasp point,
  beyond the grasp point by 1.2 x its distance to the end point: dragging the rope there away from the
  crossing draws the end back through the crossing.
- (b) R2, ``seed-bisector``: the perpendicular bisector of the two crossing centres meets the bigon's two
  segments; grasp the one the move names (the over edge; the seed's "first" or "second") and drag it across
  the other segment, along the bisector, beyond the other strand's farthest reach by 1.2 x plus both widths.
- (a) R1, ``seed-hough``: a Hough circle fitted to the loop's rope pixels; grasp where the ray from the
  crossing through the circle centre leaves the circle (the far side of the loop); lift, turn half a turn
  (180 deg) in the move's sense, put down. ``polyline-circle`` is the documented alternative: a
  least-squares circle through the loop's polyline points.
- (c) R3, ``r3-mirror`` (not in the seed): grasp the middle of the triangle edge that is over at both its
  crossings and take it to the mirror image of the grasp point through the opposite crossing.
- (d) END, ``tip-carry`` (not in the seed; :func:`plan_tip_carry`): an end that passes *over* at its first
  crossing is lifted by its tip and carried over the strand it lies on, to where the end segment lies taut
  beyond that strand: nothing has to slide under anything, and only the end segment moves. Where the
  carry would cross other rope, sweep the segment over it or land on it, or the end passes under, the seed's
  ring pull is used.
- (a) R1, ``r1-tighten`` (not in the seed; :func:`plan_r1_tighten`): grasp a leg of the loop just past its
  crossing and pull it away from the crossing by the loop's length: the loop is drawn into the leg, shrinks
  and, since the rope carries no torsion, turns over and is gone, while the table's friction holds the other
  leg. The seed's lift-and-turn needs a rope that carries torsion.
- ``polyline-fallback``: where the seed's construction fails (the ring meets the rope in other than four
  places, the chosen point is not on the move's segment, no line hit, a degenerate circle), the grasp is
  placed on the move's segment from the scene's polylines, and a warning says why (an end pull's: the
  segment's first point at the ring's radius from the crossing, pulled by the seed's straight distance;
  :data:`FALLBACK_NEAR` grasps nearer the crossing and, with :data:`FALLBACK_ARC_PULL`, pulls by the arc
  length instead).

Targets out of the image are pulled back along the pull line to a margin inside it, with a warning.

Examples
--------
>>> import numpy as np
>>> from knotcore.primitives import find_moves
>>> from perception.scene import Scene
>>> a = np.array([[200.0, 160.0, 0.0], [500.0, 160.0, 0.0]])
>>> b = np.array([[300.0, 60.0, 1.0], [300.0, 260.0, 1.0]])
>>> scene = Scene.from_polylines([a, b], widths=[8.0, 8.0])
>>> pull = [m for m in find_moves(scene.diagram, ["END"]) if m.end == (0, "head")][0]
>>> plan = plan_grasp(scene, pull)
>>> plan.rule.value, plan.grasp, plan.target, plan.lift_m   # 1.2 x 136 px beyond the grasp
('seed-ring', (336.0, 160.0), (499.2, 160.0), 0.1)
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

import cv2
import numpy as np
import numpy.typing as npt

from knotcore.layout import find_intersections
from knotcore.primitives import MoveKind, Segment, Turn, Which
from perception.encoding import rope_pixels
from perception.scene import Scene, arc_lengths, sign_from_tangents
from robot.errors import RobotError

if TYPE_CHECKING:
    from robot.camera import Camera

__all__ = [
    "LIFT_M",
    "RING_RADIUS_PX",
    "RING_WIDTH_PX",
    "PULL_FACTOR",
    "R2_CLEARANCE",
    "R1_ANGLE_DEG",
    "IMAGE_MARGIN_PX",
    "FALLBACK_NEAR",
    "FALLBACK_ARC_PULL",
    "FALLBACK_GRASP_WIDTHS",
    "FALLBACK_GRASP_MIN_PX",
    "GraspError",
    "GraspRule",
    "Rotation",
    "Construction",
    "GraspPlan",
    "TablePlan",
    "plan_grasp",
    "plan_tip_carry",
    "plan_r1_tighten",
    "path_crossings",
    "turned",
    "swept_rope",
    "sweep_region",
    "end_passage",
    "samples_along",
    "grasp_yaw",
    "table_points",
    "rope_mask",
]

LIFT_M = 0.100
"""The seed's lift: the hand rises 100 mm while it moves to the target (or turns an R1 loop)."""
RING_RADIUS_PX = 36.0
"""The seed's ring radius for the end pull (d)."""
RING_WIDTH_PX = 4.0
"""The seed's ring width for the end pull (d)."""
PULL_FACTOR = 1.2
"""The seed's pull distance for (d): this times the distance from the grasp point to the end point."""
R2_CLEARANCE = 1.2
"""(b): the drag goes this times the other strand's reach along the bisector, plus both rope widths."""
R1_ANGLE_DEG = 180.0
"""(a): half a turn about the vertical at the grasp point adds the crossing that cancels the loop's."""
IMAGE_MARGIN_PX = 5.0
"""Targets are kept at least this far inside the image border."""
TIP_GRASP_PX = 10.0
"""``tip-carry``: the hand takes the rope this far (px, along it) from its end."""
TIP_BEYOND_PX = 20.0
"""``tip-carry``: the tip lands this far (px) beyond the end segment's length from the crossing."""
TIP_MAX_PX = 200.0
"""``tip-carry``: end segments longer than this (px, end to crossing) are pulled the seed's way: a long
segment carried by its tip sweeps across too much of the table."""
TIP_TURNS_DEG = (30.0, 45.0, 60.0, 15.0, 75.0)
"""``tip-carry``: the carry's direction from the crossing, this far (degrees, either side) from the rope's
own way on past the crossing (which the rest of the rope takes), in this order of preference."""
TIP_NORMAL_TURNS_DEG: tuple[float, ...] = ()
"""``tip-carry``: after those, directions straight across the strand passed over (to the side the rope goes on),
turned this far (degrees, either side; 0 is straight across), in this order. Off by default: ``0, 5, ..., 65``
let 61 of 194 ends that pass over in random scenes (tests/grasp_scenes.py, 300 seeds) be carried by the tip
instead of 43, but with the view margin at 20 px as well the loop untangled 3 of the first 8 tangles of 4-6
crossings against 6 (docs/untangling.md, session 11)."""
TIP_BOLD_MIN_PX = 60.0
"""``tip-carry``, bold (:func:`plan_tip_carry`): a direction whose taut landing lies out of the image is still
taken when this much (px from the crossing) of it lies inside; the tip lands there, its segment left slack."""
TIP_SWEEP_CHECK = True
"""``tip-carry``: besides the tip's path, the segment's new line must cross no rope and the region the segment
sweeps (:func:`swept_rope`) must hold none (session 13: a 180 px end whose tip's path was clear swept a whole
loop and made two crossings of one). On 194 ends that pass over in random scenes (``tests/grasp_scenes.py``,
300 seeds) it refuses 3 of the 47 carries; checking the region and line *instead of* the tip's path would
allow 64, some of them over a cluster of crossings the tip's path runs across. False: the tip's path alone."""
TIP_ACROSS_MIN = 0.35
"""``tip-carry``: a direction must lead at least this far across the strand passed over (the sine of its
angle to that strand), so that the tip lands well beyond it."""
FALLBACK_NEAR = False
"""``polyline-fallback`` end pull: True grasps the move's segment :data:`FALLBACK_GRASP_WIDTHS` rope widths (at
least :data:`FALLBACK_GRASP_MIN_PX`) past the crossing along the rope (its middle when it is shorter than twice
that) and pulls :data:`PULL_FACTOR` x the rope's arc length from the end to the grasp point (the straight distance
with :data:`FALLBACK_ARC_PULL` False); False (the default)
takes the first point of the segment at the ring's radius from the crossing and pulls by the seed's straight
distance. Session 26 (docs/untangling.md): on twins of 146 simulated scenes of 3 or more crossings, an end that
passes under pulled both ways from the same state (bench/bench_twin_pulls.py), True left fewer crossings 46
times and more 21 times (mean -0.61 a pull against -0.26); but in the loop itself (oracle, 1-6 crossings; not
paired: other states, other choices) its fallback pulls of ends under averaged -0.33 a pull (43) against -0.67
(48), and 32 of 36 were untangled against 34 (two lost to a penetration: one in such a pull, one in drawing
the rope back into view)."""
FALLBACK_ARC_PULL = True
"""With :data:`FALLBACK_NEAR`: True pulls by the rope's arc length from the end to the grasp, False by the straight
distance, as the default grasp is pulled (the nearer grasp alone). Only read when :data:`FALLBACK_NEAR` is True."""
#: ``polyline-fallback`` end pull (:data:`FALLBACK_NEAR`): the grasp lies this many rope widths past the crossing ...
FALLBACK_GRASP_WIDTHS = 2.5
#: ... and at least this far (px); the simulation's rope is 9.2 px wide in the camera's view: its grasp lies 23 px out
FALLBACK_GRASP_MIN_PX = 20.0
#: R1 by tightening: the grasp lies this far (px) along a leg from the loop's crossing ...
TIGHTEN_GRASP_PX = RING_RADIUS_PX
#: ... and the pull is the loop's arc length plus this much (px)
TIGHTEN_EXTRA_PX = 40.0
#: loops longer than this (px of rope between the two passages) are not pulled tight. No limit by default: in the
#: loop's episodes (session 9) tightening made progress 10 times in 21 with pulls up to 160 px and 4 times in 16
#: with longer ones, but with a 120 px limit whole episodes at 4-6 crossings came out worse (7 of 18, against 11)
TIGHTEN_MAX_LOOP_PX = math.inf

Point = tuple[float, float]


class GraspError(RobotError):
    """A move that cannot be planned on a scene: a creation, a crossing or segment the scene lacks."""


class GraspRule(enum.Enum):
    """Which construction placed the grasp (see the module docstring)."""

    SEED_RING = "seed-ring"
    SEED_BISECTOR = "seed-bisector"
    SEED_HOUGH = "seed-hough"
    POLYLINE_CIRCLE = "polyline-circle"
    R3_MIRROR = "r3-mirror"
    TIP_CARRY = "tip-carry"
    R1_TIGHTEN = "r1-tighten"
    POLYLINE_FALLBACK = "polyline-fallback"


class _MoveLike(Protocol):
    kind: MoveKind
    crossings: tuple[int, ...]
    grasp: Segment
    inverse: bool

    @property
    def end(self) -> tuple[int, str] | None: ...

    @property
    def turn(self) -> Turn | None: ...


@dataclass(frozen=True)
class Rotation:
    """The R1 turn: ``angle_deg`` about the vertical at the grasp point in ``sense`` (seen from the camera).

    ``source`` says where the sense came from: ``"move"`` (the move's turn), ``"crossing-sign"`` (the sign of
    the scene's crossing tangents, for an unsigned diagram). ``seed_sense`` is what the seed's rule gives
    (upper segment's direction at ``seed_angle_deg`` < 90 deg from the crossing-to-centre line: counter-
    clockwise, else clockwise).
    """

    angle_deg: float
    sense: Turn
    source: str
    seed_sense: Turn
    seed_angle_deg: float

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return {
            "angle_deg": self.angle_deg,
            "sense": self.sense.value,
            "source": self.source,
            "seed_sense": self.seed_sense.value,
            "seed_angle_deg": round(self.seed_angle_deg, 3),
        }


@dataclass(frozen=True)
class Construction:
    """The helper geometry behind a plan, for pictures and checks; what a rule does not use is empty.

    ``ring`` (centre x, centre y, radius, width) and ``hits`` (where the ring meets the rope) for (d);
    ``end_point``; ``line`` (two far points of the R2 bisector) and ``segment_hits`` (where it meets the
    first and the second segment, None where it does not); ``circle`` (x, y, r) for R1;
    ``unclipped_target`` where the target was pulled back into the image.
    """

    crossing_centres: tuple[Point, ...] = ()
    ring: tuple[float, float, float, float] | None = None
    hits: tuple[Point, ...] = ()
    end_point: Point | None = None
    line: tuple[Point, Point] | None = None
    segment_hits: tuple[Point | None, Point | None] = (None, None)
    circle: tuple[float, float, float] | None = None
    unclipped_target: Point | None = None


@dataclass(frozen=True)
class GraspPlan:
    """A grasp in image pixels (x right, y down): grasp and target points, lift, yaw, rotation, provenance.

    ``yaw`` is the direction (radians in the image frame, from +x toward +y, in (-pi/2, pi/2]) along which
    the fingers close: across the rope at the grasp point. ``strand`` and ``arc_length`` (px from the
    head) name the rope point grasped; ``segment`` is the move's grasp segment. For R1 the target is the
    grasp point (lift, turn, put down) and ``rotation`` is set.
    """

    kind: MoveKind
    crossings: tuple[int, ...]
    grasp: Point
    target: Point
    lift_m: float
    yaw: float
    strand: int
    arc_length: float
    segment: Segment
    rule: GraspRule
    rotation: Rotation | None = None
    warnings: tuple[str, ...] = ()
    construction: Construction = field(default_factory=Construction, repr=False)

    @property
    def pull_px(self) -> float:
        """The distance from the grasp point to the target, in pixels."""
        return float(math.hypot(self.target[0] - self.grasp[0], self.target[1] - self.grasp[1]))

    def describe(self) -> str:
        """One line for people."""
        s = (
            f"{self.kind.value} on crossing(s) {','.join(map(str, self.crossings))}: grasp rope {self.strand + 1} "
            f"at ({self.grasp[0]:.0f}, {self.grasp[1]:.0f}) [{self.rule.value}]"
        )
        if self.rotation is not None:
            s += f", turn {self.rotation.angle_deg:.0f} deg {self.rotation.sense.value}"
        else:
            s += f", take it to ({self.target[0]:.0f}, {self.target[1]:.0f}) ({self.pull_px:.0f} px)"
        return s + (f"; {len(self.warnings)} warning(s)" if self.warnings else "")

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (the construction is left out)."""
        return {
            "kind": self.kind.value,
            "crossings": list(self.crossings),
            "grasp": [round(v, 3) for v in self.grasp],
            "target": [round(v, 3) for v in self.target],
            "lift_m": self.lift_m,
            "yaw": round(self.yaw, 6),
            "strand": self.strand,
            "arc_length": round(self.arc_length, 3),
            "segment": self.segment.to_json(),
            "rule": self.rule.value,
            "rotation": self.rotation.to_json() if self.rotation is not None else None,
            "warnings": list(self.warnings),
        }

    def to_table(self, camera: Camera | None = None) -> TablePlan:
        """The plan in the table frame (metres, z up) through ``camera`` (``Camera.default()`` if None).

        Points are cast onto the table surface z = 0. The yaw is carried by mapping a short step along it;
        the R1 sense becomes a signed angle about table +z (positive = counter-clockwise seen from above),
        flipped if the camera maps the image as a mirror image.
        """
        if camera is None:
            from robot.camera import Camera

            camera = Camera.default()
        grasp_xy, target_xy, yaw, keeps_sense = table_points(camera, self.grasp, self.target, self.yaw)
        rotation = None
        if self.rotation is not None:
            ccw = self.rotation.sense is Turn.COUNTERCLOCKWISE
            angle = math.radians(self.rotation.angle_deg)
            rotation = angle if ccw == keeps_sense else -angle
        return TablePlan(
            kind=self.kind,
            grasp_xy=grasp_xy,
            target_xy=target_xy,
            yaw=yaw,
            lift_m=self.lift_m,
            rotation=rotation,
            rule=self.rule,
            warnings=self.warnings,
        )


@dataclass(frozen=True)
class TablePlan:
    """A grasp in the table frame (metres, z up) for :mod:`robot.paths`.

    ``yaw`` (radians about +z, in (-pi/2, pi/2]) is the finger-closing direction; ``rotation`` (R1 only)
    is the signed turn about +z at the grasp point (+pi: counter-clockwise seen from above).
    """

    kind: MoveKind
    grasp_xy: Point
    target_xy: Point
    yaw: float
    lift_m: float
    rotation: float | None
    rule: GraspRule
    warnings: tuple[str, ...] = ()


# ---------------------------------------------------------------------------------------------- the mask


def rope_mask(scene: Scene, mask: npt.ArrayLike | None = None) -> np.ndarray:
    """A boolean (H, W) rope mask: ``mask`` if given ((H, W) labels or (H, W, 3) gradient map), else the
    scene's ``maps["mask"]`` or ``maps["gradient"]``, else the ropes rasterised from their polylines and
    widths."""
    return _resolve_mask(scene, mask)


def _resolve_mask(scene: Scene, mask: npt.ArrayLike | None) -> np.ndarray:
    w, h = scene.image_size
    if mask is None:
        if "mask" in scene.maps:
            mask = scene.maps["mask"]
        elif "gradient" in scene.maps:
            mask = scene.maps["gradient"]
    if mask is None:
        out = np.zeros((h, w), np.uint8)
        for rope in scene.ropes:
            pts = np.round(rope.polyline).astype(np.int32).reshape(-1, 1, 2)
            cv2.polylines(out, [pts], False, 1, thickness=max(1, round(rope.width)), lineType=cv2.LINE_8)
        return out.astype(bool)
    m = np.asarray(mask)
    if m.ndim == 3:
        m = rope_pixels(m)
    if m.shape != (h, w):
        raise GraspError(f"rope mask: expected shape {(h, w)} for a {w} x {h} scene, got {m.shape}")
    return m > 0


# ---------------------------------------------------------------------------------------------- planning


def plan_grasp(scene: Scene, move: _MoveLike, *, rope_mask: npt.ArrayLike | None = None) -> GraspPlan:
    """The grasp plan in pixels for ``move`` (a knotcore Move or an AbstractMove) on ``scene``.

    ``rope_mask``: an (H, W) mask or (H, W, 3) gradient map; by default the scene's maps, else the
    ropes rasterised from the polylines. Raises :class:`GraspError` for a creation (inverse) move, or a
    move whose crossings or segment the scene does not have.
    """
    if getattr(move, "inverse", False):
        raise GraspError(f"{move!r}: creation (inverse) moves are not planned by the seed's grasp rules")
    missing = [c for c in move.crossings if c not in scene.crossings]
    if missing:
        raise GraspError(f"{move!r}: the scene has no crossing {missing[0]} (it has {sorted(scene.crossings)})")
    g = move.grasp
    if not 0 <= g.strand < len(scene.ropes):
        raise GraspError(f"{move!r}: grasp strand {g.strand} is not a rope of the scene ({len(scene.ropes)} ropes)")
    n_edges = len(scene.diagram.strands[g.strand].passages) + (0 if scene.diagram.strands[g.strand].closed else 1)
    if not 0 <= g.edge < n_edges:
        raise GraspError(f"{move!r}: rope {g.strand + 1} has edges 0..{n_edges - 1}, not {g.edge}")
    mask = _resolve_mask(scene, rope_mask)
    planner = {MoveKind.END: _plan_end, MoveKind.R2: _plan_r2, MoveKind.R1: _plan_r1, MoveKind.R3: _plan_r3}
    return planner[move.kind](scene, move, mask)


def grasp_yaw(scene: Scene, strand: int, arc_length: float) -> float:
    """The finger-closing direction (radians, image frame, in (-pi/2, pi/2]) for a top-down pinch across
    rope ``strand`` at ``arc_length``: perpendicular to the rope's tangent, averaged over one rope width."""
    rope = scene.ropes[strand]
    half = max(rope.width, 2.0)
    a, b = rope.point_at(arc_length - half), rope.point_at(arc_length + half)
    t = b - a
    if float(np.hypot(*t)) < 1e-9:
        t = rope.tangent_at(arc_length)
    return _wrap_half(math.atan2(float(t[1]), float(t[0])) + math.pi / 2)


# -- (d) end pull -------------------------------------------------------------------------------------


def _plan_end(scene: Scene, move: _MoveLike, mask: np.ndarray) -> GraspPlan:
    if move.end is None:
        raise GraspError(f"{move!r}: an end pull without an end")
    strand, side = move.end
    label = move.crossings[0]
    o = np.array(scene.crossings[label].centre)
    rope = scene.ropes[strand]
    e = rope.polyline[0] if side == "head" else rope.polyline[-1]
    seg = move.grasp
    warnings: list[str] = []
    hits = _ring_hits(mask, o, RING_RADIUS_PX, RING_WIDTH_PX)
    pts, ss = _edge_samples(scene, seg)
    rule = GraspRule.SEED_RING
    g = None
    if len(hits) == 4:
        cand = max(hits, key=lambda h: float(np.hypot(*(np.array(h) - e))))
        k, dist = _nearest(pts, cand)
        if dist <= max(rope.width, 3.0):
            g, s = np.array(cand), float(ss[k])
        else:
            warnings.append(
                f"the seed's grasp (the ring intersection farthest from the end, at ({cand[0]:.0f}, {cand[1]:.0f})) "
                f"is {dist:.0f} px from rope {strand + 1} segment {seg.edge}: placed on that segment instead"
            )
    else:
        warnings.append(
            f"the ring of radius {RING_RADIUS_PX:.0f} px at crossing {label} meets the rope in {len(hits)} "
            "places, not 4: grasp placed from the polyline"
        )
    pull = None
    if g is None:
        rule = GraspRule.POLYLINE_FALLBACK
        if FALLBACK_NEAR:
            reach = max(FALLBACK_GRASP_WIDTHS * rope.width, FALLBACK_GRASP_MIN_PX)
            s = _arc_past_crossing(ss, reach, from_start=(side == "head"), warnings=warnings)
            g = rope.point_at(s)
            if FALLBACK_ARC_PULL:
                pull = PULL_FACTOR * (s if side == "head" else rope.length - s)
        else:
            g, s = _ring_point_on_edge(pts, ss, o, RING_RADIUS_PX, from_start=(side == "head"), warnings=warnings)
    u = g - o
    if float(np.hypot(*u)) < 1e-9:
        u = rope.tangent_at(s) * (1.0 if side == "head" else -1.0)
    u = u / float(np.hypot(*u))
    if pull is None:
        pull = PULL_FACTOR * float(np.hypot(*(g - e)))
    room = _room(scene, g, u)
    if room < pull:
        # out of the image: pulling along the rope's continuation, away from the end, may leave more room
        along = rope.point_at(s + pull if side == "head" else s - pull) - g
        along = along / max(float(np.hypot(*along)), 1e-9)
        if float(np.dot(along, u)) > 0 and _room(scene, g, along) > room + 1.0:
            warnings.append(
                f"a pull away from crossing {label} leaves the image after {room:.0f} of {pull:.0f} px: "
                "pulling along the rope instead"
            )
            u = along
    target, unclipped = _clip(scene, g, g + pull * u, warnings)
    return GraspPlan(
        kind=MoveKind.END,
        crossings=tuple(move.crossings),
        grasp=_pt(g),
        target=_pt(target),
        lift_m=LIFT_M,
        yaw=grasp_yaw(scene, strand, s),
        strand=strand,
        arc_length=s,
        segment=seg,
        rule=rule,
        warnings=tuple(warnings),
        construction=Construction(
            crossing_centres=(_pt(o),),
            ring=(float(o[0]), float(o[1]), RING_RADIUS_PX, RING_WIDTH_PX),
            hits=tuple(hits),
            end_point=_pt(e),
            unclipped_target=unclipped,
        ),
    )


def path_crossings(
    scene: Scene, p: Sequence[float], q: Sequence[float], skip: Sequence[tuple[int, float, float]] = ()
) -> int:
    """How many times the straight path from ``p`` to ``q`` (px) crosses the scene's ropes, not counting the
    arcs in ``skip`` (strand, from, to: arc lengths in px from the head)."""
    path = np.array([p, q], dtype=float)
    if float(np.hypot(*(path[1] - path[0]))) < 1e-9:
        return 0
    lines = [path]
    for k, rope in enumerate(scene.ropes):
        pts = np.asarray(rope.polyline, dtype=float)[:, :2]
        keep = _outside(arc_lengths(pts), k, skip)
        # the kept runs, each its own polyline (a skipped arc must not be bridged)
        cuts = np.flatnonzero(np.diff(keep.astype(np.int8))) + 1
        for run in np.split(np.arange(len(pts)), cuts):
            if keep[run[0]] and len(run) >= 2:
                lines.append(pts[run])
    return sum(1 for a, b, _ in find_intersections(lines) if (a.strand == 0) != (b.strand == 0))


def plan_tip_carry(
    scene: Scene, move: _MoveLike, *, margin: float = IMAGE_MARGIN_PX, bold: bool = False
) -> GraspPlan | None:
    """The ``tip-carry`` end pull (module docstring), or None where it does not apply: the end passes under
    at its crossing, the end segment is longer than :data:`TIP_MAX_PX`, or every direction tried
    (:data:`TIP_TURNS_DEG`, then :data:`TIP_NORMAL_TURNS_DEG`) carries the tip across rope other than the strand
    it passes over (and the end segment itself), across that strand other than once near the crossing, lays the
    segment across rope or sweeps it over rope (:data:`TIP_SWEEP_CHECK`), lands it within two widths of rope, or
    leaves the image (``margin`` px inside it). ``bold`` drops the two checks of what the segment sweeps (its
    length, and the rope in the region it sweeps or across its new line), for a carry that is tried on a twin of
    the scene before it is made (:func:`robot.choice.grasp_variants`)."""
    if move.kind is not MoveKind.END or move.end is None:
        return None
    strand, side = move.end
    label = move.crossings[0]
    rope = scene.ropes[strand]
    crossing = scene.crossings[label]
    own = end_passage(scene, strand, side, label)
    if own is not crossing.over:
        return None
    other = crossing.under
    length = own.arc_length if side == "head" else rope.length - own.arc_length
    if (length > TIP_MAX_PX and not bold) or length <= TIP_GRASP_PX:
        return None
    c = np.array(crossing.centre, dtype=float)
    t = np.array(own.tangent, dtype=float) * (1.0 if side == "head" else -1.0)  # on past the crossing
    n = np.array(other.tangent, dtype=float)
    n = np.array([-n[1], n[0]])  # across the strand passed over
    beyond = float(np.sign(t @ n)) or 1.0
    s_tip = TIP_GRASP_PX if side == "head" else rope.length - TIP_GRASP_PX
    tip = rope.point_at(s_tip)
    w = rope.width
    end_arc = (0.0, own.arc_length + 2 * w) if side == "head" else (own.arc_length - 2 * w, rope.length)
    across = max(3 * w, length)  # the tip passes over the strand within about its segment's length of the crossing
    skip = [(strand, *end_arc), (other.strand, other.arc_length - across, other.arc_length + across)]
    reach = length + TIP_BEYOND_PX
    # the rope's own way on past the crossing, turned; then straight across the strand passed over, turned
    ways = [(t, turn) for turn in TIP_TURNS_DEG] + [(beyond * n, turn) for turn in TIP_NORMAL_TURNS_DEG]
    sweeps = TIP_SWEEP_CHECK and not bold
    for way, turn in ways:
        for sign in (1.0, -1.0) if turn else (1.0,):
            u = turned(way, sign * turn)
            if beyond * float(u @ n) < TIP_ACROSS_MIN:  # not well beyond the strand passed over
                continue
            target = c + reach * u
            if not _inside(scene, target, margin):
                room = _room(scene, c, u, margin) if bold else 0.0
                target = c + room * u  # the bold carry lands short of taut, inside the image
                if room < TIP_BOLD_MIN_PX or not _inside(scene, target, margin):
                    continue
            # over the strand below once, near the crossing, and over nothing else (not around the strand, not
            # in and out of a loop it makes)
            if path_crossings(scene, tip, target, skip[:1]) != 1 or path_crossings(scene, tip, target, skip) > 0:
                continue
            if sweeps and (
                path_crossings(scene, c + 2 * w * u, target, skip[:1]) > 0  # laid across nothing
                or swept_rope(scene, strand, side, label, target) > 0
            ):
                continue
            if _near_rope(scene, target, 2 * w, skip[:1]):
                continue
            return GraspPlan(
                kind=MoveKind.END,
                crossings=tuple(move.crossings),
                grasp=_pt(tip),
                target=_pt(target),
                lift_m=LIFT_M,
                yaw=grasp_yaw(scene, strand, s_tip),
                strand=strand,
                arc_length=s_tip,
                segment=Segment(strand, 0 if side == "head" else len(scene.diagram.strands[strand].passages)),
                rule=GraspRule.TIP_CARRY,
                construction=Construction(crossing_centres=(_pt(c),), end_point=_pt(tip)),
            )
    return None


def sweep_region(scene: Scene, strand: int, side: str, label: int, target: Sequence[float]) -> np.ndarray:
    """The region (a polygon, (k, 2) float32 px) that the end segment of rope ``strand`` (``side``: "head" or
    "tail"; from its end to crossing ``label``) sweeps when its tip is carried to ``target``: the segment as it
    lies from the crossing to the end, the tip's path, and the straight segment laid back to the crossing."""
    own = end_passage(scene, strand, side, label)
    pts, ss = samples_along(scene.ropes[strand], 2.0)
    seg = pts[ss <= own.arc_length][::-1] if side == "head" else pts[ss >= own.arc_length]
    c = np.asarray(scene.crossings[label].centre, dtype=float)
    return np.vstack([c[None], seg, np.asarray(target, dtype=float)[None]]).astype(np.float32)


def swept_rope(scene: Scene, strand: int, side: str, label: int, target: Sequence[float]) -> int:
    """How much rope (px, sampled every 2 px) lies more than a rope width inside the region that the end segment
    of rope ``strand`` (``side``: "head" or "tail"; from its end to crossing ``label``) sweeps when its tip is
    carried to ``target`` (:func:`sweep_region`). The segment drags over the table, so rope in that region is pushed
    along or laid over. Not counted: the segment itself, and the strand it passes over from the crossing for as
    long as it runs on in the region (the segment slides over it there: that is the crossing being undone)."""
    rope = scene.ropes[strand]
    crossing = scene.crossings[label]
    own = end_passage(scene, strand, side, label)
    other = crossing.under if own is crossing.over else crossing.over
    w = rope.width
    pts, ss = samples_along(rope, 2.0)
    polygon = sweep_region(scene, strand, side, label, target)
    total = 0
    for k, r in enumerate(scene.ropes):
        p, s = (pts, ss) if k == strand else samples_along(r, 2.0)
        depth = np.array([cv2.pointPolygonTest(polygon, (float(x), float(y)), True) for x, y in p])
        inside = depth > w
        if k == strand:  # the segment itself, and the rope within two widths of its passage
            inside &= (s > own.arc_length + 2 * w) if side == "head" else (s < own.arc_length - 2 * w)
        if k == other.strand:  # the strand passed over, from the crossing while it runs on in the region
            i0 = int(np.argmin(np.abs(s - other.arc_length)))
            for step in (1, -1):
                i = i0
                while 0 <= i < len(p) and depth[i] > -w:
                    inside[i] = False
                    i += step
        total += int(np.count_nonzero(inside))
    return 2 * total


def plan_r1_tighten(scene: Scene, move: _MoveLike) -> list[GraspPlan]:
    """R1 by tightening (rule ``r1-tighten``): for each leg of the loop, head side first, that runs on
    :data:`TIGHTEN_GRASP_PX` past the loop's crossing, grasp it there and pull it straight away from the
    crossing by the loop's arc length plus :data:`TIGHTEN_EXTRA_PX`. The loop is drawn into the pulled leg
    and shrinks until it turns over (the rope carries no torsion); the table's friction holds the other leg.
    Empty for a move that is not an R1 removal, or when neither leg is long enough; raises GraspError for a loop
    longer than :data:`TIGHTEN_MAX_LOOP_PX`."""
    if move.kind is not MoveKind.R1 or move.inverse:
        return []
    label = move.crossings[0]
    crossing = scene.crossings[label]
    if crossing.over.strand != crossing.under.strand:
        return []
    strand = crossing.over.strand
    rope = scene.ropes[strand]
    a, b = sorted((crossing.over.arc_length, crossing.under.arc_length))
    if b - a > TIGHTEN_MAX_LOOP_PX:
        raise GraspError(
            f"R1 on crossing {label}: the loop is {b - a:.0f} px long, too long to pull tight "
            f"(TIGHTEN_MAX_LOOP_PX = {TIGHTEN_MAX_LOOP_PX:.0f})"
        )
    c = np.array(crossing.centre, dtype=float)
    pull = (b - a) + TIGHTEN_EXTRA_PX
    plans = []
    for s_grasp in (a - TIGHTEN_GRASP_PX, b + TIGHTEN_GRASP_PX):
        if not 0.0 <= s_grasp <= rope.length:
            continue
        g = np.asarray(rope.point_at(s_grasp), dtype=float)[:2]
        u = g - c
        if float(np.hypot(*u)) < 1e-6:
            continue
        u = u / float(np.hypot(*u))
        plans.append(
            GraspPlan(
                kind=MoveKind.R1,
                crossings=(label,),
                grasp=_pt(g),
                target=_pt(g + pull * u),
                lift_m=LIFT_M,
                yaw=grasp_yaw(scene, strand, s_grasp),
                strand=strand,
                arc_length=float(s_grasp),
                segment=move.grasp,
                rule=GraspRule.R1_TIGHTEN,
                construction=Construction(crossing_centres=(_pt(c),)),
            )
        )
    return plans


def end_passage(scene: Scene, strand: int, side: str, label: int) -> Any:
    """Rope ``strand``'s passage through crossing ``label`` nearest its end ``side`` ("head" or "tail")."""
    rope = scene.ropes[strand]
    crossing = scene.crossings[label]
    mine = [p for p in (crossing.over, crossing.under) if p.strand == strand]
    if not mine:
        raise GraspError(f"crossing {label} is not on rope {strand + 1}")
    return min(mine, key=lambda p: p.arc_length if side == "head" else rope.length - p.arc_length)


def samples_along(rope: Any, step: float) -> tuple[np.ndarray, np.ndarray]:
    """Points (k, 2) every ``step`` px along a scene rope (a :class:`~perception.scene.RopeGeometry`) from its
    head, and their arc lengths."""
    p = np.asarray(rope.polyline, dtype=float)[:, :2]
    cum = arc_lengths(p)
    ss = np.arange(0.0, float(cum[-1]), step)
    return np.column_stack([np.interp(ss, cum, p[:, 0]), np.interp(ss, cum, p[:, 1])]), ss


def _outside(ss: np.ndarray, strand: int, skip: Sequence[tuple[int, float, float]]) -> np.ndarray:
    """Which of the arc lengths ``ss`` along rope ``strand`` lie outside every arc in ``skip`` of that rope."""
    keep = np.ones(len(ss), dtype=bool)
    for k, lo, hi in skip:
        if k == strand:
            keep &= (ss < lo) | (ss > hi)
    return keep


def _near_rope(scene: Scene, point: np.ndarray, radius: float, skip: Sequence[tuple[int, float, float]]) -> bool:
    """Whether any rope, less the arcs in ``skip`` (as :func:`path_crossings`), passes within ``radius`` px of
    ``point`` (the rope sampled every 2 px)."""
    for k, rope in enumerate(scene.ropes):
        pts, ss = samples_along(rope, 2.0)
        ok = _outside(ss, k, skip)
        if ok.any() and float(np.min(np.hypot(*(pts[ok] - point).T))) < radius:
            return True
    return False


def _ring_hits(mask: np.ndarray, centre: np.ndarray, radius: float, width: float) -> list[Point]:
    """Where the ring meets the mask: one point on the ring circle per connected piece of mask on the ring."""
    h, w = mask.shape
    r_out = radius + width / 2
    x0, y0 = max(0, int(centre[0] - r_out) - 1), max(0, int(centre[1] - r_out) - 1)
    x1, y1 = min(w, int(centre[0] + r_out) + 2), min(h, int(centre[1] + r_out) + 2)
    if x0 >= x1 or y0 >= y1:
        return []
    yy, xx = np.mgrid[y0:y1, x0:x1]
    d = np.hypot(xx - centre[0], yy - centre[1])
    ring = (np.abs(d - radius) <= width / 2) & mask[y0:y1, x0:x1]
    n, labels, stats, centroids = cv2.connectedComponentsWithStats(ring.astype(np.uint8), connectivity=8)
    out = []
    for k in range(1, n):
        if stats[k, cv2.CC_STAT_AREA] < 3:
            continue
        v = centroids[k] + (x0, y0) - centre
        v = v / max(float(np.hypot(*v)), 1e-9) * radius
        out.append(_pt(centre + v))
    return out


def _arc_past_crossing(ss: np.ndarray, reach: float, *, from_start: bool, warnings: list[str]) -> float:
    """The arc length ``reach`` px along an edge (arc lengths ``ss``) from its crossing end (its start with
    ``from_start``, else its end); the edge's middle when it is shorter than twice that."""
    a, b = (float(ss[0]), float(ss[-1])) if from_start else (float(ss[-1]), float(ss[0]))
    length = abs(b - a)
    if length >= 2 * reach:
        return a + reach * (1.0 if b > a else -1.0)
    warnings.append(
        f"the segment beyond the crossing is {length:.0f} px long, under twice {reach:.0f}: grasping its middle"
    )
    return 0.5 * (a + b)


def _ring_point_on_edge(
    pts: np.ndarray, ss: np.ndarray, o: np.ndarray, radius: float, *, from_start: bool, warnings: list[str]
) -> tuple[np.ndarray, float]:
    """The first point of the edge, walking away from the crossing, at ``radius`` from it; the edge's middle
    when the edge never gets that far."""
    order = range(len(pts)) if from_start else range(len(pts) - 1, -1, -1)
    d = np.hypot(pts[:, 0] - o[0], pts[:, 1] - o[1])
    for k in order:
        if d[k] >= radius:
            return pts[k].copy(), float(ss[k])
    k = len(pts) // 2
    warnings.append(f"the segment beyond the crossing stays within {radius:.0f} px of it: grasping its middle")
    return pts[k].copy(), float(ss[k])


# -- (b) R2 -------------------------------------------------------------------------------------------


def _plan_r2(scene: Scene, move: _MoveLike, mask: np.ndarray) -> GraspPlan:
    c1, c2 = move.crossings[:2]
    p1, p2 = np.array(scene.crossings[c1].centre), np.array(scene.crossings[c2].centre)
    chord = p2 - p1
    if float(np.hypot(*chord)) < 1e-9:
        raise GraspError(f"R2 on crossings {c1},{c2}: the two crossing centres coincide")
    m = 0.5 * (p1 + p2)
    n = np.array([-chord[1], chord[0]]) / float(np.hypot(*chord))
    seg = move.grasp
    other = _other_r2_edge(scene, c1, c2, seg, m)
    warnings: list[str] = []
    w_g, w_o = scene.ropes[seg.strand].width, scene.ropes[other.strand].width
    g_pts, g_ss = _edge_samples(scene, seg)
    o_pts, o_ss = _edge_samples(scene, other)
    ts = _line_hits(mask, m, n)
    rule = GraspRule.SEED_BISECTOR

    def pick(pts: np.ndarray, ss: np.ndarray, width: float, name: str) -> tuple[np.ndarray, float]:
        nonlocal rule
        best = None
        for t in sorted(ts, key=abs):
            p = m + t * n
            k, dist = _nearest(pts, p)
            if dist <= max(width, 3.0):
                best = (p, float(ss[k]))
                break
        if best is None:
            rule = GraspRule.POLYLINE_FALLBACK
            warnings.append(f"the perpendicular bisector meets no rope pixels of the {name} segment: used its polyline")
            best = _line_polyline(pts, ss, m, n)
        return best

    g, s = pick(g_pts, g_ss, w_g, "grasped")
    h, _ = pick(o_pts, o_ss, w_o, "other")
    side = float(np.dot(h - g, n))
    u = n if side >= 0 else -n
    if abs(side) < 1e-9:
        u = n if float(np.dot(m - g, n)) >= 0 else -n
    reach = float(np.max((o_pts - g) @ u))
    dist = R2_CLEARANCE * max(reach, 0.0) + w_g + w_o
    target, unclipped = _clip(scene, g, g + dist * u, warnings)
    first_second = (h, g) if seg.which is Which.SECOND else (g, h)
    big = float(sum(scene.image_size))
    return GraspPlan(
        kind=MoveKind.R2,
        crossings=(c1, c2),
        grasp=_pt(g),
        target=_pt(target),
        lift_m=LIFT_M,
        yaw=grasp_yaw(scene, seg.strand, s),
        strand=seg.strand,
        arc_length=s,
        segment=seg,
        rule=rule,
        warnings=tuple(warnings),
        construction=Construction(
            crossing_centres=(_pt(p1), _pt(p2)),
            line=(_pt(m - big * n), _pt(m + big * n)),
            segment_hits=(_pt(first_second[0]), _pt(first_second[1])),
            unclipped_target=unclipped,
        ),
    )


def _other_r2_edge(scene: Scene, c1: int, c2: int, seg: Segment, near: np.ndarray) -> Segment:
    """The bigon's other edge: between the passages of ``c1`` and ``c2`` that ``seg`` does not use."""
    d = scene.diagram
    used = set(_edge_passages(scene, seg))
    rest = [p for c in (c1, c2) for p in d.positions(c) if p not in used]
    if len(rest) != 2 or rest[0][0] != rest[1][0]:
        raise GraspError(f"R2 on crossings {c1},{c2}: segment {seg} is not one edge of the bigon")
    s = rest[0][0]
    st = d.strands[s]
    n = len(st.passages)
    i, j = sorted((rest[0][1], rest[1][1]))
    cands = []
    if j == i + 1:
        cands.append(Segment(s, j))
    if st.closed and i == 0 and j == n - 1:
        cands.append(Segment(s, 0))
    if not cands:
        raise GraspError(f"R2 on crossings {c1},{c2}: the other passages (rope {s + 1}, {i} and {j}) are not adjacent")
    return min(cands, key=lambda e: _nearest(_edge_samples(scene, e)[0], near)[1])


def _line_hits(mask: np.ndarray, m: np.ndarray, n: np.ndarray, step: float = 0.5) -> list[float]:
    """Parameters t of the middles of the mask runs along the line m + t n (inside the image)."""
    h, w = mask.shape
    big = float(w + h)
    t = np.arange(-big, big, step)
    x, y = np.rint(m[0] + t * n[0]).astype(int), np.rint(m[1] + t * n[1]).astype(int)
    inside = (x >= 0) & (x < w) & (y >= 0) & (y < h)
    on = np.zeros(len(t), bool)
    on[inside] = mask[y[inside], x[inside]]
    edges = np.flatnonzero(np.diff(np.concatenate([[0], on.astype(np.int8), [0]])))
    return [float(0.5 * (t[a] + t[b - 1])) for a, b in zip(edges[::2], edges[1::2])]


def _line_polyline(pts: np.ndarray, ss: np.ndarray, m: np.ndarray, n: np.ndarray) -> tuple[np.ndarray, float]:
    """Where the line through ``m`` along ``n`` crosses the sampled curve nearest ``m``; else the curve's middle."""
    side = (pts - m) @ np.array([n[1], -n[0]])
    flips = np.flatnonzero(np.sign(side[:-1]) != np.sign(side[1:]))
    if len(flips) == 0:
        k = len(pts) // 2
        return pts[k].copy(), float(ss[k])
    best = min(flips, key=lambda k: abs(float((pts[k] - m) @ n)))
    a, b = side[best], side[best + 1]
    f = a / (a - b) if a != b else 0.0
    return pts[best] + f * (pts[best + 1] - pts[best]), float(ss[best] + f * (ss[best + 1] - ss[best]))


# -- (a) R1 -------------------------------------------------------------------------------------------


def _plan_r1(scene: Scene, move: _MoveLike, mask: np.ndarray) -> GraspPlan:
    label = move.crossings[0]
    c = scene.crossings[label]
    o = np.array(c.centre)
    seg = move.grasp
    rope = scene.ropes[seg.strand]
    pts, ss = _edge_samples(scene, seg)
    warnings: list[str] = []
    rule = GraspRule.SEED_HOUGH
    circle = _hough_circle(mask, pts, rope.width)
    if circle is None:
        rule = GraspRule.POLYLINE_CIRCLE
        warnings.append("HoughCircles found no circle for the loop: least-squares circle on its polyline")
        circle = _lsq_circle(pts)
    q, r = np.array(circle[:2]), float(circle[2])
    v = q - o
    polygon = np.round(pts).astype(np.float32).reshape(-1, 1, 2)
    inside = cv2.pointPolygonTest(polygon, (float(q[0]), float(q[1])), False) >= 0
    if float(np.hypot(*v)) < 1.0 or not inside:
        rule = GraspRule.POLYLINE_FALLBACK
        why = "at the crossing" if inside else "outside the loop"
        warnings.append(f"the circle's centre is {why}: grasping the loop point farthest from the crossing")
        k = int(np.argmax(np.hypot(pts[:, 0] - o[0], pts[:, 1] - o[1])))
        g, s = pts[k].copy(), float(ss[k])
        v = g - o
    else:
        u = v / float(np.hypot(*v))
        on_circle = q + r * u
        g, s = _ray_exit(pts, ss, o, u)
        off = float(np.hypot(*(g - on_circle)))
        if off > rope.width:
            warnings.append(
                f"the circle's far point is {off:.0f} px from where the ray leaves the loop: grasping the rope there"
            )
    # the seed's sense: a line fitted to the upper segment at the crossing, against the crossing-centre line
    over_rope = scene.ropes[c.over.strand]
    window = np.linspace(c.over.arc_length - RING_RADIUS_PX / 2, c.over.arc_length + RING_RADIUS_PX / 2, 19)
    near = np.array([over_rope.point_at(t) for t in window], dtype=np.float32)
    vx, vy, _, _ = cv2.fitLine(near, cv2.DIST_L2, 0, 0.01, 0.01).ravel()
    up = np.array([vx, vy], dtype=float)
    if float(np.dot(up, c.over.tangent)) < 0:
        up = -up
    cosang = float(np.dot(up, v) / (np.hypot(*up) * np.hypot(*v)))
    seed_angle = math.degrees(math.acos(max(-1.0, min(1.0, cosang))))
    seed_sense = Turn.COUNTERCLOCKWISE if seed_angle < 90 else Turn.CLOCKWISE
    if move.turn is not None:
        sense, source = move.turn, "move"
    else:
        positive = sign_from_tangents(c.over.tangent, c.under.tangent) > 0
        sense, source = (Turn.COUNTERCLOCKWISE if positive else Turn.CLOCKWISE), "crossing-sign"
    if seed_sense is not sense:
        warnings.append(
            f"the seed's rule (upper segment at {seed_angle:.0f} deg to the crossing-centre line) turns "
            f"{seed_sense.value}, the {source} says {sense.value}: using {sense.value}"
        )
    return GraspPlan(
        kind=MoveKind.R1,
        crossings=(label,),
        grasp=_pt(g),
        target=_pt(g),
        lift_m=LIFT_M,
        yaw=grasp_yaw(scene, seg.strand, s),
        strand=seg.strand,
        arc_length=s,
        segment=seg,
        rule=rule,
        rotation=Rotation(R1_ANGLE_DEG, sense, source, seed_sense, seed_angle),
        warnings=tuple(warnings),
        construction=Construction(crossing_centres=(_pt(o),), circle=(float(q[0]), float(q[1]), r)),
    )


def _hough_circle(mask: np.ndarray, loop: np.ndarray, width: float) -> tuple[float, float, float] | None:
    """cv2.HoughCircles on the rope pixels within 1.5 widths of the loop's polyline (the loop cut off at its
    crossing); of the circles found, the one centred inside the loop that most loop points lie on, or None."""
    h, w = mask.shape
    pad = int(2 * width + 10)
    x0, y0 = max(0, int(loop[:, 0].min()) - pad), max(0, int(loop[:, 1].min()) - pad)
    x1, y1 = min(w, int(loop[:, 0].max()) + pad + 1), min(h, int(loop[:, 1].max()) + pad + 1)
    extent = float(max(np.ptp(loop[:, 0]), np.ptp(loop[:, 1])))
    if extent < 6 or x1 - x0 < 8 or y1 - y0 < 8:
        return None
    corridor = np.zeros((y1 - y0, x1 - x0), np.uint8)
    poly = np.round(loop - (x0, y0)).astype(np.int32).reshape(-1, 1, 2)
    cv2.polylines(corridor, [poly], False, 1, thickness=max(3, round(3 * width)))
    roi = (mask[y0:y1, x0:x1] & corridor.astype(bool)).astype(np.uint8) * 255
    roi = cv2.GaussianBlur(roi, (5, 5), 0)
    lo, hi = max(3, int(extent / 6)), max(4, int(extent * 0.75))
    found = cv2.HoughCircles(
        roi, cv2.HOUGH_GRADIENT_ALT, dp=1.5, minDist=2.0, param1=300, param2=0.5, minRadius=lo, maxRadius=hi
    )
    if found is None:
        found = cv2.HoughCircles(
            roi,
            cv2.HOUGH_GRADIENT,
            dp=1,
            minDist=max(4.0, extent / 4),
            param1=100,
            param2=12,
            minRadius=lo,
            maxRadius=hi,
        )
    if found is None:
        return None
    polygon = np.round(loop).astype(np.int32).reshape(-1, 1, 2)
    best, best_score = None, 0.0
    for cx, cy, r in found[0][:10]:
        cx, cy = float(cx) + x0, float(cy) + y0
        if cv2.pointPolygonTest(polygon, (cx, cy), False) < 0:
            continue
        d = np.hypot(loop[:, 0] - cx, loop[:, 1] - cy)
        score = float(np.mean(np.abs(d - r) <= width))
        if score > best_score:
            best, best_score = (cx, cy, float(r)), score
    return best


def _ray_exit(pts: np.ndarray, ss: np.ndarray, o: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, float]:
    """Where the ray from ``o`` along ``u`` last crosses the sampled curve (the loop's far side); the curve
    point nearest the ray ahead of ``o`` when it does not cross."""
    rel = pts - o
    along, side = rel @ u, rel @ np.array([-u[1], u[0]])
    flips = [k for k in np.flatnonzero(np.sign(side[:-1]) != np.sign(side[1:])) if along[k] > 0]
    if flips:
        k = max(flips, key=lambda k: along[k])
        a, b = side[k], side[k + 1]
        f = a / (a - b) if a != b else 0.0
        return pts[k] + f * (pts[k + 1] - pts[k]), float(ss[k] + f * (ss[k + 1] - ss[k]))
    ahead = np.where(along > 0, np.abs(side), np.inf)
    k = int(np.argmin(ahead))
    return pts[k].copy(), float(ss[k])


def _lsq_circle(pts: np.ndarray) -> tuple[float, float, float]:
    """The algebraic (Kasa) least-squares circle through points (n, 2)."""
    x, y = pts[:, 0], pts[:, 1]
    a = np.column_stack([x, y, np.ones_like(x)])
    b = x * x + y * y
    (p, q, k), *_ = np.linalg.lstsq(a, b, rcond=None)
    cx, cy = p / 2, q / 2
    return float(cx), float(cy), float(math.sqrt(max(k + cx * cx + cy * cy, 0.0)))


# -- (c) R3 -------------------------------------------------------------------------------------------


def _plan_r3(scene: Scene, move: _MoveLike, mask: np.ndarray) -> GraspPlan:
    seg = move.grasp
    ends = {scene.diagram.strands[s].passages[i].label for s, i in _edge_passages(scene, seg)}
    opposite = [c for c in move.crossings if c not in ends]
    if len(opposite) != 1:
        raise GraspError(f"R3 on crossings {move.crossings}: segment {seg} is not an edge of the triangle")
    p = np.array(scene.crossings[opposite[0]].centre)
    pts, ss = _edge_samples(scene, seg)
    k = len(pts) // 2
    g, s = pts[k].copy(), float(ss[k])
    v = p - g
    widths = sum(scene.ropes[x].width for x in {seg.strand, scene.crossings[opposite[0]].over.strand})
    dist = max(float(np.hypot(*v)), widths)
    u = v / max(float(np.hypot(*v)), 1e-9)
    warnings: list[str] = []
    target, unclipped = _clip(scene, g, p + dist * u, warnings)
    return GraspPlan(
        kind=MoveKind.R3,
        crossings=tuple(move.crossings),
        grasp=_pt(g),
        target=_pt(target),
        lift_m=LIFT_M,
        yaw=grasp_yaw(scene, seg.strand, s),
        strand=seg.strand,
        arc_length=s,
        segment=seg,
        rule=GraspRule.R3_MIRROR,
        warnings=tuple(warnings),
        construction=Construction(
            crossing_centres=tuple(_pt(np.array(scene.crossings[c].centre)) for c in move.crossings),
            unclipped_target=unclipped,
        ),
    )


# -- polylines ----------------------------------------------------------------------------------------


def _passage_arc(scene: Scene, strand: int, index: int) -> float:
    p = scene.diagram.strands[strand].passages[index]
    c = scene.crossings[p.label]
    return (c.over if p.over else c.under).arc_length


def _edge_passages(scene: Scene, seg: Segment) -> list[tuple[int, int]]:
    """The positions (strand, index) of the passages at the ends of an edge (one or two)."""
    st = scene.diagram.strands[seg.strand]
    n = len(st.passages)
    if st.closed:
        return [(seg.strand, (seg.edge - 1) % n), (seg.strand, seg.edge % n)]
    return [(seg.strand, i) for i in (seg.edge - 1, seg.edge) if 0 <= i < n]


def _edge_span(scene: Scene, seg: Segment) -> tuple[float, float]:
    """Arc lengths (px) of the start and end of an edge; the end may exceed the length on a closed strand."""
    st = scene.diagram.strands[seg.strand]
    n = len(st.passages)
    length = scene.ropes[seg.strand].length
    if st.closed:
        if n == 0:
            return 0.0, length
        a = _passage_arc(scene, seg.strand, (seg.edge - 1) % n)
        b = _passage_arc(scene, seg.strand, seg.edge % n)
        return a, (b if b > a else b + length)
    a = _passage_arc(scene, seg.strand, seg.edge - 1) if seg.edge > 0 else 0.0
    b = _passage_arc(scene, seg.strand, seg.edge) if seg.edge < n else length
    return a, b


def _edge_samples(scene: Scene, seg: Segment, step: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Points (k, 2) about every ``step`` px along an edge, and their arc lengths (modulo the length)."""
    a, b = _edge_span(scene, seg)
    if b < a:
        raise GraspError(f"rope {seg.strand + 1} segment {seg.edge}: its passages are out of order along the polyline")
    rope = scene.ropes[seg.strand]
    length = rope.length
    ss = np.linspace(a, b, max(3, int((b - a) / step) + 1))
    if scene.diagram.strands[seg.strand].closed and length > 0:
        ss = np.mod(ss, length)
    p = rope.polyline
    cum = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
    pts = np.column_stack([np.interp(ss, cum, p[:, 0]), np.interp(ss, cum, p[:, 1])])
    return pts, ss


def _nearest(pts: np.ndarray, p: Sequence[float] | np.ndarray) -> tuple[int, float]:
    d = np.hypot(pts[:, 0] - p[0], pts[:, 1] - p[1])
    k = int(np.argmin(d))
    return k, float(d[k])


def _clip(scene: Scene, g: np.ndarray, target: np.ndarray, warnings: list[str]) -> tuple[np.ndarray, Point | None]:
    """The target pulled back along grasp -> target to ``IMAGE_MARGIN_PX`` inside the image, if it is outside."""
    w, h = scene.image_size
    lo = np.array([IMAGE_MARGIN_PX, IMAGE_MARGIN_PX])
    hi = np.array([w - 1 - IMAGE_MARGIN_PX, h - 1 - IMAGE_MARGIN_PX])
    if np.all(target >= lo) and np.all(target <= hi):
        return target, None
    d = target - g
    f = 1.0
    for k in range(2):
        if d[k] > 0 and target[k] > hi[k]:
            f = min(f, (hi[k] - g[k]) / d[k])
        elif d[k] < 0 and target[k] < lo[k]:
            f = min(f, (lo[k] - g[k]) / d[k])
    f = max(f, 0.0)
    clipped = g + f * d
    warnings.append(
        f"target ({target[0]:.0f}, {target[1]:.0f}) is outside the {w} x {h} image: pull shortened from "
        f"{float(np.hypot(*d)):.0f} to {f * float(np.hypot(*d)):.0f} px"
    )
    return clipped, _pt(target)


def _inside(scene: Scene, p: np.ndarray, margin: float = IMAGE_MARGIN_PX) -> bool:
    """Whether the point ``p`` (px) lies at least ``margin`` px inside the image."""
    w, h = scene.image_size
    return bool(margin <= p[0] <= w - 1 - margin and margin <= p[1] <= h - 1 - margin)


def _room(scene: Scene, g: np.ndarray, u: np.ndarray, margin: float = IMAGE_MARGIN_PX) -> float:
    """How far (px) one can go from ``g`` along unit ``u`` and stay ``margin`` px inside the image."""
    w, h = scene.image_size
    lo, hi = (margin, margin), (w - 1 - margin, h - 1 - margin)
    t = math.inf
    for k in range(2):
        if u[k] > 1e-12:
            t = min(t, (hi[k] - g[k]) / u[k])
        elif u[k] < -1e-12:
            t = min(t, (lo[k] - g[k]) / u[k])
    return max(t, 0.0)


def turned(v: Sequence[float] | np.ndarray, degrees: float) -> np.ndarray:
    """The vector ``v`` (px, image frame) turned by ``degrees``: the ways a carry tries to either side of one."""
    a = math.radians(degrees)
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]]) @ np.asarray(v, dtype=float)


def _pt(p: Sequence[float] | np.ndarray) -> Point:
    return (round(float(p[0]), 3), round(float(p[1]), 3))


def table_points(camera: Camera, grasp: Point, target: Point, yaw: float) -> tuple[Point, Point, float, bool]:
    """An image-space grasp (points in pixels, finger direction ``yaw`` in the image frame) on the table surface
    z = 0 through ``camera``: grasp and target (m), the table-frame yaw in (-pi/2, pi/2] (a short step along the
    image yaw, mapped), and whether the camera keeps the sense of a turn (pixels are a mirror image of the
    diagram plane, y down, so a camera that looks down has a negative determinant)."""
    g = np.asarray(grasp, dtype=float)
    step = np.array([math.cos(yaw), math.sin(yaw)])
    px = np.array([g, target, g + 5.0 * step, g + (1.0, 0.0), g + (0.0, 1.0)])
    pts = np.asarray(camera.table_from_pixel(px, z=0.0), dtype=float)[:, :2]
    d = pts[2] - pts[0]
    jac = np.column_stack([pts[3] - pts[0], pts[4] - pts[0]])
    return (
        (float(pts[0, 0]), float(pts[0, 1])),
        (float(pts[1, 0]), float(pts[1, 1])),
        _wrap_half(math.atan2(d[1], d[0])),
        float(np.linalg.det(jac)) < 0,
    )


def _wrap_half(a: float) -> float:
    """An undirected angle wrapped into (-pi/2, pi/2]."""
    a = math.fmod(a, math.pi)
    if a > math.pi / 2:
        a -= math.pi
    elif a <= -math.pi / 2:
        a += math.pi
    return a
