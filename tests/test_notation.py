"""The notations of knotcore.Diagram: examples, exact error messages, round trips, and the oracles
(database_knotinfo, regina, spherogram, knot_floer_homology) for the PD and Gauss conventions."""

from __future__ import annotations

import functools
import json
import re

import pytest
from hypothesis import Phase, find, given, settings
from hypothesis import strategies as st

from knotcore.diagram import Diagram, End, Passage, Sign, Strand
from knotcore.errors import DiagramError, KnotcoreError, NotRealizableError, ParseError
from knotcore.notation import (
    NOTATIONS,
    SCHEMA,
    detect,
    dumps,
    format,
    format_pd,
    from_json,
    loads,
    parse,
    parse_gauss,
    parse_knotinfo,
    parse_pd,
    parse_seed,
    seed_states,
    to_gauss,
    to_json,
    to_knotinfo,
    to_pd,
    to_seed,
)
from knotcore.planarity import is_planar, realize


def raises(exc: type[Exception], message: str):
    """pytest.raises matching ``message`` literally (messages hold brackets, dots and pluses)."""
    return pytest.raises(exc, match=re.escape(message))


# -- random diagrams, built in this module ----------------------------------------------------------


@st.composite
def diagrams(
    draw,
    *,
    max_crossings: int = 6,
    max_strands: int = 3,
    closed: bool | None = None,
    ends: bool = True,
    signed: bool | None = None,
) -> Diagram:
    """Any valid diagram (not necessarily planar): each crossing's over and under passage shuffled into
    strands cut at random places. ``closed`` None mixes open and closed strands. Shrinks toward fewer
    crossings and strands."""
    n = draw(st.integers(0, max_crossings))
    k = draw(st.integers(1, max_strands))
    labels = draw(st.lists(st.integers(1, 10**6), min_size=n, max_size=n, unique=True))
    passages = [Passage(c, over) for c in labels for over in (True, False)]
    order = draw(st.permutations(range(2 * n)))
    seq = [passages[i] for i in order]
    cuts = sorted(draw(st.lists(st.integers(0, 2 * n), min_size=k - 1, max_size=k - 1)))
    strands = []
    for a, b in zip([0, *cuts], [*cuts, 2 * n]):
        is_closed = draw(st.booleans()) if closed is None else closed
        head = tail = End.FREE
        if not is_closed and ends:
            head, tail = draw(st.sampled_from(End)), draw(st.sampled_from(End))
        strands.append(Strand(tuple(seq[a:b]), is_closed, head, tail))
    is_signed = draw(st.booleans()) if signed is None else signed
    signs = {c: draw(st.sampled_from((1, -1))) for c in labels} if is_signed else None
    return Diagram(strands, signs)


@functools.cache
def knotinfo_knots(max_crossings: int) -> list[dict]:
    import database_knotinfo

    return [k for k in database_knotinfo.link_list()[2:] if int(k["crossing_number"]) <= max_crossings]


@functools.cache
def knotinfo_links(max_crossings: int) -> list[dict]:
    import database_knotinfo

    rows = database_knotinfo.link_list(proper_links=True)[1:]
    return [k for k in rows if int(k["crossing_number"]) <= max_crossings]


@functools.cache
def planar_pool() -> tuple[Diagram, ...]:
    """Signed planar closed diagrams: KnotInfo knots to 7 crossings, links to 6, and a few small ones."""
    out = [parse_pd(k["pd_notation"]) for k in knotinfo_knots(7)]
    out += [parse_pd(k["pd_notation_vector"]) for k in knotinfo_links(6)]
    for text in ["(O1+ U1+)", "(O1- U2- O2- U1-)", "(O1+ O2-) | (U1+ U2-)", "(O1+ U2+) | (U1+ O2+)"]:
        out.append(parse_gauss(text))
    return tuple(out)


@st.composite
def planar_diagrams(draw, *, cut: bool = True) -> Diagram:
    """Signed planar diagrams: pool diagrams (or a split union of two), relabelled, mirrored, reversed,
    reordered, closed strands rotated and, with ``cut``, some cut open into strands with free ends."""
    pool = planar_pool()
    parts = [draw(st.sampled_from(pool)) for _ in range(draw(st.integers(1, 2)))]
    strands: list[Strand] = []
    signs: dict[int, int] = {}
    offset = 0
    for d in parts:
        if draw(st.booleans()):
            d = d.mirror()
        d = d.reverse([s for s in range(d.n_strands) if draw(st.booleans())])
        top = max(d.crossings, default=0)
        for st_ in d.strands:
            strands.append(Strand(tuple(Passage(p.label + offset, p.over) for p in st_.passages), True))
        signs.update({c + offset: v for c, v in d.signs.items()})
        offset += top
    labels = sorted(signs)
    new = draw(st.lists(st.integers(1, 10**4), min_size=len(labels), max_size=len(labels), unique=True))
    mapping = dict(zip(labels, new))
    order = draw(st.permutations(range(len(strands))))
    out = []
    for s in order:
        ps = strands[s].passages
        r = draw(st.integers(0, max(len(ps) - 1, 0)))
        ps = tuple(Passage(mapping[p.label], p.over) for p in ps[r:] + ps[:r])
        out.append(Strand(ps, not (cut and ps and draw(st.booleans()))))
    return Diagram(out, {mapping[c]: v for c, v in signs.items()})


