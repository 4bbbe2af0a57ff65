"""Invariants of diagrams: crossing count, writhe, linking numbers, Alexander, Kauffman bracket, Jones.

Conventions (see also ``knot-conventions.md``):

- Unsigned input is realized first with :func:`knotcore.planarity.realize`. A realization of an unsigned
  code may be the mirror drawing, which negates writhe and linking numbers and turns V(t) into V(1/t);
  the Alexander polynomial does not notice.
- Invariants of knot or link *type* (linking numbers, Alexander, Jones) are those of a closed diagram.
  Open strands are first closed by the chosen closure, ``closure="over"`` (default) or ``"under"``
  (:mod:`knotcore.closure`). The linking number of two open strands is the linking number of their
  closed-up curves, (sum of the signs of their mutual crossings in the closure) / 2: the same half-sum
  on the open drawing is not an integer in general and not invariant under moves.
  :func:`crossing_number`, :func:`writhe` and :func:`kauffman_bracket` describe the diagram as drawn.
- Alexander polynomial: coefficients ``[a0, ..., ad]`` of ``a0 + a1 t + ... + ad t^d``, defined up to
  ±t^k and reported with the lowest power t^0 and ``a0 > 0``, as KnotInfo does: 3_1 ``[1, -1, 1]``, 4_1
  ``[1, -3, 1]``, 5_2 ``[2, -3, 2]``, 8_19 ``[1, -1, 0, 1, 0, -1, 1]``. For a knot the polynomial is
  symmetric and Δ(1) = ±1; note that this is *not* the normalisation Δ(1) = +1 (KnotInfo's 4_1 and 110 of
  its 250 knots up to ten crossings have Δ(1) = -1; multiply by Δ(1) to get the Conway-normalised sign).
  A link of several components gets the one-variable polynomial (every meridian sent to t), normalised
  the same way. A split link gives ``[0]`` (so does any link whose Alexander polynomial vanishes).
- Kauffman bracket: ``<X> = A <A-smoothing> + A^-1 <B-smoothing>``, each loop a factor d = -A^2 - A^-2,
  normalised so that a crossingless circle is 1. An open strand counts as one loop in every state (the
  knotoid bracket), so a crossingless diagram of k strands is d^(k-1).
- Jones polynomial: V(t) = (-A^3)^(-w) <K> with t = A^(-4), w the writhe of the closed diagram; the
  trefoil with three positive crossings is t + t^3 - t^4, as KnotInfo's 3_1 (whose PD code has three
  positive crossings; KnotInfo's PD codes match exactly, see ``tests/test_knotinfo.py``). Returned as
  ``{"min_power": p, "coefficients": [c0, c1, ...]}`` meaning V(t) = c0 t^p + c1 t^(p+1) + ...; ``p`` is
  an ``int`` for knots and for links of an odd number of components, and a half-integer ``float`` (such
  as ``-2.5``, exact in binary) for an even number. :func:`jones_to_string` prints it.

Examples
--------
>>> from knotcore.diagram import Diagram
>>> trefoil = Diagram.from_gauss_words([[1, -2, 3, -1, 2, -3]], closed=True, signs={1: 1, 2: 1, 3: 1})
>>> writhe(trefoil), alexander(trefoil)
(3, [1, -1, 1])
>>> jones_to_string(jones(trefoil))
't + t^3 - t^4'
>>> hopf = Diagram.from_gauss_words([[1, -2], [-1, 2]], closed=True, signs={1: 1, 2: 1})
>>> linking_numbers(hopf), alexander(hopf)
({(0, 1): 1}, [1, -1])
>>> jones_to_string(jones(hopf))
'-t^(1/2) - t^(5/2)'
"""

from __future__ import annotations

from collections.abc import Iterator
from fractions import Fraction
from itertools import combinations
from typing import Any, TypedDict

