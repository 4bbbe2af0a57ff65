"""The public pieces of ``moves``: abstract moves, costs, grasp changes, plan checking, the registry, and the
dependency rule (``moves`` imports ``knotcore`` only)."""

import ast
import dataclasses
import sys
from fractions import Fraction
from pathlib import Path

import pytest

from knotcore import parse
from knotcore.primitives import MoveKind, Turn, Which, find_moves, find_r1_creations, find_r2_creations
from moves import (
    STRATEGIES,
    AbstractMove,
    Costs,
    MovesError,
    Plan,
    PlanError,
    StrategyError,
    check_plan,
    get_strategy,
    lower_bound,
    optimal_plan,
    paper_plan,
    plan,
    register,
    wakamatsu_plan,
)
from moves.grasps import count_grasp_changes, follow_segment, is_grasp_change
from moves.obstructions import crossing_floor, drawn_linking_numbers, knotted_strands, obstructions

TANGLE = parse("U1- O1- O2+ U3+ O4+ U5- U6+ U2+ O3+ U4+ O6+ O5-")
NEEDS_R3 = parse("... U3+ U1- U2- O5- O1- O4+ U5- O2- U4+ O3+ ...")


# -- abstract moves ----------------------------------------------------------------------------------------
def test_abstract_move_from_each_kind():
    by_kind = {}
    for m in find_moves(TANGLE):
        by_kind.setdefault(m.kind, AbstractMove.from_move(m))
    r1, r2, end = by_kind[MoveKind.R1], by_kind[MoveKind.R2], by_kind[MoveKind.END]
    assert r1.crossings == (1,) and r1.turn is Turn.CLOCKWISE and r1.crossing_change == -1
    assert r2.crossings == (5, 6) and r2.grasp.which is Which.SECOND and r2.turn is None and r2.crossing_change == -2
    assert end.end == (0, "head") and end.grasp.edge == 1 and end.crossing_change == -1
    r3 = AbstractMove.from_move(find_moves(NEEDS_R3, ["R3"])[0])
    assert r3.kind is MoveKind.R3 and r3.crossing_change == 0 and len(r3.result) == 5
    for m in (r1, r2, end, r3):
        assert not m.inverse and m.strands == (0,)
        source = TANGLE if m is not r3 else NEEDS_R3
        again = m.to_move(source)
        assert AbstractMove.from_move(again) == m
    with pytest.raises(dataclasses.FrozenInstanceError):
        r1.kind = MoveKind.R2  # type: ignore[misc]


def test_abstract_creations_name_the_new_crossings():
    d = parse("O1+ U1+")
    r1c = AbstractMove.from_move(find_r1_creations(d)[0])
    assert r1c.inverse and r1c.kind is MoveKind.R1 and r1c.crossing_change == 1
    assert r1c.crossings == (2,) and r1c.over is True and len(r1c.result) == 2
    r2c = AbstractMove.from_move(find_r2_creations(d)[0])
    assert r2c.inverse and r2c.crossing_change == 2 and set(r2c.crossings) == {2, 3}
    assert r2c.target is not None and r2c.over is True
    assert r2c.to_move(d).result.canonical() == r2c.result.canonical()
    text = r2c.describe()
    assert text.startswith("R2 inverse making crossings") and "push it over rope 1 segment" in text


def test_abstract_move_json():
    m = AbstractMove.from_move(find_moves(TANGLE)[1])
    j = m.to_json()
    assert j["kind"] == "R2" and j["crossings"] == [5, 6] and j["strands"] == [0]
    assert j["grasp"] == {"strand": 0, "edge": 11, "which": "second"} and j["turn"] is None
    assert j["result"] == "U1- O1- O2+ U3+ O4+ U2+ O3+ U4+" and j["crossing_change"] == -2