@given(planar_diagrams())
def test_planar_strategy_is_planar(d):
    assert is_planar(d)


def test_planar_strategy_cuts_strands_open():
    quick = settings(max_examples=200, phases=[Phase.generate], database=None)
    d = find(planar_diagrams(cut=True), lambda d: sum(not s.closed for s in d.strands) >= 2, settings=quick)
    assert is_planar(d)


# -- Gauss code -------------------------------------------------------------------------------------


def test_gauss_examples():
    d = parse_gauss("O1 U2 O3 U1 O2 U3")
    assert d.n_strands == 1 and not d.strands[0].closed and not d.is_signed
    assert d.strands[0].head is End.FREE and d.strands[0].tail is End.FREE
    assert d.strands[0].passages[:2] == (Passage(1, True), Passage(2, False))
    assert to_gauss(d) == "O1 U2 O3 U1 O2 U3"
    assert repr(d) == "Diagram('O1 U2 O3 U1 O2 U3')"
    k = parse_gauss("O1 U2 O3 U1 O2 U3", closed=True)
    assert k.strands[0].closed and to_gauss(k) == "(O1 U2 O3 U1 O2 U3)"
    assert parse_gauss("( O1 U2 O3 U1 O2 U3 )") == k
    assert parse_gauss("o1 u2 o3 u1 o2 u3") == d
    assert parse_gauss("O1U2O3U1O2U3") == d


def test_gauss_signs_and_regina_form():
    d = parse_gauss("O1-U2-O3-U1-O2-U3-", closed=True)
    assert d.signs == {1: Sign.NEGATIVE, 2: Sign.NEGATIVE, 3: Sign.NEGATIVE}
    assert to_gauss(d) == "(O1- U2- O3- U1- O2- U3-)"
    e = parse_gauss("O1+ U2+ U1+ O2+ ...")
    assert e.signs == {1: 1, 2: 1} and to_gauss(e) == "O1+ U2+ U1+ O2+ ..."


def test_gauss_strands_and_ends():
    d = parse_gauss("... O1 U2 | (U1 O2) | - | ... - ... | () | - ... | O3 U3 ...")
    assert d.n_strands == 7
    kinds = [(s.closed, s.head, s.tail, len(s)) for s in d.strands]
    free, oov = End.FREE, End.OUT_OF_VIEW
    assert kinds == [
        (False, oov, free, 2),
        (True, free, free, 2),
        (False, free, free, 0),
        (False, oov, oov, 0),
        (True, free, free, 0),
        (False, free, oov, 0),
        (False, free, oov, 2),
    ]
    assert to_gauss(d) == "... O1 U2 | (U1 O2) | - | ... - ... | () | - ... | O3 U3 ..."
    assert parse_gauss("O1 U1 | -", closed=True).strands[1] == Strand((), True)
    assert to_gauss(parse_gauss("O1 U1 | -", closed=True)) == "(O1 U1) | ()"


def test_gauss_multiline_text_reports_line_and_column():
    with raises(ParseError, "stray character '#' at line 2, column 3"):
        parse_gauss("O1 U1 |\nO2#U2")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("O1 U1 #", "stray character '#' at column 7"),
        ("O1 U2 O3 U1 O2 U4", "crossing 3 appears once, at position 3"),
        ("O1 U1 | | O2 U2", "empty strand between '|' at column 7 and '|' at column 9"),
        ("| O1 U1", "empty strand before '|' at column 1"),
        ("O1 U1 |", "empty strand after '|' at column 7"),
        ("", "empty Gauss code: write '-' for an empty open strand or '()' for an empty closed one"),
        (
            "O1+ U2 O2+ U1+",
            "passage U2 at column 5 has no sign but O1+ at column 1 has one: sign every passage or none",
        ),
        (
            "O1+ U2+ O3+ U1+ O2- U3+",
            "crossing 2 is signed + at position 2 and - at position 5 (column 5 and column 17)",
        ),
        ("O1+ U3+ O2+ U1+ O3+ U2-", "crossing 2 is signed + at position 3 and - at position 6"),
        ("O1+ U1+ | O2+ U2-", "crossing 2 is signed + at strand 2, position 1 and - at strand 2, position 2"),
        ("(O1 U1", "'(' at column 1 is never closed"),
        ("O1 U1)", "')' at column 6 has no matching '('"),
        ("((O1 U1))", "nested '(' at column 2 inside the strand opened at column 1"),
        ("(O1 U1) O2", "passage O2 at column 9 follows the ')' at column 7 that closes the strand"),
        ("O1 (U1)", "'(' at column 4 is not at the start of its strand"),
        ("(... O1 U1)", "'...' at column 2 inside the closed strand opened at column 1: a closed strand has no ends"),
        ("(O1 - U1)", "'-' at column 5 inside parentheses: write '()' for an empty closed strand"),
        ("O1 ... U1", "'...' at column 4 is inside a strand: it may only mark the start or end of an open strand"),
        ("O1 U1 ..", "expected '...' (three dots) at column 7, got 2 dot(s)"),
        ("...", "'...' at column 1 marks an end of a strand that has nothing else"),
        ("O1 - U1", "'-' at column 4 stands for an empty strand, but this strand has other tokens"),
        ("O U1", "expected a crossing label after 'O' at column 1"),
        ("O0 U0", "crossing labels are positive integers; got '0' at column 2"),
        ("O1 +U1", "sign '+' at column 4 does not follow a crossing label"),
        ("O1 U2 | U1 O2 | O3", "crossing 3 appears once, at strand 3, position 1"),
        ("O1 O1", "crossing 1 is over twice: at position 1 and position 2"),
    ],
)
def test_gauss_errors(text, message):
    with raises(KnotcoreError, message):
        parse_gauss(text)


