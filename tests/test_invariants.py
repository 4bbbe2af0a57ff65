"""Closures and invariants: hand-made links, R-move invariance, and random diagrams against regina and HFK.

Oracles: ``regina`` (Jones polynomial, linking number) and ``knot_floer_homology`` (Alexander
polynomial of a knot as the graded Euler characteristic of HFK-hat) read PD codes written here by
:func:`pd_code`, which follows knot-conventions.md independently of :mod:`knotcore.notation.pd`; a brute
state sum checks the bracket and a dense fraction-free determinant over Z[t] checks the sparse modular
Alexander determinant.
"""

from __future__ import annotations

import json
import random
import time
from itertools import product

import pytest
import regina
import spherogram
from hypothesis import given
from hypothesis import strategies as st
from knot_floer_homology import pd_to_hfk
from test_knotinfo import diagram_from_pd

from knotcore.closure import _push_off, close, closure_route, over_closure, under_closure
from knotcore.cmap import head_dart, rotate, tail_dart
from knotcore.diagram import Diagram, Passage, Sign, Strand
from knotcore.errors import KnotcoreError
from knotcore.invariants import (
    _D,
    _det_mod_dynamic,
    _EliminationSchedule,
    _primes,
    _wirtinger_rows,
    alexander,
    crossing_number,
    invariants,
    jones,
    jones_to_string,
    kauffman_bracket,
    linking_number,
    linking_numbers,
    writhe,
)
from knotcore.planarity import is_planar, realize
from knotcore.polynomial import Laurent


# -- builders and oracles ------------------------------------------------------------------------------
def braid_closure(word: list[int], n_strands: int) -> Diagram:
    """The closure of a braid word (generator ±i crosses positions i-1 and i, strands going up).

    In σ_i the strand moving from position i-1 to i (up and to the right) is over; with the under strand
    going up and to the left that is a positive crossing, and σ_i^-1 a negative one.
    """
    signs = {k + 1: (1 if g > 0 else -1) for k, g in enumerate(word)}
    strands = []
    seen: set[int] = set()
    for p0 in range(n_strands):
        if p0 in seen:
            continue
        pos, passages = p0, []
        while True:
            seen.add(pos)
            for k, g in enumerate(word):
                i = abs(g) - 1
                if pos == i:
                    passages.append(Passage(k + 1, g > 0))
                    pos = i + 1
                elif pos == i + 1:
                    passages.append(Passage(k + 1, g < 0))
                    pos = i
            if pos == p0:
                break
        strands.append(Strand(tuple(passages), closed=True))
    return Diagram(strands, signs)


def pd_code(d: Diagram) -> list[list[int]]:
    """PD code (arcs from 1, consecutive along each closed strand; arc i of a strand ends at passage i)."""
    base, n = [], 0
    for st_ in d.strands:
        base.append(n)
        n += len(st_)

    def arc(s: int, i: int) -> int:
        return base[s] + i % len(d.strands[s]) + 1

    out = []
    for c in d.crossings:
        (so, io), (su, iu) = d.over_position(c), d.under_position(c)
        ui, uo, oi, oo = arc(su, iu), arc(su, iu + 1), arc(so, io), arc(so, io + 1)
        out.append([ui, oo, uo, oi] if d.sign(c) > 0 else [ui, oi, uo, oo])
    return out


def jones_halves(j: dict) -> dict[int, int]:
    """Our Jones polynomial as {power of t^(1/2): coefficient} (regina's variable x = t^(1/2))."""
    twice = round(2 * j["min_power"])
    return {twice + 2 * i: c for i, c in enumerate(j["coefficients"]) if c}


def regina_link(d: Diagram) -> regina.Link:
    return regina.Link.fromPD(pd_code(d))


def regina_jones(d: Diagram) -> dict[int, int]:
    p = regina_link(d).jones()
    return {e: int(str(p[e])) for e in range(p.minExp(), p.maxExp() + 1) if str(p[e]) != "0"}


def has_kink(pd: list) -> bool:
    """Whether some crossing is a visible R1 loop (knot_floer_homology refuses those)."""
    return any(len(set(x)) < 4 for x in pd)


def hfk_alexander(pd: list) -> list[int]:
    """Σ (-1)^maslov rank t^alexander, as coefficients from the lowest power, constant term positive."""
    terms: dict[int, int] = {}
    for (a, m), rank in pd_to_hfk(pd)["ranks"].items():
        terms[a] = terms.get(a, 0) + (-1) ** m * rank
    coeffs = [terms.get(e, 0) for e in range(min(terms), max(terms) + 1)]
    return coeffs if coeffs[0] > 0 else [-c for c in coeffs]


