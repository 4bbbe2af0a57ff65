"""A small exact Laurent polynomial type in one variable with integer coefficients.

:class:`Laurent` is immutable and hashable. ``Laurent((c0, c1, ...), low=k)`` is
``c0 x^k + c1 x^(k+1) + ...``; leading and trailing zeros are stripped on construction, and the zero
polynomial has ``low == 0`` and no coefficients.

Examples
--------
>>> p = Laurent((1, -1, 1))
>>> q = Laurent.monomial(1, -1)
>>> str(p * q)
'x^(-1) - 1 + x'
>>> (p * q).low, (p * q).high
(-1, 1)
>>> p.substitute(-1) == Laurent((1, -1, 1), low=-2)
True
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

__all__ = ["Laurent"]


class Laurent:
    """An exact Laurent polynomial ``sum(c_i x^(low + i))`` with integer coefficients."""

    __slots__ = ("_low", "_coeffs")

    def __init__(self, coefficients: Iterable[int] = (), low: int = 0) -> None:
        coeffs = list(coefficients)
        for c in coeffs:
            if isinstance(c, bool) or not isinstance(c, int):
                raise TypeError(f"Laurent coefficients must be integers, got {c!r}")
        start = 0
        while start < len(coeffs) and coeffs[start] == 0:
            start += 1
        end = len(coeffs)
        while end > start and coeffs[end - 1] == 0:
            end -= 1
        self._coeffs: tuple[int, ...] = tuple(coeffs[start:end])
        self._low: int = low + start if self._coeffs else 0

    # -- construction -------------------------------------------------------------------------------
    @classmethod
    def monomial(cls, coefficient: int, power: int) -> Laurent:
        """``coefficient * x^power``."""
        return cls((coefficient,), power)

    @classmethod
    def from_terms(cls, terms: Mapping[int, int]) -> Laurent:
        """From a mapping power -> coefficient."""
        if not terms:
            return cls()
        lo, hi = min(terms), max(terms)
        coeffs = [0] * (hi - lo + 1)
        for e, c in terms.items():
            coeffs[e - lo] += c
        return cls(coeffs, lo)

    # -- access -------------------------------------------------------------------------------------
    @property
    def low(self) -> int:
        """The lowest power with a non-zero coefficient (0 for the zero polynomial)."""
        return self._low

    @property
    def high(self) -> int:
        """The highest power with a non-zero coefficient (``low - 1`` for the zero polynomial)."""
        return self._low + len(self._coeffs) - 1

    @property
    def coefficients(self) -> tuple[int, ...]:
        """Coefficients from ``x^low`` to ``x^high``, with no zeros at either end."""
        return self._coeffs

    def is_zero(self) -> bool:
        """Whether this is the zero polynomial."""
        return not self._coeffs

    def terms(self) -> dict[int, int]:
        """The non-zero terms as power -> coefficient."""
        return {self._low + i: c for i, c in enumerate(self._coeffs) if c}

    def __getitem__(self, power: int) -> int:
        i = power - self._low
        return self._coeffs[i] if 0 <= i < len(self._coeffs) else 0

    def value_at_one(self) -> int:
        """The value at ``x = 1`` (the sum of the coefficients)."""
        return sum(self._coeffs)

    # -- arithmetic ---------------------------------------------------------------------------------
    def __add__(self, other: Laurent | int) -> Laurent:
        other = _lift(other)
        if other is NotImplemented:
            return NotImplemented
        if not self._coeffs:
            return other
        if not other._coeffs:
            return self
        lo = min(self._low, other._low)
        hi = max(self.high, other.high)
        out = [0] * (hi - lo + 1)
        for i, c in enumerate(self._coeffs):
            out[self._low - lo + i] += c
        for i, c in enumerate(other._coeffs):
            out[other._low - lo + i] += c
        return Laurent(out, lo)

    __radd__ = __add__

    def __neg__(self) -> Laurent:
        return Laurent([-c for c in self._coeffs], self._low)

    def __sub__(self, other: Laurent | int) -> Laurent:
        other = _lift(other)
        if other is NotImplemented:
            return NotImplemented
        return self + (-other)

    def __rsub__(self, other: int) -> Laurent:
        return (-self) + other

    def __mul__(self, other: Laurent | int) -> Laurent:
        other = _lift(other)
        if other is NotImplemented:
            return NotImplemented
        if not self._coeffs or not other._coeffs:
            return Laurent()
        a, b = self._coeffs, other._coeffs
        out = [0] * (len(a) + len(b) - 1)
        for i, x in enumerate(a):
            if x:
                for j, y in enumerate(b):
                    out[i + j] += x * y
        return Laurent(out, self._low + other._low)

    __rmul__ = __mul__

    def __pow__(self, n: int) -> Laurent:
        if not isinstance(n, int) or n < 0:
            raise ValueError(f"only non-negative integer powers of a Laurent polynomial exist in general, got {n!r}")
        result = Laurent((1,))
        base = self
        while n:
            if n & 1:
                result = result * base
            base = base * base
            n >>= 1
        return result

    def shift(self, k: int) -> Laurent:
        """Multiply by ``x^k``."""
        return Laurent(self._coeffs, self._low + k) if self._coeffs else self

    def substitute(self, k: int) -> Laurent:
        """The polynomial in ``x^k`` (``k = -1`` is ``x -> 1/x``)."""
        if k == 0:
            return Laurent((self.value_at_one(),))
        terms = {k * e: c for e, c in self.terms().items()}
        return Laurent.from_terms(terms)

    def exact_divide(self, other: Laurent) -> Laurent:
        """The quotient ``self / other``; raises :class:`ArithmeticError` unless it is a Laurent polynomial."""
        if not other._coeffs:
            raise ZeroDivisionError("division by the zero polynomial")
        if not self._coeffs:
            return Laurent()
        lead = other._coeffs[0]
        rem = list(self._coeffs)
        n = len(other._coeffs)
        if len(rem) < n:
            raise ArithmeticError(f"{other} does not divide {self}")
        quot = [0] * (len(rem) - n + 1)
        for i in range(len(quot)):
            c = rem[i]
            if c == 0:
                continue
            q, r = divmod(c, lead)
            if r:
                raise ArithmeticError(f"{other} does not divide {self}")
            quot[i] = q
            for j, y in enumerate(other._coeffs):
                rem[i + j] -= q * y
        if any(rem):
            raise ArithmeticError(f"{other} does not divide {self}")
        return Laurent(quot, self._low - other._low)

    # -- value semantics ----------------------------------------------------------------------------
    def __eq__(self, other: object) -> bool:
        if isinstance(other, int) and not isinstance(other, bool):
            other = Laurent((other,))
        if not isinstance(other, Laurent):
            return NotImplemented
        return self._low == other._low and self._coeffs == other._coeffs

    def __hash__(self) -> int:
        return hash((self._low, self._coeffs))

    def __repr__(self) -> str:
        return f"Laurent({list(self._coeffs)!r}, low={self._low})"

    def to_string(self, var: str = "x") -> str:
        """Human-readable form, lowest power first: ``'x^(-1) - 1 + 2*x^3'``."""
        parts: list[tuple[str, int]] = []
        for e, c in sorted(self.terms().items()):
            if e == 0:
                mono = ""
            elif e == 1:
                mono = var
            elif e < 0:
                mono = f"{var}^({e})"
            else:
                mono = f"{var}^{e}"
            parts.append((mono, c))
        return join_terms(parts)

    def __str__(self) -> str:
        return self.to_string()


def _lift(value: object) -> Laurent:
    if isinstance(value, Laurent):
        return value
    if isinstance(value, int) and not isinstance(value, bool):
        return Laurent((value,))
    return NotImplemented  # type: ignore[return-value]


def join_terms(terms: list[tuple[str, int]]) -> str:
    """Write a sum of ``(monomial, coefficient)`` terms, e.g. ``[("", 1), ("t^2", -3)]`` -> ``'1 - 3*t^2'``.

    An empty monomial is the constant term; zero coefficients are left out; no terms give ``'0'``.
    """
    parts: list[str] = []
    for mono, c in terms:
        if c == 0:
            continue
        mag = abs(c)
        body = str(mag) if not mono else (mono if mag == 1 else f"{mag}*{mono}")
        if not parts:
            parts.append(body if c > 0 else f"-{body}")
        else:
            parts.append(f"{'+' if c > 0 else '-'} {body}")
    return " ".join(parts) if parts else "0"