def test_gauss_error_classes():
    with pytest.raises(ParseError):
        parse_gauss("O1 U1 #")
    with pytest.raises(DiagramError):
        parse_gauss("O1 U2 O2")
    with raises(ParseError, "closed=True makes every strand closed, and a closed strand has no ends"):
        parse_gauss("... O1 U1", closed=True)
    with raises(ParseError, "a Gauss code is text, got list"):
        parse_gauss([1, -1])  # type: ignore[arg-type]


@given(diagrams())
def test_gauss_round_trip(d):
    assert parse_gauss(to_gauss(d)) == d


@given(diagrams(closed=True, signed=True))
def test_gauss_round_trip_closed_flag(d):
    # with closed=True the parentheses are not needed, and '-' is an empty closed strand
    text = to_gauss(d).replace("()", "-").replace("(", "").replace(")", "")
    assert "(" not in text
    assert parse_gauss(text, closed=True) == d


def test_gauss_agrees_with_regina_signed_gauss():
    import regina

    for k in knotinfo_knots(7):
        r = regina.Link.fromPD(json.loads(k["pd_notation"]))
        ours = parse_gauss(r.signedGauss(), closed=True)
        assert ours.canonical() == parse_pd(k["pd_notation"]).canonical(), k["name"]
        back = regina.Link.fromSignedGauss(to_gauss(ours).strip("()").replace(" ", ""))
        assert parse_gauss(back.signedGauss(), closed=True).canonical() == ours.canonical(), k["name"]


# -- KnotInfo integer lists -------------------------------------------------------------------------


def test_knotinfo_examples():
    d = parse_knotinfo("1, -2, 3, -1, 2, -3")
    assert d == parse_gauss("O1 U2 O3 U1 O2 U3")
    assert parse_knotinfo("[1, -2, 3, -1, 2, -3]", closed=True) == parse_gauss("(O1 U2 O3 U1 O2 U3)")
    assert parse_knotinfo("1 -2 3 -1 2 -3") == d
    assert to_knotinfo(d) == "[1, -2, 3, -1, 2, -3]"
    link = parse_knotinfo("{{1, -2}, {2, -1}}", closed=True)
    assert link == parse_gauss("(O1 U2) | (O2 U1)")
    assert parse_knotinfo("{[1, -2], [2, -1]}", closed=True) == link
    assert parse_knotinfo("[[1,-2],[2,-1]]", closed=True) == link
    assert to_knotinfo(link) == "{{1, -2}, {2, -1}}"
    assert parse_knotinfo("[]") == Diagram([Strand()])
    assert to_knotinfo(parse_knotinfo("{[1, -1], []}")) == "{{1, -1}, {}}"


def test_knotinfo_signs_are_dropped():
    d = parse_gauss("(O1+ U1+)")
    assert to_knotinfo(d) == "[1, -1]"
    assert parse_knotinfo(to_knotinfo(d), closed=True) == d.with_signs(None)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "empty KnotInfo code: write [] for a strand with no crossings"),
        ("1, -2, #", "stray character '#' at column 8"),
        ("1,,-1", "empty entry between ',' at column 2 and ',' at column 3"),
        ("1, -1,", "trailing ',' at column 6"),
        (", 1, -1", "',' at column 1 has nothing before it"),
        ("[1, -1", "'[' at column 1 is never closed"),
        ("1, -1]", "']' at column 6 has no matching opening bracket"),
        ("[1, -1}", "'}' at column 7 does not match '[' at column 1"),
        ("[[[1, -1]]]", "the list at column 3 nests too deep"),
        ("{{1, -1}, 2}", "the number at column 11 sits beside lists: write one list per strand"),
        ("1, 0, -1", "0 at column 4 is not a crossing: KnotInfo labels are non-zero"),
        ("1-1", "stray character '-' at column 2 right after the number 1"),
        ("1, - 1", "'-' at column 4 is not followed by a number"),
        ("1, -1, 2", "crossing 2 appears once, at position 3"),
        ("{{1, -1, 2}, {3, -3}}", "crossing 2 appears once, at strand 1, position 3"),
    ],
)
def test_knotinfo_errors(text, message):
    with raises(KnotcoreError, message):
        parse_knotinfo(text)


def test_knotinfo_cannot_write_ends_or_mixed_strands():
    with raises(DiagramError, "strand 1 has an out-of-view end, which the KnotInfo notation cannot write"):
        to_knotinfo(parse_gauss("O1 U1 ..."))
    with raises(DiagramError, "the diagram mixes open and closed strands"):
        to_knotinfo(parse_gauss("O1 U1 | ()"))


