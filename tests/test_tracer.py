"""The tracing decoder and pipeline on rope maps made from known ropes (tests/paint.py), and the true maps."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from paint import loop_rope, paint, random_painted, two_ropes

from knotcore.diagram import End
from perception.decoder import DecodeResult
from perception.errors import PerceptionError
from perception.oracle import OracleRopeMaps
from perception.rope_maps import RopeMaps, direction_map, doubled_angle, overlap_map
from perception.scene import Scene
from perception.trace_pipeline import TracePipeline
from perception.tracer import (
    RETRACE_SETTINGS,
    TraceDecoder,
    _Field,
    _Piece,
    _slivers,
    _without_kinks,
    _without_slivers,
    find_starts,
)


def _maps(p) -> RopeMaps:
    return RopeMaps.from_truth(p.scene, p.mask, overlap_map(p.scene, p.mask.shape), p.ends)


def _same(result: DecodeResult, truth: Scene) -> bool:
    return result.scene is not None and result.scene.diagram.canonical() == truth.diagram.canonical()


def _clear(scene: Scene, gap: float = 1.5) -> bool:
    """No rope comes within ``gap`` widths of rope (itself included, beyond 4 widths of arc) away from a
    crossing, no bend is sharper than a quarter turn per two widths, and no passage turns by more than 35
    degrees under the other: random curves make hairpins whose legs touch and loops whose tip hides under
    another rope, which the tracer does not follow (docs/perception.md, its limits)."""
    pts, arcs, ids = [], [], []
    for k, rope in enumerate(scene.ropes):
        p = rope.polyline
        cum = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
        keep = np.searchsorted(cum, np.arange(0.0, cum[-1], 3.0))
        pts.append(p[keep]), arcs.append(cum[keep]), ids.append(np.full(len(keep), k))
    width = max(rope.width for rope in scene.ropes)
    for q in pts:  # and no bend sharper than a quarter turn per two widths (a rope is not that limp)
        t = np.diff(q, axis=0)
        ang = np.unwrap(np.arctan2(t[:, 1], t[:, 0]))
        k = max(1, int(2 * width / 3.0))
        if len(ang) > k and np.abs(ang[k:] - ang[:-k]).max() > np.pi / 2:
            return False
    for c in scene.crossings.values():  # nor a passage that turns by more than 35 degrees under the other
        for q in (c.over, c.under):
            poly = scene.ropes[q.strand].polyline
            cum = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(poly, axis=0).T))])
            a0, a1 = q.arc_length - 1.5 * width, q.arc_length + 1.5 * width
            pa = [np.interp(t, cum, poly[:, k]) for t in (a0, q.arc_length, a1) for k in (0, 1)]
            u, v = np.subtract(pa[2:4], pa[0:2]), np.subtract(pa[4:6], pa[2:4])
            cos = float(u @ v) / max(1e-9, float(np.hypot(*u) * np.hypot(*v)))
            if cos < np.cos(np.radians(35.0)):
                return False
    p, a, r = np.vstack(pts), np.concatenate(arcs), np.concatenate(ids)
    d = np.hypot(p[:, None, 0] - p[None, :, 0], p[:, None, 1] - p[None, :, 1])
    far = (r[:, None] != r[None, :]) | (np.abs(a[:, None] - a[None, :]) > 4 * width)
    close = far & (d < gap * width)
    centres = np.array([c.centre for c in scene.crossings.values()]).reshape(-1, 2)
    if len(centres):
        near = np.hypot(p[:, None, 0] - centres[None, :, 0], p[:, None, 1] - centres[None, :, 1]).min(1) < 3 * width
        close &= ~near[:, None] & ~near[None, :]
    return not close.any()


def _scenes(kind: str, seed: int, want: int) -> list:
    return random_painted(kind, seed, want, keep=_clear)


# ---------------------------------------------------------------------- the maps
def test_doubled_angle_ignores_the_sense():
    t = np.array([[1.0, 0.0], [0.0, 2.0], [1.0, 1.0], [-1.0, -1.0]])
    d = doubled_angle(t)
    assert np.allclose(d, [[1, 0], [-1, 0], [0, 1], [0, 1]])
    assert np.allclose(doubled_angle(-t), d)


def test_direction_map_follows_the_upper_passage():
    a = np.array([[20.0, 100.0, 0.0], [300.0, 100.0, 0.0]])  # horizontal, below
    b = np.array([[150.0, 20.0, 1.0], [150.0, 200.0, 1.0]])  # vertical, above
    scene = Scene.from_polylines([a, b], widths=[10.0, 10.0])
    d = direction_map(scene, (320, 640))
    assert np.allclose(d[100, 60], [1, 0, 1]) and np.allclose(d[60, 150], [-1, 0, 1])
    assert np.allclose(d[100, 150], [-1, 0, 1])  # the crossing shows the vertical (over) rope
    assert d[250, 400, 2] == 0
    scene2 = Scene.from_polylines([a * [1, 1, 0] + [0, 0, 2], b * [1, 1, 0]], widths=[10.0, 10.0])
    assert np.allclose(direction_map(scene2, (320, 640))[100, 150], [1, 0, 1])


def test_rope_maps_check_their_shapes():
    z = np.zeros((4, 6), np.float32)
    with pytest.raises(PerceptionError, match="direction map"):
        RopeMaps(z, np.zeros((4, 6, 3)), z, z)
    with pytest.raises(PerceptionError, match="ends map"):
        RopeMaps(z, np.zeros((4, 6, 2)), z, np.zeros((4, 5)))
    pic = RopeMaps(z, np.zeros((4, 6, 2)), z, z).picture()
    assert pic.shape == (4, 6, 3) and pic.dtype == np.uint8 and not pic.any()


# ---------------------------------------------------------------------- the decoder
def test_loop_is_traced_exactly():
    p = paint([loop_rope()])
    r = TraceDecoder()(_maps(p))
    assert _same(r, p.scene) and not r.warnings, (r.scene and r.scene.code, r.warnings)
    assert r.scene.code == "U1- O1-" and r.scene.source == "tracer"
    assert r.details["unexplained"] == () and r.details["untraced"] == ()  # it holds what it draws
    st = r.scene.diagram.strands[0]
    assert (st.head, st.tail) == (End.FREE, End.FREE)
    rope = r.scene.ropes[0]
    assert abs(rope.width - 10.0) < 2.5
    assert abs(rope.length - p.scene.ropes[0].length) < 0.05 * p.scene.ropes[0].length
    truth, got = p.scene.crossings[1], r.scene.crossings[1]
    assert np.hypot(truth.centre[0] - got.centre[0], truth.centre[1] - got.centre[1]) < 4.0


def test_rope_that_encloses_what_no_crossing_bounds_is_reported():
    """A rope that curls round and rests its end against itself encloses table that its diagram (0 crossings)
    bounds not: the reading is in doubt, as one of a crossing traced as two passages that touch would be."""
    lead = np.column_stack([np.linspace(560, 380, 100), np.linspace(60, 200, 100)])
    a = np.radians(np.linspace(0, 350, 300))
    curl = np.column_stack([320 + 60 * np.cos(a), 200 + 60 * np.sin(a)])
    r = TraceDecoder()(_maps(paint([np.column_stack([np.vstack([lead, curl[1:]]), np.zeros(399)])])))
    assert r.scene is not None and len(r.scene.diagram) == 0
    assert len(r.details["unexplained"]) == 1
    x, y = r.details["unexplained"][0]
    assert np.hypot(x - 320, y - 200) < 10  # the curl's inside
    assert any("encloses the table" in w for w in r.warnings)


def _curl(radius: float) -> np.ndarray:
    """A straight rope along y = 160 that goes once round a circle of ``radius`` px on the way (its
    centreline crosses itself where the circle leaves the line)."""
    a = np.linspace(0.0, 2 * np.pi, 60)
    ring = np.column_stack([300 + radius * np.sin(a) + a * 1.5, 160 - radius + radius * np.cos(a)])
    line = np.vstack([np.column_stack([np.linspace(100, 298, 60), np.full(60, 160.0)]), ring,
                      np.column_stack([np.linspace(312, 500, 60), np.full(60, 160.0)])])  # fmt: skip
    return np.column_stack([line, np.linspace(0.0, 1.0, len(line))])


@pytest.mark.parametrize("radius, cut", [(3.0, True), (8.0, False)])
def test_loops_shorter_than_a_rope_can_make_are_cut_out(radius, cut):
    """A loop of 2 pi 3 px on a rope 10 px wide (under pi widths) is a waver of the trace, not rope: cut out;
    one of 2 pi 8 px is kept."""
    line = _curl(radius)
    scene = Scene.from_polylines([line], widths=[10.0])
    assert len(scene.diagram) == 1
    got = _without_kinks([line], scene, np.pi)
    if not cut:
        assert got is None
        return
    assert len(Scene.from_polylines(got, widths=[10.0]).diagram) == 0
    assert got[0][0].tolist() == line[0].tolist() and got[0][-1].tolist() == line[-1].tolist()
    assert 20 < len(line) - len(got[0]) < 60  # the loop's vertices, between its two passages


def _across(points: list[tuple[float, float]]) -> list[np.ndarray]:
    """A straight rope along y = 160 (height 0) and one through ``points`` (height 1), both 10 px wide."""
    line = np.column_stack([np.linspace(100, 500, 81), np.full(81, 160.0), np.zeros(81)])
    other = np.array([(x, y, 1.0) for x, y in points])
    return [line, other]


def _scene(polylines: list[np.ndarray]) -> Scene:
    return Scene.from_polylines(polylines, widths=[10.0, 10.0])


@pytest.mark.parametrize(
    "points, crossings, left",
    [
        # wavers back across the rope it crosses, 6 px on: three crossings where the rope makes one
        ([(250, 100), (290, 161), (296, 158.5), (302, 161.5), (340, 230)], 3, 1),
        # runs beside it and wavers onto it for 8 px: two crossings where the rope makes none
        ([(150, 165), (290, 165), (294, 159), (302, 159), (306, 165), (450, 165)], 2, 0),
        # a lens 100 px long and 30 px deep: the rope crosses twice
        ([(200, 130), (250, 160.5), (300, 190), (350, 159.5), (400, 130)], 2, 2),
        # two crossings 12 px apart, the lens 7 px deep (on average 0.35 widths): a rope can lie so
        ([(200, 150), (290, 159), (297, 167), (304, 159), (400, 150)], 2, 2),
    ],
)
def test_slivers_no_rope_makes_are_undone(points, crossings, left):
    """A lens at most 1.5 rope widths long and on average under a quarter width deep is a trace's waver:
    one of its stretches is made straight, which removes its two crossings; wider lenses are rope."""
    polylines = _across(points)
    scene = _scene(polylines)
    assert len(scene.crossings) == crossings
    got = _without_slivers(polylines, scene, 1.5, 0.25, _scene)
    if left == crossings:
        assert got is None and _slivers(scene, 1.5, 0.25) == []
        return
    lines, after = got
    assert len(after.crossings) == left
    assert len(_scene(lines).crossings) == left  # the scene returned is the lines' own
    for before, now in zip(polylines, lines):  # the ends stay where they were
        assert now[0].tolist() == before[0].tolist() and now[-1].tolist() == before[-1].tolist()


def test_a_sliver_of_a_rope_with_itself_is_undone():
    """A rope that comes back beside itself after a wide turn and wavers 3 px across itself: both crossings
    are of the same rope, on two stretches far apart along it."""
    out = [(x, 160.0) for x in np.linspace(100, 400, 61)]
    turn = [(400 + 40 * np.sin(a), 200 - 40 * np.cos(a)) for a in np.linspace(0.1, np.pi - 0.1, 20)]
    back = [(390, 235.0), (310, 165.0), (306, 157.0), (298, 157.0), (294, 165.0), (120, 165.0)]
    line = np.array([(x, y, 0.0) for x, y in out + turn + back])
    line[61:, 2] = 1.0
    scene = Scene.from_polylines([line], widths=[10.0])
    assert len(scene.crossings) == 2
    got = _without_slivers([line], scene, 1.5, 0.25, lambda q: Scene.from_polylines(q, widths=[10.0]))
    assert got is not None and len(got[1].crossings) == 0


def test_a_sliver_is_kept_where_undoing_it_would_remove_other_crossings():
    """The straightened stretch must remove exactly the sliver's two crossings: when every try removes
    others as well (or none), the sliver stays."""
    polylines = _across([(150, 165), (290, 165), (294, 159), (302, 159), (306, 165), (450, 165)])
    scene = _scene(polylines)
    assert _without_slivers(polylines, scene, 1.5, 0.25, lambda q: _scene(polylines)) is None


def test_untraced_rope_is_reported():
    p = paint([loop_rope()])
    maps = _maps(p)
    rope = maps.rope.copy()
    cv2.circle(rope, (138, 104), 16, 1.0, -1)  # a blob of rope beside it (at (138, 84)) that no trace runs along
    r = TraceDecoder()(RopeMaps(rope, maps.direction, maps.overlap, maps.ends))
    assert len(r.details["untraced"]) == 1
    x, y = r.details["untraced"][0]
    assert np.hypot(x - 138, y - 108) < 8  # its part beyond the traced rope's reach
    assert any("lies on no traced rope" in w for w in r.warnings)
    far = maps.rope.copy()
    cv2.circle(far, (400, 40), 14, 1.0, -1)  # rope apart from the traced rope (a speck dropped) is not counted
    assert TraceDecoder()(RopeMaps(far, maps.direction, maps.overlap, maps.ends)).details["untraced"] == ()


def test_two_ropes_out_of_view():
    p = paint(two_ropes())
    r = TraceDecoder()(_maps(p))
    assert _same(r, p.scene), (p.scene.code, r.scene and r.scene.code, r.warnings)
    for st in r.scene.diagram.strands:
        assert (st.head, st.tail) == (End.OUT_OF_VIEW, End.OUT_OF_VIEW)


@pytest.mark.parametrize("kind, seed", [("one", 1), ("two-in", 2), ("two-out", 3)])
def test_random_scenes_traced_exactly(kind, seed):
    scenes = _scenes(kind, seed, 6)
    got = [TraceDecoder()(_maps(p)) for p in scenes]
    good = sum(_same(r, p.scene) for r, p in zip(got, scenes))
    assert good == len(scenes), [(p.scene.code, r.scene and r.scene.code, r.warnings) for r, p in zip(got, scenes)]
    assert sum(len(p.scene.crossings) for p in scenes) > 0


def test_a_rope_hidden_in_the_middle_is_joined():
    p = paint([loop_rope()])
    maps = _maps(p)
    rope = maps.rope.copy()
    rope[:, 590:620] = 0  # an object over the rope's right-hand part, away from the crossing
    hidden = RopeMaps(rope, maps.direction, maps.overlap, maps.ends)
    r = TraceDecoder()(hidden)
    assert _same(r, p.scene), (r.scene and r.scene.code, r.warnings)
    assert r.scene.diagram.n_strands == 1


def test_a_u_turn_hidden_under_an_object_is_joined():
    """Two loose ends 120 px apart, side by side and pointing the same way, are one rope bent under an object."""
    top = np.column_stack([np.linspace(60, 460, 100), np.full(100, 100.0)])
    a = np.linspace(-np.pi / 2, np.pi / 2, 60)
    bend = np.column_stack([460 + 60 * np.cos(a), 160 + 60 * np.sin(a)])
    bottom = np.column_stack([np.linspace(460, 60, 100), np.full(100, 220.0)])
    pts = np.vstack([top, bend[1:], bottom[1:]])
    p = paint([np.column_stack([pts, np.zeros(len(pts))])])
    maps = _maps(p)
    rope = maps.rope.copy()
    rope[:, 470:] = 0  # a box over the bend
    hidden = RopeMaps(rope, maps.direction, maps.overlap, maps.ends)
    r = TraceDecoder()(hidden)
    assert r.scene is not None and r.scene.diagram.n_strands == 1, r.warnings
    assert TraceDecoder(max_turn_join=90.0)(hidden).scene.diagram.n_strands == 2  # the old limit: two ropes


def _field(polylines: list[np.ndarray], size: tuple[int, int] = (320, 640), width: int = 9):
    """The tracer's view (:class:`perception.tracer._Field`) of ropes drawn as lines ``width`` px wide."""
    mask = np.zeros(size, np.uint8)
    for q in polylines:
        cv2.polylines(mask, [np.round(q).astype(np.int32)], False, 1, width)
    z = np.zeros(size)
    return _Field(mask.astype(bool), z, z, z.astype(bool), z.astype(bool))


