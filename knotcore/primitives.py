"""The seed's primitive moves (a) R1, (b) R2, (c) R3 and (d) end pull: found on faces, applied exactly.

On a signed diagram moves are found on the faces of the combinatorial map (knot-conventions.md):
a monogon is an R1 loop, a bigon whose one edge is over at both ends is an R2, a triangle with an
edge over at both its crossings is an R3, and the first crossing from a free end can be pulled out.
An unsigned diagram falls back on the seed's sequence rules (a crossing at adjacent positions; two
crossings adjacent twice with equal states). Those rules are necessary but not sufficient, so a move
records the rule that found it.

Inverse moves create an R1 loop or an R2 bigon inside a face; R3 is its own inverse (apply R3 to the
new triangle). A move's result is computed on demand by patching the dart pairing and walking only
the faces the move touches.

Examples
--------
>>> from knotcore.diagram import Diagram
>>> d = Diagram.from_gauss_words([[1, -1]], signs={1: 1})
>>> [m.kind.value for m in find_moves(d)]
['R1', 'END', 'END']
>>> len(find_moves(d)[0].result)
0
"""

from __future__ import annotations

import enum
from collections.abc import Iterable
from functools import cached_property

from knotcore.cmap import Links, end_of, is_end_dart
from knotcore.diagram import Diagram, End, Sign
from knotcore.errors import MoveError

__all__ = [
    "MoveKind",
    "Rule",
    "Turn",
    "Which",
    "Segment",
    "Move",
    "find_moves",
    "find_r1",
    "find_r2",
    "find_r3",
    "find_end_pulls",
    "find_r1_creations",
    "find_r2_creations",
    "r1_creation",
    "r2_creation",
    "apply_move",
]


class MoveKind(enum.Enum):
    """The four primitives of the seed's Fig. 11."""

    R1 = "R1"  # (a) loop
    R2 = "R2"  # (b) bigon
    R3 = "R3"  # (c) triangle
    END = "END"  # (d) end pull


class Rule(enum.Enum):
    """What found a move: faces of the signed map, or the seed's rules on the unsigned sequence."""

    FACE = "face"
    SEQUENCE = "sequence"


class Turn(enum.Enum):
    """Sense (seen from +z, the camera) in which a grasped R1 loop is turned about the vertical to undo it.

    Lifting the loop at its far point and turning the hand half a turn adds a crossing between the two
    legs; it cancels the loop's crossing when the turn is counter-clockwise for a positive crossing
    and clockwise for a negative one (a mirror image swaps both).
    """

    CLOCKWISE = "clockwise"
    COUNTERCLOCKWISE = "counterclockwise"


class Which(enum.Enum):
    """The seed's "first"/"second" segment: traced first or second from the start of the ropes."""

    FIRST = "first"
    SECOND = "second"


class Segment:
    """An edge of a strand: ``edge`` i ends at passage i (edge 0 of an open strand starts at its head;
    edge 0 of a closed strand runs from its last passage to its first)."""

    __slots__ = ("strand", "edge", "which")

    def __init__(self, strand: int, edge: int, which: Which | None = None) -> None:
        self.strand = strand
        self.edge = edge
        self.which = which

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Segment) and (self.strand, self.edge, self.which) == (
            other.strand,
            other.edge,
            other.which,
        )

    def __hash__(self) -> int:
        return hash((self.strand, self.edge, self.which))

    def __repr__(self) -> str:
        w = f", {self.which.value}" if self.which else ""
        return f"Segment(strand={self.strand}, edge={self.edge}{w})"

    def to_json(self) -> dict:
        out: dict = {"strand": self.strand, "edge": self.edge}
        if self.which is not None:
            out["which"] = self.which.value
        return out


def _dart_edge(d: Diagram, dart: int) -> tuple[int, int]:
    """(strand, edge index) of the edge a dart lies on."""
    if is_end_dart(dart):
        s, side = end_of(dart)
        return s, (0 if side == "head" else len(d.strands[s]))
    label, role = dart >> 2, dart & 3
    over = role < 2
    s, i = d.over_position(label) if over else d.under_position(label)
    if role & 1:  # out dart: the edge after passage i
        n = len(d.strands[s])
        return s, ((i + 1) % n if d.strands[s].closed else i + 1)
    return s, i