def mirrored_jones(j: dict) -> dict[int, int]:
    return {-e: c for e, c in jones_halves(j).items()}


def brute_bracket(d: Diagram) -> Laurent:
    """The bracket by summing all 2^n states (loops and arcs each a factor d, normalised by d^-1)."""
    d = realize(d)
    twin, cs = d.links.twin, list(d.crossings)
    empty_loops = sum(1 for st_ in d.strands if st_.closed and not st_.passages)
    total = Laurent()
    for choice in product((True, False), repeat=len(cs)):
        parent = {x: x for x in twin}

        def find(x: int, parent: dict[int, int] = parent) -> int:
            while parent[x] != x:
                parent[x] = parent[parent[x]]
                x = parent[x]
            return x

        def union(a: int, b: int, parent: dict[int, int] = parent) -> None:
            parent[find(a)] = find(b)

        for x, t in twin.items():
            union(x, t)
        power = 0
        for c, a_smoothing in zip(cs, choice):
            ds = [4 * c + 1]
            for _ in range(3):
                ds.append(rotate(ds[-1], d.sign(c)))
            if a_smoothing:  # joins the regions swept when the over strand turns counter-clockwise
                union(ds[1], ds[2])
                union(ds[3], ds[0])
                power += 1
            else:
                union(ds[0], ds[1])
                union(ds[2], ds[3])
                power -= 1
        loops = len({find(x) for x in twin}) + empty_loops
        total = total + Laurent.monomial(1, power) * _D ** (loops - 1) if loops else total
    return total


def dense_alexander(closed: Diagram) -> list[int]:
    """Fraction-free Bareiss over Z[t] on the same Wirtinger minor, normalised like alexander()."""
    rows, n_arcs = _wirtinger_rows(closed)
    m = len(rows) - 1
    if m == 0:
        return [1]
    mat = [[Laurent(row.get(a, (0, 0))) for a in range(1, n_arcs)] for row in rows[1:]]
    prev = Laurent((1,))
    sign = 1
    for k in range(m):
        if mat[k][k].is_zero():
            swap = next((i for i in range(k + 1, m) if not mat[i][k].is_zero()), None)
            if swap is None:
                return [0]
            mat[k], mat[swap] = mat[swap], mat[k]
            sign = -sign
        for i in range(k + 1, m):
            for j in range(k + 1, m):
                mat[i][j] = (mat[k][k] * mat[i][j] - mat[i][k] * mat[k][j]).exact_divide(prev)
        prev = mat[k][k]
    det = mat[m - 1][m - 1] * sign
    if det.is_zero():
        return [0]
    coeffs = list(det.coefficients)
    return coeffs if coeffs[0] > 0 else [-c for c in coeffs]


def random_link_diagram(crossings: int, components: int, seed: int) -> Diagram:
    random.seed(seed)
    link = spherogram.random_link(
        crossings, num_components=components, initial_map_gives_link=True, simplify=None, prime_decomposition=False
    )
    d = diagram_from_pd([list(x) for x in link.PD_code()])
    assert is_planar(d)
    return d


def cut(d: Diagram, strand: int, start: int, length: int) -> Diagram:
    """Remove ``length`` passages of a closed strand from ``start`` on (crossings there vanish): open it."""
    st_ = d.strands[strand]
    m = len(st_)
    removed = {st_.passages[(start + k) % m].label for k in range(length)}
    keep = [st_.passages[(start + length + k) % m] for k in range(m - length)]
    strands = [
        Strand(tuple(p for p in keep if p.label not in removed))
        if s == strand
        else Strand(tuple(p for p in x.passages if p.label not in removed), x.closed)
        for s, x in enumerate(d.strands)
    ]
    return Diagram(strands, {c: v for c, v in d.signs.items() if c not in removed})


def without(d: Diagram, label: int) -> Diagram:
    """``d`` with crossing ``label`` taken out (both passages), e.g. after pulling an end through it."""
    strands = [Strand(tuple(p for p in x.passages if p.label != label), x.closed, x.head, x.tail) for x in d.strands]
    return Diagram(strands, {c: v for c, v in d.signs.items() if c != label})