def test_a_skipped_loop_is_spliced_back_into_its_trace():
    """A trace that took the other passage's way out of a crossing left the loop between the rope's two passes
    of it, traced from its middle and loose at both ends beside the trace: it goes back in there."""
    line = np.column_stack([np.linspace(20, 300, 95), np.full(95, 200.0)])  # start to start: whole
    a = np.linspace(0.15, 2 * np.pi - 0.15, 80)  # the loop above the line, its ends a few px off it
    loop = np.column_stack([160 + 50 * np.sin(a), 150 + 50 * np.cos(a)])
    loop = loop + [0.0, 200.0 - 6.0 - loop[0, 1]]
    pieces = [_Piece(line, False, False), _Piece(loop, True, True)]
    field = _field([line, loop])
    out = TraceDecoder()._splice_loops(pieces, field)
    assert len(out) == 1 and not (out[0].head_loose or out[0].tail_loose)
    pts = out[0].pts
    assert len(pts) == len(line) + len(loop) and np.allclose(pts[0], line[0]) and np.allclose(pts[-1], line[-1])
    mid = 0.5 * (loop[0] + loop[-1])
    k = int(np.argmin(np.hypot(*(line - mid).T)))  # entered where the line passes the loop's ends, at the end
    assert np.allclose(pts[k + 1], loop[0])  # whose way in continues the line's heading (rightwards)
    assert len(TraceDecoder(max_loop_gap=0)._join(pieces)[0]) == 2  # not spliced: two ropes


