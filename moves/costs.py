"""Costs per primitive move, and the lower bound on the cost of untangling that the optimal planner uses.

Every move has a positive cost; the default is 1 for every kind, so the cost of a plan is its number of
moves. An end pull may be made dearer (it drags the whole rope through the tangle), and so may the
inverse moves, which add crossings.

Examples
--------
>>> Costs.parse("end=2, r3=1.5")
Costs(r1=1.0, r2=1.0, r3=1.5, end=2.0, r1_inverse=1.0, r2_inverse=1.0)
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

from knotcore.diagram import Diagram
from knotcore.primitives import Move, MoveKind
from moves.errors import StrategyError

__all__ = ["Costs", "lower_bound", "class_counts", "creation_bounds"]


@dataclass(frozen=True)
class Costs:
    """The cost of each primitive: (a) ``r1``, (b) ``r2``, (c) ``r3``, (d) ``end``, and the creations
    ``r1_inverse`` (add a loop) and ``r2_inverse`` (push one segment across another). All must be positive."""

    r1: float = 1.0
    r2: float = 1.0
    r3: float = 1.0
    end: float = 1.0
    r1_inverse: float = 1.0
    r2_inverse: float = 1.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < math.inf:
                raise StrategyError(f"the cost of {f.name} must be a positive finite number, got {value!r}")
            object.__setattr__(self, f.name, float(value))

    @classmethod
    def parse(cls, text: str) -> Costs:
        """Read ``"end=2,r3=1.5"``: comma-separated ``name=value`` pairs; names not given cost 1."""
        names = {f.name for f in fields(cls)}
        values: dict[str, float] = {}
        for item in text.split(","):
            if not item.strip():
                continue
            name, sep, value = item.partition("=")
            name = name.strip().lower().replace("-", "_")
            if not sep or name not in names:
                raise StrategyError(f"expected name=value with a name among {', '.join(sorted(names))}; got {item!r}")
            try:
                values[name] = float(value)
            except ValueError:
                raise StrategyError(f"the cost of {name} must be a number, got {value.strip()!r}") from None
        return cls(**values)

    @property
    def is_unit(self) -> bool:
        """Whether every move costs 1 (the cost of a plan is then its length)."""
        return all(v == 1.0 for v in asdict(self).values())

    def of(self, kind: MoveKind, inverse: bool = False) -> float:
        """The cost of one move of this kind."""
        if inverse:
            if kind is MoveKind.R1:
                return self.r1_inverse
            if kind is MoveKind.R2:
                return self.r2_inverse
            return self.r3
        return {MoveKind.R1: self.r1, MoveKind.R2: self.r2, MoveKind.R3: self.r3, MoveKind.END: self.end}[kind]

    def of_move(self, move: Move) -> float:
        """The cost of a knotcore move."""
        return self.of(move.kind, move.inverse)

    def to_json(self) -> dict[str, float]:
        """The costs as a JSON object."""
        return asdict(self)


def _class_bound(p: int, q: int, single: float, r2: float, create: float) -> float:
    # remove p positive and q negative crossings of one class: b R2 moves (one of each sign), singles for the
    # rest, and for b beyond min(p, q) a created crossing of the scarce sign each; linear in b, so the least
    # value is at b in {0, min, max}
    lo, hi = min(p, q), max(p, q)
    return min((p + q) * single, lo * r2 + (hi - lo) * single, hi * r2 + (hi - lo) * create)


def _count_bound(n: int, single: float, r2: float) -> float:
    # n crossings, no move removes more than 2: a removals of one and b of two with a + 2b >= n
    half, odd = divmod(n, 2)
    return min(n * single, half * r2 + odd * single, (half + odd) * r2)


def class_counts(diagram: Diagram) -> dict[tuple[int, int], tuple[int, int]]:
    """``{(a, b): (positive, negative)}``: the crossings of strands ``a <= b`` (``a == b``: self crossings) by sign."""
    strand_of: dict[int, list[int]] = {}
    for s, st in enumerate(diagram.strands):
        for p in st.passages:
            strand_of.setdefault(p.label, []).append(s)
    signs = diagram.signs
    counts: dict[tuple[int, int], list[int]] = {}
    for label, (a, b) in strand_of.items():
        pq = counts.setdefault((a, b) if a <= b else (b, a), [0, 0])
        pq[0 if signs[label] > 0 else 1] += 1
    return {k: (p, q) for k, (p, q) in counts.items()}


class _Relaxed:
    """The counting problem behind :func:`lower_bound` for one set of costs."""

    def __init__(self, costs: Costs) -> None:
        self.single = min(costs.r1, costs.end)
        self.r2 = costs.r2
        self.create = min(costs.r1_inverse, costs.r2_inverse / 2)

    def cls(self, p: int, q: int) -> float:
        return _class_bound(p, q, self.single, self.r2, self.create)

    def total(self, counts: dict[tuple[int, int], tuple[int, int]], n: int) -> float:
        return max(sum(self.cls(p, q) for p, q in counts.values()), _count_bound(n, self.single, self.r2))


def lower_bound(diagram: Diagram, costs: Costs | None = None) -> float:
    """A lower bound on the cost of any plan that takes the signed ``diagram`` to 0 crossings.

    Crossings fall into classes: the self crossings of one strand, or the mutual crossings of one pair of
    strands, each class split by sign (:func:`class_counts`). A move changes one class only: an R2 removes
    one positive and one negative crossing of a class, R1 and the end pull remove one crossing, R3 removes
    none, creations add one (R1) or a pair of opposite signs (R2). With unit costs the bound is the sum over
    classes of ``max(positive, negative)``, at least ``ceil(crossings / 2)``; with other costs it is the exact
    optimum of that relaxed counting problem, taken together with the bound from the crossing count (no
    move removes more than 2). Both are consistent (a move lowers them by at most its cost), so A*
    with this heuristic finds cheapest plans.
    """
    return _Relaxed(costs or Costs()).total(class_counts(diagram), len(diagram))


def creation_bounds(diagram: Diagram, costs: Costs | None = None) -> tuple[float, float]:
    """The least :func:`lower_bound` of any diagram one R1 creation, and one R2 creation, makes from ``diagram``.

    An R1 creation adds one self crossing of either sign, an R2 creation a pair of opposite signs in one
    class (possibly a new one); the planner skips creations that cannot keep a plan under its bound.
    """
    rel = _Relaxed(costs or Costs())
    counts = class_counts(diagram)
    n = len(diagram)
    base = sum(rel.cls(p, q) for p, q in counts.values())
    k = diagram.n_strands
    selfs = [counts.get((s, s), (0, 0)) for s in range(k)]
    pairs = [counts.get((a, b), (0, 0)) for a in range(k) for b in range(a, k)]
    d1 = min(min(rel.cls(p + 1, q), rel.cls(p, q + 1)) - rel.cls(p, q) for p, q in selfs)
    d2 = min(rel.cls(p + 1, q + 1) - rel.cls(p, q) for p, q in pairs)
    return (
        max(base + d1, _count_bound(n + 1, rel.single, rel.r2)),
        max(base + d2, _count_bound(n + 2, rel.single, rel.r2)),
    )