def type_of(d: Diagram, closure: str = "over") -> tuple:
    return (alexander(d, closure=closure), jones(d, closure=closure), linking_numbers(d, closure=closure))


# -- strategies ------------------------------------------------------------------------------------------
@st.composite
def braid_diagrams(draw: st.DrawFn, *, max_strands: int = 4, max_length: int = 12) -> Diagram:
    """Closed signed diagrams: closures of random braid words (shrink toward fewer strands, shorter words)."""
    k = draw(st.integers(2, max_strands))
    gens = st.integers(1, k - 1).flatmap(lambda i: st.sampled_from([i, -i]))
    word = draw(st.lists(gens, min_size=1, max_size=max_length))
    return braid_closure(word, k)


def full(d: Diagram) -> bool:
    return all(len(x) for x in d.strands)


@st.composite
def open_diagrams(draw: st.DrawFn, *, max_open: int = 3) -> Diagram:
    """Braid closures with one or more strands opened by cutting out an arc (ends on various faces)."""
    d = draw(braid_diagrams().filter(full))
    n_open = draw(st.integers(1, min(max_open, d.n_strands)))
    for s in draw(st.permutations(range(d.n_strands)))[:n_open]:
        m = len(d.strands[s])
        if m == 0:
            continue
        d = cut(d, s, draw(st.integers(0, m - 1)), draw(st.integers(0, m - 1)))
    return d


# -- the polynomial type ---------------------------------------------------------------------------------
def test_laurent_arithmetic():
    p = Laurent((1, -1, 1))
    q = Laurent((2, 0, 0, 5), low=-2)
    assert (p * q).exact_divide(q) == p and (p * q).exact_divide(p) == q
    assert p + (-p) == Laurent() and (p - p).is_zero() and Laurent((0, 0, 3, 0)) == Laurent.monomial(3, 2)
    assert p**3 == p * p * p and p**0 == 1 and 2 * p == p + p
    assert p.substitute(-1) == p.shift(-2) and q.substitute(2) == Laurent((2, 0, 0, 0, 0, 0, 5), low=-4)
    assert str(q) == "2*x^(-2) + 5*x" and str(-p) == "-1 + x - x^2" and str(Laurent()) == "0"
    assert q.low == -2 and q.high == 1 and q[-2] == 2 and q[0] == 0 and q.value_at_one() == 7
    assert Laurent.from_terms({3: 1, -1: 2, 0: 0}) == Laurent((2, 0, 0, 0, 1), low=-1)
    with pytest.raises(ArithmeticError):
        p.exact_divide(Laurent((1, 1)))
    with pytest.raises(ZeroDivisionError):
        p.exact_divide(Laurent())
    with pytest.raises(TypeError):
        Laurent((1.5,))
    assert hash(p) == hash(Laurent((0, 1, -1, 1), low=-1))


# -- writhe and linking numbers ----------------------------------------------------------------------------
HOPF = Diagram.from_gauss_words([[1, -2], [-1, 2]], closed=True, signs={1: 1, 2: 1})
TORUS_2_4 = Diagram.from_gauss_words([[1, -2, 3, -4], [-1, 2, -3, 4]], closed=True, signs=dict.fromkeys(range(1, 5), 1))
WHITEHEAD_PD = [[1, 7, 2, 8], [3, 10, 4, 9], [5, 2, 6, 3], [8, 5, 9, 4], [10, 6, 7, 1]]  # regina's example


def test_writhe_and_linking_of_hand_made_links():
    whitehead = diagram_from_pd(WHITEHEAD_PD)
    assert is_planar(HOPF) and is_planar(TORUS_2_4) and is_planar(whitehead)
    assert (writhe(HOPF), linking_numbers(HOPF), linking_number(HOPF, 1, 0)) == (2, {(0, 1): 1}, 1)
    assert (writhe(TORUS_2_4), linking_number(TORUS_2_4, 0, 1)) == (4, 2)
    assert (writhe(whitehead), linking_number(whitehead, 0, 1)) == (-1, 0)
    for d in (HOPF, TORUS_2_4, whitehead):
        assert crossing_number(d) == len(d.crossings)
        assert linking_number(d, 0, 1) == regina_link(d).linking()
        assert linking_number(d.reverse([1]), 0, 1) == -linking_number(d, 0, 1)
        assert writhe(d.mirror()) == -writhe(d) and linking_number(d.mirror(), 0, 1) == -linking_number(d, 0, 1)
        assert jones_halves(jones(d)) == regina_jones(d)
    assert regina_link(whitehead).jones() == regina.ExampleLink.whitehead().jones()
    assert [alexander(d) for d in (HOPF, TORUS_2_4, whitehead)] == [[1, -1], [1, -1, 1, -1], [1, -3, 3, -1]]
    assert jones_to_string(jones(HOPF)) == "-t^(1/2) - t^(5/2)"


