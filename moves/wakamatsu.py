"""Wakamatsu, Arai and Hirai's shape of plan: x R2 moves and y R1 moves or end pulls, x as large as possible.

Only the crossing-removing primitives are used: (b) R2, (a) R1 and (d) end pulls. Plans are ranked by,
in order: fewest crossings left at the end (0 whenever some such plan reaches it), most R2 moves (x),
fewest moves, fewest grasp changes (:mod:`moves.grasps`). The ranking ignores costs; they only price the
plan. When 0 is reached with ``n`` crossings at the start the plan has ``n - x`` moves, so the most R2
moves also gives the fewest moves of this shape.

The search is exact: these moves only delete crossings, so a state is the set of crossings left, and a
memoised recursion over (state, where the hand is) finds the best plan. The number of states is bounded
(``max_states``); past it the plan falls back to the seed's greedy order (b)-(a)-(d) and says so.

Examples
--------
>>> from knotcore import parse
>>> p = wakamatsu_plan(parse("U1- O1- O2+ U3+ O4+ U5- U6+ U2+ O3+ U4+ O6+ O5-"))
>>> [s.kind.value for s in p.steps], p.grasp_changes
(['R2', 'END', 'END', 'R1', 'R1'], 0)
"""

from __future__ import annotations

import sys

from knotcore.diagram import Diagram
from knotcore.primitives import Move, MoveKind, find_moves
from moves._common import seed_order, unreachable_reason
from moves.abstract import AbstractMove
from moves.costs import Costs
from moves.errors import StrategyError
from moves.grasps import NEAR, follow_segment, segment_distance
from moves.plan import Plan, prepare

__all__ = ["wakamatsu_plan"]

_KINDS = (MoveKind.R2, MoveKind.R1, MoveKind.END)


class _TooMany(Exception):
    pass


class _Search:
    def __init__(self, start: Diagram, max_states: int) -> None:
        self.diagrams: dict[frozenset[int], Diagram] = {frozenset(start.crossings): start}
        self.options: dict[frozenset[int], list[tuple[Move, frozenset[int], tuple[int, int], tuple[int, int]]]] = {}
        self.memo: dict[tuple, tuple[tuple[int, int, int, int], int | None]] = {}
        self.max_states = max_states

    def moves(self, key: frozenset[int]) -> list[tuple[Move, frozenset[int], tuple[int, int], tuple[int, int]]]:
        found = self.options.get(key)
        if found is not None:
            return found
        d = self.diagrams[key]
        out = []
        for m in seed_order(d, find_moves(d, _KINDS)):
            child = key.difference(m.crossings)
            result = self.diagrams.get(child)
            if result is None:
                if len(self.diagrams) >= self.max_states:
                    raise _TooMany
                result = self.diagrams[child] = m.result
            grasp = (m.grasp.strand, m.grasp.edge)
            out.append((m, child, grasp, follow_segment(m.grasp.strand, m.grasp.edge, d, result)))
        self.options[key] = out
        return out

    def best(self, key: frozenset[int], hand: tuple[int, int] | None) -> tuple[int, int, int, int]:
        """(crossings left, -R2 moves, moves, grasp changes) of the best plan from ``key`` with the hand at ``hand``."""
        memo_key = (key, hand)
        hit = self.memo.get(memo_key)
        if hit is not None:
            return hit[0]
        d = self.diagrams[key]
        best_value = (len(key), 0, 0, 0)
        best_choice = None
        for i, (m, child, grasp, after) in enumerate(self.moves(key)):
            left, neg_r2, n_moves, changes = self.best(child, after)
            change = 0
            if hand is not None:
                change = int(grasp[0] != hand[0] or segment_distance(d, hand[0], hand[1], grasp[1]) > NEAR)
            value = (left, neg_r2 - (m.kind is MoveKind.R2), n_moves + 1, changes + change)
            if best_choice is None or value < best_value:
                best_value, best_choice = value, i
        self.memo[memo_key] = (best_value, best_choice)
        return best_value

    def path(self, key: frozenset[int]) -> list[Move]:
        out = []
        hand = None
        while True:
            self.best(key, hand)
            choice = self.memo[(key, hand)][1]
            if choice is None:
                return out
            m, key, _grasp, hand = self.moves(key)[choice]
            out.append(m)


def wakamatsu_plan(diagram: Diagram, *, costs: Costs | None = None, max_states: int = 200_000) -> Plan:
    """The best plan of R2, R1 and end-pull moves under the ranking of the module docstring."""
    if isinstance(max_states, bool) or not isinstance(max_states, int) or max_states < 1:
        raise StrategyError(f"max_states must be a positive integer, got {max_states!r}")
    d, realized = prepare(diagram)
    search = _Search(d, max_states)
    notes = []
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 4 * len(d) + 100))
    try:
        moves = search.path(frozenset(d.crossings))
    except _TooMany:
        notes.append(f"more than {max_states} states: fell back to the seed's greedy order (b)-(a)-(d)")
        moves = []
        cur = d
        while len(cur):
            found = find_moves(cur, _KINDS)
            if not found:
                break
            moves.append(seed_order(cur, found)[0])
            cur = moves[-1].result
    finally:
        sys.setrecursionlimit(limit)
    steps = [AbstractMove.from_move(m) for m in moves]
    final = steps[-1].result if steps else d
    reason = None
    if len(final):
        reason = unreachable_reason(final, "no sequence of R2, R1 and end pulls reaches 0 crossings")
    return Plan.build(
        "wakamatsu", d, steps, costs=costs, reason=reason, realized=realized, nodes=len(search.diagrams), notes=notes
    )
