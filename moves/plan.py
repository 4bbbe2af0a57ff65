"""Plans: the steps of a strategy from a start diagram, their cost, and whether they reach 0 crossings.

Every plan a planner returns has been checked (:meth:`Plan.check`): each step is found again as a
knotcore move on a freshly built copy of the diagram before it, the diagram knotcore computes for it (with
faces built from scratch) must equal the step's prediction up to labels (canonical forms are compared),
the final diagram must be the last prediction, and the cost, ``reached_zero`` and ``reason`` must agree
with the steps. A broken plan raises :class:`~moves.errors.PlanError` naming the step.

Examples
--------
>>> from knotcore import parse
>>> from moves.paper import paper_plan
>>> p = paper_plan(parse("U1- O1- O2+ U3+ O4+ U5- U6+ U2+ O3+ U4+ O6+ O5-"))
>>> [s.kind.value for s in p.steps], p.reached_zero, p.cost
(['R2', 'R1', 'END', 'END', 'R1'], True, 5.0)
>>> p.check()
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from knotcore.diagram import Diagram
from knotcore.notation import to_gauss
from knotcore.planarity import realize
from moves.abstract import AbstractMove
from moves.costs import Costs
from moves.errors import PlanError
from moves.grasps import count_grasp_changes

__all__ = ["Plan", "check_plan", "prepare", "REALIZED_NOTE"]

REALIZED_NOTE = (
    "the input has no crossing signs: planned on one planar realization (knotcore.planarity.realize), "
    "which may not be unique (the mirror drawing is another)"
)


def prepare(diagram: Diagram) -> tuple[Diagram, bool]:
    """The signed planar diagram to plan on, and whether it had to be realized from an unsigned code."""
    signed = realize(diagram)
    return signed, not diagram.is_signed


def _fresh(d: Diagram) -> Diagram:
    return Diagram(d.strands, dict(d.signs) if d.is_signed else None)


@dataclass(frozen=True)
class Plan:
    """A sequence of abstract moves from ``start`` to ``final``.

    Attributes
    ----------
    strategy
        The name of the strategy that made it.
    start, final
        The signed diagram planned on (realized from an unsigned input when ``realized``) and the last one.
    steps
        The moves, each acting on the result of the one before.
    cost
        The total cost of the steps under ``costs``.
    reached_zero
        Whether ``final`` has no crossings.
    reason
        When 0 was not reached: why (an invariant that forbids it, or the bound the search hit); then
        ``final`` is the simplest state the strategy reached (fewest crossings, then least cost).
    proved_optimal
        For the ``optimal`` strategy: no cheaper plan exists within the stated search bounds.
    nodes
        Search states the strategy generated (0 for the greedy ``paper`` strategy).
    notes
        Anything the reader should know: realization, bounds, what optimality covers.
    """

    strategy: str
    start: Diagram
    steps: tuple[AbstractMove, ...]
    final: Diagram
    cost: float
    costs: Costs = field(default_factory=Costs)
    reached_zero: bool = False
    reason: str | None = None
    realized: bool = False
    proved_optimal: bool = False
    nodes: int = 0
    notes: tuple[str, ...] = ()

    @classmethod
    def build(
        cls,
        strategy: str,
        start: Diagram,
        steps: Sequence[AbstractMove],
        *,
        costs: Costs | None = None,
        reason: str | None = None,
        realized: bool = False,
        proved_optimal: bool = False,
        nodes: int = 0,
        notes: Sequence[str] = (),
    ) -> Plan:
        """A checked plan: final diagram, cost and ``reached_zero`` are derived from the steps."""
        costs = costs or Costs()
        steps = tuple(steps)
        final = steps[-1].result if steps else start
        reached = len(final) == 0
        notes = tuple(notes)
        if realized and REALIZED_NOTE not in notes:
            notes = (REALIZED_NOTE, *notes)
        plan = cls(
            strategy=strategy,
            start=start,
            steps=steps,
            final=final,
            cost=math.fsum(costs.of(s.kind, s.inverse) for s in steps),
            costs=costs,
            reached_zero=reached,
            reason=None if reached else (reason or "no move applies"),
            realized=realized,
            proved_optimal=proved_optimal,
            nodes=nodes,
            notes=notes,
        )
        plan.check()
        return plan

    def __len__(self) -> int:
        """The number of moves."""
        return len(self.steps)

    @property
    def simplest(self) -> Diagram:
        """The simplest state reached (the final diagram)."""
        return self.final

    @property
    def grasp_changes(self) -> int:
        """How often the hand must grasp elsewhere between consecutive moves (see :mod:`moves.grasps`)."""
        return count_grasp_changes(self.start, self.steps)

    def check(self) -> None:
        """Raise :class:`~moves.errors.PlanError` unless every step is what knotcore gives (see the module)."""
        check_plan(self)

    def describe(self) -> str:
        """The plan as text: the start, one line per step with its resulting Gauss code, and the result."""
        ropes = f"{self.start.n_strands} rope{'s' if self.start.n_strands != 1 else ''}"
        lines = [f"strategy: {self.strategy}", f"start:    {to_gauss(self.start)} ({_count(len(self.start))}, {ropes})"]
        for note in self.notes:
            lines.append(f"note:     {note}")
        for i, step in enumerate(self.steps, 1):
            lines.append(f"{i:>3}. {step.describe()}")
            lines.append(f"       -> {to_gauss(step.result)}" + ("" if len(step.result) else "  (no crossings)"))
        moves = f"{len(self.steps)} move{'s' if len(self.steps) != 1 else ''}"
        cost = f"cost {self.cost:g}"
        if self.reached_zero:
            changes = self.grasp_changes
            lines.append(
                f"result:   0 crossings in {moves} ({cost}, {changes} grasp change{'s' if changes != 1 else ''})"
            )
        else:
            lines.append(f"result:   0 crossings not reached: {self.reason}")
            lines.append(f"simplest: {to_gauss(self.final)} ({_count(len(self.final))}, after {moves}, {cost})")
        if self.strategy == "optimal" and self.reached_zero:
            lines.append(f"optimal:  {'proved within the search bounds' if self.proved_optimal else 'not proved'}")
        return "\n".join(lines)

    def to_json(self) -> dict:
        """A JSON-friendly description (the keys of ``python -m moves plan --json``)."""
        return {
            "strategy": self.strategy,
            "start_code": to_gauss(self.start),
            "steps": [s.to_json() for s in self.steps],
            "moves": len(self.steps),
            "reached_zero": self.reached_zero,
            "reason": self.reason,
            "final_code": to_gauss(self.final),
            "final_crossings": len(self.final),
            "cost": self.cost,
            "costs": self.costs.to_json(),
            "grasp_changes": self.grasp_changes,
            "realized": self.realized,
            "proved_optimal": self.proved_optimal,
            "nodes": self.nodes,
            "notes": list(self.notes),
        }


def _count(n: int) -> str:
    return f"{n} crossing{'s' if n != 1 else ''}"


def check_plan(plan: Plan) -> None:
    """Check ``plan`` step by step against knotcore; raise :class:`~moves.errors.PlanError` at the first fault."""
    before = plan.start
    for i, step in enumerate(plan.steps, 1):
        try:
            move = step.to_move(_fresh(before))
        except PlanError as e:
            raise PlanError(f"step {i}: {e}") from None
        if not step.inverse and set(move.crossings) != set(step.crossings):
            raise PlanError(
                f"step {i} ({step.describe()}) names crossings {list(step.crossings)}, "
                f"the move acts on {list(move.crossings)}"
            )
        got = move.result
        if got.canonical() != step.result.canonical():
            raise PlanError(
                f"step {i} ({step.describe()}) predicts {to_gauss(step.result)!r}, "
                f"but knotcore gives {to_gauss(got)!r} for that move on {to_gauss(before)!r}"
            )
        before = step.result
    if plan.final.canonical() != before.canonical():
        raise PlanError(f"the final diagram {to_gauss(plan.final)!r} is not the last prediction {to_gauss(before)!r}")
    if plan.reached_zero != (len(plan.final) == 0):
        raise PlanError(f"reached_zero is {plan.reached_zero} but the final diagram has {len(plan.final)} crossings")
    if not plan.reached_zero and not plan.reason:
        raise PlanError("the plan does not reach 0 crossings and gives no reason")
    expected = math.fsum(plan.costs.of(s.kind, s.inverse) for s in plan.steps)
    if not math.isclose(plan.cost, expected, rel_tol=1e-9, abs_tol=1e-9):
        raise PlanError(f"the plan's cost is {plan.cost:g}, its steps cost {expected:g}")
