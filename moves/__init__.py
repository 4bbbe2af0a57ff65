"""moves: plans of abstract moves that take rope diagrams to 0 crossings.

Strategies (:data:`STRATEGIES`): ``paper`` (the seed's (b) R2, (a) R1, (d) end-pull order), ``wakamatsu``
(most R2 moves, then fewest moves and grasp changes) and ``optimal`` (cheapest plan by A*, with R3 and
inverse moves where they help). Every plan is checked against knotcore; plans that cannot reach 0 say why.
This package imports ``knotcore`` only.

>>> from knotcore import parse
>>> p = plan(parse("U1- O1- O2+ U3+ O4+ U5- U6+ U2+ O3+ U4+ O6+ O5-"), "paper")
>>> [s.kind.value for s in p.steps]
['R2', 'R1', 'END', 'END', 'R1']
"""

from moves.abstract import AbstractMove
from moves.costs import Costs, lower_bound
from moves.errors import MovesError, PlanError, StrategyError
from moves.grasps import count_grasp_changes, is_grasp_change
from moves.obstructions import drawn_linking_numbers, obstructions
from moves.optimal import optimal_plan
from moves.paper import paper_plan
from moves.plan import Plan, check_plan
from moves.registry import STRATEGIES, get_strategy, plan, register
from moves.wakamatsu import wakamatsu_plan

__all__ = [
    "AbstractMove",
    "Costs",
    "lower_bound",
    "MovesError",
    "PlanError",
    "StrategyError",
    "count_grasp_changes",
    "is_grasp_change",
    "drawn_linking_numbers",
    "obstructions",
    "Plan",
    "check_plan",
    "STRATEGIES",
    "get_strategy",
    "plan",
    "register",
    "paper_plan",
    "wakamatsu_plan",
    "optimal_plan",
]