from knotcore.closure import close
from knotcore.cmap import rotate
from knotcore.diagram import Diagram, Kind
from knotcore.errors import KnotcoreError
from knotcore.planarity import realize
from knotcore.polynomial import Laurent, join_terms

__all__ = [
    "JonesPolynomial",
    "crossing_number",
    "writhe",
    "linking_number",
    "linking_numbers",
    "drawn_linking_numbers",
    "alexander",
    "kauffman_bracket",
    "jones",
    "jones_to_string",
    "invariants",
]

_CLOSURES = ("over", "under")


class JonesPolynomial(TypedDict):
    """V(t) = sum(coefficients[i] * t^(min_power + i)); ``min_power`` is a half-integer float for an
    even number of components, an int otherwise."""

    min_power: int | float
    coefficients: list[int]


# -- simple counts ------------------------------------------------------------------------------------
def crossing_number(d: Diagram) -> int:
    """The number of crossings of this diagram (not the minimal crossing number of its knot type)."""
    return len(d.crossings)


def writhe(d: Diagram) -> int:
    """The sum of the crossing signs of the diagram as drawn (unsigned input is realized first)."""
    return sum(int(v) for v in realize(d).signs.values())


def _closed(d: Diagram, closure: str) -> Diagram:
    if closure not in _CLOSURES:
        raise KnotcoreError(f"closure must be 'over' or 'under', got {closure!r}")
    return close(d, over=closure == "over")


def _check_strand(d: Diagram, s: object) -> int:
    if isinstance(s, bool) or not isinstance(s, int) or not 0 <= s < d.n_strands:
        raise KnotcoreError(f"strand {s!r} is not in the diagram (it has {d.n_strands}, indexed from 0)")
    return s


def _mutual_sums(closed: Diagram) -> dict[tuple[int, int], int]:
    sums = {(a, b): 0 for a, b in combinations(range(closed.n_strands), 2)}
    for c, v in closed.signs.items():
        if closed.kind(c) is Kind.MUTUAL:
            (a, _), (b, _) = closed.positions(c)
            sums[(min(a, b), max(a, b))] += int(v)
    return sums


def drawn_linking_numbers(d: Diagram) -> dict[tuple[int, int], Fraction]:
    """Half the sum of the signs of the mutual crossings of each pair of strands, on the diagram as drawn.

    For two closed strands this is their linking number. With open strands it may be a half-integer;
    it is still unchanged by R1-R3 and changes only when an end of one of the two strands is pulled
    through (END), so a non-zero value for two ropes without free ends means they cannot be separated.
    """
    return {pair: Fraction(total, 2) for pair, total in _mutual_sums(realize(d)).items()}


def linking_number(d: Diagram, a: int, b: int, *, closure: str = "over") -> int:
    """The linking number of strands ``a`` and ``b`` (indices from 0) after closing open strands."""
    a, b = _check_strand(d, a), _check_strand(d, b)
    if a == b:
        raise KnotcoreError(f"a linking number needs two different strands, got {a} twice")
    return linking_numbers(d, closure=closure)[(min(a, b), max(a, b))]


