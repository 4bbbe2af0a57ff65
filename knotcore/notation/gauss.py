"""Gauss codes: ``O1 U2 O3 U1 O2 U3``, signed ``O1+ U2- ...``, several strands joined by ``|``.

A Gauss code lists the passages of each strand from head to tail: ``O`` (over) or ``U`` (under), the
crossing label, and optionally the crossing sign right after the label (``O1+``, as regina's signed Gauss
code writes it, also without spaces: ``O1-U2-O3-U1-O2-U3-``). Signs are all-or-none. The grammar, with
whitespace allowed between any two tokens (docs/notation.md has the full description)::

    code     := strand ( "|" strand )*
    strand   := "(" passage* ")"                          a closed strand; "()" is an unknotted circle
              | [ "..." ] ( passage+ | "-" ) [ "..." ]    an open strand; "-" is one with no passages
    passage  := ( "O" | "U" | "o" | "u" ) label [ "+" | "-" ]
    label    := digit+                                    a positive integer

``...`` at the start (end) of an open strand says its head (tail) runs out of view; an unmarked end is
free. With ``closed=True`` every strand without parentheses is read as closed too (``-`` then being an
empty closed strand).

Errors name the problem and where: text problems by column (1-based; ``line L, column C`` when the text
has several lines), passage problems by position along the strand (from :class:`~knotcore.Diagram`).

Examples
--------
>>> d = parse_gauss("O1 U2 O3 U1 O2 U3", closed=True)
>>> to_gauss(d)
'(O1 U2 O3 U1 O2 U3)'
>>> to_gauss(parse_gauss("O1-U2-O3-U1-O2-U3-"))
'O1- U2- O3- U1- O2- U3-'
>>> to_gauss(parse_gauss("... o1 u2 o3 | (U1 O2 U3)"))
'... O1 U2 O3 | (U1 O2 U3)'
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from knotcore.diagram import Diagram, End, Passage, Sign, Strand
from knotcore.errors import ParseError

__all__ = ["parse_gauss", "to_gauss"]

DIGITS = frozenset("0123456789")


def at(text: str, offset: int) -> str:
    """Where ``offset`` (0-based) lies in ``text``: ``column C`` (1-based), or ``line L, column C``."""
    if "\n" not in text:
        return f"column {offset + 1}"
    line = text.count("\n", 0, offset) + 1
    start = text.rfind("\n", 0, offset) + 1
    return f"line {line}, column {offset - start + 1}"


def read_int(text: str, start: int, end: int) -> int:
    """``int(text[start:end])`` for an ASCII digit run, as a ParseError when Python refuses it (too long)."""
    try:
        return int(text[start:end])
    except ValueError:
        raise ParseError(f"the number at {at(text, start)} is too long ({end - start} digits)") from None


def where(strand: int, index: int, n_strands: int) -> str:
    """A passage's place for messages: ``position i`` or ``strand s, position i`` (both from 1)."""
    if n_strands == 1:
        return f"position {index + 1}"
    return f"strand {strand + 1}, position {index + 1}"


@dataclass(frozen=True, slots=True)
class _Token:
    """One lexical token: ``kind`` is "P" (a passage), "|", "(", ")", "..." or "-"; ``col`` its offset."""

    kind: str
    col: int
    label: int = 0
    over: bool = False
    sign: int | None = None
    text: str = ""


def _describe(tok: _Token) -> str:
    return f"passage {tok.text}" if tok.kind == "P" else repr(tok.kind)