def test_linking_of_open_strands_is_that_of_the_closure():
    # a single crossing between two open strands: half the sign sum of the drawing would be 1/2
    d = Diagram.from_gauss_words([[1], [-1]], signs={1: 1})
    for closure in ("over", "under"):
        closed = close(d, over=closure == "over")
        lk = linking_numbers(d, closure=closure)[(0, 1)]
        assert isinstance(lk, int) and lk == regina_link(closed).linking() == linking_numbers(closed)[(0, 1)]
    # a clasp of two open strands closes to a Hopf link either way
    clasp = Diagram.from_gauss_words([[1, -2], [-1, 2]], signs={1: 1, 2: 1})
    assert linking_numbers(clasp) == linking_numbers(clasp, closure="under") == {(0, 1): 1}
    assert alexander(clasp) == [1, -1]


def test_errors_name_the_culprit():
    with pytest.raises(KnotcoreError, match="two different strands"):
        linking_number(HOPF, 1, 1)
    with pytest.raises(KnotcoreError, match="strand 2 is not in the diagram"):
        linking_number(HOPF, 0, 2)
    with pytest.raises(KnotcoreError, match="closure must be"):
        alexander(HOPF, closure="sideways")
    with pytest.raises(KnotcoreError, match="closure must be"):
        invariants(HOPF, closure="sideways")
    with pytest.raises(KnotcoreError, match="is closed already"):
        closure_route(HOPF, 0)
    with pytest.raises(KnotcoreError, match="half-integer"):
        jones_to_string({"min_power": 0.25, "coefficients": [1]})


# -- closures -------------------------------------------------------------------------------------------
# an open trefoil whose tail was pushed across one more strand: its ends lie on different faces
TAIL_UNDER = Diagram.from_gauss_words([[1, -2, 4, 3, -1, 2, -3, -4]], signs={1: 1, 2: 1, 3: 1, 4: -1})
TAIL_OVER = Diagram.from_gauss_words([[1, -2, -4, 3, -1, 2, -3, 4]], signs={1: 1, 2: 1, 3: 1, 4: 1})
OPEN_TREFOIL = Diagram.from_gauss_words([[1, -2, 3, -1, 2, -3]], signs={1: 1, 2: 1, 3: 1})
TREFOIL = Diagram.from_gauss_words([[1, -2, 3, -1, 2, -3]], closed=True, signs={1: 1, 2: 1, 3: 1})


def test_over_and_under_closure_of_an_open_trefoil_differ():
    for d in (TAIL_UNDER, TAIL_OVER):
        assert is_planar(d)
        assert d.faces.face_of[head_dart(0)] != d.faces.face_of[tail_dart(0)]
        assert len(closure_route(d, 0)) == 1
        assert len(over_closure(d)) == len(under_closure(d)) == 5
    # the tail passes under crossing 4 last: the under-closure may pull it back, the over-closure not
    assert alexander(TAIL_UNDER) == [1] and jones(TAIL_UNDER) == {"min_power": 0, "coefficients": [1]}
    assert alexander(TAIL_UNDER, closure="under") == [1, -1, 1]
    assert jones_to_string(jones(TAIL_UNDER, closure="under")) == "t + t^3 - t^4"
    assert alexander(TAIL_OVER) == [1, -1, 1] and jones_to_string(jones(TAIL_OVER)) == "t + t^3 - t^4"
    assert alexander(TAIL_OVER, closure="under") == [2, -3, 2]
    for d in (TAIL_UNDER, TAIL_OVER):
        for closure in ("over", "under"):
            closed = close(d, over=closure == "over")
            assert jones_halves(jones(d, closure=closure)) == regina_jones(closed)
            assert alexander(d, closure=closure) == hfk_alexander(pd_code(closed))
    inv = invariants(TAIL_UNDER)
    assert inv["crossings"] == 4 and inv["writhe"] == 2 and inv["closure"] == "over"
    assert inv["alexander"] == [1] and inv["under_closure"]["alexander"] == [1, -1, 1]
    assert invariants(TAIL_UNDER, closure="under")["over_closure"]["alexander"] == [1]
    assert json.loads(json.dumps(inv)) == inv