def linking_numbers(d: Diagram, *, closure: str = "over") -> dict[tuple[int, int], int]:
    """``{(a, b): lk}`` for every pair of strands ``a < b``, computed on the chosen closure."""
    sums = _mutual_sums(_closed(d, closure))
    return {pair: total // 2 for pair, total in sums.items()}


# -- Alexander polynomial ------------------------------------------------------------------------------
def alexander(d: Diagram, *, closure: str = "over") -> list[int]:
    """The Alexander polynomial ``[a0, ..., ad]`` of the closed diagram (normalisation: module docstring).

    Computed exactly from the Wirtinger presentation: one row per crossing (``1 - t`` at the over arc,
    ``t`` and ``-1`` at the two under arcs, their order set by the sign), one row and one column
    deleted, the determinant found by sparse elimination modulo primes near 2^61 at the points
    ``t = 2..m+2`` and rebuilt by interpolation and the Chinese remainder theorem. Its coefficients are
    bounded by Hadamard's bound on the unit circle (at most 6^(m/2)), and enough primes are used for
    twice that bound, so the result is exact.
    """
    closed = _closed(d, closure)
    n_comp = closed.n_strands
    det = _alexander_determinant(closed)
    if det is None or not any(det):
        return [0]
    while det[-1] == 0:
        det.pop()
    start = next(i for i, c in enumerate(det) if c)
    det = det[start:]
    if n_comp == 1 and sum(det) not in (1, -1):  # pragma: no cover - Δ(1) = ±1 for every knot
        raise ArithmeticError(f"internal error: Δ(1) = {sum(det)} for a knot")
    return det if det[0] > 0 else [-c for c in det]


def _wirtinger_rows(closed: Diagram) -> tuple[list[dict[int, tuple[int, int]]], int] | None:
    """Rows ``{arc: (c0, c1)}`` (entry c0 + c1 t) per crossing and the number of arcs; None if split."""
    over_arc: dict[int, int] = {}
    in_arc: dict[int, int] = {}
    out_arc: dict[int, int] = {}
    n_arcs = 0
    for st in closed.strands:
        ps = st.passages
        unders = [i for i, p in enumerate(ps) if not p.over]
        if not unders:
            return None  # a component passing over everything (or crossing nothing) lifts off: split
        k0 = unders[0]
        first = cur = n_arcs
        n_arcs += 1
        m = len(ps)
        for step in range(1, m + 1):
            p = ps[(k0 + step) % m]
            if p.over:
                over_arc[p.label] = cur
                continue
            in_arc[p.label] = cur
            if step == m:
                out_arc[p.label] = first
            else:
                cur = n_arcs
                n_arcs += 1
                out_arc[p.label] = cur
    rows = []
    for c in closed.crossings:
        row: dict[int, list[int]] = {}

        def put(arc: int, c0: int, c1: int, row: dict[int, list[int]] = row) -> None:
            entry = row.setdefault(arc, [0, 0])
            entry[0] += c0
            entry[1] += c1

        put(over_arc[c], 1, -1)
        if closed.sign(c) > 0:
            put(in_arc[c], -1, 0)
            put(out_arc[c], 0, 1)
        else:
            put(in_arc[c], 0, 1)
            put(out_arc[c], -1, 0)
        rows.append({a: (e[0], e[1]) for a, e in row.items() if e != [0, 0]})
    return rows, n_arcs


def _alexander_determinant(closed: Diagram) -> list[int] | None:
    """Coefficients (from t^0) of a Wirtinger minor, or None when the link is visibly split."""
    if len(closed.components()) > 1:
        return None
    if not closed.crossings:
        return [1]  # one crossingless circle: the unknot
    wirt = _wirtinger_rows(closed)
    if wirt is None:
        return None
    rows, n_arcs = wirt
    if n_arcs != len(rows):  # pragma: no cover - a connected diagram with every strand passing under
        raise ArithmeticError("internal error: the Wirtinger matrix is not square")
    m = len(rows) - 1
    if m <= 0:
        return [1]
    # delete row 0 and column (arc) 0, renumber arcs 1..m as 0..m-1
    matrix = [{a - 1: e for a, e in row.items() if a != 0} for row in rows[1:]]
    # |a_k| <= max over |t| = 1 of |det| <= prod of the rows' 2-norms there (Hadamard), and on |t| = 1
    # an entry c0 + c1 t has modulus <= |c0| + |c1|: so a_k^2 <= bound_sq.
    bound_sq = 1
    for row in matrix:
        bound_sq *= sum((abs(c0) + abs(c1)) ** 2 for c0, c1 in row.values())
    if bound_sq == 0:
        return None
    schedule = _EliminationSchedule(matrix, next(_primes()))
    residues: list[tuple[int, list[int]]] = []
    modulus = 1
    for p in _primes():
        if modulus * modulus > 4 * bound_sq:  # modulus > 2 max |a_k|: symmetric residues are exact
            break
        # t = 0 and t = 1 zero many entries (t = 1 all the 1 - t), which would defeat the plan
        values = [schedule.det_mod(t, p) for t in range(2, m + 3)]
        residues.append((p, _interpolate(values, p, 2)))
        modulus *= p
    return _crt_symmetric(residues, m + 1)


class _EliminationSchedule:
    """Sparse Gaussian elimination planned once and replayed for every (t, p).

    The plan runs the elimination numerically at one fixed point modulo one prime and picks each pivot
    by the Markowitz rule among the entries that are non-zero there, so that entries which cancel
    identically are never chosen. It records every update of the structural pattern (fill-in included),
    so a replay is exact at any point; a replay that meets a zero pivot falls back to
    :func:`_det_mod_dynamic`, and so does every replay when the plan itself finds no pivot.
    """

    _PLAN_T = 0x5DEECE66D

    def __init__(self, matrix: list[dict[int, tuple[int, int]]], p: int) -> None:
        self.matrix = matrix
        m = len(matrix)
        t0 = self._PLAN_T % p
        slot: dict[tuple[int, int], int] = {}
        init: list[tuple[int, int]] = []
        rows_pat: list[set[int]] = [set() for _ in range(m)]
        cols_pat: list[set[int]] = [set() for _ in range(m)]
        for i, row in enumerate(matrix):
            for j, entry in row.items():
                slot[(i, j)] = len(init)
                init.append(entry)
                rows_pat[i].add(j)
                cols_pat[j].add(i)
        vals = [(c0 + c1 * t0) % p for c0, c1 in init]
        steps: list[tuple[int, list[tuple[int, list[tuple[int, int]]]]]] = []
        perm = [0] * m
        active_cols = set(range(m))
        self.planned = True
        for _ in range(m):
            best: tuple[int, int, int] | None = None
            for j in active_cols:
                cj = len(cols_pat[j]) - 1
                for i in cols_pat[j]:
                    if not vals[slot[(i, j)]]:
                        continue
                    cost = (len(rows_pat[i]) - 1) * cj
                    if best is None or cost < best[0]:
                        best = (cost, i, j)
                if best is not None and best[0] == 0:
                    break
            if best is None:
                self.planned = False
                break
            _, r, c = best
            perm[r] = c
            pivot_row = [j for j in rows_pat[r] if j != c]
            inv = pow(vals[slot[(r, c)]], -1, p)
            targets = []
            for i in cols_pat[c]:
                if i == r:
                    continue
                ops = []
                for j in pivot_row:
                    key = (i, j)
                    if key not in slot:
                        slot[key] = len(vals)
                        vals.append(0)
                        rows_pat[i].add(j)
                        cols_pat[j].add(i)
                    ops.append((slot[key], slot[(r, j)]))
                a_slot = slot[(i, c)]
                f = vals[a_slot] * inv % p
                for dst, src in ops:
                    vals[dst] = (vals[dst] - f * vals[src]) % p
                targets.append((a_slot, ops))
                rows_pat[i].discard(c)
            for j in rows_pat[r]:
                cols_pat[j].discard(r)
            cols_pat[c] = set()
            rows_pat[r] = set()
            active_cols.discard(c)
            steps.append((slot[(r, c)], targets))
        self.init = init
        self.n_slots = len(vals)
        self.steps = steps
        self.sign = _permutation_sign(perm)

    def det_mod(self, t: int, p: int) -> int:
        """The determinant at ``t`` modulo the prime ``p``."""
        if not self.planned:
            return _det_mod_dynamic(self.matrix, t, p)
        vals = [(c0 + c1 * t) % p for c0, c1 in self.init]
        vals.extend([0] * (self.n_slots - len(vals)))
        det = self.sign % p
        for piv, targets in self.steps:
            pv = vals[piv]
            if pv == 0:
                return _det_mod_dynamic(self.matrix, t, p)
            det = det * pv % p
            inv = pow(pv, -1, p)
            for a_slot, ops in targets:
                a = vals[a_slot]
                if a:
                    f = a * inv % p
                    for dst, src in ops:
                        vals[dst] = (vals[dst] - f * vals[src]) % p
        return det


def _det_mod_dynamic(matrix: list[dict[int, tuple[int, int]]], t: int, p: int) -> int:
    """Determinant modulo ``p`` at ``t`` with a fresh choice of non-zero pivots (for unlucky points)."""
    m = len(matrix)
    rows = []
    for row in matrix:
        vals = {j: (c0 + c1 * t) % p for j, (c0, c1) in row.items()}
        rows.append({j: v for j, v in vals.items() if v})
    perm = [0] * m
    det = 1
    alive = list(range(m))
    for _ in range(m):
        best = None
        for i in alive:
            if rows[i] and (best is None or len(rows[i]) < len(rows[best])):
                best = i
        if best is None:
            return 0
        r = best
        c = min(rows[r])
        pv = rows[r][c]
        perm[r] = c
        det = det * pv % p
        inv = pow(pv, -1, p)
        alive.remove(r)
        pivot = rows[r]
        for i in alive:
            a = rows[i].get(c)
            if a:
                f = a * inv % p
                row = rows[i]
                for j, v in pivot.items():
                    nv = (row.get(j, 0) - f * v) % p
                    if nv:
                        row[j] = nv
                    else:
                        row.pop(j, None)
    return det * _permutation_sign(perm) % p


def _permutation_sign(perm: list[int]) -> int:
    seen = [False] * len(perm)
    sign = 1
    for i in range(len(perm)):
        if seen[i]:
            continue
        j = i
        length = 0
        while not seen[j]:
            seen[j] = True
            j = perm[j]
            length += 1
        if length % 2 == 0:
            sign = -sign
    return sign


def _interpolate(values: list[int], p: int, start: int) -> list[int]:
    """Coefficients mod ``p`` of the polynomial of degree < len(values) through (start + i, values[i])."""
    n = len(values)
    inv = [0] + [pow(k, -1, p) for k in range(1, n)]
    coef = list(values)
    for j in range(1, n):
        ij = inv[j]
        for i in range(n - 1, j - 1, -1):
            coef[i] = (coef[i] - coef[i - 1]) * ij % p
    poly = [coef[n - 1]]
    for k in range(n - 2, -1, -1):
        # poly = poly * (t - x_k) + coef[k]
        x = start + k
        new = [0] * (len(poly) + 1)
        for i, c in enumerate(poly):
            new[i + 1] = (new[i + 1] + c) % p
            new[i] = (new[i] - x * c) % p
        new[0] = (new[0] + coef[k]) % p
        poly = new
    return poly + [0] * (n - len(poly))


def _crt_symmetric(residues: list[tuple[int, list[int]]], length: int) -> list[int]:
    out = []
    for k in range(length):
        x, mod = 0, 1
        for p, coeffs in residues:
            r = coeffs[k] if k < len(coeffs) else 0
            # x ≡ current mod `mod`, and ≡ r mod p
            h = (r - x) * pow(mod, -1, p) % p
            x += mod * h
            mod *= p
        out.append(x - mod if x > mod // 2 else x)
    return out


_PRIME_CACHE: list[int] = []


def _is_prime(n: int) -> bool:
    """Deterministic Miller-Rabin, exact for n < 3.3e24 (bases: the primes up to 41)."""
    if n < 2:
        return False
    small = (2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41)
    for q in small:
        if n % q == 0:
            return n == q
    dd, s = n - 1, 0
    while dd % 2 == 0:
        dd //= 2
        s += 1
    for a in small:
        x = pow(a, dd, n)
        if x in (1, n - 1):
            continue
        for _ in range(s - 1):
            x = x * x % n
            if x == n - 1:
                break
        else:
            return False
    return True


def _primes() -> Iterator[int]:
    """Primes below 2^61, largest first, found lazily and cached."""
    yield from _PRIME_CACHE
    n = _PRIME_CACHE[-1] - 2 if _PRIME_CACHE else (1 << 61) - 1
    while True:
        if _is_prime(n):
            _PRIME_CACHE.append(n)
            yield n
        n -= 2


# -- Kauffman bracket and Jones -----------------------------------------------------------------------
_D = Laurent((-1, 0, 0, 0, -1), low=-2)  # d = -A^2 - A^-2


def kauffman_bracket(d: Diagram) -> Laurent:
    """The Kauffman bracket ``<d>`` in A of the diagram as drawn (open strands: the knotoid bracket).

    Crossings are contracted one at a time, in an order that keeps the boundary small, keeping a table
    from planar matchings of the boundary edges (Temperley-Lieb states) to polynomials in A; the cost
    grows with the largest boundary, not with 2^n.
    """
    diagram = realize(d)
    extra = sum(1 for st in diagram.strands if not st.closed) + sum(
        1 for st in diagram.strands if st.closed and not st.passages
    )
    n = len(diagram.crossings)
    if n == 0:
        return _D ** (extra - 1)
    total, offset = _bracket_sum(diagram)
    if extra >= 1:
        return total.shift(-offset) * _D ** (extra - 1)
    return total.shift(-offset).exact_divide(_D)


def _contraction_order(diagram: Diagram) -> list[int]:
    """Crossings in a greedy order: each next one adds the fewest boundary edges (BFS order on ties)."""
    twin = diagram.links.twin
    crossings = list(diagram.crossings)
    nbrs: dict[int, list[int]] = {}
    for c in crossings:
        nbrs[c] = [twin[4 * c + r] >> 2 if twin[4 * c + r] >= 0 else -1 for r in range(4)]
    done: set[int] = set()
    seen_at: dict[int, int] = {}
    order: list[int] = []
    clock = 0
    while len(order) < len(crossings):
        best = None
        candidates = [c for c in seen_at if c not in done] or [next(c for c in crossings if c not in done)]
        for c in candidates:
            old = sum(1 for x in nbrs[c] if x in done)
            loops = sum(1 for x in nbrs[c] if x == c)
            new = 4 - old - loops
            key = (new - old, seen_at.get(c, clock), c)
            if best is None or key < best[0]:
                best = (key, c)
        assert best is not None
        c = best[1]
        done.add(c)
        order.append(c)
        for x in nbrs[c]:
            if x >= 0 and x not in done and x not in seen_at:
                clock += 1
                seen_at[x] = clock
    return order


def _bracket_sum(diagram: Diagram) -> tuple[Laurent, int]:
    """(P, G) with sum over states of A^(#A - #B) d^(closed loops) equal to A^(-G) P(A).

    Values are polynomials packed into Python integers, P(2^b) with balanced base-2^b digits. Per
    crossing the A-smoothing multiplies by A^2 and the B-smoothing by 1, and k new loops by
    (-(A^4 + 1))^k A^(2(2 - k)); each crossing also contributes A^-5 to the common factor A^(-G).
    """
    twin = diagram.links.twin
    signs = diagram.signs
    n = len(diagram.crossings)
    b = 2 * n + diagram.n_strands + 2  # |coefficients| <= 2^n * 2^(loops) < 2^(b-1)
    two_b, four_b, six_b, eight_b = 2 * b, 4 * b, 6 * b, 8 * b
    states: dict[tuple[tuple[int, int], ...], int] = {(): 1}
    processed: set[int] = set()
    smooth_a = (3, 2, 1, 0)  # darts in ccw order from over-out: A joins (1,2) and (3,0)
    smooth_b = (1, 0, 3, 2)  # B joins (0,1) and (2,3)
    for c in _contraction_order(diagram):
        sign = signs[c]
        darts = [4 * c + 1]
        for _ in range(3):
            darts.append(rotate(darts[-1], sign))
        glue: list[tuple[str, int]] = []
        dart_of_old: dict[int, int] = {}
        for i, x in enumerate(darts):
            t = twin[x]
            edge = min(x, t)
            if t >= 0 and t >> 2 == c:
                glue.append(("loop", darts.index(t)))
            elif t >= 0 and t >> 2 in processed:
                glue.append(("old", edge))
                dart_of_old[edge] = i
            else:
                glue.append(("new", edge))
        processed.add(c)
        new_states: dict[tuple[tuple[int, int], ...], int] = {}
        for key, value in states.items():
            partner: dict[int, int] = {}
            for p, q in key:
                partner[p] = q
                partner[q] = p
            kept = [pq for pq in key if pq[0] not in dart_of_old and pq[1] not in dart_of_old]
            for sm, base in ((smooth_a, value << two_b), (smooth_b, value)):
                pairs, loops = _join(partner, glue, dart_of_old, sm)
                if loops == 0:
                    v = base << four_b
                elif loops == 1:
                    v = -((base << six_b) + (base << two_b))
                else:
                    v = (base << eight_b) + (base << (four_b + 1)) + base
                new_key = tuple(sorted(kept + pairs))
                new_states[new_key] = new_states.get(new_key, 0) + v
        states = {k: v for k, v in new_states.items() if v}
    total = sum(states.values())
    return _unpack(total, b), 5 * n


def _join(
    partner: dict[int, int],
    glue: list[tuple[str, int]],
    dart_of_old: dict[int, int],
    sm: tuple[int, int, int, int],
) -> tuple[list[tuple[int, int]], int]:
    """Glue one smoothed crossing to a matching: the new boundary pairs and the number of closed loops."""
    visited = [False, False, False, False]

    def walk(i: int) -> int | None:
        while not visited[i]:
            visited[i] = True
            j = sm[i]
            visited[j] = True
            kind, v = glue[j]
            if kind == "new":
                return v
            if kind == "loop":
                i = v
                continue
            q = partner[v]
            k = dart_of_old.get(q)
            if k is None:
                return q
            i = k
        return None

    pairs = []
    for i in range(4):
        kind, v = glue[i]
        if kind == "new" and not visited[i]:
            end = walk(i)
            assert end is not None
            pairs.append((v, end) if v < end else (end, v))
    for e, i in dart_of_old.items():
        q = partner[e]
        if q not in dart_of_old and not visited[i]:
            end = walk(i)
            assert end is not None
            pairs.append((q, end) if q < end else (end, q))
    loops = 0
    for i in range(4):
        if not visited[i]:
            walk(i)
            loops += 1
    return pairs, loops


def _unpack(value: int, b: int) -> Laurent:
    """The polynomial P with P(2^b) == value, reading balanced base-2^b digits."""
    coeffs = []
    base = 1 << b
    half = base >> 1
    mask = base - 1
    while value:
        r = value & mask
        if r >= half:
            r -= base
        coeffs.append(r)
        value = (value - r) >> b
    return Laurent(coeffs)


def _jones_halves(d: Diagram, closure: str) -> Laurent:
    """V as a Laurent polynomial in s = t^(1/2)."""
    closed = _closed(d, closure)
    w = sum(int(v) for v in closed.signs.values())
    bracket = kauffman_bracket(closed)
    f = bracket.shift(-3 * w) * (-1 if w % 2 else 1)  # (-A^3)^(-w) <K>, a polynomial in A
    terms = {}
    for e, c in f.terms().items():
        if e % 2:  # pragma: no cover - exponents of (-A^3)^(-w)<K> are even for any link
            raise ArithmeticError(f"internal error: odd power A^{e} in the normalised bracket")
        terms[-e // 2] = c  # A^e = t^(-e/4) = s^(-e/2)
    return Laurent.from_terms(terms)


def jones(d: Diagram, *, closure: str = "over") -> JonesPolynomial:
    """The Jones polynomial ``{"min_power": p, "coefficients": [...]}`` of the closed diagram.

    V(t) = sum(c_i t^(p + i)); ``p`` is a half-integer float for an even number of components.
    """
    return _jones_json(_jones_halves(d, closure))


def _jones_json(v: Laurent) -> JonesPolynomial:
    if v.is_zero():  # pragma: no cover - V(1) = (-2)^(components - 1) is never 0
        return {"min_power": 0, "coefficients": [0]}
    lo = v.low
    coeffs = [v[e] for e in range(lo, v.high + 1, 2)]
    if any(v[e] for e in range(lo + 1, v.high + 1, 2)):  # pragma: no cover - all powers share a parity
        raise ArithmeticError("internal error: Jones polynomial with powers of t of both parities")
    return {"min_power": lo // 2 if lo % 2 == 0 else lo / 2, "coefficients": coeffs}


def jones_to_string(j: JonesPolynomial) -> str:
    """Print a Jones polynomial given as ``{"min_power": p, "coefficients": [...]}``: ``'t^(-2) - t^(-1) + 1'``."""
    twice = round(2 * j["min_power"])
    if twice != 2 * j["min_power"]:
        raise KnotcoreError(f"min_power must be an integer or a half-integer, got {j['min_power']!r}")
    parts: list[tuple[str, int]] = []
    for i, c in enumerate(j["coefficients"]):
        if c == 0:
            continue
        h = twice + 2 * i
        if h == 0:
            mono = ""
        elif h % 2:
            mono = f"t^({h}/2)"
        elif h == 2:
            mono = "t"
        elif h < 0:
            mono = f"t^({h // 2})"
        else:
            mono = f"t^{h // 2}"
        parts.append((mono, c))
    return join_terms(parts)


# -- everything at once -------------------------------------------------------------------------------
def _type_invariants(d: Diagram, closure: str) -> dict[str, Any]:
    closed = _closed(d, closure)
    lk = {pair: total // 2 for pair, total in _mutual_sums(closed).items()}
    return {
        "linking": [{"strands": [a, b], "value": v} for (a, b), v in sorted(lk.items())],
        "alexander": alexander(closed),
        "jones": jones(closed),
    }


def invariants(d: Diagram, *, closure: str = "over") -> dict[str, Any]:
    """All invariants as a JSON-friendly dict.

    Keys: ``crossings`` and ``writhe`` (of the diagram as drawn), ``drawn_linking`` (as
    :func:`drawn_linking_numbers`, values as numbers: 1.5 for 3/2), ``closure`` (the one used), and
    ``linking``, ``alexander``, ``jones`` of the closure. When some strand is open, the same three for
    the other closure are added under ``under_closure`` (or ``over_closure`` when ``closure="under"``).
    """
    if closure not in _CLOSURES:
        raise KnotcoreError(f"closure must be 'over' or 'under', got {closure!r}")
    signed = realize(d)
    out: dict[str, Any] = {"crossings": crossing_number(signed), "writhe": writhe(signed)}
    out["drawn_linking"] = [
        {"strands": [a, b], "value": int(v) if v.denominator == 1 else float(v)}
        for (a, b), v in sorted(drawn_linking_numbers(signed).items())
    ]
    out["closure"] = closure
    out.update(_type_invariants(signed, closure))
    if any(not st.closed for st in signed.strands):
        other = "under" if closure == "over" else "over"
        out[f"{other}_closure"] = _type_invariants(signed, other)
    return out
