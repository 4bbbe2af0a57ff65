"""Planar layouts of diagrams: smooth strands drawn from a circle packing of the combinatorial map.

:func:`layout` turns a diagram into 2D polylines (one per strand, y up) whose only intersections are the
diagram's crossings, one transversal intersection each, with the cyclic order (and so the sign) that the
map says. The method, per connected component:

1. Subdivide every edge of the map (crossings and ends are its vertices) so that no loops or multiple
   edges remain, and add a centre vertex to every face. Where a face's boundary walk repeats a vertex
   (it holds a dangling end, or touches a cut vertex) the corner at each repeat is cut off by a new
   vertex first. The result is a triangulation of the sphere with no loops or multiple edges.
2. Pack it with circles (Koebe-Andreev-Thurston): tangent circles for adjacent vertices. Newton's method
   on the log-radii (the angle-sum equations are the gradient of a concave function; each step is a
   conjugate-gradient solve) with one triangle held fixed; the circles are laid out triangle by
   triangle, and an inversion makes the centre circle of the outer face (one holding an out-of-view end
   if any, else the one with most edges) the outside of the unit disk. Disk automorphisms centre it.
3. Draw each strand through the circles of its vertices: inside every circle, the arc orthogonal to that
   circle from one tangency point to the next (a hyperbolic geodesic of the disk). Arcs meet their
   neighbours at the tangency points with a common tangent, circles have disjoint insides, and in a
   crossing's circle the two geodesics cross once (straight chords as the fallback): this drawing is
   planar by construction. Out-of-view ends on the outer face then leave the disk in a short curve.
4. Smooth the strands (a twiced Gaussian along each strand, ends held) and keep the result only where
   an exact intersection check finds every crossing once, transversal, with its sign, and nothing else;
   near any stray intersection the smoothing is backed off, and the unsmoothed drawing is the fallback.

Components sit side by side; a strand with no crossings is drawn as a circle (closed) or a gentle arc.

Examples
--------
>>> from knotcore.diagram import Diagram
>>> trefoil = Diagram.from_gauss_words([[1, -2, 3, -1, 2, -3]], closed=True)
>>> lay = layout(trefoil)
>>> sorted(lay.crossings)
[1, 2, 3]
>>> lay.check()
>>> {c: int(s) for c, s in lay.signs().items()} == {c: int(s) for c, s in lay.diagram.signs.items()}
True
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from knotcore.cmap import end_of, head_dart, tail_dart
from knotcore.diagram import Diagram, End, Sign
from knotcore.errors import GeometryError
from knotcore.planarity import realize

if TYPE_CHECKING:
    from knotcore.curve import CurveDiagram

__all__ = ["Passing", "CrossingPlace", "EndPlace", "Layout", "layout", "find_intersections"]

_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True, slots=True)
class Passing:
    """A point on a strand's polyline: on segment ``segment`` (from point ``segment`` to ``segment + 1``)
    at the fraction ``t`` in [0, 1] of its length."""

    strand: int
    segment: int
    t: float


@dataclass(frozen=True, slots=True)
class CrossingPlace:
    """Where a crossing is drawn: its point (x, y up), its over and under passings, and ``room``, the radius
    of a disk around the point that holds nothing but the two strands of the crossing."""

    point: tuple[float, float]
    over: Passing
    under: Passing
    room: float


@dataclass(frozen=True, slots=True)
class EndPlace:
    """Where an end of an open strand is drawn: its point, the unit direction pointing out of the strand,
    and ``room``, the radius of a disk around the point that no other strand enters."""

    point: tuple[float, float]
    direction: tuple[float, float]
    room: float


@dataclass(frozen=True)
class Layout:
    """A planar drawing of a signed diagram.

    ``polylines[s]`` is an ``(n_s, 2)`` float array for strand ``s``, traced head to tail, y up; a closed
    strand's last point repeats its first. ``crossings`` maps each label to its :class:`CrossingPlace`,
    ``ends`` maps ``(strand, "head" | "tail")`` to an :class:`EndPlace` for every end of an open strand.
    """

    diagram: Diagram
    polylines: tuple[np.ndarray, ...]
    crossings: Mapping[int, CrossingPlace]
    ends: Mapping[tuple[int, str], EndPlace] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for line in self.polylines:
            line.setflags(write=False)

    # -- queries ------------------------------------------------------------------------------------
    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of all polylines."""
        pts = np.concatenate(self.polylines)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])

    def tangent(self, passing: Passing) -> np.ndarray:
        """The unit direction of the strand (head to tail) on the segment of ``passing``."""
        line = self.polylines[passing.strand]
        v = line[passing.segment + 1] - line[passing.segment]
        return v / np.hypot(*v)

    def point(self, passing: Passing) -> np.ndarray:
        """The point of ``passing`` on its polyline."""
        line = self.polylines[passing.strand]
        return line[passing.segment] + passing.t * (line[passing.segment + 1] - line[passing.segment])

    def arc_length(self, passing: Passing) -> float:
        """The distance along the strand from its first point to ``passing``."""
        line = self.polylines[passing.strand]
        seg = np.hypot(*np.diff(line[: passing.segment + 2], axis=0).T)
        return float(seg[: passing.segment].sum() + passing.t * seg[passing.segment])

    def signs(self) -> dict[int, Sign]:
        """Each crossing's sign as drawn: +1 where (o x u) . z > 0 for the over and under directions."""
        out = {}
        for label, place in self.crossings.items():
            o, u = self.tangent(place.over), self.tangent(place.under)
            out[label] = Sign.POSITIVE if o[0] * u[1] - o[1] * u[0] > 0 else Sign.NEGATIVE
        return out

    def check(self) -> None:
        """Raise :class:`GeometryError` unless the drawing is planar except at its crossings.

        Checks that the polylines meet exactly at the recorded crossings, once each, between the recorded
        over and under segments, and that the drawn signs are the diagram's.
        """
        closed = [st.closed for st in self.diagram.strands]
        found = find_intersections(self.polylines, closed)
        expected = {}
        for label, place in self.crossings.items():
            key = frozenset({(place.over.strand, place.over.segment), (place.under.strand, place.under.segment)})
            if len(key) != 2:
                raise GeometryError(f"crossing {label} has its over and under passings on the same segment")
            expected[key] = label
        seen: dict[int, int] = {}
        for a, b, _point in found:
            key = frozenset({(a.strand, a.segment), (b.strand, b.segment)})
            label = expected.get(key)
            if label is None:
                raise GeometryError(
                    f"strand {a.strand + 1} (segment {a.segment}) meets strand {b.strand + 1} (segment {b.segment}) "
                    "where the diagram has no crossing"
                )
            seen[label] = seen.get(label, 0) + 1
        for label in self.crossings:
            if seen.get(label, 0) != 1:
                raise GeometryError(f"crossing {label} is drawn {seen.get(label, 0)} times, expected once")
        if self.crossings:
            drawn = self.signs()
            for label, sign in self.diagram.signs.items():
                if drawn[label] != sign:
                    raise GeometryError(
                        f"crossing {label} is drawn with sign {int(drawn[label]):+d}, not {int(sign):+d}"
                    )

    # -- construction from geometry -----------------------------------------------------------------
    @classmethod
    def from_polylines(
        cls,
        diagram: Diagram,
        polylines: Sequence[np.ndarray | Sequence[Sequence[float]]],
        *,
        crossings: Mapping[int, CrossingPlace | tuple[Passing, Passing]] | None = None,
    ) -> Layout:
        """A layout from given 2D polylines (one per strand, head to tail, y up).

        ``crossings`` maps each label to its place or to its (over, under) passings. Without it the
        crossings are found by intersecting the polylines and matched to the diagram's passages in order
        along each strand (a closed strand's polyline may start anywhere, but must run in the strand's
        direction). A closed strand's polyline is closed up if its last point differs from its first.
        The signs are read from the geometry; a signed diagram must agree with them.
        """
        strands = diagram.strands
        if len(polylines) != len(strands):
            raise GeometryError(f"expected {len(strands)} polylines (one per strand), got {len(polylines)}")
        lines = []
        for s, raw in enumerate(polylines):
            line = np.array(raw, dtype=float)
            if line.ndim != 2 or line.shape[1] != 2 or len(line) < 2:
                raise GeometryError(f"polyline {s + 1}: expected shape (n, 2) with n >= 2, got {line.shape}")
            if strands[s].closed and np.any(line[0] != line[-1]):
                line = np.vstack([line, line[:1]])
            lines.append(line)
        closed = [st.closed for st in strands]
        if crossings is None:
            places = _match_crossings(diagram, lines, closed)
        else:
            if set(crossings) != set(diagram.crossings):
                raise GeometryError(
                    f"crossing places are given for {sorted(crossings)}, the diagram has {sorted(diagram.crossings)}"
                )
            places = {}
            for label, item in crossings.items():
                over, under = (item.over, item.under) if isinstance(item, CrossingPlace) else item
                a = lines[over.strand][over.segment]
                b = lines[over.strand][over.segment + 1]
                pt = a + over.t * (b - a)
                places[label] = (over, under, (float(pt[0]), float(pt[1])))
        everything = np.concatenate(lines)
        span = float(np.ptp(everything, axis=0).max()) or 1.0
        pts = np.array([p[2] for p in places.values()]) if places else np.zeros((0, 2))
        final = {}
        for i, (label, (over, under, pt)) in enumerate(places.items()):
            others = np.delete(pts, i, axis=0)
            room = 0.35 * float(np.min(np.hypot(*(others - pt).T))) if len(others) else 0.1 * span
            final[label] = CrossingPlace(pt, over, under, min(room, 0.1 * span))
        ends = {}
        for s, st in enumerate(strands):
            if st.closed:
                continue
            line = lines[s]
            acc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(line, axis=0).T))])
            for which, tip, prev in (("head", line[0], line[1]), ("tail", line[-1], line[-2])):
                d = tip - prev
                d = d / (np.hypot(*d) or 1.0)
                # clearance: the distance to every other strand and to this one away from the end
                along = acc if which == "head" else acc[-1] - acc
                others = [lines[k] for k in range(len(lines)) if k != s] + [line[along > 0.1 * span]]
                pts = np.concatenate(others) if others else np.zeros((0, 2))
                near = float(np.hypot(*(pts - tip).T).min()) if len(pts) else span
                ends[(s, which)] = EndPlace(
                    (float(tip[0]), float(tip[1])), (float(d[0]), float(d[1])), min(0.5 * near, 0.1 * span)
                )
        drawn = Layout(diagram, tuple(lines), final, ends)
        geometric = drawn.signs()
        if diagram.is_signed:
            for label, sign in diagram.signs.items():
                if geometric[label] != sign:
                    raise GeometryError(
                        f"crossing {label} has sign {int(sign):+d} in the diagram but {int(geometric[label]):+d} "
                        "in the geometry"
                    )
            return drawn
        return Layout(diagram.with_signs(geometric) if geometric else diagram, tuple(lines), final, ends)

    @classmethod
    def from_curve(cls, curve: CurveDiagram, polylines: Sequence[np.ndarray | Sequence[Sequence[float]]]) -> Layout:
        """A layout from a :class:`~knotcore.curve.CurveDiagram` and the polylines it was made from
        (``(n, 3)`` or ``(n, 2)`` each; only x and y are used, in the diagram plane, y up)."""
        diagram = curve.diagram
        lines = []
        for s, raw in enumerate(polylines):
            line = np.array(raw, dtype=float)
            if line.ndim != 2 or line.shape[1] not in (2, 3):
                raise GeometryError(f"polyline {s + 1}: expected shape (n, 2) or (n, 3), got {line.shape}")
            lines.append(line[:, :2])
        places = {}
        for label, g in curve.crossings.items():
            passings = []
            for pg in (g.over, g.under):
                line = lines[pg.strand]
                a = line[pg.segment]
                b = line[(pg.segment + 1) % len(line)]
                ab = b - a
                t = float(np.clip(np.dot(np.array(g.position) - a, ab) / max(float(ab @ ab), 1e-300), 0.0, 1.0))
                passings.append(Passing(pg.strand, pg.segment, t))
            places[label] = (passings[0], passings[1])
        return cls.from_polylines(diagram, lines, crossings=places)