def test_ends_on_one_face_add_no_crossing():
    assert closure_route(OPEN_TREFOIL, 0) == []
    assert over_closure(OPEN_TREFOIL) == under_closure(OPEN_TREFOIL) == TREFOIL
    assert kauffman_bracket(OPEN_TREFOIL) == kauffman_bracket(TREFOIL)  # the knotoid bracket
    assert "under_closure" in invariants(OPEN_TREFOIL) and "under_closure" not in invariants(TREFOIL)


def test_unsigned_input_is_realized_first():
    unsigned = Diagram.from_gauss_words([[1, -2, 4, 3, -1, 2, -3, -4]])
    closed = over_closure(unsigned)
    assert closed.is_signed and is_planar(closed) and all(x.closed for x in closed.strands)
    # realize may draw the mirror, which swaps what the two closures see
    assert sorted([alexander(unsigned), alexander(unsigned, closure="under")]) == [[1], [1, -1, 1]]


@given(open_diagrams())
def test_closures_are_planar_and_closed(d):
    assert is_planar(d)
    for over in (True, False):
        c = close(d, over=over)
        assert c.n_strands == d.n_strands and all(x.closed for x in c.strands) and is_planar(c)
        kept = {c_: v for c_, v in c.signs.items() if c_ in d.signs}
        assert kept == dict(d.signs)  # old crossings keep their signs
        for s, x in enumerate(d.strands):  # every strand keeps its passages in order, and only gains some
            assert tuple(p for p in c.strands[s].passages if p.label in d.signs) == x.passages


@given(open_diagrams(max_open=1))
def test_one_open_strand_crosses_its_shortest_route(d):
    s = next(i for i, x in enumerate(d.strands) if not x.closed)
    route = closure_route(d, s)
    assert len(over_closure(d)) == len(d) + len(route) == len(under_closure(d))
    assert (route == []) == (d.faces.face_of[head_dart(s)] == d.faces.face_of[tail_dart(s)])
    # the push-off rule gives the same knot type as the shortest arc when only one strand is open
    for over in (True, False):
        pushed = _push_off(d, {s}, over)
        assert is_planar(pushed)
        assert (alexander(pushed), jones(pushed)) == (
            alexander(d, closure="over" if over else "under"),
            jones(d, closure="over" if over else "under"),
        )


@given(open_diagrams())
def test_under_closure_is_the_mirror_of_the_over_closure_of_the_mirror(d):
    m = d.mirror()
    assert alexander(d, closure="under") == alexander(m)
    assert jones_halves(jones(d, closure="under")) == mirrored_jones(jones(m))
    assert linking_numbers(d, closure="under") == {k: -v for k, v in linking_numbers(m).items()}


@given(open_diagrams())
def test_pulling_an_end_through_a_crossing_it_passes_over_keeps_the_over_closure(d):
    """The pulled segment and its closure lie over everything, so the over-closure does not change.

    Unless the other strand at that crossing is open and shares the component with other open strands:
    then it has a push-off copy, which lies over the pulled end, and the pull may change the closure.
    """
    for s, x in enumerate(d.strands):
        if x.closed or not x.passages:
            continue
        comp = next(c for c in d.components() if s in c)
        alone = sum(1 for t in comp if not d.strands[t].closed) == 1
        for p in (x.passages[-1], x.passages[0]):  # the crossings nearest the tail and the head
            other = d.under_position(p.label)[0] if p.over else d.over_position(p.label)[0]
            if not (alone or d.strands[other].closed):
                continue
            pulled = without(d, p.label)
            closure = "over" if p.over else "under"
            assert type_of(pulled, closure) == type_of(d, closure), (s, p)


def test_an_end_pull_may_change_a_push_off_closure():
    clasp = Diagram.from_gauss_words([[1, -2], [-1, 2]], signs={1: 1, 2: 1})
    pulled = without(clasp, 2)  # the tail of strand 1 passes over crossing 2 last
    assert alexander(clasp) == [1, -1] and alexander(pulled) == [0]