def test_to_move_refuses_a_move_of_another_diagram():
    m = AbstractMove.from_move(find_moves(TANGLE, ["R2"])[0])
    with pytest.raises(PlanError, match="is not a move of"):
        m.to_move(parse("O1+ U2+ O3+ U1+ O2+ U3+"))


# -- plans and their check ------------------------------------------------------------------------------------
def test_a_broken_plan_is_refused_naming_the_step():
    good = paper_plan(TANGLE)
    wrong = dataclasses.replace(good.steps[1], result=good.steps[2].result)
    bad = dataclasses.replace(good, steps=(good.steps[0], wrong, *good.steps[2:]))
    with pytest.raises(PlanError, match="step 2 .* predicts"):
        bad.check()
    skipped = dataclasses.replace(good, steps=(good.steps[0], *good.steps[2:]))
    with pytest.raises(PlanError, match="step 2"):
        check_plan(skipped)
    with pytest.raises(PlanError, match="cost"):
        dataclasses.replace(good, cost=4.0).check()
    with pytest.raises(PlanError, match="final diagram"):
        dataclasses.replace(good, final=good.steps[0].result).check()
    with pytest.raises(PlanError, match="reached_zero"):
        dataclasses.replace(good, reached_zero=False, reason="x").check()
    unfinished = Plan(strategy="x", start=TANGLE, steps=(), final=TANGLE, cost=0.0)
    with pytest.raises(PlanError, match="gives no reason"):
        unfinished.check()
    assert issubclass(PlanError, MovesError) and issubclass(MovesError, ValueError)


def test_plan_text_and_json():
    p = paper_plan(TANGLE)
    text = p.describe()
    assert "  1. R2 on crossings 5,6: grasp rope 1 segment 11 (second)" in text
    assert "-> U1- O1- O2+ U3+ O4+ U2+ O3+ U4+" in text and "turn clockwise" in text
    assert text.splitlines()[-1].startswith("result:   0 crossings in 5 moves (cost 5")
    j = p.to_json()
    assert j["strategy"] == "paper" and j["reached_zero"] and j["reason"] is None
    assert j["final_code"] == "-" and j["cost"] == 5 and len(j["steps"]) == 5


# -- costs and the lower bound ---------------------------------------------------------------------------
def test_costs_parse_and_validate():
    c = Costs.parse("end=2, r3=1.5, r2-inverse=4")
    assert (c.end, c.r3, c.r2_inverse, c.r1) == (2.0, 1.5, 4.0, 1.0) and not c.is_unit
    assert Costs().is_unit and Costs.parse("") == Costs()
    assert c.of(MoveKind.END) == 2 and c.of(MoveKind.R2, inverse=True) == 4
    for text, match in (("end", "name=value"), ("foo=1", "name=value"), ("end=x", "must be a number")):
        with pytest.raises(StrategyError, match=match):
            Costs.parse(text)
    for bad in (0, -1, float("inf"), True, "1"):
        with pytest.raises(StrategyError, match="positive finite"):
            Costs(r1=bad)  # type: ignore[arg-type]


def test_lower_bound_values():
    assert lower_bound(parse("O1+ U2+ O3+ U1+ O2+ U3+")) == 3  # three positive crossings
    assert lower_bound(TANGLE) == 4  # four positive, two negative
    assert lower_bound(parse("O1+ U2- U1+ O2-")) == 1  # one of each sign: maybe one R2
    assert lower_bound(parse("-")) == 0
    # cheap R2, dear singles: three positive crossings are bounded by 3 R2 moves with a created negative each,
    # a created crossing costing at least half an R2 creation (which makes two)
    dear = Costs(r1=10, end=10, r2=1, r1_inverse=1)
    assert lower_bound(parse("O1+ U2+ O3+ U1+ O2+ U3+"), dear) == 3 * 1 + 3 * 0.5
    # 4 positive, 2 negative; created negatives (0.5 each) let every positive go in an R2 (0.5 each)
    assert lower_bound(TANGLE, Costs(r2=0.5, end=3, r1=3)) == 4 * 0.5 + 2 * 0.5
    assert lower_bound(TANGLE, Costs(r2=0.5, end=3, r1=3, r1_inverse=9, r2_inverse=18)) == 2 * 0.5 + 2 * 3


