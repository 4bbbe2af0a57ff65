"""Helpers the strategies share: the order moves are listed in, and the reason when 0 is not reached."""

from __future__ import annotations

from collections.abc import Iterable

from knotcore.diagram import Diagram
from knotcore.primitives import Move, MoveKind, find_moves
from moves.obstructions import obstructions

_KIND_ORDER = {MoveKind.R2: 0, MoveKind.R1: 1, MoveKind.END: 2, MoveKind.R3: 3}


def sequence_position(d: Diagram, move: Move) -> tuple:
    """Where a move sits in the seed's sorted crossing list: its earliest passage (strand, index)."""
    if move.kind is MoveKind.END:
        s, side = move.end  # type: ignore[misc]
        return (s, 0 if side == "head" else 1, 0)
    return min(min(d.positions(c)) for c in move.crossings) + (0,)


def seed_order(d: Diagram, moves: Iterable[Move]) -> list[Move]:
    """Moves sorted by the seed's priority (b) R2, (a) R1, (d) END, (c) R3, then by place in the sequence."""
    return sorted(moves, key=lambda m: (_KIND_ORDER[m.kind], sequence_position(d, m)))


def applicable_moves(d: Diagram, kinds: Iterable[MoveKind]) -> list[Move]:
    """``find_moves(d, kinds)``: every move of the requested kinds that knotcore finds on ``d``."""
    return find_moves(d, kinds)


def unreachable_reason(d: Diagram, fallback: str) -> str:
    """The invariant that forbids 0 crossings from ``d`` (all of them, joined), or ``fallback``."""
    found = obstructions(d)
    return "; ".join(found) if found else fallback
