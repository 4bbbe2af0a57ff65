"""The primitive moves: detection on faces, the seed's sequence fallback, application and inverses."""

import itertools

import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import fresh, grown_diagrams

from knotcore.cmap import Faces
from knotcore.diagram import Diagram, End, Passage, Sign, Strand
from knotcore.errors import MoveError
from knotcore.planarity import is_planar
from knotcore.primitives import (
    MoveKind,
    Rule,
    Turn,
    Which,
    apply_move,
    find_end_pulls,
    find_moves,
    find_r1,
    find_r1_creations,
    find_r2,
    find_r2_creations,
    find_r3,
    r1_creation,
    r2_creation,
)


def words(*ws, closed=False, signs=None):
    return Diagram.from_gauss_words(ws, closed=closed, signs=signs)


def canon_faces(faces: Faces) -> set:
    out = set()
    for o in faces.orbits.values():
        k = o.index(min(o))
        out.add(o[k:] + o[:k])
    return out


TREFOIL = words([1, -2, 3, -1, 2, -3], closed=True, signs={1: 1, 2: 1, 3: 1})


def test_alternating_trefoil_has_no_moves():
    assert find_moves(TREFOIL) == []
    assert sorted(len(o) for o in TREFOIL.faces.orbits.values()) == [2, 2, 2, 3, 3]


def test_open_kink_r1_and_end_pulls():
    d = words([1, -1], signs={1: -1})
    (r1,) = find_r1(d)
    assert r1.crossings == (1,) and r1.rule is Rule.FACE
    assert r1.turn is Turn.CLOCKWISE
    assert r1.grasp.strand == 0 and r1.grasp.edge == 1
    assert len(r1.result) == 0
    ends = find_end_pulls(d)
    assert [m.end for m in ends] == [(0, "head"), (0, "tail")]
    assert all(len(m.result) == 0 for m in ends)
    assert words([1, -1], signs={1: 1}).faces and find_r1(words([1, -1], signs={1: 1}))[0].turn is Turn.COUNTERCLOCKWISE


def test_out_of_view_ends_give_no_end_pull():
    d = Diagram([Strand((Passage(1, True), Passage(1, False)), head=End.OUT_OF_VIEW, tail=End.FREE)], {1: 1})
    assert [m.end for m in find_end_pulls(d)] == [(0, "tail")]
    d2 = Diagram([Strand(d.strands[0].passages, head=End.OUT_OF_VIEW, tail=End.OUT_OF_VIEW)], {1: 1})
    assert find_end_pulls(d2) == []


def test_two_rope_bigon():
    # realize() may pick signs (+, +): rope 2 then goes round an end of rope 1 and there is no bigon
    d = words([1, 2], [-2, -1], signs={1: 1, 2: -1})
    assert is_planar(d)
    assert find_r2(words([1, 2], [-2, -1], signs={1: 1, 2: 1})) == []
    (m,) = find_r2(d)
    assert set(m.crossings) == {1, 2}
    assert m.grasp.strand == 0 and m.grasp.which is Which.FIRST
    assert m.strands == (0, 1)
    assert len(m.result) == 0
    # the rope passing under is traced first: grasp the second segment (the seed's X0 case)
    d = words([-1, -2], [2, 1], signs={1: 1, 2: -1})
    (m,) = find_r2(d)
    assert m.grasp.strand == 1 and m.grasp.which is Which.SECOND


def test_sequence_rule_sees_a_bigon_the_faces_do_not():
    """U1 U2 O2 O1 with equal signs: the kink at 2 lies inside the would-be bigon."""
    code = [-1, -2, 2, 1]
    unsigned = words(code)
    seq = find_r2(unsigned)
    assert [set(m.crossings) for m in seq] == [{1, 2}] and seq[0].rule is Rule.SEQUENCE
    same = words(code, signs={1: -1, 2: -1})
    assert is_planar(same)
    assert find_r2(same) == []
    assert [m.crossings for m in find_r1(same)] == [(2,)]
    opposite = words(code, signs={1: 1, 2: -1})
    assert is_planar(opposite)
    assert [set(m.crossings) for m in find_r2(opposite)] == [{1, 2}]


def test_r3_on_a_hand_made_triangle():
    # three ropes: 0 over 1 and 2, 1 over 2 -> a triangle with rope 0 on top
    # open ropes can be drawn in several ways; keep the sign choices that bound a triangle
    found = []
    for s1, s2, s3 in itertools.product((1, -1), repeat=3):
        d = words([1, 2], [-1, 3], [-3, -2], signs={1: s1, 2: s2, 3: s3})
        if is_planar(d) and find_r3(d):
            found.append(d)
    assert len(found) == 2, "a triangle and its mirror drawing"
    d = found[0]
    m = find_r3(d)[0]
    out = m.result
    assert len(out) == 3 and is_planar(fresh(out))
    # R3 reverses the order of the passages on each triangle edge
    assert [p.label for p in out.strands[0].passages] == [2, 1]
    back = [x for x in find_r3(fresh(out)) if set(x.crossings) == set(m.crossings)]
    assert any(fresh(x.result) == d for x in back)


def test_move_from_another_diagram_is_refused():
    d = words([1, -1], signs={1: 1})
    other = words([1, -1], signs={1: -1})
    with pytest.raises(MoveError, match="another diagram"):
        apply_move(other, find_r1(d)[0])


def test_r2_creation_needs_two_edges():
    d = Diagram([Strand(())], {})
    (a, b) = sorted(d.links.twin)
    with pytest.raises(MoveError, match="two different edges"):
        r2_creation(d, a, b)
    with pytest.raises(MoveError, match="not in the diagram"):
        r1_creation(d, 99, over_first=True)


