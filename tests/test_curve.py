"""Tests of knotcore.curve: diagrams from 3D polylines, their signs, labels, geometry and degenerate input."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from knotcore.curve import CrossingGeometry, CurveDiagram, PassageGeometry, from_curves
from knotcore.diagram import Diagram, End, Kind, Passage, Sign
from knotcore.errors import GeometryError
from knotcore.planarity import is_planar

# -- helpers ------------------------------------------------------------------------------------------


def trefoil(n: int = 200) -> np.ndarray:
    """The trefoil (sin t + 2 sin 2t, cos t - 2 cos 2t, -sin 3t), sampled at n points (closed)."""
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    return np.stack([np.sin(t) + 2 * np.sin(2 * t), np.cos(t) - 2 * np.cos(2 * t), -np.sin(3 * t)], axis=1)


def random_walk(n: int, rng: np.random.Generator, start: np.ndarray | None = None) -> np.ndarray:
    """n points of a 3D walk with unit steps in uniformly random directions."""
    steps = rng.normal(size=(n - 1, 3))
    steps /= np.linalg.norm(steps, axis=1)[:, None]
    first = np.zeros((1, 3)) if start is None else start[None, :]
    return np.concatenate([first, first + np.cumsum(steps, axis=0)])


def signs(d: Diagram) -> dict[int, int]:
    return {c: int(s) for c, s in d.signs.items()}


def words(d: Diagram) -> list[list[str]]:
    return [[repr(p) for p in s.passages] for s in d.strands]


def segments_of(points: np.ndarray, closed: bool) -> list[tuple[int, tuple, tuple]]:
    """The segments (input index, start, end) with non-zero length, as the module documents."""
    n = len(points)
    out = []
    for k in range(n if closed else n - 1):
        a, b = tuple(points[k]), tuple(points[(k + 1) % n])
        if a != b:
            out.append((k, a, b))
    return out


def brute_crossings(curves: list[np.ndarray], closed: list[bool]) -> dict[tuple, int]:
    """Every crossing by plain O(n^2) float tests: {((strand, seg) over, (strand, seg) under): sign}."""
    segs = []
    for s, pts in enumerate(curves):
        mine = segments_of(pts, closed[s])
        for i, (k, a, b) in enumerate(mine):
            nxt = mine[(i + 1) % len(mine)][0] if (closed[s] or i + 1 < len(mine)) else None
            segs.append((s, k, a, b, nxt))

    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    out = {}
    for x in range(len(segs)):
        for y in range(x + 1, len(segs)):
            s1, k1, a, b, n1 = segs[x]
            s2, k2, c, d, n2 = segs[y]
            if s1 == s2 and (n1 == k2 or n2 == k1):
                continue  # consecutive segments share a vertex
            if orient(a, b, c) * orient(a, b, d) < 0 and orient(c, d, a) * orient(c, d, b) < 0:
                t = orient(c, d, a) / (orient(c, d, a) - orient(c, d, b))
                u = orient(a, b, c) / (orient(a, b, c) - orient(a, b, d))
                z1 = a[2] + t * (b[2] - a[2])
                z2 = c[2] + u * (d[2] - c[2])
                first, second = ((s1, k1), (a, b)), ((s2, k2), (c, d))
                (o, (oa, ob)), (un, (ua, ub)) = (first, second) if z1 > z2 else (second, first)
                ox, oy = ob[0] - oa[0], ob[1] - oa[1]
                ux, uy = ub[0] - ua[0], ub[1] - ua[1]
                out[(o, un)] = 1 if ox * uy - oy * ux > 0 else -1
    return out


def found_crossings(cd: CurveDiagram) -> dict[tuple, int]:
    return {
        ((g.over.strand, g.over.segment), (g.under.strand, g.under.segment)): int(g.sign) for g in cd.crossings.values()
    }


def point_at(points: np.ndarray, closed: bool, arc: float) -> np.ndarray:
    """The point at 3D arc length ``arc`` along a polyline, walked plainly."""
    n = len(points)
    for k in range(n if closed else n - 1):
        a, b = points[k], points[(k + 1) % n]
        seg = float(np.linalg.norm(b - a))
        if arc <= seg and seg > 0:
            return a + (arc / seg) * (b - a)
        arc -= seg
    raise AssertionError("arc length beyond the end of the strand")


# -- hand-made curves ---------------------------------------------------------------------------------


def test_two_straight_strands_second_over_is_negative() -> None:
    # over going up, under going right: o x u = (0, 1) x (1, 0) = -1
    cd = from_curves([[(-1, 0, 0), (1, 0, 0)], [(0, -1, 1), (0, 1, 1)]])
    assert words(cd.diagram) == [["U1"], ["O1"]]
    assert signs(cd.diagram) == {1: -1}
    assert cd.diagram.kind(1) is Kind.MUTUAL
    g = cd.crossings[1]
    assert isinstance(g, CrossingGeometry)
    assert g.label == 1 and g.position == (0.0, 0.0)
    assert g.over == PassageGeometry(strand=1, segment=0, arc_length=1.0, z=1.0, tangent=(0.0, 1.0))
    assert g.under == PassageGeometry(strand=0, segment=0, arc_length=1.0, z=0.0, tangent=(1.0, 0.0))
    assert g.passages == (g.under, g.over)
    assert cd.lengths == (2.0, 2.0)


def test_two_straight_strands_second_under_is_positive() -> None:
    cd = from_curves([[(-1, 0, 0), (1, 0, 0)], [(0, -1, -1), (0, 1, -1)]])
    assert words(cd.diagram) == [["O1"], ["U1"]]
    assert signs(cd.diagram) == {1: 1}
    assert cd.crossings[1].over.strand == 0


def test_the_conventions_picture_is_positive() -> None:
    # knot-conventions.md: over strand going up-right, under strand going up-left is positive
    cd = from_curves([[(-1, -1, 1), (1, 1, 1)], [(1, -1, 0), (-1, 1, 0)]])
    assert signs(cd.diagram) == {1: 1}
    g = cd.crossings[1]
    assert g.over.tangent == pytest.approx((math.sqrt(0.5), math.sqrt(0.5)))
    assert g.under.tangent == pytest.approx((-math.sqrt(0.5), math.sqrt(0.5)))
    assert g.under.arc_length == pytest.approx(math.sqrt(2))


def test_kink_gives_one_self_crossing() -> None:
    # right along y = 0 under, then up, left and down over x = 1: over going down, under going right
    pts = [(0, 0, 0), (2, 0, 0), (2, 1, 0.5), (1, 1, 1), (1, -1, 1)]
    cd = from_curves([pts])
    assert words(cd.diagram) == [["U1", "O1"]]
    assert cd.diagram.kind(1) is Kind.SELF
    assert signs(cd.diagram) == {1: 1}  # (0, -1) x (1, 0) = +1
    g = cd.crossings[1]
    assert g.position == pytest.approx((1.0, 0.0))
    assert (g.under.segment, g.over.segment) == (0, 3)
    assert g.under.arc_length == pytest.approx(1.0)
    assert g.over.arc_length == pytest.approx(2 + 2 * math.sqrt(1.25) + 1)
    assert is_planar(cd.diagram)


def test_trefoil_is_an_alternating_three_crossing_diagram_of_equal_signs() -> None:
    cd = from_curves([trefoil()], closed=True)
    d = cd.diagram
    assert len(d) == 3 and d.crossings == (1, 2, 3)
    (strand,) = d.strands
    assert strand.closed
    overs = [p.over for p in strand.passages]
    assert overs in ([False, True] * 3, [True, False] * 3)
    assert len(set(signs(d).values())) == 1
    # by hand at t ~ 0.27 (under, direction ~ (0.93, 0.37)) and t ~ 3.91 (over, ~ (-0.12, 0.99)): o x u < 0
    assert set(signs(d).values()) == {-1}
    expected = Diagram.from_gauss_words([[-1, 2, -3, 1, -2, 3]], closed=True, signs={1: -1, 2: -1, 3: -1})
    assert d.canonical() == expected.canonical()
    assert is_planar(d)
    for g in cd.crossings.values():
        assert g.over.z > g.under.z
        assert math.hypot(*g.position) == pytest.approx(1.5, abs=0.01)


def test_trefoil_does_not_depend_on_the_sampling() -> None:
    a = from_curves([trefoil(100)], closed=True).diagram
    b = from_curves([trefoil(317)], closed=True).diagram
    assert a.canonical() == b.canonical()


def test_trefoil_mirror_flips_every_sign() -> None:
    pts = trefoil()
    cd = from_curves([pts], closed=True)
    mirrored = from_curves([pts * [1, 1, -1]], closed=True)
    assert mirrored.diagram == cd.diagram.mirror()
    assert set(signs(mirrored.diagram).values()) == {1}


def test_trefoil_rotated_and_translated_is_the_same_diagram() -> None:
    pts = trefoil()
    cd = from_curves([pts], closed=True)
    a = 0.7
    rot = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    moved = from_curves([pts @ rot.T + [10.0, -3.0, 5.0]], closed=True)
    assert moved.diagram.canonical() == cd.diagram.canonical()
    assert moved.diagram == cd.diagram  # labels follow arc length, which a rigid motion keeps
    for c, g in cd.crossings.items():
        h = moved.crossings[c]
        assert h.position == pytest.approx(tuple(rot[:2, :2] @ g.position + [10.0, -3.0]))
        assert h.over.tangent == pytest.approx(tuple(rot[:2, :2] @ g.over.tangent))
        assert h.over.z == pytest.approx(g.over.z + 5.0)
        assert h.over.arc_length == pytest.approx(g.over.arc_length)


def test_closed_strand_may_repeat_its_first_point() -> None:
    pts = trefoil(60)
    plain = from_curves([pts], closed=True)
    repeated = from_curves([np.concatenate([pts, pts[:1]])], closed=True)
    assert repeated.diagram == plain.diagram
    assert repeated.lengths == pytest.approx(plain.lengths)


def test_repeated_points_are_dropped_and_indices_refer_to_the_input() -> None:
    cd = from_curves([[(-1, 0, 0), (-1, 0, 0), (-0.5, 0, 0), (-0.5, 0, 0), (1, 0, 0)], [(0, -1, 1), (0, 1, 1)]])
    g = cd.crossings[1]
    assert g.under.segment == 3  # points[3] -> points[4]
    assert g.under.arc_length == pytest.approx(1.0)
    assert cd.lengths == pytest.approx((2.0, 2.0))


def test_crossings_along_one_segment_are_ordered_and_labelled_by_arc_length() -> None:
    zigzag = [(0.5, 1, 1), (1.5, -1, 1), (2.5, 1, -3), (3.5, -1, 5)]
    cd = from_curves([[(0, 0, 0), (4, 0, 0)], zigzag])
    assert words(cd.diagram) == [["U1", "O2", "U3"], ["O1", "U2", "O3"]]
    xs = [cd.crossings[c].position[0] for c in (1, 2, 3)]
    assert xs == pytest.approx([1.0, 2.0, 3.0])
    assert [cd.crossings[c].passages[0].arc_length for c in (1, 2, 3)] == pytest.approx([1.0, 2.0, 3.0])


def test_crossings_closer_than_rounding_are_ordered_exactly() -> None:
    # strand 2 dips 1e-17 below strand 1: two crossings whose parameters round to the same float
    near = from_curves([[(-1, 0, 0), (1, 0, 0)], [(0, 1, 1), (0, -1e-17, 1), (1, 1, -1)]])
    far = from_curves([[(-1, 0, 0), (1, 0, 0)], [(0, 1, 1), (0.5, -0.5, 1), (1, 1, -1)]])
    assert len(near.diagram) == 2
    assert near.diagram == far.diagram
    assert words(near.diagram) == [["U1", "U2"], ["O1", "O2"]]
    assert near.crossings[1].over.segment == 0 and near.crossings[2].over.segment == 1
    # ... and 1e-17 above it, there is no crossing at all
    assert len(from_curves([[(-1, 0, 0), (1, 0, 0)], [(0, 1, 1), (0, 1e-17, 1), (1, 1, -1)]]).diagram) == 0


def test_order_along_a_segment_is_exact_where_floats_invert_it() -> None:
    # three straight strands meeting in a triangle of size ~1e-17; in floating point the parameters of
    # the two crossings on strand 1 come out in the wrong order (found by search), exactly they do not
    lines = [
        [(-1.3, 0.1, 0.0), (1.7, -0.2, 0.0)],
        [(0.07755562177084796, 1.0, 1.0), (0.49519754444553576, -1.0, 1.0)],
        [(0.34034372540271296, 0.9401117494846378, -1.0), (0.25742128490452976, -1.0598882505153622, -1.0)],
    ]

    def exact_t(s: int, r: int) -> Fraction:
        (ax, ay, _), (bx, by, _) = [tuple(map(Fraction, p)) for p in lines[s]]
        (cx, cy, _), (dx, dy, _) = [tuple(map(Fraction, p)) for p in lines[r]]
        o3 = (cx - ax) * (dy - ay) - (cy - ay) * (dx - ax)
        o4 = (cx - bx) * (dy - by) - (cy - by) * (dx - bx)
        return o3 / (o3 - o4)

    def float_t(s: int, r: int) -> float:
        (ax, ay, _), (bx, by, _) = lines[s]
        (cx, cy, _), (dx, dy, _) = lines[r]
        o3 = (cx - ax) * (dy - ay) - (cy - ay) * (dx - ax)
        o4 = (cx - bx) * (dy - by) - (cy - by) * (dx - bx)
        return o3 / (o3 - o4)

    assert (float_t(0, 1) < float_t(0, 2)) != (exact_t(0, 1) < exact_t(0, 2))  # the trap is real
    cd = from_curves(lines)
    assert len(cd.diagram) == 3 and is_planar(cd.diagram)
    for s, strand in enumerate(cd.diagram.strands):
        met = []
        for p in strand.passages:
            g = cd.crossings[p.label]
            met.append(g.under.strand if g.over.strand == s else g.over.strand)
        assert met == sorted((r for r in range(3) if r != s), key=lambda r: exact_t(s, r))


def test_no_crossings_gives_a_signed_empty_diagram() -> None:
    cd = from_curves([[(0, 0, 0), (1, 0, 0)], [(0, 1, 0), (1, 1, 0)]], closed=[False, False])
    assert len(cd.diagram) == 0 and cd.diagram.is_signed
    assert dict(cd.crossings) == {}
    assert cd.diagram == Diagram([[], []])


def test_ends_and_closed_flags_reach_the_diagram() -> None:
    cd = from_curves(
        [[(-1, 0, 0), (1, 0, 0)], [(0, -1, 1), (0, 1, 1)], trefoil(30) + [10, 0, 0]],
        closed=[False, False, True],
        ends=[(End.OUT_OF_VIEW, "free"), None, None],
    )
    s0, s1, s2 = cd.diagram.strands
    assert (s0.head, s0.tail, s0.closed) == (End.OUT_OF_VIEW, End.FREE, False)
    assert (s1.head, s1.tail) == (End.FREE, End.FREE)
    assert s2.closed and len(s2) == 6


def test_geometry_at_maps_diagram_positions_to_geometry() -> None:
    cd = from_curves([trefoil()], closed=True)
    for i, p in enumerate(cd.diagram.strands[0].passages):
        g = cd.geometry_at((0, i))
        c = cd.crossings[p.label]
        assert g == (c.over if p.over else c.under)
    assert [cd.geometry_at((0, i)).arc_length for i in range(6)] == sorted(
        g.arc_length for c in cd.crossings.values() for g in (c.over, c.under)
    )


def test_curve_diagram_is_immutable_and_hashable() -> None:
    a = from_curves([trefoil(50)], closed=True)
    b = from_curves([trefoil(50)], closed=True)
    assert a == b and hash(a) == hash(b)
    with pytest.raises(TypeError):
        a.crossings[1] = a.crossings[2]  # type: ignore[index]
    with pytest.raises(GeometryError, match="exactly the crossings"):
        CurveDiagram(a.diagram, {1: a.crossings[1]}, a.lengths)


def test_arc_length_is_measured_in_3d_in_input_units() -> None:
    pts = np.array([(-1, 0, 0), (1, 0, 3)], dtype=float)
    cd = from_curves([pts, [(0, -1, 5), (0, 1, 5)]])
    g = cd.crossings[1].under
    assert g.arc_length == pytest.approx(math.hypot(1, 1.5))
    assert g.z == pytest.approx(1.5)
    scaled = from_curves([pts * 2, [(0, -2, 10), (0, 2, 10)]])
    assert scaled.crossings[1].under.arc_length == pytest.approx(2 * g.arc_length)


@pytest.mark.parametrize("cell_size", [0.01, 0.3, 1.0, 1000.0])
def test_cell_size_changes_only_speed(cell_size: float) -> None:
    rng = np.random.default_rng(5)
    curves = [random_walk(300, rng), random_walk(200, rng, start=np.array([2.0, 0.0, 0.0]))]
    assert from_curves(curves, cell_size=cell_size) == from_curves(curves)


def test_long_segments_among_short_ones_match_brute_force() -> None:
    # a few long segments take the direct path instead of the grid; all must still be found
    rng = np.random.default_rng(11)
    walk = random_walk(1500, rng)
    lo, hi = walk.min(axis=0), walk.max(axis=0)
    lo, hi = lo - 1.0, hi + 1.0  # corners away from the walk, so no vertex lies on a spoke
    spokes = np.array([[lo[0], lo[1], 9.0], [hi[0], hi[1], -9.0], [hi[0], lo[1], 9.5], [lo[0], hi[1], -5.5]])
    cd = from_curves([walk, spokes])

    # brute force over all pairs, vectorised: segment k of strand s is (points[k], points[k + 1])
    a = np.concatenate([walk[:-1], spokes[:-1]])[:, :2]
    b = np.concatenate([walk[1:], spokes[1:]])[:, :2]
    strand = np.repeat([0, 1], [len(walk) - 1, len(spokes) - 1])
    index = np.concatenate([np.arange(len(walk) - 1), np.arange(len(spokes) - 1)])
    i, j = np.triu_indices(len(a), k=1)
    apart = (strand[i] != strand[j]) | (np.abs(index[i] - index[j]) > 1)
    i, j = i[apart], j[apart]

    def orient(p, q, r):
        return (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])

    hit = (orient(a[i], b[i], a[j]) * orient(a[i], b[i], b[j]) < 0) & (
        orient(a[j], b[j], a[i]) * orient(a[j], b[j], b[i]) < 0
    )
    assert len(cd.diagram) == int(hit.sum())
    assert {(int(strand[x]), int(index[x]), int(strand[y]), int(index[y])) for x, y in zip(i[hit], j[hit])} == {
        tuple(sorted([(g.over.strand, g.over.segment), (g.under.strand, g.under.segment)])[0])
        + tuple(sorted([(g.over.strand, g.over.segment), (g.under.strand, g.under.segment)])[1])
        for g in cd.crossings.values()
    }
    assert sum(1 for g in cd.crossings.values() if 1 in (g.over.strand, g.under.strand)) > 50
    assert is_planar(cd.diagram)


# -- properties of random walks -----------------------------------------------------------------------


@st.composite
def walks(draw: st.DrawFn, *, max_strands: int = 3, max_points: int = 40) -> dict:
    """Random 3D walks, one per strand, from a seed; shrinks toward fewer strands and fewer points."""
    n = draw(st.integers(1, max_strands))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    curves, closed, ends = [], [], []
    for _ in range(n):
        is_closed = draw(st.booleans())
        k = draw(st.integers(3 if is_closed else 2, max_points))
        curves.append(random_walk(k, rng, start=rng.uniform(-2, 2, size=3)))
        closed.append(is_closed)
        ends.append(None if is_closed else (draw(st.sampled_from(End)), draw(st.sampled_from(End))))
    return {"curves": curves, "closed": closed, "ends": ends}


@given(walks())
def test_random_walks_give_planar_diagrams(w: dict) -> None:
    cd = from_curves(w["curves"], closed=w["closed"], ends=w["ends"], z_tolerance=1e-12)
    assert is_planar(cd.diagram)
    assert cd.diagram.crossings == tuple(range(1, len(cd.diagram) + 1))


@given(walks())
def test_random_walks_find_every_crossing_with_its_sign(w: dict) -> None:
    cd = from_curves(w["curves"], closed=w["closed"], ends=w["ends"], z_tolerance=1e-12)
    assert found_crossings(cd) == brute_crossings(w["curves"], w["closed"])


@given(walks())
def test_passage_geometry_lies_on_the_curve_in_strand_order(w: dict) -> None:
    cd = from_curves(w["curves"], closed=w["closed"], ends=w["ends"], z_tolerance=1e-12)
    for s, strand in enumerate(cd.diagram.strands):
        geo = [cd.geometry_at((s, i)) for i in range(len(strand))]
        arcs = [g.arc_length for g in geo]
        assert all(x < y for x, y in zip(arcs, arcs[1:]))
        assert [g.segment for g in geo] == sorted(g.segment for g in geo)
        for p, g in zip(strand.passages, geo):
            assert g.strand == s
            x, y, z = point_at(w["curves"][s], w["closed"][s], g.arc_length)
            assert cd.crossings[p.label].position == pytest.approx((x, y), abs=1e-9)
            assert g.z == pytest.approx(z, abs=1e-9)
            assert math.hypot(*g.tangent) == pytest.approx(1.0)
    seen = [cd.crossings[c].passages[0] for c in cd.diagram.crossings]
    assert seen == sorted(seen, key=lambda g: (g.strand, g.arc_length))


@given(walks())
def test_reflecting_y_flips_every_sign(w: dict) -> None:
    cd = from_curves(w["curves"], closed=w["closed"], ends=w["ends"], z_tolerance=1e-12)
    flipped = from_curves([c * [1, -1, 1] for c in w["curves"]], closed=w["closed"], ends=w["ends"], z_tolerance=1e-12)
    assert flipped.diagram.strands == cd.diagram.strands
    assert signs(flipped.diagram) == {c: -v for c, v in signs(cd.diagram).items()}


@given(walks())
def test_mirroring_z_gives_the_mirror_diagram(w: dict) -> None:
    cd = from_curves(w["curves"], closed=w["closed"], ends=w["ends"], z_tolerance=1e-12)
    mirrored = from_curves([c * [1, 1, -1] for c in w["curves"]], closed=w["closed"], ends=w["ends"], z_tolerance=1e-12)
    assert mirrored.diagram == cd.diagram.mirror()


@given(walks(), st.data())
def test_reversing_a_strand_reverses_it_in_the_diagram(w: dict, data: st.DataObject) -> None:
    cd = from_curves(w["curves"], closed=w["closed"], ends=w["ends"], z_tolerance=1e-12)
    s = data.draw(st.integers(0, len(w["curves"]) - 1))
    curves = [c[::-1] if k == s else c for k, c in enumerate(w["curves"])]
    ends = [e[::-1] if k == s and e is not None else e for k, e in enumerate(w["ends"])]
    rev = from_curves(curves, closed=w["closed"], ends=ends, z_tolerance=1e-12)
    assert rev.diagram.canonical() == cd.diagram.reverse([s]).canonical()


@given(walks(max_strands=2), st.floats(0, 2 * math.pi), st.floats(-100, 100), st.floats(-100, 100))
def test_rigid_motions_of_the_plane_keep_the_diagram(w: dict, angle: float, dx: float, dy: float) -> None:
    cd = from_curves(w["curves"], closed=w["closed"], ends=w["ends"], z_tolerance=1e-12)
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    moved = from_curves(
        [p @ rot.T + [dx, dy, 0] for p in w["curves"]], closed=w["closed"], ends=w["ends"], z_tolerance=1e-12
    )
    assert moved.diagram.canonical() == cd.diagram.canonical()


# -- exact degeneracy detection on an integer grid --------------------------------------------------------


def exact_verdict(curves: list[list[tuple[int, int, int]]], closed: list[bool]) -> dict | None:
    """None when the input is degenerate (per the module's list), else the crossings as found_crossings
    gives them, all decided in exact rational arithmetic by plain loops."""
    segs = []
    for s, pts in enumerate(curves):
        n = len(pts)
        if n < (3 if closed[s] else 2):
            return None
        mine = [(k, pts[k], pts[(k + 1) % n]) for k in range(n if closed[s] else n - 1) if pts[k] != pts[(k + 1) % n]]
        if len(mine) < (3 if closed[s] else 1):
            return None
        for _k, a, b in mine:
            if a[:2] == b[:2]:
                return None  # vertical
        for i in range(len(mine) if closed[s] else len(mine) - 1):
            (_, a, v), (_, _, c) = mine[i], mine[(i + 1) % len(mine)]
            cross = (v[0] - a[0]) * (c[1] - a[1]) - (v[1] - a[1]) * (c[0] - a[0])
            if cross == 0 and (a[0] - v[0]) * (c[0] - v[0]) + (a[1] - v[1]) * (c[1] - v[1]) > 0:
                return None  # folds back
        for i, (k, a, b) in enumerate(mine):
            nxt = mine[(i + 1) % len(mine)][0] if (closed[s] or i + 1 < len(mine)) else None
            segs.append((s, k, a, b, nxt))

    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    def on(p, a, b):
        return (
            orient(a, b, p) == 0
            and min(a[0], b[0]) <= p[0] <= max(a[0], b[0])
            and min(a[1], b[1]) <= p[1] <= max(a[1], b[1])
        )

    out = {}
    points: dict[tuple, tuple] = {}
    for x in range(len(segs)):
        for y in range(x + 1, len(segs)):
            s1, k1, a, b, n1 = segs[x]
            s2, k2, c, d, n2 = segs[y]
            if s1 == s2 and (n1 == k2 or n2 == k1):
                continue
            if on(c, a, b) or on(d, a, b) or on(a, c, d) or on(b, c, d):
                return None  # touching, or collinear and overlapping
            o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
            if o1 * o2 < 0 and o3 * o4 < 0:
                t = Fraction(o3, o3 - o4)
                u = Fraction(o1, o1 - o2)
                where = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
                for seg in ((s1, k1), (s2, k2)):
                    if (seg, where) in points:
                        return None  # three segments through one point
                    points[(seg, where)] = True
                z1, z2 = a[2] + t * (b[2] - a[2]), c[2] + u * (d[2] - c[2])
                if z1 == z2:
                    return None
                over, under = ((s1, k1), (s2, k2)) if z1 > z2 else ((s2, k2), (s1, k1))
                dir1, dir2 = (b[0] - a[0], b[1] - a[1]), (d[0] - c[0], d[1] - c[1])
                o, u_ = (dir1, dir2) if z1 > z2 else (dir2, dir1)
                out[(over, under)] = 1 if o[0] * u_[1] - o[1] * u_[0] > 0 else -1
    return out


grid_point = st.tuples(st.integers(0, 4), st.integers(0, 4), st.integers(0, 3))


@given(
    st.lists(st.tuples(st.lists(grid_point, min_size=2, max_size=6), st.booleans()), min_size=1, max_size=2),
)
def test_integer_grid_curves_raise_exactly_when_degenerate(spec: list) -> None:
    curves = [pts for pts, _ in spec]
    closed = [c for _, c in spec]
    verdict = exact_verdict(curves, closed)
    if verdict is None:
        with pytest.raises(GeometryError):
            from_curves(curves, closed=closed)
    else:
        cd = from_curves(curves, closed=closed)
        assert found_crossings(cd) == verdict
        assert is_planar(cd.diagram)


# -- degenerate input -----------------------------------------------------------------------------------


H = [(-1, 0, 0), (1, 0, 0)]  # a horizontal strand through the origin


def test_fewer_than_two_points() -> None:
    with pytest.raises(GeometryError, match=r"strand 1 has 1 point\(s\); an open strand needs at least 2"):
        from_curves([[(0, 0, 0)]])
    with pytest.raises(GeometryError, match=r"strand 2 has 2 point\(s\); a closed strand needs at least 3"):
        from_curves([H, [(0, 0, 1), (1, 1, 1)]], closed=[False, True])
    with pytest.raises(GeometryError, match=r"strand 1 has 1 distinct point\(s\)"):
        from_curves([[(1, 2, 3), (1, 2, 3), (1, 2, 3)]])
    with pytest.raises(GeometryError, match=r"strand 1 has 2 distinct point\(s\) in a row; a closed strand needs 3"):
        from_curves([[(0, 0, 0), (1, 0, 0), (1, 0, 0), (0, 0, 0)]], closed=True)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_points(bad: float) -> None:
    with pytest.raises(GeometryError, match=r"strand 2, vertex 2 is not finite"):
        from_curves([H, [(0, 0, 0), (1, bad, 0), (2, 0, 0)]])


def test_coordinates_too_large() -> None:
    with pytest.raises(GeometryError, match=r"strand 1, vertex 2 has a coordinate beyond 1e\+150 .* rescale"):
        from_curves([[(0, 0, 0), (1e200, 0, 0)]])


def test_wrong_shape() -> None:
    with pytest.raises(GeometryError, match=r"^strand 2: expected points of shape \(n, 3\), got \(5, 2\)$"):
        from_curves([H, np.zeros((5, 2))])
    with pytest.raises(GeometryError, match=r"strand 1: expected points of shape \(n, 3\), got \(3,\); to pass one"):
        from_curves([(0, 0, 0), (1, 1, 1)])
    with pytest.raises(GeometryError, match=r"one array of shape \(4, 3\); to pass one strand, wrap it in a list"):
        from_curves(np.zeros((4, 3)))
    with pytest.raises(GeometryError, match=r"strand 1: the points could not be read as numbers"):
        from_curves([[(0, 0, "a"), (1, 1, 1)]])
    with pytest.raises(GeometryError, match=r"strand 1: the points could not be read as numbers"):
        from_curves([[(0, 0, 0), (1, 1)]])


def test_vertical_segment() -> None:
    with pytest.raises(GeometryError, match=r"strand 1, segment 2 \(vertices 2-3\) is vertical"):
        from_curves([[(0, 0, 0), (1, 1, 0), (1, 1, 2), (2, 0, 0)]])


def test_collinear_overlapping_segments() -> None:
    with pytest.raises(
        GeometryError,
        match=r"^strand 1, segment 1 \(vertices 1-2\) and strand 2, segment 1 \(vertices 1-2\) overlap along a line",
    ):
        from_curves([H, [(0.5, 0, 1), (2, 0, 1)]])
    with pytest.raises(
        GeometryError, match=r"segment 1 \(vertices 1-2\) and strand 1, segment 5 \(vertices 5-6\) overlap"
    ):
        from_curves([[(0, 0, 0), (2, 0, 0), (2, 1, 0), (3, 1, 0), (3, 0, 1), (1, 0, 1)]])


def test_strand_folding_back() -> None:
    with pytest.raises(GeometryError, match=r"strand 1 folds back on itself at vertex 2 \(1, 0\)"):
        from_curves([[(0, 0, 0), (1, 0, 0), (0.5, 0, 1)]])
    with pytest.raises(GeometryError, match=r"folds back on itself at vertex 1"):
        from_curves([[(0, 0, 0), (1, 0, 0), (2, 1, 0), (2, 0, 0)]], closed=True)


def test_vertex_on_another_segment() -> None:
    with pytest.raises(
        GeometryError, match=r"strand 2, vertex 2 at \(0, 0\) lies on strand 1, segment 1 \(vertices 1-2\)"
    ):
        from_curves([H, [(0, 1, 1), (0, 0, 1), (1, 1, 1)]])
    with pytest.raises(GeometryError, match=r"strand 2, vertex 1 at \(0\.25, 0\) lies on strand 1, segment 1"):
        from_curves([H, [(0.25, 0, 1), (0, 1, 1)]])
    # two strands sharing a point
    with pytest.raises(GeometryError, match=r"vertex 1 at \(1, 0\) lies on"):
        from_curves([H, [(1, 0, 1), (2, 1, 1)]])
    # a strand through its own earlier vertex, and a closed strand through its own closing segment
    with pytest.raises(GeometryError, match=r"strand 1, vertex \d at \(1, 0\) lies on strand 1"):
        from_curves([[(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (1, 0, 1), (2, -1, 1)]])
    square = [(0, 0, 0), (2, 0, 0), (2, 2, 0), (0, 2, 0)]
    with pytest.raises(
        GeometryError, match=r"strand 2, vertex 2 at \(0, 1\) lies on strand 1, segment 4 \(vertices 4-1\)"
    ):
        from_curves([square, [(-1, 1, 1), (0, 1, 1)]], closed=[True, False])


def test_three_segments_through_one_point() -> None:
    diag_a = [(-1, -1, 1), (1, 1, 1)]
    diag_b = [(-1, 1, 2), (1, -1, 2)]
    with pytest.raises(GeometryError, match=r"three segments pass through one point \(0, 0\): strand 1, segment 1"):
        from_curves([H, diag_a, diag_b])


def test_crossing_closer_than_the_tolerance_in_z() -> None:
    with pytest.raises(
        GeometryError, match=r"^strands 1 and 2 cross at \(0\.31, 0\.2\) with \|dz\| = 0 < tolerance 1e-06 "
    ):
        from_curves([[(0, 0.2, 0.5), (1, 0.2, 0.5)], [(0.31, 0, 0.5), (0.31, 1, 0.5)]])
    with pytest.raises(GeometryError, match=r"strand 1 crosses itself at \(1, 0\) with \|dz\| = 5e-07 < tolerance"):
        from_curves([[(0, 0, 0), (2, 0, 0), (2, 1, 0), (1, 1, 5e-7), (1, -1, 5e-7)]])
    cd = from_curves([[(0, 0, 0), (2, 0, 0), (2, 1, 0), (1, 1, 5e-7), (1, -1, 5e-7)]], z_tolerance=1e-7)
    assert words(cd.diagram) == [["U1", "O1"]]


def test_bad_options() -> None:
    with pytest.raises(GeometryError, match="at least one strand"):
        from_curves([])
    with pytest.raises(GeometryError, match="z_tolerance must be a positive finite number, got 0"):
        from_curves([H], z_tolerance=0)
    with pytest.raises(GeometryError, match="cell_size must be None or a positive finite number"):
        from_curves([H], cell_size=-1.0)
    with pytest.raises(GeometryError, match=r"closed: expected one flag per strand \(1\), got 2"):
        from_curves([H], closed=[False, True])
    with pytest.raises(GeometryError, match=r"ends: expected one \(head, tail\) pair or None per strand"):
        from_curves([H], ends=[None, None])
    with pytest.raises(GeometryError, match=r"strand 1: the tail end must be an End or one of 'free', 'out_of_view'"):
        from_curves([H], ends=[("free", "lost")])
    with pytest.raises(GeometryError, match=r"ends: strand 1 needs a \(head, tail\) pair or None"):
        from_curves([H], ends=["free"])
    with pytest.raises(GeometryError, match="strand 1 is closed, so it has no ends"):
        from_curves([trefoil(20)], closed=True, ends=[(End.OUT_OF_VIEW, End.FREE)])


def test_passage_values_are_plain_python_types() -> None:
    g = from_curves([H, [(0, -1, 1), (0, 1, 1)]]).crossings[1]
    assert type(g.over.strand) is int and type(g.over.segment) is int and type(g.over.arc_length) is float
    assert type(g.position[0]) is float and isinstance(g.sign, Sign)
    assert from_curves([H, [(0, -1, 1), (0, 1, 1)]]).diagram.strands[1].passages == (Passage(1, True),)
