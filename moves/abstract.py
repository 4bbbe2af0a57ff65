"""Abstract moves: which primitive, where, how to grasp it, and the diagram it should produce. No pixels.

An :class:`AbstractMove` is what the planners hand to the robot layer. It is made from a knotcore
:class:`~knotcore.primitives.Move` (:meth:`AbstractMove.from_move`) and can find that move again on the
diagram it acts on (:meth:`AbstractMove.to_move`), which is how plans are checked.

Indices follow knotcore: strands and edges count from 0; edge ``i`` of a strand ends at its passage ``i``
(edge 0 of an open strand starts at its head). Text for people counts ropes from 1.

Examples
--------
>>> from knotcore import parse, find_moves
>>> d = parse("U1- O1- O2+ U3+ O4+ U5- U6+ U2+ O3+ U4+ O6+ O5-")
>>> m = AbstractMove.from_move(find_moves(d)[1])
>>> m.kind.value, m.crossings, m.grasp
('R2', (5, 6), Segment(strand=0, edge=11, second))
>>> m.describe()
'R2 on crossings 5,6: grasp rope 1 segment 11 (second)'
"""

from __future__ import annotations

from dataclasses import dataclass, field

from knotcore.diagram import Diagram
from knotcore.errors import KnotcoreError
from knotcore.notation import to_gauss
from knotcore.primitives import Move, MoveKind, Rule, Segment, Turn, find_moves, r1_creation, r2_creation
from moves.errors import PlanError

__all__ = ["AbstractMove"]

_CHANGE = {MoveKind.R1: -1, MoveKind.R2: -2, MoveKind.R3: 0, MoveKind.END: -1}


@dataclass(frozen=True)
class AbstractMove:
    """One primitive move of a plan.

    Attributes
    ----------
    kind
        (a) ``R1`` loop, (b) ``R2`` bigon, (c) ``R3`` triangle, (d) ``END`` pull.
    inverse
        True for a creation: an R1 loop or an R2 bigon is made instead of removed.
    crossings
        The crossings the move acts on, by their labels in the diagram before it; for a creation the
        labels of the new crossings in :attr:`result`.
    strands
        The strands (ropes) the move touches.
    grasp
        The segment to grasp: the loop (R1), the upper edge of the bigon with the seed's first/second
        segment (R2), the upper edge of the triangle (R3), the segment beyond the crossing on the end's
        strand (END), the segment to push (creations).
    result
        The diagram the move should produce.
    end
        For END: ``(strand, "head" | "tail")``, the end that is pulled.
    turn
        For R1: the sense in which the grasped loop is turned (seen from the camera).
    target
        For an R2 creation: the segment the grasped one is pushed across.
    over
        For a creation: whether the grasped segment ends up over (R2) or the loop's first passage is over (R1).
    rule
        What found the move: faces of a signed diagram, or the seed's sequence rules on an unsigned one.
    darts
        Knotcore's darts of the face, end or edges the move acts on; they let :meth:`to_move` find the move again.
    """

    kind: MoveKind
    inverse: bool
    crossings: tuple[int, ...]
    strands: tuple[int, ...]
    grasp: Segment
    result: Diagram = field(repr=False)
    end: tuple[int, str] | None = None
    turn: Turn | None = None
    target: Segment | None = None
    over: bool | None = None
    rule: Rule = Rule.FACE
    darts: tuple[int, ...] = ()

    @classmethod
    def from_move(cls, move: Move) -> AbstractMove:
        """The abstract move of a knotcore move (its result is computed here if it was not yet)."""
        result = move.result
        target = None
        over = None
        crossings = tuple(move.crossings)
        if move.inverse:
            (over,) = move.params
            old = set(move.source.crossings)
            crossings = tuple(c for c in result.crossings if c not in old)
            if move.kind is MoveKind.R2:
                target = _segment_of(move.source, move.darts[1])
        return cls(
            kind=move.kind,
            inverse=move.inverse,
            crossings=crossings,
            strands=tuple(move.strands),
            grasp=move.grasp,
            result=result,
            end=move.end,
            turn=move.turn,
            target=target,
            over=over,
            rule=move.rule,
            darts=tuple(move.darts),
        )

    @property
    def crossing_change(self) -> int:
        """How the move changes the number of crossings: -1 (R1, END), -2 (R2), 0 (R3), +1/+2 (creations)."""
        return -_CHANGE[self.kind] if self.inverse else _CHANGE[self.kind]

    def to_move(self, source: Diagram) -> Move:
        """The knotcore move this describes, found on ``source`` (the diagram before the move).

        Raises :class:`~moves.errors.PlanError` when ``source`` has no such move.
        """
        try:
            if self.inverse and self.kind is MoveKind.R1:
                return r1_creation(source, self.darts[0], over_first=bool(self.over))
            if self.inverse and self.kind is MoveKind.R2:
                return r2_creation(source, self.darts[0], self.darts[1], first_over=bool(self.over))
            wanted = frozenset(self.darts)
            for m in find_moves(source, [self.kind]):
                if m.inverse or m.rule is not self.rule:
                    continue
                if self.rule is Rule.FACE and frozenset(m.darts) == wanted:
                    return m
                if self.rule is Rule.SEQUENCE and set(m.crossings) == set(self.crossings) and m.grasp == self.grasp:
                    return m
        except (KnotcoreError, IndexError) as e:
            raise PlanError(f"{self.describe()} is not a move of {to_gauss(source)}: {e}") from e
        raise PlanError(f"{self.describe()} is not a move of {to_gauss(source)}")

    def describe(self) -> str:
        """One line for people: the kind, the crossings, where to grasp, the turn or the end."""
        name = self.kind.value + (" inverse" if self.inverse else "")
        where = ",".join(str(c) for c in self.crossings) or "-"
        plural = "s" if len(self.crossings) != 1 else ""
        verb = f"making crossing{plural}" if self.inverse else f"on crossing{plural}"
        g = self.grasp
        grasp = f"grasp rope {g.strand + 1} segment {g.edge}" + (f" ({g.which.value})" if g.which else "")
        parts = [f"{name} {verb} {where}: {grasp}"]
        if self.end is not None:
            parts.append(f"pull the {self.end[1]} of rope {self.end[0] + 1}")
        if self.turn is not None:
            parts.append(f"turn {self.turn.value}")
        if self.target is not None:
            side = "over" if self.over else "under"
            parts.append(f"push it {side} rope {self.target.strand + 1} segment {self.target.edge}")
        elif self.inverse and self.kind is MoveKind.R1:
            parts.append(f"loop first passage {'over' if self.over else 'under'}")
        return ", ".join(parts)

    def to_json(self) -> dict:
        """A JSON-friendly description; ``result`` is the Gauss code of the produced diagram."""
        return {
            "kind": self.kind.value,
            "inverse": self.inverse,
            "crossings": list(self.crossings),
            "strands": list(self.strands),
            "grasp": self.grasp.to_json(),
            "turn": self.turn.value if self.turn is not None else None,
            "end": {"strand": self.end[0], "side": self.end[1]} if self.end is not None else None,
            "target": self.target.to_json() if self.target is not None else None,
            "over": self.over,
            "rule": self.rule.value,
            "darts": list(self.darts),
            "crossing_change": self.crossing_change,
            "result": to_gauss(self.result),
        }


def _segment_of(d: Diagram, dart: int) -> Segment:
    s, e = d.links.strand_of_darts()[dart]
    return Segment(s, e)