def test_a_rope_that_grazes_the_border_stays_one_rope():
    """The first trace stops at the border start where the rope touches the top edge; the second, finding it
    taken, runs on along the first and is lost there: joined at that spot, the first cut back to it."""
    first = np.column_stack([np.linspace(150, 300, 60), np.linspace(0, 150, 60)])  # from the border start
    second = np.column_stack([np.linspace(20, 150, 50), np.linspace(150, 2, 50)])
    second = np.vstack([second, first[1:4] + [0.0, 1.0]])  # ran along the first for three steps
    pieces = [_Piece(first, False, False), _Piece(second, False, True)]
    traces, dangling = TraceDecoder()._join(pieces, (640, 320))
    assert len(traces) == 1 and dangling == [False]
    joined = traces[0]
    assert np.allclose(joined[0], second[0]) and np.allclose(joined[-1], first[-1])
    back = np.diff(joined[:, 0]) < -1e-9  # no doubling back at the joint: x only grows along the joined rope
    assert not back.any()
    assert len(TraceDecoder(graze=0)._join(pieces, (640, 320))[0]) == 2


def test_a_thin_speck_with_an_end_blob_is_dropped():
    """A short stroke a third of the rope's width, which the end map marks as a rope end, is not rope."""
    p = paint([loop_rope()])
    maps = _maps(p)
    rope, ends, direction = maps.rope.copy(), maps.ends.copy(), maps.direction.copy()
    cv2.line(rope, (250, 290), (300, 290), 1.0, 3)
    direction[287:294, 248:303] = [1.0, 0.0]  # running along x
    cv2.circle(ends, (250, 290), 4, 1.0, -1)
    speck = RopeMaps(rope, direction, maps.overlap, ends)
    r = TraceDecoder()(speck)
    assert _same(r, p.scene), (r.scene and r.scene.code, r.warnings)
    assert TraceDecoder(thin=1.0)(speck).scene.diagram.n_strands == 2  # kept: a second rope


