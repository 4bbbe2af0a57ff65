"""The cheapest plan: A* on canonical forms, with R3 and inverse moves where they help.

The search is A* over diagrams; two diagrams that differ only in crossing labels (and in where a closed
strand starts) are one state, keyed by :meth:`knotcore.Diagram.canonical`. The heuristic is
:func:`moves.costs.lower_bound` (with unit costs: the sum over classes of crossings of ``max(positive,
negative)``, never less than ``ceil(crossings / 2)`` since no move removes more than 2). It is
consistent, so the first plan to reach 0 is a cheapest one among the moves searched.

Phases:

1. **No inverse moves**: R1, R2, R3 (``r3=True``) and end pulls. R1, R2 and end pulls only remove
   crossings and R3 keeps their number, so this space is finite and normally searched to the end.
2. **Cheaper with inverse moves?** When phase 1 found a plan that costs more than the lower bound, A*
   with R1/R2 creations as well looks for a strictly cheaper plan, pruning every state whose bound
   reaches the phase-1 cost (``improve_nodes`` generated states at most). If it ends without one, the
   plan is proved optimal over all moves; if it runs out of states, the plan is optimal among plans
   without inverse moves, and its notes say so.
3. **Nothing else helps**: when phase 1 cannot reach 0 (ends out of view, closed strands, diagrams that
   must get worse before they get better) and no invariant forbids 0, A* with every move runs with at
   most 1, then 2, ... ``max_inverse`` creations per plan, and returns the cheapest plan with the fewest
   creations it finds.

Every phase stops a plan at ``max_moves`` moves; ``max_nodes`` bounds the states generated (move results
computed) by phases 1 and 3 together. A plan is ``proved_optimal`` when the phases that decide it ran to
the end. When an invariant forbids 0 (:mod:`moves.obstructions`) only phase 1 runs, to find the simplest
state: fewest crossings, then least cost. It stops early at the floor the invariants give, and runs
without the heuristic (Dijkstra's search), which bounds the cost to 0 crossings, not to that floor.

Creations are found with :func:`knotcore.primitives.find_r1_creations` (a loop on either side of every
edge, either passage first) and :func:`knotcore.primitives.find_r2_creations` (two edges of one face).

Examples
--------
>>> from knotcore import parse
>>> p = optimal_plan(parse("U1- O1- O2+ U3+ O4+ U5- U6+ U2+ O3+ U4+ O6+ O5-"))
>>> len(p), p.proved_optimal
(5, True)
"""

from __future__ import annotations

import heapq
import itertools
import math
from dataclasses import dataclass

from knotcore.diagram import Diagram
from knotcore.primitives import Move, MoveKind, find_r1_creations, find_r2_creations
from moves._common import applicable_moves
from moves.abstract import AbstractMove
from moves.costs import Costs, creation_bounds, lower_bound
from moves.errors import StrategyError
from moves.obstructions import crossing_floor, obstructions
from moves.plan import Plan, prepare

__all__ = ["optimal_plan", "DEFAULT_MAX_MOVES", "DEFAULT_MAX_NODES", "DEFAULT_IMPROVE_NODES", "DEFAULT_MAX_INVERSE"]

DEFAULT_MAX_MOVES = 40
DEFAULT_MAX_NODES = 100_000
DEFAULT_IMPROVE_NODES = 5_000
DEFAULT_MAX_INVERSE = 2
_EPS = 1e-9
_REDUCE = (MoveKind.R2, MoveKind.R1, MoveKind.END)


@dataclass
class _Node:
    diagram: Diagram
    g: float
    h: float
    depth: int
    inverse: int  # creations used on the way here
    parent: tuple[Diagram, int] | None
    move: Move | None
    closed: bool = False


@dataclass
class _Outcome:
    goal: _Node | None
    best: _Node  # fewest crossings, then least cost
    nodes: dict[tuple[Diagram, int], _Node]
    generated: int
    limit: str | None  # the bound that cut the search ("moves" or "nodes"), None if it ran to the end


