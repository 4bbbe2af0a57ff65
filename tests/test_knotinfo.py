"""Every knot of KnotInfo up to ten crossings (0_1 .. 10_165): Alexander and Jones against the database.

What is exact and what is up to mirror image (checked here for all 250 knots):

- ``pd_notation`` fixes the crossing signs. Read with the PD convention of knot-conventions.md
  (``X[i, j, k, l]``, ``i`` the incoming under arc, counter-clockwise, so the crossing is positive when
  the over strand runs from ``l`` to ``j``), every PD diagram is planar and its Jones polynomial equals
  KnotInfo's ``jones_polynomial`` *exactly*, for all 249 non-trivial knots. So V(t) = (-A^3)^(-w) <K>,
  t = A^(-4), is KnotInfo's convention (its 3_1, drawn with three positive crossings, is t + t^3 - t^4).
- ``gauss_notation`` has no signs; an unsigned Gauss code of a knot fixes the drawing only up to mirror
  image, and :func:`knotcore.planarity.realize` returns one of the two. Its Jones polynomial is KnotInfo's
  V(t) or V(1/t) (in this version the mirror comes out for 87 of the 250 knots). For the amphichiral knots
  (symmetry type "fully amphicheiral" or "negative amphicheiral") V(t) = V(1/t), so it matches exactly.
  We decide which by comparing with the PD diagram of the same knot, which is exact.
- Alexander polynomials agree exactly, from both codes. KnotInfo writes every one with the lowest power
  t^0 and a positive constant term, as knotcore does; this is not Δ(1) = +1: Δ(1) = -1 for 110 of the
  250 knots (4_1 ``1-3*t+ t^2``, 6_1 ``2-5*t+ 2*t^2``), which is checked below.
"""

from __future__ import annotations

import ast
import functools
import re

import pytest
from database_knotinfo import link_list

from knotcore.diagram import Diagram, Passage, Strand
from knotcore.invariants import alexander, jones
from knotcore.planarity import check_planar, realize


@functools.lru_cache(maxsize=1)
def knots() -> dict[str, dict[str, str]]:
    """KnotInfo's rows 0_1 .. 10_165, by name."""
    out = {}
    for row in link_list():
        name = row["name"]
        if name == "Name":  # the header row
            continue
        out[name] = row
        if name == "10_165":
            break
    return out


NAMES = list(knots())


def parse_knotinfo_polynomial(text: str) -> dict[int | str, int]:
    """``'t^(-2)-t^(-1)+ 1-t+ 2*t^2'`` -> {power: coefficient}; half-integer powers stay strings."""
    text = text.replace(" ", "")
    terms, depth, cur = [], 0, ""
    for ch in text:
        if ch in "+-" and depth == 0 and cur:
            terms.append(cur)
            cur = ""
        depth += {"(": 1, ")": -1}.get(ch, 0)
        cur += ch
    if cur:
        terms.append(cur)
    out: dict[int | str, int] = {}
    for term in terms:
        m = re.fullmatch(r"([+-]?)(\d*)\*?(t(?:\^\(?(-?\d+(?:/2)?)\)?)?)?", term)
        assert m and term not in ("+", "-"), f"cannot read the term {term!r} of {text!r}"
        coef = (int(m.group(2)) if m.group(2) else 1) * (-1 if m.group(1) == "-" else 1)
        power: int | str = 0 if not m.group(3) else (m.group(4) or "1")
        if isinstance(power, str) and "/" not in power:
            power = int(power)
        out[power] = out.get(power, 0) + coef
    return {p: c for p, c in out.items() if c}