class Move:
    """One primitive move on a diagram: what it is, where, how to grasp it, and what it produces.

    ``darts`` are the darts of the face it acts on (R1-R3), or the end's dart (END), or the darts of the
    edges a creation acts on. ``result`` is the diagram it produces.
    """

    __slots__ = ("kind", "crossings", "rule", "inverse", "darts", "source", "params", "__dict__")

    def __init__(
        self,
        kind: MoveKind,
        crossings: tuple[int, ...],
        rule: Rule,
        darts: tuple[int, ...],
        source: Diagram,
        *,
        inverse: bool = False,
        params: tuple = (),
    ) -> None:
        self.kind = kind
        self.crossings = crossings
        self.rule = rule
        self.darts = darts
        self.source = source
        self.inverse = inverse
        self.params = params

    def _key(self) -> tuple:
        return (self.kind, self.inverse, self.crossings, self.darts, self.params)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Move):
            return NotImplemented
        return self._key() == other._key() and self.source == other.source

    def __hash__(self) -> int:
        return hash(self._key())

    def __repr__(self) -> str:
        inv = " inverse" if self.inverse else ""
        return f"Move({self.kind.value}{inv}, crossings={list(self.crossings)}, rule={self.rule.value})"

    @cached_property
    def strands(self) -> tuple[int, ...]:
        """Indices of the strands the move acts on."""
        d = self.source
        if self.inverse:
            return tuple(sorted({_dart_edge(d, x)[0] for x in self.darts}))
        out = set()
        for c in self.crossings:
            a, b = d.positions(c)
            out.update((a[0], b[0]))
        if self.kind is MoveKind.END:
            out.add(end_of(self.darts[0])[0])
        return tuple(sorted(out))

    @cached_property
    def end(self) -> tuple[int, str] | None:
        """For an end pull: (strand, "head" | "tail")."""
        return end_of(self.darts[0]) if self.kind is MoveKind.END else None

    @cached_property
    def grasp(self) -> Segment:
        """The segment to grasp: the loop (R1), the over edge of the bigon (R2), the over edge of the
        triangle (R3), the segment beyond the crossing on the end's strand (END), the edge to push (inverse)."""
        d = self.source
        if self.inverse:
            return Segment(*_dart_edge(d, self.darts[0]))
        if self.kind is MoveKind.END:
            s, side = end_of(self.darts[0])
            n = len(d.strands[s])
            return Segment(s, 1 if side == "head" else n - 1)
        if self.kind is MoveKind.R1:
            return Segment(*(self.params[0] if self.rule is Rule.SEQUENCE else _dart_edge(d, self.darts[0])))
        if self.rule is Rule.SEQUENCE:
            return self._sequence_grasp()
        edges = [_dart_edge(d, x) for x in self.darts]
        overs = [x for x in self.darts if (x & 3) < 2 and (d.links.twin[x] & 3) < 2]
        top = _dart_edge(d, overs[0])
        if self.kind is MoveKind.R2:
            first = min(edges)
            return Segment(*top, Which.FIRST if top == first else Which.SECOND)
        return Segment(*top)

    def _sequence_grasp(self) -> Segment:
        # the seed: states 1 -> the first segment is the upper one, else the second; grasp the upper one
        over_edge, under_edge = self.params
        return Segment(*over_edge, Which.FIRST if over_edge < under_edge else Which.SECOND)

    @cached_property
    def turn(self) -> Turn | None:
        """For R1 on a signed diagram: the sense to turn the grasped loop (see :class:`Turn`)."""
        if self.kind is not MoveKind.R1 or self.inverse or not self.source.is_signed:
            return None
        return Turn.COUNTERCLOCKWISE if self.source.sign(self.crossings[0]) > 0 else Turn.CLOCKWISE

    @cached_property
    def result(self) -> Diagram:
        """The diagram the move produces."""
        return _perform(self)

    @property
    def crossing_change(self) -> int:
        """How the crossing count changes: -1, -2, 0, -1 for R1, R2, R3, END (and +1/+2 for creations)."""
        base = {MoveKind.R1: -1, MoveKind.R2: -2, MoveKind.R3: 0, MoveKind.END: -1}[self.kind]
        return -base if self.inverse else base

    def to_json(self) -> dict:
        """A JSON-friendly description (kind, crossings, strands, rule, grasp, turn, end, inverse)."""
        out: dict = {
            "kind": self.kind.value,
            "inverse": self.inverse,
            "crossings": list(self.crossings),
            "strands": list(self.strands),
            "rule": self.rule.value,
            "grasp": self.grasp.to_json(),
        }
        if self.turn is not None:
            out["turn"] = self.turn.value
        if self.end is not None:
            out["end"] = {"strand": self.end[0], "side": self.end[1]}
        return out