def _tokens(text: str) -> list[_Token]:
    out: list[_Token] = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if c.isspace():
            i += 1
        elif c in "OoUu":
            j = i + 1
            while j < n and text[j] in DIGITS:
                j += 1
            if j == i + 1:
                raise ParseError(f"expected a crossing label after {c!r} at {at(text, i)}")
            label = read_int(text, i + 1, j)
            if label == 0:
                raise ParseError(f"crossing labels are positive integers; got {text[i + 1 : j]!r} at {at(text, i + 1)}")
            sign = None
            if j < n and text[j] in "+-":
                sign = 1 if text[j] == "+" else -1
                j += 1
            out.append(_Token("P", i, label, c in "Oo", sign, text[i:j]))
            i = j
        elif c in "|()-":
            out.append(_Token(c, i))
            i += 1
        elif c == ".":
            j = i
            while j < n and text[j] == ".":
                j += 1
            if j - i != 3:
                raise ParseError(f"expected '...' (three dots) at {at(text, i)}, got {j - i} dot(s)")
            out.append(_Token("...", i))
            i = j
        elif c == "+":
            raise ParseError(f"sign '+' at {at(text, i)} does not follow a crossing label (write it as in O1+)")
        else:
            raise ParseError(f"stray character {c!r} at {at(text, i)}")
    return out


def _split_bars(text: str, toks: list[_Token]) -> list[list[_Token]]:
    groups: list[list[_Token]] = [[]]
    bars: list[int] = []
    for t in toks:
        if t.kind == "|":
            bars.append(t.col)
            groups.append([])
        else:
            groups[-1].append(t)
    for g, group in enumerate(groups):
        if group:
            continue
        hint = "write '-' for an empty open strand or '()' for an empty closed one"
        if not bars:
            raise ParseError(f"empty Gauss code: {hint}")
        if g == 0:
            raise ParseError(f"empty strand before '|' at {at(text, bars[0])}: {hint}")
        if g == len(bars):
            raise ParseError(f"empty strand after '|' at {at(text, bars[-1])}: {hint}")
        raise ParseError(f"empty strand between '|' at {at(text, bars[g - 1])} and '|' at {at(text, bars[g])}: {hint}")
    return groups


def _closed_group(text: str, group: list[_Token]) -> list[_Token]:
    opening = group[0]
    for k, t in enumerate(group[1:], start=1):
        if t.kind == ")":
            if k + 1 < len(group):
                extra = group[k + 1]
                raise ParseError(
                    f"{_describe(extra)} at {at(text, extra.col)} follows the ')' at {at(text, t.col)} that closes "
                    f"the strand: a closed strand is one parenthesised group"
                )
            return group[1:k]
        if t.kind == "(":
            raise ParseError(f"nested '(' at {at(text, t.col)} inside the strand opened at {at(text, opening.col)}")
        if t.kind == "...":
            raise ParseError(
                f"'...' at {at(text, t.col)} inside the closed strand opened at {at(text, opening.col)}: "
                f"a closed strand has no ends"
            )
        if t.kind == "-":
            raise ParseError(
                f"'-' at {at(text, t.col)} inside parentheses: write '()' for an empty closed strand "
                f"(a sign goes right after its label, as in O1-)"
            )
    raise ParseError(f"'(' at {at(text, opening.col)} is never closed")


def _open_group(text: str, group: list[_Token], closed: bool) -> tuple[list[_Token], End, End]:
    for t in group:
        if t.kind == "(":
            raise ParseError(
                f"'(' at {at(text, t.col)} is not at the start of its strand: wrap a whole closed strand, as in (O1 U1)"
            )
        if t.kind == ")":
            raise ParseError(f"')' at {at(text, t.col)} has no matching '('")
    head = tail = End.FREE
    body = list(group)
    marks = [t for t in (body[0], body[-1]) if t.kind == "..."]
    if marks and closed:
        raise ParseError(
            f"'...' at {at(text, marks[0].col)}: closed=True makes every strand closed, and a closed strand has no ends"
        )
    if body[0].kind == "...":
        head = End.OUT_OF_VIEW
        body.pop(0)
    if body and body[-1].kind == "...":
        tail = End.OUT_OF_VIEW
        body.pop()
    if not body:
        raise ParseError(
            f"'...' at {at(text, group[0].col)} marks an end of a strand that has nothing else: write '... -' or "
            f"'- ...' for an empty strand with an out-of-view end"
        )
    for t in body:
        if t.kind == "...":
            raise ParseError(
                f"'...' at {at(text, t.col)} is inside a strand: it may only mark the start or end of an open strand"
            )
    dashes = [t for t in body if t.kind == "-"]
    if dashes:
        if len(body) > 1:
            raise ParseError(
                f"'-' at {at(text, dashes[0].col)} stands for an empty strand, but this strand has other tokens "
                f"(a sign goes right after its label, as in O1-)"
            )
        return [], head, tail
    return body, head, tail


