"""JSON form of a diagram, schema ``knotcore.diagram/1``: everything a :class:`~knotcore.Diagram` holds.

The document is an object with exactly these keys::

    {
      "schema": "knotcore.diagram/1",
      "strands": [
        {"closed": false, "head": "free", "tail": "out_of_view", "passages": [[1, "O"], [2, "U"]]},
        {"closed": true, "passages": [[2, "O"], [1, "U"]]}
      ],
      "signs": {"1": 1, "2": -1}
    }

- ``schema`` (required): the exact string ``"knotcore.diagram/1"``; another version is refused.
- ``strands`` (required, non-empty): one object per strand, in order. ``passages`` (required) lists
  ``[label, "O" | "U"]`` pairs from head to tail, labels positive integers. ``closed`` (optional, default
  false). An open strand may give ``head`` and ``tail`` (``"free"`` or ``"out_of_view"``, default
  ``"free"``); a closed strand has no ends and must not.
- ``signs`` (optional, default null): null for an unsigned diagram, else an object from every crossing
  label (as a decimal string, JSON keys being strings) to ``1`` or ``-1``.

Unknown keys are errors (they are usually typos). Errors name the JSON path (array indexes from 0), as in
``strands[1].passages[3]: expected [label, "O"|"U"], got [3, "X"]``.

Examples
--------
>>> from knotcore.notation.gauss import parse_gauss
>>> d = parse_gauss("O1+ U2+ O3+ U1+ O2+ U3+ ...")
>>> dumps(d)
'{"schema": "knotcore.diagram/1", "strands": [{"closed": false, "head": "free", "tail": "out_of_view", \
"passages": [[1, "O"], [2, "U"], [3, "O"], [1, "U"], [2, "O"], [3, "U"]]}], "signs": {"1": 1, "2": 1, "3": 1}}'
>>> loads(dumps(d)) == d
True
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

from knotcore.diagram import Diagram, End, Passage, Strand
from knotcore.errors import ParseError

__all__ = ["SCHEMA", "to_json", "from_json", "dumps", "loads"]

SCHEMA = "knotcore.diagram/1"
_TOP_KEYS = ("schema", "strands", "signs")
_STRAND_KEYS = ("closed", "head", "tail", "passages")
_ENDS = {e.value: e for e in End}


def to_json(diagram: Diagram) -> dict[str, Any]:
    """The diagram as a JSON-ready dict of schema ``knotcore.diagram/1`` (see the module docstring)."""
    strands: list[dict[str, Any]] = []
    for st in diagram.strands:
        entry: dict[str, Any] = {"closed": st.closed}
        if not st.closed:
            entry["head"] = st.head.value
            entry["tail"] = st.tail.value
        entry["passages"] = [[p.label, "O" if p.over else "U"] for p in st.passages]
        strands.append(entry)
    signs = None
    if diagram.is_signed:
        signs = {str(c): int(v) for c, v in sorted(diagram.signs.items())}
    return {"schema": SCHEMA, "strands": strands, "signs": signs}


def _short(value: object) -> str:
    """A short rendering of ``value`` for messages: its JSON, else its repr, cut to 40 characters."""
    try:
        text = json.dumps(value)
    except (TypeError, ValueError, RecursionError):
        try:
            text = repr(value)
        except (ValueError, RecursionError):
            text = f"a {type(value).__name__} too large to show"
    return text if len(text) <= 40 else text[:37] + "..."


def _type_name(value: object) -> str:
    names = {dict: "an object", list: "an array", str: "a string", bool: "a boolean", type(None): "null"}
    for t, name in names.items():
        if isinstance(value, t):
            return name
    if isinstance(value, (int, float)):
        return "a number"
    return type(value).__name__


def _keys(obj: Mapping[str, Any], allowed: tuple[str, ...], path: str) -> None:
    for key in obj:
        if key not in allowed:
            where = f"{path}: " if path else ""
            raise ParseError(f"{where}unknown key {key!r} (expected {', '.join(allowed)})")


def _passage(item: object, path: str) -> Passage:
    if (
        isinstance(item, list)
        and len(item) == 2
        and isinstance(item[0], int)
        and not isinstance(item[0], bool)
        and item[0] >= 1
        and item[1] in ("O", "U")
    ):
        return Passage(item[0], item[1] == "O")
    raise ParseError(f'{path}: expected [label, "O"|"U"] with a positive integer label, got {_short(item)}')


def _strand(obj: object, path: str) -> Strand:
    if not isinstance(obj, Mapping):
        raise ParseError(f"{path}: expected a strand object, got {_type_name(obj)}")
    _keys(obj, _STRAND_KEYS, path)
    closed = obj.get("closed", False)
    if not isinstance(closed, bool):
        raise ParseError(f"{path}.closed: expected true or false, got {_short(closed)}")
    ends = []
    for side in ("head", "tail"):
        if side not in obj:
            ends.append(End.FREE)
            continue
        if closed:
            raise ParseError(f"{path}.{side}: a closed strand has no ends")
        value = obj[side]
        if not isinstance(value, str) or value not in _ENDS:
            raise ParseError(f'{path}.{side}: expected "free" or "out_of_view", got {_short(value)}')
        ends.append(_ENDS[value])
    if "passages" not in obj:
        raise ParseError(f"{path}: missing key 'passages'")
    passages = obj["passages"]
    if not isinstance(passages, list):
        raise ParseError(f"{path}.passages: expected an array, got {_type_name(passages)}")
    return Strand(tuple(_passage(p, f"{path}.passages[{i}]") for i, p in enumerate(passages)), closed, *ends)


def _signs(obj: object) -> dict[int, int] | None:
    if obj is None:
        return None
    if not isinstance(obj, dict):
        raise ParseError(f"signs: expected an object or null, got {_type_name(obj)}")
    out: dict[int, int] = {}
    for key, value in obj.items():
        if not (isinstance(key, str) and key.isascii() and key.isdigit() and key[0] != "0"):
            raise ParseError(f"signs: key {key!r} is not a crossing label (a positive integer written as a string)")
        if isinstance(value, bool) or value not in (1, -1) or not isinstance(value, int):
            raise ParseError(f"signs[{key!r}]: expected 1 or -1, got {_short(value)}")
        out[int(key)] = value
    return out


def from_json(obj: Mapping[str, Any] | str | bytes) -> Diagram:
    """Read a diagram from a ``knotcore.diagram/1`` document (a dict, or JSON text).

    Raises :class:`~knotcore.errors.ParseError` naming the JSON path for malformed or unknown-version
    documents, and :class:`~knotcore.errors.DiagramError` for passages that do not form a diagram.
    """
    if isinstance(obj, (str, bytes, bytearray)):
        try:
            obj = json.loads(obj)
        except json.JSONDecodeError as err:
            raise ParseError(f"not JSON: {err.msg} at line {err.lineno}, column {err.colno}") from None
        except UnicodeDecodeError as err:
            raise ParseError(f"not JSON: the bytes are not UTF-8 ({err.reason})") from None
        except ValueError as err:  # e.g. an integer too long for Python to convert
            raise ParseError(f"not JSON that knotcore reads: {err}") from None
        except RecursionError:
            raise ParseError("not JSON that knotcore reads: it nests too deeply") from None
    if not isinstance(obj, Mapping):
        raise ParseError(f"expected a JSON object with keys {', '.join(_TOP_KEYS)}, got {_type_name(obj)}")
    _keys(obj, _TOP_KEYS, "")
    if "schema" not in obj:
        raise ParseError(f"schema: missing; expected {SCHEMA!r}")
    schema = obj["schema"]
    if not isinstance(schema, str):
        raise ParseError(f"schema: expected the string {SCHEMA!r}, got {_short(schema)}")
    if schema != SCHEMA:
        if schema.startswith("knotcore.diagram/"):
            raise ParseError(f"schema: unknown version {schema!r}; this knotcore reads {SCHEMA!r}")
        raise ParseError(f"schema: {schema!r} is not a knotcore diagram schema (expected {SCHEMA!r})")
    if "strands" not in obj:
        raise ParseError("strands: missing; a diagram needs at least one strand")
    strands = obj["strands"]
    if not isinstance(strands, list):
        raise ParseError(f"strands: expected an array, got {_type_name(strands)}")
    if not strands:
        raise ParseError("strands: a diagram needs at least one strand")
    built = [_strand(s, f"strands[{i}]") for i, s in enumerate(strands)]
    return Diagram(built, _signs(obj.get("signs")))


def dumps(diagram: Diagram, *, indent: int | None = None) -> str:
    """The JSON text of ``diagram`` (schema ``knotcore.diagram/1``); ``indent`` as in :func:`json.dumps`."""
    return json.dumps(to_json(diagram), indent=indent)


def loads(text: str | bytes) -> Diagram:
    """Read a diagram from JSON text (the inverse of :func:`dumps`)."""
    if not isinstance(text, (str, bytes, bytearray)):
        raise ParseError(f"loads reads JSON text, got {type(text).__name__}; use from_json for a dict")
    return from_json(text)
