"""Properties of the planners on random valid diagrams (tests/strategies.py): plans check, optimal is
shortest, single ropes with a free end are always untangled, costs behave, the invariants hold."""

import itertools

from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import curve_diagrams, grown_diagrams

from knotcore.notation import parse
from knotcore.planarity import realize
from knotcore.primitives import MoveKind, find_moves, find_r1_creations, find_r2_creations
from moves import Costs, lower_bound, optimal_plan, paper_plan, plan, wakamatsu_plan
from moves._common import applicable_moves
from moves.obstructions import drawn_linking_numbers, has_free_end

SMALL = st.one_of(curve_diagrams(max_points=10), grown_diagrams(max_steps=7)).filter(lambda d: 1 <= len(d) <= 12)
ONE_ROPE = st.one_of(
    curve_diagrams(max_strands=1, max_points=12, closed=False), grown_diagrams(max_strands=1, closed=False, max_steps=8)
).filter(lambda d: has_free_end(d.strands[0]) and 1 <= len(d) <= 14)
BUDGET = {"max_nodes": 3000, "improve_nodes": 500}
COST = st.sampled_from([0.5, 1.0, 1.5, 2.0, 3.0])
COSTS = st.builds(Costs, r1=COST, r2=COST, r3=COST, end=COST, r1_inverse=COST, r2_inverse=COST)


def n_r2(p):
    return sum(s.kind is MoveKind.R2 and not s.inverse for s in p.steps)


@given(SMALL)
def test_every_plan_checks_and_ends_at_zero_or_says_why(d):
    for name in ("paper", "wakamatsu", "optimal"):
        p = plan(d, name, **(BUDGET if name == "optimal" else {}))
        p.check()
        assert p.start == realize(d)
        assert p.reached_zero == (len(p.final) == 0)
        assert p.reached_zero or p.reason
        before = p.start
        for step in p.steps:
            assert len(step.result) - len(before) == step.crossing_change
            code = step.to_json()["result"]
            assert parse(code).canonical() == step.result.canonical()
            before = step.result
        assert p.final is before
        assert 0 <= p.grasp_changes <= max(0, len(p) - 1)
        if name != "optimal":
            assert all(s.kind is not MoveKind.R3 and not s.inverse for s in p.steps)


@given(SMALL)
def test_optimal_is_no_longer_than_the_seed_or_wakamatsu(d):
    o = optimal_plan(d, **BUDGET)
    seed = paper_plan(d)
    waka = wakamatsu_plan(d)
    for other in (seed, waka):
        if other.reached_zero:
            assert o.reached_zero and len(o) <= len(other)
    if seed.reached_zero:
        assert waka.reached_zero and len(waka) <= len(seed)
        # most R2 moves first; with as many as the seed's order, no more grasp changes than it
        assert n_r2(waka) >= n_r2(seed)
        if n_r2(waka) == n_r2(seed):
            assert waka.grasp_changes <= seed.grasp_changes
    if o.reached_zero:
        assert lower_bound(o.start) <= o.cost


@given(ONE_ROPE)
def test_optimal_untangles_any_single_rope_with_a_free_end(d):
    o = optimal_plan(d, max_nodes=20_000, improve_nodes=500)
    assert o.reached_zero and o.reason is None
    assert len(o) <= len(paper_plan(d))


@settings(max_examples=25)
@given(SMALL.filter(lambda d: len(d) <= 9), COSTS, st.lists(st.sampled_from([0.0, 0.5, 1.0]), min_size=6, max_size=6))
def test_costs_are_monotone(d, costs, extra):
    dearer = Costs(*(a + b for a, b in zip(vars(costs).values(), extra)))
    kw = {"max_nodes": 20_000, "improve_nodes": 300}
    cheap = optimal_plan(d, costs=costs, **kw)
    dear = optimal_plan(d, costs=dearer, **kw)
    assert cheap.reached_zero == dear.reached_zero
    if cheap.proved_optimal and dear.proved_optimal:
        assert cheap.cost <= dear.cost + 1e-9
    if cheap.reached_zero:
        assert lower_bound(cheap.start, costs) <= cheap.cost + 1e-9
        seed = paper_plan(d, costs=costs)
        if seed.reached_zero:
            assert cheap.cost <= seed.cost + 1e-9
    doubled = optimal_plan(d, costs=Costs(*(2 * v for v in vars(costs).values())), **kw)
    assert doubled.cost == 2 * cheap.cost
    assert [s.to_json() for s in doubled.steps] == [s.to_json() for s in cheap.steps]


@given(SMALL, COSTS)
def test_lower_bound_is_consistent(d, costs):
    d = realize(d)
    here = lower_bound(d, costs)
    moves = applicable_moves(d, list(MoveKind)) + find_r1_creations(d)[:12] + find_r2_creations(d)[:12]
    for m in moves:
        assert here <= costs.of_move(m) + lower_bound(m.result, costs) + 1e-9, m


@given(SMALL)
def test_linking_number_as_drawn_changes_only_by_end_pulls(d):
    d = realize(d)
    lk = drawn_linking_numbers(d)
    assert all(2 * v == int(2 * v) for v in lk.values())
    for m in itertools.chain(find_moves(d, ["R1", "R2"]), find_r1_creations(d)[:8], find_r2_creations(d)[:8]):
        assert drawn_linking_numbers(m.result) == lk, m
