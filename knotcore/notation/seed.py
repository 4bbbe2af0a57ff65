"""The seed paper's notation: each crossing's first-passage state, then the crossing sequence.

The seed (shared/seed-paper.txt, Section III, Figs. 8 and 9) describes a rope by its crossings, each with
the state of its *first* passage when the rope is traced from its beginning (``1`` over, ``0`` under),
and by the sequence of crossings met from beginning to end. For two or more ropes ``L1``, ``L2``, ...
each crossing is also typed ``X`` (mutual: it joins two ropes) or ``Z`` (self); the first passage of a
mutual crossing is the one on the lower-numbered rope. The text form::

    code     := [ entries ] ";" sequence
    entries  := entry ( [ "," ] entry )*
    entry    := label "(" [ kind ] state ")"        kind: "X" | "Z" (or lower case); state: "1" | "0"
    sequence := body                                 one rope: its ends are free unless marked
              | rope ( "|" rope )*                  named ropes L1, L2, ... in this order
    rope     := "L" number ":" body                 named ropes' ends are out of view unless marked
    body     := [ end ] ( labels | "-" ) [ end ]    "-" is a rope with no crossings
    end      := "..."                               this end runs out of view
              | "*"                                 this end is free
    labels   := label ( [ "," ] label )*

Whitespace is free between tokens. In the named form every crossing carries its kind; in the one-rope
form a kind is optional and, when given, must be ``Z``. A single rope in the seed has both ends in view
(free ends); the seed's two-rope scenes have ropes running out of the view, hence the defaults. The
notation has no signs (they are dropped) and no closed strands.

Examples
--------
>>> d = parse_seed("1(1) 2(0) 3(1); 1 2 3 1 2 3")
>>> from knotcore.notation.gauss import to_gauss
>>> to_gauss(d)
'O1 U2 O3 U1 O2 U3'
>>> to_seed(parse_seed("1(X1) 2(Z0); L1: 1 2 2 | L2: 1"))
'1(X1) 2(Z0); L1: 1 2 2 | L2: 1'
>>> seed_states(d)
{1: ('Z', 1), 2: ('Z', 0), 3: ('Z', 1)}
"""

from __future__ import annotations

from dataclasses import dataclass

from knotcore.diagram import Diagram, End, Passage, Strand
from knotcore.errors import DiagramError, ParseError
from knotcore.notation.gauss import DIGITS, at, read_int

__all__ = ["parse_seed", "to_seed", "seed_states"]


@dataclass(frozen=True, slots=True)
class _Entry:
    label: int
    kind: str | None
    state: int
    col: int


@dataclass(slots=True)
class _Rope:
    labels: list[tuple[int, int]]  # (label, offset)
    head: End
    tail: End


class _Cursor:
    """A position in the text with the small reading steps the grammar needs."""

    def __init__(self, text: str, pos: int = 0, end: int | None = None) -> None:
        self.text = text
        self.pos = pos
        self.end = len(text) if end is None else end

    def skip(self) -> None:
        while self.pos < self.end and self.text[self.pos].isspace():
            self.pos += 1

    def peek(self) -> str:
        self.skip()
        return self.text[self.pos] if self.pos < self.end else ""

    def where(self) -> str:
        return at(self.text, self.pos)

    def number(self, what: str) -> tuple[int, int]:
        self.skip()
        start = self.pos
        while self.pos < self.end and self.text[self.pos] in DIGITS:
            self.pos += 1
        if self.pos == start:
            found = repr(self.text[start]) if start < self.end else "the end"
            raise ParseError(f"expected {what} at {at(self.text, start)}, found {found}")
        return read_int(self.text, start, self.pos), start

    def label(self) -> tuple[int, int]:
        value, start = self.number("a crossing label")
        if value == 0:
            raise ParseError(f"crossing labels are positive integers; got 0 at {at(self.text, start)}")
        return value, start

    def expect(self, char: str, context: str) -> None:
        if self.peek() != char:
            found = repr(self.text[self.pos]) if self.pos < self.end else "the end"
            raise ParseError(f"expected {char!r} {context} at {self.where()}, found {found}")
        self.pos += 1