# -- detection ----------------------------------------------------------------------------------------


def _is_over(dart: int) -> bool:
    return (dart & 3) < 2


def find_r1(d: Diagram) -> list[Move]:
    """Every R1 loop: a monogon face (signed), or a crossing at adjacent positions (unsigned)."""
    if not d.is_signed:
        return [m for m in _sequence_moves(d) if m.kind is MoveKind.R1]
    out = []
    for darts in d.faces.orbits.values():
        if len(darts) == 1 and darts[0] >= 0:
            out.append(Move(MoveKind.R1, (darts[0] >> 2,), Rule.FACE, darts, d))
    return out


def find_r2(d: Diagram) -> list[Move]:
    """Every R2 bigon: a two-edge face between two crossings, one edge over at both ends."""
    if not d.is_signed:
        return [m for m in _sequence_moves(d) if m.kind is MoveKind.R2]
    out = []
    twin = d.links.twin
    for darts in d.faces.orbits.values():
        if len(darts) != 2:
            continue
        a, b = darts
        if a < 0 or b < 0 or (a >> 2) == (b >> 2):
            continue
        ta, tb = twin[a], twin[b]
        oa = _is_over(a) and _is_over(ta)
        ua = not _is_over(a) and not _is_over(ta)
        ob = _is_over(b) and _is_over(tb)
        ub = not _is_over(b) and not _is_over(tb)
        if (oa and ub) or (ua and ob):
            out.append(Move(MoveKind.R2, (a >> 2, b >> 2), Rule.FACE, darts, d))
    return out


def find_r3(d: Diagram) -> list[Move]:
    """Every R3 triangle: a three-edge face on three crossings with one edge over at both ends."""
    if not d.is_signed:
        return []
    out = []
    twin = d.links.twin
    for darts in d.faces.orbits.values():
        if len(darts) != 3 or min(darts) < 0:
            continue
        labels = {x >> 2 for x in darts}
        if len(labels) != 3:
            continue
        if any(_is_over(x) and _is_over(twin[x]) for x in darts):
            out.append(Move(MoveKind.R3, tuple(x >> 2 for x in darts), Rule.FACE, darts, d))
    return out


def find_end_pulls(d: Diagram) -> list[Move]:
    """Every end pull: the first crossing from each free end (never at an out-of-view end)."""
    out = []
    rule = Rule.FACE if d.is_signed else Rule.SEQUENCE
    for s, st in enumerate(d.strands):
        if st.closed or not st.passages:
            continue
        if st.head is End.FREE:
            out.append(Move(MoveKind.END, (st.passages[0].label,), rule, (-(2 * s + 1),), d))
        if st.tail is End.FREE:
            out.append(Move(MoveKind.END, (st.passages[-1].label,), rule, (-(2 * s + 2),), d))
    return out


def _sequence_moves(d: Diagram) -> list[Move]:
    """The seed's rules on the unsigned sequence: R1 (a crossing at adjacent positions) and R2."""
    out = []
    adjacent: dict[frozenset, list[tuple[tuple[int, int], tuple[int, int], bool]]] = {}
    for s, st in enumerate(d.strands):
        n = len(st.passages)
        pairs = range(n) if st.closed else range(n - 1)
        for i in pairs:
            j = (i + 1) % n
            p, q = st.passages[i], st.passages[j]
            if st.closed and n == 1:
                continue
            if p.label == q.label:
                edge = j if st.closed else i + 1
                out.append(Move(MoveKind.R1, (p.label,), Rule.SEQUENCE, (), d, params=((s, edge),)))
            else:
                key = frozenset((p.label, q.label))
                edge = j if st.closed else i + 1
                state = None if p.over != q.over else p.over
                adjacent.setdefault(key, []).append(((s, edge), (p.label, q.label), state))
    for seen in adjacent.values():
        if len(seen) == 2 and seen[0][2] is not None and seen[1][2] is not None:
            (e1, labels, over1), (e2, _l2, _) = seen
            params = (e1, e2) if over1 else (e2, e1)
            out.append(Move(MoveKind.R2, labels, Rule.SEQUENCE, (), d, params=params))
    return out