def test_knotinfo_database_codes_round_trip_exactly():
    rows = [(k["gauss_notation"], 1) for k in knotinfo_knots(10)] + [
        (k["gauss_notation"], 2) for k in knotinfo_links(9)
    ]
    assert len(rows) > 400
    for text, min_strands in rows:
        d = parse_knotinfo(text, closed=True)
        assert d.n_strands >= min_strands
        assert all(s.closed for s in d.strands)
        assert to_knotinfo(d) == text


@given(diagrams(closed=False, ends=False, signed=False) | diagrams(closed=True, signed=False))
def test_knotinfo_round_trip(d):
    closed = d.strands[0].closed
    assert parse_knotinfo(to_knotinfo(d), closed=closed) == d


# -- the seed notation ------------------------------------------------------------------------------


def test_seed_single_rope():
    d = parse_seed("1(1) 2(0) 3(1); 1 2 3 1 2 3")
    assert d == parse_gauss("O1 U2 O3 U1 O2 U3")
    assert to_seed(d) == "1(1) 2(0) 3(1); 1 2 3 1 2 3"
    assert seed_states(d) == {1: ("Z", 1), 2: ("Z", 0), 3: ("Z", 1)}
    # whitespace and commas are free; kinds may be given (Z) for one rope
    assert parse_seed(" 1(Z1),2( 0 ) , 3(1) ;1,2,3 , 1 2 3 ") == d
    assert parse_seed("1(0); 1 1") == parse_gauss("U1 O1")
    assert parse_seed("; -") == Diagram([Strand()])
    assert to_seed(Diagram([Strand()])) == "; -"


def test_seed_two_ropes():
    d = parse_seed("1(X1) 2(Z0); L1: 1 2 2 | L2: 1")
    oov = End.OUT_OF_VIEW
    assert d == Diagram(
        [
            Strand((Passage(1, True), Passage(2, False), Passage(2, True)), False, oov, oov),
            Strand((Passage(1, False),), False, oov, oov),
        ]
    )
    assert to_seed(d) == "1(X1) 2(Z0); L1: 1 2 2 | L2: 1"
    assert seed_states(d) == {1: ("X", 1), 2: ("Z", 0)}
    # the first passage of a mutual crossing is the one on the lower-numbered rope
    e = parse_seed("1(X0); L1: 1 | L2: 1")
    assert e.strands[0].passages == (Passage(1, False),) and e.strands[1].passages == (Passage(1, True),)


def test_seed_end_marks():
    d = parse_seed("1(X1); L1: * 1 | L2: 1 *")
    assert (d.strands[0].head, d.strands[0].tail) == (End.FREE, End.OUT_OF_VIEW)
    assert (d.strands[1].head, d.strands[1].tail) == (End.OUT_OF_VIEW, End.FREE)
    assert to_seed(d) == "1(X1); L1: * 1 | L2: 1 *"
    e = parse_seed("1(1); ... 1 1")
    assert (e.strands[0].head, e.strands[0].tail) == (End.OUT_OF_VIEW, End.FREE)
    assert to_seed(e) == "1(1); ... 1 1"
    assert parse_seed("1(X1); L1: ... 1 ... | L2: 1") == parse_seed("1(X1); L1: 1 | L2: 1")
    assert parse_seed("; L1: - | L2: * - *") == Diagram([Strand((), False, End.OUT_OF_VIEW, End.OUT_OF_VIEW), Strand()])


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("1(1) 2(0); 1 2 1", "crossing 2 appears once in the sequence, at position 2: a crossing is passed twice"),
        ("1(1); 1 2 1 2", "crossing 2 is in the sequence (position 2) but not listed with a state"),
        ("1(1) 2(0); 1 1", "crossing 2 is listed at column 6 but is not in the sequence"),
        ("1(1); 1 1 1", "crossing 1 is in the sequence three times: at position 1, position 2, position 3"),
        ("1(2); 1 1", "the state of crossing 1 at column 3 is '2': expected 1 (first passage over) or 0"),
        ("1(10); 1 1", "the state of crossing 1 at column 3 is '10'"),
        ("1(1) 1(0); 1 1", "crossing 1 is listed twice, at column 1 and column 6"),
        ("1(X1); 1 1", "crossing 1 is typed X (mutual) at column 1 but both its passages are on the one rope"),
        (
            "1(X1) 2(X0); L1: 1 2 2 | L2: 1",
            "crossing 2 is typed X (mutual) at column 7 but both its passages are on rope L1",
        ),
        ("1(Z1); L1: 1 | L2: 1", "crossing 1 is typed Z (self) at column 1 but it joins ropes L1 and L2"),
        ("1(1); L1: 1 | L2: 1", "crossing 1 at column 1 has no kind: with named ropes every crossing is typed"),
        ("1(X1); L2: 1 | L1: 1", "expected rope name L1 at column 8, got L2"),
        ("1(1); 1 1 | 1", "'|' at column 11: several ropes are written L1: ... | L2: ..."),
        ("1(1) 1 1", "a seed code needs ';' between the crossing states and the sequence"),
        ("1(1);; 1 1", "a second ';' at column 6"),
        ("1(1); 1 ... 1", "the end mark at column 9 is inside the sequence: end marks go at its start or end"),
        ("1(1); 1 1 -", "'-' at column 11 stands for a rope with no crossings, but the sequence has crossings"),
        ("1(1); 1 1 #", "stray character '#' at column 11 in the sequence"),
        ("1(1); .. 1 1", "expected '...' (three dots) at column 7, got 2 dot(s)"),
        ("x(1); 1 1", "expected a crossing label at column 1, found 'x'"),
        ("0(1); 0 0", "crossing labels are positive integers; got 0 at column 1"),
        ("1 1; 1 1", "expected '(' after crossing 1 at column 3, found '1'"),
        ("1(1; 1 1", "expected ')' to close the state of crossing 1 at column 4"),
        (";", "the sequence at column 2 has no crossings: write '-' for a rope with no crossings"),
        ("1(X1); L1: 1 L2: 1", "stray character 'L' at column 14 in rope L1"),
    ],
)
def test_seed_errors(text, message):
    with raises(KnotcoreError, message):
        parse_seed(text)


