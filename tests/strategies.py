"""Hypothesis strategies for valid diagrams, grown by valid moves (so planar by construction).

Each strategy draws the number of strands and of growth steps first, so examples shrink toward fewer
strands and fewer crossings.
"""

from __future__ import annotations

from hypothesis import strategies as st

from knotcore.diagram import Diagram, End, Passage, Sign, Strand
from knotcore.primitives import Move, find_moves, find_r1_creations, r1_creation, r2_creation

__all__ = ["base_diagrams", "grown_diagrams", "curve_diagrams", "diagrams", "moves_of", "fresh"]


def fresh(d: Diagram) -> Diagram:
    """The same diagram rebuilt from its strands and signs (drops any cached structure)."""
    return Diagram(d.strands, dict(d.signs) if d.is_signed else None)


@st.composite
def base_diagrams(draw: st.DrawFn, *, max_strands: int = 3, closed: bool = True, out_of_view: bool = True) -> Diagram:
    """Crossing-free open strands, and (when ``closed``) closed strands with one kink (a figure-8 curve)."""
    n = draw(st.integers(1, max_strands))
    strands = []
    signs = {}
    label = 1
    for _ in range(n):
        kind = draw(st.sampled_from(["open", "closed"] if closed else ["open"]))
        if kind == "open":
            ends = [End.FREE, End.OUT_OF_VIEW] if out_of_view else [End.FREE]
            strands.append(Strand((), False, draw(st.sampled_from(ends)), draw(st.sampled_from(ends))))
        else:
            over_first = draw(st.booleans())
            strands.append(Strand((Passage(label, over_first), Passage(label, not over_first)), True))
            signs[label] = draw(st.sampled_from([Sign.POSITIVE, Sign.NEGATIVE]))
            label += 1
    return Diagram(strands, signs)


@st.composite
def grown_diagrams(
    draw: st.DrawFn,
    *,
    max_strands: int = 3,
    max_steps: int = 6,
    closed: bool = True,
    out_of_view: bool = True,
) -> Diagram:
    """A signed planar diagram grown from :func:`base_diagrams` by random R1/R2 creations and R3 moves."""
    d = draw(base_diagrams(max_strands=max_strands, closed=closed, out_of_view=out_of_view))
    steps = draw(st.integers(0, max_steps))
    for _ in range(steps):
        darts = sorted(d.links.twin)
        choice = draw(st.sampled_from(["r1", "r2", "r2", "r3"]))
        if choice == "r1" or not darts:
            ms = find_r1_creations(d)
            if not ms:
                break
            m = draw(st.sampled_from(ms))
        elif choice == "r2":
            faces = sorted(d.faces.orbits.values())
            face = draw(st.sampled_from(faces))
            twin = d.links.twin
            pairs = [(a, b) for a in face for b in face if a != b and twin[a] != b]
            comps = d.components()
            if len(comps) > 1 and draw(st.integers(0, 3)) == 0:
                # push an edge of one component across an edge of another
                a = draw(st.sampled_from(face))
                mine = next(c for c in comps if _strand_of(d, a) in c)
                others = [x for x in darts if _strand_of(d, x) not in mine]
                if not others:
                    continue
                m = r2_creation(d, a, draw(st.sampled_from(others)), first_over=draw(st.booleans()))
            elif not pairs:
                m = r1_creation(d, draw(st.sampled_from(darts)), over_first=draw(st.booleans()))
            else:
                a, b = draw(st.sampled_from(pairs))
                m = r2_creation(d, a, b, first_over=draw(st.booleans()))
        else:
            r3 = [x for x in find_moves(d, ["R3"])]
            if not r3:
                continue
            m = draw(st.sampled_from(r3))
        d = m.result
    return fresh(d)


@st.composite
def curve_diagrams(draw: st.DrawFn, *, max_strands: int = 2, max_points: int = 14, closed: bool = True) -> Diagram:
    """The signed diagram of random 3D walks (realizable by construction); shrinks toward short walks."""
    import numpy as np

    from knotcore.curve import from_curves

    n = draw(st.integers(1, max_strands))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    strands, flags, ends = [], [], []
    for _ in range(n):
        k = draw(st.integers(2, max_points))
        is_closed = closed and k >= 3 and draw(st.booleans())
        strands.append(rng.normal(size=(k, 3)))
        flags.append(is_closed)
        ends.append(None if is_closed else (draw(st.sampled_from(list(End))), draw(st.sampled_from(list(End)))))
    return from_curves(strands, closed=flags, ends=ends).diagram


def diagrams(*, max_points: int = 14, **kw: int) -> st.SearchStrategy[Diagram]:
    """Valid signed diagrams: from random 3D curves (walks of up to ``max_points`` points per strand) or
    grown by random inverse moves (``kw`` go to :func:`grown_diagrams`)."""
    return st.one_of(curve_diagrams(max_points=max_points), grown_diagrams(**kw))


def _strand_of(d: Diagram, dart: int) -> int:
    if dart < 0:
        return (-dart - 1) // 2
    label, over = dart >> 2, (dart & 3) < 2
    return (d.over_position(label) if over else d.under_position(label))[0]


def moves_of(d: Diagram) -> list[Move]:
    """Every detected move of ``d`` (all four kinds)."""
    return find_moves(d)