def test_two_ropes_whose_ends_the_end_map_hardly_marks_stay_two():
    """Two ropes end 80 px apart, facing each other, where the end map marks their ends below the threshold
    that starts a trace: the traces stop loose there. The mask ends there and the end map still says end, so
    they are not joined into one rope across the gap."""
    a = np.column_stack([np.linspace(100, 250, 40), np.full(40, 160.0), np.zeros(40)])
    b = np.column_stack([np.linspace(330, 540, 40), np.full(40, 160.0), np.zeros(40)])
    p = paint([a, b])
    maps = _maps(p)
    ends = maps.ends.copy()
    ends[:, 200:380] *= 0.6  # the two ends at the gap: marked, but weakly
    weak = RopeMaps(maps.rope, maps.direction, maps.overlap, ends)
    r = TraceDecoder(end_threshold=0.7)(weak)
    assert _same(r, p.scene), (r.scene and r.scene.code, r.warnings)
    assert TraceDecoder(end_threshold=0.7, cap_end=0)(weak).scene.diagram.n_strands == 1  # joined: one rope


def test_a_trace_that_stops_at_no_rope_end_is_listed_as_dangling():
    """The end map misses one end of a rope: the trace stops there loose, and the result names both of the
    rope's end points in ``details["dangling"]`` (a robot then looks again), beside the warning."""
    a = np.column_stack([np.linspace(100, 500, 80), np.full(80, 160.0), np.zeros(80)])
    p = paint([a])
    maps = _maps(p)
    assert TraceDecoder()(maps).details["dangling"] == ()
    ends = maps.ends.copy()
    ends[:, 420:] = 0.0  # the tail's end blob is gone
    r = TraceDecoder()(RopeMaps(maps.rope, maps.direction, maps.overlap, ends))
    assert r.scene is not None and len(r.scene.diagram) == 0
    (lost,) = r.details["dangling"]
    assert min(np.hypot(x - 500.0, y - 160.0) for x, y in lost) < 15.0
    assert any("may continue unseen" in w for w in r.warnings)


