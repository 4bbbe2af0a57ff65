"""The seed paper's strategy (Section IV): at each step try (b) R2, then (a) R1, then (d) an end pull.

(c) R3 is never used (it does not reduce the crossing count), nor are inverse moves. Among several
moves of the chosen kind the one met first along the seed's sorted crossing list is taken (for end
pulls: the first strand's head, then its tail, then the next strand). The plan stops when no R2, R1 or
end pull is left: at 0 crossings, or at a diagram only R3 or inverse moves could change.

Examples
--------
>>> from knotcore import parse
>>> p = paper_plan(parse("O1+ U2+ O3+ U1+ O2+ U3+"))  # the open trefoil
>>> [s.kind.value for s in p.steps]
['END', 'END', 'R1']
"""

from __future__ import annotations

from knotcore.diagram import Diagram
from knotcore.primitives import MoveKind, find_moves
from moves._common import seed_order, unreachable_reason
from moves.abstract import AbstractMove
from moves.costs import Costs
from moves.plan import Plan, prepare

__all__ = ["paper_plan"]

_KINDS = (MoveKind.R2, MoveKind.R1, MoveKind.END)


def paper_plan(diagram: Diagram, *, costs: Costs | None = None) -> Plan:
    """The seed's greedy (b)-(a)-(d) plan for ``diagram`` (unsigned input is realized first).

    ``costs`` only prices the plan; the seed's order does not look at them.
    """
    d, realized = prepare(diagram)
    start = d
    steps = []
    while len(d):
        moves = find_moves(d, _KINDS)
        if not moves:
            break
        step = AbstractMove.from_move(seed_order(d, moves)[0])
        steps.append(step)
        d = step.result
    reason = None
    if len(d):
        reason = unreachable_reason(d, "no R2, R1 or end pull applies; the seed's order never uses R3 or inverse moves")
    return Plan.build("paper", start, steps, costs=costs, reason=reason, realized=realized)