def test_seed_cannot_write_closed_strands():
    with raises(DiagramError, "strand 1 is closed: the seed notation describes ropes, which have ends"):
        to_seed(parse_gauss("(O1 U1)"))


@given(diagrams(closed=False))
def test_seed_round_trip(d):
    assert parse_seed(to_seed(d)) == d.with_signs(None)


@given(diagrams())
def test_seed_states_match_the_diagram(d):
    states = seed_states(d)
    assert sorted(states) == sorted(d.crossings)
    for c, (kind, state) in states.items():
        (s1, i1), (s2, _) = d.positions(c)
        assert kind == ("Z" if s1 == s2 else "X")
        assert state == int(d.strands[s1].passages[i1].over)


# -- PD code ----------------------------------------------------------------------------------------


def test_pd_examples():
    trefoil = parse_gauss("(O1+ U2+ O3+ U1+ O2+ U3+)")
    assert to_pd(trefoil) == [(3, 1, 4, 6), (5, 3, 6, 2), (1, 5, 2, 4)]
    assert to_pd(trefoil, start=0) == [(2, 0, 3, 5), (4, 2, 5, 1), (0, 4, 1, 3)]
    assert format_pd(to_pd(trefoil)) == "X[3,1,4,6] X[5,3,6,2] X[1,5,2,4]"
    assert format_pd(to_pd(trefoil), style="list") == "[[3,1,4,6],[5,3,6,2],[1,5,2,4]]"
    # KnotInfo's 3_1, in every accepted spelling
    forms = [
        "X[1,5,2,4] X[3,1,4,6] X[5,3,6,2]",
        "PD[X[1, 5, 2, 4], X[3, 1, 4, 6], X[5, 3, 6, 2]]",
        "[[1,5,2,4],[3,1,4,6],[5,3,6,2]]",
        "{{1, 5, 2, 4}, {3, 1, 4, 6}, {5, 3, 6, 2}}",
        "x[1,5,2,4], x[3,1,4,6], x[5,3,6,2]",
    ]
    for text in forms:
        d = parse_pd(text)
        assert d.crossings == (2, 1, 3)  # labels 1..n in the order given; the first passage is crossing 2's
        assert to_gauss(d) == "(O2+ U1+ O3+ U2+ O1+ U3+)"
    assert parse_pd([[1, 5, 2, 4], (3, 1, 4, 6), [5, 3, 6, 2]]) == parse_pd(forms[0])
    assert parse_pd(to_pd(trefoil)).canonical() == trefoil.canonical()


def test_pd_negative_crossing_and_kink():
    neg = parse_gauss("(O1- U2- O3- U1- O2- U3-)")
    assert to_pd(neg) == [(3, 6, 4, 1), (5, 2, 6, 3), (1, 4, 2, 5)]  # X[under-in, over-in, under-out, over-out]
    assert to_pd(parse_gauss("(O1+ U1+)")) == [(1, 1, 2, 2)]
    assert to_pd(parse_gauss("(O1- U1-)")) == [(1, 2, 2, 1)]
    assert to_gauss(parse_pd("X[1,1,2,2]")) == "(O1+ U1+)"  # starts where its smallest arc leaves
    assert to_gauss(parse_pd("X[1,2,2,1]")) == "(O1- U1-)"


def test_pd_unsigned_is_realized():
    d = parse_gauss("O1 U2 O3 U1 O2 U3", closed=True)
    pd = to_pd(d)
    e = parse_pd(pd)
    assert e.with_signs(None).canonical() == d.canonical()
    assert e.canonical() in (realize(d).canonical(), realize(d).with_signs({c: -1 for c in d.crossings}).canonical())
    with pytest.raises(NotRealizableError):
        to_pd(parse_gauss("O1 O2 U1 U2", closed=True))
    with pytest.raises(NotRealizableError):
        to_pd(parse_gauss("(O1+ U2+ U1+ O2+)"))


def test_pd_open_strands_knotoid_style():
    d = parse_gauss("O1+ U2+ O3+ U1+ O2+ U3+")
    pd = to_pd(d)
    assert pd == [(4, 2, 5, 1), (6, 4, 7, 3), (2, 6, 3, 5)]
    counts = {a: sum(x.count(a) for x in pd) for a in range(1, 8)}
    assert counts[1] == 1 and counts[7] == 1 and all(counts[a] == 2 for a in range(2, 7))
    back = parse_pd(pd)
    assert not back.strands[0].closed and back.canonical() == d.canonical()
    two = parse_gauss("O1+ U2+ | (U1+ O2+)")
    assert is_planar(two)
    assert parse_pd(to_pd(two)).canonical() == two.canonical()