def test_mirror_image_flips_every_crossing():
    p = paint([loop_rope()])
    maps = _maps(p)
    flipped = RopeMaps(maps.rope[::-1], maps.direction[::-1] * [1, -1], maps.overlap[::-1], maps.ends[::-1])
    a, b = TraceDecoder()(maps).scene, TraceDecoder()(flipped).scene
    assert [int(a.diagram.sign(c)) for c in a.diagram.crossings] == [
        -int(b.diagram.sign(c)) for c in b.diagram.crossings
    ]


def test_no_rope_is_no_scene_with_a_reason():
    z = np.zeros((320, 640), np.float32)
    r = TraceDecoder()(RopeMaps(z, np.zeros((320, 640, 2), np.float32), z, z))
    assert r.scene is None and "no rope" in r.warnings[0]
    with pytest.raises(PerceptionError, match="RopeMaps"):
        TraceDecoder()(np.zeros((320, 640)))


def test_starts_are_ends_and_border_crossings():
    p = paint(two_ropes())
    starts = find_starts(p.mask > 0, p.ends)
    assert sorted(s.kind for s in starts) == ["border"] * 4
    q = paint([loop_rope()])
    assert sorted(s.kind for s in find_starts(q.mask > 0, q.ends)) == ["end", "end"]


# ---------------------------------------------------------------------- the pipeline
class _Sample:
    def __init__(self, p) -> None:
        self.image, self.gradient, self.mask, self.ends, self.scene = p.image, p.gradient, p.mask, p.ends, p.scene
        self.overlap = overlap_map(p.scene, p.mask.shape)
        self.boxes = np.array([b.xyxy for b in p.boxes]).reshape(-1, 4)