def _signs(text: str, strands: list[list[_Token]]) -> dict[int, int] | None:
    flat = [(s, i, t) for s, toks in enumerate(strands) for i, t in enumerate(toks)]
    signed = [item for item in flat if item[2].sign is not None]
    if not signed:
        return None
    if len(signed) != len(flat):
        bare = next(item[2] for item in flat if item[2].sign is None)
        first = signed[0][2]
        raise ParseError(
            f"passage {bare.text} at {at(text, bare.col)} has no sign but {first.text} at {at(text, first.col)} has "
            f"one: sign every passage or none"
        )
    n = len(strands)
    seen: dict[int, tuple[int, int, _Token]] = {}
    out: dict[int, int] = {}
    for s, i, t in signed:
        if t.label in seen and seen[t.label][2].sign != t.sign:
            s0, i0, t0 = seen[t.label]
            raise ParseError(
                f"crossing {t.label} is signed {'+' if t0.sign == 1 else '-'} at {where(s0, i0, n)} and "
                f"{'+' if t.sign == 1 else '-'} at {where(s, i, n)} ({at(text, t0.col)} and {at(text, t.col)})"
            )
        seen.setdefault(t.label, (s, i, t))
        out[t.label] = t.sign  # type: ignore[assignment]
    return out


def parse_gauss(text: str, *, closed: bool = False) -> Diagram:
    """Read a (signed, multi-strand) Gauss code; see the module docstring for the grammar.

    ``closed=True`` reads every strand without parentheses as closed (a knot or link); otherwise such a
    strand is open, its ends free unless marked ``...``. Raises :class:`~knotcore.errors.ParseError` for
    text problems (naming the column) and :class:`~knotcore.errors.DiagramError` for passages that do not
    form a diagram (naming the position).
    """
    if not isinstance(text, str):
        raise ParseError(f"a Gauss code is text, got {type(text).__name__}")
    groups = _split_bars(text, _tokens(text))
    bodies: list[list[_Token]] = []
    strands: list[tuple[bool, End, End]] = []
    for group in groups:
        if group[0].kind == "(":
            bodies.append(_closed_group(text, group))
            strands.append((True, End.FREE, End.FREE))
        else:
            body, head, tail = _open_group(text, group, closed)
            bodies.append(body)
            strands.append((closed, head, tail))
    signs = _signs(text, bodies)
    built = [
        Strand(tuple(Passage(t.label, t.over) for t in body), is_closed, head, tail)
        for body, (is_closed, head, tail) in zip(bodies, strands)
    ]
    return Diagram(built, signs)


def _passage_text(p: Passage, signs: dict[int, Sign] | None) -> str:
    mark = "" if signs is None else ("+" if signs[p.label] > 0 else "-")
    return f"{'O' if p.over else 'U'}{p.label}{mark}"


def _strand_text(st: Strand, signs: dict[int, Sign] | None) -> str:
    words: Sequence[str] = [_passage_text(p, signs) for p in st.passages]
    if st.closed:
        return "(" + " ".join(words) + ")"
    body = " ".join(words) if words else "-"
    if st.head is End.OUT_OF_VIEW:
        body = "... " + body
    if st.tail is End.OUT_OF_VIEW:
        body = body + " ..."
    return body


def to_gauss(diagram: Diagram) -> str:
    """The Gauss code of ``diagram``: passages by strand, signs when it is signed, strands joined by `` | ``.

    Open strands print plain (``O1 U2``, ``...`` marking an out-of-view end, ``-`` an empty strand) and
    closed ones in parentheses, so :func:`parse_gauss` reads the text back to an equal diagram.
    """
    signs = dict(diagram.signs) if diagram.is_signed and len(diagram) else None
    return " | ".join(_strand_text(st, signs) for st in diagram.strands)
