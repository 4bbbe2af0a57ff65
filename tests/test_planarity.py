"""Planarity: Euler characteristic of signed codes against regina, realization of unsigned ones."""

import random

import pytest
import regina
from hypothesis import given
from strategies import grown_diagrams

from knotcore.diagram import Diagram
from knotcore.errors import NotRealizableError
from knotcore.planarity import check_planar, is_planar, is_realizable, realize


def test_closed_and_open_o1o2u1u2():
    closed = Diagram.from_gauss_words([[1, 2, -1, -2]], closed=True)
    assert not is_realizable(closed)
    with pytest.raises(NotRealizableError, match="cannot be drawn in the plane"):
        realize(closed)
    opened = Diagram.from_gauss_words([[1, 2, -1, -2]])
    assert is_realizable(opened) and is_planar(realize(opened))


def _random_closed_word(rng: random.Random, n: int) -> list[int]:
    seq = list(range(1, n + 1)) * 2
    rng.shuffle(seq)
    first_over = {c: rng.random() < 0.5 for c in range(1, n + 1)}
    seen: set[int] = set()
    out = []
    for c in seq:
        over = first_over[c] if c not in seen else not first_over[c]
        seen.add(c)
        out.append(c if over else -c)
    return out


def test_euler_rule_agrees_with_regina_is_classical():
    rng = random.Random(7)
    for _ in range(1500):
        n = rng.randint(1, 7)
        word = _random_closed_word(rng, n)
        signs = {c: rng.choice((1, -1)) for c in range(1, n + 1)}
        d = Diagram.from_gauss_words([word], closed=True, signs=signs)
        text = "".join(f"{'O' if x > 0 else 'U'}{abs(x)}{'+' if signs[abs(x)] > 0 else '-'}" for x in word)
        assert is_planar(d) == regina.Link.fromSignedGauss(text).isClassical(), text


def test_realize_agrees_with_regina_on_unsigned_codes():
    """A closed code is realizable iff some sign choice is classical (checked by brute force)."""
    rng = random.Random(11)
    for _ in range(300):
        n = rng.randint(1, 5)
        word = _random_closed_word(rng, n)
        d = Diagram.from_gauss_words([word], closed=True)
        brute = False
        for mask in range(2**n):
            signs = {c: (1 if mask >> (c - 1) & 1 else -1) for c in range(1, n + 1)}
            if is_planar(d.with_signs(signs)):
                brute = True
                break
        assert is_realizable(d) == brute
        if brute:
            assert is_planar(realize(d))


def test_check_planar_names_the_component():
    d = Diagram.from_gauss_words([[1, 2, -1, -2]], closed=True, signs={1: 1, 2: 1})
    with pytest.raises(NotRealizableError, match=r"strand\(s\) 1 has V - E \+ F = 0, not 2"):
        check_planar(d)


@given(grown_diagrams())
def test_grown_diagrams_are_planar_and_realize_keeps_them(d):
    assert is_planar(d)
    assert realize(d) is d
    unsigned = realize(Diagram(d.strands))
    assert is_planar(unsigned)
