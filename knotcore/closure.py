"""Closures of open strands: join each strand's tail back to its head over (or under) everything.

Two rules, chosen per connected component of the diagram.

**One open strand in the component: a shortest arc through the faces.** The closure arc starts at the
tail end, which lies in one face of the drawing, and ends at the head end. It is routed by a
breadth-first search in the dual graph (one step = crossing one edge into the neighbouring face), so it
crosses as few edges as possible; each crossed edge gets a new crossing where the closure arc is the
over strand (:func:`over_closure`) or the under strand (:func:`under_closure`). A shortest route never
crosses one edge twice, and when both ends lie on one face the arc crosses nothing. Any route gives the
same knot type, because the arc can slide over (under) everything.

Sign of a new crossing. Darts follow :mod:`knotcore.cmap`: the face ``face_of[x]`` lies on the right of
dart ``x`` walked away from its vertex. Let the crossed edge run, in the direction of its strand, along
the dart ``x`` (the head dart or an out dart), and let the closure arc cross it from the face on the
strand's left to the face on its right. With the strand along ``+x`` (left is ``+y``) the closure arc
runs along ``-y``. For the over-closure ``o = (0, -1)``, ``u = (1, 0)`` and ``o × u = +1``; for the
under-closure ``o = (1, 0)``, ``u = (0, -1)`` and ``o × u = -1``. Hence

    sign = (+1 if the arc crosses from left to right else -1) * (+1 if the arc is over else -1).

**Several open strands in the component.** Closure arcs are stacked: strand ``s``'s arc lies above
(over-closure; below, under-closure) the arcs of the open strands before it and below those after it,
so where arcs cross, the later one is over (under). A shortest arc is then not well defined for every
strand: the vertical segments that join a *later* strand's ends to its higher arc pierce the level of
``s``'s arc, and passing either side of such an end gives different links (found by
``tests/test_move_invariance.py``: two shortest routes of one diagram gave linking numbers 1 and 2, and
an R2 move switched between them). The canonical choice used here is the **push-off**: a parallel copy
of the strand on its right, traced back from tail to head. It is homotopic to the strand itself in the
plane minus the other strands' ends, and R1-R3 moves never move an end across a strand, so the link
type is invariant under (a)-(c); with one open strand it is the knot type of the shortest arc. Per
open strand ``s`` of a component, in strand order:

- no later open strand: the shortest arc, as above (nothing obstructs the top arc);
- exactly one later open strand ``t``: the plane minus ``t``'s two ends has fundamental group Z, so an
  arc's class is fixed by its signed intersection number with ``t`` (+1 where it crosses ``t`` from left
  to right). The push-off has ``-sum(e_c)`` over the crossings ``c`` of ``s`` with ``t``, where ``e_c``
  is the sign of ``c`` if ``s`` is over there and minus it otherwise. A breadth-first search over
  (face, intersection number) finds a shortest arc with that number (it may cross ``t``'s end edges to
  wind around an end); if that arc would cross itself, the push-off is used instead;
- two or more later open strands: the push-off itself. It adds a copy crossing next to every passage of
  the strand, and one more where two copies meet (at a self-crossing, or where two pushed-off strands
  cross); the signs of these follow from a local frame at each
  crossing (over strand along +x, under strand along +y for a positive crossing and -y for a negative
  one, each copy offset to the right of its strand and running the opposite way). Where a copy meets
  itself, the part met later along the copy is over (under-closure: under).

Every result is checked with :func:`knotcore.planarity.check_planar`. Strands are closed in strand
order and keep their indices: a closed strand reads its old passages (with the new crossings inserted)
and then its closure arc's passages from tail to head. Closed strands are left alone; the kinds of ends
(free or out of view) are ignored. An unsigned diagram is realized first with
:func:`knotcore.planarity.realize` (which may pick the mirror drawing, see there).

Examples
--------
>>> from knotcore.diagram import Diagram
>>> trefoil_arc = Diagram.from_gauss_words([[1, -2, 3, -1, 2, -3]])
>>> closed = over_closure(trefoil_arc)
>>> closed.strands[0].closed, len(closed)
(True, 3)
>>> clasp = Diagram.from_gauss_words([[1, -2], [-1, 2]], signs={1: 1, 2: 1})
>>> len(over_closure(clasp)), len(_push_off(clasp, {0, 1}, True))  # the push-off: 2 x 2 at each crossing
(2, 8)
"""

from __future__ import annotations

from collections import deque

from knotcore.cmap import end_of, head_dart, tail_dart
from knotcore.diagram import Diagram, Passage, Sign, Strand
from knotcore.errors import KnotcoreError
from knotcore.planarity import check_planar, is_planar, realize

__all__ = ["over_closure", "under_closure", "close", "closure_route"]

_Step = tuple[int, bool]  # (crossing label, over?) of one passage