def find_moves(d: Diagram, kinds: Iterable[MoveKind | str] | None = None) -> list[Move]:
    """Every instance of the requested primitives (all four by default), R1 first, then R2, R3, END."""
    wanted = {MoveKind(k) for k in kinds} if kinds is not None else set(MoveKind)
    out: list[Move] = []
    if not d.is_signed:
        seq = _sequence_moves(d)
        out += [m for m in seq if m.kind is MoveKind.R1 and MoveKind.R1 in wanted]
        out += [m for m in seq if m.kind is MoveKind.R2 and MoveKind.R2 in wanted]
    else:
        if MoveKind.R1 in wanted:
            out += find_r1(d)
        if MoveKind.R2 in wanted:
            out += find_r2(d)
        if MoveKind.R3 in wanted:
            out += find_r3(d)
    if MoveKind.END in wanted:
        out += find_end_pulls(d)
    return out


# -- creation (inverse moves) ------------------------------------------------------------------------


def _along(d: Diagram, dart: int) -> tuple[int, int, int]:
    """For a dart (face on its right): (p, q, sigma) with p -> q the edge in strand direction and
    sigma = +1 when walking the dart goes with the strand."""
    t = d.links.twin[dart]
    forward = (dart < 0 and (-dart - 1) % 2 == 0) or (dart >= 0 and dart & 1)
    return (dart, t, 1) if forward else (t, dart, -1)


def r1_creation(d: Diagram, dart: int, *, over_first: bool) -> Move:
    """Create an R1 loop on the edge of ``dart``, inside the face on the right of ``dart``."""
    _check_signed_dart(d, dart)
    return Move(MoveKind.R1, (), Rule.FACE, (dart,), d, inverse=True, params=(bool(over_first),))


def r2_creation(d: Diagram, dart1: int, dart2: int, *, first_over: bool = True) -> Move:
    """Push the edge of ``dart1`` across the edge of ``dart2`` (over it when ``first_over``), making a
    bigon inside the face on the right of ``dart1``. Both darts must border that face, on different
    edges; or they may lie on different connected components (the second is placed inside the face)."""
    _check_signed_dart(d, dart1)
    _check_signed_dart(d, dart2)
    twin = d.links.twin
    if dart2 == dart1 or twin[dart1] == dart2:
        raise MoveError("an R2 creation needs two different edges")
    f = d.faces.face_of
    if f[dart1] != f[dart2] and _component_of(d, dart1) == _component_of(d, dart2):
        raise MoveError(
            f"darts {dart1} and {dart2} border different faces of one component; an R2 creation needs one face"
        )
    return Move(MoveKind.R2, (), Rule.FACE, (dart1, dart2), d, inverse=True, params=(bool(first_over),))


def _component_of(d: Diagram, dart: int) -> int:
    s, _ = _dart_edge(d, dart)
    for k, comp in enumerate(d.components()):
        if s in comp:
            return k
    raise MoveError(f"dart {dart} is not in the diagram")


def _check_signed_dart(d: Diagram, dart: int) -> None:
    if not d.is_signed:
        raise MoveError("creating moves need a signed diagram (see knotcore.realize)")
    if dart not in d.links.twin:
        raise MoveError(f"dart {dart} is not in the diagram")


def find_r1_creations(d: Diagram) -> list[Move]:
    """Every R1 creation: each edge side (dart) with the loop's first passage over or under."""
    return [r1_creation(d, x, over_first=o) for x in d.links.twin for o in (True, False)]


def find_r2_creations(d: Diagram) -> list[Move]:
    """Every R2 creation inside one face: each ordered pair of its boundary darts on different edges,
    the first pushed over the second."""
    twin = d.links.twin
    out = []
    for darts in d.faces.orbits.values():
        for a in darts:
            for b in darts:
                if a != b and twin[a] != b:
                    out.append(Move(MoveKind.R2, (), Rule.FACE, (a, b), d, inverse=True, params=(True,)))
    return out


# -- application --------------------------------------------------------------------------------------


