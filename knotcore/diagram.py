"""Diagrams of one or more ropes: strands of over/under passages through labelled crossings.

A :class:`Diagram` is immutable and hashable. Each strand is traced from its head to its tail and is
either open (two ends, each :attr:`End.FREE` or :attr:`End.OUT_OF_VIEW`) or closed. Every crossing is
passed exactly twice, once over and once under. Signs are optional: all crossings have one or none do.

Positions in error messages count from 1 (the first passage of a strand is at position 1).

Examples
--------
>>> d = Diagram.from_gauss_words([[1, -2, 3, -1, 2, -3]])
>>> d.crossings
(1, 2, 3)
>>> d.kind(1)
<Kind.SELF: 'Z'>
"""

from __future__ import annotations

import enum
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from itertools import permutations, product
from types import MappingProxyType
from typing import TYPE_CHECKING

from knotcore.errors import DiagramError

if TYPE_CHECKING:
    from knotcore.cmap import Faces, Links

__all__ = ["End", "Sign", "Kind", "Passage", "Strand", "Diagram", "Position"]

Position = tuple[int, int]
"""A passage's place: (strand index, index along the strand), both from 0."""


class End(enum.Enum):
    """What is at an end of an open strand."""

    FREE = "free"
    OUT_OF_VIEW = "out_of_view"


class Sign(enum.IntEnum):
    """Handedness of a crossing, right-handed convention with the viewer on +z."""

    NEGATIVE = -1
    POSITIVE = 1


class Kind(enum.Enum):
    """A crossing of a strand with itself (the seed's Z) or of two strands (the seed's X)."""

    SELF = "Z"
    MUTUAL = "X"


@dataclass(frozen=True, slots=True)
class Passage:
    """One pass of a strand through crossing ``label``, over it or under it."""

    label: int
    over: bool

    def __repr__(self) -> str:
        return f"{'O' if self.over else 'U'}{self.label}"


@dataclass(frozen=True, slots=True)
class Strand:
    """One rope: its passages from head to tail, whether it is closed, and what is at its ends.

    Closed strands have no ends; their ``head`` and ``tail`` are :attr:`End.FREE` by convention.
    """

    passages: tuple[Passage, ...] = ()
    closed: bool = False
    head: End = End.FREE
    tail: End = End.FREE

    def __post_init__(self) -> None:
        if not isinstance(self.passages, tuple):
            object.__setattr__(self, "passages", tuple(self.passages))
        if self.closed and (self.head is not End.FREE or self.tail is not End.FREE):
            raise DiagramError("a closed strand has no ends, so they cannot be out of view")

    def __len__(self) -> int:
        return len(self.passages)


def _where(strand: int, index: int, n_strands: int) -> str:
    if n_strands == 1:
        return f"position {index + 1}"
    return f"strand {strand + 1}, position {index + 1}"


def _coerce_passage(item: object, strand: int, index: int, n_strands: int) -> Passage:
    if isinstance(item, Passage):
        label, over = item.label, item.over
    elif isinstance(item, tuple) and len(item) == 2:
        label, over = item
    else:
        raise DiagramError(
            f"expected a Passage or a (label, over) pair at {_where(strand, index, n_strands)}, got {item!r}"
        )
    if isinstance(label, bool) or not isinstance(label, int) or label < 1:
        raise DiagramError(
            f"crossing labels are positive integers; got {label!r} at {_where(strand, index, n_strands)}"
        )
    if not isinstance(over, bool):
        raise DiagramError(f"'over' must be True or False at {_where(strand, index, n_strands)}, got {over!r}")
    return item if isinstance(item, Passage) else Passage(label, over)


