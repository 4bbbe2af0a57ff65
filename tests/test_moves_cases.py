"""Hand-made and pinned cases for the planners of ``moves``: what each strategy does, and why."""

from fractions import Fraction

from knotcore import parse
from knotcore.diagram import End
from knotcore.primitives import MoveKind, Which
from moves import Costs, lower_bound, optimal_plan, paper_plan, plan, wakamatsu_plan
from moves.obstructions import drawn_linking_numbers, obstructions

TREFOIL = "O1+ U2+ O3+ U1+ O2+ U3+"  # open right-handed trefoil, free ends
TANGLE = "U1- O1- O2+ U3+ O4+ U5- U6+ U2+ O3+ U4+ O6+ O5-"  # kink + open trefoil + bigon
TWO_ROPES = "... O1+ U2+ O3+ ... | ... U1+ O2+ U3+ U4+ O4+ ..."  # the seed's two-rope scene, out of view
# found by search over move-grown diagrams (one rope, free ends): the seed's R1 on 3 first breaks the bigon 2-3
PAPER_LONGER = "O2+ O3- U3- U1+ O1+ U2+"
# found by search over move-grown diagrams with ends out of view: no R1, R2 or end pull, only an R3 opens it
NEEDS_R3 = "... U3+ U1- U2- O5- O1- O4+ U5- O2- U4+ O3+ ..."


def kinds(p):
    return [s.kind.value + ("-" if s.inverse else "") for s in p.steps]


def test_open_trefoil_needs_three_moves():
    d = parse(TREFOIL)
    p = paper_plan(d)
    assert kinds(p) == ["END", "END", "R1"]  # after two pulls a loop is left: (a) comes before (d)
    assert [s.end for s in p.steps[:2]] == [(0, "head"), (0, "head")]
    assert p.reached_zero and p.reason is None and p.cost == 3
    o = optimal_plan(d)
    # three positive crossings, and no move removes two crossings of one sign: 3 is optimal
    assert lower_bound(d) == 3 and len(o) == 3 and o.proved_optimal
    assert len(wakamatsu_plan(d)) == 3


def test_tangle_kink_trefoil_bigon():
    d = parse(TANGLE)
    p = paper_plan(d)
    assert kinds(p) == ["R2", "R1", "END", "END", "R1"]
    r2 = p.steps[0]
    assert r2.crossings == (5, 6) and r2.grasp.which is Which.SECOND  # states 0: the seed grasps the second segment
    assert p.steps[1].turn is not None and p.steps[1].crossings == (1,)
    w = wakamatsu_plan(d)
    assert kinds(w).count("R2") == 1 and len(w) == 5
    assert w.grasp_changes == 0 < p.grasp_changes  # same shape, fewer grasp changes than the seed's order
    o = optimal_plan(d)
    assert len(o) == 5 and o.proved_optimal  # the bound is 4 (four positive crossings); no plan of 4 exists
    assert lower_bound(d) == 4


def test_two_ropes_out_of_view_and_linked_cannot_be_separated():
    d = parse(TWO_ROPES)
    assert drawn_linking_numbers(d) == {(0, 1): Fraction(3, 2)}
    for name in ("paper", "wakamatsu", "optimal"):
        p = plan(d, name)
        assert not p.reached_zero
        assert "ropes 1 and 2 have linking number 3/2 and no free end" in p.reason
        assert "no sequence of moves can separate them" in p.reason
        assert kinds(p) == ["R1"] and len(p.final) == 3  # the loop goes; the three twists stay
        assert p.simplest == p.final


def test_one_free_end_makes_the_linked_ropes_separable():
    d = parse(TWO_ROPES.replace("... O1+", "O1+", 1))
    assert d.strands[0].head is End.FREE
    assert obstructions(d) == []
    p = optimal_plan(d)
    assert p.reached_zero and len(p) == 4 and p.proved_optimal


def test_paper_longer_than_optimal():
    d = parse(PAPER_LONGER)
    p = paper_plan(d)
    o = optimal_plan(d)
    assert kinds(p) == ["R1", "R1", "R1"]
    assert kinds(o) == ["R1", "R2"] and o.proved_optimal
    assert o.steps[0].crossings == (1,) and set(o.steps[1].crossings) == {2, 3}
    assert kinds(wakamatsu_plan(d)) == ["R1", "R2"]  # most R2 moves: the same plan