def _astar(
    start: Diagram,
    costs: Costs,
    *,
    r3: bool,
    max_inverse: int,
    max_nodes: int,
    max_moves: int,
    bound: float = math.inf,
    goal_crossings: int = 0,
) -> _Outcome:
    """A* from ``start`` to a diagram with at most ``goal_crossings`` crossings, over plans cheaper than
    ``bound`` with at most ``max_inverse`` creations; at most ``max_nodes`` move results are computed.

    The heuristic bounds the cost to 0 crossings; for a goal above 0 it would overestimate, so the search
    is then Dijkstra's (no heuristic)."""
    h_of = (lambda x: lower_bound(x, costs)) if goal_crossings == 0 else (lambda x: 0.0)
    kinds = _REDUCE + ((MoveKind.R3,) if r3 else ())
    key0 = (start.canonical(), 0)
    root = _Node(start, 0.0, h_of(start), 0, 0, None, None)
    nodes = {key0: root}
    tie = itertools.count()
    heap = [(root.h, 0.0, next(tie), key0)]
    generated = 0
    limit = None
    goal = None
    while heap:
        _f, neg_g, _, key = heapq.heappop(heap)
        node = nodes[key]
        if node.closed or -neg_g != node.g:
            continue
        if len(node.diagram) <= goal_crossings:
            goal = node
            break
        node.closed = True
        if node.depth >= max_moves:
            limit = limit or "moves"
            continue
        d = node.diagram
        moves: list[Move] = applicable_moves(d, kinds)
        if node.inverse < max_inverse:
            h1, h2 = creation_bounds(d, costs) if goal_crossings == 0 else (0.0, 0.0)
            if node.g + costs.r1_inverse + h1 < bound - _EPS:
                moves += find_r1_creations(d)
            if node.g + costs.r2_inverse + h2 < bound - _EPS:
                moves += find_r2_creations(d)
        for m in moves:
            g = node.g + costs.of_move(m)
            if m.kind is MoveKind.R3 and g + node.h >= bound - _EPS:
                continue  # R3 keeps the signs, so the bound stays where it is
            if generated >= max_nodes:
                limit = "nodes"
                break
            generated += 1
            child = m.result
            h = h_of(child)
            if g + h >= bound - _EPS:
                continue
            ckey = (child.canonical(), node.inverse + m.inverse)
            old = nodes.get(ckey)
            if old is not None and (old.closed or old.g <= g + _EPS):
                continue
            nodes[ckey] = _Node(child, g, h, node.depth + 1, ckey[1], key, m)
            heapq.heappush(heap, (g + h, -g, next(tie), ckey))
        if limit == "nodes":
            break
    best = goal or min(nodes.values(), key=lambda x: (len(x.diagram), x.g))
    return _Outcome(goal, best, nodes, generated, limit)


def _path(outcome: _Outcome, node: _Node) -> list[AbstractMove]:
    moves = []
    while node.move is not None:
        moves.append(node.move)
        node = outcome.nodes[node.parent]  # type: ignore[index]
    return [AbstractMove.from_move(m) for m in reversed(moves)]