def over_closure(d: Diagram) -> Diagram:
    """Close every open strand by an arc from its tail to its head passing over everything."""
    return close(d, over=True)


def under_closure(d: Diagram) -> Diagram:
    """Close every open strand by an arc from its tail to its head passing under everything."""
    return close(d, over=False)


def close(d: Diagram, *, over: bool = True) -> Diagram:
    """The over-closure (``over=True``) or under-closure of ``d``; see the module docstring."""
    out = realize(d)
    later: dict[int, list[int]] = {}
    for comp in out.components():
        open_here = sorted(s for s in comp if not out.strands[s].closed)
        for k, s in enumerate(open_here):
            later[s] = open_here[k + 1 :]
    pushed = {s for s, ts in later.items() if len(ts) >= 2}
    if pushed:
        out = _push_off(out, pushed, over)
    for s in sorted(later):
        if s in pushed:
            continue
        if later[s]:
            route = _route_in_class(out, s, later[s][0])
            closed = None if route is None else _close_strand(out, s, over, route)
            out = closed if closed is not None and is_planar(closed) else _push_off(out, {s}, over)
        else:
            out = _close_strand(out, s, over, closure_route(out, s))
    check_planar(out)
    return out


def closure_route(d: Diagram, strand: int) -> list[int]:
    """The darts whose edges a shortest closure arc of ``strand`` crosses, in order from tail to head.

    Each dart lies on the side of its edge that the arc comes from. ``d`` must be signed and the strand
    open. This is the route :func:`close` takes for the last open strand of a component.
    """
    if not 0 <= strand < d.n_strands:
        raise KnotcoreError(f"there is no strand {strand} (the diagram has {d.n_strands}, indexed from 0)")
    if d.strands[strand].closed:
        raise KnotcoreError(f"strand {strand} is closed already: only open strands have a closure arc")
    faces = d.faces
    twin = d.links.twin
    face_of = faces.face_of
    start = face_of[tail_dart(strand)]
    goal = face_of[head_dart(strand)]
    if start == goal:
        return []
    came: dict[int, int | None] = {start: None}
    via: dict[int, int] = {}
    queue = deque([start])
    while queue:
        f = queue.popleft()
        for x in faces.orbits[f]:
            g = face_of[twin[x]]
            if g in came:
                continue
            came[g] = f
            via[g] = x
            if g == goal:
                queue.clear()
                break
            queue.append(g)
    if goal not in came:  # pragma: no cover - both ends of a strand lie in one connected component
        raise KnotcoreError(f"the ends of strand {strand} lie in different components of the map")
    route = []
    f = goal
    while came[f] is not None:
        route.append(via[f])
        f = came[f]  # type: ignore[assignment]
    route.reverse()
    return route


def _route_in_class(d: Diagram, s: int, t: int) -> list[int] | None:
    """A shortest route for ``s``'s arc whose signed intersection number with ``t`` is the push-off's.

    None when the route found would cross an edge twice (then the arc would have to cross itself).
    """
    where = d.links.strand_of_darts()
    target = 0
    for c, v in d.signs.items():
        po, pu = d.over_position(c), d.under_position(c)
        if (po[0], pu[0]) == (s, t):
            target -= int(v)  # s over t: s x t = sign; the reversed copy contributes -sign
        elif (po[0], pu[0]) == (t, s):
            target += int(v)
    faces = d.faces
    twin = d.links.twin
    face_of = faces.face_of
    start = (face_of[tail_dart(s)], 0)
    goal = (face_of[head_dart(s)], target)
    came: dict[tuple[int, int], tuple[tuple[int, int], int] | None] = {start: None}
    queue = deque([start])
    while queue and goal not in came:
        state = queue.popleft()
        f, i = state
        for x in faces.orbits[f]:
            g = face_of[twin[x]]
            if where[x][0] == t:
                nxt = (g, i + (1 if not _is_forward(x) else -1))  # crossing t from its left to its right: +1
            elif g == f:
                continue
            else:
                nxt = (g, i)
            if nxt not in came:
                came[nxt] = (state, x)
                queue.append(nxt)
    route = []
    state = goal
    while came[state] is not None:
        state, x = came[state]  # type: ignore[misc]
        route.append(x)
    route.reverse()
    edges = [where[x] for x in route]
    return route if len(set(edges)) == len(edges) else None


def _is_forward(x: int) -> bool:
    """Whether walking away from the vertex of dart ``x`` follows its strand's direction."""
    if x < 0:
        return end_of(x)[1] == "head"
    return (x & 1) == 1  # roles 1 and 3 are the out darts