@given(open_diagrams(), st.randoms(use_true_random=False))
def test_closures_match_regina_and_hfk(d, rnd):
    for over in (True, False):
        c = close(d, over=over)
        if not full(c) or any(all(p.over for p in x.passages) for x in c.strands):
            continue  # PD cannot hold crossingless strands, nor orient an all-over strand
        j = jones(d, closure="over" if over else "under")
        assert jones_halves(j) == regina_jones(c)
        if c.n_strands == 1 and not has_kink(pd_code(c)) and rnd.random() < 0.5:
            assert alexander(c) == hfk_alexander(pd_code(c))


def test_push_off_closure_is_route_independent_where_the_shortest_arc_is_not():
    # two open strands in one component (found by tests/test_move_invariance.py): removing the R2 bigon
    # of crossings 2 and 3 once changed a shortest-arc closure from lk 1 to lk 2
    from knotcore.notation.gauss import parse_gauss

    d = parse_gauss(
        "O1- U2- U3+ O4+ U5+ U6- U7+ U8- U9- U10+ O11- U12+ U13- U14- U15+ O16+ U16+ U17- U18+ U19+ U20- U11- "
        "U21- U22+ U23- U24+ U25- U26+ U27- U28+ O8- O5+ U4+ U1- O29+ U30- U31+ O17- O15+ U32+ U33+ U34- O22+ "
        "O9- O10+ O21- O35- O36+ | O6- O7+ O37+ O38- O39+ U37+ O28+ O23- O40- O41+ U42- U43+ U41+ O33+ U36+ "
        "O13- O19+ U44- U29+ U45- O31+ U46+ O44- O20- O12+ U35- O34- U40- O24+ O27- U38- U39+ O26+ O25- O43+ "
        "O42- O32+ O14- O18+ O46+ O30- O45- O2- O3+"
    )
    bigon = d.faces.orbits[d.faces.face_of[4 * 2 + 1]]
    assert sorted(x >> 2 for x in bigon) == [2, 3]  # a face with two darts, at crossings 2 and 3
    r = without(without(d, 2), 3)
    assert is_planar(r)
    for closure in ("over", "under"):
        assert type_of(r, closure) == type_of(d, closure)
    assert linking_numbers(d) == {(0, 1): 1}


# -- R-moves on hand-made diagrams ----------------------------------------------------------------------
def kinked(d: Diagram, strand: int, index: int, over_first: bool, sign: int) -> Diagram:
    label = max(d.crossings) + 1
    strands = list(d.strands)
    x = strands[strand]
    ps = list(x.passages)
    ps[index:index] = [Passage(label, over_first), Passage(label, not over_first)]
    strands[strand] = Strand(tuple(ps), x.closed, x.head, x.tail)
    return Diagram(strands, {**d.signs, label: sign})


def test_r1_kinks():
    for base in (TREFOIL, OPEN_TREFOIL, HOPF):
        bracket = kauffman_bracket(base)
        for index, over_first, sign in product(range(len(base.strands[0]) + 1), (True, False), (1, -1)):
            k = kinked(base, 0, index, over_first, sign)
            assert is_planar(k)
            assert writhe(k) == writhe(base) + sign
            assert kauffman_bracket(k) == bracket * Laurent.monomial(-1, 3 * sign)
            assert type_of(k) == type_of(base) and type_of(k, "under") == type_of(base, "under")


def test_r2_pairs_on_the_trefoil():
    found = 0
    n = len(TREFOIL.strands[0])
    for i, j in product(range(n), repeat=2):
        if i == j:  # both pairs on one edge: a twisted loop (two kinks), not a bigon between two edges
            continue
        for order in ((5, 6), (6, 5)):
            for first_over in (True, False):
                ps = list(TREFOIL.strands[0].passages)
                inserts = {i: [Passage(5, first_over), Passage(6, first_over)]}
                inserts.setdefault(j, []).extend(Passage(c, not first_over) for c in order)
                word = []
                for k, p in enumerate(ps):
                    word += inserts.get(k, [])
                    word.append(p)
                candidate = Diagram([Strand(tuple(word), closed=True)])
                try:
                    r = realize(candidate)
                except KnotcoreError:
                    continue
                if r.sign(1) != TREFOIL.sign(1):
                    r = r.with_signs({c: -v for c, v in r.signs.items()})  # the other drawing of the code
                if any(r.sign(c) != TREFOIL.sign(c) for c in (1, 2, 3)):
                    continue
                found += 1
                assert r.sign(5) == -r.sign(6)
                assert kauffman_bracket(r) == kauffman_bracket(TREFOIL)
                assert type_of(r) == type_of(TREFOIL)
    assert found >= 6


