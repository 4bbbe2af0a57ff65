"""The combinatorial map of a diagram: darts, their pairing along strands, rotations and faces.

Darts are integers. Crossing ``c`` has four: ``4c + role`` with role 0 over-in, 1 over-out, 2 under-in,
3 under-out. The head of strand ``s`` is the dart ``-(2s + 1)`` and its tail ``-(2s + 2)``: an end is a
vertex of degree one. ``twin`` pairs the two darts of every edge; it is also the linked list of the
strands (the out dart of a passage is paired with the in dart of the next one), so a move only changes
a few entries. The counter-clockwise rotation at a crossing follows knot-conventions.md:

- positive: over-out, under-out, over-in, under-in
- negative: over-out, under-in, over-in, under-out

A face is an orbit of ``phi(d) = rot(twin(d))``; walking it keeps the face on the right.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from knotcore.diagram import End, Passage, Strand

__all__ = [
    "OVER_IN",
    "OVER_OUT",
    "UNDER_IN",
    "UNDER_OUT",
    "Links",
    "Faces",
    "head_dart",
    "tail_dart",
    "dart_label",
    "is_end_dart",
]

OVER_IN, OVER_OUT, UNDER_IN, UNDER_OUT = 0, 1, 2, 3
_ROT_POS = (2, 3, 1, 0)  # role -> next role counter-clockwise at a positive crossing
_ROT_NEG = (3, 2, 0, 1)  # ... at a negative crossing


def head_dart(strand: int) -> int:
    """The dart of the head end of ``strand``."""
    return -(2 * strand + 1)


def tail_dart(strand: int) -> int:
    """The dart of the tail end of ``strand``."""
    return -(2 * strand + 2)


def is_end_dart(d: int) -> bool:
    """Whether ``d`` is an end (a degree-one vertex) rather than a crossing dart."""
    return d < 0


def dart_label(d: int) -> int:
    """The crossing a dart belongs to (only for crossing darts)."""
    return d >> 2


def end_of(d: int) -> tuple[int, str]:
    """(strand, "head" | "tail") of an end dart."""
    k = -d - 1
    return k // 2, ("head" if k % 2 == 0 else "tail")


def in_dart(p: Passage) -> int:
    """The dart by which a strand enters its passage ``p``."""
    return 4 * p.label + (OVER_IN if p.over else UNDER_IN)


def rotate(d: int, sign: int) -> int:
    """The next dart counter-clockwise around the vertex of ``d``."""
    if d < 0:
        return d
    role = d & 3
    return (d - role) + (_ROT_POS[role] if sign > 0 else _ROT_NEG[role])


@dataclass(slots=True)
class Links:
    """The strands as a dart pairing. ``starts[s]`` is the head dart of an open strand, the in dart of
    the first passage of a closed one, or ``None`` for an empty closed strand."""

    twin: dict[int, int]
    meta: tuple[tuple[bool, End, End], ...]
    starts: list[int | None]
    max_label: int

    @property
    def n_strands(self) -> int:
        return len(self.meta)

    @classmethod
    def from_strands(cls, strands: Iterable[Strand]) -> Links:
        twin: dict[int, int] = {}
        meta = []
        starts: list[int | None] = []
        max_label = 0
        for s, st in enumerate(strands):
            meta.append((st.closed, st.head, st.tail))
            ins = [in_dart(p) for p in st.passages]
            if ins:
                max_label = max(max_label, max(p.label for p in st.passages))
            if st.closed:
                if not ins:
                    starts.append(None)
                    continue
                starts.append(ins[0])
                prev = ins[-1] + 1
                for d in ins:
                    twin[prev] = d
                    twin[d] = prev
                    prev = d + 1
            else:
                h, t = head_dart(s), tail_dart(s)
                starts.append(h)
                prev = h
                for d in ins:
                    twin[prev] = d
                    twin[d] = prev
                    prev = d + 1
                twin[prev] = t
                twin[t] = prev
        return cls(twin, tuple(meta), starts, max_label)

    def copy(self) -> Links:
        return Links(dict(self.twin), self.meta, list(self.starts), self.max_label)

    def strands(self) -> tuple[Strand, ...]:
        """Walk the pairing back into strands of passages."""
        twin = self.twin
        out = []
        for s, (closed, head, tail) in enumerate(self.meta):
            start = self.starts[s]
            passages = []
            if closed:
                d = start
                if d is not None:
                    while True:
                        passages.append(Passage(d >> 2, (d & 2) == 0))
                        d = twin[d + 1]
                        if d == start:
                            break
            else:
                d = twin[start]  # type: ignore[index]
                while d >= 0:
                    passages.append(Passage(d >> 2, (d & 2) == 0))
                    d = twin[d + 1]
            out.append(Strand(tuple(passages), closed, head, tail))
        return tuple(out)

    def strand_of_darts(self) -> dict[int, tuple[int, int]]:
        """Every dart -> (strand, edge index): the edge a dart lies on, edge 0 starting at the head.

        For a closed strand edge ``i`` ends at passage ``i`` (edge 0 runs from the last passage to the first).
        """
        twin = self.twin
        where: dict[int, tuple[int, int]] = {}
        for s, (closed, _h, _t) in enumerate(self.meta):
            start = self.starts[s]
            if start is None:
                continue
            if closed:
                d, i = start, 0
                while True:
                    where[d] = (s, i)
                    where[twin[d]] = (s, i)
                    d = d + 1
                    i += 1
                    d = twin[d]
                    if d == start:
                        break
            else:
                d, i = start, 0
                while True:
                    t = twin[d]
                    where[d] = (s, i)
                    where[t] = (s, i)
                    if t < 0:
                        break
                    d, i = t + 1, i + 1
        return where


@dataclass(slots=True)
class Faces:
    """Faces as orbits of ``phi``: ``orbits[f]`` lists the darts of face ``f`` in order, ``face_of[d]``
    names the face on the right of dart ``d``."""

    orbits: dict[int, tuple[int, ...]]
    face_of: dict[int, int]
    next_id: int

    @classmethod
    def build(cls, links: Links, signs: Mapping[int, int]) -> Faces:
        phi = _phi(links.twin, signs, links.twin)
        orbits: dict[int, tuple[int, ...]] = {}
        face_of: dict[int, int] = {}
        fid = 0
        for d in links.twin:
            if d in face_of:
                continue
            orbit = [d]
            face_of[d] = fid
            x = phi[d]
            while x != d:
                orbit.append(x)
                face_of[x] = fid
                x = phi[x]
            orbits[fid] = tuple(orbit)
            fid += 1
        return cls(orbits, face_of, fid)

    def updated(self, links: Links, signs: Mapping[int, int], touched: Iterable[int]) -> Faces:
        """The faces after a local change of ``links``/``signs``.

        ``touched`` must hold every dart (old or new) whose twin changed, every dart of a crossing that
        was added, removed or re-signed, and the old twins of those. Only the faces holding such darts
        are walked again: the work is proportional to the faces the change touches.
        """
        twin = links.twin
        dirty: set[int] = set()
        seeds: set[int] = set()
        for d in touched:
            f = self.face_of.get(d)
            if f is not None:
                dirty.add(f)
            if d in twin:
                seeds.add(d)
        orbits = dict(self.orbits)
        face_of = dict(self.face_of)
        for f in dirty:
            for d in orbits.pop(f):
                del face_of[d]
                if d in twin:
                    seeds.add(d)
        fid = self.next_id
        for d in seeds:
            if d in face_of:
                continue
            orbit = [d]
            face_of[d] = fid
            x = _phi1(twin, signs, d)
            while x != d:
                orbit.append(x)
                face_of[x] = fid
                x = _phi1(twin, signs, x)
            orbits[fid] = tuple(orbit)
            fid += 1
        return Faces(orbits, face_of, fid)


def _phi1(twin: Mapping[int, int], signs: Mapping[int, int], d: int) -> int:
    t = twin[d]
    if t < 0:
        return t
    role = t & 3
    return (t - role) + (_ROT_POS[role] if signs[t >> 2] > 0 else _ROT_NEG[role])


def _phi(twin: Mapping[int, int], signs: Mapping[int, int], darts: Iterable[int]) -> dict[int, int]:
    phi = {}
    rp, rn = _ROT_POS, _ROT_NEG
    for d in darts:
        t = twin[d]
        if t < 0:
            phi[d] = t
        else:
            role = t & 3
            phi[d] = (t - role) + (rp[role] if signs[t >> 2] > 0 else rn[role])
    return phi