def as_jones_terms(j: dict) -> dict[int | str, int]:
    """Our ``{"min_power", "coefficients"}`` in the same form as :func:`parse_knotinfo_polynomial`."""
    twice = round(2 * j["min_power"])
    out: dict[int | str, int] = {}
    for i, c in enumerate(j["coefficients"]):
        if c:
            h = twice + 2 * i
            out[h // 2 if h % 2 == 0 else f"{h}/2"] = c
    return out


def mirrored(terms: dict[int | str, int]) -> dict[int | str, int]:
    """t -> 1/t (integer powers only, as for knots)."""
    return {-p: c for p, c in terms.items()}  # type: ignore[operator]


def coefficient_list(terms: dict[int | str, int]) -> list[int]:
    """Integer-power terms as coefficients from the lowest power."""
    lo, hi = min(terms), max(terms)  # type: ignore[type-var]
    return [terms.get(p, 0) for p in range(lo, hi + 1)]  # type: ignore[arg-type]


def diagram_from_pd(pd: list[list[int]]) -> Diagram:
    """A signed closed diagram from a PD code (labels arbitrary, each used twice).

    Each component is traced from an incoming under arc; a component that only passes over (none in
    KnotInfo's knots) is traced from its smallest arc.
    """
    slots: dict[int, list[tuple[int, int]]] = {}
    for n, x in enumerate(pd):
        for pos, arc in enumerate(x):
            slots.setdefault(arc, []).append((n, pos))
    signs: dict[int, int] = {}
    seen: set[int] = set()
    strands = []
    while len(seen) < len(slots):
        start = next(((n, 0) for n, x in enumerate(pd) if x[0] not in seen), None)
        if start is None:
            arc = min(a for a in slots if a not in seen)
            start = slots[arc][0]
        passages = []
        n, pos = start
        while True:
            x = pd[n]
            seen.add(x[pos])
            if pos == 0:
                passages.append(Passage(n + 1, False))
                out_pos = 2
            else:
                assert pos != 2, "entered a crossing along its outgoing under arc"
                passages.append(Passage(n + 1, True))
                out_pos = 4 - pos
                signs[n + 1] = 1 if pos == 3 else -1  # over strand l -> j is positive
            arc = x[out_pos]
            nxt = [s for s in slots[arc] if s != (n, out_pos)] or [(n, out_pos)]
            n, pos = nxt[0]
            if (n, pos) == start:
                break
        strands.append(Strand(tuple(passages), closed=True))
    return Diagram(strands, signs)


@functools.cache
def gauss_diagram(name: str) -> Diagram:
    """The realization of KnotInfo's unsigned Gauss code (the crossingless circle for 0_1)."""
    row = knots()[name]
    if not row["gauss_notation"]:
        return Diagram([Strand((), closed=True)])
    word = ast.literal_eval(row["gauss_notation"])
    return realize(Diagram.from_gauss_words([word], closed=True))


@functools.cache
def pd_diagram(name: str) -> Diagram:
    """KnotInfo's PD diagram, signs included (the crossingless circle for 0_1)."""
    row = knots()[name]
    if not row["pd_notation"]:
        return Diagram([Strand((), closed=True)])
    d = diagram_from_pd(ast.literal_eval(row["pd_notation"]))
    check_planar(d)
    return d


def test_the_range_is_complete():
    assert NAMES[0] == "0_1" and NAMES[-1] == "10_165"
    assert len(NAMES) == 250
    assert sum(1 for n in NAMES if n.startswith("10_")) == 165


def test_named_examples_of_the_conventions():
    expected = {
        "0_1": [1],
        "3_1": [1, -1, 1],
        "4_1": [1, -3, 1],
        "5_2": [2, -3, 2],
        "6_1": [2, -5, 2],
        "8_19": [1, -1, 0, 1, 0, -1, 1],
    }
    for name, coeffs in expected.items():
        assert alexander(gauss_diagram(name)) == coeffs, name
    trefoil = as_jones_terms(jones(pd_diagram("3_1")))
    assert trefoil == {1: 1, 3: 1, 4: -1} == parse_knotinfo_polynomial(knots()["3_1"]["jones_polynomial"])


def test_parse_knotinfo_polynomial():
    assert parse_knotinfo_polynomial("t^(-2)-t^(-1)+ 1-t+ t^2") == {-2: 1, -1: -1, 0: 1, 1: -1, 2: 1}
    assert parse_knotinfo_polynomial("2-5*t+ 2*t^2") == {0: 2, 1: -5, 2: 2}
    assert parse_knotinfo_polynomial("-t^(1/2)-t^(5/2)") == {"1/2": -1, "5/2": -1}
    assert as_jones_terms({"min_power": 0.5, "coefficients": [-1, 0, -1]}) == {"1/2": -1, "5/2": -1}


@pytest.mark.parametrize("name", NAMES)
def test_alexander_from_gauss_and_pd(name):
    row = knots()[name]
    terms = parse_knotinfo_polynomial(row["alexander_polynomial"])
    assert min(terms) == 0 and terms[0] > 0  # KnotInfo's normalisation, the one knotcore uses
    want = coefficient_list(terms)
    assert want == want[::-1] and sum(want) in (1, -1)
    assert alexander(gauss_diagram(name)) == want
    assert alexander(pd_diagram(name)) == want


def test_knotinfo_alexander_is_not_normalised_by_delta_one():
    values = [sum(parse_knotinfo_polynomial(knots()[n]["alexander_polynomial"]).values()) for n in NAMES]
    assert values.count(1) == 140 and values.count(-1) == 110
    assert sum(parse_knotinfo_polynomial(knots()["4_1"]["alexander_polynomial"]).values()) == -1


@pytest.mark.parametrize("name", NAMES)
def test_jones_from_pd_is_exact(name):
    row = knots()[name]
    assert as_jones_terms(jones(pd_diagram(name))) == parse_knotinfo_polynomial(row["jones_polynomial"])


@pytest.mark.parametrize("name", NAMES)
def test_jones_from_gauss_is_exact_up_to_mirror(name):
    row = knots()[name]
    want = parse_knotinfo_polynomial(row["jones_polynomial"])
    got = as_jones_terms(jones(gauss_diagram(name)))
    assert got in (want, mirrored(want))
    if "amphicheiral" in row["symmetry_type"]:
        assert want == mirrored(want), "KnotInfo's Jones polynomial of an amphichiral knot is symmetric"
        assert got == want
    # the other realization, the mirror drawing, gives the other of the two
    other = as_jones_terms(jones(gauss_diagram(name).mirror()))
    assert other == (mirrored(want) if got == want else want)


def test_both_outcomes_of_realize_occur_among_chiral_knots():
    """Realizing unsigned codes really does pick mirror drawings sometimes: PD signs are needed."""
    exact = mirror = 0
    for name in NAMES:
        row = knots()[name]
        want = parse_knotinfo_polynomial(row["jones_polynomial"])
        if want == mirrored(want):
            continue
        got = as_jones_terms(jones(gauss_diagram(name)))
        exact += got == want
        mirror += got == mirrored(want)
    assert exact > 0 and mirror > 0 and exact + mirror > 200
