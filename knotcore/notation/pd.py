"""PD codes (planar diagram codes) as KnotTheory, spherogram, regina and knot_floer_homology read them.

A PD code lists one ``X[i, j, k, l]`` per crossing: the four arcs at the crossing, starting with the
incoming under arc ``i`` and going counter-clockwise, so ``k`` is the outgoing under arc. With the
counter-clockwise orders of knot-conventions.md this gives

- positive crossing: ``X[under-in, over-out, under-out, over-in]``
- negative crossing: ``X[under-in, over-in, under-out, over-out]``

Conventions of :func:`to_pd`:

- Arcs are numbered from ``start`` (1, as KnotInfo and KnotTheory; 0 for tools that count from 0)
  consecutively along the strands, strand by strand. An open strand's first arc is the one leaving its
  head; a closed strand's first arc is the one leaving its first passage (as KnotInfo numbers its knots).
- Crossings are listed in the order their *over* passages are met, strand by strand.
- Open strands are written knotoid-style: the first and the last arc of an open strand appear in one
  crossing each. Strands without crossings, and out-of-view ends, cannot be written (DiagramError).

:func:`parse_pd` reads ``X[1,5,2,4] X[3,1,4,6] ...`` (optionally inside ``PD[...]``, commas allowed),
the list form ``[[1,5,2,4], [3,1,4,6], ...]`` (or with braces, as KnotInfo's ``pd_notation_vector``), or
a Python sequence of 4-sequences. It labels crossings 1..n in the order given. Each strand is oriented by
its under passages; a strand that only passes over is oriented by its arc labels: an open one from its
smaller end arc, a closed one so that its smallest arc is followed by the smaller of its two neighbours,
and on a tie (two arcs, or one) so that its smallest arc leaves the earlier (crossing, position) of the
code. :func:`to_pd` writes codes that these rules read back as they were, except for a closed strand that
passes only once, over: its orientation is not in the code and it is read so that the crossing is positive.

Examples
--------
>>> from knotcore.notation.gauss import parse_gauss, to_gauss
>>> pd = to_pd(parse_gauss("O1+ U2+ O3+ U1+ O2+ U3+", closed=True))
>>> format_pd(pd)
'X[3,1,4,6] X[5,3,6,2] X[1,5,2,4]'
>>> to_gauss(parse_pd("X[1,5,2,4] X[3,1,4,6] X[5,3,6,2]"))
'(O2+ U1+ O3+ U2+ O1+ U3+)'
"""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from dataclasses import dataclass

from knotcore.diagram import Diagram, End, Passage, Sign, Strand
from knotcore.errors import DiagramError, ParseError
from knotcore.notation.gauss import DIGITS, at, read_int
from knotcore.planarity import check_planar, realize

__all__ = ["to_pd", "format_pd", "parse_pd"]

PD = list[tuple[int, int, int, int]]


def to_pd(diagram: Diagram, *, start: int = 1) -> list[tuple[int, int, int, int]]:
    """The PD code of ``diagram`` (see the module docstring for the numbering and the order).

    An unsigned diagram is first realized with :func:`knotcore.planarity.realize`; the realization it
    picks may be one of several (at least its mirror image is another), so the code is one of those.
    Raises :class:`~knotcore.errors.DiagramError` for a strand without crossings or an out-of-view end,
    and :class:`~knotcore.errors.NotRealizableError` when no planar drawing exists.
    """
    if isinstance(start, bool) or not isinstance(start, int):
        raise DiagramError(f"start must be an integer, got {start!r}")
    for s, st in enumerate(diagram.strands):
        if not st.passages:
            raise DiagramError(f"strand {s + 1} has no crossings, and a PD code cannot write a strand without any")
        if not st.closed and End.OUT_OF_VIEW in (st.head, st.tail):
            raise DiagramError(f"strand {s + 1} has an out-of-view end, which a PD code cannot record")
    signed = realize(diagram)
    arcs_in: dict[tuple[int, int], int] = {}
    arcs_out: dict[tuple[int, int], int] = {}
    over_order: list[int] = []
    base = start
    for s, st in enumerate(signed.strands):
        m = len(st.passages)
        for i, p in enumerate(st.passages):
            if st.closed:
                arcs_in[(s, i)] = base + (i - 1 if i else m - 1)
                arcs_out[(s, i)] = base + i
            else:
                arcs_in[(s, i)] = base + i
                arcs_out[(s, i)] = base + i + 1
            if p.over:
                over_order.append(p.label)
        base += m if st.closed else m + 1
    out: PD = []
    for c in over_order:
        o, u = signed.over_position(c), signed.under_position(c)
        if signed.sign(c) > 0:
            out.append((arcs_in[u], arcs_out[o], arcs_out[u], arcs_in[o]))
        else:
            out.append((arcs_in[u], arcs_in[o], arcs_out[u], arcs_out[o]))
    return out


