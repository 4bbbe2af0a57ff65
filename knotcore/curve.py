"""Diagrams from geometry: one 3D polyline per strand becomes a signed :class:`~knotcore.diagram.Diagram`.

Frame: the diagram plane of knot-conventions.md, right-handed, x right, y up, z toward the viewer.
Image polylines (x right, y down) must be flipped first (y -> -y), or every sign comes out mirrored.

A strand is a polyline of points ``(x, y, z)`` traced from its first point (the head) to its last (the
tail); a closed strand also joins its last point to its first. Crossings of the projections to the
plane are the crossings of the diagram: the passage with the larger z is over, and the sign is +1 when
``(o x u) . z > 0`` for ``o`` and ``u`` the directions of the over and under segments. Crossings are
labelled 1, 2, ... by first appearance along the strands (strand order, then arc length), so
``result.diagram.crossings == (1, ..., n)``.

Exactness. Which segments cross, and in which order along a segment, is decided exactly for the given
floating-point coordinates: orientation tests run in floating point with a proven error bound
(Shewchuk's ``orient2d`` filter), and the rare cases the bound cannot settle are redone in exact
rational arithmetic. So rounding never gives a wrong diagram: a vertex 1e-17 away from a segment is
not degenerate, it is on one side of it, and that side is found. Input that is exactly degenerate
raises :class:`~knotcore.errors.GeometryError` instead of being guessed at (no perturbation is applied):

- a strand with too few points (open: 2, closed: 3 distinct), points not of shape ``(n, 3)``, NaN or
  infinite coordinates, or coordinates beyond ``1e150`` in size;
- a segment that is vertical (its ends differ only in z, so it has no direction in the plane);
- a strand that folds back on itself (two consecutive segments overlapping along a line), or two
  segments that overlap along a line;
- a vertex lying exactly on another segment (this includes two strands sharing a point);
- three segments through one point;
- a crossing where the two passages are closer than ``z_tolerance`` in z.

Integer coordinates (pixel polylines) make exact degeneracies likely; add a tiny random jitter first
if such input should be read rather than refused.

The only cleaning: exact repeats of consecutive points (all three coordinates equal) are dropped, so a
closed strand may repeat its first point at its end. Dropped points keep their indices: the segment
numbers reported refer to the input.

Numbering. Error messages count strands, segments and vertices from 1, as :mod:`knotcore.diagram`
does. The attributes of :class:`PassageGeometry` count from 0 and index the input directly: segment
``k`` of a strand runs from ``points[k]`` to ``points[k + 1]`` (the last segment of a closed strand from
``points[-1]`` to ``points[0]``). Arc length is measured in 3D along the input polyline from its first
point, in the units of the input (the rope's own length, not that of its shadow).

Speed. Candidate pairs of segments come from a uniform grid over their bounding boxes (segments much
larger than a cell are matched against all boxes directly); the exact test then runs vectorised with
numpy. The crossing records are made from arrays when first read. A 5,000-vertex random walk (about
6,000 crossings) takes about 20 ms on one core (see ``bench/bench_curve.py``).

Examples
--------
Two straight strands, the second over the first, crossing at the origin:

>>> cd = from_curves([[(-1, 0, 0), (1, 0, 0)], [(0, -1, 1), (0, 1, 1)]])
>>> cd.diagram.strands[0].passages, cd.diagram.strands[1].passages
((U1,), (O1,))
>>> g = cd.crossings[1]
>>> g.position, g.over.strand, g.over.tangent, g.under.tangent, int(g.sign)
((0.0, 0.0), 1, (0.0, 1.0), (1.0, 0.0), -1)
>>> g.under.arc_length, g.over.z - g.under.z
(1.0, 1.0)
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction
from types import MappingProxyType
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from knotcore.diagram import Diagram, End, Passage, Position, Sign, Strand
from knotcore.errors import GeometryError

__all__ = ["PassageGeometry", "CrossingGeometry", "CurveDiagram", "from_curves"]

_EPS = 2.0**-53
_ORIENT_ERR = (3.0 + 16.0 * _EPS) * _EPS  # Shewchuk's ccwerrboundA
_TINY = 1e-280  # below this size an orientation's error bound is not trusted (underflow)
_T_ERR = 8.0 * _EPS  # rounding of the division that gives a segment parameter
_MAX_COORD = 1e150  # keeps every product of coordinate differences finite
_BIG_CELLS = 64  # segments covering more grid cells than this are matched against all boxes
_PAIR_CHUNK = 1 << 22  # booleans per chunk when big segments are matched against all boxes


class PassageGeometry(NamedTuple):
    """Where one passage of a crossing lies on its strand (an immutable record).

    ``strand`` and ``segment`` count from 0 and index the input (segment ``k`` runs from ``points[k]``
    to the next point); ``arc_length`` is the 3D length along the strand from its first point to the
    crossing; ``z`` is the height of this passage there; ``tangent`` is the unit direction of the
    segment in the plane, pointing along the strand's orientation.
    """

    strand: int
    segment: int
    arc_length: float
    z: float
    tangent: tuple[float, float]


class CrossingGeometry(NamedTuple):
    """The geometry of crossing ``label``: its point ``(x, y)`` in the plane, both passages and its sign."""

    label: int
    position: tuple[float, float]
    over: PassageGeometry
    under: PassageGeometry
    sign: Sign

    @property
    def passages(self) -> tuple[PassageGeometry, PassageGeometry]:
        """Both passages, the first one along the strands (strand order, then arc length) first."""
        o, u = self.over, self.under
        return (o, u) if (o.strand, o.arc_length) < (u.strand, u.arc_length) else (u, o)


@dataclass(frozen=True, slots=True)
class CurveDiagram:
    """A diagram read from curves, with the geometry of every crossing.

    ``crossings`` is a read-only mapping from each label of ``diagram`` to its :class:`CrossingGeometry`;
    ``lengths`` holds the 3D length of each strand (a closed strand's includes its closing segment).
    """

    diagram: Diagram
    crossings: Mapping[int, CrossingGeometry]
    lengths: tuple[float, ...]

    def __post_init__(self) -> None:
        if not isinstance(self.crossings, (MappingProxyType, _CrossingTable)):
            object.__setattr__(self, "crossings", MappingProxyType(dict(self.crossings)))
        labels = self.diagram.signs.keys() if self.diagram.is_signed else set(self.diagram.crossings)
        if self.crossings.keys() != labels:
            raise GeometryError("the crossing geometry must name exactly the crossings of the diagram")

    def __hash__(self) -> int:
        return hash((self.diagram, tuple(sorted(self.crossings.items())), self.lengths))

    def geometry_at(self, position: Position) -> PassageGeometry:
        """The geometry of the passage at ``(strand, index)`` of :attr:`diagram` (both from 0)."""
        passage = self.diagram.passage(position)
        g = self.crossings[passage.label]
        return g.over if passage.over else g.under


class _CrossingTable(Mapping[int, CrossingGeometry]):
    """The read-only mapping label -> :class:`CrossingGeometry` of :func:`from_curves`, for labels 1..n.

    The geometry is held as arrays and each record is made (once) when it is first asked for, so that
    converting a large curve does not pay for records nobody reads.
    """

    __slots__ = ("_passages", "_over", "_under", "_xy", "_positive", "_made")

    def __init__(
        self,
        *,
        passages: tuple[np.ndarray, ...],
        over: np.ndarray,
        under: np.ndarray,
        xy: np.ndarray,
        positive: np.ndarray,
    ) -> None:
        self._passages = passages  # strand, segment, arc length, z, tangent x, tangent y; per passage
        self._over, self._under = over, under  # per label - 1: the passage index of each passage
        self._xy, self._positive = xy, positive
        self._made: dict[int, CrossingGeometry] = {}

    def _passage(self, p: int) -> PassageGeometry:
        strand, seg, arc, z, tx, ty = self._passages
        return PassageGeometry(int(strand[p]), int(seg[p]), float(arc[p]), float(z[p]), (float(tx[p]), float(ty[p])))

    def __getitem__(self, label: int) -> CrossingGeometry:
        made = self._made.get(label)
        if made is not None:
            return made
        if label not in self:
            raise KeyError(label)
        k = int(label) - 1
        made = CrossingGeometry(
            int(label),
            (float(self._xy[k, 0]), float(self._xy[k, 1])),
            self._passage(int(self._over[k])),
            self._passage(int(self._under[k])),
            Sign.POSITIVE if self._positive[k] else Sign.NEGATIVE,
        )
        self._made[int(label)] = made
        return made

    def __contains__(self, label: object) -> bool:
        return isinstance(label, (int, np.integer)) and not isinstance(label, bool) and 1 <= label <= len(self._over)

    def __iter__(self) -> Iterator[int]:
        return iter(range(1, len(self._over) + 1))

    def __len__(self) -> int:
        return len(self._over)

    def __repr__(self) -> str:
        return f"{{{', '.join(f'{c}: {g!r}' for c, g in self.items())}}}"


@dataclass(slots=True)
class _Segments:
    """All segments of all strands with a 2D length, in strand order (arrays of length ``m``)."""

    a: np.ndarray  # (m, 3) start points
    b: np.ndarray  # (m, 3) end points
    strand: np.ndarray  # (m,) strand index
    seg: np.ndarray  # (m,) segment index in the input strand
    arc0: np.ndarray  # (m,) arc length at the start point
    length: np.ndarray  # (m,) 3D length
    nxt: np.ndarray  # (m,) global index of the next segment along the strand, -1 at an open tail
    n_points: list[int]  # per strand, as given
    lengths: list[float]  # per strand, 3D

    def name(self, i: int) -> str:
        """``strand s, segment k (vertices k-k')`` for global segment ``i``, counted from 1."""
        s, k = int(self.strand[i]), int(self.seg[i])
        return f"strand {s + 1}, segment {k + 1} (vertices {k + 1}-{(k + 1) % self.n_points[s] + 1})"


def _fmt(x: float) -> str:
    return f"{x:.4g}"


def _pt(x: float, y: float) -> str:
    return f"({_fmt(x)}, {_fmt(y)})"


def _as_flags(closed: bool | Sequence[bool], n: int) -> list[bool]:
    if isinstance(closed, (bool, np.bool_)):
        return [bool(closed)] * n
    flags = list(closed)
    if len(flags) != n:
        raise GeometryError(f"closed: expected one flag per strand ({n}), got {len(flags)}")
    for s, f in enumerate(flags):
        if not isinstance(f, (bool, np.bool_)):
            raise GeometryError(f"closed: the flag of strand {s + 1} must be True or False, got {f!r}")
    return [bool(f) for f in flags]


def _as_end(value: End | str, s: int, which: str) -> End:
    if isinstance(value, End):
        return value
    try:
        return End(value)
    except ValueError:
        choices = ", ".join(repr(e.value) for e in End)
        raise GeometryError(
            f"strand {s + 1}: the {which} end must be an End or one of {choices}, got {value!r}"
        ) from None


def _as_ends(ends: Sequence[tuple[End | str, End | str] | None] | None, closed: list[bool]) -> list[tuple[End, End]]:
    n = len(closed)
    if ends is None:
        return [(End.FREE, End.FREE)] * n
    items = list(ends)
    if len(items) != n:
        raise GeometryError(f"ends: expected one (head, tail) pair or None per strand ({n}), got {len(items)}")
    out = []
    for s, item in enumerate(items):
        if item is None:
            out.append((End.FREE, End.FREE))
            continue
        if isinstance(item, (str, End)) or not isinstance(item, Sequence) or len(item) != 2:
            raise GeometryError(f"ends: strand {s + 1} needs a (head, tail) pair or None, got {item!r}")
        head, tail = _as_end(item[0], s, "head"), _as_end(item[1], s, "tail")
        if closed[s] and (head is not End.FREE or tail is not End.FREE):
            raise GeometryError(f"strand {s + 1} is closed, so it has no ends to mark {End.OUT_OF_VIEW.value!r}")
        out.append((head, tail))
    return out


def _read_strand(s: int, raw: npt.ArrayLike, closed: bool) -> np.ndarray:
    """The points of strand ``s`` as a float array of shape (n, 3), checked."""
    try:
        pts = np.asarray(raw, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise GeometryError(f"strand {s + 1}: the points could not be read as numbers ({exc})") from None
    if pts.ndim != 2 or pts.shape[1] != 3:
        hint = ""
        if pts.ndim == 1 and pts.shape == (3,):
            hint = "; to pass one strand, wrap it in a list: from_curves([points])"
        raise GeometryError(f"strand {s + 1}: expected points of shape (n, 3), got {pts.shape}{hint}")
    need = 3 if closed else 2
    if len(pts) < need:
        kind = "a closed" if closed else "an open"
        raise GeometryError(f"strand {s + 1} has {len(pts)} point(s); {kind} strand needs at least {need}")
    finite = np.isfinite(pts).all(axis=1)
    if not finite.all():
        v = int(np.flatnonzero(~finite)[0])
        raise GeometryError(f"strand {s + 1}, vertex {v + 1} is not finite: {tuple(pts[v].tolist())}")
    large = (np.abs(pts) > _MAX_COORD).any(axis=1)
    if large.any():
        v = int(np.flatnonzero(large)[0])
        raise GeometryError(
            f"strand {s + 1}, vertex {v + 1} has a coordinate beyond {_MAX_COORD:g} in size: "
            f"{tuple(pts[v].tolist())}; rescale the input"
        )
    return pts


def _segments(strands: list[np.ndarray], closed: list[bool]) -> _Segments:
    """Concatenate the segments of all strands, dropping zero-length ones and rejecting vertical ones."""
    parts: dict[str, list[np.ndarray]] = {k: [] for k in ("a", "b", "strand", "seg", "arc0", "length", "nxt")}
    lengths = []
    offset = 0
    for s, pts in enumerate(strands):
        n = len(pts)
        idx = np.arange(n if closed[s] else n - 1)
        a, b = pts[idx], pts[(idx + 1) % n]
        d = b - a
        seg_len = np.hypot(np.hypot(d[:, 0], d[:, 1]), d[:, 2])
        arc0 = np.concatenate(([0.0], np.cumsum(seg_len)))
        keep = np.flatnonzero((a != b).any(axis=1))
        need = 3 if closed[s] else 1
        if len(keep) < need:
            kind = "a closed strand needs 3" if closed[s] else "an open strand needs 2"
            distinct = len(keep) if closed[s] else len(keep) + 1
            raise GeometryError(
                f"strand {s + 1} has {distinct} distinct point(s) in a row; {kind} (repeats are dropped)"
            )
        a, b = a[keep], b[keep]
        vertical = (a[:, 0] == b[:, 0]) & (a[:, 1] == b[:, 1])
        if vertical.any():
            k = int(keep[np.flatnonzero(vertical)[0]])
            raise GeometryError(
                f"strand {s + 1}, segment {k + 1} (vertices {k + 1}-{(k + 1) % n + 1}) is vertical: its ends "
                f"share (x, y) = {_pt(*pts[k, :2])} and differ only in z, so it has no direction in the plane"
            )
        m = len(keep)
        nxt = np.arange(offset + 1, offset + m + 1)
        nxt[-1] = offset if closed[s] else -1
        parts["a"].append(a)
        parts["b"].append(b)
        parts["strand"].append(np.full(m, s))
        parts["seg"].append(keep)
        parts["arc0"].append(arc0[keep])
        parts["length"].append(seg_len[keep])
        parts["nxt"].append(nxt)
        lengths.append(float(arc0[-1]))
        offset += m
    cat = {k: np.concatenate(v) for k, v in parts.items()}
    return _Segments(
        cat["a"],
        cat["b"],
        cat["strand"],
        cat["seg"],
        cat["arc0"],
        cat["length"],
        cat["nxt"],
        [len(p) for p in strands],
        lengths,
    )


# -- exact predicates -------------------------------------------------------------------------------------


def _orient(
    ax: np.ndarray, ay: np.ndarray, bx: np.ndarray, by: np.ndarray, cx: np.ndarray, cy: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Twice the signed area of triangle abc (> 0 counter-clockwise), a bound on its rounding error, and
    whether its sign is certain (the value is farther from 0 than the bound, and nothing underflowed)."""
    left = (ax - cx) * (by - cy)
    right = (ay - cy) * (bx - cx)
    det = left - right
    size = np.abs(left) + np.abs(right)
    err = _ORIENT_ERR * size
    return det, err, (np.abs(det) > err) & (size > _TINY)


def _orient_exact(a: tuple[Fraction, Fraction], b: tuple[Fraction, Fraction], c: tuple[Fraction, Fraction]) -> Fraction:
    return (a[0] - c[0]) * (b[1] - c[1]) - (a[1] - c[1]) * (b[0] - c[0])


def _sgn(x: Fraction) -> int:
    return (x > 0) - (x < 0)


def _exact_xy(segs: _Segments, i: int) -> tuple[tuple[Fraction, Fraction], tuple[Fraction, Fraction]]:
    a, b = segs.a[i], segs.b[i]
    return (Fraction(a[0]), Fraction(a[1])), (Fraction(b[0]), Fraction(b[1]))


def _vertex_name(segs: _Segments, i: int, end: int) -> str:
    s, k = int(segs.strand[i]), int(segs.seg[i])
    v = k if end == 0 else (k + 1) % segs.n_points[s]
    return f"strand {s + 1}, vertex {v + 1}"


def _exact_pair(segs: _Segments, i: int, j: int) -> tuple[Fraction, Fraction, bool] | None:
    """Exact test of segments i and j (not adjacent): None when apart, (t_i, t_j, orient(a, b, d) > 0) when
    they cross properly; raises when they touch or overlap."""
    a, b = _exact_xy(segs, i)
    c, d = _exact_xy(segs, j)
    o1, o2 = _orient_exact(a, b, c), _orient_exact(a, b, d)
    o3, o4 = _orient_exact(c, d, a), _orient_exact(c, d, b)
    s1, s2, s3, s4 = _sgn(o1), _sgn(o2), _sgn(o3), _sgn(o4)
    if s1 * s2 < 0 and s3 * s4 < 0:
        return o3 / (o3 - o4), o1 / (o1 - o2), s2 > 0
    if s1 == s2 == s3 == s4 == 0:
        axis = 0 if a[0] != b[0] else 1
        lo = max(min(a[axis], b[axis]), min(c[axis], d[axis]))
        hi = min(max(a[axis], b[axis]), max(c[axis], d[axis]))
        if lo < hi:
            raise GeometryError(f"{segs.name(i)} and {segs.name(j)} overlap along a line (they are collinear)")
        if lo > hi:
            return None

    def on(p: tuple[Fraction, Fraction], q: tuple[Fraction, Fraction], r: tuple[Fraction, Fraction]) -> bool:
        return min(q[0], r[0]) <= p[0] <= max(q[0], r[0]) and min(q[1], r[1]) <= p[1] <= max(q[1], r[1])

    for sign, point, end, seg, q, r in (
        (s1, c, 0, i, a, b),
        (s2, d, 1, i, a, b),
        (s3, a, 0, j, c, d),
        (s4, b, 1, j, c, d),
    ):
        if sign == 0 and on(point, q, r):
            owner = j if seg == i else i
            raise GeometryError(
                f"{_vertex_name(segs, owner, end)} at {_pt(float(point[0]), float(point[1]))} lies on {segs.name(seg)}"
            )
    return None


def _exact_t(segs: _Segments, i: int, j: int) -> Fraction:
    """The exact parameter along segment i of its crossing with segment j."""
    a, b = _exact_xy(segs, i)
    c, d = _exact_xy(segs, j)
    o3, o4 = _orient_exact(c, d, a), _orient_exact(c, d, b)
    return o3 / (o3 - o4)


# -- candidate pairs --------------------------------------------------------------------------------------


def _candidate_pairs(box: np.ndarray, cell_size: float | None) -> tuple[np.ndarray, np.ndarray]:
    """Pairs ``i < j`` of segments whose bounding boxes (rows xmin, ymin, xmax, ymax) meet, each once."""
    m = len(box)
    empty = np.empty(0, dtype=np.int64)
    if m < 2:
        return empty, empty
    x0, y0 = box[:, 0].min(), box[:, 1].min()
    width, height = box[:, 2].max() - x0, box[:, 3].max() - y0
    if cell_size is None:
        extent = np.maximum(box[:, 2] - box[:, 0], box[:, 3] - box[:, 1])
        cell_size = max(float(np.median(extent)), math.sqrt(width * height / m))
    size = max(cell_size, max(width, height) / 2**20)
    ix0 = ((box[:, 0] - x0) / size).astype(np.int64)
    iy0 = ((box[:, 1] - y0) / size).astype(np.int64)
    nx = ((box[:, 2] - x0) / size).astype(np.int64) - ix0 + 1
    ny = ((box[:, 3] - y0) / size).astype(np.int64) - iy0 + 1
    rows = int(height / size) + 2
    n_cells = nx * ny
    big = n_cells > _BIG_CELLS

    # every small segment in each cell its box covers, sorted by cell
    small = np.flatnonzero(~big)
    counts = n_cells[small]
    total = int(counts.sum())
    owner = np.repeat(small, counts)
    k = np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts)
    cx = ix0[owner] + k % nx[owner]
    cy = iy0[owner] + k // nx[owner]
    cell = cx * rows + cy
    order = np.argsort(cell, kind="stable")
    cell, owner = cell[order], owner[order]

    # all pairs within each cell, kept only in the lowest cell both boxes cover (so each pair once)
    starts = np.flatnonzero(np.concatenate(([True], cell[1:] != cell[:-1])))
    ends = np.append(starts[1:], total)
    group_end = np.repeat(ends, ends - starts)
    partners = group_end - np.arange(total) - 1
    first = np.repeat(np.arange(total), partners)
    second = first + 1 + np.arange(len(first)) - np.repeat(np.cumsum(partners) - partners, partners)
    pi, pj, pc = owner[first], owner[second], cell[first]
    ref = np.maximum(ix0[pi], ix0[pj]) * rows + np.maximum(iy0[pi], iy0[pj])
    keep = ref == pc
    pi, pj = pi[keep], pj[keep]
    out_i, out_j = [np.minimum(pi, pj)], [np.maximum(pi, pj)]

    # big segments against every box
    big_idx = np.flatnonzero(big)
    chunk = max(1, _PAIR_CHUNK // m)
    for lo in range(0, len(big_idx), chunk):
        bi = big_idx[lo : lo + chunk]
        meet = (
            (box[None, :, 0] <= box[bi, None, 2])
            & (box[None, :, 2] >= box[bi, None, 0])
            & (box[None, :, 1] <= box[bi, None, 3])
            & (box[None, :, 3] >= box[bi, None, 1])
        )
        meet[np.arange(len(bi)), bi] = False
        meet &= ~big[None, :] | (np.arange(m)[None, :] > bi[:, None])
        r, c = np.nonzero(meet)
        out_i.append(np.minimum(bi[r], c))
        out_j.append(np.maximum(bi[r], c))
    pi, pj = np.concatenate(out_i), np.concatenate(out_j)
    meet = (
        (box[pi, 0] <= box[pj, 2])
        & (box[pj, 0] <= box[pi, 2])
        & (box[pi, 1] <= box[pj, 3])
        & (box[pj, 1] <= box[pi, 3])
    )
    return pi[meet], pj[meet]


# -- the conversion ---------------------------------------------------------------------------------------


def _check_folds(segs: _Segments) -> None:
    """Raise where two consecutive segments of a strand overlap along a line (the strand folds back)."""
    i = np.flatnonzero(segs.nxt >= 0)
    j = segs.nxt[i]
    a, v, c = segs.a[i], segs.b[i], segs.b[j]
    _det, _err, certain = _orient(a[:, 0], a[:, 1], v[:, 0], v[:, 1], c[:, 0], c[:, 1])
    for k in np.flatnonzero(~certain).tolist():
        ii, jj = int(i[k]), int(j[k])
        pa, pv = _exact_xy(segs, ii)
        pc = _exact_xy(segs, jj)[1]
        if _orient_exact(pa, pv, pc) != 0:
            continue
        if (pa[0] - pv[0]) * (pc[0] - pv[0]) + (pa[1] - pv[1]) * (pc[1] - pv[1]) > 0:
            s, kk = int(segs.strand[jj]), int(segs.seg[jj])
            raise GeometryError(
                f"strand {s + 1} folds back on itself at vertex {kk + 1} {_pt(float(pv[0]), float(pv[1]))}: "
                f"segments {int(segs.seg[ii]) + 1} and {kk + 1} overlap along a line"
            )


def _crossing_pairs(
    segs: _Segments, cell_size: float | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every proper crossing of two segments: (i, j, t_i, t_j, err_i, err_j, orient(a_i, b_i, b_j) > 0)."""
    a, b = segs.a, segs.b
    box = np.stack(
        [
            np.minimum(a[:, 0], b[:, 0]),
            np.minimum(a[:, 1], b[:, 1]),
            np.maximum(a[:, 0], b[:, 0]),
            np.maximum(a[:, 1], b[:, 1]),
        ],
        axis=1,
    )
    pi, pj = _candidate_pairs(box, cell_size)
    apart = (segs.nxt[pi] != pj) & (segs.nxt[pj] != pi)
    pi, pj = pi[apart], pj[apart]
    ax, ay, bx, by = a[pi, 0], a[pi, 1], b[pi, 0], b[pi, 1]
    cx, cy, dx, dy = a[pj, 0], a[pj, 1], b[pj, 0], b[pj, 1]
    o1, e1, k1 = _orient(ax, ay, bx, by, cx, cy)
    o2, e2, k2 = _orient(ax, ay, bx, by, dx, dy)
    o3, e3, k3 = _orient(cx, cy, dx, dy, ax, ay)
    o4, e4, k4 = _orient(cx, cy, dx, dy, bx, by)
    split_j = (o1 > 0) != (o2 > 0)
    split_i = (o3 > 0) != (o4 > 0)
    no = (k1 & k2 & ~split_j) | (k3 & k4 & ~split_i)
    yes = k1 & k2 & k3 & k4 & split_j & split_i
    unsure = np.flatnonzero(~no & ~yes)

    yi, yj = pi[yes], pj[yes]
    o1, o2, o3, o4 = o1[yes], o2[yes], o3[yes], o4[yes]
    d12, d34 = o1 - o2, o3 - o4
    ti, tj = o3 / d34, o1 / d12
    # t = x / (x - y) with x, y of opposite signs: |error| <= (err x + err y) / (|x| + |y|), plus the division
    ei = 2.0 * (e3[yes] + e4[yes]) / np.abs(d34) + _T_ERR
    ej = 2.0 * (e1[yes] + e2[yes]) / np.abs(d12) + _T_ERR
    up = o2 > 0
    extra: list[tuple[int, int, float, float, bool]] = []
    order = np.lexsort((pj[unsure], pi[unsure]))
    for k in unsure[order].tolist():
        i, j = int(pi[k]), int(pj[k])
        hit = _exact_pair(segs, i, j)
        if hit is not None:
            extra.append((i, j, float(hit[0]), float(hit[1]), hit[2]))
    if extra:
        xi, xj, xti, xtj, xup = (np.array(col) for col in zip(*extra))
        yi, yj = np.concatenate((yi, xi.astype(np.int64))), np.concatenate((yj, xj.astype(np.int64)))
        ti, tj = np.concatenate((ti, xti)), np.concatenate((tj, xtj))
        ei = np.concatenate((ei, np.full(len(xi), _T_ERR)))
        ej = np.concatenate((ej, np.full(len(xi), _T_ERR)))
        up = np.concatenate((up, xup.astype(bool)))
    return yi, yj, ti, tj, ei, ej, up


def _order_passages(segs: _Segments, seg: np.ndarray, other: np.ndarray, t: np.ndarray, err: np.ndarray) -> np.ndarray:
    """The order of passages along the strands (by segment, then parameter), exact where parameters are
    closer than their error bounds; raises where two crossings on a segment are at the same point."""
    order = np.lexsort((t, seg))
    if len(order) < 2:
        return order
    s_seg, s_t = seg[order], t[order]
    # widen every parameter's error to the largest on its segment: then exactly the passages whose error
    # intervals could overlap are chained by their neighbours in float order
    starts = np.flatnonzero(np.concatenate(([True], s_seg[1:] != s_seg[:-1])))
    widest = np.repeat(np.maximum.reduceat(err[order], starts), np.diff(np.append(starts, len(order))))
    close = np.flatnonzero((s_seg[1:] == s_seg[:-1]) & (s_t[1:] - s_t[:-1] <= 2.0 * widest[1:]))
    if not len(close):
        return order
    k = 0
    close_list = close.tolist()
    while k < len(close_list):
        lo = close_list[k]
        hi = lo + 1
        while k + 1 < len(close_list) and close_list[k + 1] == hi:
            k += 1
            hi += 1
        k += 1
        run = order[lo : hi + 1].tolist()
        g = int(seg[run[0]])
        exact = {p: _exact_t(segs, g, int(other[p])) for p in run}
        run.sort(key=exact.__getitem__)
        for p, q in zip(run, run[1:]):
            if exact[p] == exact[q]:
                x, y = segs.a[g, :2] + float(exact[p]) * (segs.b[g, :2] - segs.a[g, :2])
                raise GeometryError(
                    f"three segments pass through one point {_pt(x, y)}: {segs.name(g)}, "
                    f"{segs.name(int(other[p]))} and {segs.name(int(other[q]))}"
                )
        order[lo : hi + 1] = run
    return order


def from_curves(
    strands: Iterable[npt.ArrayLike],
    *,
    closed: bool | Sequence[bool] = False,
    ends: Sequence[tuple[End | str, End | str] | None] | None = None,
    z_tolerance: float = 1e-6,
    cell_size: float | None = None,
) -> CurveDiagram:
    """The signed diagram of 3D polylines, one per strand, with the geometry of every crossing.

    Parameters
    ----------
    strands
        Per strand an array-like of shape ``(n, 3)``: points ``(x, y, z)`` in the diagram frame (x right,
        y up, z toward the viewer), head first.
    closed
        Whether the strands are closed (the last point joins the first): one flag for all, or one each.
    ends
        Per strand ``None`` or a ``(head, tail)`` pair of :class:`~knotcore.diagram.End` (or ``"free"`` /
        ``"out_of_view"``); all ends are free when omitted. Closed strands have no ends.
    z_tolerance
        The least ``|dz|`` between the two passages of a crossing; a closer pair is ambiguous and raises.
    cell_size
        The side of the grid cells used to find candidate pairs (speed only, never the result); by
        default the larger of the median segment extent and ``sqrt(area / segments)``.

    Raises
    ------
    GeometryError
        For degenerate input, naming the strand, segment or vertex (see the module docstring).
    """
    if isinstance(strands, np.ndarray) and strands.ndim == 2:
        raise GeometryError(
            f"expected a sequence of strands, got one array of shape {strands.shape}; "
            "to pass one strand, wrap it in a list: from_curves([points])"
        )
    raw = list(strands)
    if not raw:
        raise GeometryError("expected at least one strand")
    if isinstance(z_tolerance, bool) or not (isinstance(z_tolerance, numbers.Real) and 0 < z_tolerance < math.inf):
        raise GeometryError(f"z_tolerance must be a positive finite number, got {z_tolerance!r}")
    if cell_size is not None and not (
        isinstance(cell_size, numbers.Real) and not isinstance(cell_size, bool) and 0 < cell_size < math.inf
    ):
        raise GeometryError(f"cell_size must be None or a positive finite number, got {cell_size!r}")
    flags = _as_flags(closed, len(raw))
    end_types = _as_ends(ends, flags)
    points = [_read_strand(s, p, flags[s]) for s, p in enumerate(raw)]
    segs = _segments(points, flags)
    _check_folds(segs)
    ci, cj, ti, tj, ei, ej, up = _crossing_pairs(segs, cell_size)
    n = len(ci)

    # passages: crossing k is passed on segment ci[k] (passage k) and on segment cj[k] (passage n + k)
    p_seg = np.concatenate((ci, cj))
    order = _order_passages(segs, p_seg, np.concatenate((cj, ci)), np.concatenate((ti, tj)), np.concatenate((ei, ej)))

    zi = segs.a[ci, 2] + ti * (segs.b[ci, 2] - segs.a[ci, 2])
    zj = segs.a[cj, 2] + tj * (segs.b[cj, 2] - segs.a[cj, 2])
    dz = zi - zj
    flat = np.flatnonzero(np.abs(dz) < z_tolerance)
    if len(flat):
        k = int(flat[np.lexsort((cj[flat], ci[flat]))[0]])
        i, j = int(ci[k]), int(cj[k])
        x, y = segs.a[i, :2] + ti[k] * (segs.b[i, :2] - segs.a[i, :2])
        si, sj = int(segs.strand[i]), int(segs.strand[j])
        who = f"strand {si + 1} crosses itself" if si == sj else f"strands {si + 1} and {sj + 1} cross"
        raise GeometryError(
            f"{who} at {_pt(x, y)} with |dz| = {_fmt(abs(dz[k]))} < tolerance {z_tolerance:g} "
            f"({segs.name(i)}; {segs.name(j)})"
        )

    # labels by first appearance along the strands
    crossing = np.concatenate((np.arange(n), np.arange(n)))[order]
    first = np.unique(crossing, return_index=True)[1]  # where each crossing is first passed
    label = np.empty(n, dtype=np.int64)
    label[crossing[np.sort(first)]] = np.arange(1, n + 1)
    i_over = dz > 0
    over = np.concatenate((i_over, ~i_over))[order]
    # sign of (o x u): orient(a_i, b_i, b_j) > 0 means d_i x d_j > 0
    positive = up == i_over

    # the strands of passages
    passage_strand = segs.strand[p_seg[order]]
    bounds = np.searchsorted(passage_strand, np.arange(len(points) + 1))
    made = [Passage(lab, o) for lab, o in zip(label[crossing].tolist(), over.tolist())]
    diagram_strands = tuple(
        Strand(tuple(made[bounds[s] : bounds[s + 1]]), flags[s], *end_types[s]) for s in range(len(points))
    )
    signs = {lab: Sign.POSITIVE if p else Sign.NEGATIVE for lab, p in zip(label.tolist(), positive.tolist())}
    diagram = Diagram._trusted(diagram_strands, signs)

    # geometry of every passage, kept as arrays; the records are made when asked for
    p_t = np.concatenate((ti, tj))
    d2 = segs.b[:, :2] - segs.a[:, :2]
    unit = d2 / np.hypot(d2[:, 0], d2[:, 1])[:, None]
    by_label = np.argsort(label)  # crossing index of label 1, 2, ...
    table = _CrossingTable(
        passages=(
            segs.strand[p_seg],
            segs.seg[p_seg],
            segs.arc0[p_seg] + p_t * segs.length[p_seg],
            np.concatenate((zi, zj)),
            unit[p_seg, 0],
            unit[p_seg, 1],
        ),
        over=np.where(i_over, np.arange(n), np.arange(n) + n)[by_label],
        under=np.where(i_over, np.arange(n) + n, np.arange(n))[by_label],
        xy=(segs.a[ci, :2] + ti[:, None] * d2[ci])[by_label],
        positive=positive[by_label],
    )
    return CurveDiagram(diagram, table, tuple(segs.lengths))