BRAID_RELATIONS = [  # each an R3 move, the mixed ones with an R2 move on either side
    ([1, 2, 1], [2, 1, 2]),
    ([-1, -2, -1], [-2, -1, -2]),
    ([1, 2, -1], [-2, 1, 2]),
    ([1, -2, -1], [-2, -1, 2]),
    ([-1, 2, 1], [2, 1, -2]),
    ([-1, -2, 1], [2, -1, -2]),
]


@given(st.sampled_from(BRAID_RELATIONS), st.lists(st.sampled_from([1, -1, 2, -2, 3, -3]), max_size=8))
def test_braid_relations_are_r2_and_r3_moves(relation, rest):
    left, right = relation
    a, b = braid_closure(left + rest, 4), braid_closure(right + rest, 4)
    assert is_planar(a) and is_planar(b) and writhe(a) == writhe(b)
    assert kauffman_bracket(a) == kauffman_bracket(b)
    assert type_of(a) == type_of(b)
    r2 = braid_closure([2, -2] + rest, 4)
    assert kauffman_bracket(r2) == kauffman_bracket(braid_closure(rest, 4))
    assert type_of(r2) == type_of(braid_closure(rest, 4))


# -- the bracket and Jones ------------------------------------------------------------------------------
def test_bracket_normalisation():
    circle = Diagram([Strand((), closed=True)])
    arc = Diagram([Strand(())])
    assert kauffman_bracket(circle) == kauffman_bracket(arc) == 1
    assert kauffman_bracket(Diagram([Strand((), closed=True), Strand(())])) == _D
    assert kauffman_bracket(Diagram.from_gauss_words([[1, -1], [2, -2]], closed=True, signs={1: 1, 2: 1})) == _D * (
        Laurent.monomial(-1, 3) ** 2
    )
    assert jones(circle) == {"min_power": 0, "coefficients": [1]}
    two = Diagram([Strand((), closed=True), Strand((), closed=True)])
    assert jones(two) == {"min_power": -0.5, "coefficients": [-1, -1]} and alexander(two) == [0]


@given(st.one_of(braid_diagrams(max_length=9), open_diagrams().filter(lambda d: len(d) <= 10)))
def test_bracket_equals_the_state_sum(d):
    assert kauffman_bracket(d) == brute_bracket(d)


def test_jones_to_string():
    assert jones_to_string({"min_power": -2, "coefficients": [1, -1, 1, -1, 1]}) == "t^(-2) - t^(-1) + 1 - t + t^2"
    assert jones_to_string({"min_power": -1.5, "coefficients": [2, 0, -3]}) == "2*t^(-3/2) - 3*t^(1/2)"
    assert jones_to_string({"min_power": 0, "coefficients": [0]}) == "0"


# -- Alexander: zero cases and the elimination --------------------------------------------------------------
def test_split_links_have_alexander_zero():
    disjoint = Diagram.from_gauss_words([[1, -1], [2, -2]], closed=True, signs={1: 1, 2: 1})
    assert alexander(disjoint) == [0]
    over_only = Diagram.from_gauss_words([[1, 2], [-1, -2]], closed=True, signs={1: 1, 2: -1})
    assert is_planar(over_only) and alexander(over_only) == [0]
    # split but not visibly: an R2 clasp with a kink on each strand, so both pass under something
    hidden = realize(Diagram.from_gauss_words([[1, 2, 3, -3], [-1, -2, 4, -4]], closed=True))
    if hidden.sign(1) == hidden.sign(2):
        hidden = realize(Diagram.from_gauss_words([[1, 2, 3, -3], [-2, -1, 4, -4]], closed=True))
    assert hidden.sign(1) == -hidden.sign(2)
    assert alexander(hidden) == [0] and jones_halves(jones(hidden)) == {-1: -1, 1: -1}


def test_unknot_diagrams_with_crossings():
    assert alexander(Diagram.from_gauss_words([[1, -1]], closed=True, signs={1: -1})) == [1]
    assert alexander(braid_closure([1, 2, 3], 4)) == [1]


def test_schedule_falls_back_where_pivots_vanish():
    d = random_link_diagram(25, 1, seed=3)
    rows, _ = _wirtinger_rows(d)
    matrix = [{a - 1: e for a, e in row.items() if a != 0} for row in rows[1:]]
    p = next(_primes())
    plan = _EliminationSchedule(matrix, p)
    assert plan.planned
    for t in (0, 1, 2, 3, 12345, p - 1):  # at t = 1 every 1 - t vanishes: the replay meets a zero pivot
        assert plan.det_mod(t, p) == _det_mod_dynamic(matrix, t, p)


