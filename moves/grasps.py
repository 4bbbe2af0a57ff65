"""Grasp changes: when the hand must let go and take the rope somewhere else between two moves.

Definition. Two consecutive moves ``m`` (on diagram ``D``, producing ``D'``) and ``n`` (on ``D'``) make a
*grasp change* when they grasp different strands, or the same strand at segments more than
:data:`NEAR` segments apart. To compare them, ``m``'s grasped segment is followed into ``D'``: walking
back along the strand from the segment's start, the first passage that survives the move is found in
``D'``, and the segment right after it is where the hand is now (segment 0 when nothing survives before
it on an open strand: the hand is at the head). Segments are counted between consecutive crossings
along the strand (cyclically on a closed strand). The first move of a plan is not a change.

Examples
--------
>>> from knotcore import parse, find_moves
>>> from moves.abstract import AbstractMove
>>> d = parse("O1+ U2+ O3+ U1+ O2+ U3+")
>>> pull = AbstractMove.from_move(find_moves(d, ["END"])[0])  # the head of the open trefoil
>>> followed(pull, d)
(0, 0)
>>> nxt = AbstractMove.from_move(find_moves(pull.result, ["END"])[0])
>>> is_grasp_change(pull, d, nxt)
False
"""

from __future__ import annotations

from collections.abc import Sequence

from knotcore.diagram import Diagram
from moves.abstract import AbstractMove

__all__ = ["NEAR", "followed", "follow_segment", "is_grasp_change", "count_grasp_changes", "segment_distance"]

NEAR = 1
"""Segments at most this far apart along one strand count as the same grasp."""


def followed(move: AbstractMove, before: Diagram) -> tuple[int, int]:
    """``(strand, segment)`` in ``move.result`` where the segment ``move`` grasped on ``before`` has gone."""
    return follow_segment(move.grasp.strand, move.grasp.edge, before, move.result)


def follow_segment(strand: int, edge: int, before: Diagram, after: Diagram) -> tuple[int, int]:
    """Where segment ``edge`` of ``strand`` in ``before`` lies in ``after`` (see the module docstring)."""
    old = before.strands[strand]
    new = after.strands[strand]
    index = {(p.label, p.over): i for i, p in enumerate(new.passages)}
    n = len(old.passages)
    for k in range(n):
        j = edge - 1 - k
        if j < 0:
            if not old.closed:
                break
            j %= n
        p = old.passages[j]
        i = index.get((p.label, p.over))
        if i is not None:
            return strand, ((i + 1) % len(new.passages) if new.closed else i + 1)
    return strand, 0


def segment_distance(d: Diagram, strand: int, a: int, b: int) -> int:
    """How many segments apart segments ``a`` and ``b`` of ``strand`` are (cyclically on a closed strand)."""
    gap = abs(a - b)
    st = d.strands[strand]
    if st.closed and st.passages:
        gap = min(gap, len(st.passages) - gap)
    return gap


def is_grasp_change(previous: AbstractMove, before: Diagram, move: AbstractMove) -> bool:
    """Whether ``move`` (on ``previous.result``) grasps away from where ``previous`` (on ``before``) left the hand."""
    strand, edge = followed(previous, before)
    if move.grasp.strand != strand:
        return True
    return segment_distance(previous.result, strand, edge, move.grasp.edge) > NEAR


def count_grasp_changes(start: Diagram, steps: Sequence[AbstractMove]) -> int:
    """The number of grasp changes along a plan from ``start``."""
    count = 0
    before = start
    for prev, move in zip(steps, steps[1:]):
        count += is_grasp_change(prev, before, move)
        before = prev.result
    return count
