"""Planarity of diagrams: Euler characteristic for signed codes, a planar realization for unsigned ones.

A signed diagram is planar iff every connected component of its combinatorial map has
V - E + F = 2. An unsigned code is realizable iff some choice of signs is planar; :func:`realize`
finds one with :func:`networkx.check_planarity` on a graph where each crossing is a wheel on four ports
(the rim fixes the transversal order of the ports up to reflection, and the reflection is the sign).
Realizations need not be unique: at least the mirror drawing (every sign flipped) is another one.

Examples
--------
>>> from knotcore.diagram import Diagram
>>> is_realizable(Diagram.from_gauss_words([[1, 2, -1, -2]], closed=True))
False
>>> is_realizable(Diagram.from_gauss_words([[1, 2, -1, -2]]))
True
"""

from __future__ import annotations

import networkx as nx

from knotcore.cmap import OVER_IN, OVER_OUT, UNDER_IN, UNDER_OUT, head_dart, tail_dart
from knotcore.diagram import Diagram, Sign
from knotcore.errors import NotRealizableError

__all__ = ["euler_characteristics", "is_planar", "check_planar", "realize", "is_realizable"]


def euler_characteristics(diagram: Diagram) -> list[tuple[list[int], int]]:
    """For each connected component: (its strands, V - E + F). Needs signs."""
    faces = diagram.faces
    links = diagram.links
    out = []
    for comp in diagram.components():
        labels = set()
        darts = 0
        ends = 0
        for s in comp:
            st = diagram.strands[s]
            labels.update(p.label for p in st.passages)
            if not st.closed:
                ends += 2
        if not labels and ends == 0:
            out.append((comp, 2))  # an empty closed strand: a circle on its own
            continue
        darts = 4 * len(labels) + ends
        comp_darts = [4 * c + r for c in labels for r in range(4)]
        comp_darts += [d for s in comp if not diagram.strands[s].closed for d in (head_dart(s), tail_dart(s))]
        n_faces = len({faces.face_of[d] for d in comp_darts})
        assert all(d in links.twin for d in comp_darts)
        out.append((comp, len(labels) + ends - darts // 2 + n_faces))
    return out


def check_planar(diagram: Diagram) -> None:
    """Raise :class:`NotRealizableError`, naming the component, unless the signed diagram is planar."""
    if not diagram.is_signed:
        raise NotRealizableError("planarity of signs needs a signed diagram; use realize() for an unsigned one")
    for comp, chi in euler_characteristics(diagram):
        if chi != 2:
            names = ", ".join(str(s + 1) for s in comp)
            raise NotRealizableError(
                f"the signs do not fit a planar drawing: the component of strand(s) {names} has "
                f"V - E + F = {chi}, not 2"
            )


def is_planar(diagram: Diagram) -> bool:
    """Whether a signed diagram can be drawn on the sphere with these signs."""
    try:
        check_planar(diagram)
    except NotRealizableError:
        return False
    return True


def _gadget_graph(diagram: Diagram) -> nx.Graph:
    g = nx.Graph()
    for c in diagram.crossings:
        hub = ("hub", c)
        rim = [("port", 4 * c + r) for r in (OVER_IN, UNDER_IN, OVER_OUT, UNDER_OUT)]
        for i, p in enumerate(rim):
            g.add_edge(hub, p)
            g.add_edge(p, rim[(i + 1) % 4])
    twin = diagram.links.twin
    for d, t in twin.items():
        if d < t:
            a = ("port", d) if d >= 0 else ("end", d)
            b = ("port", t) if t >= 0 else ("end", t)
            mid = ("edge", d, t)
            g.add_edge(a, mid)
            g.add_edge(mid, b)
    return g


def realize(diagram: Diagram) -> Diagram:
    """A signed diagram with the same strands that is planar.

    A signed input is returned as it is when planar. Raises :class:`NotRealizableError` when no
    planar drawing exists.
    """
    if diagram.is_signed:
        check_planar(diagram)
        return diagram
    planar, embedding = nx.check_planarity(_gadget_graph(diagram))
    if not planar:
        raise NotRealizableError(
            "the code cannot be drawn in the plane: no choice of crossing signs gives a planar diagram"
        )
    signs = {}
    for c in diagram.crossings:
        cw = list(embedding.neighbors_cw_order(("hub", c)))
        i = cw.index(("port", 4 * c + OVER_IN))
        before = cw[i - 1]  # the next one counter-clockwise
        signs[c] = Sign.POSITIVE if before == ("port", 4 * c + UNDER_IN) else Sign.NEGATIVE
    out = diagram.with_signs(signs)
    check_planar(out)
    return out


def is_realizable(diagram: Diagram) -> bool:
    """Whether the (signed or unsigned) diagram can be drawn in the plane."""
    try:
        realize(diagram)
    except NotRealizableError:
        return False
    return True
