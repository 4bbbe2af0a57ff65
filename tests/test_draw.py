"""Tests of knotcore.layout and knotcore.draw.

The layout is checked in the strong sense with a brute-force intersection of every pair of drawn segments
(independent of the library's own grid search): the only intersections are the diagram's crossings, one
each, between the over and the under passage the diagram names, with the diagram's sign, in the order the
strands pass them. The SVG is parsed with xml.etree and its elements counted; the gaps are measured.
"""

from __future__ import annotations

import random
import re
import time
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from knotcore.diagram import Diagram, End, Passage, Strand
from knotcore.draw import PALETTE, draw, to_svg
from knotcore.errors import GeometryError
from knotcore.layout import CrossingPlace, Layout, Passing, find_intersections, layout
from knotcore.notation import parse as parse_code
from knotcore.planarity import is_realizable, realize

NS = "{http://www.w3.org/2000/svg}"


# -- diagrams ---------------------------------------------------------------------------------------


def passages(word: list[int]) -> tuple[Passage, ...]:
    return tuple(Passage(abs(x), x > 0) for x in word)


TREFOIL = Diagram.from_gauss_words([[1, -2, 3, -1, 2, -3]], closed=True)
FIGURE_EIGHT = Diagram.from_gauss_words([[1, -2, 3, -4, 2, -1, 4, -3]], closed=True)
HOPF_OPEN = Diagram.from_gauss_words([[1, -2], [-1, 2]])
TANGLE = Diagram(
    [
        Strand(passages([1, -2, 3, -4, 5]), head=End.OUT_OF_VIEW, tail=End.FREE),
        Strand(passages([-3, 2, -1, 4, -5]), head=End.FREE, tail=End.OUT_OF_VIEW),
    ]
)
TWIST = Diagram(
    [
        Strand(passages([1, -2, 3]), head=End.OUT_OF_VIEW, tail=End.OUT_OF_VIEW),
        Strand(passages([-1, 2, -3]), head=End.OUT_OF_VIEW, tail=End.OUT_OF_VIEW),
    ],
    signs={1: 1, 2: 1, 3: 1},
)
SPLIT = Diagram(
    [
        Strand(passages([1, -2, 3, -1, 2, -3]), closed=True),
        Strand((), closed=True),
        Strand(passages([4, -5]), head=End.FREE, tail=End.OUT_OF_VIEW),
        Strand(passages([-4, 5])),
        Strand(()),
    ]
)
EMPTY_CLOSED = Diagram([Strand((), closed=True)])
EMPTY_OPEN = Diagram([Strand((), head=End.FREE, tail=End.OUT_OF_VIEW)])
KINK_CLOSED = Diagram.from_gauss_words([[1, -1]], closed=True)
KINK_OPEN = Diagram.from_gauss_words([[1, -1]])
TEN_123 = Diagram.from_gauss_words(
    [[-1, 2, -3, 4, -5, 6, -7, 1, -8, 3, -9, 5, -10, 7, -2, 8, -4, 9, -6, 10]], closed=True
)

NAMED = {
    "trefoil": TREFOIL,
    "figure-eight": FIGURE_EIGHT,
    "mirror-trefoil": TREFOIL.mirror(),
    "hopf-open": HOPF_OPEN,
    "tangle": TANGLE,
    "twist": TWIST,
    "split": SPLIT,
    "empty-closed": EMPTY_CLOSED,
    "empty-open": EMPTY_OPEN,
    "kink-closed": KINK_CLOSED,
    "kink-open": KINK_OPEN,
    "10_123": TEN_123,
}