def _check_code(pd: object) -> PD:
    if isinstance(pd, (str, bytes)) or not isinstance(pd, Sequence):
        raise ParseError(f"a PD code is a sequence of 4-tuples of arcs, got {type(pd).__name__}")
    out: PD = []
    for k, x in enumerate(pd):
        if isinstance(x, (str, bytes)) or not isinstance(x, Sequence):
            raise ParseError(f"PD crossing {k + 1}: expected 4 arcs, got {type(x).__name__}")
        if len(x) != 4:
            raise ParseError(f"PD crossing {k + 1}: expected 4 arcs, got {len(x)}")
        for a in x:
            if isinstance(a, bool) or not isinstance(a, numbers.Integral) or a < 0:
                raise ParseError(f"PD crossing {k + 1}: arcs are non-negative integers, got {a!r}")
        out.append((int(x[0]), int(x[1]), int(x[2]), int(x[3])))
    return out


def format_pd(pd: Sequence[Sequence[int]], *, style: str = "X") -> str:
    """Write a PD code as ``X[1,5,2,4] X[3,1,4,6]`` (``style="X"``) or ``[[1,5,2,4],[3,1,4,6]]`` (``"list"``)."""
    code = _check_code(pd)
    if style == "X":
        return " ".join(f"X[{a},{b},{c},{d}]" for a, b, c, d in code)
    if style == "list":
        return "[" + ",".join(f"[{a},{b},{c},{d}]" for a, b, c, d in code) + "]"
    raise ParseError(f"unknown PD style {style!r}: expected 'X' or 'list'")


# -- reading text ------------------------------------------------------------------------------------


def _lex(text: str) -> list[tuple[str, int, int]]:
    out: list[tuple[str, int, int]] = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c.isspace():
            i += 1
        elif c in DIGITS:
            j = i
            while j < n and text[j] in DIGITS:
                j += 1
            out.append(("int", i, read_int(text, i, j)))
            i = j
        elif c in "Xx":
            out.append(("X", i, 0))
            i += 1
        elif text.startswith("PD", i):
            out.append(("PD", i, 0))
            i += 2
        elif c in "[]{},":
            out.append((c, i, 0))
            i += 1
        elif c == "-":
            raise ParseError(f"'-' at {at(text, i)}: PD arc labels are non-negative integers")
        else:
            raise ParseError(f"stray character {c!r} at {at(text, i)}")
    return out