def test_pd_over_only_closed_strands():
    # a circle lying over another strand: its orientation comes from its arc labels and the crossing order
    for text in ["(O1+ O2-) | (U1+ U2-)", "(O1- O2+) | (U1- U2+)", "(U1+ U2-) | (O1+ O2-)", "(U2- U1+) | (O1+ O2-)"]:
        d = parse_gauss(text)
        assert parse_pd(to_pd(d)).canonical() == d.canonical(), text
    loop = parse_gauss("(O1+ O2- O3+ O4-) | (U1+ U2- U3+ U4-)")
    assert parse_pd(to_pd(loop)).canonical() == loop.canonical()
    # a closed strand passing once, over, has no orientation in PD: it is read as a positive crossing
    once = parse_gauss("(O1-) | U1- O2+ U2+")
    back = parse_pd(to_pd(once))
    assert back.canonical() == once.reverse([0]).canonical()
    assert back.sign(back.strands[0].passages[0].label) is Sign.POSITIVE


@pytest.mark.parametrize(
    ("code", "message"),
    [
        ("", "empty PD code: a PD code needs at least one crossing"),
        ("X[1,2,3]", "crossing 1 opened at column 2 has 3 arcs, expected 4"),
        ("X[1,2,3,4,5]", "crossing 1 opened at column 2 has more than 4 arcs"),
        ("X[1,2,3,4] #", "stray character '#' at column 12"),
        ("X[1,-2,3,4]", "'-' at column 5: PD arc labels are non-negative integers"),
        ("X[1,1,2,2] X[1,3,4,3]", "arc 1 appears 3 times (in crossings 1, 1, 2); an arc has two ends"),
        ("X[1,3,2,4] X[1,4,2,3]", "crossings 1 and 2 orient one strand in opposite directions"),
        ("X[1,2,3,4", "expected ']' to close crossing 1 at column 10, found the end"),
        ("X[1,2,3,4]]", "unexpected ']' at column 11 after the end of the PD code"),
        ("[[1,2,3,4] [5,6,7,8]]", "expected ',' between crossings at column 12"),
        ("PD[X[1,1,2,2]", "expected ']' to close PD[ at column 14, found the end"),
        ("Y[1,1,2,2]", "stray character 'Y' at column 1"),
        ("5", "a PD code starts with X[, PD[ or [[, not '5' at column 1"),
        (
            "X[2,1,3,4] X[1,4,2,3]",
            "the signs do not fit a planar drawing: the component of strand(s) 1 has V - E + F = 0",
        ),
        ([[1, 2, 3]], "PD crossing 1: expected 4 arcs, got 3"),
        ([[1, 2, 3, -1]], "PD crossing 1: arcs are non-negative integers, got -1"),
        ([[1, 2, 3, True]], "PD crossing 1: arcs are non-negative integers, got True"),
        ([], "empty PD code: a PD code needs at least one crossing"),
    ],
)
def test_pd_errors(code, message):
    with raises(KnotcoreError, message):
        parse_pd(code)


def test_pd_cannot_write_strands_without_crossings_or_out_of_view_ends():
    with raises(DiagramError, "strand 2 has no crossings, and a PD code cannot write a strand without any"):
        to_pd(parse_gauss("(O1+ U1+) | ()"))
    with raises(DiagramError, "strand 1 has no crossings"):
        to_pd(parse_gauss("-"))
    with raises(DiagramError, "strand 1 has an out-of-view end, which a PD code cannot record"):
        to_pd(parse_gauss("O1+ U1+ ..."))
    with raises(ParseError, "unknown PD style 'math'"):
        format_pd([(1, 1, 2, 2)], style="math")


def by_first_appearance(d: Diagram) -> Diagram:
    """``d`` with crossings relabelled 1, 2, ... in order of first appearance (no rotation of closed strands)."""
    return d.relabel({c: i + 1 for i, c in enumerate(d.crossings)})


@given(planar_diagrams(cut=False))
def test_pd_round_trip_closed(d):
    # to_pd numbers each strand from its first passage and parse_pd starts it there again: equal up to labels
    pd = to_pd(d)
    assert by_first_appearance(parse_pd(pd)) == by_first_appearance(d)
    assert parse_pd(format_pd(pd)) == parse_pd(pd)
    assert by_first_appearance(parse_pd(format_pd(to_pd(d, start=0), style="list"))) == by_first_appearance(d)


def test_pd_round_trip_open_with_a_closed_strand_passing_once():
    d = parse_gauss("(O5-) | U5- O7+ U7+ | (U9+ O9+)")
    assert is_planar(d)
    back = parse_pd(to_pd(d))
    # the only thing PD cannot say: which way a closed strand that passes once, over, runs (read: positive)
    assert by_first_appearance(back) == by_first_appearance(d.reverse([0]))
    assert by_first_appearance(parse_pd(to_pd(back))) == by_first_appearance(back)


@given(planar_diagrams(cut=True))
def test_pd_round_trip_open(d):
    assert by_first_appearance(parse_pd(to_pd(d))) == by_first_appearance(d)