def _close_strand(d: Diagram, s: int, over: bool, route: list[int]) -> Diagram:
    """Close strand ``s`` by an arc crossing the edges of ``route`` (each at most once) in order."""
    where = d.links.strand_of_darts()
    next_label = max(d.crossings, default=0) + 1
    signs = {c: int(v) for c, v in d.signs.items()}
    inserts: dict[int, dict[int, Passage]] = {}
    arc: list[Passage] = []
    for x in route:
        strand, edge = where[x]
        label = next_label
        next_label += 1
        left_to_right = not _is_forward(x)  # the arc leaves the face on the right of x
        signs[label] = (1 if left_to_right else -1) * (1 if over else -1)
        per_strand = inserts.setdefault(strand, {})
        if edge in per_strand:  # pragma: no cover - callers pass routes that cross each edge at most once
            raise KnotcoreError(f"the closure route crosses edge {edge} of strand {strand} twice")
        per_strand[edge] = Passage(label, not over)
        arc.append(Passage(label, over))
    strands = []
    for t, st in enumerate(d.strands):
        passages = list(st.passages)
        for edge in sorted(inserts.get(t, {}), reverse=True):
            passages.insert(edge, inserts[t][edge])
        if t == s:
            strands.append(Strand(tuple(passages) + tuple(arc), closed=True))
        else:
            strands.append(Strand(tuple(passages), st.closed, st.head, st.tail))
    return Diagram(strands, {c: Sign(v) for c, v in signs.items()})


def _push_off(d: Diagram, doubled: set[int], over: bool) -> Diagram:
    """Close the open strands in ``doubled`` by push-off copies (see the module docstring)."""
    signs: dict[int, int] = {c: int(v) for c, v in d.signs.items()}
    next_label = max(d.crossings, default=0) + 1
    along: dict[tuple[int, int], list[_Step]] = {}  # (strand, index) -> passages along the strand there
    along_copy: dict[tuple[int, int], list[_Step]] = {}  # ... along the copy, in the copy's direction
    for c in d.crossings:
        sigma = signs[c]
        po, pu = d.over_position(c), d.under_position(c)
        # local frame: over strand along d_o = (1, 0), under strand along d_u = (0, sigma); a copy runs
        # the opposite way on the right of its strand, right((x, y)) = (y, -x)
        dirs = {"o": (1, 0), "u": (0, sigma), "O": (-1, 0), "U": (0, -sigma)}
        curves = ["o", "u"] + (["O"] if po[0] in doubled else []) + (["U"] if pu[0] in doubled else [])
        # offsets of each line: o and u through the origin, O at right(d_o) = (0, -1), U at right(d_u)
        offset = {"o": (0, 0), "u": (0, 0), "O": (0, -1), "U": (sigma, 0)}
        label = {("o", "u"): c}
        hits: dict[str, list[tuple[int, int, bool]]] = {k: [] for k in curves}  # (coordinate, label, over)
        for x in [k for k in curves if k in "oO"]:
            for y in [k for k in curves if k in "uU"]:
                if (x, y) != ("o", "u"):
                    label[(x, y)] = next_label
                    next_label += 1
                lab = label[(x, y)]
                x_over = _x_over(x, y, po, pu, over)
                top, bottom = (x, y) if x_over else (y, x)
                (ox, oy), (ux, uy) = dirs[top], dirs[bottom]
                signs[lab] = ox * uy - oy * ux
                for me, other in ((x, y), (y, x)):
                    dx, dy = dirs[me]
                    px, py = offset[other]
                    hits[me].append((dx * px + dy * py, lab, me == top))  # where ``other`` meets ``me``
        for k in curves:
            steps = [(lab, is_over) for _, lab, is_over in sorted(hits[k])]
            pos = po if k in "oO" else pu
            (along if k in "ou" else along_copy)[pos] = steps
    strands = []
    for s, st in enumerate(d.strands):
        passages = [Passage(lab, ov) for i in range(len(st)) for lab, ov in along[(s, i)]]
        if s in doubled:
            passages += [Passage(lab, ov) for i in reversed(range(len(st))) for lab, ov in along_copy[(s, i)]]
            strands.append(Strand(tuple(passages), closed=True))
        else:
            strands.append(Strand(tuple(passages), st.closed, st.head, st.tail))
    return Diagram(strands, {c: Sign(v) for c, v in signs.items()})


def _x_over(x: str, y: str, po: tuple[int, int], pu: tuple[int, int], over: bool) -> bool:
    """Whether curve ``x`` (``o`` or its copy ``O``) passes over curve ``y`` (``u`` or its copy ``U``)."""
    if x == "o" and y == "u":
        return True
    if x == "o" or y == "u":  # exactly one is a copy: it is over in the over-closure
        return (x == "O") == over
    # two copies: the later strand's copy is higher; on one strand, the part met later along the copy
    # (tail to head, so the smaller passage index) is higher; "higher" is over in the over-closure
    if po[0] != pu[0]:
        return (po[0] > pu[0]) == over
    return (po[1] < pu[1]) == over
