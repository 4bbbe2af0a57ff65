"""Strategies by name, and :func:`plan`, the one entry point that realizes, plans and checks.

Examples
--------
>>> from knotcore import parse
>>> p = plan(parse("O1 U2 O3 U1 O2 U3"), "optimal")  # unsigned: realized first
>>> p.realized, p.reached_zero, len(p)
(True, True, 3)
>>> sorted(STRATEGIES)
['optimal', 'paper', 'wakamatsu']
"""

from __future__ import annotations

from collections.abc import Callable

from knotcore.diagram import Diagram
from moves.costs import Costs
from moves.errors import StrategyError
from moves.optimal import optimal_plan
from moves.paper import paper_plan
from moves.plan import Plan
from moves.wakamatsu import wakamatsu_plan

__all__ = ["Strategy", "STRATEGIES", "register", "get_strategy", "plan"]

Strategy = Callable[..., Plan]
"""A planner: ``strategy(diagram, *, costs=None, **options) -> Plan`` (a checked plan)."""

STRATEGIES: dict[str, Strategy] = {
    "paper": paper_plan,
    "wakamatsu": wakamatsu_plan,
    "optimal": optimal_plan,
}
"""Name -> planner. ``paper``: the seed's (b)-(a)-(d) order; ``wakamatsu``: most R2 moves, then fewest moves
and grasp changes; ``optimal``: cheapest plan by A*."""


def register(name: str, strategy: Strategy) -> None:
    """Add a strategy under ``name`` (an existing name is refused)."""
    if not isinstance(name, str) or not name:
        raise StrategyError(f"a strategy name must be a non-empty string, got {name!r}")
    if name in STRATEGIES:
        raise StrategyError(f"a strategy named {name!r} already exists")
    STRATEGIES[name] = strategy


def get_strategy(name: str) -> Strategy:
    """The planner registered as ``name``."""
    try:
        return STRATEGIES[name]
    except (KeyError, TypeError):
        raise StrategyError(f"no strategy named {name!r}; the strategies are {', '.join(sorted(STRATEGIES))}") from None


def plan(diagram: Diagram, strategy: str = "optimal", *, costs: Costs | None = None, **options: object) -> Plan:
    """Plan ``diagram`` with the named strategy; unsigned input is realized first (the plan's notes say so).

    ``options`` go to the strategy (for ``optimal``: ``r3``, ``inverse``, ``max_moves``, ``max_nodes``,
    ``improve_nodes``; for ``wakamatsu``: ``max_states``). The plan returned has been checked.
    """
    result = get_strategy(strategy)(diagram, costs=costs, **options)
    result.check()
    return result
