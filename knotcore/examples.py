"""Built-in example diagrams, by name: the demo's default tangle, classic knots, the seed's two-rope case."""

from __future__ import annotations

from knotcore.diagram import Diagram

__all__ = ["EXAMPLES", "example"]

EXAMPLES: dict[str, tuple[str, str]] = {
    "tangle": (
        "U1- O1- O2+ U3+ O4+ U5- U6+ U2+ O3+ U4+ O6+ O5-",
        "one rope with free ends: an open trefoil, a loop at its head and a bigon near its tail",
    ),
    "two-ropes": (
        "... O1+ U2+ O3+ ... | ... U1+ O2+ U3+ U4+ O4+ ...",
        "the seed's two-rope scene: two ropes running out of view, twisted three times, one loop",
    ),
    "trefoil": ("O1+ U2+ O3+ U1+ O2+ U3+", "the open right-handed trefoil (free ends)"),
    "figure-eight": ("( U1+ O2- U3- O1+ U4+ O3- U2- O4+ )", "the closed figure-eight knot 4_1"),
}
"""Name -> (signed Gauss code, one-line description)."""


def example(name: str) -> Diagram:
    """The built-in example ``name`` (one of :data:`EXAMPLES`) as a diagram."""
    from knotcore.errors import KnotcoreError
    from knotcore.notation import parse_gauss

    if name not in EXAMPLES:
        raise KnotcoreError(f"no example named {name!r}; the examples are {', '.join(EXAMPLES)}")
    return parse_gauss(EXAMPLES[name][0])


def trefoil_curve(samples: int = 120) -> list[list[float]]:
    """An open 3D rope tied in a trefoil: the curve (sin t + 2 sin 2t, cos t - 2 cos 2t, -sin 3t), cut open.

    Points are ``[x, y, z]`` in the diagram frame (z toward the viewer), head first; for ``from-curve``.
    """
    import math

    lo = 2 * math.pi / 6 + 0.2  # the middle of a long arc between crossings
    hi = lo + 2 * math.pi - 0.4
    pts = []
    for k in range(samples):
        t = lo + (hi - lo) * k / (samples - 1)
        pts.append([math.sin(t) + 2 * math.sin(2 * t), math.cos(t) - 2 * math.cos(2 * t), -math.sin(3 * t)])
    return pts
