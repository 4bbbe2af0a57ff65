"""KnotInfo integer Gauss codes: ``[1, -2, 3, -1, 2, -3]``, links as ``{{1, -2}, {2, -1}}``.

Each strand is a list of non-zero integers: ``k`` passes crossing ``k`` over, ``-k`` under (KnotInfo's
``gauss_notation``). A knot is one list, with or without its brackets; a link is one list per strand,
inside an outer pair of braces (as database_knotinfo writes its links) or brackets. The notation has no
signs and no ends: :func:`parse_knotinfo` gives an unsigned diagram whose strands are all open with free
ends, or all closed with ``closed=True`` (KnotInfo's own codes are closed). Grammar, whitespace free
around every token::

    code   := ints | list | lists | "[" lists "]" | "{" lists "}"    an outer pair around one list per strand
    lists  := list ( sep list )*
    list   := "[" [ ints ] "]" | "{" [ ints ] "}"                     "[]" is a strand with no crossings
    ints   := int ( sep int )*
    sep    := "," | whitespace                                        no empty entry, no trailing ","
    int    := [ "-" ] digit+                                          non-zero

Examples
--------
>>> to_knotinfo(parse_knotinfo("1, -2, 3, -1, 2, -3"))
'[1, -2, 3, -1, 2, -3]'
>>> parse_knotinfo("{{1, -2}, {2, -1}}", closed=True).n_strands
2
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from knotcore.diagram import Diagram, End
from knotcore.errors import DiagramError, ParseError
from knotcore.notation.gauss import DIGITS, at, read_int

__all__ = ["parse_knotinfo", "to_knotinfo"]

_CLOSE = {"[": "]", "{": "}"}


def _lex(text: str) -> list[tuple[str, int, int]]:
    """Tokens (kind, offset, value): kind "int", "[", "]", "{", "}" or ","."""
    out: list[tuple[str, int, int]] = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c.isspace():
            i += 1
        elif c in DIGITS or (c == "-" and i + 1 < n and text[i + 1] in DIGITS):
            j = i + 1
            while j < n and text[j] in DIGITS:
                j += 1
            value = read_int(text, i, j)
            if value == 0:
                raise ParseError(f"{text[i:j]} at {at(text, i)} is not a crossing: KnotInfo labels are non-zero")
            if j < n and text[j] in "-.":
                raise ParseError(f"stray character {text[j]!r} at {at(text, j)} right after the number {text[i:j]}")
            out.append(("int", i, value))
            i = j
        elif c in "[]{},":
            out.append((c, i, 0))
            i += 1
        elif c == "-":
            raise ParseError(f"'-' at {at(text, i)} is not followed by a number")
        else:
            raise ParseError(f"stray character {c!r} at {at(text, i)}")
    return out


@dataclass(frozen=True, slots=True)
class _Item:
    """A number (``items`` is None) or a bracketed list of items, with its offset in the text."""

    col: int
    value: int = 0
    items: tuple[_Item, ...] | None = None


def _read(
    text: str, toks: list[tuple[str, int, int]], pos: int, opener: tuple[str, int] | None, depth: int = 0
) -> tuple[list[_Item], int]:
    """Items from ``toks[pos:]`` up to the bracket closing ``opener`` (or the end), ``depth`` brackets deep;
    returns them and the next index. Lists nest at most two deep, which also bounds the recursion."""
    items: list[_Item] = []
    last_comma: int | None = None
    while pos < len(toks):
        kind, col, value = toks[pos]
        if kind == ",":
            if last_comma is not None:
                raise ParseError(f"empty entry between ',' at {at(text, last_comma)} and ',' at {at(text, col)}")
            if not items:
                raise ParseError(f"',' at {at(text, col)} has nothing before it")
            last_comma = col
            pos += 1
            continue
        if kind in ("]", "}"):
            if opener is None:
                raise ParseError(f"{kind!r} at {at(text, col)} has no matching opening bracket")
            if _CLOSE[opener[0]] != kind:
                raise ParseError(f"{kind!r} at {at(text, col)} does not match {opener[0]!r} at {at(text, opener[1])}")
            if last_comma is not None:
                raise ParseError(f"trailing ',' at {at(text, last_comma)}")
            return items, pos + 1
        last_comma = None
        if kind == "int":
            items.append(_Item(col, value))
            pos += 1
        elif depth == 2:
            raise ParseError(f"the list at {at(text, col)} nests too deep: write one list of numbers per strand")
        else:
            inner, pos = _read(text, toks, pos + 1, (kind, col), depth + 1)
            items.append(_Item(col, 0, tuple(inner)))
    if opener is not None:
        raise ParseError(f"{opener[0]!r} at {at(text, opener[1])} is never closed")
    if last_comma is not None:
        raise ParseError(f"trailing ',' at {at(text, last_comma)}")
    return items, pos


def _numbers(text: str, items: Sequence[_Item]) -> list[int]:
    """The values of a run of numbers; a list among them is nested too deep."""
    for item in items:
        if item.items is not None:
            raise ParseError(f"the list at {at(text, item.col)} nests too deep: write one list of numbers per strand")
    return [item.value for item in items]


def _strands_of(text: str, items: Sequence[_Item]) -> list[list[int]]:
    """One word per list when ``items`` are all lists; a number among lists is an error."""
    for item in items:
        if item.items is None:
            raise ParseError(f"the number at {at(text, item.col)} sits beside lists: write one list per strand")
    return [_numbers(text, item.items) for item in items if item.items is not None]


def _words(text: str) -> list[list[int]]:
    toks = _lex(text)
    if not toks:
        raise ParseError("empty KnotInfo code: write [] for a strand with no crossings")
    top, _ = _read(text, toks, 0, None)
    if len(top) == 1 and top[0].items is not None:
        inner = top[0].items
        if any(item.items is not None for item in inner):
            return _strands_of(text, inner)
        return [_numbers(text, inner)]
    if any(item.items is not None for item in top):
        return _strands_of(text, top)
    return [_numbers(text, top)]


def parse_knotinfo(text: str, *, closed: bool = False) -> Diagram:
    """Read a KnotInfo integer code (knot or link) as an unsigned diagram.

    Strands are open with free ends, or closed when ``closed=True``. Text problems raise
    :class:`~knotcore.errors.ParseError` naming the column; passages that do not form a diagram raise
    :class:`~knotcore.errors.DiagramError` naming the strand and position.
    """
    if not isinstance(text, str):
        raise ParseError(f"a KnotInfo code is text, got {type(text).__name__}")
    return Diagram.from_gauss_words(_words(text), closed=closed)


def to_knotinfo(diagram: Diagram) -> str:
    """The KnotInfo integer code of ``diagram``: ``[1, -2, ...]`` for one strand, ``{{...}, {...}}`` for several.

    The notation has no signs (they are dropped) and does not say whether strands are open or closed
    (read it back with the right ``closed``). It cannot say that an end is out of view, nor mix open and
    closed strands: those raise :class:`~knotcore.errors.DiagramError`.
    """
    strands = diagram.strands
    for s, st in enumerate(strands):
        if not st.closed and End.OUT_OF_VIEW in (st.head, st.tail):
            raise DiagramError(
                f"strand {s + 1} has an out-of-view end, which the KnotInfo notation cannot write (use Gauss or JSON)"
            )
    if len({st.closed for st in strands}) > 1:
        raise DiagramError("the diagram mixes open and closed strands, which the KnotInfo notation cannot write")
    words = [", ".join(str(p.label if p.over else -p.label) for p in st.passages) for st in strands]
    if len(words) == 1:
        return f"[{words[0]}]"
    return "{" + ", ".join("{" + w + "}" for w in words) + "}"