def random_word_diagram(rng: random.Random) -> Diagram:
    """A random (maybe unrealizable) diagram: 1-7 crossings over 1-3 strands, open or closed."""
    n = rng.randint(1, 7)
    word = [c for c in range(1, n + 1) for _ in range(2)]
    rng.shuffle(word)
    k = rng.randint(1, 3)
    cuts = sorted(rng.sample(range(len(word) + 1), k - 1))
    pieces = [word[a:b] for a, b in zip([0, *cuts], [*cuts, len(word)])]
    over_first = {c: rng.random() < 0.5 for c in range(1, n + 1)}
    seen: set[int] = set()
    strands = []
    ends = (End.FREE, End.OUT_OF_VIEW)
    for piece in pieces:
        ps = []
        for c in piece:
            ps.append(Passage(c, over_first[c] == (c not in seen)))
            seen.add(c)
        if rng.random() < 0.4:
            strands.append(Strand(tuple(ps), closed=True))
        else:
            strands.append(Strand(tuple(ps), head=rng.choice(ends), tail=rng.choice(ends)))
    return Diagram(strands)


def random_realizable(count: int, seed: int) -> list[Diagram]:
    rng = random.Random(seed)
    out = []
    for _ in range(20000):
        d = random_word_diagram(rng)
        if is_realizable(d):
            out.append(d)
            if len(out) == count:
                return out
    raise AssertionError("too few realizable random diagrams")