def apply_move(d: Diagram, move: Move) -> Diagram:
    """The diagram ``move`` produces from ``d`` (the move must have been found on ``d``)."""
    if move.source is not d and move.source != d:
        raise MoveError(f"{move!r} was found on another diagram")
    return move.result


def _remove_crossings(links: Links, labels: Iterable[int], touched: set[int]) -> None:
    twin = links.twin
    for c in labels:
        for din in (4 * c, 4 * c + 2):
            dout = din + 1
            prev, nxt = twin[din], twin[dout]
            touched.update((din, dout, prev, nxt))
            if prev == dout:  # the passage was alone on a closed strand
                links.starts[links.starts.index(din)] = None
            else:
                twin[prev] = nxt
                twin[nxt] = prev
                if din in links.starts:
                    links.starts[links.starts.index(din)] = nxt
            del twin[din], twin[dout]


def _insert_passages(links: Links, p: int, q: int, passages: list[tuple[int, bool]], touched: set[int]) -> None:
    """Insert passages (label, over) in order on the edge p -> q (strand direction)."""
    twin = links.twin
    prev = p
    touched.update((p, q))
    for label, over in passages:
        din = 4 * label + (0 if over else 2)
        twin[prev] = din
        twin[din] = prev
        touched.update((din, din + 1))
        prev = din + 1
    twin[prev] = q
    twin[q] = prev


def _perform(move: Move) -> Diagram:
    d = move.source
    if move.rule is Rule.SEQUENCE:
        links = d.links.copy()
        touched: set[int] = set()
        _remove_crossings(links, move.crossings, touched)
        return Diagram._trusted(None, None, links)
    links = d.links.copy()
    signs = dict(d.signs)
    touched = set()
    if not move.inverse:
        if move.kind is MoveKind.R3:
            _swap_triangle(links, move.darts, touched)
        else:
            labels = move.crossings
            _remove_crossings(links, labels, touched)
            for c in labels:
                del signs[c]
    elif move.kind is MoveKind.R1:
        (dart,) = move.darts
        (over_first,) = move.params
        p, q, sigma = _along(d, dart)
        c = links.max_label + 1
        links.max_label = c
        # face on the right of dart: on the right of the strand when sigma = +1, else on its left
        side = 1 if sigma > 0 else -1
        signs[c] = Sign(side * (1 if over_first else -1))
        _insert_passages(links, p, q, [(c, over_first), (c, not over_first)], touched)
    else:
        dart1, dart2 = move.darts
        (first_over,) = move.params
        p1, q1, s1 = _along(d, dart1)
        p2, q2, s2 = _along(d, dart2)
        a, b = links.max_label + 1, links.max_label + 2
        links.max_label = b
        ss = s1 * s2
        signs[a] = Sign(-ss if first_over else ss)
        signs[b] = Sign(-signs[a])
        on1 = [a, b] if s1 > 0 else [b, a]
        on2 = [b, a] if s2 > 0 else [a, b]
        _insert_passages(links, p1, q1, [(x, first_over) for x in on1], touched)
        if (p2, q2) == (p1, q1):
            raise MoveError("an R2 creation needs two different edges")
        _insert_passages(links, p2, q2, [(x, not first_over) for x in on2], touched)
    faces = d.faces.updated(links, signs, touched) if _faces_ready(d) else None
    return Diagram._trusted(None, signs, links, faces)


def _faces_ready(d: Diagram) -> bool:
    return d._faces is not None


def _swap_triangle(links: Links, darts: tuple[int, ...], touched: set[int]) -> None:
    """R3: reverse the order of the two passages on each edge of the triangle."""
    twin = links.twin
    edges = []
    for x in darts:
        t = twin[x]
        out_d, in_d = (x, t) if x & 1 else (t, x)
        edges.append((out_d - 1, in_d))  # (in dart of the first passage, in dart of the second)
    for in_x, in_y in edges:
        out_x, out_y = in_x + 1, in_y + 1
        prev, nxt = twin[in_x], twin[out_y]
        touched.update((in_x, out_x, in_y, out_y, prev, nxt))
        if prev == out_y:
            # the two passages are all their closed strand has: (x y) and (y x) are the same cycle
            continue
        twin[prev] = in_y
        twin[in_y] = prev
        twin[out_y] = in_x
        twin[in_x] = out_y
        twin[out_x] = nxt
        twin[nxt] = out_x
