"""The exception tree of knotcore: every error a user can cause is a :class:`KnotcoreError`."""

from __future__ import annotations

__all__ = [
    "KnotcoreError",
    "ParseError",
    "DiagramError",
    "NotRealizableError",
    "MoveError",
    "GeometryError",
]


class KnotcoreError(ValueError):
    """Base class of every error knotcore raises on bad input."""


class ParseError(KnotcoreError):
    """Text that is not a valid code in the notation it was read as (names the position)."""


class DiagramError(KnotcoreError):
    """Passages that do not form a diagram: a crossing passed once, two overs at one crossing, ..."""


class NotRealizableError(KnotcoreError):
    """A code that is a valid word but cannot be drawn in the plane (or its signs contradict planarity)."""


class MoveError(KnotcoreError):
    """A move that does not apply to the diagram it is asked of."""


class GeometryError(KnotcoreError):
    """Curves that cannot be turned into a diagram (degenerate crossings, bad shapes)."""
