"""Fuzzing the notation parsers: any input either parses or raises a KnotcoreError (never IndexError,
KeyError, RecursionError, ...), and whatever parses prints back to text that parses to the same diagram."""

from __future__ import annotations

import json
from collections.abc import Callable

from hypothesis import given
from hypothesis import strategies as st

from knotcore.diagram import Diagram, End, Passage, Strand
from knotcore.errors import KnotcoreError
from knotcore.notation import (
    detect,
    dumps,
    format_pd,
    from_json,
    loads,
    parse,
    parse_gauss,
    parse_knotinfo,
    parse_pd,
    parse_seed,
    to_gauss,
    to_json,
    to_knotinfo,
    to_pd,
    to_seed,
)


def by_first_appearance(d: Diagram) -> Diagram:
    return d.relabel({c: i + 1 for i, c in enumerate(d.crossings)})


def attempt(read: Callable[[], Diagram]) -> Diagram | None:
    """``read()``, or None when it refuses the input with a KnotcoreError (any other exception fails)."""
    try:
        return read()
    except KnotcoreError as err:
        assert str(err), "errors must say what is wrong"
        return None


def tokens(*alphabet: str) -> st.SearchStrategy[str]:
    """Text glued from pieces of a notation's alphabet, so that much of it is nearly valid."""
    return st.lists(st.sampled_from(alphabet), max_size=24).map("".join)


@st.composite
def diagrams(draw, *, closed: bool | None = None, ends: bool = True, signed: bool | None = None) -> Diagram:
    """A small valid diagram: the passages of 0-5 crossings shuffled and cut into 1-3 strands."""
    n = draw(st.integers(0, 5))
    labels = draw(st.lists(st.integers(1, 30), min_size=n, max_size=n, unique=True))
    order = draw(st.permutations([Passage(c, over) for c in labels for over in (True, False)]))
    cuts = sorted(draw(st.lists(st.integers(0, 2 * n), max_size=2)))
    strands = []
    for a, b in zip([0, *cuts], [*cuts, 2 * n]):
        is_closed = draw(st.booleans()) if closed is None else closed
        head = tail = End.FREE
        if not is_closed and ends:
            head, tail = draw(st.sampled_from(End)), draw(st.sampled_from(End))
        strands.append(Strand(tuple(order[a:b]), is_closed, head, tail))
    is_signed = draw(st.booleans()) if signed is None else signed
    return Diagram(strands, {c: draw(st.sampled_from((1, -1))) for c in labels} if is_signed else None)


@st.composite
def mutated(draw, printed: st.SearchStrategy[str], alphabet: str) -> str:
    """Printed text with 0-3 edits (insert, delete or replace one character): valid and nearly valid text."""
    text = draw(printed)
    for _ in range(draw(st.integers(0, 3))):
        i = draw(st.integers(0, len(text)))
        edit = draw(st.sampled_from(("insert", "delete", "replace")))
        char = draw(st.sampled_from(alphabet))
        if edit == "insert":
            text = text[:i] + char + text[i:]
        elif edit == "delete":
            text = text[:i] + text[i + 1 :]
        else:
            text = text[:i] + char + text[i + 1 :]
    return text


def _pd_text(d: Diagram) -> str:
    try:
        return format_pd(to_pd(d), style="X" if len(d) % 2 else "list")
    except KnotcoreError:
        return "X[1,1,2,2]"


GAUSS = tokens(
    "O1", "U1", "O2", "U2", "O3", "U3", "o1", "u2", "+", "-", " ", " | ", "(", ")", "...", ".", "O", "7", "#"
) | mutated(diagrams().map(to_gauss), "OU0123456789+-|(). #")
KNOTINFO = tokens("1", "-1", "2", "-2", "3", "-3", "0", ",", ", ", " ", "[", "]", "{", "}", "-", "x") | mutated(
    diagrams(closed=False, ends=False, signed=False).map(to_knotinfo), "0123456789-, []{}x"
)
SEED = tokens(
    "1",
    "2",
    "3",
    "(1)",
    "(0)",
    "(X1)",
    "(Z0)",
    "(",
    ")",
    "X",
    ";",
    "; ",
    " ",
    ",",
    "L1: ",
    "L2: ",
    "L3:",
    " | ",
    "...",
    "*",
    "-",
) | mutated(diagrams(closed=False, signed=False).map(to_seed), "0123456789(XZ);:L|.*- ,")
PD_TEXT = tokens("X[", "PD[", "x[", "[", "]", "{", "}", ",", "1", "2", "3", "4", "5", "6", " ", "-", "X") | mutated(
    diagrams(closed=True, signed=False).map(_pd_text) | diagrams(closed=False, ends=False).map(_pd_text),
    "X[]{},0123456789 -",
)
ANY_TEXT = st.text(max_size=40) | GAUSS | KNOTINFO | SEED | PD_TEXT


@given(st.text(max_size=40) | GAUSS, st.booleans())
def test_gauss_parser_fails_cleanly_and_round_trips(text, closed):
    d = attempt(lambda: parse_gauss(text, closed=closed))
    if d is not None:
        assert parse_gauss(to_gauss(d)) == d


