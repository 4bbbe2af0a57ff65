"""Why 0 crossings may be out of reach: ropes without a free end that are linked or knotted.

Only the end pull (d) can take a rope's end through the tangle; R1-R3 and their inverses are isotopies
that keep the ends where they are. So for ropes with no free end (closed, or both ends out of view):

- the *linking number as drawn* of two strands, half the sum of the signs of their mutual crossings, is
  unchanged by R1 (a self crossing), R2 (two mutual crossings of opposite signs, or two self crossings)
  and R3 (signs kept); only an end pull of one of the two changes it. If two ropes without a free end
  have a non-zero value, no sequence of moves separates them.
- the knot type of a rope's closure is unchanged too (knot-conventions.md, Closures); with the other
  ropes taken away, a rope whose closure has an Alexander polynomial other than 1 cannot be untied.

:func:`drawn_linking_numbers` is :func:`knotcore.invariants.drawn_linking_numbers`, re-exported here.
A zero linking number and a trivial Alexander polynomial prove nothing (the Whitehead link has both);
planners then report the search bound they hit instead.

Examples
--------
>>> from knotcore import parse
>>> d = parse("... O1+ U2+ O3+ ... | ... U1+ O2+ U3+ U4+ O4+ ...")
>>> drawn_linking_numbers(d)
{(0, 1): Fraction(3, 2)}
>>> obstructions(d)
['ropes 1 and 2 have linking number 3/2 and no free end: no sequence of moves can separate them']
"""

from __future__ import annotations

from itertools import combinations

from knotcore.diagram import Diagram, End, Strand
from knotcore.invariants import alexander, drawn_linking_numbers

__all__ = ["has_free_end", "drawn_linking_numbers", "knotted_strands", "obstructions", "crossing_floor"]


def has_free_end(strand: Strand) -> bool:
    """Whether an end pull is possible on this strand (an open strand with at least one free end)."""
    return not strand.closed and End.FREE in (strand.head, strand.tail)


def _alone(d: Diagram, s: int) -> Diagram:
    st = d.strands[s]
    labels = [p.label for p in st.passages]
    own = {c for c in labels if labels.count(c) == 2}
    passages = tuple(p for p in st.passages if p.label in own)
    return Diagram([Strand(passages, st.closed, st.head, st.tail)], {c: d.sign(c) for c in own})


def knotted_strands(d: Diagram) -> dict[int, list[int]]:
    """``{strand: Alexander polynomial}`` for the strands without a free end whose closure, taken alone, is knotted."""
    out = {}
    for s, st in enumerate(d.strands):
        if has_free_end(st) or len(st.passages) < 6:  # a knot needs at least 3 self crossings
            continue
        sub = _alone(d, s)
        if len(sub) < 3:
            continue
        poly = alexander(sub)
        if poly != [1]:
            out[s] = poly
    return out


def _poly_text(coeffs: list[int]) -> str:
    terms = []
    for k, a in enumerate(coeffs):
        if a == 0:
            continue
        power = "" if k == 0 else ("t" if k == 1 else f"t^{k}")
        mag = str(abs(a)) if (abs(a) != 1 or k == 0) else ""
        sign = "-" if a < 0 else "+"
        terms.append((sign, f"{mag}{power}"))
    text = "".join(f" {s} {t}" for s, t in terms).strip()
    return text[2:] if text.startswith("+ ") else "-" + text[2:]


def obstructions(d: Diagram) -> list[str]:
    """Why the signed diagram ``d`` cannot be taken to 0 crossings, one sentence each (empty if nothing is known)."""
    bound = [s for s, st in enumerate(d.strands) if not has_free_end(st)]
    out = []
    if len(bound) >= 2:
        lk = drawn_linking_numbers(d)
        for a, b in combinations(bound, 2):
            if lk[(a, b)] != 0:
                out.append(
                    f"ropes {a + 1} and {b + 1} have linking number {lk[(a, b)]} and no free end: "
                    "no sequence of moves can separate them"
                )
    for s, poly in knotted_strands(d).items():
        out.append(
            f"rope {s + 1} has no free end and is knotted (the Alexander polynomial of its closure is "
            f"{_poly_text(poly)}): no sequence of moves can untie it"
        )
    return out


def crossing_floor(d: Diagram) -> int:
    """A number of crossings every diagram reachable from ``d`` keeps: ``2|lk|`` for each pair of ropes
    without a free end, plus 3 for each such rope that is knotted."""
    bound = [s for s, st in enumerate(d.strands) if not has_free_end(st)]
    lk = drawn_linking_numbers(d) if len(bound) >= 2 else {}
    floor = sum(int(2 * abs(lk[(a, b)])) for a, b in combinations(bound, 2))
    return floor + 3 * len(knotted_strands(d))