def _alexander_from_hfk(pd) -> list[int]:
    from knot_floer_homology import pd_to_hfk

    coeffs: dict[int, int] = {}
    for (a, m), rank in pd_to_hfk(pd)["ranks"].items():
        coeffs[a] = coeffs.get(a, 0) + (-1) ** m * rank
    lo, hi = min(coeffs), max(coeffs)
    return [coeffs.get(a, 0) for a in range(lo, hi + 1)]


def test_pd_of_knotinfo_knots_is_the_same_knot():
    """Every knot to 8 crossings: KnotInfo's Gauss code, realized and written as PD, is KnotInfo's knot."""
    import regina
    import spherogram

    knots = knotinfo_knots(8)
    assert len(knots) == 35
    for k in knots:
        ours = to_pd(parse_knotinfo(k["gauss_notation"], closed=True))
        theirs = json.loads(k["pd_notation"])
        jones, jones_theirs = regina.Link.fromPD(ours).jones(), regina.Link.fromPD(theirs).jones()
        mirrored = regina.Link.fromPD(ours)
        mirrored.reflect()
        assert jones_theirs in (jones, mirrored.jones()), k["name"]  # an unsigned code fixes a knot up to mirror
        assert _alexander_from_hfk(ours) == _alexander_from_hfk(theirs), k["name"]
        sph = spherogram.Link([list(x) for x in ours])
        assert sph.is_planar()
        ours_signed = parse_pd(ours)
        assert sorted(c.sign for c in sph.crossings) == sorted(int(v) for v in ours_signed.signs.values())
        assert parse_pd(sph.PD_code()).canonical() == ours_signed.canonical(), k["name"]


def test_parse_pd_of_knotinfo_matches_its_gauss_code():
    """KnotInfo's PD read back is KnotInfo's Gauss code (KnotInfo draws some of the two as mirror images)."""
    for k in knotinfo_knots(8):
        d = parse_pd(k["pd_notation"]).with_signs(None)
        g = parse_knotinfo(k["gauss_notation"], closed=True)
        assert d.canonical(reversal=True, mirror=True) == g.canonical(reversal=True, mirror=True), k["name"]
    for k in knotinfo_links(6):
        d = parse_pd(k["pd_notation_vector"]).with_signs(None)
        g = parse_knotinfo(k["gauss_notation"], closed=True)
        assert d.canonical(reversal=True, strand_order=True) == g.canonical(reversal=True, strand_order=True), k["name"]