# -- grasp changes -------------------------------------------------------------------------------------------
def test_grasp_changes():
    d = parse("O1+ U2+ | U1+ O2+")  # a clasp of two free ropes
    pull_head = [m for m in find_moves(d, ["END"]) if m.end == (0, "head")][0]
    a = AbstractMove.from_move(pull_head)
    assert follow_segment(0, 1, d, a.result) == (0, 0)
    same_rope = AbstractMove.from_move(find_moves(a.result, ["END"])[0])
    assert same_rope.end == (0, "head") and not is_grasp_change(a, d, same_rope)
    other_rope = AbstractMove.from_move([m for m in find_moves(a.result, ["END"]) if m.end[0] == 1][0])
    assert is_grasp_change(a, d, other_rope)
    assert count_grasp_changes(d, [a, other_rope]) == 1 and count_grasp_changes(d, [a]) == 0


def test_wakamatsu_falls_back_when_the_states_run_out():
    p = wakamatsu_plan(TANGLE, max_states=2)
    assert any("fell back" in n for n in p.notes)
    assert p.reached_zero and [s.kind for s in p.steps] == [s.kind for s in paper_plan(TANGLE).steps]
    with pytest.raises(StrategyError):
        wakamatsu_plan(TANGLE, max_states=0)


# -- obstructions ---------------------------------------------------------------------------------------------
def test_obstructions():
    two = parse("... O1+ U2+ O3+ ... | ... U1+ O2+ U3+ U4+ O4+ ...")
    assert drawn_linking_numbers(two) == {(0, 1): Fraction(3, 2)} and crossing_floor(two) == 3
    clasp = parse("... O1+ U2- ... | ... U1+ O2- ...")  # linking number 0 proves nothing
    assert drawn_linking_numbers(clasp) == {(0, 1): 0} and obstructions(clasp) == []
    knot = parse("... O1+ U2+ O3+ U1+ O2+ U3+ ...")
    assert knotted_strands(knot) == {0: [1, -1, 1]} and crossing_floor(knot) == 3
    assert obstructions(parse("O1+ U2+ O3+ U1+ O2+ U3+ ...")) == []  # one free end: pull it


# -- the registry --------------------------------------------------------------------------------------------
def test_registry():
    assert set(STRATEGIES) >= {"paper", "wakamatsu", "optimal"} and get_strategy("paper") is paper_plan
    with pytest.raises(StrategyError, match="no strategy named 'fast'; the strategies are optimal, paper"):
        get_strategy("fast")
    with pytest.raises(StrategyError, match="already exists"):
        register("paper", paper_plan)

    def broken(diagram, *, costs=None):
        p = paper_plan(diagram, costs=costs)
        return dataclasses.replace(p, cost=p.cost + 1)

    register("test-broken", broken)
    try:
        with pytest.raises(PlanError, match="cost"):
            plan(TANGLE, "test-broken")
    finally:
        del STRATEGIES["test-broken"]


def test_optimal_refuses_bad_bounds():
    for kw in ({"max_nodes": 0}, {"max_moves": -1}, {"max_inverse": 0}, {"improve_nodes": -1}, {"max_nodes": 1.5}):
        with pytest.raises(StrategyError):
            optimal_plan(TANGLE, **kw)


# -- the dependency rule ---------------------------------------------------------------------------------------
def test_moves_imports_knotcore_only():
    root = Path(__file__).resolve().parents[1] / "moves"
    allowed = set(sys.stdlib_module_names) | {"knotcore", "moves"}
    for path in sorted(root.glob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names = [node.module or ""]
            else:
                continue
            for name in names:
                assert name.split(".")[0] in allowed, f"{path.name} imports {name}"