def _entries(text: str, end: int) -> list[_Entry]:
    cur = _Cursor(text, 0, end)
    out: list[_Entry] = []
    seen: dict[int, int] = {}
    while True:
        c = cur.peek()
        if not c:
            return out
        if c == "," and out:
            cur.pos += 1
            if cur.peek() in ("", ","):
                raise ParseError(f"expected a crossing entry such as 1(0) after ',' at {at(text, cur.pos - 1)}")
        label, col = cur.label()
        cur.expect("(", f"after crossing {label}")
        kind = None
        if cur.peek() in ("X", "Z", "x", "z"):
            kind = cur.peek().upper()
            cur.pos += 1
        value, vcol = cur.number(f"the state (1 or 0) of crossing {label}")
        if value not in (0, 1) or cur.pos - vcol != 1:
            raise ParseError(
                f"the state of crossing {label} at {at(text, vcol)} is {text[vcol : cur.pos]!r}: expected 1 (first "
                f"passage over) or 0 (first passage under)"
            )
        cur.expect(")", f"to close the state of crossing {label}")
        if label in seen:
            raise ParseError(f"crossing {label} is listed twice, at {at(text, seen[label])} and {at(text, col)}")
        seen[label] = col
        out.append(_Entry(label, kind, value, col))


def _body(cur: _Cursor, default: End, name: str) -> _Rope:
    text = cur.text

    def end_mark() -> End | None:
        c = cur.peek()
        if c == "*":
            cur.pos += 1
            return End.FREE
        if c == ".":
            start = cur.pos
            while cur.pos < cur.end and text[cur.pos] == ".":
                cur.pos += 1
            if cur.pos - start != 3:
                raise ParseError(f"expected '...' (three dots) at {at(text, start)}, got {cur.pos - start} dot(s)")
            return End.OUT_OF_VIEW
        return None

    head = end_mark() or default
    labels: list[tuple[int, int]] = []
    empty = cur.peek() == "-"
    if empty:
        cur.pos += 1
    else:
        while cur.peek() in DIGITS:
            labels.append(cur.label())
            if cur.peek() == ",":
                cur.pos += 1
                if cur.peek() not in DIGITS:
                    raise ParseError(f"expected a crossing label after ',' at {at(text, cur.pos - 1)} in {name}")
    cur.skip()
    mark = cur.pos
    tail = end_mark() or default
    c = cur.peek()
    if c and c != "|":
        if mark != cur.pos or c in "*.":
            raise ParseError(f"the end mark at {at(text, mark)} is inside {name}: end marks go at its start or end")
        if c == "-":
            what = "is already marked empty" if empty else "has crossings"
            raise ParseError(f"'-' at {cur.where()} stands for a rope with no crossings, but {name} {what}")
        raise ParseError(f"stray character {c!r} at {cur.where()} in {name}")
    if not labels and not empty:
        raise ParseError(f"{name} at {cur.where()} has no crossings: write '-' for a rope with no crossings")
    return _Rope(labels, head, tail)


def _ropes(text: str, start: int) -> tuple[list[_Rope], bool]:
    """The ropes of the sequence and whether they are named (L1: ...)."""
    cur = _Cursor(text, start)
    if cur.peek() not in ("L", "l"):
        rope = _body(cur, End.FREE, "the sequence")
        if cur.peek() == "|":
            raise ParseError(f"'|' at {cur.where()}: several ropes are written L1: ... | L2: ...")
        return [rope], False
    ropes: list[_Rope] = []
    while True:
        cur.skip()
        if cur.peek() not in ("L", "l"):
            raise ParseError(f"expected rope name L{len(ropes) + 1} at {cur.where()}")
        ncol = cur.pos
        cur.pos += 1
        number, _ = cur.number("the rope number after 'L'")
        if number != len(ropes) + 1:
            raise ParseError(f"expected rope name L{len(ropes) + 1} at {at(text, ncol)}, got L{number}")
        cur.expect(":", f"after L{number}")
        ropes.append(_body(cur, End.OUT_OF_VIEW, f"rope L{number}"))
        if not cur.peek():
            return ropes, True
        cur.expect("|", "between ropes")


def _rope_where(named: bool, rope: int, index: int) -> str:
    return f"rope L{rope + 1}, position {index + 1}" if named else f"position {index + 1}"