@given(braid_diagrams(max_length=10))
def test_alexander_matches_a_dense_determinant(d):
    if len(d.components()) > 1 or any(all(p.over for p in x.passages) for x in d.strands):
        assert alexander(d) == [0]  # split: disconnected, or a strand lying over everything
    else:
        assert alexander(d) == dense_alexander(d)


# -- random diagrams against the oracles --------------------------------------------------------------------
@pytest.mark.parametrize("crossings,seed", [(8, 1), (12, 2), (16, 3), (20, 4), (30, 5), (40, 6)])
def test_random_knots_against_hfk_and_regina(crossings, seed):
    d = random_link_diagram(crossings, 1, seed)
    assert alexander(d) == hfk_alexander(pd_code(d))
    assert jones_halves(jones(d)) == regina_jones(d)
    if crossings <= 16:
        assert alexander(d) == dense_alexander(d)


@pytest.mark.parametrize("crossings,components,seed", [(10, 2, 1), (14, 2, 2), (18, 3, 3), (24, 2, 4), (24, 3, 5)])
def test_random_links_against_regina(crossings, components, seed):
    d = random_link_diagram(crossings, components, seed)
    assert d.n_strands == components and not any(all(p.over for p in x.passages) for x in d.strands)
    assert jones_halves(jones(d)) == regina_jones(d)
    for a, b in linking_numbers(d):
        assert linking_number(d, a, b) == over_linking(d, a, b) == over_linking(d, b, a)
    assert sum(linking_numbers(d).values()) == regina_link(d).linking()
    assert alexander(d) == dense_alexander(d) and sum(alexander(d)) == 0  # Δ(1) = 0 for links


def over_linking(d: Diagram, a: int, b: int) -> int:
    """Sum of the signs of the crossings where strand a is over strand b: a second formula for lk."""
    return sum(int(v) for c, v in d.signs.items() if (d.over_position(c)[0], d.under_position(c)[0]) == (a, b))


@given(braid_diagrams(max_length=14).filter(full))
def test_braid_closures_against_regina(d):
    assert is_planar(d)
    if any(all(p.over for p in x.passages) for x in d.strands):
        return
    assert jones_halves(jones(d)) == regina_jones(d)
    if d.n_strands == 1 and not has_kink(pd_code(d)):
        assert alexander(d) == hfk_alexander(pd_code(d))


def test_notation_pd_round_trip_with_hfk():
    from knotcore.notation.pd import parse_pd, to_pd

    for seed in range(4):
        d = random_link_diagram(14 + 4 * seed, 1, seed=100 + seed)
        pd = to_pd(d)
        assert alexander(d) == hfk_alexander(pd) == alexander(parse_pd(pd))
        assert jones(parse_pd(pd)) == jones(d)
    assert hfk_alexander(to_pd(over_closure(TAIL_OVER), start=0)) == [1, -1, 1]


# -- speed ----------------------------------------------------------------------------------------------
def test_alexander_and_jones_are_fast_enough():
    d50 = random_link_diagram(50, 1, seed=50)
    t = time.perf_counter()
    alexander(d50)
    assert time.perf_counter() - t < 0.5  # 10-15 ms on a laptop core; generous for loaded CI machines
    d24 = random_link_diagram(24, 1, seed=24)
    t = time.perf_counter()
    jones(d24)
    assert time.perf_counter() - t < 1.0


def test_signs_are_enums_after_closure():
    assert all(isinstance(v, Sign) for v in over_closure(TAIL_UNDER).signs.values())


def test_drawn_linking_numbers_of_two_twisted_ropes_out_of_view():
    from fractions import Fraction

    from knotcore.invariants import drawn_linking_numbers, invariants
    from knotcore.notation import parse_gauss

    d = parse_gauss("... O1+ U2+ O3+ ... | ... U1+ O2+ U3+ U4+ O4+ ...")
    assert drawn_linking_numbers(d) == {(0, 1): Fraction(3, 2)}
    assert invariants(d)["drawn_linking"] == [{"strands": [0, 1], "value": 1.5}]
    hopf = parse_gauss("(O1+ U2+) | (U1+ O2+)")
    assert drawn_linking_numbers(hopf) == {(0, 1): 1}