# --------------------------------------------------------------------------------------------------
# segment intersections


def _candidate_pairs(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pairs (i < j) of boxes [lo, hi] that share a cell of a uniform grid (every overlapping pair is
    among them)."""
    n = len(lo)
    size = hi - lo
    cell = max(float(np.median(size.max(axis=1))) * 2.0, 1e-12)
    span = float((hi.max(axis=0) - lo.min(axis=0)).max())
    cell = max(cell, span / 4096.0)
    origin = lo.min(axis=0)
    i0 = np.floor((lo - origin) / cell).astype(np.int64)
    i1 = np.floor((hi - origin) / cell).astype(np.int64)
    nx, ny = i1[:, 0] - i0[:, 0] + 1, i1[:, 1] - i0[:, 1] + 1
    count = nx * ny
    seg = np.repeat(np.arange(n), count)
    local = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    gx = i0[seg, 0] + local % nx[seg]
    gy = i0[seg, 1] + local // nx[seg]
    key = gx * (int(gy.max()) + 1) + gy
    order = np.argsort(key, kind="stable")
    key, seg = key[order], seg[order]
    k = np.arange(len(key))
    new_group = np.concatenate([[True], key[1:] != key[:-1]])
    group_end = np.concatenate([np.flatnonzero(new_group)[1:], [len(key)]])
    end_of = group_end[np.cumsum(new_group) - 1]
    after = end_of - k - 1
    first = np.repeat(k, after)
    offs = np.arange(int(after.sum())) - np.repeat(np.cumsum(after) - after, after)
    a, b = seg[first], seg[first + 1 + offs]
    pair = np.unique(np.minimum(a, b) * n + np.maximum(a, b))
    ii, jj = pair // n, pair % n
    keep = ii != jj
    return ii[keep], jj[keep]


def find_intersections(
    polylines: Sequence[np.ndarray], closed: Sequence[bool] | None = None
) -> list[tuple[Passing, Passing, tuple[float, float]]]:
    """Every proper intersection between segments of the polylines (neighbouring segments of one polyline
    excluded), as (passing, passing, point); candidate pairs come from a uniform grid."""
    if closed is None:
        closed = [False] * len(polylines)
    starts, ends, owner, index, last = [], [], [], [], []
    for s, line in enumerate(polylines):
        line = np.asarray(line, dtype=float)
        m = len(line) - 1
        starts.append(line[:-1])
        ends.append(line[1:])
        owner.append(np.full(m, s))
        index.append(np.arange(m))
        last.append(np.full(m, m - 1 if closed[s] else -10))
    p, q = np.concatenate(starts), np.concatenate(ends)
    own, idx, lst = np.concatenate(owner), np.concatenate(index), np.concatenate(last)
    lo, hi = np.minimum(p, q), np.maximum(p, q)
    if len(p) < 2:
        return []
    ii, jj = _candidate_pairs(lo, hi)
    overlap = np.all((lo[ii] <= hi[jj]) & (lo[jj] <= hi[ii]), axis=1)
    ii, jj = ii[overlap], jj[overlap]
    same = own[ii] == own[jj]
    gap = np.abs(idx[ii] - idx[jj])
    adjacent = same & ((gap <= 1) | ((gap == lst[ii]) & (lst[ii] > 0)))
    ii, jj = ii[~adjacent], jj[~adjacent]
    r, sv = q[ii] - p[ii], q[jj] - p[jj]
    den = r[:, 0] * sv[:, 1] - r[:, 1] * sv[:, 0]
    w = p[jj] - p[ii]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[:, 0] * sv[:, 1] - w[:, 1] * sv[:, 0]) / den
        u = (w[:, 0] * r[:, 1] - w[:, 1] * r[:, 0]) / den
    hit = (den != 0) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    out = []
    for i, j, ti, uj in zip(ii[hit], jj[hit], t[hit], u[hit]):
        pt = p[i] + ti * (q[i] - p[i])
        out.append(
            (
                Passing(int(own[i]), int(idx[i]), float(ti)),
                Passing(int(own[j]), int(idx[j]), float(uj)),
                (float(pt[0]), float(pt[1])),
            )
        )
    return out


def _match_crossings(
    diagram: Diagram, lines: list[np.ndarray], closed: list[bool]
) -> dict[int, tuple[Passing, Passing, tuple[float, float]]]:
    """Match the polylines' intersections to the diagram's passages, in order along each strand."""
    found = find_intersections(lines, closed)
    strands = diagram.strands
    if len(found) != len(diagram):
        raise GeometryError(f"the polylines cross {len(found)} times, the diagram has {len(diagram)} crossings")
    # occurrences along each strand, sorted by position
    occ: list[list[tuple[float, int, int]]] = [[] for _ in strands]  # (position, hit index, side)
    for h, (a, b, _pt) in enumerate(found):
        occ[a.strand].append((a.segment + a.t, h, 0))
        occ[b.strand].append((b.segment + b.t, h, 1))
    for s, st in enumerate(strands):
        occ[s].sort()
        if len(occ[s]) != len(st.passages):
            raise GeometryError(
                f"polyline {s + 1} has {len(occ[s])} crossing points, strand {s + 1} has {len(st.passages)} passages"
            )
    # a closed strand's polyline may start anywhere: search the shifts, strand by strand
    shifts = [0] * len(strands)
    label_of: dict[tuple[int, int], int] = {}  # (hit, side) -> label

    def assign(s: int, k: int) -> list[tuple[int, int]] | None:
        n = len(strands[s].passages)
        added = []
        for pos, (_x, h, side) in enumerate(occ[s]):
            label = strands[s].passages[(pos + k) % n].label
            other = label_of.get((h, 1 - side))
            if other is not None and other != label:
                for key in added:
                    del label_of[key]
                return None
            label_of[(h, side)] = label
            added.append((h, side))
        return added

    def search(s: int) -> bool:
        if s == len(strands):
            return True
        n = len(strands[s].passages)
        for k in range(n if (closed[s] and n) else 1):
            added = assign(s, k)
            if added is None:
                continue
            shifts[s] = k
            if search(s + 1):
                return True
            for key in added:
                del label_of[key]
        return False

    if not search(0):
        raise GeometryError("the order of the polylines' crossings along the strands does not match the diagram")
    out = {}
    for h, (a, b, pt) in enumerate(found):
        label = label_of[(h, 0)]
        over_pos = diagram.over_position(label)
        # side 0 is strand a; it is over when its passage is the over one
        s, i = over_pos
        n = len(strands[s].passages)
        pos_a = next(pos for pos, (_x, hh, side) in enumerate(occ[a.strand]) if hh == h and side == 0)
        a_index = (pos_a + shifts[a.strand]) % len(strands[a.strand].passages)
        a_over = a.strand == s and a_index == i % n and strands[s].passages[a_index].over
        out[label] = (a, b, pt) if a_over else (b, a, pt)
    return out


# --------------------------------------------------------------------------------------------------
# circle packing


def _end_kind(strands: tuple, d: int) -> End:
    """What is at the end of end dart ``d``."""
    s, which = end_of(d)
    return strands[s].head if which == "head" else strands[s].tail


def _is_from(d: int) -> bool:
    """Whether dart ``d`` starts an edge in the strand's direction (an out dart or a head)."""
    if d >= 0:
        return (d & 1) == 1
    return end_of(d)[1] == "head"


@dataclass
class _Complex:
    """The triangulated sphere of one component, with the strand paths through its vertices."""

    n: int
    triangles: list[tuple[int, int, int]]  # counter-clockwise
    outer: int  # the centre vertex of the outer face
    paths: dict[int, list[int]]  # strand -> vertices along it (cyclic for closed strands)
    closed: dict[int, bool]
    crossing_vertex: dict[int, int]  # label -> vertex
    over_in: dict[int, tuple[int, int]]  # label -> (strand, index in path) of the over passage
    under_in: dict[int, tuple[int, int]]
    end_vertex: dict[tuple[int, str], int]


def _build_complex(diagram: Diagram, comp: list[int], subdivisions: int) -> _Complex:
    links = diagram.links
    twin = links.twin
    faces = diagram.faces
    strands = diagram.strands
    labels = sorted({p.label for s in comp for p in strands[s].passages})
    vid: dict[tuple[str, int], int] = {}
    for c in labels:
        vid[("x", c)] = len(vid)
    end_darts = [d for s in comp if not strands[s].closed for d in (head_dart(s), tail_dart(s))]
    for e in end_darts:
        vid[("e", e)] = len(vid)
    n = len(vid)

    def vert(d: int) -> int:
        return vid[("x", d >> 2)] if d >= 0 else vid[("e", d)]

    darts = [4 * c + r for c in labels for r in range(4)] + end_darts
    sub: dict[int, list[int]] = {}
    for d in darts:
        if _is_from(d):
            m = subdivisions if vert(d) != vert(twin[d]) else max(subdivisions, 2)
            sub[d] = list(range(n, n + m))
            n += m

    def path(d: int) -> list[int]:
        if _is_from(d):
            return [vert(d), *sub[d], vert(twin[d])]
        t = twin[d]
        return [vert(d), *sub[t][::-1], vert(t)]

    face_ids = sorted({faces.face_of[d] for d in darts})
    walks = {}
    for f in face_ids:
        walk: list[int] = []
        for d in faces.orbits[f]:
            walk.extend(path(d)[:-1])
        walks[f] = walk
    # the outer face: one that holds an out-of-view end if any (the rope leaves the picture there), else
    # the one with the most edges
    out_of_view = {e for e in end_darts if _end_kind(strands, e) is End.OUT_OF_VIEW}
    outer_face = max(face_ids, key=lambda f: (sum(d in out_of_view for d in faces.orbits[f]), len(faces.orbits[f]), -f))
    triangles: list[tuple[int, int, int]] = []  # built with the face on the right (clockwise), flipped below

    def fill(walk: list[int]) -> int:
        """Triangulate a face from its boundary walk; returns its centre vertex."""
        nonlocal n
        size = len(walk)
        walk = list(walk)
        # cut off the corners at repeated vertices (cut vertices, the edges to dangling ends) until the
        # boundary is a simple cycle: corner w[i] between a and b gets a new vertex q, triangles a w q and
        # w b q, and q takes its place on the boundary
        count: dict[int, int] = {}
        for v in walk:
            count[v] = count.get(v, 0) + 1
        for i in range(size):
            v = walk[i]
            if count[v] > 1:
                a, b = walk[i - 1], walk[(i + 1) % size]
                triangles.append((a, v, n))
                triangles.append((v, b, n))
                walk[i] = n
                count[v] -= 1
                n += 1
        centre = n
        n += 1
        for i in range(size):
            triangles.append((walk[i], walk[(i + 1) % size], centre))
        return centre

    for f in face_ids:
        if f != outer_face:
            fill(walks[f])
    outer = fill(walks[outer_face])
    triangles = [(a, c, b) for a, b, c in triangles]

    paths: dict[int, list[int]] = {}
    closed: dict[int, bool] = {}
    over_in: dict[int, tuple[int, int]] = {}
    under_in: dict[int, tuple[int, int]] = {}
    end_vertex: dict[tuple[int, str], int] = {}
    for s in comp:
        st = strands[s]
        closed[s] = st.closed
        seq: list[int] = []
        if st.closed:
            start = links.starts[s]
            assert start is not None
            d = start
            while True:
                (over_in if (d & 2) == 0 else under_in)[d >> 2] = (s, len(seq))
                seq.append(vert(d))
                seq.extend(sub[d + 1])
                d = twin[d + 1]
                if d == start:
                    break
        else:
            h = head_dart(s)
            seq.append(vert(h))
            seq.extend(sub[h])
            d = twin[h]
            while d >= 0:
                (over_in if (d & 2) == 0 else under_in)[d >> 2] = (s, len(seq))
                seq.append(vert(d))
                seq.extend(sub[d + 1])
                d = twin[d + 1]
            seq.append(vert(d))
            end_vertex[(s, "head")] = seq[0]
            end_vertex[(s, "tail")] = seq[-1]
        paths[s] = seq
    crossing_vertex = {c: vid[("x", c)] for c in labels}
    return _Complex(n, triangles, outer, paths, closed, crossing_vertex, over_in, under_in, end_vertex)


def _angles(u: np.ndarray, tris: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Corner angles of tangent-circle triangles (rows: corners i, j, k), with radii exp(u)."""
    r = np.exp(u - u.max())
    ri, rj, rk = r[tris[:, 0]], r[tris[:, 1]], r[tris[:, 2]]
    s = ri + rj + rk
    ai = 2.0 * np.arctan(np.sqrt(rj * rk / (ri * s)))
    aj = 2.0 * np.arctan(np.sqrt(ri * rk / (rj * s)))
    ak = 2.0 * np.arctan(np.sqrt(ri * rj / (rk * s)))
    return np.stack([ai, aj, ak], axis=1), np.stack([ri, rj, rk], axis=1), s, r


def _pack(n: int, triangles: list[tuple[int, int, int]], fixed: tuple[int, int, int]) -> np.ndarray:
    """Log-radii of the Euclidean packing with the triangle ``fixed`` held at radius 1 (its own triangle
    left out), every other vertex having angle sum 2 pi."""
    tris = np.array([t for t in triangles if set(t) != set(fixed)], dtype=np.int64)
    free = np.ones(n, dtype=bool)
    free[list(fixed)] = False
    pos = -np.ones(n, dtype=np.int64)
    pos[free] = np.arange(int(free.sum()))
    nf = int(free.sum())
    corner_v = tris.ravel()

    def residual(u: np.ndarray) -> np.ndarray:
        ang = _angles(u, tris)[0]
        return np.bincount(corner_v, ang.ravel(), minlength=n)[free] - _TWO_PI

    # rows: the corner's vertex; columns: each vertex of the triangle
    rows = np.repeat(tris, 3, axis=1).ravel()
    cols = np.tile(tris, (1, 3)).ravel()
    keep = free[rows] & free[cols]
    flat = pos[rows[keep]] * nf + pos[cols[keep]]
    pairs, where = np.unique(flat, return_inverse=True)
    jr, jc = pairs // nf, pairs % nf
    on_diag = jr == jc
    u = np.zeros(n)
    res = residual(u)
    for _ in range(200):
        err = float(np.abs(res).max())
        if err < 1e-11:
            break
        ang, rad, s, _r = _angles(u, tris)
        half = 0.5 * np.sin(ang)  # (m, 3)
        # d alpha_a / d u_b = half_a * (1 - r_b / s) for b != a, -half_a * (1 + r_a / s) for b == a
        d = half[:, :, None] * (1.0 - rad[:, None, :] / s[:, None, None])
        diag = -half * (1.0 + rad / s[:, None])
        d[:, [0, 1, 2], [0, 1, 2]] = diag
        vals = -np.bincount(where, d.ravel()[keep], minlength=len(pairs))  # -J: positive definite
        step = _conjugate_gradient(jr, jc, vals, vals[on_diag][np.argsort(jr[on_diag])], res, min(1e-3, err))
        big = float(np.abs(step).max())
        if big > 2.0:
            step *= 2.0 / big
        lam = 1.0
        while True:
            trial = u.copy()
            trial[free] += lam * step
            new = residual(trial)
            if np.linalg.norm(new) < np.linalg.norm(res) or lam < 1e-4:
                break
            lam *= 0.5
        u, res = trial, new
    else:
        raise GeometryError("the circle packing did not converge")
    return u


def _conjugate_gradient(
    rows: np.ndarray, cols: np.ndarray, vals: np.ndarray, diag: np.ndarray, b: np.ndarray, tol: float
) -> np.ndarray:
    """Solve A x = b for the sparse symmetric positive definite A (COO form), Jacobi-preconditioned."""
    n = len(b)

    def mul(x: np.ndarray) -> np.ndarray:
        return np.bincount(rows, vals * x[cols], minlength=n)

    x = np.zeros(n)
    r = b.copy()
    z = r / diag
    p = z.copy()
    rz = float(r @ z)
    stop = tol * float(np.linalg.norm(b))
    for _ in range(10 * n + 50):
        if float(np.linalg.norm(r)) <= stop:
            break
        q = mul(p)
        alpha = rz / float(p @ q)
        x += alpha * p
        r -= alpha * q
        z = r / diag
        rz_new = float(r @ z)
        p = z + (rz_new / rz) * p
        rz = rz_new
    return x


def _place(n: int, triangles: list[tuple[int, int, int]], first: tuple[int, int, int], r: np.ndarray) -> np.ndarray:
    """Centres (complex) of the packing, laid out triangle by triangle from ``first``."""
    third = {}
    for a, b, c in triangles:
        third[(a, b)] = c
        third[(b, c)] = a
        third[(c, a)] = b
    z = np.full(n, np.nan + 0j)
    done = np.zeros(n, dtype=bool)

    def corner(a: int, b: int, c: int) -> float:
        # the half-angle formula stays accurate when one circle is much smaller than the others
        return 2.0 * math.atan(math.sqrt(r[b] * r[c] / (r[a] * (r[a] + r[b] + r[c]))))

    # ``first`` becomes the unbounded region, so it is laid out clockwise: c on the right of a -> b
    a, b, c = first
    z[a] = 0.0
    z[b] = r[a] + r[b]
    z[c] = z[a] + (r[a] + r[c]) * complex(math.cos(corner(a, b, c)), -math.sin(corner(a, b, c)))
    done[[a, b, c]] = True
    queue = deque([first])
    seen = {first}
    while queue:
        tri = queue.popleft()
        for x, y in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
            w = third[(y, x)]
            nxt = (y, x, w)
            if nxt in seen or (x, w, y) in seen or (w, y, x) in seen:
                continue
            seen.add(nxt)
            queue.append(nxt)
            if not done[w]:
                # counter-clockwise (y, x, w): w is left of y -> x
                direction = (z[x] - z[y]) / abs(z[x] - z[y])
                ang = corner(y, x, w)
                z[w] = z[y] + (r[y] + r[w]) * direction * complex(math.cos(ang), math.sin(ang))
                done[w] = True
    return z


def _mobius_circles(z: np.ndarray, r: np.ndarray, a: complex) -> tuple[np.ndarray, np.ndarray]:
    """Images of circles under the disk automorphism w = (z - a) / (1 - conj(a) z)."""
    pts = z[:, None] + r[:, None] * np.exp(1j * np.array([0.0, 2.0943951023931953, 4.1887902047863905]))[None, :]
    w = (pts - a) / (1.0 - np.conj(a) * pts)
    p1, p2, p3 = w[:, 0], w[:, 1], w[:, 2]
    # circumcentre of three points
    b, c = p2 - p1, p3 - p1
    den = 2.0 * (b.real * c.imag - b.imag * c.real)
    bb, cc = abs(b) ** 2, abs(c) ** 2
    ux = (c.imag * bb - b.imag * cc) / den
    uy = (b.real * cc - c.real * bb) / den
    centre = p1 + ux + 1j * uy
    return centre, np.abs(p1 - centre)


def _packed_circles(cx: _Complex) -> tuple[np.ndarray, np.ndarray]:
    """Centres and radii of the packing, normalised so the outer face's circle is the unit circle's outside."""
    first = next(t for t in cx.triangles if cx.outer in t)
    u = _pack(cx.n, cx.triangles, first)
    r = np.exp(u)
    z = _place(cx.n, cx.triangles, first, r)
    # invert through the centre of the outer circle: it becomes the outside of a circle of radius 1 / R
    p, big = z[cx.outer], r[cx.outer]
    d = z - p
    den = np.abs(d) ** 2 - r**2
    den[cx.outer] = -(big**2)
    zc = np.conj(d) / den * big
    rc = r / np.abs(den) * big
    zc[cx.outer], rc[cx.outer] = 0.0, 1.0
    # centre the crossings with disk automorphisms (the conformal barycentre of their circles)
    on_strands = np.array(sorted({v for seq in cx.paths.values() for v in seq}))
    focus = np.array(sorted(cx.crossing_vertex.values())) if len(cx.crossing_vertex) > 1 else on_strands
    inner = np.ones(cx.n, dtype=bool)
    inner[cx.outer] = False
    for _ in range(40):
        m = zc[focus].mean()
        if abs(m) < 1e-6:
            break
        zc[inner], rc[inner] = _mobius_circles(zc[inner], rc[inner], m)
    # then towards the automorphism that makes the crossing circles largest (in geometric mean)
    for step in (0.4, 0.2, 0.1, 0.05, 0.025):
        for _ in range(12):
            best, best_a = float(np.log(rc[focus]).mean()), 0j
            for k in range(8):
                a = step * complex(math.cos(k * math.pi / 4), math.sin(k * math.pi / 4))
                score = float(np.log(_mobius_circles(zc[focus], rc[focus], a)[1]).mean())
                if score > best + 1e-9:
                    best, best_a = score, a
            if best_a == 0:
                break
            zc[inner], rc[inner] = _mobius_circles(zc[inner], rc[inner], best_a)
    # principal axis horizontal
    pts = zc[on_strands]
    cov = np.cov(np.stack([pts.real, pts.imag]))
    evals, evecs = np.linalg.eigh(cov)
    axis = complex(evecs[0, 1], evecs[1, 1])
    zc = zc * np.conj(axis) / abs(axis)
    return zc, rc


# --------------------------------------------------------------------------------------------------
# strands through the circles


def _geodesic(c: complex, rad: float, a: complex, b: complex, spacing: float) -> np.ndarray:
    """Points about ``spacing`` apart on the arc inside circle (c, rad) orthogonal to it, from boundary
    point a to boundary point b (a diameter when they are opposite)."""
    ta, tb = np.angle(a - c), np.angle(b - c)
    delta = (tb - ta + math.pi) % _TWO_PI - math.pi
    if abs(delta) > math.pi - 0.02 or abs(delta) < 1e-9:
        return _line(a, b, spacing)
    mid = ta + 0.5 * delta
    centre = c + rad / math.cos(0.5 * delta) * complex(math.cos(mid), math.sin(mid))
    pa, pb = np.angle(a - centre), np.angle(b - centre)
    sweep = (pb - pa + math.pi) % _TWO_PI - math.pi
    radius = abs(a - centre)
    m = 2 + math.ceil(max(abs(sweep) / (math.pi / 24), abs(sweep) * radius / spacing))
    angles = pa + sweep * np.linspace(0.0, 1.0, m)
    out = centre + radius * np.exp(1j * angles)
    out[0], out[-1] = a, b
    return out


def _line(a: complex, b: complex, spacing: float) -> np.ndarray:
    """Points about ``spacing`` apart on the segment from a to b."""
    m = 2 + math.ceil(abs(b - a) / spacing)
    out = a + (b - a) * np.linspace(0.0, 1.0, m)
    out[0], out[-1] = a, b
    return out


def _segment_hits(p: np.ndarray, q: np.ndarray) -> list[tuple[int, float, int, float]]:
    """Proper intersections between two polylines (complex points): (segment of p, t, segment of q, u)."""
    a0, a1 = p[:-1, None], p[1:, None]
    b0, b1 = q[None, :-1], q[None, 1:]
    r, s, w = a1 - a0, b1 - b0, b0 - a0
    den = r.real * s.imag - r.imag * s.real
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w.real * s.imag - w.imag * s.real) / den
        u = (w.real * r.imag - w.imag * r.real) / den
    hit = (den != 0) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    ii, jj = np.nonzero(hit)
    return [(int(i), float(t[i, j]), int(j), float(u[i, j])) for i, j in zip(ii, jj)]


def _smoothstep(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def _gauss(line: np.ndarray, closed: bool, sigma: float) -> np.ndarray:
    """Gaussian smoothing of the points of ``line`` (n, 2) by index; open ends are reflected through
    themselves so that they stay put."""
    half = int(math.ceil(3.0 * sigma))
    kernel = np.exp(-0.5 * (np.arange(-half, half + 1) / sigma) ** 2)
    kernel /= kernel.sum()
    n = len(line)
    if closed:
        idx = np.arange(-half, n + half) % n
        padded = line[idx]
    else:
        k = np.arange(half, 0, -1)
        head = 2.0 * line[0] - line[np.minimum(k, n - 1)]
        k = np.arange(1, half + 1)
        tail = 2.0 * line[-1] - line[np.maximum(n - 1 - k, 0)]
        padded = np.vstack([head, line, tail])
    return np.stack([np.convolve(padded[:, d], kernel, mode="valid") for d in range(2)], axis=1)


def _smoothed(
    polylines: dict[int, np.ndarray],
    closed: dict[int, bool],
    weight: dict[int, np.ndarray],
    sigma: float = 14.0,
) -> dict[int, np.ndarray]:
    """The strands moved towards a smoothed copy (Gaussian twiced, so that loops barely shrink) by the
    fraction ``weight`` of the way at each point."""
    out = {}
    for s, line in polylines.items():
        pts = line[:-1] if closed[s] else line
        g = _gauss(pts, closed[s], sigma)
        target = 2.0 * g - _gauss(g, closed[s], sigma)
        w = weight[s][: len(pts)]
        new = pts + w[:, None] * (target - pts)
        out[s] = np.vstack([new, new[:1]]) if closed[s] else new
    return out


_Span = tuple[int, int, int]  # (strand, first segment, last segment) of a crossing's passage


def _crossings_in(
    polylines: dict[int, np.ndarray],
    closed: dict[int, bool],
    spans: dict[int, tuple[_Span, _Span]],
    signs: Mapping[int, int],
) -> tuple[dict[int, tuple[Passing, Passing]], list[complex]]:
    """The crossings of the polylines: each label's (over, under) passings, found as the one intersection
    between the segments of its over span and its under span, and the points that spoil the drawing
    (intersections elsewhere, crossings drawn twice, too flat or with the wrong sign)."""
    order = sorted(polylines)
    found = find_intersections([polylines[s] for s in order], [closed[s] for s in order])
    owner: dict[tuple[int, int], tuple[int, bool]] = {}  # (strand, segment) -> (label, over?)
    for c, ((so, o0, o1), (su, u0, u1)) in spans.items():
        for k in range(o0, o1 + 1):
            owner[(so, k)] = (c, True)
        for k in range(u0, u1 + 1):
            owner[(su, k)] = (c, False)
    hits: dict[int, list[tuple[Passing, Passing, complex]]] = {}
    bad: list[complex] = []
    for a, b, (x, y) in found:
        a = Passing(order[a.strand], a.segment, a.t)
        b = Passing(order[b.strand], b.segment, b.t)
        oa, ob = owner.get((a.strand, a.segment)), owner.get((b.strand, b.segment))
        if oa is None or ob is None or oa[0] != ob[0] or oa[1] == ob[1]:
            bad.append(complex(x, y))
            continue
        over, under = (a, b) if oa[1] else (b, a)
        hits.setdefault(oa[0], []).append((over, under, complex(x, y)))
    out = {}
    for c in spans:
        got = hits.get(c, [])
        if len(got) != 1:
            bad.extend(h[2] for h in got)
            continue
        over, under, at = got[0]
        lo, lu = polylines[over.strand], polylines[under.strand]
        o = lo[over.segment + 1] - lo[over.segment]
        u = lu[under.segment + 1] - lu[under.segment]
        cross = (o[0] * u[1] - o[1] * u[0]) / (np.hypot(*o) * np.hypot(*u))
        if abs(cross) < 0.34 or (cross > 0) != (signs[c] > 0):  # flatter than 20 degrees, or mirrored
            bad.append(at)
            continue
        out[c] = (over, under)
    if len(out) != len(spans) and not bad:
        bad.append(complex(0.0, 0.0))
    return out, bad


def _smooth_strands(
    cx: _Complex,
    rc: np.ndarray,
    polylines: dict[int, np.ndarray],
    spans: dict[int, tuple[_Span, _Span]],
    signs: Mapping[int, int],
) -> tuple[dict[int, np.ndarray], dict[int, tuple[Passing, Passing]]] | None:
    """Smoothed strands (ends held) and their crossings, backing off near any point where smoothing would
    spoil the drawing; ``None`` when that does not settle."""
    accs = {s: np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(line, axis=0).T))]) for s, line in polylines.items()}
    weight = {}
    for s, acc in accs.items():
        w = np.ones(len(acc))
        if not cx.closed[s]:
            for which, at in (("head", 0.0), ("tail", float(acc[-1]))):
                room = rc[cx.end_vertex[(s, which)]]
                w = np.minimum(w, _smoothstep(np.abs(acc - at) / (2.0 * room)))
        weight[s] = w
    for _ in range(6):
        smooth = _smoothed(polylines, cx.closed, weight)
        found, bad = _crossings_in(smooth, cx.closed, spans, signs)
        if not bad:
            return smooth, found
        for s, line in polylines.items():
            z = line[:, 0] + 1j * line[:, 1]
            step = float(np.median(np.abs(np.diff(z))))
            for at in bad:
                weight[s] = weight[s] * _smoothstep(np.abs(z - at) / (15.0 * step) - 0.5)
    return None


def _component_layout(
    diagram: Diagram, comp: list[int], subdivisions: int
) -> tuple[dict[int, np.ndarray], dict[int, CrossingPlace], dict[tuple[int, str], EndPlace]]:
    cx = _build_complex(diagram, comp, subdivisions)
    zc, rc = _packed_circles(cx)

    def touch(v: int, w: int) -> complex:
        if v > w:
            v, w = w, v
        return zc[v] + (zc[w] - zc[v]) * (rc[v] / (rc[v] + rc[w]))

    # out-of-view ends on the outer face leave the unit disk: from the end circle's tangency with the unit
    # circle the strand goes straight out, where nothing else is drawn
    rim = {v for t in cx.triangles if cx.outer in t for v in t}
    out_of_view = {
        v
        for (s, which), v in cx.end_vertex.items()
        if _end_kind(diagram.strands, head_dart(s) if which == "head" else tail_dart(s)) is End.OUT_OF_VIEW
    }

    # their directions fan out a little where ends sit close together on the rim (order kept)
    leaving = sorted((float(np.angle(zc[v])), v) for v in out_of_view if v in rim)
    theta = np.array([a for a, _v in leaving])
    phi = theta.copy()
    for _ in range(60 if len(phi) > 1 else 0):
        gap = (np.roll(phi, -1) - phi) % _TWO_PI
        push = np.maximum(0.5 - gap, 0.0) * 0.25
        phi = np.clip(phi - push + np.roll(push, 1), theta - 0.3, theta + 0.3)
    heading = {v: phi[i] for i, (_a, v) in enumerate(leaving)}

    def end_piece(v: int, inner: int, spacing: float) -> np.ndarray:
        if v not in heading:
            return _line(zc[v], touch(v, inner), spacing)
        edge = zc[v] / abs(zc[v])
        far = 1.4 * complex(math.cos(heading[v]), math.sin(heading[v]))
        # a quadratic Bezier leaving the rim radially: its control triangle lies beyond the rim's tangent
        t = np.linspace(1.0, 0.0, 16)[:, None]
        out = ((1 - t) ** 2 * edge + 2 * t * (1 - t) * (1.2 * edge) + t**2 * far).ravel()
        out[-1] = edge
        return np.concatenate([out, _geodesic(zc[v], rc[v], edge, touch(v, inner), spacing)[1:]])

    pieces: dict[tuple[int, int], np.ndarray] = {}
    for s, seq in cx.paths.items():
        m = len(seq)
        for i, v in enumerate(seq):
            spacing = min(0.2 * rc[v], 0.03)
            if not cx.closed[s] and i == 0:
                pieces[(s, i)] = end_piece(v, seq[1], spacing)
            elif not cx.closed[s] and i == m - 1:
                pieces[(s, i)] = end_piece(v, seq[i - 1], spacing)[::-1]
            else:
                prev, nxt = seq[(i - 1) % m], seq[(i + 1) % m]
                pieces[(s, i)] = _geodesic(zc[v], rc[v], touch(v, prev), touch(v, nxt), spacing)
    # in a crossing's circle the two geodesics cross once; straight chords (which must) if they do not
    for c in cx.crossing_vertex:
        po, pu = pieces[cx.over_in[c]], pieces[cx.under_in[c]]
        if len(_segment_hits(po, pu)) != 1:
            pieces[cx.over_in[c]], pieces[cx.under_in[c]] = _line(po[0], po[-1], 1.0), _line(pu[0], pu[-1], 1.0)
    # assemble the strands
    polylines: dict[int, np.ndarray] = {}
    offset: dict[tuple[int, int], int] = {}
    for s, seq in cx.paths.items():
        pts: list[complex] = []
        for i in range(len(seq)):
            piece = pieces[(s, i)]
            first = 1 if pts else 0
            offset[(s, i)] = len(pts) - first
            pts.extend(piece[first:])
        if cx.closed[s]:
            pts[-1] = pts[0]
        arr = np.array(pts)
        polylines[s] = np.stack([arr.real, arr.imag], axis=1)
    spans = {}
    for c in cx.crossing_vertex:
        (so, io), (su, iu) = cx.over_in[c], cx.under_in[c]
        o0, u0 = offset[(so, io)], offset[(su, iu)]
        spans[c] = (
            (so, o0, o0 + len(pieces[(so, io)]) - 2),
            (su, u0, u0 + len(pieces[(su, iu)]) - 2),
        )
    signs = {c: int(diagram.sign(c)) for c in cx.crossing_vertex}
    result = _smooth_strands(cx, rc, polylines, spans, signs)
    if result is None:
        found, bad = _crossings_in(polylines, cx.closed, spans, signs)
        if bad:
            raise GeometryError("the circle-packing drawing is not planar; this is a bug in knotcore.layout")
    else:
        polylines, found = result
    # an affine stretch of the short axis (planarity and signs survive it) keeps pictures from being flat
    spread = np.concatenate(list(polylines.values())).std(axis=0)
    if spread[1] < 0.75 * spread[0]:
        stretch = min(0.75 * spread[0] / max(spread[1], 1e-12), 2.0)
        polylines = {s: line * np.array([1.0, stretch]) for s, line in polylines.items()}
    crossings = {}
    for c, v in cx.crossing_vertex.items():
        over, under = found[c]
        line = polylines[over.strand]
        pt = line[over.segment] + over.t * (line[over.segment + 1] - line[over.segment])
        crossings[c] = CrossingPlace((float(pt[0]), float(pt[1])), over, under, float(rc[v]))
    ends = {}
    for (s, which), v in cx.end_vertex.items():
        line = polylines[s]
        tip = line[0] if which == "head" else line[-1]
        back = line[min(3, len(line) - 1)] if which == "head" else line[max(len(line) - 4, 0)]
        d = (tip - back) / np.hypot(*(tip - back))
        room = 0.25 if v in rim and v in out_of_view else float(rc[v])  # out there nothing else is drawn
        ends[(s, which)] = EndPlace((float(tip[0]), float(tip[1])), (float(d[0]), float(d[1])), room)
    return polylines, crossings, ends


def _empty_strand(closed: bool) -> tuple[np.ndarray, dict[str, EndPlace]]:
    """A strand without crossings: a unit-diameter circle, or a gentle arc one unit long."""
    if closed:
        t = np.linspace(0.0, _TWO_PI, 65)
        line = 0.5 * np.stack([np.cos(t), np.sin(t)], axis=1)
        line[-1] = line[0]
        return line, {}
    x = np.linspace(-0.5, 0.5, 33)
    line = np.stack([x, 0.12 * np.sin(math.pi * x / 0.5)], axis=1)
    ends = {}
    for which, tip, prev in (("head", line[0], line[1]), ("tail", line[-1], line[-2])):
        d = (tip - prev) / np.hypot(*(tip - prev))
        ends[which] = EndPlace((float(tip[0]), float(tip[1])), (float(d[0]), float(d[1])), 0.2)
    return line, ends


def layout(diagram: Diagram, *, subdivisions: int | None = None) -> Layout:
    """A planar drawing of ``diagram`` (see the module docstring for the method).

    An unsigned diagram is realized first (:func:`knotcore.planarity.realize`); the layout's ``diagram`` is
    the signed one that was drawn. ``subdivisions`` is the number of extra circles on each edge (default:
    2 up to 60 crossings, then 1); more make rounder strands and a larger packing to solve.
    """
    signed = realize(diagram)
    n_cross = len(signed)
    k = subdivisions if subdivisions is not None else (2 if n_cross <= 60 else 1)
    if k < 1:
        raise GeometryError(f"subdivisions must be at least 1, got {k}")
    strands = signed.strands
    polylines: dict[int, np.ndarray] = {}
    crossings: dict[int, CrossingPlace] = {}
    ends: dict[tuple[int, str], EndPlace] = {}
    cursor = 0.0
    for comp in signed.components():
        n_here = sum(len(strands[s].passages) for s in comp) // 2
        if n_here == 0:
            (s,) = comp
            line, end_places = _empty_strand(strands[s].closed)
            part_lines, part_cross = {s: line}, {}
            part_ends = {(s, w): e for w, e in end_places.items()}
            scale = 1.0
        else:
            part_lines, part_cross, part_ends = _component_layout(signed, comp, k)
            scale = math.sqrt(n_here / 3.0) if n_here > 3 else 1.0
        pts = np.concatenate(list(part_lines.values()))
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        shift = np.array([cursor - lo[0] * scale, -0.5 * (lo[1] + hi[1]) * scale])
        cursor += (hi[0] - lo[0]) * scale + 0.4
        for s, line in part_lines.items():
            polylines[s] = line * scale + shift
        for c, place in part_cross.items():
            pt = np.array(place.point) * scale + shift
            crossings[c] = CrossingPlace((float(pt[0]), float(pt[1])), place.over, place.under, place.room * scale)
        for key, e in part_ends.items():
            pt = np.array(e.point) * scale + shift
            ends[key] = EndPlace((float(pt[0]), float(pt[1])), e.direction, e.room * scale)
    ordered = tuple(polylines[s] for s in range(len(strands)))
    return Layout(signed, ordered, {c: crossings[c] for c in signed.crossings}, ends)
