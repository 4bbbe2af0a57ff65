"""knotcore: the symbolic engine of rope diagrams (Gauss codes of one or more ropes, moves, invariants)."""

from knotcore.diagram import Diagram, End, Kind, Passage, Sign, Strand
from knotcore.errors import (
    DiagramError,
    GeometryError,
    KnotcoreError,
    MoveError,
    NotRealizableError,
    ParseError,
)
from knotcore.planarity import check_planar, is_planar, is_realizable, realize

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
    "check_planar",
    "is_planar",
    "is_realizable",
    "realize",
]
