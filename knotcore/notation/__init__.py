"""Text and JSON notations of :class:`~knotcore.Diagram`, each parsed and printed, round-tripping.

- Gauss code (:mod:`.gauss`): ``O1 U2 O3 U1 O2 U3``, signed ``O1+ U2- ...``, strands joined by ``|``.
- KnotInfo integer lists (:mod:`.knotinfo`): ``[1, -2, 3, -1, 2, -3]``, links ``{{1, -2}, {2, -1}}``.
- The seed paper's notation (:mod:`.seed`): ``1(1) 2(0); 1 2 1 2``, ``1(X1) 2(Z0); L1: 1 2 2 | L2: 1``.
- PD code (:mod:`.pd`): ``X[1,5,2,4] X[3,1,4,6] X[5,3,6,2]`` or ``[[1,5,2,4], ...]``.
- JSON (:mod:`.jsonio`): schema ``knotcore.diagram/1``, everything a diagram holds.

:func:`parse` reads any of them (telling which from the text), :func:`format` writes one by name.
docs/notation.md gives the grammar of each.

Examples
--------
>>> d = parse("O1 U2 O3 U1 O2 U3", closed=True)
>>> format(d, "knotinfo")
'[1, -2, 3, -1, 2, -3]'
>>> parse("[1, -2, 3, -1, 2, -3]", closed=True) == d
True
>>> detect("X[1,5,2,4] X[3,1,4,6] X[5,3,6,2]")
'pd'
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from knotcore.diagram import Diagram
from knotcore.errors import ParseError
from knotcore.notation.gauss import parse_gauss, to_gauss
from knotcore.notation.jsonio import SCHEMA, dumps, from_json, loads, to_json
from knotcore.notation.knotinfo import parse_knotinfo, to_knotinfo
from knotcore.notation.pd import format_pd, parse_pd, to_pd
from knotcore.notation.seed import parse_seed, seed_states, to_seed

__all__ = [
    "NOTATIONS",
    "SCHEMA",
    "detect",
    "dumps",
    "format",
    "format_pd",
    "from_json",
    "loads",
    "parse",
    "parse_gauss",
    "parse_knotinfo",
    "parse_pd",
    "parse_seed",
    "seed_states",
    "to_gauss",
    "to_json",
    "to_knotinfo",
    "to_pd",
    "to_seed",
]

NOTATIONS = ("gauss", "knotinfo", "seed", "pd", "json")
"""The notation names :func:`parse` and :func:`format` accept."""

_KNOTINFO_CHARS = frozenset("0123456789-,[]{}")
_GAUSS_MARKS = frozenset("OoUu(|.")


def detect(text: str | Mapping[str, Any]) -> str:
    """Which notation ``text`` is written in, one of :data:`NOTATIONS`, from its shape alone.

    The rules, in order: a mapping, or text starting with ``{"``, is JSON; text starting with ``X[`` or
    ``PD[`` is PD; nested lists with no minus sign are PD (a KnotInfo code has a negative number for each
    crossing), other lists KnotInfo; text with ``;`` is the seed notation; text with ``O``/``U``, ``(``,
    ``|`` or ``...``, or a lone ``-``, is a Gauss code; digits, commas and minus signs are KnotInfo.
    Raises :class:`~knotcore.errors.ParseError` when no rule matches.
    """
    if isinstance(text, Mapping):
        return "json"
    if not isinstance(text, str):
        raise ParseError(f"expected text or a JSON object, got {type(text).__name__}")
    s = text.strip()
    if not s:
        raise ParseError("empty text: there is no diagram to read")
    if s[0] == "{" and s[1:].lstrip().startswith('"'):
        return "json"
    if s[0] in "Xx" or s.startswith("PD"):
        return "pd"
    if s[0] in "[{":
        inner = s[1:].lstrip()
        nested = inner[:1] in ("[", "{")
        has_digit = any(c.isascii() and c.isdigit() for c in s)
        return "pd" if nested and has_digit and "-" not in s else "knotinfo"
    if ";" in s:
        return "seed"
    if s == "-" or any(c in _GAUSS_MARKS for c in s):
        return "gauss"
    if all(c in _KNOTINFO_CHARS or c.isspace() for c in s):
        return "knotinfo"
    raise ParseError(
        f"cannot tell which notation {s[:30]!r} is in (Gauss, KnotInfo, seed, PD or JSON): name it with notation="
    )


def parse(text: str | Mapping[str, Any], *, notation: str = "auto", closed: bool = False) -> Diagram:
    """Read a diagram in the named notation, or in the one :func:`detect` finds (``notation="auto"``).

    ``closed`` is used by the notations that do not say whether strands are closed (Gauss code, KnotInfo)
    and ignored by those that do (seed: never; PD and JSON: recorded in the code). With ``notation="pd"``
    ``text`` may also be a sequence of 4-sequences, as :func:`parse_pd` takes.
    """
    if notation == "auto":
        notation = detect(text)
    if notation == "json":
        return from_json(text)
    if notation == "pd":
        return parse_pd(text)  # type: ignore[arg-type]  # text, or a sequence of 4-sequences
    if not isinstance(text, str):
        raise ParseError(f"the {notation} notation is text, got {type(text).__name__}")
    if notation == "gauss":
        return parse_gauss(text, closed=closed)
    if notation == "knotinfo":
        return parse_knotinfo(text, closed=closed)
    if notation == "seed":
        return parse_seed(text)
    raise ParseError(f"unknown notation {notation!r}: expected 'auto' or one of {', '.join(NOTATIONS)}")


def format(diagram: Diagram, notation: str = "gauss") -> str:
    """Write ``diagram`` in the named notation (one of :data:`NOTATIONS`); PD in its ``X[...]`` form."""
    if notation == "gauss":
        return to_gauss(diagram)
    if notation == "knotinfo":
        return to_knotinfo(diagram)
    if notation == "seed":
        return to_seed(diagram)
    if notation == "pd":
        return format_pd(to_pd(diagram))
    if notation == "json":
        return dumps(diagram)
    raise ParseError(f"unknown notation {notation!r}: expected one of {', '.join(NOTATIONS)}")