class _Reader:
    """Recursive descent over the PD tokens."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.toks = _lex(text)
        self.pos = 0

    def peek(self) -> str:
        return self.toks[self.pos][0] if self.pos < len(self.toks) else ""

    def where(self) -> str:
        if self.pos < len(self.toks):
            return at(self.text, self.toks[self.pos][1])
        return at(self.text, len(self.text))

    def take(self, kind: str, context: str) -> tuple[str, int, int]:
        if self.peek() != kind:
            found = repr(self.text[self.toks[self.pos][1]]) if self.pos < len(self.toks) else "the end"
            raise ParseError(f"expected {kind!r} {context} at {self.where()}, found {found}")
        tok = self.toks[self.pos]
        self.pos += 1
        return tok

    def quad(self, opener: str, k: int) -> tuple[int, int, int, int]:
        open_tok = self.toks[self.pos - 1]
        closer = "]" if opener == "[" else "}"
        arcs = []
        for m in range(4):
            if m:
                if self.peek() == closer:
                    raise ParseError(f"crossing {k} opened at {at(self.text, open_tok[1])} has {m} arcs, expected 4")
                self.take(",", f"between the arcs of crossing {k}")
            arcs.append(self.take("int", f"(arc {m + 1} of crossing {k})")[2])
        if self.peek() == ",":
            raise ParseError(f"crossing {k} opened at {at(self.text, open_tok[1])} has more than 4 arcs")
        self.take(closer, f"to close crossing {k}")
        return (arcs[0], arcs[1], arcs[2], arcs[3])

    def xs(self) -> PD:
        out: PD = []
        while self.peek() == "X" or (out and self.peek() == ","):
            if self.peek() == ",":
                self.pos += 1
            self.take("X", f"to start crossing {len(out) + 1}")
            self.take("[", f"after X of crossing {len(out) + 1}")
            out.append(self.quad("[", len(out) + 1))
        return out

    def code(self) -> PD:
        if not self.toks:
            raise ParseError("empty PD code: a PD code needs at least one crossing")
        first = self.peek()
        if first == "PD":
            self.pos += 1
            self.take("[", "after PD")
            out = self.xs()
            self.take("]", "to close PD[")
        elif first == "X":
            out = self.xs()
        elif first in ("[", "{"):
            closer = "]" if first == "[" else "}"
            self.pos += 1
            out = []
            while self.peek() != closer:
                if out:
                    self.take(",", "between crossings")
                kind = self.peek()
                if kind not in ("[", "{"):
                    raise ParseError(f"expected '[' to start crossing {len(out) + 1} at {self.where()}")
                self.pos += 1
                out.append(self.quad(kind, len(out) + 1))
            self.take(closer, "to close the list of crossings")
        else:
            found = self.text[self.toks[0][1]]
            raise ParseError(f"a PD code starts with X[, PD[ or [[, not {found!r} at {self.where()}")
        if self.pos < len(self.toks):
            raise ParseError(f"unexpected {self.peek()!r} at {self.where()} after the end of the PD code")
        if not out:
            raise ParseError("empty PD code: a PD code needs at least one crossing")
        return out


# -- building the diagram ----------------------------------------------------------------------------


@dataclass(slots=True)
class _Component:
    """A traced strand: its passages as (crossing, in position, out position) and its arcs in order.

    For a closed strand ``arcs[k]`` enters passage ``k``; for an open one ``arcs[k]`` enters passage ``k``
    and the extra last arc leaves the last passage.
    """

    passages: list[tuple[int, int, int]]
    arcs: list[int]
    closed: bool

    def reversed(self) -> _Component:
        rev = [(c, o, i) for c, i, o in reversed(self.passages)]
        if self.closed:
            # arcs[k] entered passage k; reversed, the arc that entered passage k now leaves it
            arcs = [self.arcs[(len(self.arcs) - k) % len(self.arcs)] for k in range(len(self.arcs))]
            return _Component(rev, arcs, True)
        return _Component(rev, self.arcs[::-1], False)


def _trace(code: PD) -> list[_Component]:
    slots: dict[int, list[tuple[int, int]]] = {}
    for k, x in enumerate(code):
        for pos, a in enumerate(x):
            slots.setdefault(a, []).append((k, pos))
    for a, where in slots.items():
        if len(where) > 2:
            spots = ", ".join(f"{k + 1}" for k, _ in where)
            raise ParseError(f"arc {a} appears {len(where)} times (in crossings {spots}); an arc has two ends")

    def other(k: int, pos: int) -> tuple[int, int] | None:
        where = slots[code[k][pos]]
        if len(where) == 1:
            return None
        return where[1] if where[0] == (k, pos) else where[0]

    seen: set[tuple[int, int]] = set()
    comps: list[_Component] = []

    def walk(k: int, pos: int, closed: bool) -> _Component:
        passages: list[tuple[int, int, int]] = []
        arcs: list[int] = []
        cur: tuple[int, int] | None = (k, pos)
        while cur is not None and cur not in seen:
            ck, cp = cur
            out_pos = (cp + 2) % 4
            seen.add(cur)
            seen.add((ck, out_pos))
            arcs.append(code[ck][cp])
            passages.append((ck, cp, out_pos))
            cur = other(ck, out_pos)
            if cur is None:
                arcs.append(code[ck][out_pos])
        return _Component(passages, arcs, closed)

    for a in sorted(slots):
        where = slots[a]
        if len(where) == 1 and where[0] not in seen:
            comps.append(walk(*where[0], closed=False))
    for k in range(len(code)):
        for pos in range(4):
            if (k, pos) not in seen:
                comps.append(walk(k, pos, closed=True))
    return comps


def _orient(comp: _Component) -> _Component:
    forward = {p[1] == 0 for p in comp.passages if p[1] in (0, 2)}
    if len(forward) == 2:
        a = next(p[0] for p in comp.passages if p[1] == 0)
        b = next(p[0] for p in comp.passages if p[1] == 2)
        raise ParseError(
            f"crossings {min(a, b) + 1} and {max(a, b) + 1} orient one strand in opposite directions "
            f"(X[i,j,k,l] runs its under strand from i to k)"
        )
    if forward:
        return comp if forward.pop() else comp.reversed()
    if not comp.closed:
        return comp if comp.arcs[0] < comp.arcs[-1] else comp.reversed()
    arcs = comp.arcs
    m = len(arcs)
    lo = min(range(m), key=lambda k: arcs[k])
    nxt, prev = arcs[(lo + 1) % m], arcs[(lo - 1) % m]
    if nxt != prev:
        return comp if nxt < prev else comp.reversed()
    # tie: the smallest arc enters passage lo forward, and leaves it when reversed
    c_in, p_in, _ = comp.passages[lo]
    c_prev, _, p_prev_out = comp.passages[(lo - 1) % m]
    leaves_forward = (c_prev, p_prev_out)
    leaves_reversed = (c_in, p_in)
    return comp if leaves_forward < leaves_reversed else comp.reversed()


def parse_pd(code: str | Sequence[Sequence[int]]) -> Diagram:
    """Read a PD code (text or a sequence of 4-sequences) as a signed diagram; see the module docstring.

    Crossings are labelled 1..n in the order given. Strands with two arcs seen once are open (free ends),
    the others closed; strands are ordered by their smallest arc, a closed one starting at the passage
    its smallest arc leaves. Raises :class:`~knotcore.errors.ParseError` for malformed codes and
    :class:`~knotcore.errors.NotRealizableError` when the code is not planar.
    """
    pd = _Reader(code).code() if isinstance(code, str) else _check_code(code)
    if not pd:
        raise ParseError("empty PD code: a PD code needs at least one crossing")
    comps = [_orient(c) for c in _trace(pd)]
    comps.sort(key=lambda c: min(c.arcs))
    strands: list[Strand] = []
    signs: dict[int, Sign] = {}
    for comp in comps:
        passages = comp.passages
        if comp.closed:
            lo = min(range(len(comp.arcs)), key=lambda k: comp.arcs[k])
            start = lo - 1  # the smallest arc enters passage lo, so it leaves passage lo - 1
            passages = passages[start:] + passages[:start]
        out = []
        for k, p_in, _p_out in passages:
            if p_in in (1, 3):
                signs[k + 1] = Sign.POSITIVE if p_in == 3 else Sign.NEGATIVE
            out.append(Passage(k + 1, p_in in (1, 3)))
        strands.append(Strand(tuple(out), comp.closed))
    diagram = Diagram(strands, signs)
    check_planar(diagram)
    return diagram