@given(st.text(max_size=40) | KNOTINFO, st.booleans())
def test_knotinfo_parser_fails_cleanly_and_round_trips(text, closed):
    d = attempt(lambda: parse_knotinfo(text, closed=closed))
    if d is not None:
        assert parse_knotinfo(to_knotinfo(d), closed=closed) == d


@given(st.text(max_size=40) | SEED)
def test_seed_parser_fails_cleanly_and_round_trips(text):
    d = attempt(lambda: parse_seed(text))
    if d is not None:
        assert parse_seed(to_seed(d)) == d


@given(st.text(max_size=40) | PD_TEXT)
def test_pd_parser_fails_cleanly_and_round_trips(text):
    d = attempt(lambda: parse_pd(text))
    if d is not None:
        assert by_first_appearance(parse_pd(to_pd(d))) == by_first_appearance(d)


small_arcs = st.integers(0, 9)
pd_lists = st.lists(st.lists(small_arcs, min_size=4, max_size=4), min_size=1, max_size=5)
odd_lists = st.lists(
    st.lists(st.one_of(st.integers(-3, 9), st.booleans(), st.floats(), st.text(max_size=2)), max_size=6)
    | st.none()
    | st.text(max_size=4),
    max_size=5,
)


@given(pd_lists | odd_lists | st.none() | st.integers() | st.text(max_size=8))
def test_pd_lists_fail_cleanly_and_round_trip(code):
    d = attempt(lambda: parse_pd(code))
    if d is not None:
        assert by_first_appearance(parse_pd(to_pd(d))) == by_first_appearance(d)


@given(
    st.lists(st.lists(st.integers(1, 4), min_size=4, max_size=4), min_size=1, max_size=4).map(
        lambda xs: [[a + 2 * k for a in x] for k, x in enumerate(xs)]
    )
)
def test_pd_like_codes_fail_cleanly(code):
    # codes whose arcs mostly pair up, so the tracing and orientation checks are reached
    d = attempt(lambda: parse_pd(code))
    if d is not None:
        assert all(len(s) for s in d.strands)
        assert by_first_appearance(parse_pd(to_pd(d))) == by_first_appearance(d)


json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-3, 5)
    | st.floats(allow_nan=False)
    | st.sampled_from(["O", "U", "free", "x"]),
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.sampled_from(["1", "2", "a", "closed"]), inner, max_size=3)
    ),
    max_leaves=12,
)
passage_values = st.one_of(
    st.tuples(st.integers(1, 3), st.sampled_from(["O", "U"])).map(list),
    json_values,
)
strand_docs = st.fixed_dictionaries(
    {"passages": st.lists(passage_values, max_size=6) | json_values},
    optional={
        "closed": st.booleans() | json_values,
        "head": st.sampled_from(["free", "out_of_view"]) | json_values,
        "tail": st.sampled_from(["free", "out_of_view"]) | json_values,
        "oops": json_values,
    },
)
documents = st.fixed_dictionaries(
    {
        "schema": st.sampled_from(["knotcore.diagram/1", "knotcore.diagram/1", "knotcore.diagram/9", "x"])
        | json_values,
        "strands": st.lists(strand_docs, max_size=3) | json_values,
    },
    optional={
        "signs": st.dictionaries(st.sampled_from(["1", "2", "3", "01", "x"]), st.sampled_from([1, -1]) | json_values)
        | json_values,
        "extra": json_values,
    },
)


def _paths(value: object, path: tuple = ()) -> list[tuple]:
    out = [path]
    if isinstance(value, dict):
        for k, v in value.items():
            out += _paths(v, (*path, k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            out += _paths(v, (*path, i))
    return out


@st.composite
def mutated_documents(draw) -> object:
    """The JSON document of a random diagram with 0-2 of its values (or itself) replaced by random JSON."""
    doc = to_json(draw(diagrams()))
    for _ in range(draw(st.integers(0, 2))):
        path = draw(st.sampled_from(_paths(doc)))
        value = draw(json_values)
        if not path:
            doc = value
            continue
        parent = doc
        for key in path[:-1]:
            parent = parent[key]
        parent[path[-1]] = value
    return doc


@given(documents | json_values | mutated_documents())
def test_json_documents_fail_cleanly_and_round_trip(doc):
    d = attempt(lambda: from_json(doc))
    if d is not None:
        assert from_json(to_json(d)) == d
        assert loads(dumps(d)) == d
    text = json.dumps(doc)
    e = attempt(lambda: loads(text))
    assert (e is None) == (d is None) and (d is None or d == e)


@given(st.text(max_size=60) | st.binary(max_size=20))
def test_json_text_fails_cleanly(text):
    d = attempt(lambda: from_json(text))
    if d is not None:
        assert loads(dumps(d)) == d


@given(ANY_TEXT, st.booleans())
def test_parse_auto_fails_cleanly(text, closed):
    try:
        notation = detect(text)
    except KnotcoreError:
        notation = None
    d = attempt(lambda: parse(text, closed=closed))
    if d is not None:
        assert notation is not None
        assert parse(to_gauss(d)) == d
        assert loads(dumps(d)) == d
