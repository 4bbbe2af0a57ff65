"""Planar layouts of diagrams: a circle packing of the combinatorial map, relaxed, drawn as smooth strands.

:func:`layout` turns a diagram into 2D polylines (one per strand, y up) whose only intersections are the
diagram's crossings, one transversal intersection each, with the cyclic order (and so the sign) that the
map says. The method, per connected component:

1. Subdivide every edge of the map (crossings and ends are its vertices) so that no loops or multiple
   edges remain (a loop, the edge of an R1 kink, gets five new vertices, so that the kink has room).
   Triangulate every face: a strip of triangles from its boundary walk (which may visit a vertex twice,
   at a dangling end or a cut vertex) to a new simple cycle, then cycles six shorter each, as in a
   hexagonal grid, then a centre vertex. With about six neighbours per vertex everywhere the packing's
   circles come out of comparable size, also next to ends and along dangling pieces of strand. The
   outer face is one that holds an out-of-view end if any, else the one with most edges.
2. Pack the triangulation with circles (Koebe-Andreev-Thurston): tangent circles for adjacent vertices.
   Newton's method on the log-radii (the angle-sum equations are the gradient of a concave function;
   each step is a conjugate-gradient solve) with one triangle held fixed; the circles are laid out
   triangle by triangle, an inversion makes the outer face's centre circle the outside of the unit disk,
   and disk automorphisms centre the strands. The circles' centres, joined along the strands, are a
   straight-line plane graph of the strands: their crossings are its degree-four nodes.
3. Relax that graph with forces (springs, repulsion between nodes and between nodes and edges, straight
   strands, right angles at crossings, out-of-view ends pushed out), in the manner of ImPrEd: every step
   is checked exactly for a node passing through an edge and shortened where one would, so the graph
   stays plane with the same embedding. Crossings get comparable room, kinks open into loops, tiny
   regions grow and huge ones shrink (a node's step is a fraction of its own edges' length).
4. Draw: out-of-view ends in the outer face go on straight to the frame of the picture where their way
   is free; at each crossing the four edges are cut at one distance and joined by two chords of that
   circle, which cross once; the strands are resampled evenly, smoothed (a twiced Gaussian along each
   strand, ends held) and kept only where an exact intersection check finds every crossing once,
   transversal, with its sign, and nothing else; near any stray intersection the smoothing is backed
   off, and the unsmoothed drawing, plane by construction, is the fallback.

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
# the complex that is packed
_SUBDIVISIONS = 2  # strand vertices added on each edge by default, up to 60 crossings (then 1)
_END_CAP = 3  # new vertices facing an end in the strip around its face: room for the end
# the relaxation, in median edge lengths of the packing's strand graph
_REST = (0.8, 1.5)  # edges are pulled towards their length in the packing, clamped to this range
_REACH = 1.3  # nodes closer than this repel
_EDGE_REACH = 0.8  # nodes and edges closer than this repel
_ANGLE = 0.5  # how hard the edges at a crossing turn apart where closer than a right angle
_OUTWARD = 0.25  # the push outwards on out-of-view ends in the outer face
_T0 = 0.15  # a node's step is at most this fraction of its size, cooling to 0.03 at the end
_LONG = 0.5  # a node's size: the lengths of its shortest and longest edge, geometrically averaged
_EPOCHS = 20  # epochs, plus _PER_OCTAVE for each factor 2 between the longest and the shortest edge
_PER_OCTAVE = 1.0
_COOL = 12  # the last epochs cool
_STEPS = 2  # steps per epoch (the pairs that may meet in an epoch are found at its start)
_STOP = 2e-3  # done when no node moves more than this fraction of its size in an epoch
_BRUTE = 60_000  # pair searches over at most this many pairs try them all
# the drawing
_UNIT = 0.3  # the median edge length of the relaxed graph, in layout units
_SPACING = 0.125  # the distance of the polylines' points, in edge lengths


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
    outer_ends: set[int]  # the end vertices in the outer face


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
    end_verts = {vid[("e", e)] for e in end_darts}

    def vert(d: int) -> int:
        return vid[("x", d >> 2)] if d >= 0 else vid[("e", d)]

    darts = [4 * c + r for c in labels for r in range(4)] + end_darts
    sub: dict[int, list[int]] = {}
    for d in darts:
        if _is_from(d):
            m = subdivisions if vert(d) != vert(twin[d]) else max(subdivisions, 5)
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
        """Triangulate a face from its boundary walk; returns its centre vertex.

        A strip of triangles joins the walk to a new cycle (one new vertex facing each vertex of the walk,
        ``_END_CAP`` facing an end): a walk that visits a vertex twice (a dangling end, a cut vertex)
        needs no special care, the new cycle is simple. Then cycles six shorter each, as in a hexagonal
        grid, and a centre vertex: with about six neighbours everywhere the circles of the packing come
        out of comparable size, also along dangling pieces of strand, instead of shrinking
        exponentially where a face's centre would have dozens of neighbours."""
        nonlocal n
        slots = []
        for v in walk:
            w = _END_CAP if v in end_verts else 1
            slots.append(list(range(n, n + w)))
            n += w
        for i, v in enumerate(walk):
            j = (i + 1) % len(walk)
            g = slots[j][0]
            triangles.append((v, walk[j], g))
            triangles.append((v, g, slots[i][-1]))
            triangles.extend((v, slots[i][k + 1], slots[i][k]) for k in range(len(slots[i]) - 1))
        ring = [v for slot in slots for v in slot]
        while len(ring) > 12:
            p, q = len(ring), len(ring) - 6
            inner = list(range(n, n + q))
            n += q
            at = [i * q // p for i in range(p + 1)]
            for i in range(p):
                b0, b1 = inner[at[i] % q], inner[at[i + 1] % q]
                triangles.append((ring[i], ring[(i + 1) % p], b1))
                if b1 != b0:
                    triangles.append((ring[i], b1, b0))
            ring = inner
        centre = n
        n += 1
        for i in range(len(ring)):
            triangles.append((ring[i], ring[(i + 1) % len(ring)], centre))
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
    outer_ends = {vid[("e", e)] for e in end_darts if faces.face_of[e] == outer_face}
    return _Complex(n, triangles, outer, paths, closed, crossing_vertex, over_in, under_in, end_vertex, outer_ends)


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
    # centre the strands with disk automorphisms (the conformal barycentre of their circles)
    on_strands = np.array(sorted({v for seq in cx.paths.values() for v in seq}))
    focus = on_strands
    inner = np.ones(cx.n, dtype=bool)
    inner[cx.outer] = False
    for _ in range(40):
        m = zc[focus].mean()
        if abs(m) < 1e-6:
            break
        zc[inner], rc[inner] = _mobius_circles(zc[inner], rc[inner], m)
    # principal axis horizontal
    pts = zc[on_strands]
    cov = np.cov(np.stack([pts.real, pts.imag]))
    evals, evecs = np.linalg.eigh(cov)
    axis = complex(evecs[0, 1], evecs[1, 1])
    zc = zc * np.conj(axis) / abs(axis)
    return zc, rc


# --------------------------------------------------------------------------------------------------
# the strands as a plane graph, relaxed


@dataclass
class _Graph:
    """The strands of one component as a straight-line plane graph: its nodes are the strand vertices of
    the complex (crossings, subdivisions, ends), its edges the pieces of strand between them."""

    pos: np.ndarray  # (V, 2) node positions
    edges: np.ndarray  # (E, 2) node pairs
    bends: np.ndarray  # (B, 3) consecutive nodes (before, at, after) along a strand
    crossings: np.ndarray  # (C, 5) per crossing: over before, crossing, over after, under before, under after
    labels: list[int]  # the crossing of each row of ``crossings``
    paths: dict[int, list[int]]  # strand -> nodes along it (cyclic for closed strands)
    closed: dict[int, bool]
    ends: dict[tuple[int, str], int]  # (strand, "head" | "tail") -> node
    leaving: list[int]  # nodes of out-of-view ends in the outer face: they leave the picture


def _strand_graph(cx: _Complex, zc: np.ndarray, strands: tuple) -> _Graph:
    """The strands of the complex as a plane graph, each node at the centre ``zc`` of its circle."""
    verts = sorted({v for seq in cx.paths.values() for v in seq})
    node = {v: i for i, v in enumerate(verts)}
    pos = np.stack([zc[verts].real, zc[verts].imag], axis=1)
    edges: set[tuple[int, int]] = set()
    bends = []
    paths = {}
    for s, seq in cx.paths.items():
        p = [node[v] for v in seq]
        paths[s] = p
        m = len(p)
        for i in range(m if cx.closed[s] else m - 1):
            a, b = p[i], p[(i + 1) % m]
            edges.add((min(a, b), max(a, b)))
        for i in range(0 if cx.closed[s] else 1, m if cx.closed[s] else m - 1):
            bends.append((p[i - 1], p[i], p[(i + 1) % m]))
    labels = sorted(cx.crossing_vertex)
    rows = []
    for c in labels:
        row = []
        for s, i in (cx.over_in[c], cx.under_in[c]):
            p = paths[s]
            row.append((p[i - 1], p[i], p[(i + 1) % len(p)]))
        (a, x, b), (c_, _x, d) = row
        rows.append((a, x, b, c_, d))
    ends = {key: node[v] for key, v in cx.end_vertex.items()}
    leaving = [
        node[v]
        for (s, which), v in cx.end_vertex.items()
        if v in cx.outer_ends
        and _end_kind(strands, head_dart(s) if which == "head" else tail_dart(s)) is End.OUT_OF_VIEW
    ]
    return _Graph(
        pos,
        np.array(sorted(edges), dtype=np.int64).reshape(-1, 2),
        np.array(bends, dtype=np.int64).reshape(-1, 3),
        np.array(rows, dtype=np.int64).reshape(-1, 5),
        labels,
        paths,
        dict(cx.closed),
        ends,
        leaving,
    )


def _close_pairs(pts: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """The pairs of points closer than ``radius``, each unordered pair once (a grid of ``radius`` cells)."""
    n = len(pts)
    none = np.zeros(0, dtype=np.int64)
    if n < 2:
        return none, none
    if n * n <= _BRUTE // 4:
        i, j = np.triu_indices(n, 1)
        d = pts[i] - pts[j]
        keep = (d * d).sum(axis=1) < radius * radius
        return i[keep], j[keep]
    cell = np.floor((pts - pts.min(axis=0)) / radius).astype(np.int64)
    ny = int(cell[:, 1].max()) + 3
    key = (cell[:, 0] + 1) * ny + (cell[:, 1] + 1)
    order = np.argsort(key, kind="stable")
    skey = key[order]
    out_i, out_j = [none], [none]
    for dx, dy in ((0, 0), (1, -1), (1, 0), (1, 1), (0, 1)):
        target = skey + dx * ny + dy
        hi = np.searchsorted(skey, target, "right")
        lo = np.arange(1, n + 1) if dx == dy == 0 else np.searchsorted(skey, target, "left")
        count = np.maximum(hi - lo, 0)
        total = int(count.sum())
        if total == 0:
            continue
        a = np.repeat(np.arange(n), count)
        b = lo[a] + np.arange(total) - np.repeat(np.cumsum(count) - count, count)
        i, j = order[a], order[b]
        d = pts[i] - pts[j]
        keep = (d * d).sum(axis=1) < radius * radius
        out_i.append(i[keep])
        out_j.append(j[keep])
    return np.concatenate(out_i), np.concatenate(out_j)


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = np.clip(((p - a) * ab).sum(axis=1) / np.maximum((ab * ab).sum(axis=1), 1e-300), 0.0, 1.0)
    return np.hypot(*(p - a - t[:, None] * ab).T)


def _pairs_between(a: np.ndarray, b: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """The pairs (i, j) with ``a[i]`` closer than ``radius`` to ``b[j]`` (a grid of ``radius`` cells)."""
    none = np.zeros(0, dtype=np.int64)
    if len(a) == 0 or len(b) == 0:
        return none, none
    origin = np.minimum(a.min(axis=0), b.min(axis=0))
    ca = np.floor((a - origin) / radius).astype(np.int64)
    cb = np.floor((b - origin) / radius).astype(np.int64)
    ny = int(max(ca[:, 1].max(), cb[:, 1].max())) + 3
    order = np.argsort((cb[:, 0] + 1) * ny + (cb[:, 1] + 1), kind="stable")
    skey = ((cb[:, 0] + 1) * ny + (cb[:, 1] + 1))[order]
    key = (ca[:, 0] + 1) * ny + (ca[:, 1] + 1)
    out_i, out_j = [none], [none]
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            target = key + dx * ny + dy
            lo = np.searchsorted(skey, target, "left")
            count = np.searchsorted(skey, target, "right") - lo
            total = int(count.sum())
            if total == 0:
                continue
            i = np.repeat(np.arange(len(a)), count)
            j = order[lo[i] + np.arange(total) - np.repeat(np.cumsum(count) - count, count)]
            d = a[i] - b[j]
            keep = (d * d).sum(axis=1) < radius * radius
            out_i.append(i[keep])
            out_j.append(j[keep])
    return np.concatenate(out_i), np.concatenate(out_j)


def _proxies(a: np.ndarray, b: np.ndarray, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Points along the segments a[k]-b[k] at most ``spacing`` apart (and from the ends), with their segment."""
    m = np.maximum(np.ceil(np.hypot(*(b - a).T) / spacing).astype(np.int64), 1)
    of = np.repeat(np.arange(len(a)), m)
    k = np.arange(int(m.sum())) - np.repeat(np.cumsum(m) - m, m)
    return a[of] + ((k + 0.5) / m[of])[:, None] * (b - a)[of], of


def _clearances(pos: np.ndarray, edges: np.ndarray, start: float) -> np.ndarray:
    """Per node, the distance to the nearest edge not incident to it, exact at every scale: the search
    radius r grows fourfold from ``start`` until every node has found an edge within r (an edge within r
    of a point has a proxy point within 1.25 r of it when its proxies are at most r / 2 apart)."""
    n = len(pos)
    a, b = pos[edges[:, 0]], pos[edges[:, 1]]
    own = np.full(n, np.inf)
    span = float(np.ptp(pos, axis=0).max()) or 1.0
    r = start
    todo = np.arange(n)
    while len(todo):
        pts, of = _proxies(a, b, 0.5 * r)
        i, j = _pairs_between(pos[todo], pts, 1.25 * r)
        v, e = todo[i], of[j]
        keep = (edges[e, 0] != v) & (edges[e, 1] != v)
        v, e = v[keep], e[keep]
        np.minimum.at(own, v, _point_segment_distance(pos[v], a[e], b[e]))
        todo = np.flatnonzero(own >= r)
        if r > 2.0 * span:
            break
        r *= 4.0
    return np.minimum(own, r)


def _near_pairs(pos: np.ndarray, edges: np.ndarray, reach: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The pairs (node, edge not incident to it) closer than the largest ``reach`` of the three nodes, and
    maybe some more, some maybe twice. Small graphs: all pairs. Else level by level, the search radius r
    growing fourfold: a node looks at the edges of its own level or below, an edge at all nodes (its
    proxies are at most r / 2 apart)."""
    n = len(pos)
    e0, e1 = edges[:, 0], edges[:, 1]
    if n * len(edges) <= _BRUTE:
        v, e = np.divmod(np.arange(n * len(edges)), len(edges))
        keep = (e0[e] != v) & (e1[e] != v)
        v, e = v[keep], e[keep]
        d = _point_segment_distance(pos[v], pos[e0[e]], pos[e1[e]])
        keep = d < np.maximum(reach[v], np.maximum(reach[e0[e]], reach[e1[e]]))
        return v[keep], e[keep]
    base = float(max(reach.min(), 1e-300))
    level_v = np.maximum(np.ceil(np.log(reach / base) / math.log(4.0) - 1e-9), 0).astype(np.int64)
    level_e = np.maximum(level_v[e0], level_v[e1])
    a, b = pos[e0], pos[e1]
    everything = np.arange(n)
    out_v, out_e = [np.zeros(0, dtype=np.int64)], [np.zeros(0, dtype=np.int64)]
    for k in np.unique(np.concatenate([level_v, level_e])).tolist():
        r = base * 4.0**k
        for nodes, es in (
            (np.flatnonzero(level_v == k), np.flatnonzero(level_e <= k)),
            (everything, np.flatnonzero(level_e == k)),
        ):
            if len(nodes) == 0 or len(es) == 0:
                continue
            pts, of = _proxies(a[es], b[es], 0.5 * r)
            i, j = _pairs_between(pos[nodes], pts, 1.25 * r)
            v, e = nodes[i], es[of[j]]
            keep = (e0[e] != v) & (e1[e] != v)
            out_v.append(v[keep])
            out_e.append(e[keep])
    return np.concatenate(out_v), np.concatenate(out_e)


def _cross2(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    return p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0]


def _collisions(pos: np.ndarray, step: np.ndarray, edges: np.ndarray, v: np.ndarray, e: np.ndarray) -> np.ndarray:
    """Which pairs (node v, edge e) meet while every node moves straight by ``step``, or end up closer than
    half their distance. The node lies on the edge's line where the quadratic
    cross(a(t) - u(t), b(t) - u(t)) vanishes; it meets the edge if it is then between the edge's ends."""
    e0, e1 = edges[e, 0], edges[e, 1]
    p0, q0 = pos[e0] - pos[v], pos[e1] - pos[v]
    p1, q1 = step[e0] - step[v], step[e1] - step[v]
    c = _cross2(p0, q0)
    b = _cross2(p0, q1) + _cross2(p1, q0)
    a = _cross2(p1, q1)
    size = np.maximum(np.abs(a) + np.abs(b) + np.abs(c), 1e-300)
    quadratic = np.abs(a) > 1e-12 * size
    disc = b * b - 4.0 * a * c
    root = np.sqrt(np.maximum(disc, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        # the two roots of a t^2 + b t + c, computed stably, or the root of b t + c
        half = -0.5 * (b + np.where(b >= 0.0, root, -root))
        t1 = np.where(quadratic, half / a, -c / b)
        t2 = np.where(quadratic, c / half, np.nan)
    # on the edge's line all along (no relative motion across it): meeting if between its ends
    pq0 = q0 - p0
    s0 = -(p0 * pq0).sum(axis=1) / np.maximum((pq0 * pq0).sum(axis=1), 1e-300)
    hit = (a == 0.0) & (b == 0.0) & (c == 0.0) & (s0 >= -1e-9) & (s0 <= 1.0 + 1e-9)
    for t in (t1, t2):
        ok = np.isfinite(t) & (t >= -1e-9) & (t <= 1.0 + 1e-9) & ((disc >= 0.0) | ~quadratic)
        tt = np.clip(np.where(ok, t, 0.0), 0.0, 1.0)[:, None]
        p, q = p0 + tt * p1, q0 + tt * q1
        pq = q - p
        s = -(p * pq).sum(axis=1) / np.maximum((pq * pq).sum(axis=1), 1e-300)
        hit |= ok & (s >= -1e-9) & (s <= 1.0 + 1e-9)
    before = _point_segment_distance(pos[v], pos[e0], pos[e1])
    after = _point_segment_distance(pos[v] + step[v], pos[e0] + step[e0], pos[e1] + step[e1])
    return hit | (after < 0.5 * before)


def _bincount2(index: np.ndarray, values: np.ndarray, n: int) -> np.ndarray:
    return np.stack([np.bincount(index, values[:, 0], n), np.bincount(index, values[:, 1], n)], axis=1)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.hypot(*v.T), 1e-12)[:, None]


def _relax(g: _Graph, *, steps: int = _STEPS) -> np.ndarray:
    """Node positions after a planarity-preserving force-directed relaxation (in the manner of ImPrEd),
    in units of the median edge length.

    Forces: springs towards each edge's length in the packing, clamped to ``_REST`` (tiny features grow,
    long edges shorten), repulsion between nodes closer than ``_REACH`` (not between an edge's ends, nor
    between the over and the under neighbours of a crossing) and between nodes and edges closer than
    ``_EDGE_REACH``, a pull of each node towards the midpoint of its neighbours along the strand, a turn
    apart of the edges at a crossing that are closer than a right angle, and a push outwards on
    out-of-view ends in the outer face. A node's step is at most a fraction of its size (its edges'
    lengths), so that features of any size grow or shrink geometrically.

    Planarity: every step is checked exactly for a node passing through an edge (:func:`_collisions`, on
    the pairs :func:`_near_pairs` finds close enough to meet in the epoch), and the steps of the nodes of
    such pairs are halved until none does. Two segments that come to intersect touch first with an end of
    one on the other, so no intersection appears, and the rotation at every node (with it the embedding,
    the faces and the crossing signs) stays as it was.
    """
    pos = g.pos.copy()
    n = len(pos)
    e0, e1 = g.edges[:, 0], g.edges[:, 1]
    length = np.hypot(*(pos[e1] - pos[e0]).T)
    unit = float(np.median(length))
    pos /= unit
    rest = np.clip(length / unit, *_REST)
    # pairs that do not repel: the ends of an edge, and a crossing's over and under neighbours
    xa, xx, xb, xc, xd = g.crossings.T
    quiet = [np.minimum(e0, e1) * n + np.maximum(e0, e1)]
    for u in (xa, xb):
        for w in (xc, xd):
            quiet.append(np.minimum(u, w) * n + np.maximum(u, w))
    quiet_keys = np.unique(np.concatenate(quiet))
    b0, b1, b2 = g.bends.T
    leaving = np.array(g.leaving, dtype=np.int64)
    temperature = _T0
    # features far apart in size need more epochs to grow or shrink
    spread = math.log2(max(float(length.max() / max(length.min(), 1e-300)), 1.0))
    epochs = int(min(_EPOCHS + _PER_OCTAVE * spread, 3 * _EPOCHS))
    for epoch in range(epochs):
        ln = np.hypot(*(pos[e1] - pos[e0]).T)
        short, long = np.full(n, np.inf), np.zeros(n)
        np.minimum.at(short, e0, ln)
        np.minimum.at(short, e1, ln)
        np.maximum.at(long, e0, ln)
        np.maximum.at(long, e1, ln)
        scale = short ** (1.0 - _LONG) * long**_LONG
        limit = temperature * scale
        # the pairs that may meet within the epoch (each node moves at most steps * limit), and the
        # pairs close enough to repel
        cv, ce = _near_pairs(pos, g.edges, np.maximum(2.0 * steps * limit, _EDGE_REACH))
        apart = _point_segment_distance(pos[cv], pos[e0[ce]], pos[e1[ce]])
        key = np.unique(cv[apart < _EDGE_REACH] * len(e0) + ce[apart < _EDGE_REACH])
        nv, ne = key // len(e0), key % len(e0)
        pi, pj = _close_pairs(pos, _REACH + 1.0)
        key = np.minimum(pi, pj) * n + np.maximum(pi, pj)
        at = np.minimum(np.searchsorted(quiet_keys, key), len(quiet_keys) - 1)
        loud = quiet_keys[at] != key
        pi, pj = pi[loud], pj[loud]
        start = pos.copy()
        for _step in range(steps):
            # every force term as (node, vector) rows, summed per node at the end
            at_list, push = [], []
            d = pos[e1] - pos[e0]
            ln = np.maximum(np.hypot(*d.T), 1e-300)
            f = ((ln - rest) / ln)[:, None] * d  # springs
            at_list += [e0, e1]
            push += [f, -f]
            d = pos[pj] - pos[pi]
            ln = np.maximum(np.hypot(*d.T), 1e-300)
            f = (0.5 * np.maximum(1.0 / ln - 1.0 / _REACH, 0.0) / ln)[:, None] * d  # node repulsion
            at_list += [pj, pi]
            push += [f, -f]
            at_list.append(b1)  # towards the midpoint of the neighbours along the strand
            push.append(0.5 * (0.5 * (pos[b0] + pos[b2]) - pos[b1]))
            ea, eb = pos[e0[ne]], pos[e1[ne]]  # nodes and the edges near them push each other apart
            ab = eb - ea
            t = np.clip(((pos[nv] - ea) * ab).sum(axis=1) / np.maximum((ab * ab).sum(axis=1), 1e-300), 0.0, 1.0)
            d = pos[nv] - ea - t[:, None] * ab
            ln = np.maximum(np.hypot(*d.T), 1e-300)
            f = (0.3 * np.maximum(1.0 / ln - 1.0 / _EDGE_REACH, 0.0) / ln)[:, None] * d
            at_list += [nv, e0[ne], e1[ne]]
            push += [f, -(1.0 - t)[:, None] * f, -t[:, None] * f]
            if len(xx):  # the four edges at a crossing turn apart where they are closer than a right angle
                rays = np.stack([pos[q] - pos[xx] for q in (xa, xc, xb, xd)], axis=1)  # (C, 4, 2)
                angle = np.arctan2(rays[..., 1], rays[..., 0])
                order = np.argsort(angle, axis=1)
                turn = np.take_along_axis(angle, order, axis=1)
                gap = (np.roll(turn, -1, axis=1) - turn) % _TWO_PI
                lack = _ANGLE * np.maximum(0.5 * math.pi - gap, 0.0)  # between ray k and the next one
                spin = np.roll(lack, 1, axis=1) - lack  # counter-clockwise for the later ray of a gap
                ends = np.take_along_axis(np.stack([xa, xc, xb, xd], axis=1), order, axis=1)
                sorted_rays = np.take_along_axis(rays, order[..., None], axis=1)
                normal = np.stack([-sorted_rays[..., 1], sorted_rays[..., 0]], axis=-1)
                at_list.append(ends.ravel())
                push.append((spin[..., None] * normal).reshape(-1, 2))
            if len(leaving):
                at_list.append(leaving)
                push.append(_OUTWARD * _unit(pos[leaving] - pos.mean(axis=0)))
            force = _bincount2(np.concatenate(at_list), np.concatenate(push), n)
            step = 0.2 * force
            size = np.maximum(np.hypot(*step.T), 1e-300)
            step *= np.minimum(1.0, limit / size)[:, None]
            # no node may pass through an edge: halve the steps of the nodes of pairs that would meet
            # (a pair whose distance, less what its nodes moved so far, exceeds twice their steps is safe)
            gone = np.hypot(*(pos - start).T)
            slack = apart - gone[cv] - np.maximum(gone[e0[ce]], gone[e1[ce]])
            for attempt in range(40):
                size = np.hypot(*step.T)
                risky = slack < 2.0 * (size[cv] + np.maximum(size[e0[ce]], size[e1[ce]]))
                hit = _collisions(pos, step, g.edges, cv[risky], ce[risky])
                if not hit.any():
                    break
                hv, he = cv[risky][hit], ce[risky][hit]
                stuck = np.unique(np.concatenate([hv, e0[he], e1[he]]))
                step[stuck] *= 0.5 if attempt < 10 else 0.0
            else:
                step[:] = 0.0
            pos = pos + step
        if epoch >= epochs - _COOL:
            temperature = max(0.9 * temperature, 0.03)
        if float((np.hypot(*(pos - start).T) / np.maximum(scale, 1e-300)).max()) < _STOP:
            break
    return pos


def _segment_distances(p: np.ndarray, q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The distance between the segment p-q and each segment a[k]-b[k] (zero where they cross)."""
    n = len(a)
    pp, qq = np.repeat(p[None], n, axis=0), np.repeat(q[None], n, axis=0)
    d = np.minimum.reduce(
        [
            _point_segment_distance(a, pp, qq),
            _point_segment_distance(b, pp, qq),
            _point_segment_distance(pp, a, b),
            _point_segment_distance(qq, a, b),
        ]
    )
    along = qq - pp
    side_a, side_b = _cross2(along, a - pp), _cross2(along, b - pp)
    side_p, side_q = _cross2(b - a, pp - a), _cross2(b - a, qq - a)
    crossing = (side_a * side_b <= 0.0) & (side_p * side_q <= 0.0)
    return np.where(crossing, 0.0, d)


def _exits(g: _Graph, pos: np.ndarray) -> dict[int, np.ndarray]:
    """For each leaving end, a point on the frame (the nodes' bounding box, widened by 0.6) that a straight
    piece from the end reaches without coming within 0.3 of anything else: straight on, else turned
    towards the nearest side of the frame; ends whose way out is blocked stay where they are."""
    lo, hi = pos.min(axis=0) - 0.6, pos.max(axis=0) + 0.6
    neighbour = {}
    for e0, e1 in g.edges.tolist():
        neighbour.setdefault(e0, []).append(e1)
        neighbour.setdefault(e1, []).append(e0)
    out: dict[int, np.ndarray] = {}
    for v in g.leaving:
        tip = pos[v]
        (w,) = neighbour[v]
        ahead = _unit((tip - pos[w])[None])[0]
        side = int(np.argmin(np.concatenate([tip - lo, hi - tip])))  # left, bottom, right, top
        normal = np.zeros(2)
        normal[side % 2] = -1.0 if side < 2 else 1.0
        others = (g.edges[:, 0] != v) & (g.edges[:, 1] != v)
        seg_a = np.concatenate([pos[g.edges[others, 0]]] + [pos[u][None] for u in out])
        seg_b = np.concatenate([pos[g.edges[others, 1]]] + [p[None] for p in out.values()])
        for direction in (ahead, _unit((ahead + normal)[None])[0], normal):
            with np.errstate(divide="ignore", invalid="ignore"):
                t = np.where(
                    direction > 1e-12,
                    (hi - tip) / direction,
                    np.where(direction < -1e-12, (lo - tip) / direction, np.inf),
                )
            far = tip + float(t.min()) * direction
            if float(_segment_distances(tip, far, seg_a, seg_b).min()) > 0.3:
                out[v] = far
                break
    return out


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
    flattest: float = 0.34,
) -> tuple[dict[int, tuple[Passing, Passing]], list[complex]]:
    """The crossings of the polylines: each label's (over, under) passings, found as the one intersection
    between the segments of its over span and its under span, and the points that spoil the drawing
    (intersections elsewhere, crossings drawn twice, with the wrong sign or with the sine of their angle
    under ``flattest``, 20 degrees by default)."""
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
        if abs(cross) < flattest or (cross > 0) != (signs[c] > 0):
            bad.append(at)
            continue
        out[c] = (over, under)
    if len(out) != len(spans) and not bad:
        bad.append(complex(0.0, 0.0))
    return out, bad


def _strand_polylines(
    g: _Graph, pos: np.ndarray, exits: Mapping[int, np.ndarray], spacing: float
) -> tuple[dict[int, np.ndarray], dict[int, tuple[_Span, _Span]], dict[int, float]]:
    """Polylines (points about ``spacing`` apart) along the graph's edges, and each crossing's over and
    under spans and room.

    At a crossing the four edges are cut at one distance from it (under 0.4 of its distance to anything
    else, so nothing else comes into that circle) and the over strand joins its cut points by a chord,
    which parts the circle in two halves with one under cut point in each. The under strand joins its
    cut points by a chord too, or, where that would cross the over chord at under 45 degrees, by a path
    through two points either side of the over chord's middle, so that it crosses at a right angle. An
    end in ``exits`` goes on straight to its exit point."""
    own = _clearances(pos, g.edges, 2.0)
    room: dict[int, float] = {}
    through: dict[tuple[int, int, int], tuple[int, bool, list[np.ndarray]]] = {}  # passage -> its points
    for label, (a, x, b, c, d) in zip(g.labels, g.crossings.tolist()):
        shortest = float(min(np.hypot(*(pos[q] - pos[x])) for q in (a, b, c, d)))
        radius = min(0.3 * shortest, 0.4 * float(own[x]))
        room[label] = min(0.8 * float(own[x]), 1.0)
        cut = {q: pos[x] + radius * _unit((pos[q] - pos[x])[None])[0] for q in (a, b, c, d)}
        chord_o, chord_u = cut[b] - cut[a], cut[d] - cut[c]
        sine = _cross2(chord_o[None], chord_u[None])[0] / (np.hypot(*chord_o) * np.hypot(*chord_u))
        under = [cut[c], cut[d]]
        if abs(sine) < 0.7:
            mid = 0.5 * (cut[a] + cut[b])
            normal = np.array([-chord_o[1], chord_o[0]]) / np.hypot(*chord_o)
            if float(np.dot(cut[c] - mid, normal)) < 0.0:
                normal = -normal
            depth = 0.5 * (radius - float(np.hypot(*(mid - pos[x]))))
            under = [cut[c], mid + depth * normal, mid - depth * normal, cut[d]]
        through[(a, x, b)] = (label, True, [cut[a], cut[b]])
        through[(c, x, d)] = (label, False, under)
    polylines: dict[int, np.ndarray] = {}
    over_span: dict[int, _Span] = {}
    under_span: dict[int, _Span] = {}
    for s, p in g.paths.items():
        p = list(p)
        if g.closed[s]:
            k = next(i for i, v in enumerate(p) if (p[i - 1], v, p[(i + 1) % len(p)]) not in through)
            p = p[k:] + p[:k] + [p[k]]
        # anchors: the points the polyline runs through straight; groups: a crossing's anchors
        anchors: list[np.ndarray] = []
        groups: list[tuple[int, bool, int, int]] = []  # label, over?, first and last anchor
        if not g.closed[s] and p[0] in exits:
            anchors.append(exits[p[0]])
        for i, v in enumerate(p):
            key = (p[i - 1], v, p[i + 1]) if 0 < i < len(p) - 1 else None
            if key in through:
                label, over, pts = through[key]
                groups.append((label, over, len(anchors), len(anchors) + len(pts) - 1))
                anchors.extend(pts)
            else:
                anchors.append(pos[v])
        if not g.closed[s] and p[-1] in exits:
            anchors.append(exits[p[-1]])
        # pieces inside a crossing's circle get an odd number of points, so that the strands never cross
        # at a point of a polyline (two chords through the centre cross at their middles)
        inside = {k for _label, _over, first, last in groups for k in range(first, last)}
        pieces = [anchors[0][None]]
        at = [0]
        for k, (u, w) in enumerate(zip(anchors, anchors[1:])):
            m = max(1, math.ceil(float(np.hypot(*(w - u))) / spacing))
            if k in inside and m % 2 == 0:
                m += 1
            pieces.append(u + np.linspace(0.0, 1.0, m + 1)[1:, None] * (w - u))
            at.append(at[-1] + m)
        line = np.concatenate(pieces)
        if g.closed[s]:
            line[-1] = line[0]
        polylines[s] = line
        for label, over, first, last in groups:
            span = (s, (at[first - 1] + at[first]) // 2, (at[last] + at[last + 1]) // 2 - 1)
            (over_span if over else under_span)[label] = span
    spans = {label: (over_span[label], under_span[label]) for label in g.labels}
    return polylines, spans, room


def _smooth_strands(
    polylines: dict[int, np.ndarray],
    closed: dict[int, bool],
    spans: dict[int, tuple[_Span, _Span]],
    signs: Mapping[int, int],
    sigma: float,
    reach: float,
) -> tuple[dict[int, np.ndarray], dict[int, tuple[Passing, Passing]]]:
    """Smoothed strands (ends held) and their crossings, with the smoothing backed off within ``reach`` of
    any point where it would spoil the drawing; the unsmoothed strands where that does not settle."""
    weight = {s: np.ones(len(line)) for s, line in polylines.items()}
    for _ in range(6):
        smooth = _smoothed(polylines, closed, weight, sigma)
        found, bad = _crossings_in(smooth, closed, spans, signs)
        if not bad:
            return smooth, found
        spots = np.array(bad)
        for s, line in polylines.items():
            z = line[:, 0] + 1j * line[:, 1]
            near = np.abs(z[:, None] - spots[None, :]).min(axis=1)
            weight[s] = weight[s] * _smoothstep(near / reach - 0.5)
    found, bad = _crossings_in(polylines, closed, spans, signs, flattest=0.0)
    if bad:
        raise GeometryError("the relaxed drawing is not planar; this is a bug in knotcore.layout")
    return polylines, found


def _component_layout(
    diagram: Diagram, comp: list[int], subdivisions: int
) -> tuple[dict[int, np.ndarray], dict[int, CrossingPlace], dict[tuple[int, str], EndPlace]]:
    """The polylines, crossing places and end places of one connected component (see the module docstring)."""
    cx = _build_complex(diagram, comp, subdivisions)
    zc, _rc = _packed_circles(cx)
    g = _strand_graph(cx, zc, diagram.strands)
    pos = _relax(g)
    exits = _exits(g, pos)
    polylines, spans, room = _strand_polylines(g, pos, exits, _SPACING)
    signs = {c: int(diagram.sign(c)) for c in g.labels}
    polylines, found = _smooth_strands(polylines, g.closed, spans, signs, sigma=0.75 / _SPACING, reach=1.5)
    polylines = {s: line * _UNIT for s, line in polylines.items()}
    # an affine stretch of the short axis (planarity and signs survive it) keeps pictures from being flat
    spread = np.concatenate(list(polylines.values())).std(axis=0)
    if spread[1] < 0.75 * spread[0]:
        stretch = min(0.75 * spread[0] / max(spread[1], 1e-12), 2.0)
        polylines = {s: line * np.array([1.0, stretch]) for s, line in polylines.items()}
    crossings = {}
    for c in g.labels:
        over, under = found[c]
        line = polylines[over.strand]
        pt = line[over.segment] + over.t * (line[over.segment + 1] - line[over.segment])
        crossings[c] = CrossingPlace((float(pt[0]), float(pt[1])), over, under, room[c] * _UNIT)
    ends = {}
    for (s, which), _v in g.ends.items():
        line = polylines[s]
        tip = line[0] if which == "head" else line[-1]
        back = line[min(3, len(line) - 1)] if which == "head" else line[max(len(line) - 4, 0)]
        d = (tip - back) / np.hypot(*(tip - back))
        # clearance: the distance to every other strand and to this one away from the end
        acc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(line, axis=0).T))])
        along = acc if which == "head" else acc[-1] - acc
        rest = [polylines[k] for k in polylines if k != s] + [line[along > 2.0 * _UNIT]]
        pts = np.concatenate(rest)
        near = float(np.hypot(*(pts - tip).T).min()) if len(pts) else _UNIT
        ends[(s, which)] = EndPlace(
            (float(tip[0]), float(tip[1])), (float(d[0]), float(d[1])), min(0.5 * near, 1.5 * _UNIT)
        )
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
    the signed one that was drawn. ``subdivisions`` is the number of points added on each edge of the map
    (default: 2 up to 60 crossings, then 1; at least 5 on a kink's loop); more make a finer graph to relax
    and a larger packing to solve. Layout takes about 0.5 s for 100 crossings.
    """
    signed = realize(diagram)
    n_cross = len(signed)
    k = subdivisions if subdivisions is not None else (_SUBDIVISIONS if n_cross <= 60 else 1)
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
            scale = 1.0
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