def parse_seed(text: str) -> Diagram:
    """Read the seed notation (see the module docstring) as an unsigned diagram of open strands.

    Checks that every listed crossing is in the sequence twice and every crossing of the sequence is
    listed, and that each kind (X/Z) matches whether the crossing joins two ropes; errors name the
    crossing and where.
    """
    if not isinstance(text, str):
        raise ParseError(f"a seed code is text, got {type(text).__name__}")
    semi = text.find(";")
    if semi < 0:
        raise ParseError("a seed code needs ';' between the crossing states and the sequence, as in 1(1); 1 1")
    second = text.find(";", semi + 1)
    if second >= 0:
        raise ParseError(f"a second ';' at {at(text, second)}: a seed code has one, after the crossing states")
    entries = _entries(text, semi)
    ropes, named = _ropes(text, semi + 1)
    listed = {e.label: e for e in entries}
    seen: dict[int, list[tuple[int, int]]] = {}
    for r, rope in enumerate(ropes):
        for i, (label, _col) in enumerate(rope.labels):
            places = seen.setdefault(label, [])
            places.append((r, i))
            if len(places) == 3:
                spots = ", ".join(_rope_where(named, *p) for p in places)
                raise DiagramError(f"crossing {label} is in the sequence three times: at {spots}")
            if label not in listed:
                raise DiagramError(
                    f"crossing {label} is in the sequence ({_rope_where(named, r, i)}) but not listed with a state"
                )
    for e in entries:
        places = seen.get(e.label, [])
        if not places:
            raise DiagramError(f"crossing {e.label} is listed at {at(text, e.col)} but is not in the sequence")
        if len(places) == 1:
            raise DiagramError(
                f"crossing {e.label} appears once in the sequence, at {_rope_where(named, *places[0])}: "
                f"a crossing is passed twice"
            )
        mutual = places[0][0] != places[1][0]
        if named and e.kind is None:
            raise ParseError(
                f"crossing {e.label} at {at(text, e.col)} has no kind: with named ropes every crossing is typed "
                f"X (mutual) or Z (self), as in {e.label}({'X' if mutual else 'Z'}{e.state})"
            )
        if e.kind == "X" and not mutual:
            raise DiagramError(
                f"crossing {e.label} is typed X (mutual) at {at(text, e.col)} but both its passages are on "
                + (f"rope L{places[0][0] + 1}" if named else "the one rope")
            )
        if e.kind == "Z" and mutual:
            raise DiagramError(
                f"crossing {e.label} is typed Z (self) at {at(text, e.col)} but it joins ropes "
                f"L{places[0][0] + 1} and L{places[1][0] + 1}"
            )
    first_done: set[int] = set()
    strands = []
    for rope in ropes:
        passages = []
        for label, _col in rope.labels:
            first = label not in first_done
            first_done.add(label)
            over = (listed[label].state == 1) == first
            passages.append(Passage(label, over))
        strands.append(Strand(tuple(passages), False, rope.head, rope.tail))
    return Diagram(strands)


def seed_states(diagram: Diagram) -> dict[int, tuple[str, int]]:
    """Crossing label -> (``"X"`` or ``"Z"``, first-passage state 1/0), the seed's per-crossing record.

    The first passage is the first in strand order, then along the strand (:meth:`Diagram.first_is_over`).
    """
    return {c: (diagram.kind(c).value, int(diagram.first_is_over(c))) for c in diagram.crossings}


def _end_text(end: End, default: End) -> str:
    if end is default:
        return ""
    return "..." if end is End.OUT_OF_VIEW else "*"


def to_seed(diagram: Diagram) -> str:
    """The seed notation of ``diagram``: ``1(1) 2(0); 1 2 1 2`` or ``1(X1) 2(Z0); L1: 1 2 2 | L2: 1``.

    Crossings are listed by label. One strand prints in the one-rope form (ends free unless marked
    ``...``), several in the named form with kinds (ends out of view unless marked ``*``). Signs are
    dropped; closed strands raise :class:`~knotcore.errors.DiagramError` (the seed describes ropes).
    """
    strands = diagram.strands
    for s, st in enumerate(strands):
        if st.closed:
            raise DiagramError(f"strand {s + 1} is closed: the seed notation describes ropes, which have ends")
    named = len(strands) > 1
    states = seed_states(diagram)
    entries = " ".join(f"{c}({states[c][0] if named else ''}{states[c][1]})" for c in sorted(states))
    default = End.OUT_OF_VIEW if named else End.FREE
    ropes = []
    for st in strands:
        parts = [_end_text(st.head, default)]
        parts.append(" ".join(str(p.label) for p in st.passages) if st.passages else "-")
        parts.append(_end_text(st.tail, default))
        ropes.append(" ".join(p for p in parts if p))
    sequence = " | ".join(f"L{r + 1}: {body}" for r, body in enumerate(ropes)) if named else ropes[0]
    return f"{entries}; {sequence}" if entries else f"; {sequence}"
