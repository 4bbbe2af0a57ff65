"""Seeded random tangles in the simulated world, and the ground-truth diagram of the ropes.

A tangle is planned in the table plane and then made physically:

1. Each rope's centreline is a smooth random walk: its curvature is a random process (correlation length
   0.2 m, bounded by a least radius of 3 cm); when it heads out of its region it turns toward a random
   point of the region, so it cuts across as a thrown rope does. Free ends (``ends="free"``): the region is
   a random part of the camera's view (at least 0.25 m a side, 5 cm in from the image border, 3 cm for two
   ropes or more than 6 crossings; the smaller, the denser the tangle), and the walk is cut to the length at which the
   ropes have exactly the requested crossings (crossings only appear as a walk grows, so the cut is found
   from the crossings of the whole walk), with the end at least 4 diameters past its last crossing and 2
   short of the next. Out-of-view ends (``ends="out_of_view"``, the seed's two-rope scenes): each rope
   starts 6 cm beyond one image border, wanders in the view, and is closed, at growing lengths of the
   wandering part, by a tail steered to a point 6 cm beyond a border, until the crossings are right; every
   crossing must lie in the view. With two ropes, the first gets a random share of the crossings and at
   least one crossing is mutual; few second ropes fit a given first one (it must bring the count to the
   number asked for, cross the first, and pass step 2), so up to 10 are drawn for each first rope. Rope
   lengths lie in ``length_range`` (0.8 to 1.6 m). With ``reach="arm"``
   (the default) the region is also cut to the arm's top-down reach (:mod:`robot.sim.reach`, 1.5 cm in from
   its border): free-end ropes lie wholly in it, out-of-view ropes wander in it, and every crossing has 60
   px of room in reach around it, so that grasps and targets near a crossing can be reached.
2. The walk is refused when it is hard to make: a crossing at less than 20 degrees, two crossings
   closer than 3 diameters (1.5 for more than 6 crossings; tighter bigons slide apart while settling), a
   crossing within 4 diameters of an end, or two stretches of rope closer than 1.1 diameters more than 2
   diameters from any crossing.
3. Heights: per crossing a random choice of which passage goes over, kept consistent: the over passage
   is lifted by one diameter (flat for 1.2 diameters either side of the crossing, then a cosine ramp of
   2 diameters), and the choices are drawn again when a crossing's over passage would not end up at
   least 0.6 diameters above its under passage (which another crossing's ramp may have lifted).
4. The curves are cut into the ropes' links and checked again (the crossings, and every over passage at
   least 0.85 diameters above its under passage at the crossing). The ropes are spawned along them
   2 mm above their resting height, with the flat curve as their rest shape, dropped and settled;
   the ground truth is read back (:func:`ground_truth`), and again after 1 s more (a rope still creeping
   shows there). If settling changed the diagram, the ropes are
   removed and a new plan is drawn (at most ``attempts`` times, then :class:`TangleError`). Each plan is
   drawn in at most :data:`PLAN_TRIES` tries of steps 1-3.

Everything random comes from ``numpy.random.default_rng(seed)``, and pybullet is deterministic, so the
same seed in a fresh :class:`~robot.sim.world.World` gives the same tangle.

Ground truth (:func:`ground_truth`): each rope's joint points, projected by the world's camera, in the
diagram frame of :mod:`knotcore.curve`: x = image u, y = -image v (pixels), z = height above the table
(metres), so the diagram reads as the camera image and its arc lengths are (almost exactly) in pixels.
An end is ``free`` when it projects into the image, ``out_of_view`` otherwise. Crossings outside the
image are included too (a tangle never has any).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from knotcore.curve import CurveDiagram, from_curves
from knotcore.diagram import End
from knotcore.errors import GeometryError
from robot.camera import Camera
from robot.sim.rope import RopeSpec, resample
from robot.sim.world import SimulationError, World

__all__ = [
    "Plan",
    "Tangle",
    "TangleError",
    "make_tangle",
    "plan_tangle",
    "ground_truth",
    "diagram_of",
    "view_box",
    "reach_region",
    "kink_centreline",
]

_DS = 0.005  # walk step (m)
_CORRELATION = 0.2  # correlation length of the curvature (m)
_R_MIN = 0.03  # least radius of curvature (m)
_MARGIN = 0.05  # free ends: the rope stays this far inside the view (m; a carried rope drags 1-3 cm)
_MARGIN_DENSE = 0.03  # ... for more than 6 crossings (which need the room)
_OUTSIDE = 0.06  # out-of-view ends lie this far beyond the image border (m)
_DROP = 0.002  # spawn height above rest (m)
_MIN_ANGLE = math.radians(20.0)
_MIN_SEPARATION = 3.0  # crossings at least this many diameters apart (closer bigons slide apart on settling)
_MIN_SEPARATION_DENSE = 1.5  # ... for more than 6 crossings (3 diameters makes those too rare to plan)
_REACH_MARGIN = 0.015  # reach="arm": the rope stays this far (m) inside the arm's top-down reach
_CROSSING_ROOM_PX = 60.0  # reach="arm": the neighbourhood of each crossing (px) lies in the arm's reach
_PARTNER_TRIES = 10  # two ropes: second ropes drawn for each first rope (few fit: 1-6 crossings failed in 3000 tries)
PLAN_TRIES = 20000
"""Plans :func:`plan_tangle` draws before it gives up. One rope, free ends, in the arm's reach, seeds 1000-1011: the
first plan that passes steps 2-3 came after 300-3000+ tries at 6 crossings (about 1 in 1,100), 40-1,400 at 7,
180-4,400 at 8 (about 1 in 1,500); at 3000 tries (the limit until session 27) 2 of the 12 six-crossing tangles of
``bench/bench_untangle.py`` seeds 1006-1011 could not be made. A try costs 5-10 ms."""
_RECHECK = 1.0  # seconds simulated after settling, at the end of which the diagram must still be the same

Region = Callable[[np.ndarray], np.ndarray]
"""A predicate on table points: ``(n, 2)`` x, y in metres -> ``(n,)`` bool."""


class TangleError(SimulationError):
    """No tangle with the requested crossings could be made within the allowed attempts."""


@dataclass(frozen=True)
class Tangle:
    """A tangle made by :func:`make_tangle`.

    ``requested`` is the diagram of the planned 3D curves, ``settled`` the ground truth after settling
    (equal diagrams, by construction); ``centrelines`` the planned curves (table frame) and ``attempts``
    the number of plans tried.
    """

    seed: int
    crossings: int
    n_ropes: int
    ends: str
    lengths: tuple[float, ...]
    requested: CurveDiagram
    settled: CurveDiagram
    centrelines: tuple[np.ndarray, ...]
    attempts: int


@dataclass(frozen=True)
class Plan:
    """A planned tangle (:func:`plan_tangle`): per rope its joint points ``(n + 1, 3)`` as spawned (table
    frame, over passages lifted), its flat rest shape (same shape) and the planned diagram."""

    centrelines: tuple[np.ndarray, ...]
    rests: tuple[np.ndarray, ...]
    diagram: CurveDiagram


def view_box(camera: Camera, margin: float = 0.0) -> tuple[float, float, float, float]:
    """``(x_min, x_max, y_min, y_max)`` of the table seen by ``camera`` (at z = 0), shrunk by ``margin``."""
    corners = camera.footprint(0.0)
    return (
        float(corners[:, 0].min()) + margin,
        float(corners[:, 0].max()) - margin,
        float(corners[:, 1].min()) + margin,
        float(corners[:, 1].max()) - margin,
    )


# -- the diagram of curves ---------------------------------------------------------------------------
def diagram_of(strands: Sequence[np.ndarray], camera: Camera, *, jitter: float = 0.0, seed: int = 0) -> CurveDiagram:
    """The diagram of table-frame polylines as ``camera`` sees them (see the module docstring).

    ``jitter`` (pixels) adds seeded noise to the image coordinates; without it, exactly degenerate input
    (which physics practically never produces) is retried once with a jitter of 1e-6 px.
    """
    rng = np.random.default_rng(seed)
    curves, ends = [], []
    for pts in strands:
        p = np.asarray(pts, dtype=float)
        uv = camera.pixel_from_table(p)
        if jitter:
            uv = uv + rng.normal(0.0, jitter, uv.shape)
        curves.append(np.column_stack([uv[:, 0], -uv[:, 1], p[:, 2]]))
        inside = camera.in_image(uv[[0, -1]])
        ends.append(tuple(End.FREE if ok else End.OUT_OF_VIEW for ok in inside))
    try:
        return from_curves(curves, ends=ends)
    except GeometryError:
        if jitter:
            raise
        return diagram_of(strands, camera, jitter=1e-6, seed=seed)


def ground_truth(world: World, *, jitter: float = 0.0) -> CurveDiagram:
    """The diagram of the world's ropes now, from their joint points (see the module docstring).

    Strand ``k`` is rope ``k``; segment ``i`` of a strand is link ``i`` of the rope.
    """
    if not world.ropes:
        raise SimulationError("the world has no ropes: there is no diagram to read")
    return diagram_of(world.points(), world.camera, jitter=jitter)


def reach_region(camera: Camera, *, margin: float = 0.0) -> Region:
    """The table points (x, y) that the camera sees and the arm reaches top-down at rope and lift height
    (:func:`robot.sim.reach.reach_mask`, shrunk by ``margin`` metres), as a :data:`Region`."""
    from robot.sim.reach import in_reach, reach_mask

    mask = reach_mask(camera, margin=margin)
    # looked up on a 2 mm table grid (a walk asks at every step; the camera model is slow for single points)
    x0, x1, y0, y1 = view_box(camera)
    cell = 0.002
    xs, ys = np.arange(x0 - cell, x1 + 2 * cell, cell), np.arange(y0 - cell, y1 + 2 * cell, cell)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    flat = np.column_stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)])
    grid = in_reach(mask, camera.pixel_from_table(flat)).reshape(gx.shape)
    return _GridRegion(grid, float(xs[0]), float(ys[0]), cell)


class _GridRegion:
    """A :data:`Region` looked up on a boolean grid of table cells (``grid[i, j]``: the cell of x = ``x0`` + i
    ``cell``, y = ``y0`` + j ``cell``); :meth:`point` asks for one point without numpy's per-call cost (a
    walk asks at every step)."""

    def __init__(self, grid: np.ndarray, x0: float, y0: float, cell: float) -> None:
        self.grid, self.x0, self.y0, self.cell = grid, x0, y0, cell
        self.nx, self.ny = grid.shape
        self._rows = grid.tolist()

    def __call__(self, xy: np.ndarray) -> np.ndarray:
        p = np.asarray(xy, dtype=float).reshape(-1, 2)
        i = np.round((p[:, 0] - self.x0) / self.cell).astype(int)
        j = np.round((p[:, 1] - self.y0) / self.cell).astype(int)
        ok = (i >= 0) & (i < self.nx) & (j >= 0) & (j < self.ny)
        out = np.zeros(len(p), dtype=bool)
        out[ok] = self.grid[i[ok], j[ok]]
        return out

    def point(self, x: float, y: float) -> bool:
        """Whether the table point (x, y) lies in the region (as ``self(np.array([[x, y]]))[0]``)."""
        i, j = round((x - self.x0) / self.cell), round((y - self.y0) / self.cell)
        return 0 <= i < self.nx and 0 <= j < self.ny and self._rows[i][j]


def _region_point(region: Region, x: float, y: float) -> bool:
    """Whether one table point lies in ``region`` (fast for the grids :func:`reach_region` makes)."""
    point = getattr(region, "point", None)
    return bool(point(x, y)) if point is not None else bool(region(np.array([[x, y]]))[0])


# -- planning --------------------------------------------------------------------------------------
def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def _walk(
    rng: np.random.Generator,
    start: np.ndarray,
    heading: float,
    length: float,
    sigma: float,
    box: tuple[float, float, float, float],
    goal: np.ndarray | None = None,
    region: Region | None = None,
) -> np.ndarray:
    """A smooth random walk in the plane, ``(m, 2)``: its curvature is an Ornstein-Uhlenbeck process of
    strength ``sigma`` (1/m), bounded by the least radius. With ``goal`` it is steered to that point;
    without, whenever it heads out of ``box`` it turns toward a random point of the box at least 0.2 m
    away (so it cuts across the box, as a rope thrown down does, rather than following the border). With
    ``region`` (a predicate on table points, see :func:`reach_region`) "in the box" also means "in the region",
    and the aim points are drawn in both."""
    x0, x1, y0, y1 = box
    a = math.exp(-_DS / _CORRELATION)
    b = math.sqrt(1 - a * a) * sigma
    n = max(2, math.ceil(length / _DS))
    noise = rng.normal(size=n)
    out = np.empty((n + 1, 2))
    p = np.array(start, dtype=float)
    out[0] = p
    theta, kappa = heading, 0.0
    aim = goal
    for i in range(n):
        kappa = a * kappa + b * noise[i]
        if goal is None:
            lx, ly = p[0] + 0.07 * math.cos(theta), p[1] + 0.07 * math.sin(theta)
            ahead_ok = x0 < lx < x1 and y0 < ly < y1 and (region is None or _region_point(region, lx, ly))
            if aim is None and not ahead_ok:
                far = min(0.2, 0.5 * math.hypot(x1 - x0, y1 - y0))
                for _ in range(40):
                    aim = np.array([rng.uniform(x0 + 0.03, x1 - 0.03), rng.uniform(y0 + 0.03, y1 - 0.03)])
                    if math.dist(aim, p) > far and (region is None or _region_point(region, aim[0], aim[1])):
                        break
        steer = 0.0
        if aim is not None:
            err = _wrap(math.atan2(aim[1] - p[1], aim[0] - p[0]) - theta)
            steer = 40.0 * err
            if goal is None and abs(err) < 0.3:
                aim = None
        k = min(max(kappa + steer, -1 / _R_MIN), 1 / _R_MIN)
        theta += k * _DS
        p = p + _DS * np.array([math.cos(theta), math.sin(theta)])
        out[i + 1] = p
    return out


def _border_point(
    rng: np.random.Generator, box: tuple[float, float, float, float], out: float
) -> tuple[np.ndarray, float]:
    """A point ``out`` beyond a random side of ``box`` (not near a corner) and the heading into the box."""
    x0, x1, y0, y1 = box
    side = int(rng.integers(4))
    t = float(rng.uniform(0.2, 0.8))
    if side == 0:
        return np.array([x0 - out, y0 + t * (y1 - y0)]), 0.0
    if side == 1:
        return np.array([x1 + out, y0 + t * (y1 - y0)]), math.pi
    if side == 2:
        return np.array([x0 + t * (x1 - x0), y0 - out]), math.pi / 2
    return np.array([x0 + t * (x1 - x0), y1 + out]), -math.pi / 2


def _in_box(p: np.ndarray, box: tuple[float, float, float, float], grow: float = 0.0) -> np.ndarray:
    x0, x1, y0, y1 = box
    return (p[:, 0] > x0 - grow) & (p[:, 0] < x1 + grow) & (p[:, 1] > y0 - grow) & (p[:, 1] < y1 + grow)


def _arcs(p: np.ndarray) -> np.ndarray:
    return np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))))


def _length(p: np.ndarray) -> float:
    return float(_arcs(p)[-1])


def _prefix(walk: np.ndarray, length: float) -> np.ndarray:
    """The first ``length`` metres of a planar walk (its last point interpolated)."""
    s = _arcs(walk)
    i = int(np.searchsorted(s, length))
    if i >= len(walk):
        return walk
    t = (length - s[i - 1]) / (s[i] - s[i - 1])
    return np.vstack([walk[:i], walk[i - 1] + t * (walk[i] - walk[i - 1])])


def _planar_diagram(walks: Sequence[np.ndarray]) -> CurveDiagram | None:
    """The diagram of planar walks, with z = a millimetre per metre of arc (heights do not matter for
    counting, and arc lengths stay those of the plane); None for degenerate walks."""
    curves, z0 = [], 0.0
    for w in walks:
        s = _arcs(w)
        curves.append(np.column_stack([w, z0 + 1e-3 * s]))
        z0 += 1e-3 * (s[-1] + 1.0)
    try:
        return from_curves(curves)
    except GeometryError:
        return None


def _planar_diagram_3d(lines: Sequence[np.ndarray]) -> CurveDiagram | None:
    """The diagram of 3D table-frame polylines seen from above (None when degenerate)."""
    try:
        return from_curves(lines)
    except GeometryError:
        return None


def _count_keys(cd: CurveDiagram, j: int) -> tuple[int, list[float]]:
    """Crossings not on strand ``j``, and for the others the arc along ``j`` past which they exist."""
    fixed, keys = 0, []
    for g in cd.crossings.values():
        on = [p.arc_length for p in (g.over, g.under) if p.strand == j]
        if on:
            keys.append(max(on))
        else:
            fixed += 1
    return fixed, sorted(keys)


def _free_rope(
    rng: np.random.Generator,
    others: list[np.ndarray],
    target: int,
    sigma: float,
    box: tuple[float, float, float, float],
    d: float,
    length_range: tuple[float, float],
    region: Region | None = None,
) -> np.ndarray | None:
    """A walk inside ``box`` cut to a length in ``length_range`` at which it and ``others`` have exactly
    ``target`` crossings (crossings exist only once both passages do: their count grows with the cut)."""
    # a random part of the view to wander in: the smaller it is, the more crossings per metre
    w = float(rng.uniform(min(0.25, box[1] - box[0]), box[1] - box[0]))
    h = float(rng.uniform(min(0.25, box[3] - box[2]), box[3] - box[2]))
    x0 = float(rng.uniform(box[0], box[1] - w))
    y0 = float(rng.uniform(box[2], box[3] - h))
    x1, y1 = x0 + w, y0 + h
    box = (x0, x1, y0, y1)
    for _ in range(20):
        start = np.array([rng.uniform(x0 + 0.05, x1 - 0.05), rng.uniform(y0 + 0.05, y1 - 0.05)])
        if region is None or region(start[None])[0]:
            break
    else:
        return None
    steer_box = (x0 + 0.02, x1 - 0.02, y0 + 0.02, y1 - 0.02)
    walk = _walk(rng, start, float(rng.uniform(-math.pi, math.pi)), length_range[1], sigma, steer_box, region=region)
    keep = _in_box(walk, box) if region is None else _in_box(walk, box) & region(walk)
    outside = np.flatnonzero(~keep)
    if len(outside):
        walk = walk[: outside[0]]
    if len(walk) < 3 or _length(walk) < length_range[0]:
        return None
    cd = _planar_diagram([*others, walk])
    if cd is None:
        return None
    fixed, keys = _count_keys(cd, len(others))
    m = target - fixed
    if m < 0 or m > len(keys):
        return None
    low = max(length_range[0], keys[m - 1] + 4 * d if m else 0.0)
    high = min(length_range[1], _length(walk), keys[m] - 2 * d if m < len(keys) else math.inf)
    if low > high:
        return None
    return _prefix(walk, float(rng.uniform(low, high)))


def _through_rope(
    rng: np.random.Generator,
    others: list[np.ndarray],
    target: int,
    sigma: float,
    box: tuple[float, float, float, float],
    length_range: tuple[float, float],
    region: Region | None = None,
) -> np.ndarray | None:
    """A walk from beyond one image border, through the view, to beyond a border, with ``target``
    crossings together with ``others``: the wandering part is tried at growing lengths, each closed by
    a tail steered to the exit point."""
    start, heading = _border_point(rng, box, _OUTSIDE)
    inner = (box[0] + 0.05, box[1] - 0.05, box[2] + 0.05, box[3] - 0.05)
    middle = _walk(rng, start, heading, length_range[1], sigma, inner, region=region)
    goal, _ = _border_point(rng, box, _OUTSIDE)
    s = _arcs(middle)
    for cut in np.arange(0.2, s[-1], 0.04):
        head = _prefix(middle, float(cut))
        cd = _planar_diagram([*others, head])
        if cd is None or len(cd.diagram) > target:
            return None
        tail = _walk(rng, head[-1], math.atan2(*(head[-1] - head[-2])[::-1]), 1.0, sigma * 0.3, inner, goal=goal)
        beyond = np.flatnonzero(~_in_box(tail, box, 0.04))
        if not len(beyond) or np.linalg.norm(tail[beyond[0]] - goal) > 0.08:
            continue
        walk = np.vstack([head, tail[1 : beyond[0] + 1]])
        if not length_range[0] <= _length(walk) <= length_range[1]:
            continue
        cd = _planar_diagram([*others, walk])
        if cd is not None and len(cd.diagram) == target:
            return walk
    return None


def _acceptable(
    cd: CurveDiagram,
    walks: Sequence[np.ndarray],
    d: float,
    box: tuple[float, float, float, float],
    ends: str,
    room: Region | None = None,
    room_radius: float = 0.0,
    separation: float = _MIN_SEPARATION,
) -> bool:
    """Whether the planar walks are easy to make as a rope (see the module docstring, step 2); with ``room``,
    also whether every point within ``room_radius`` (m) of each crossing lies in it."""
    geo = list(cd.crossings.values())
    pts = np.array([g.position for g in geo]).reshape(-1, 2)
    if room is not None and len(pts):
        disc = np.array([(0.0, 0.0)] + [
            (r * math.cos(a), r * math.sin(a))
            for r in np.linspace(room_radius / 3, room_radius, 3)
            for a in np.linspace(0, 2 * math.pi, 16, endpoint=False)
        ])  # fmt: skip
        if not room((pts[:, None, :] + disc[None]).reshape(-1, 2)).all():
            return False
    for g in geo:
        cos = abs(g.over.tangent[0] * g.under.tangent[0] + g.over.tangent[1] * g.under.tangent[1])
        if cos > math.cos(_MIN_ANGLE):
            return False
        for p in (g.over, g.under):
            if p.arc_length < 4 * d or cd.lengths[p.strand] - p.arc_length < 4 * d:
                return False
    if len(pts) > 1:
        dist = np.linalg.norm(pts[:, None] - pts[None], axis=2)
        if dist[np.triu_indices(len(pts), 1)].min() < separation * d:
            return False
    if ends == "out_of_view" and len(pts) and not _in_box(pts, box, -0.02).all():
        return False
    # stretches of rope that come close away from a crossing
    step = max(1, round(0.5 * d / _DS))
    samples, strand_of, arc = [], [], []
    for k, w in enumerate(walks):
        idx = np.arange(0, len(w), step)
        samples.append(w[idx])
        strand_of.append(np.full(len(idx), k))
        arc.append(idx * _DS)
    p, sk, sa = np.vstack(samples), np.concatenate(strand_of), np.concatenate(arc)
    dist = np.linalg.norm(p[:, None] - p[None], axis=2)
    near = (dist < 1.1 * d) & ((sk[:, None] != sk[None]) | (np.abs(sa[:, None] - sa[None]) > 4 * d))
    if near.any():
        i, _ = np.nonzero(near)
        if len(pts) == 0:
            return False
        to_crossing = np.linalg.norm(p[i][:, None] - pts[None], axis=2).min(axis=1)
        if (to_crossing > 2.0 * d).any():
            return False
    return True


def _heights(
    rng: np.random.Generator, cd: CurveDiagram, walks: Sequence[np.ndarray], d: float
) -> list[np.ndarray] | None:
    """Per walk the lift (in diameters, 0..1) at each point, from random over/under choices; None when no
    consistent choice is found."""
    geo = list(cd.crossings.values())
    arcs = [np.concatenate(([0.0], np.cumsum(np.linalg.norm(np.diff(w, axis=0), axis=1)))) for w in walks]
    flat, ramp = 1.2 * d, 2.0 * d

    def bump(u: np.ndarray) -> np.ndarray:
        t = np.clip((u - flat) / ramp, 0.0, 1.0)
        return 0.5 * (1 + np.cos(math.pi * t))

    for _ in range(30):
        over_first = rng.random(len(geo)) < 0.5
        chosen = []  # the passages lifted: (strand, arc) per crossing
        lower = []
        for g, first in zip(geo, over_first):
            a, b = g.passages
            up, down = (a, b) if first else (b, a)
            chosen.append((up.strand, up.arc_length))
            lower.append((down.strand, down.arc_length))
        lifts = [np.zeros(len(w)) for w in walks]
        for strand, s in chosen:
            lifts[strand] = np.maximum(lifts[strand], bump(np.abs(arcs[strand] - s)))
        ok = all(
            np.interp(s_up, arcs[k_up], lifts[k_up]) - np.interp(s_down, arcs[k_down], lifts[k_down]) > 0.6
            for (k_up, s_up), (k_down, s_down) in zip(chosen, lower)
        )
        if ok:
            return lifts
    return None


def plan_tangle(
    crossings: int,
    *,
    rng: np.random.Generator,
    camera: Camera,
    ropes: int = 1,
    ends: str = "free",
    spec: RopeSpec | None = None,
    length_range: tuple[float, float] = (0.8, 1.6),
    tries: int = PLAN_TRIES,
    reach: str = "arm",
) -> Plan:
    """Plan the 3D centrelines of a tangle (steps 1-3 of the module docstring); no physics.

    Each rope's length is drawn in ``length_range`` (m; a rope with out-of-view ends counts its parts
    outside the view too). With two ropes, at least one crossing is mutual. ``tries`` plans are drawn (with
    two ropes, up to 10 second ropes for each first one) before :class:`TangleError` is raised.
    ``reach="arm"`` (the default) keeps the tangle where the iiwa can work on it (:func:`reach_region`):
    ropes with free ends lie wholly in its reach, ropes with out-of-view ends wander in it, and every crossing
    has 60 px of room in reach around it; ``reach="view"`` uses the whole view, as the camera alone would allow.
    """
    spec = spec or RopeSpec()
    if ropes not in (1, 2):
        raise ValueError(f"a tangle has 1 or 2 ropes, got {ropes}")
    if ends not in ("free", "out_of_view"):
        raise ValueError(f"ends must be 'free' or 'out_of_view', got {ends!r}")
    top = 8 if ropes == 1 else 6
    if isinstance(crossings, bool) or not isinstance(crossings, int) or not 1 <= crossings <= top:
        raise ValueError(f"a tangle of {ropes} rope(s) has 1 to {top} crossings here, got {crossings!r}")
    lo, hi = (float(v) for v in length_range)
    if not 0.3 <= lo <= hi <= 3.0:
        raise ValueError(f"length_range must satisfy 0.3 <= low <= high <= 3.0 (m), got {length_range}")
    if reach not in ("arm", "view"):
        raise ValueError(f"reach must be 'arm' or 'view', got {reach!r}")
    box = view_box(camera)
    d = spec.diameter
    m = _MARGIN if crossings <= 6 and ropes == 1 else _MARGIN_DENSE
    inner = (box[0] + m, box[1] - m, box[2] + m, box[3] - m)
    region = room = None
    if reach == "arm":
        region = reach_region(camera, margin=_REACH_MARGIN)
        room = reach_region(camera, margin=0.0)
    room_radius = _CROSSING_ROOM_PX * camera.metres_per_pixel(0.0)
    separation = _MIN_SEPARATION if crossings <= 6 else _MIN_SEPARATION_DENSE

    def rope(others: list[np.ndarray], target: int, sigma: float) -> np.ndarray | None:
        if ends == "free":
            return _free_rope(rng, others, target, sigma, inner, d, (lo, hi), region)
        return _through_rope(rng, others, target, sigma, box, (lo, hi), region)

    def finish(walks: list[np.ndarray]) -> Plan | None:  # steps 2-3 and the spawned curves' checks
        cd = _planar_diagram(walks)
        if cd is None or len(cd.diagram) != crossings:
            return None
        if ropes == 2 and not any(g.over.strand != g.under.strand for g in cd.crossings.values()):
            return None
        if not _acceptable(cd, walks, d, box, ends, room, room_radius, separation):
            return None
        lifts = _heights(rng, cd, walks, d)
        if lifts is None:
            return None
        lines, rests = [], []
        for w, lift in zip(walks, lifts):
            n = RopeSpec(length=_length(w), diameter=d, link_length=spec.link_length).n_links
            pts = resample(np.column_stack([w, spec.radius + _DROP + d * lift]), n)
            lines.append(pts)
            rests.append(np.column_stack([pts[:, :2], np.full(len(pts), spec.radius)]))
        spawned = _planar_diagram_3d(lines)
        if spawned is None or len(spawned.diagram) != crossings:
            return None
        if min(g.over.z - g.under.z for g in spawned.crossings.values()) < 0.85 * d:
            return None
        return Plan(tuple(lines), tuple(rests), spawned)

    for _ in range(tries):
        sigma = float(rng.uniform(3.0, 20.0))
        first: list[np.ndarray] = []
        if ropes == 2:  # the first rope takes a random share of the crossings
            w = rope([], int(rng.integers(0, crossings)), sigma)
            if w is None:
                continue
            first = [w]
        for _ in range(_PARTNER_TRIES if ropes == 2 else 1):  # the last rope brings the count to `crossings`
            w = rope(first, crossings, sigma)
            plan = finish([*first, w]) if w is not None else None
            if plan is not None:
                return plan
    raise TangleError(f"no plan for {crossings} crossing(s) of {ropes} rope(s) with {ends} ends in {tries} tries")


def make_tangle(
    world: World,
    crossings: int,
    *,
    ropes: int = 1,
    ends: str = "free",
    seed: int = 0,
    spec: RopeSpec | None = None,
    length_range: tuple[float, float] = (0.8, 1.6),
    attempts: int = 6,
    settle_seconds: float = 4.0,
    reach: str = "arm",
) -> Tangle:
    """Make a tangle in ``world`` (which must have no ropes yet) and return it; see the module docstring.

    ``spec`` gives the rope's diameter, mass, friction, stiffness and colour (its length and link length
    are replaced by each planned rope's); ``length_range`` and ``reach`` as in :func:`plan_tangle`. Rope 0
    gets ``spec.color``, rope 1 a blue.
    """
    if world.ropes:
        raise SimulationError(f"make_tangle needs a world without ropes; this one has {len(world.ropes)}")
    spec = spec or RopeSpec()
    rng = np.random.default_rng(seed)
    last = "nothing settled"
    for attempt in range(1, attempts + 1):
        plan = plan_tangle(
            crossings,
            rng=rng,
            camera=world.camera,
            ropes=ropes,
            ends=ends,
            spec=spec,
            length_range=length_range,
            reach=reach,
        )
        colours = [spec.color, (0.15, 0.35, 0.75, 1.0)]
        for k, (line, rest) in enumerate(zip(plan.centrelines, plan.rests)):
            length = _length(line)
            rope_spec = dataclasses.replace(
                spec, length=length * (1 - 1e-9), link_length=length / (len(line) - 1), color=colours[min(k, 1)]
            )
            world.add_rope(line, rope_spec, rest=rest)
        requested = diagram_of(world.points(), world.camera)
        try:
            world.settle(settle_seconds)
            settled = ground_truth(world)
            if settled.diagram == requested.diagram and _RECHECK > 0:
                world.step(_RECHECK)  # a rope still creeping (a bigon sliding apart) shows here
                later = ground_truth(world)
                if later.diagram != settled.diagram:
                    settled = later
        except SimulationError as e:
            last = f"the simulation failed: {e}"
        else:
            if settled.diagram == requested.diagram:
                return Tangle(
                    seed, crossings, ropes, ends, tuple(r.spec.length for r in world.ropes), requested, settled,
                    plan.centrelines, attempt,
                )  # fmt: skip
            last = f"settling changed {requested.diagram!r} into {settled.diagram!r}"
        world.remove_ropes()
    raise TangleError(
        f"could not make {crossings} crossing(s) of {ropes} rope(s) with {ends} ends (seed {seed}) "
        f"in {attempts} attempts; the last: {last}"
    )


def kink_centreline(
    radius: float = 0.04, leg: float = 0.3, *, x: float = 0.5, diameter: float = 0.012, points: int = 140
) -> np.ndarray:
    """A rope's centreline (m, table frame, (n, 3)) with one kink loop (an R1) and straight legs along the
    table's y axis: a prolate cycloid's loop, ``radius`` across half its width, at ``x``, its second pass one
    ``diameter`` higher where it crosses the first, legs ``leg`` long each side. For tests and pictures of
    what the loop does with a kink."""
    a = radius / 2
    lo, hi = 0.5, 3.0  # the crossing: a t = radius sin t
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if (a * lo - radius * math.sin(lo)) * (a * mid - radius * math.sin(mid)) > 0 else (lo, mid)
    t0 = 0.5 * (lo + hi)
    t = np.linspace(-math.pi, math.pi, points)
    z = diameter / 2 + diameter * np.exp(-(((t - t0) / 0.35) ** 2))
    loop = np.column_stack([x - radius * np.cos(t), a * t - radius * np.sin(t), z])
    n = max(2, int(round(leg / 0.005)))
    y0, y1 = loop[0, 1], loop[-1, 1]
    head = np.column_stack([np.full(n, loop[0, 0]), np.linspace(y0 - leg, y0, n + 1)[:-1], np.full(n, diameter / 2)])
    tail = np.column_stack([np.full(n, loop[-1, 0]), np.linspace(y1, y1 + leg, n + 1)[1:], np.full(n, diameter / 2)])
    return np.vstack([head, loop, tail])