class Diagram:
    """An immutable diagram of ``k >= 1`` strands; see the module docstring.

    Parameters
    ----------
    strands
        :class:`Strand` objects, or sequences of :class:`Passage` / ``(label, over)`` pairs (open, free ends).
    signs
        Optional mapping from every crossing label to +1/-1 (or :class:`Sign`).
    """

    __slots__ = ("_strands", "_signs", "_links", "_index", "_hash", "_faces", "__weakref__")

    def __init__(
        self,
        strands: Iterable[Strand | Sequence[Passage | tuple[int, bool]]],
        signs: Mapping[int, int] | None = None,
    ) -> None:
        raw = list(strands)
        if not raw:
            raise DiagramError("a diagram needs at least one strand")
        n = len(raw)
        clean: list[Strand] = []
        for s, strand in enumerate(raw):
            if isinstance(strand, Strand):
                passages = tuple(_coerce_passage(p, s, i, n) for i, p in enumerate(strand.passages))
                clean.append(Strand(passages, strand.closed, strand.head, strand.tail))
            elif isinstance(strand, (str, bytes)) or not isinstance(strand, Iterable):
                raise DiagramError(f"strand {s + 1} is {type(strand).__name__}, expected a sequence of passages")
            else:
                clean.append(Strand(tuple(_coerce_passage(p, s, i, n) for i, p in enumerate(strand))))
        self._strands: tuple[Strand, ...] | None = tuple(clean)
        self._links: Links | None = None
        self._faces: Faces | None = None
        self._hash: int | None = None
        self._index = self._build_index()
        self._signs = self._check_signs(signs)
        if not self._index:
            self._signs = {}

    # -- construction -------------------------------------------------------------------------------
    @classmethod
    def from_gauss_words(
        cls,
        words: Iterable[Sequence[int]],
        *,
        closed: bool = False,
        signs: Mapping[int, int] | None = None,
    ) -> Diagram:
        """Build from KnotInfo-style integer words (positive = over, negative = under)."""
        strands = []
        for s, word in enumerate(words):
            passages = []
            for i, x in enumerate(word):
                if isinstance(x, bool) or not isinstance(x, int) or x == 0:
                    raise DiagramError(f"expected a non-zero integer at strand {s + 1}, position {i + 1}, got {x!r}")
                passages.append(Passage(abs(x), x > 0))
            strands.append(Strand(tuple(passages), closed=closed))
        return cls(strands, signs)

    @classmethod
    def _trusted(
        cls,
        strands: tuple[Strand, ...] | None,
        signs: dict[int, Sign] | None,
        links: Links | None = None,
        faces: Faces | None = None,
    ) -> Diagram:
        """Make a diagram without validation, from parts the library already knows to be valid."""
        self = object.__new__(cls)
        self._strands = strands
        self._signs = signs
        self._links = links
        self._faces = faces
        self._index = None
        self._hash = None
        return self

    def _build_index(self) -> dict[int, list[Position]]:
        strands = self.strands
        n = len(strands)
        index: dict[int, list[Position]] = {}
        over_at: dict[int, Position] = {}
        for s, strand in enumerate(strands):
            for i, p in enumerate(strand.passages):
                seen = index.get(p.label)
                if seen is None:
                    index[p.label] = [(s, i)]
                elif len(seen) == 1:
                    seen.append((s, i))
                else:
                    a, b = seen
                    raise DiagramError(
                        f"crossing {p.label} is passed three times: at {_where(*a, n)}, {_where(*b, n)} "
                        f"and {_where(s, i, n)}"
                    )
                if p.over:
                    if p.label in over_at:
                        raise DiagramError(
                            f"crossing {p.label} is over twice: at {_where(*over_at[p.label], n)} and {_where(s, i, n)}"
                        )
                    over_at[p.label] = (s, i)
        for label, seen in index.items():
            if len(seen) == 1:
                raise DiagramError(f"crossing {label} appears once, at {_where(*seen[0], n)}")
            if label not in over_at:
                a, b = seen
                raise DiagramError(f"crossing {label} is under twice: at {_where(*a, n)} and {_where(*b, n)}")
        return index

    def _check_signs(self, signs: Mapping[int, int] | None) -> dict[int, Sign] | None:
        if signs is None:
            return None
        if not isinstance(signs, Mapping):
            raise DiagramError(f"signs must be a mapping from crossing label to +1/-1, got {type(signs).__name__}")
        out: dict[int, Sign] = {}
        for label, value in signs.items():
            if label not in self._index:
                raise DiagramError(f"a sign is given for crossing {label!r}, which the strands do not pass")
            if isinstance(value, bool) or value not in (1, -1):
                raise DiagramError(f"the sign of crossing {label} must be +1 or -1, got {value!r}")
            out[label] = Sign(value)
        missing = [c for c in self.crossings if c not in out]
        if missing and out:
            raise DiagramError(f"crossing {missing[0]} has no sign while others have one: give all signs or none")
        return out or None

    # -- basic access -------------------------------------------------------------------------------
    @property
    def strands(self) -> tuple[Strand, ...]:
        """The strands in order, each traced head to tail."""
        if self._strands is None:
            assert self._links is not None
            self._strands = self._links.strands()
        return self._strands

    @property
    def index(self) -> Mapping[int, list[Position]]:
        """Crossing label -> its two passage positions, first (in strand order, then position) first."""
        if self._index is None:
            self._index = self._build_index()
        return self._index

    @property
    def crossings(self) -> tuple[int, ...]:
        """Crossing labels in order of first appearance."""
        return tuple(self.index)

    def __len__(self) -> int:
        """The number of crossings."""
        if self._signs is not None:
            return len(self._signs)
        return len(self.index)

    @property
    def n_strands(self) -> int:
        """How many strands (ropes) the diagram has."""
        return len(self._strands) if self._strands is not None else self._links.n_strands  # type: ignore[union-attr]

    @property
    def is_signed(self) -> bool:
        """Whether every crossing carries a sign (a diagram with no crossings counts as signed)."""
        return self._signs is not None

    @property
    def signs(self) -> Mapping[int, Sign]:
        """Crossing label -> sign; raises if the diagram is unsigned."""
        if self._signs is None:
            raise DiagramError("this diagram has no crossing signs; use knotcore.realize() to infer them")
        return MappingProxyType(self._signs)

    def sign(self, label: int) -> Sign:
        """The sign of one crossing."""
        signs = self.signs
        if label not in signs:
            raise DiagramError(f"there is no crossing {label!r} in this diagram")
        return signs[label]

    def passage(self, position: Position) -> Passage:
        """The passage at ``(strand, index)``."""
        s, i = position
        return self.strands[s].passages[i]

    def positions(self, label: int) -> tuple[Position, Position]:
        """The first and second passage positions of crossing ``label``."""
        seen = self.index.get(label)
        if seen is None:
            raise DiagramError(f"there is no crossing {label!r} in this diagram")
        return seen[0], seen[1]

    def over_position(self, label: int) -> Position:
        """Where crossing ``label`` is passed over."""
        a, b = self.positions(label)
        return a if self.passage(a).over else b

    def under_position(self, label: int) -> Position:
        """Where crossing ``label`` is passed under."""
        a, b = self.positions(label)
        return b if self.passage(a).over else a

    def kind(self, label: int) -> Kind:
        """Self crossing (Z) or mutual crossing (X)."""
        a, b = self.positions(label)
        return Kind.SELF if a[0] == b[0] else Kind.MUTUAL

    def first_is_over(self, label: int) -> bool:
        """The seed's state: True (1) when the first passage of ``label`` is the over one."""
        return self.passage(self.positions(label)[0]).over

    def components(self) -> list[list[int]]:
        """Strand indices grouped into connected components (strands joined through crossings)."""
        n = self.n_strands
        parent = list(range(n))

        def find(x: int) -> int:
            while parent[x] != x:
                parent[x] = parent[parent[x]]
                x = parent[x]
            return x

        for a, b in self.index.values():
            ra, rb = find(a[0]), find(b[0])
            if ra != rb:
                parent[ra] = rb
        groups: dict[int, list[int]] = {}
        for s in range(n):
            groups.setdefault(find(s), []).append(s)
        return list(groups.values())

    # -- the combinatorial map ------------------------------------------------------------------
    @property
    def links(self) -> Links:
        """The dart-level linked structure of the strands (see :mod:`knotcore.cmap`)."""
        if self._links is None:
            from knotcore.cmap import Links

            self._links = Links.from_strands(self.strands)
        return self._links

    @property
    def faces(self) -> Faces:
        """The faces of the combinatorial map; needs signs (see knot-conventions)."""
        if self._faces is None:
            from knotcore.cmap import Faces

            self._faces = Faces.build(self.links, self.signs)
        return self._faces

    # -- value semantics ----------------------------------------------------------------------------
    def _key(self) -> tuple:
        signs = None if self._signs is None else tuple(sorted(self._signs.items()))
        return (self.strands, signs)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Diagram):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        if self._hash is None:
            self._hash = hash(self._key())
        return self._hash

    def __repr__(self) -> str:
        from knotcore.notation.gauss import to_gauss

        return f"Diagram({to_gauss(self)!r})"

    # -- derived diagrams ---------------------------------------------------------------------------
    def with_signs(self, signs: Mapping[int, int] | None) -> Diagram:
        """The same strands with these signs (``None`` removes them)."""
        return Diagram(self.strands, signs)

    def relabel(self, mapping: Mapping[int, int]) -> Diagram:
        """Rename crossings; labels missing from ``mapping`` keep their names."""
        strands = tuple(
            Strand(
                tuple(Passage(mapping.get(p.label, p.label), p.over) for p in st.passages), st.closed, st.head, st.tail
            )
            for st in self.strands
        )
        signs = None if self._signs is None else {mapping.get(c, c): v for c, v in self._signs.items()}
        return Diagram(strands, signs)

    def mirror(self) -> Diagram:
        """The mirror image: every over becomes under and every sign flips."""
        strands = tuple(
            Strand(tuple(Passage(p.label, not p.over) for p in st.passages), st.closed, st.head, st.tail)
            for st in self.strands
        )
        signs = None if self._signs is None else {c: Sign(-v) for c, v in self._signs.items()}
        return Diagram._trusted(strands, signs)

    def reverse(self, strands: Iterable[int] | None = None) -> Diagram:
        """Reverse the orientation of the given strands (all when ``None``); signs follow."""
        which = set(range(self.n_strands) if strands is None else strands)
        new = tuple(
            Strand(st.passages[::-1], st.closed, st.tail, st.head) if s in which else st
            for s, st in enumerate(self.strands)
        )
        signs = None
        if self._signs is not None:
            signs = {}
            for c, v in self._signs.items():
                a, b = self.index[c]
                flips = (a[0] in which) + (b[0] in which)
                signs[c] = Sign(-v) if flips == 1 else v
        return Diagram._trusted(new, signs)

    def reorder(self, order: Sequence[int]) -> Diagram:
        """The strands in a new order (``order[i]`` is the old index of new strand ``i``)."""
        if sorted(order) != list(range(self.n_strands)):
            raise DiagramError(f"expected a permutation of 0..{self.n_strands - 1}, got {list(order)}")
        return Diagram._trusted(tuple(self.strands[i] for i in order), self._signs)

    def canonical(self, *, strand_order: bool = False, reversal: bool = False, mirror: bool = False) -> Diagram:
        """A canonical representative: crossings relabelled 1, 2, ... by first appearance.

        Closed strands are also rotated to their least start. With the keyword options the result is
        also the least over all strand orders, strand reversals, and/or mirror images, so two diagrams
        that differ only in those ways get the same canonical form (a search key).
        """
        variants = [self]
        if mirror:
            variants = variants + [v.mirror() for v in variants]
        if reversal:
            out = []
            for v in variants:
                for mask in product((False, True), repeat=v.n_strands):
                    out.append(v.reverse([s for s in range(v.n_strands) if mask[s]]) if any(mask) else v)
            variants = out
        if strand_order and self.n_strands > 1:
            variants = [v.reorder(p) for v in variants for p in permutations(range(v.n_strands))]
        best: tuple | None = None
        best_d: Diagram | None = None
        for v in variants:
            for cand in v._rotations():
                key = cand._canon_key()
                if best is None or key < best:
                    best, best_d = key, cand
        assert best_d is not None
        return best_d

    def _rotations(self) -> list[Diagram]:
        """The relabelled rotations of the closed strands whose strands are least, strand by strand.

        The canonical key orders strands lexicographically, and the labels a strand gets depend only on
        the strands before it, so the least key is found strand by strand, keeping every tie.
        """
        partial: list[tuple[dict[int, int], tuple[Strand, ...]]] = [({}, ())]
        for st in self.strands:
            starts = range(len(st)) if st.closed and len(st) else range(1)
            best: tuple | None = None
            kept: list[tuple[dict[int, int], tuple[Strand, ...]]] = []
            for order, done in partial:
                for k in starts:
                    new_order = dict(order)
                    passages = []
                    for p in st.passages[k:] + st.passages[:k]:
                        label = new_order.setdefault(p.label, len(new_order) + 1)
                        passages.append((label, p.over))
                    key = tuple(passages)
                    if best is None or key < best:
                        best, kept = key, []
                    if key == best:
                        strand = Strand(tuple(Passage(a, o) for a, o in passages), st.closed, st.head, st.tail)
                        kept.append((new_order, done + (strand,)))
            partial = kept
        out = []
        for order, strands in partial:
            signs = None if self._signs is None else {order[c]: v for c, v in self._signs.items()}
            out.append(Diagram._trusted(strands, signs))
        return out

    def _canon_key(self) -> tuple:
        strands = tuple(
            (st.closed, st.head.value, st.tail.value, tuple((p.label, p.over) for p in st.passages))
            for st in self.strands
        )
        signs = () if self._signs is None else tuple(int(self._signs[c]) for c in sorted(self._signs))
        return (self._signs is None, strands, signs)