def test_pipeline_on_true_maps_reports_boxes_labels_and_scene_type():
    p = paint(two_ropes())
    r = TracePipeline(OracleRopeMaps(_Sample(p)))(p.image)
    assert _same(r, p.scene)
    assert r.details["scene_type"]["chosen"] == "two-rope" and r.details["n_ropes"] == 2
    assert len(r.details["boxes"]) == len(p.scene.crossings) == len(r.labels)
    for k, label in r.labels.items():
        assert r.details["boxes"][k][:4] == pytest.approx(r.scene.crossings[label].box)


def test_pipeline_refuses_a_model_that_returns_something_else():
    p = paint([loop_rope()])
    with pytest.raises(PerceptionError, match="expected RopeMaps"):
        TracePipeline(lambda image: np.zeros((320, 640)))(p.image)
    with pytest.raises(PerceptionError, match="scene-type rule"):
        TracePipeline(lambda image: None, rule="mine")


def test_crossings_carry_the_direction_maps_confidence():
    a = np.column_stack([np.linspace(100, 540, 200), np.full(200, 160.0), np.zeros(200)])
    b = np.column_stack([np.full(200, 320.5), np.linspace(40.3, 280.3, 200), np.ones(200)])
    p = paint([a, b])
    maps = _maps(p)
    r = TraceDecoder()(maps)
    assert _same(r, p.scene) and r.scene.crossings[1].confidence > 0.9
    even = maps.direction.copy()
    even[maps.overlap > 0.5] = (0.0, 1.0)  # the map favours neither passage (45 degrees to both) where they cross
    unsure = TraceDecoder()(RopeMaps(maps.rope, even, maps.overlap, maps.ends))
    assert unsure.scene is not None and len(unsure.scene.crossings) == 1
    assert unsure.scene.crossings[1].confidence < 0.2
    assert any("crossing 1: the direction map hardly tells" in w for w in unsure.warnings)


def _with_arc(maps: RopeMaps, centre: tuple[float, float], radius: float, turn: float, *, start: float = 0.0,
              ends: bool = False, width: int = 8, tilt: float = 0.0) -> RopeMaps:  # fmt: skip
    """The maps with an arc of ``turn`` degrees of a circle, from ``start`` degrees (clockwise from +x), painted
    in as rope (the part of a cup's or a can's rim that the network took for rope), the circle's tangent turned
    by ``tilt`` degrees as direction, no overlap; ``ends``: with a rope end in the end map at each tip (a short
    rope lying curled)."""
    import cv2

    arc = np.zeros(maps.shape, np.uint8)
    c = (int(centre[0]), int(centre[1]))
    cv2.ellipse(arc, c, (int(radius), int(radius)), 0, start, start + turn, 1, width)
    yy, xx = np.nonzero(arc)
    phi = np.arctan2(yy - centre[1], xx - centre[0]) + np.pi / 2 + np.radians(tilt)  # the tangent, turned
    rope, direction, tips = maps.rope.copy(), maps.direction.copy(), maps.ends.copy()
    rope[yy, xx] = 1.0
    direction[yy, xx] = np.stack([np.cos(2 * phi), np.sin(2 * phi)], axis=1)
    if ends:
        for a in (np.radians(start), np.radians(start + turn)):
            tip = (int(centre[0] + radius * np.cos(a)), int(centre[1] + radius * np.sin(a)))
            cv2.circle(tips, tip, 8, 1.0, -1)
    return RopeMaps(rope, direction, maps.overlap, tips)


