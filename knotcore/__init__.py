"""knotcore: the symbolic engine of rope diagrams.

Diagrams of one or more ropes (open or closed strands), their notations, planarity, faces, the seed
paper's primitive moves (a)-(d), invariants, diagrams from 3D curves, and SVG drawings. The names below
are the ones most users need; each module documents the rest.

>>> import knotcore
>>> d = knotcore.parse("U1- O1- O2+ U3+ O4+ U5- U6+ U2+ O3+ U4+ O6+ O5-")
>>> [m.kind.value for m in knotcore.find_moves(d)]
['R1', 'R2', 'END', 'END']
"""

from knotcore.diagram import Diagram, End, Kind, Passage, Sign, Strand
from knotcore.errors import (
    DiagramError,
    GeometryError,
    KnotcoreError,
    MoveError,
    NotRealizableError,
    ParseError,
)
from knotcore.notation import format, parse, to_gauss
from knotcore.planarity import check_planar, is_planar, is_realizable, realize
from knotcore.primitives import Move, MoveKind, Rule, Segment, Turn, Which, apply_move, find_moves

__all__ = [
    "Diagram",
    "End",
    "Kind",
    "Passage",
    "Sign",
    "Strand",
    "KnotcoreError",
    "ParseError",
    "DiagramError",
    "NotRealizableError",
    "MoveError",
    "GeometryError",
    "parse",
    "format",
    "to_gauss",
    "check_planar",
    "is_planar",
    "is_realizable",
    "realize",
    "Move",
    "MoveKind",
    "Rule",
    "Segment",
    "Turn",
    "Which",
    "apply_move",
    "find_moves",
]
