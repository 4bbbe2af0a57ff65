"""Diagram construction, validation errors, and canonical forms."""

import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import grown_diagrams

from knotcore.diagram import Diagram, End, Kind, Passage, Sign, Strand
from knotcore.errors import DiagramError


def test_basic_access():
    d = Diagram.from_gauss_words([[1, -2], [2, -1]])
    assert d.crossings == (1, 2)
    assert d.kind(1) is Kind.MUTUAL
    assert d.positions(2) == ((0, 1), (1, 0))
    assert d.over_position(2) == (1, 0) and d.under_position(2) == (0, 1)
    assert d.first_is_over(1) and not d.first_is_over(2)
    assert len(d) == 2 and d.n_strands == 2 and not d.is_signed
    assert d.components() == [[0, 1]]


@pytest.mark.parametrize(
    ("words", "message"),
    [
        ([[1, -2, -1]], "crossing 2 appears once, at position 2"),
        ([[1, 2, -1, 1]], "crossing 1 is passed three times: at position 1, position 3 and position 4"),
        ([[1, 1]], "crossing 1 is over twice: at position 1 and position 2"),
        ([[-3, 1, -1, -3]], "crossing 3 is under twice: at position 1 and position 4"),
        ([[1], [-2, 2, 3]], "crossing 1 appears once, at strand 1, position 1"),
    ],
)
def test_validation_errors_name_crossing_and_position(words, message):
    with pytest.raises(DiagramError, match=message):
        Diagram.from_gauss_words(words)


def test_bad_values():
    with pytest.raises(DiagramError, match="positive integers; got 0"):
        Diagram([[(0, True), (0, False)]])
    with pytest.raises(DiagramError, match="'over' must be True or False"):
        Diagram([[(1, 1), (1, False)]])
    with pytest.raises(DiagramError, match="at least one strand"):
        Diagram([])
    with pytest.raises(DiagramError, match="crossing 2 has no sign"):
        Diagram.from_gauss_words([[1, -1, 2, -2]], signs={1: 1})
    with pytest.raises(DiagramError, match="crossing 5, which the strands do not pass"):
        Diagram.from_gauss_words([[1, -1]], signs={1: 1, 5: 1})
    with pytest.raises(DiagramError, match=r"must be \+1 or -1, got 2"):
        Diagram.from_gauss_words([[1, -1]], signs={1: 2})
    with pytest.raises(DiagramError, match="closed strand has no ends"):
        Strand((), closed=True, head=End.OUT_OF_VIEW)
    with pytest.raises(DiagramError, match="no crossing signs"):
        _ = Diagram.from_gauss_words([[1, -1]]).signs


def test_crossing_free_diagrams_count_as_signed():
    d = Diagram([Strand(()), Strand((), closed=True)])
    assert d.is_signed and len(d) == 0


def test_equality_and_hash():
    a = Diagram.from_gauss_words([[1, -2, 2, -1]], signs={1: 1, 2: -1})
    b = Diagram([[Passage(1, True), Passage(2, False), Passage(2, True), Passage(1, False)]], {1: 1, 2: -1})
    assert a == b and hash(a) == hash(b)
    assert a != a.with_signs(None)
    assert a.mirror().sign(1) is Sign.NEGATIVE and a.mirror().mirror() == a


def test_reverse_flips_signs_of_mutual_crossings_only():
    d = Diagram.from_gauss_words([[1, -2, 2], [-1]], signs={1: 1, 2: 1})
    r = d.reverse([0])
    assert r.sign(1) is Sign.NEGATIVE and r.sign(2) is Sign.POSITIVE
    assert [p.label for p in r.strands[0].passages] == [2, 2, 1]


@given(grown_diagrams(), st.randoms(use_true_random=False))
def test_canonical_form_ignores_relabelling(d, rnd):
    labels = list(d.crossings)
    new = rnd.sample(range(1, 10 * len(labels) + 2), len(labels))
    relabelled = d.relabel(dict(zip(labels, new)))
    assert relabelled.canonical() == d.canonical()
    assert relabelled.canonical().crossings == tuple(range(1, len(d) + 1))


@given(grown_diagrams(max_strands=2))
def test_canonical_options_identify_symmetric_variants(d):
    key = d.canonical(strand_order=True, reversal=True, mirror=True)
    assert d.mirror().canonical(strand_order=True, reversal=True, mirror=True) == key
    assert d.reverse().canonical(strand_order=True, reversal=True, mirror=True) == key
    assert d.reorder(list(range(d.n_strands))[::-1]).canonical(strand_order=True, reversal=True, mirror=True) == key


def test_canonical_rotates_closed_strands():
    a = Diagram.from_gauss_words([[1, -2, 3, -1, 2, -3]], closed=True)
    b = Diagram.from_gauss_words([[-2, 3, -1, 2, -3, 1]], closed=True)
    assert a != b and a.canonical() == b.canonical()
    # open strands are not rotated
    c = Diagram.from_gauss_words([[1, -2, 3, -1, 2, -3]])
    e = Diagram.from_gauss_words([[-2, 3, -1, 2, -3, 1]])
    assert c.canonical() != e.canonical()


@given(grown_diagrams(), st.data())
def test_canonical_form_ignores_where_closed_strands_start(d, data):
    strands = []
    for s_ in d.strands:
        k = data.draw(st.integers(0, max(0, len(s_) - 1))) if s_.closed else 0
        strands.append(Strand(s_.passages[k:] + s_.passages[:k], s_.closed, s_.head, s_.tail))
    rotated = Diagram(strands, dict(d.signs))
    assert rotated.canonical() == d.canonical()
    assert rotated.canonical(strand_order=True, reversal=True, mirror=True) == d.canonical(
        strand_order=True, reversal=True, mirror=True
    )