def test_pd_linking_numbers_agree_with_spherogram():
    import spherogram

    for k in knotinfo_links(6):
        d = parse_pd(k["pd_notation_vector"])
        n = d.n_strands
        ours = [[0] * n for _ in range(n)]
        for c in d.crossings:
            (s1, _), (s2, _) = d.positions(c)
            if s1 != s2:
                ours[s1][s2] += int(d.sign(c))
                ours[s2][s1] += int(d.sign(c))
        sph = spherogram.Link([list(x) for x in to_pd(d)])
        assert [[v // 2 for v in row] for row in ours] == [[int(v) for v in row] for row in sph.linking_matrix()]


# -- JSON -------------------------------------------------------------------------------------------


def test_json_example():
    d = parse_gauss("O1+ U2- ... | (U1+ O2-)")
    doc = to_json(d)
    assert doc == {
        "schema": "knotcore.diagram/1",
        "strands": [
            {"closed": False, "head": "free", "tail": "out_of_view", "passages": [[1, "O"], [2, "U"]]},
            {"closed": True, "passages": [[1, "U"], [2, "O"]]},
        ],
        "signs": {"1": 1, "2": -1},
    }
    assert from_json(doc) == d
    assert loads(dumps(d)) == d and loads(dumps(d, indent=2)) == d
    assert from_json(dumps(d).encode()) == d
    assert to_json(d.with_signs(None))["signs"] is None
    minimal = {"schema": SCHEMA, "strands": [{"passages": [[1, "O"], [1, "U"]]}]}
    assert from_json(minimal) == parse_gauss("O1 U1")


def _doc(**changes):
    doc = {"schema": SCHEMA, "strands": [{"closed": False, "passages": [[1, "O"], [1, "U"]]}], "signs": None}
    doc.update(changes)
    return doc


@pytest.mark.parametrize(
    ("obj", "message"),
    [
        (_doc(schema="knotcore.diagram/2"), "schema: unknown version 'knotcore.diagram/2'; this knotcore reads"),
        (_doc(schema="geojson"), "schema: 'geojson' is not a knotcore diagram schema"),
        (_doc(schema=1), "schema: expected the string 'knotcore.diagram/1', got 1"),
        ({"strands": []}, "schema: missing; expected 'knotcore.diagram/1'"),
        (_doc(extra=1), "unknown key 'extra' (expected schema, strands, signs)"),
        (_doc(strands=[]), "strands: a diagram needs at least one strand"),
        (_doc(strands={}), "strands: expected an array, got an object"),
        ({"schema": SCHEMA}, "strands: missing"),
        (_doc(strands=[{"passages": []}, 3]), "strands[1]: expected a strand object, got a number"),
        (_doc(strands=[{"pasages": []}]), "strands[0]: unknown key 'pasages'"),
        (_doc(strands=[{"closed": False}]), "strands[0]: missing key 'passages'"),
        (_doc(strands=[{"closed": "no", "passages": []}]), 'strands[0].closed: expected true or false, got "no"'),
        (_doc(strands=[{"head": "gone", "passages": []}]), 'strands[0].head: expected "free" or "out_of_view"'),
        (_doc(strands=[{"closed": True, "tail": "free", "passages": []}]), "strands[0].tail: a closed strand has no"),
        (_doc(strands=[{"passages": {}}]), "strands[0].passages: expected an array, got an object"),
        (
            _doc(strands=[{"passages": []}, {"passages": [[1, "O"], [1, "U"], [2, "O"], [3, "X"]]}]),
            'strands[1].passages[3]: expected [label, "O"|"U"] with a positive integer label, got [3, "X"]',
        ),
        (_doc(strands=[{"passages": [[0, "O"]]}]), 'strands[0].passages[0]: expected [label, "O"|"U"]'),
        (_doc(strands=[{"passages": [[True, "O"]]}]), "got [true"),
        (_doc(strands=[{"passages": [[1.0, "O"]]}]), "got [1.0"),
        (_doc(signs=[1]), "signs: expected an object or null, got an array"),
        (_doc(signs={"one": 1}), "signs: key 'one' is not a crossing label"),
        (_doc(signs={"1": 2}), "signs['1']: expected 1 or -1, got 2"),
        (_doc(signs={"1": True}), "signs['1']: expected 1 or -1, got true"),
        (_doc(signs={"2": 1}), "a sign is given for crossing 2, which the strands do not pass"),
        (_doc(strands=[{"passages": [[1, "O"]]}]), "crossing 1 appears once, at position 1"),
        ('{"schema": ', "not JSON: Expecting value at line 1, column 12"),
        ("[1, 2]", "expected a JSON object with keys schema, strands, signs, got an array"),
        ("[" * 100000, "not JSON"),
    ],
)
def test_json_errors(obj, message):
    with raises(KnotcoreError, message):
        from_json(obj)


def test_loads_wants_text():
    with raises(ParseError, "loads reads JSON text, got dict; use from_json for a dict"):
        loads({})  # type: ignore[arg-type]


@given(diagrams())
def test_json_round_trip(d):
    assert from_json(to_json(d)) == d
    assert loads(dumps(d)) == d
    assert json.loads(dumps(d)) == to_json(d)


# -- parse / format / detect ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "notation"),
    [
        ("O1 U2 O3 U1 O2 U3", "gauss"),
        ("o1u1", "gauss"),
        ("-", "gauss"),
        ("... - ...", "gauss"),
        ("(O1+ U1+)", "gauss"),
        ("()", "gauss"),
        ("1, -2, 3, -1, 2, -3", "knotinfo"),
        ("[1, -2, 3, -1, 2, -3]", "knotinfo"),
        ("{{1, -2}, {2, -1}}", "knotinfo"),
        ("[[1, -2], [2, -1]]", "knotinfo"),
        ("[]", "knotinfo"),
        ("{}", "knotinfo"),
        ("1(1) 2(0); 1 2 1 2", "seed"),
        ("1(X1); L1: 1 | L2: 1", "seed"),
        ("X[1,5,2,4] X[3,1,4,6] X[5,3,6,2]", "pd"),
        ("PD[X[1,1,2,2]]", "pd"),
        ("[[1,5,2,4],[3,1,4,6],[5,3,6,2]]", "pd"),
        ("{{4, 1, 3, 2}, {2, 3, 1, 4}}", "pd"),
        (' {"schema": "knotcore.diagram/1"}', "json"),
    ],
)
def test_detect(text, notation):
    assert detect(text) == notation


def test_detect_errors():
    with raises(ParseError, "empty text: there is no diagram to read"):
        detect("  ")
    with raises(ParseError, "cannot tell which notation 'abc' is in"):
        detect("abc")
    with raises(ParseError, "expected text or a JSON object, got int"):
        detect(3)  # type: ignore[arg-type]


def test_parse_and_format_every_notation():
    d = parse_gauss("(O1+ U2+ O3+ U1+ O2+ U3+)")
    for notation in NOTATIONS:
        if notation == "seed":
            continue
        text = format(d, notation)
        back = parse(text, closed=True)
        if notation in ("gauss", "json"):
            assert back == d
        elif notation == "pd":
            assert back.canonical() == d.canonical()
        else:
            assert back == d.with_signs(None)
        assert parse(text, notation=notation, closed=True) == back
    rope = parse("1(1) 2(0); 1 2 1 2")
    assert format(rope, "seed") == "1(1) 2(0); 1 2 1 2"
    assert parse(to_json(d)) == d
    assert format(d) == to_gauss(d)
    with raises(ParseError, "unknown notation 'dt': expected 'auto' or one of gauss, knotinfo, seed, pd, json"):
        parse("O1 U1", notation="dt")
    with raises(ParseError, "unknown notation 'dt': expected one of gauss, knotinfo, seed, pd, json"):
        format(d, "dt")
    with raises(ParseError, "the gauss notation is text, got dict"):
        parse({}, notation="gauss")
    assert parse([[1, 1, 2, 2]], notation="pd") == parse_pd("X[1,1,2,2]")


@given(diagrams(closed=False))
def test_parse_auto_round_trips_every_open_diagram(d):
    assert parse(format(d, "gauss")) == d
    assert parse(format(d, "seed")) == d.with_signs(None)
    assert parse(format(d, "json")) == d