def _with_ring(maps: RopeMaps, centre: tuple[float, float], radius: float, width: int = 10, tilt: float = 0.0
               ) -> RopeMaps:  # fmt: skip
    """The maps with a whole ring painted in (a can's rim the network took for rope), no overlap and no end."""
    return _with_arc(maps, centre, radius, 360.0, width=width, tilt=tilt)


@pytest.mark.parametrize("radius, tilt", [(22.0, 0.0), (40.0, 0.0), (30.0, 10.0), (30.0, 20.0)])
def test_a_ring_with_no_end_is_not_rope(radius, tilt):
    """A ring is dropped; with a tilted direction map the trace spirals round it, off by a little each time,
    and is cut back where it came round (a rope passes a spot at most twice), not traced round and round."""
    p = paint([loop_rope()])
    r = TraceDecoder()(_with_ring(_maps(p), (580.0, 250.0), radius, tilt=tilt))
    assert _same(r, p.scene), (r.scene and r.scene.code, r.warnings)
    assert any("closed ring" in w for w in r.warnings), r.warnings


def _with_line(maps: RopeMaps, a: tuple[int, int], b: tuple[int, int], width: int = 8) -> RopeMaps:
    """The maps with a straight line painted in, rope along it and its direction (a line of the cloth, or an
    object's edge, that the network took for rope), no overlap and no end."""
    import cv2

    line = np.zeros(maps.shape, np.uint8)
    cv2.line(line, a, b, 1, width)
    phi = np.arctan2(b[1] - a[1], b[0] - a[0])
    rope, direction = maps.rope.copy(), maps.direction.copy()
    rope[line > 0] = 1.0
    direction[line > 0] = (np.cos(2 * phi), np.sin(2 * phi))
    return RopeMaps(rope, direction, maps.overlap, maps.ends)


@pytest.mark.parametrize(
    "a, b, warning, off",
    [
        ((0, 300), (639, 290), "dead straight line", {"max_straight": 0.0}),  # border to border: a plaid line
        ((600, 0), (630, 60), "short stub", {"min_stub": 0.0}),  # a box's edge at the top right
    ],
)
def test_a_straight_line_or_a_border_stub_is_not_rope(a, b, warning, off):
    p = paint([loop_rope()])
    r = TraceDecoder()(_with_line(_maps(p), a, b))
    assert _same(r, p.scene), (r.scene and r.scene.code, r.warnings)
    assert any(warning in w for w in r.warnings), r.warnings
    kept = TraceDecoder(**off)(_with_line(_maps(p), a, b))  # with the rule off it is a second rope
    assert kept.scene is not None and kept.scene.diagram.n_strands == 2


@pytest.mark.parametrize("radius, turn", [(20.0, 150.0), (30.0, 270.0), (42.0, 200.0)])
def test_an_arc_of_a_small_circle_with_no_end_is_a_rim_not_rope(radius, turn):
    """An open arc of a small circle, touching no rope and with no rope end at its tips, is the rim of a round
    object: dropped with a warning, where with the rule off it is a second rope."""
    p = paint([loop_rope()])
    maps = _with_arc(_maps(p), (570.0, 240.0), radius, turn)
    r = TraceDecoder()(maps)
    assert _same(r, p.scene), (r.scene and r.scene.code, r.warnings)
    assert any("circular arc" in w for w in r.warnings), r.warnings
    kept = TraceDecoder(max_rim_radius=0.0)(maps)
    assert kept.scene is not None and kept.scene.diagram.n_strands == 2


def test_a_rim_beside_the_rope_is_dropped_when_its_ends_are_loose():
    """A can's rim whose side touches the rope (its ends loose, at no rope end and not at the border) is
    dropped too; with the rule off it is a second rope."""
    p = paint([loop_rope()])
    maps = _with_arc(_maps(p), (470.0, 128.0), 30.0, 270.0, start=135.0)  # the arc's top on the rope
    r = TraceDecoder()(maps)
    assert _same(r, p.scene), (r.scene and r.scene.code, r.warnings)
    assert any("circular arc" in w for w in r.warnings), r.warnings
    kept = TraceDecoder(max_rim_radius=0.0)(maps)
    assert kept.scene is not None and kept.scene.diagram != r.scene.diagram