def curve_diagram(seed: int, terms: int, samples: int = 4000) -> tuple[Diagram, np.ndarray]:
    """A signed one-strand diagram read off a random closed Fourier curve (its own polyline too)."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 2.0 * np.pi, samples, endpoint=False)
    x = sum(rng.normal() / np.sqrt(k) * np.cos(k * t + rng.uniform(0, 6.3)) for k in range(1, terms + 1))
    y = sum(rng.normal() / np.sqrt(k) * np.sin(k * t + rng.uniform(0, 6.3)) for k in range(1, terms + 1))
    line = np.stack([x, y], axis=1)
    line = np.vstack([line, line[:1]])
    hits = [
        ((a.strand, a.segment, a.t), (b.strand, b.segment, b.t), p) for a, b, p in find_intersections([line], [True])
    ]
    occurrences = sorted(
        [(a[1] + a[2], h) for h, (a, _b, _p) in enumerate(hits)]
        + [(b[1] + b[2], h) for h, (_a, b, _p) in enumerate(hits)]
    )
    over_first = {h: bool(rng.integers(2)) for h in range(len(hits))}
    seen: set[int] = set()
    ps = []
    for _pos, h in occurrences:
        ps.append(Passage(h + 1, over_first[h] == (h not in seen)))
        seen.add(h)
    signs = {}
    for h, (a, b, _p) in enumerate(hits):
        ta = line[a[1] + 1] - line[a[1]]
        tb = line[b[1] + 1] - line[b[1]]
        a_first = a[1] + a[2] < b[1] + b[2]
        o, u = (ta, tb) if over_first[h] == a_first else (tb, ta)
        signs[h + 1] = 1 if o[0] * u[1] - o[1] * u[0] > 0 else -1
    return Diagram([Strand(tuple(ps), closed=True)], signs), line


# -- the brute-force planarity check ------------------------------------------------------------------


def brute_force(polylines: list[np.ndarray], closed: list[bool]) -> list[tuple[tuple, tuple, np.ndarray]]:
    """Every intersection of two drawn segments, neighbours along one polyline excluded:
    ((strand, segment, t), (strand, segment, u), point)."""
    p = np.concatenate([line[:-1] for line in polylines])
    q = np.concatenate([line[1:] for line in polylines])
    owner = np.concatenate([np.full(len(line) - 1, s) for s, line in enumerate(polylines)])
    index = np.concatenate([np.arange(len(line) - 1) for line in polylines])
    count = np.concatenate([np.full(len(line) - 1, len(line) - 1) for line in polylines])
    is_closed = np.array([closed[s] for s in owner])
    out = []
    n = len(p)
    for i0 in range(0, n, 400):
        i = np.arange(i0, min(n, i0 + 400))[:, None]
        j = np.arange(n)[None, :]
        r, s = q[i] - p[i], q[j] - p[j]
        w = p[j] - p[i]
        den = r[..., 0] * s[..., 1] - r[..., 1] * s[..., 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[..., 0] * s[..., 1] - w[..., 1] * s[..., 0]) / den
            u = (w[..., 0] * r[..., 1] - w[..., 1] * r[..., 0]) / den
        gap = np.abs(index[i] - index[j])
        same = owner[i] == owner[j]
        neighbours = same & ((gap <= 1) | (is_closed[i] & (gap == count[i] - 1)))
        lo_i, hi_i = np.minimum(p[i], q[i]), np.maximum(p[i], q[i])
        lo_j, hi_j = np.minimum(p[j], q[j]), np.maximum(p[j], q[j])
        boxes = np.all((lo_i <= hi_j) & (lo_j <= hi_i), axis=-1)
        length = np.hypot(r[..., 0], r[..., 1]) * np.hypot(s[..., 0], s[..., 1])
        parallel = np.abs(den) <= 1e-12 * length
        hit = (j > i) & ~neighbours & boxes & ~parallel & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
        for a, b in zip(*np.nonzero(hit)):
            a_, b_ = int(i[a, 0]), int(j[0, b])
            point = p[a_] + t[a, b] * (q[a_] - p[a_])
            out.append(
                (
                    (int(owner[a_]), int(index[a_]), float(t[a, b])),
                    (int(owner[b_]), int(index[b_]), float(u[a, b])),
                    point,
                )
            )
    return out


def assert_drawn_as(diagram: Diagram, lay: Layout) -> None:
    """The layout draws ``diagram`` faithfully (see the module docstring)."""
    strands = diagram.strands
    assert lay.diagram.strands == strands
    signed = realize(diagram)
    if diagram.is_signed:
        assert dict(lay.diagram.signs) == dict(diagram.signs)
    assert len(lay.polylines) == len(strands)
    for s, (line, st) in enumerate(zip(lay.polylines, strands)):
        assert line.ndim == 2 and line.shape[1] == 2 and len(line) >= 2
        assert np.all(np.isfinite(line))
        if st.closed:
            assert np.array_equal(line[0], line[-1]), f"strand {s} is closed but its polyline is open"
        else:
            assert np.allclose(lay.ends[(s, "head")].point, line[0])
            assert np.allclose(lay.ends[(s, "tail")].point, line[-1])
    hits = brute_force(list(lay.polylines), [st.closed for st in strands])
    by_segments = {}
    for label, place in lay.crossings.items():
        key = frozenset({(place.over.strand, place.over.segment), (place.under.strand, place.under.segment)})
        by_segments[key] = label
    seen: dict[int, np.ndarray] = {}
    for a, b, point in hits:
        label = by_segments.get(frozenset({a[:2], b[:2]}))
        assert label is not None, f"strands {a[0]} and {b[0]} meet at {point} where there is no crossing"
        assert label not in seen, f"crossing {label} is drawn twice"
        seen[label] = point
    assert set(seen) == set(diagram.crossings), "a crossing is not drawn"
    drawn_signs = {}
    for label, place in lay.crossings.items():
        assert np.allclose(place.point, seen[label], atol=1e-9)
        over_pos, under_pos = diagram.over_position(label), diagram.under_position(label)
        assert place.over.strand == over_pos[0] and place.under.strand == under_pos[0]
        o, u = lay.tangent(place.over), lay.tangent(place.under)
        cross = o[0] * u[1] - o[1] * u[0]
        assert abs(cross) > 0.05, f"crossing {label} is nearly tangential"
        drawn_signs[label] = 1 if cross > 0 else -1
        assert place.room > 0
    if len(diagram):
        assert drawn_signs == {c: int(v) for c, v in signed.signs.items()}
    # the passages come in the strand's order, over and under as the diagram says
    for s, st in enumerate(strands):
        along = []
        for label, place in lay.crossings.items():
            for passing, over in ((place.over, True), (place.under, False)):
                if passing.strand == s:
                    along.append((lay.arc_length(passing), Passage(label, over)))
        order = tuple(p for _x, p in sorted(along))
        expected = st.passages
        if st.closed and expected:
            rotations = {expected[k:] + expected[:k] for k in range(len(expected))}
            assert order in rotations, f"strand {s} passes its crossings out of order"
        else:
            assert order == expected, f"strand {s} passes its crossings out of order"


# -- layout ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(NAMED))
def test_named_layouts_are_faithful(name: str) -> None:
    diagram = NAMED[name]
    lay = layout(diagram)
    assert_drawn_as(diagram, lay)
    lay.check()


@pytest.mark.parametrize("subdivisions", [1, 3])
def test_subdivisions_do_not_change_faithfulness(subdivisions: int) -> None:
    for diagram in (TREFOIL, TANGLE, KINK_OPEN, SPLIT):
        assert_drawn_as(diagram, layout(diagram, subdivisions=subdivisions))


def test_random_realizable_word_diagrams_are_faithful() -> None:
    diagrams = random_realizable(50, seed=7)
    assert sum(len(d) >= 4 for d in diagrams) >= 10  # not only tiny ones
    assert any(st.closed for d in diagrams for st in d.strands)
    assert any(st.head is End.OUT_OF_VIEW for d in diagrams for st in d.strands)
    for diagram in diagrams:
        assert_drawn_as(diagram, layout(diagram))


@pytest.mark.parametrize("seed", range(6))
def test_signed_diagrams_from_curves_keep_their_signs(seed: int) -> None:
    diagram, _line = curve_diagram(seed, terms=5 + seed)
    assert diagram.is_signed and len(diagram) >= 1
    lay = layout(diagram)
    assert lay.diagram is diagram or lay.diagram == diagram
    assert_drawn_as(diagram, lay)


def test_split_components_sit_side_by_side() -> None:
    lay = layout(SPLIT)
    boxes = []
    for comp in SPLIT.components():
        pts = np.concatenate([lay.polylines[s] for s in comp])
        boxes.append((pts[:, 0].min(), pts[:, 0].max()))
    boxes.sort()
    for (_a0, a1), (b0, _b1) in zip(boxes, boxes[1:]):
        assert a1 < b0, "components overlap"


def test_ends_have_room_and_point_out() -> None:
    lay = layout(TANGLE)
    for (s, which), end in lay.ends.items():
        line = lay.polylines[s]
        tip, inner = (line[0], line[3]) if which == "head" else (line[-1], line[-4])
        assert end.room > 0
        assert np.dot(np.array(end.direction), tip - inner) > 0
        others = np.concatenate([lay.polylines[k] for k in range(len(lay.polylines)) if k != s])
        assert np.hypot(*(others - tip).T).min() > 0.9 * end.room


def test_layout_of_two_hundred_crossings_is_quick() -> None:
    diagram, _line = curve_diagram(3, terms=38, samples=8000)
    assert len(diagram) >= 200
    start = time.perf_counter()
    lay = layout(diagram)
    elapsed = time.perf_counter() - start
    assert elapsed < 4.0, f"layout of {len(diagram)} crossings took {elapsed:.2f} s"
    lay.check()


def test_check_rejects_a_broken_layout() -> None:
    lay = layout(TREFOIL)
    line = lay.polylines[0].copy()
    # drag one point across the drawing: new intersections appear
    k = len(line) // 3
    line[k] = -line[k] * 3
    broken = Layout(lay.diagram, (line,), lay.crossings, lay.ends)
    with pytest.raises(GeometryError):
        broken.check()
    wrong = Layout(lay.diagram.mirror(), lay.polylines, lay.crossings, lay.ends)
    with pytest.raises(GeometryError):
        wrong.check()


def test_find_intersections_agrees_with_brute_force() -> None:
    rng = np.random.default_rng(5)
    for _ in range(30):
        lines, closed = [], []
        for _k in range(int(rng.integers(1, 4))):
            line = np.cumsum(rng.normal(size=(int(rng.integers(3, 30)), 2)) * rng.uniform(0.01, 1), axis=0)
            c = bool(rng.integers(2))
            lines.append(np.vstack([line, line[:1]]) if c else line)
            closed.append(c)
        fast = {(a.strand, a.segment, b.strand, b.segment) for a, b, _p in find_intersections(lines, closed)}
        slow = {(a[0], a[1], b[0], b[1]) for a, b, _p in brute_force(lines, closed)}
        assert fast == slow


# -- geometry input ---------------------------------------------------------------------------------


def test_from_polylines_finds_and_signs_the_crossings() -> None:
    diagram = Diagram.from_gauss_words([[1], [-1]])
    lay = Layout.from_polylines(diagram, [[(0, 0), (1, 1)], [(1, 0), (0, 1)]])
    place = lay.crossings[1]
    assert np.allclose(place.point, (0.5, 0.5))
    assert place.over.strand == 0 and place.under.strand == 1
    # o = (1, 1), u = (-1, 1): (o x u) . z = 2 > 0
    assert int(lay.diagram.sign(1)) == 1
    mirrored = Layout.from_polylines(diagram, [[(0, 0), (1, 1)], [(0, 1), (1, 0)]])
    assert int(mirrored.diagram.sign(1)) == -1
    with pytest.raises(GeometryError, match="sign"):
        Layout.from_polylines(diagram.with_signs({1: -1}), [[(0, 0), (1, 1)], [(1, 0), (0, 1)]])
    with pytest.raises(GeometryError, match="cross"):
        Layout.from_polylines(diagram, [[(0, 0), (1, 1)], [(1, 0), (2, 1)]])
    with pytest.raises(GeometryError, match="polylines"):
        Layout.from_polylines(diagram, [[(0, 0), (1, 1)]])


def test_from_polylines_with_given_crossings() -> None:
    diagram = Diagram.from_gauss_words([[-1], [1]])
    lines = [[(0, 0), (1, 1)], [(1, 0), (0, 1)]]
    lay = Layout.from_polylines(diagram, lines, crossings={1: (Passing(1, 0, 0.5), Passing(0, 0, 0.5))})
    assert lay.crossings[1].over.strand == 1
    assert int(lay.diagram.sign(1)) == -1  # o = (-1, 1), u = (1, 1)
    again = Layout.from_polylines(diagram, lines, crossings={1: lay.crossings[1]})
    assert again.crossings[1].over == lay.crossings[1].over


def test_curve_geometry_round_trips_through_its_own_polyline() -> None:
    diagram, line = curve_diagram(11, terms=6)
    lay = Layout.from_polylines(diagram, [line[:-1]])  # the closed polyline is closed up, any start
    assert_drawn_as(diagram, lay)
    svg = to_svg(diagram, geometry=lay)
    labels = [t for t in ET.fromstring(svg).iter(f"{NS}text") if t.get("class") == "crossing-label"]
    assert len(labels) == len(diagram)
    with pytest.raises(GeometryError, match="another diagram"):
        to_svg(TREFOIL, geometry=lay)


# -- drawing quality --------------------------------------------------------------------------------
# Measured on ropes with ends. Before the relaxation: crossings next to ends came out crammed (for TANGLE
# the smallest distance from a crossing to its nearest neighbour was 0.27 of the median), R1 kinks were
# invisible (0.000 to 0.008 of the picture) and strands turned by up to 66 degrees between two points.
# Now, on these examples: 0.65 or more, kinks 0.12 or more of the picture and round, turns under 21
# degrees; the thresholds below leave room.

ROPES = {
    "tangle": parse_code("U1- O1- O2+ U3+ O4+ U5- U6+ U2+ O3+ U4+ O6+ O5-"),
    "two-ropes": parse_code("... O1+ U2+ O3+ ... | ... U1+ O2+ U3+ U4+ O4+ ..."),
    "seed-two": parse_code("1(X1) 2(Z0); L1: 1 2 2 | L2: 1"),
    "kink": parse_code("O1 U1"),
    "open-trefoil": parse_code("O1+ U2+ O3+ U1+ O2+ U3+"),
    "kinks-out-of-view": parse_code("... O1 U1 O2 U3 O4 U2 O3 U4 O5 U5 ..."),
    "free-and-out-of-view": TANGLE,
    "twist": TWIST,
}
ROPE_LAYOUTS: dict[str, Layout] = {}


def rope_layout(name: str) -> Layout:
    if name not in ROPE_LAYOUTS:
        ROPE_LAYOUTS[name] = layout(ROPES[name])
    return ROPE_LAYOUTS[name]


def span_of(lay: Layout) -> float:
    x0, y0, x1, y1 = lay.bounds()
    return max(x1 - x0, y1 - y0)


def nearest_crossing_ratio(lay: Layout) -> float:
    """The smallest distance from a crossing to its nearest other crossing, over the median of those."""
    pts = np.array([place.point for place in lay.crossings.values()])
    d = np.hypot(*(pts[:, None] - pts[None]).transpose(2, 0, 1))
    np.fill_diagonal(d, np.inf)
    nearest = d.min(axis=1)
    return float(nearest.min() / np.median(nearest))


def kink_loops(lay: Layout) -> list[tuple[float, float]]:
    """Per R1 kink (a crossing passed twice in a row): the loop's extent over the picture's, and its
    roundness 4 pi area / perimeter^2 (1 for a circle)."""
    out = []
    for s, st in enumerate(lay.diagram.strands):
        ps = st.passages
        line = lay.polylines[s]
        acc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(line, axis=0).T))])
        for i in range(len(ps) - 1):
            if ps[i].label != ps[i + 1].label:
                continue
            place = lay.crossings[ps[i].label]
            lo, hi = sorted((lay.arc_length(place.over), lay.arc_length(place.under)))
            loop = np.vstack([np.array(place.point)[None], line[(acc > lo) & (acc < hi)]])
            x, y = loop[:, 0], loop[:, 1]
            area = 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))
            perimeter = float(np.hypot(*(np.roll(loop, -1, axis=0) - loop).T).sum())
            out.append((float(np.ptp(loop, axis=0).max()) / span_of(lay), 4.0 * np.pi * area / perimeter**2))
    return out


@pytest.mark.parametrize("name", ["tangle", "two-ropes", "open-trefoil", "kinks-out-of-view", "free-and-out-of-view"])
def test_crossings_next_to_ends_are_not_crammed(name: str) -> None:
    lay = rope_layout(name)
    assert nearest_crossing_ratio(lay) > 0.5
    rooms = np.array([place.room for place in lay.crossings.values()])
    assert rooms.min() > 0.4 * np.median(rooms)


def test_closed_knots_stay_evenly_spaced() -> None:
    for diagram in (FIGURE_EIGHT, TEN_123):
        assert nearest_crossing_ratio(layout(diagram)) > 0.75


@pytest.mark.parametrize("name", ["tangle", "two-ropes", "seed-two", "kink", "kinks-out-of-view"])
def test_kinks_are_round_visible_loops(name: str) -> None:
    loops = kink_loops(rope_layout(name))
    assert loops, "the example has a kink"
    for extent, roundness in loops:
        assert extent > 0.08, f"a kink spans only {extent:.3f} of the picture"
        assert roundness > 0.45, f"a kink is a flat loop (roundness {roundness:.2f})"


@pytest.mark.parametrize("name", ["two-ropes", "seed-two", "kinks-out-of-view", "twist"])
def test_out_of_view_ends_leave_the_picture_at_its_edge(name: str) -> None:
    # in these diagrams all out-of-view ends lie in one face, which is drawn as the outside
    lay = rope_layout(name)
    x0, y0, x1, y1 = lay.bounds()
    for (s, which), end in lay.ends.items():
        st = lay.diagram.strands[s]
        if (st.head if which == "head" else st.tail) is not End.OUT_OF_VIEW:
            continue
        (px, py), direction = end.point, np.array(end.direction)
        sides = [(px - x0, (-1.0, 0.0)), (x1 - px, (1.0, 0.0)), (py - y0, (0.0, -1.0)), (y1 - py, (0.0, 1.0))]
        gap, outward = min(sides)
        assert gap < 1e-9 * span_of(lay), f"strand {s} {which} ends inside the picture"
        assert float(np.dot(direction, outward)) > 0.3, f"strand {s} {which} does not point out of the picture"


@pytest.mark.parametrize("name", list(ROPES))
def test_strands_turn_smoothly(name: str) -> None:
    for line in rope_layout(name).polylines:
        v = np.diff(line, axis=0)
        heading = np.arctan2(v[:, 1], v[:, 0])
        turn = np.abs((np.diff(heading) + np.pi) % (2 * np.pi) - np.pi)
        assert np.degrees(turn.max()) < 35.0


@pytest.mark.parametrize("name", list(ROPES))
def test_rope_layouts_are_faithful(name: str) -> None:
    assert_drawn_as(ROPES[name], rope_layout(name))


# -- SVG ----------------------------------------------------------------------------------------------


def parse(svg: str) -> ET.Element:
    root = ET.fromstring(svg)
    assert root.tag == f"{NS}svg"
    return root


def by_class(root: ET.Element, cls: str) -> list[ET.Element]:
    return [e for e in root.iter() if cls in (e.get("class") or "").split()]


def path_points(d: str) -> np.ndarray:
    """The nodes of a path written as M x,y C x,y x,y x,y ... (every third point after M)."""
    nums = [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?", d)]
    pts = np.array(nums).reshape(-1, 2)
    return np.vstack([pts[:1], pts[1:][2::3]])


@pytest.mark.parametrize("name", ["trefoil", "figure-eight", "tangle", "split", "kink-open", "10_123"])
def test_svg_elements(name: str) -> None:
    diagram = NAMED[name]
    root = parse(to_svg(diagram, title=f"the {name}", signs=True))
    assert root.find(f"{NS}title").text == f"the {name}"
    assert [t.text for t in by_class(root, "title")] == [f"the {name}"]
    labels = by_class(root, "crossing-label")
    assert sorted(int(t.text) for t in labels) == sorted(diagram.crossings)
    assert sorted(int(t.get("data-crossing")) for t in labels) == sorted(diagram.crossings)
    signed = realize(diagram)
    sign_texts = {int(t.get("data-crossing")): t.text for t in by_class(root, "crossing-sign")}
    assert sign_texts == {c: "+" if v > 0 else "\u2212" for c, v in signed.signs.items()}
    groups = by_class(root, "strand")
    assert [int(g.get("data-strand")) for g in groups] == list(range(diagram.n_strands))
    colours = [g.get("stroke") for g in groups]
    assert len(set(colours)) == diagram.n_strands
    assert all(g.findall(f"{NS}path") for g in groups)
    assert len(by_class(root, "arrow")) == diagram.n_strands
    strands = diagram.strands
    free_heads = sum(not st.closed and st.head is End.FREE for st in strands)
    free_tails = sum(not st.closed and st.tail is End.FREE for st in strands)
    hidden = sum(not st.closed and e is End.OUT_OF_VIEW for st in strands for e in (st.head, st.tail))
    assert len([e for e in by_class(root, "end-free") if "end-head" in e.get("class")]) == free_heads
    assert len([e for e in by_class(root, "end-free") if "end-tail" in e.get("class")]) == free_tails
    assert len(by_class(root, "end-out-of-view")) == hidden
    for dot in by_class(root, "end-free"):
        strand_colour = colours[int(dot.get("data-strand"))]
        if "end-head" in dot.get("class"):
            assert dot.get("fill") == strand_colour  # a filled dot
        else:
            assert dot.get("fill") != strand_colour  # an open circle


def test_svg_without_labels_and_palette_wraps() -> None:
    many = Diagram([Strand((), closed=True) for _ in range(len(PALETTE) + 2)])
    root = parse(to_svg(many, labels=False, arrows=False, background=None))
    assert not by_class(root, "crossing-label") and not by_class(root, "arrow") and not by_class(root, "background")
    colours = [g.get("stroke") for g in by_class(root, "strand")]
    assert len(set(colours)) == len(PALETTE) and colours[len(PALETTE)] == colours[0]
    with pytest.raises(GeometryError):
        to_svg(TREFOIL, palette=())


@pytest.mark.parametrize("name", ["trefoil", "figure-eight", "hopf-open", "twist", "10_123"])
def test_gaps_are_on_the_under_strand(name: str) -> None:
    diagram = NAMED[name]
    root = parse(to_svg(diagram, width=600))
    stroke = float(by_class(root, "strands")[0].get("stroke-width"))
    pieces = {}  # strand -> list of node arrays
    for g in by_class(root, "strand"):
        pieces[int(g.get("data-strand"))] = [path_points(p.get("d")) for p in g.findall(f"{NS}path")]
    for text in by_class(root, "crossing-label"):
        label = int(text.get("data-crossing"))
        at = np.array([float(text.get("data-x")), float(text.get("data-y"))])
        over_s, under_s = diagram.over_position(label)[0], diagram.under_position(label)[0]
        # the over strand passes through the crossing point
        over_nodes = np.concatenate(pieces[over_s])
        assert np.hypot(*(over_nodes - at).T).min() < 4.0 * stroke
        # the under strand is broken there: two piece ends close by, none of its pieces passing through
        ends = np.array([p[k] for p in pieces[under_s] for k in (0, -1)])
        dist = np.sort(np.hypot(*(ends - at).T))
        assert dist[1] < 12.0 * stroke, f"crossing {label}: no break in the under strand"
        assert dist[0] > 1.0 * stroke, f"crossing {label}: the break is too small"
        if over_s != under_s:
            under_nodes = np.concatenate(pieces[under_s])
            assert np.hypot(*(under_nodes - at).T).min() > 1.0 * stroke


def test_svg_of_geometry_dataclass(tmp_path) -> None:  # noqa: ANN001 - pytest's tmp_path
    diagram = Diagram.from_gauss_words([[1], [-1]])
    geometry = Layout.from_polylines(diagram, [[(0, 0), (2, 2)], [(2, 0), (0, 2)]])
    assert isinstance(geometry.crossings[1], CrossingPlace)
    out = tmp_path / "cross.svg"
    draw(diagram, out, geometry=geometry, signs=True)
    root = parse(out.read_text())
    assert [t.text for t in by_class(root, "crossing-sign")] == ["+"]
    assert len(by_class(root, "end-free")) == 4


def test_curve_diagram_and_its_polylines_draw_directly() -> None:
    from knotcore.curve import from_curves

    t = np.linspace(0.0, 2.0 * np.pi, 300, endpoint=False)
    points = np.stack([np.sin(t) + 2 * np.sin(2 * t), np.cos(t) - 2 * np.cos(2 * t), -np.sin(3 * t)], axis=1)
    curve = from_curves([points], closed=True)
    lay = Layout.from_curve(curve, [points])
    assert_drawn_as(curve.diagram, lay)
    for label, g in curve.crossings.items():
        assert np.allclose(lay.crossings[label].point, g.position)
        assert lay.crossings[label].over.strand == g.over.strand
    root = parse(to_svg(curve.diagram, geometry=(curve, [points]), signs=True))
    signs = {int(t.get("data-crossing")): t.text for t in by_class(root, "crossing-sign")}
    assert signs == {c: "+" if g.sign > 0 else "\u2212" for c, g in curve.crossings.items()}