def _check_count(name: str, value: object, low: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise StrategyError(f"{name} must be an integer >= {low}, got {value!r}")
    return value


def _limits(max_moves: int, max_nodes: int) -> str:
    nodes = f"{max_nodes // 1000}k" if max_nodes >= 1000 and max_nodes % 1000 == 0 else str(max_nodes)
    return f"{max_moves} moves / {nodes} nodes"


def optimal_plan(
    diagram: Diagram,
    *,
    costs: Costs | None = None,
    r3: bool = True,
    inverse: bool = True,
    max_moves: int = DEFAULT_MAX_MOVES,
    max_nodes: int = DEFAULT_MAX_NODES,
    improve_nodes: int = DEFAULT_IMPROVE_NODES,
    max_inverse: int = DEFAULT_MAX_INVERSE,
) -> Plan:
    """A cheapest plan to 0 crossings (see the module docstring for the phases and what is proved).

    Parameters
    ----------
    costs
        Costs per primitive (unit costs by default: fewest moves).
    r3, inverse
        Whether R3 moves and R1/R2 creations may be used.
    max_moves, max_nodes
        Moves per plan, and move results computed by phases 1 and 3 together.
    improve_nodes
        Move results phase 2 may compute while looking for a cheaper plan with inverse moves.
    max_inverse
        The most creations per plan phase 3 tries when nothing else reaches 0.
    """
    costs = costs or Costs()
    max_moves = _check_count("max_moves", max_moves)
    max_nodes = _check_count("max_nodes", max_nodes)
    improve_nodes = _check_count("improve_nodes", improve_nodes, 0)
    max_inverse = _check_count("max_inverse", max_inverse)
    d, realized = prepare(diagram)
    notes: list[str] = []
    if not r3:
        notes.append("R3 moves were not allowed")
    if not inverse:
        notes.append("inverse moves were not allowed")

    def build(out: _Outcome, node: _Node, nodes: int, **kw: object) -> Plan:
        return Plan.build(
            "optimal", d, _path(out, node), costs=costs, realized=realized, nodes=nodes, notes=notes, **kw
        )

    blocked = obstructions(d)
    if blocked:
        out = _astar(
            d, costs, r3=r3, max_inverse=0, max_nodes=max_nodes, max_moves=max_moves, goal_crossings=crossing_floor(d)
        )
        if out.limit:
            notes.append(f"simplest state searched within {_limits(max_moves, max_nodes)}, without inverse moves")
        else:
            notes.append("simplest state among plans without inverse moves")
        return build(out, out.best, out.generated, reason="; ".join(blocked))

    first = _astar(d, costs, r3=r3, max_inverse=0, max_nodes=max_nodes, max_moves=max_moves)
    generated = first.generated
    if first.goal is not None:
        found, goal, proved = first, first.goal, first.limit is None
        if inverse and goal.g > lower_bound(d, costs) + _EPS:
            better = None
            if improve_nodes:
                better = _astar(
                    d, costs, r3=r3, max_inverse=max_moves, max_nodes=improve_nodes, max_moves=max_moves, bound=goal.g
                )
                generated += better.generated
            if better is not None and better.goal is not None:
                found, goal = better, better.goal
                notes.append("inverse moves make this plan cheaper than any plan without them")
            if better is None or better.limit is not None:
                proved = False
                if found is first:
                    notes.append(
                        "optimal among plans without inverse moves; a cheaper plan with them is not ruled out "
                        f"(that search stopped at {_limits(max_moves, improve_nodes)})"
                    )
        return build(found, goal, generated, proved_optimal=proved)

    best_out = first
    if first.limit is None:
        reason = "no plan without inverse moves reaches 0 crossings"
    else:
        reason = f"no plan without inverse moves within {_limits(max_moves, max_nodes)}"
    if inverse:
        left = max_nodes - generated
        cut = first.limit is not None
        tried = 0
        for k in range(1, max_inverse + 1):
            if left <= 0:
                cut = True
                break
            out = _astar(d, costs, r3=r3, max_inverse=k, max_nodes=left, max_moves=max_moves)
            generated += out.generated
            left -= out.generated
            tried = k
            cut = cut or out.limit is not None
            if out.goal is not None:
                if first.limit is None:
                    notes.append("0 crossings cannot be reached without inverse moves")
                notes.append(f"the cheapest plan found with at most {k} inverse moves")
                return build(out, out.goal, generated)
            if len(out.best.diagram) < len(best_out.best.diagram):
                best_out = out
        if cut:
            reason = f"no plan within {_limits(max_moves, max_nodes)} (at most {tried} inverse moves tried)"
        else:
            reason = f"no plan with at most {max_inverse} inverse moves reaches 0 crossings (searched to the end)"
        if first.limit is None:
            reason += "; without inverse moves 0 is unreachable"
    return build(best_out, best_out.best, generated, reason=reason)