@pytest.mark.parametrize("radius, turn, ends", [(30.0, 270.0, True), (80.0, 120.0, False), (40.0, 90.0, False)])
def test_a_curled_rope_a_wide_arc_or_a_short_one_is_kept(radius, turn, ends):
    """Rope ends at the tips (a short rope lying curled), a circle wider than a rim, or less than a third of a
    turn: not a rim, kept as a second rope."""
    p = paint([loop_rope()])
    r = TraceDecoder()(_with_arc(_maps(p), (540.0, 200.0) if radius > 50 else (570.0, 240.0), radius, turn, ends=ends))
    assert not any("circular arc" in w for w in r.warnings), r.warnings
    assert r.scene is not None and r.scene.diagram.n_strands == 2, r.warnings


def test_a_ring_that_touches_rope_is_kept():
    """A closed trace that meets other rope may be a rope's own loop (its tails traced apart): not dropped."""
    p = paint([loop_rope()])
    r = TraceDecoder()(_with_ring(_maps(p), (560.0, 70.0), 30.0))  # round the rope's right-hand end
    assert not any("closed ring" in w for w in r.warnings), r.warnings
    assert r.scene is not None and r.scene.diagram.n_strands >= 2


def test_told_the_rope_count_the_decoder_traces_again_with_other_settings():
    """A random rope (tests/paint.py, seed 24) whose default trace splits it in two: told that one rope lies in
    view, the decoder retraces with RETRACE_SETTINGS and gets the true diagram, and says which settings."""
    split, whole, hopeless = random_painted("one", 24, 4)[1:4]
    dec = TraceDecoder()
    first = dec(_maps(split))
    assert first.scene is not None and len(first.scene.ropes) == 2 and not _same(first, split.scene)
    told = dec(_maps(split), ropes=1)
    assert _same(told, split.scene)
    assert told.details["retrace"] in [dict(s) for s in RETRACE_SETTINGS]
    assert told.warnings[0].startswith("traced 2 rope(s) where 1 lie in view; traced again with step=")
    # the count already right: the first trace, untouched
    plain, right = dec(_maps(whole)), dec(_maps(whole), ropes=1)
    assert _same(right, whole.scene) and right.warnings == plain.warnings and "retrace" not in right.details
    # no setting finds the count: the first trace, with a warning that says so
    none = dec(_maps(hopeless), ropes=1)
    assert len(none.scene.ropes) != 1 and "no retrace setting finds 1" in none.warnings[0]
    assert none.scene.diagram.canonical() == dec(_maps(hopeless)).scene.diagram.canonical()


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "1"])
def test_the_rope_count_must_be_a_whole_number(bad):
    maps = _maps(paint([loop_rope()]))
    with pytest.raises(PerceptionError, match="ropes must be a whole number >= 1"):
        TraceDecoder()(maps, ropes=bad)
    with pytest.raises(PerceptionError, match="ropes_in_view must be a whole number >= 1"):
        TracePipeline(lambda image: maps, ropes_in_view=bad)


def test_the_pipeline_passes_the_rope_count_it_is_told():
    p = random_painted("one", 24, 4)[1]
    maps = _maps(p)
    pipe = TracePipeline(lambda image: maps)
    assert len(pipe(p.image).scene.ropes) == 2
    pipe.ropes_in_view = 1
    result = pipe(p.image)
    assert _same(result, p.scene) and "retrace" in result.details


def test_a_trace_point_is_moved_toward_the_middle_of_the_rope_at_most_a_little():
    mask = np.zeros((40, 60), bool)
    mask[10:21, :] = True  # a band 11 px wide, its middle at y = 15
    mask[25:40, 0:30] = True  # and a blob wider than the reach (12 px either side) below it
    zeros = np.zeros(mask.shape)
    field = _Field(mask, zeros, zeros, np.zeros(mask.shape, bool), np.zeros(mask.shape, bool))
    assert field.centre(20.0, 15.0, 1.0, 0.0) == (20.0, 15.0)  # in the middle: stays
    assert field.centre(20.0, 14.0, 1.0, 0.0) == (20.0, 15.0)  # a pixel off: moved there (the normal is +y)
    assert field.centre(20.0, 19.0, -1.0, 0.0) == (20.0, 17.5)  # heading back: toward the middle, 1.5 px at most
    assert field.centre(20.0, 5.0, 1.0, 0.0) == (20.0, 5.0)  # off the mask: left
    assert field.centre(10.0, 30.0, 0.0, 1.0) == (10.0, 30.0)  # in a blob wider than the reach: left