def test_out_of_view_diagram_needs_r3():
    d = parse(NEEDS_R3)
    assert all(st.head is End.OUT_OF_VIEW and st.tail is End.OUT_OF_VIEW for st in d.strands)
    for name in ("paper", "wakamatsu"):
        p = plan(d, name)
        assert not p.reached_zero and p.steps == () and p.final == p.start
        assert p.reason
    assert "never uses R3" in paper_plan(d).reason
    o = optimal_plan(d)
    assert o.reached_zero and kinds(o) == ["R3", "R2", "R2", "R1"] and o.proved_optimal
    assert o.steps[0].crossing_change == 0
    without = optimal_plan(d, r3=False, inverse=False)
    assert not without.reached_zero
    assert without.reason == "no plan without inverse moves reaches 0 crossings"


def test_closed_knot_is_reported_knotted():
    d = parse("(U1+ O2- U3- O1+ U4+ O3- U2- O4+)")  # figure-eight knot
    p = optimal_plan(d)
    assert not p.reached_zero
    assert "rope 1 has no free end and is knotted" in p.reason and "1 - 3t + t^2" in p.reason


def test_closed_unknotted_loop_is_undone_by_r1():
    p = optimal_plan(parse("(O1+ U1+)"))
    assert p.reached_zero and kinds(p) == ["R1"]


def test_unsigned_input_is_realized_and_says_so():
    d = parse("O1 U2 O3 U1 O2 U3")
    assert not d.is_signed
    for name in ("paper", "wakamatsu", "optimal"):
        p = plan(d, name)
        assert p.realized and p.start.is_signed and any("realization" in n for n in p.notes)
        assert p.reached_zero and len(p) == 3
    signed = plan(parse(TREFOIL), "paper")
    assert not signed.realized and signed.notes == ()


def test_search_bound_is_reported():
    # no R3 allowed, the only way would be inverse moves: the search runs out of nodes and says so
    o = optimal_plan(parse(NEEDS_R3), r3=False, max_nodes=300)
    assert not o.reached_zero
    assert o.reason.startswith("no plan within 40 moves / 300 nodes")
    assert o.final == o.start


def test_dear_r1_moves_change_the_optimal_plan():
    d = parse(TANGLE)
    unit = optimal_plan(d)
    dear = optimal_plan(d, costs=Costs(r1=3))
    assert MoveKind.R1 in [s.kind for s in unit.steps]
    # the kink sits at the head and the last loop at an end: end pulls remove them for 1 each instead of 3
    assert [s.kind for s in dear.steps] == [MoveKind.R2] + [MoveKind.END] * 4
    assert dear.cost == 5 and len(dear) == len(unit)
    seed = paper_plan(d, costs=Costs(r1=3))
    assert seed.cost == 9 and [s.kind for s in seed.steps] == [s.kind for s in paper_plan(d).steps]


def test_a_dear_end_pull_still_beats_going_round():
    # the open trefoil after one end pull: two positive crossings, no loop, no bigon; the search proves that
    # going round with R3 and inverse moves costs more than one dear end pull
    p = optimal_plan(parse("U2+ O3+ O2+ U3+"), costs=Costs(end=5))
    assert [s.kind for s in p.steps] == [MoveKind.END, MoveKind.R1] and p.cost == 6 and p.proved_optimal


def test_clasp_out_of_view_is_searched_to_the_end():
    # linking number 0 proves nothing, but every plan with at most 2 inverse moves is searched: none reaches 0
    d = parse("... O1+ U2- ... | ... U1+ O2- ...")
    assert drawn_linking_numbers(d) == {(0, 1): 0}
    o = optimal_plan(d, max_nodes=30_000)
    assert not o.reached_zero and o.steps == ()
    assert o.reason == (
        "no plan with at most 2 inverse moves reaches 0 crossings (searched to the end); "
        "without inverse moves 0 is unreachable"
    )
    assert "R2, R1 or end pull" in paper_plan(d).reason
