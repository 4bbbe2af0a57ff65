"""The exception tree of ``moves``: every error it raises on bad input or a broken plan is a :class:`MovesError`."""

from __future__ import annotations

__all__ = ["MovesError", "PlanError", "StrategyError"]


class MovesError(ValueError):
    """Base class of the errors ``moves`` raises."""


class PlanError(MovesError):
    """A plan that does not check: a step that is not a move of the diagram before it, or that predicts
    another diagram than the move produces (the message names the step)."""


class StrategyError(MovesError):
    """A request a planner cannot take: an unknown strategy name, a bad cost, a bad search bound."""