def test_unsigned_diagrams_use_the_sequence_rules():
    d = words([1, -1, 2, 3, -3, -2])
    kinds = sorted((m.kind.value, m.crossings) for m in find_moves(d))
    assert ("R1", (1,)) in kinds and ("R1", (3,)) in kinds
    assert all(m.rule is Rule.SEQUENCE for m in find_moves(d))
    r = [m for m in find_moves(d) if m.kind is MoveKind.R1 and m.crossings == (1,)][0].result
    assert not r.is_signed and [p.label for p in r.strands[0].passages] == [2, 3, 3, 2]


@given(grown_diagrams())
def test_every_detected_move_applies_and_changes_the_count_exactly(d):
    for m in find_moves(d):
        r = m.result
        assert len(r) == len(d) + {"R1": -1, "R2": -2, "R3": 0, "END": -1}[m.kind.value]
        assert is_planar(fresh(r))
        # faces patched locally equal faces rebuilt from scratch
        assert canon_faces(r.faces) == canon_faces(fresh(r).faces)


@given(grown_diagrams())
def test_every_move_describes_itself(d):
    for diagram in (d, Diagram(d.strands)):
        for m in find_moves(diagram):
            j = m.to_json()
            assert j["kind"] == m.kind.value and j["crossings"] == list(m.crossings)
            g = m.grasp
            strand = diagram.strands[g.strand]
            assert 0 <= g.edge <= len(strand.passages)
            if m.kind is MoveKind.R1:
                # the grasped edge is the loop: it runs between the two passages of the crossing
                a, b = diagram.positions(m.crossings[0])
                assert g.strand == a[0] and g.edge in {b[1], (a[1] + 1) % max(1, len(strand)), 0}
            if m.kind is MoveKind.R2:
                over_edge_labels = set()
                passages = strand.passages
                n = len(passages)
                prev = passages[g.edge - 1] if (g.edge > 0 or strand.closed) else None
                nxt = passages[g.edge % n] if (g.edge < n or strand.closed) else None
                over_edge_labels = {p.label for p in (prev, nxt) if p is not None and p.over}
                assert over_edge_labels == set(m.crossings), "the grasped R2 edge is the upper one"


@given(grown_diagrams())
def test_face_moves_are_also_found_by_the_sequence_rules(d):
    unsigned = Diagram(d.strands)
    for kind in ("R1", "R2"):
        face = {frozenset(m.crossings) for m in find_moves(d, [kind])}
        seq = {frozenset(m.crossings) for m in find_moves(unsigned, [kind])}
        assert face <= seq


@given(grown_diagrams(max_steps=4), st.data())
def test_inverse_moves_are_undone_by_their_move(d, data):
    ms = find_r1_creations(d)
    m = data.draw(st.sampled_from(ms))
    up = fresh(m.result)
    assert len(up) == len(d) + 1 and is_planar(up)
    new = max(up.crossings)
    downs = [x for x in find_r1(up) if x.crossings == (new,)]
    assert downs and any(fresh(x.result) == d for x in downs)
    r2s = find_r2_creations(d)
    if r2s:
        m = data.draw(st.sampled_from(r2s))
        up = fresh(m.result)
        assert len(up) == len(d) + 2 and is_planar(up)
        new = {max(up.crossings), max(up.crossings) - 1}
        downs = [x for x in find_r2(up) if set(x.crossings) == new]
        assert downs and any(fresh(x.result) == d for x in downs)


@given(grown_diagrams(max_steps=8))
def test_r3_is_its_own_inverse(d):
    for m in find_r3(d):
        out = fresh(m.result)
        back = [x for x in find_r3(out) if set(x.crossings) == set(m.crossings)]
        assert any(fresh(x.result) == d for x in back)


@given(grown_diagrams(closed=True))
def test_end_pulls_alone_clear_every_crossing_of_a_strand_with_a_free_end(d):
    while True:
        pulls = find_end_pulls(d)
        if not pulls:
            break
        d = fresh(pulls[0].result)
    free = {s for s, st_ in enumerate(d.strands) if not st_.closed and End.FREE in (st_.head, st_.tail)}
    for c in d.crossings:
        a, b = d.positions(c)
        assert a[0] not in free and b[0] not in free


@given(grown_diagrams(max_strands=1, closed=False, out_of_view=False))
def test_a_rope_with_free_ends_reaches_zero_crossings_by_end_pulls(d):
    while len(d):
        d = find_end_pulls(d)[0].result
    assert len(d) == 0


def test_move_json_names_kind_and_crossings():
    d = words([1, -1], signs={1: 1})
    j = find_r1(d)[0].to_json()
    assert j["kind"] == "R1" and j["crossings"] == [1] and j["turn"] == "counterclockwise"
    assert j["grasp"] == {"strand": 0, "edge": 1}


def test_sign_of_a_created_kink_follows_its_side():
    d = Diagram([Strand(())], {})
    head = -1  # walking from the head goes with the strand: its face is on the right
    for over_first, sign in ((True, Sign.POSITIVE), (False, Sign.NEGATIVE)):
        up = r1_creation(d, head, over_first=over_first).result
        assert up.sign(1) is sign


def test_r3_across_a_closed_strand_of_two_passages():
    """Regression: the triangle edge held both passages of a closed strand, and rewiring never closed."""
    d = Diagram.from_gauss_words([[4, 5, -10, -4], [10, -5]], closed=True, signs={4: -1, 5: -1, 10: -1})
    (m,) = find_r3(d)
    out = fresh(m.result)
    assert is_planar(out) and len(out) == 3
    assert [p.label for p in out.strands[1].passages] == [10, 5]
    back = [x for x in find_r3(out) if set(x.crossings) == set(m.crossings)]
    assert any(fresh(x.result) == d for x in back)
