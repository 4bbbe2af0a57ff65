"""Moves (a)-(c) keep the knot type of both closures; the end pull (d) is the only one that may not.

Checked on the closed-up link (knotcore.closure picks the closing arcs so that the link is the same
whatever R1-R3 did, also with several open strands), on each strand closed on its own, and on the
linking numbers of the closures.
"""

from hypothesis import given
from strategies import diagrams, fresh

from knotcore.closure import over_closure, under_closure
from knotcore.diagram import Diagram, Kind, Strand
from knotcore.invariants import alexander, drawn_linking_numbers, jones, linking_numbers
from knotcore.planarity import is_planar
from knotcore.primitives import MoveKind, find_moves


def alone(d: Diagram, s: int) -> Diagram:
    """Strand ``s`` with every other strand removed."""
    st = d.strands[s]
    keep = tuple(p for p in st.passages if d.kind(p.label) is Kind.SELF)
    return Diagram([Strand(keep, st.closed, st.head, st.tail)], {p.label: d.sign(p.label) for p in keep})


JONES_LIMIT = 40
"""Jones is compared on closures of at most this many crossings: its contraction grows with the widest
boundary it meets, and push-off closures of long random walks can need gigabytes (docs/benchmarks.md)."""


def _jones(c: Diagram) -> object:
    return jones(c) if len(c) <= JONES_LIMIT else None


def type_invariants(d: Diagram) -> list:
    out = [linking_numbers(d), drawn_linking_numbers(d)]
    for close in (over_closure, under_closure):
        for s in range(d.n_strands):
            c = close(alone(d, s))
            out.append((alexander(c), _jones(c)))
        c = close(d)
        out.append((alexander(c), _jones(c), linking_numbers(c)))
    return out


def same(a: object, b: object) -> bool:
    """Equal, where a Jones polynomial left out (None) on either side matches anything."""
    if a is None or b is None:
        return True
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return a == b


@given(diagrams(max_points=9, max_steps=5))
def test_r1_r2_r3_keep_both_closures_and_linking_numbers(d):
    before = type_invariants(d)
    for m in find_moves(d):
        if m.kind is MoveKind.END:
            continue
        r = fresh(m.result)
        assert is_planar(r)
        assert same(type_invariants(r), before), m


@given(diagrams(max_steps=5))
def test_end_pulls_keep_diagrams_planar(d):
    for m in find_moves(d, ["END"]):
        r = fresh(m.result)
        assert len(r) == len(d) - 1 and is_planar(r)
