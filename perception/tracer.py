"""The tracing decoder: local rope maps (:mod:`perception.rope_maps`) to a :class:`~perception.scene.Scene`.

Beyond the seed. Instead of reading the order of passages from a global colour ramp, each rope is
followed through the image (docs/tracing.md has the details and the limits):

1. *Starts*: rope ends (blobs of the end map on the rope mask) and places where the rope mask meets the
   image border (a rope that runs out of view).
2. *Tracing*, from the start nearest the left edge: step ``step`` px along the direction map, choosing
   the sign that continues the heading, and re-centre across the rope. Where the map disagrees with the
   heading inside an overlap (or where the mask is much wider than the rope), the rope is passing *under*
   another one (the map shows the upper passage there): the trace jumps to where the map runs along it
   again. Outside overlaps a larger disagreement is a sharp bend. Short gaps in the mask are bridged along
   the same curve. A trace ends at another start, or where the mask runs out; no trace runs along rope
   traced before, and a trace that got lost is replaced by one from the rope's other end that reaches it.
3. *Rope no trace reached* (an end the end map missed, a stretch between two objects) is traced both ways
   from its middle; then loose ends that face each other across a gap (rope under an object) are joined.
   What is not rope is dropped, with a warning: specks, closed rings touching no other rope (a can's rim),
   open arcs of a small circle with no rope end (the part of a rim that was traced), short stubs at the
   border, dead straight lines with no rope end (a plaid's lines). No trace passes one
   spot a third time (a rope crosses a place at most twice).
4. *Over/under*: each traced vertex gets a height, the agreement ``cos 2(φ_map - φ_trace)`` of the
   direction map with the trace's own direction (1 on the upper passage); :meth:`Scene.from_polylines`
   finds the crossings of the traced polylines and takes the higher passage as over; loops and lenses shorter
   than a rope can make (a trace's wavers) are taken out first. A second pass decides
   each crossing by the direction map averaged over the spot where the passages overlap, and sets the
   heights there to match; how clearly it decided is the crossing's ``confidence``.
5. *Order*: ropes are oriented and numbered by the synthetic data's rule
   (:func:`perception.encoding.canonical_order`: the head is the end nearer the left edge).

An end that was never joined is kept as a free end, with a warning, and the rope's two end points are listed in
the result's ``details["dangling"]`` (rope may go on unseen there: a robot looks again before it trusts the
diagram). So are, in ``details["unexplained"]``, ``details["untraced"]`` and ``details["eyes"]``, the centres of
what the traced ropes draw but their diagram cannot hold, or miss (:mod:`perception.consistency`): a region of
the table they enclose beyond those the diagram bounds (a crossing traced as two passages that touch and turn
back), rope left untraced (the curls of a knot pulled tight), a hole of the rope map they do not go round (a
loop passed by). A map with no rope gives
``scene=None`` and a warning (an empty table). A caller that knows how many ropes are in view says so
(``ropes``): a trace that finds another number is redone with :data:`RETRACE_SETTINGS`.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from knotcore.errors import KnotcoreError
from perception.consistency import MIN_EYE, MIN_REGION, MIN_UNTRACED, passed_eyes, unexplained_regions, untraced_rope
from perception.decoder import DecodeResult
from perception.encoding import canonical_order
from perception.errors import PerceptionError
from perception.rope_maps import RopeMaps, draw_rope
from perception.scene import Scene

__all__ = ["TraceDecoder", "Start", "find_starts", "RETRACE_SETTINGS", "check_rope_count"]

_Point = tuple[float, float] | np.ndarray  # a point (x, y) in px

#: the ways out of an under-passage that :meth:`TraceDecoder._jump` tries, degrees either side of the heading
_JUMP_ANGLES = np.radians(np.arange(-35.0, 36.0, 5.0))
_JUMP_COS = np.array([math.cos(a) for a in _JUMP_ANGLES])
_JUMP_SIN = np.array([math.sin(a) for a in _JUMP_ANGLES])


@dataclass(frozen=True)
class Start:
    """Where a trace may begin or end: ``point`` (x, y) px, ``kind`` ``"end"`` or ``"border"``, and for a
    border start the inward normal ``inward`` (unit, image frame)."""

    point: tuple[float, float]
    kind: str
    inward: tuple[float, float] = (0.0, 0.0)


def find_starts(
    rope: np.ndarray, ends: np.ndarray, *, threshold: float = 0.5, end_threshold: float | None = None, min_area: int = 4
) -> list[Start]:
    """Rope ends (end-map blobs above ``end_threshold``, default ``threshold``, on or next to the rope mask)
    and border crossings of the rope mask (``rope > threshold``)."""
    import cv2

    end_threshold = threshold if end_threshold is None else end_threshold
    mask = (np.asarray(rope) > threshold).astype(np.uint8)
    h, w = mask.shape
    out: list[Start] = []
    near = cv2.dilate(mask, np.ones((7, 7), np.uint8))
    blobs = ((np.asarray(ends) > end_threshold) & (near > 0)).astype(np.uint8)
    n, _, stats, cents = cv2.connectedComponentsWithStats(blobs, connectivity=8)
    for k in range(1, n):
        if stats[k, cv2.CC_STAT_AREA] >= min_area:
            out.append(Start((float(cents[k, 0]), float(cents[k, 1])), "end"))
    band = 2
    strip = np.zeros_like(mask)
    strip[:band], strip[-band:], strip[:, :band], strip[:, -band:] = 1, 1, 1, 1
    n, labels, stats, cents = cv2.connectedComponentsWithStats(mask & strip, connectivity=8)
    for k in range(1, n):
        if stats[k, cv2.CC_STAT_AREA] < min_area:
            continue
        x, y = float(cents[k, 0]), float(cents[k, 1])
        d = {"left": x, "right": w - 1 - x, "top": y, "bottom": h - 1 - y}
        side = min(d, key=d.get)
        inward = {"left": (1.0, 0.0), "right": (-1.0, 0.0), "top": (0.0, 1.0), "bottom": (0.0, -1.0)}[side]
        if side in ("left", "right"):
            x = 0.0 if side == "left" else w - 1.0
        else:
            y = 0.0 if side == "top" else h - 1.0
        out.append(Start((x, y), "border", inward))
    return out


def _mask_arcs(mask: np.ndarray, p: tuple[float, float], radius: float) -> int:
    """How many separate stretches of the mask the circle of ``radius`` px round ``p`` runs through (0 when
    all of it is on the mask; the image outside counts as off it): a rope that ends inside the circle
    crosses it once, one that passes through it twice."""
    n = max(24, int(2 * math.pi * radius))
    a = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    x = np.round(p[0] + radius * np.cos(a)).astype(int)
    y = np.round(p[1] + radius * np.sin(a)).astype(int)
    h, w = mask.shape
    inside = (x >= 0) & (x < w) & (y >= 0) & (y < h)
    v = np.zeros(n, bool)
    v[inside] = mask[y[inside], x[inside]] > 0
    if v.all():
        return 0
    return int(np.sum(v & ~np.roll(v, 1)))


#: the settings :class:`TraceDecoder` tries, in this order, when it is told how many ropes are in view and its
#: own find another number: finer steps that hold their heading through sharper turns under a crossing first
#: (the compact tangles of the simulation cross at acute angles), measured on the simulation's frames
#: (docs/tracing.md, "Knowing the rope count")
RETRACE_SETTINGS: tuple[dict[str, float], ...] = (
    {"step": 2.5, "turn_limit": 35.0, "bend_limit": 60.0},
    {"step": 3.0, "turn_limit": 45.0, "bend_limit": 60.0},
    {"step": 4.0, "turn_limit": 20.0, "bend_limit": 60.0},
)


def check_rope_count(value: object, name: str = "ropes") -> None:
    """Raise PerceptionError unless ``value`` is None or a whole number >= 1 (how many ropes are in view)."""
    if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 1):
        raise PerceptionError(f"{name} must be a whole number >= 1 (the ropes in view) or None, got {value!r}")


def _rope_count(result: DecodeResult) -> int:
    """How many ropes a decode found (0 without a scene)."""
    return 0 if result.scene is None else len(result.scene.ropes)


@dataclass
class TraceDecoder:
    """Rope maps -> :class:`~perception.decoder.DecodeResult` by tracing (see the module docstring).

    Thresholds: ``threshold`` on the rope map, ``overlap_threshold`` and ``end_threshold`` on the others;
    ``close`` (px) closes the rope mask (a network's map can be hollow along a wide rope; 0 or 1: not).
    ``step`` is the trace's step in px, ``turn_limit`` the largest disagreement (degrees) between the
    direction map and the heading that still steers the trace inside an overlap (``bend_limit`` outside
    one, where a larger disagreement is a sharp bend, not another passage). ``max_gap`` (px) is the longest
    stretch off the mask bridged while tracing; ``max_join`` the widest gap between two loose ends that face
    each other joined afterwards (``max_turn_join``: the widest joined whatever their directions, as an
    object may hide a bend); ``end_radius`` how near a start a trace must come to stop there; ``min_piece``
    the shortest stretch (in rope widths) kept when neither of its ends is at a rope end or the border;
    ``min_stub`` the shortest (in rope widths) kept when one end is on the image border (an object's edge
    seen as rope); ``max_straight`` the straightness (:func:`_straightness`) below which a trace over ten
    widths long with no rope end at either end is a line of the cloth's pattern, not rope (0: none dropped);
    ``min_rope_prob`` the least median rope probability along a trace that keeps it (0: all kept);
    ``max_rim_radius`` (px) the largest circle whose arc (``min_rim_arc`` degrees or more, points within
    ``rim_fit`` of the radius of the circle) is dropped when no rope end lies at either of its ends and it
    touches no other rope or is open with both ends loose (neither at the border): the rim of a cup, a can or
    a plate seen from above (0: none dropped). ``max_loop_gap`` and ``loop_reach`` (rope widths) find a loop a
    trace skipped by taking the other passage's way out of a sharp crossing: a piece loose at both ends, its
    ends within ``max_loop_gap`` of each other and within ``loop_reach`` of one spot inside another piece, is
    spliced in there (:meth:`_splice_loops`; 0: none). ``graze`` (in ``end_radius``) joins a loose end to the
    border end of another piece when it lies within ``end_radius`` of that piece's first ``graze`` radii: a
    rope that touches the border stops the first trace there, and the second, finding that start taken, is
    lost beside it (0: never). ``thin`` drops a trace shorter than ``thin_length`` rope widths and thinner
    than ``thin`` times the rope's width, even with a rope end on it: a speck or a thread of the cloth that the
    end map marks too (1: none dropped). ``cap_end`` and ``cap_stop`` keep a rope end the end map marks too
    weakly to start a trace from being joined to other rope: a loose end is not joined when the end map
    within 6 px of it exceeds ``cap_end`` and the rope mask ends there (the circle of ``cap_stop`` rope
    widths round it crosses the mask once: rope that passes, or a crossing, crosses it more often); without
    this, two ropes whose ends the end map missed are joined into one (0: never). ``min_loop`` (rope widths)
    is the shortest loop kept: a rope ``w`` wide cannot go round a loop shorter than ``π w`` without lying on
    itself, and a trace that wavers where it passes a sharp crossing makes such loops (:func:`_without_kinks`;
    0: all kept). ``max_sliver_length`` and ``max_sliver_gap`` (rope widths) find the lenses no rope makes: two
    crossings that follow each other along both passages, at most ``max_sliver_length`` apart on each, the lens
    between on average narrower than ``max_sliver_gap``, made by a trace that wavers across a rope beside it; one
    of its stretches is made straight (:func:`_without_slivers`; ``max_sliver_length`` 0: none). ``min_region`` and
    ``min_untraced`` (squared rope widths) are the least regions of the table enclosed beyond what the diagram
    bounds, and of rope left untraced, that the result reports (:mod:`perception.consistency`;
    ``details["unexplained"]`` and ``details["untraced"]``, with a warning each; 0: not checked); ``min_eye``
    (squared rope widths) the least hole of the rope mask that no traced rope goes round that it reports
    (``details["eyes"]``, a warning each; 0: not checked).
    """

    threshold: float = 0.5
    overlap_threshold: float = 0.3
    end_threshold: float = 0.3
    step: float = 3.0
    turn_limit: float = 25.0
    bend_limit: float = 70.0
    max_gap: float = 30.0
    max_join: float = 160.0
    max_turn_join: float = 150.0
    end_radius: float = 10.0
    min_rope_area: int = 60
    min_piece: float = 4.0
    min_stub: float = 16.0
    max_straight: float = 0.035
    close: int = 0
    min_rope_prob: float = 0.0
    max_rim_radius: float = 45.0
    min_rim_arc: float = 120.0
    rim_fit: float = 0.05
    max_length: float = 6000.0
    max_loop_gap: float = 3.0
    loop_reach: float = 1.5
    graze: float = 2.0
    thin: float = 0.6
    thin_length: float = 8.0
    cap_end: float = 0.5
    cap_stop: float = 1.5
    min_loop: float = math.pi
    max_sliver_length: float = 1.5
    max_sliver_gap: float = 0.25
    min_region: float = MIN_REGION
    min_untraced: float = MIN_UNTRACED
    min_eye: float = MIN_EYE

    def __call__(self, maps: RopeMaps, *, ropes: int | None = None) -> DecodeResult:
        """Decode one image's maps. ``ropes``, when the caller knows it (a robot knows what lies on its table),
        is how many ropes are in view: if the trace finds another number, the maps are traced again with each
        of :data:`RETRACE_SETTINGS` in turn and the first that finds ``ropes`` is kept (``details["retrace"]``
        names it); if none does, the first result is kept with a warning."""
        check_rope_count(ropes)
        first = self._decode(maps)
        if ropes is None or _rope_count(first) == ropes:
            return first
        for settings in RETRACE_SETTINGS:
            again = dataclasses.replace(self, **settings)._decode(maps)
            if _rope_count(again) == ropes:
                said = ", ".join(f"{k}={v:g}" for k, v in settings.items())
                note = (f"traced {_rope_count(first)} rope(s) where {ropes} lie in view; traced again with "
                        f"{said}, which finds {ropes}")  # fmt: skip
                details = {**again.details, "retrace": dict(settings)}
                return dataclasses.replace(again, warnings=(note, *again.warnings), details=details)
        note = (f"traced {_rope_count(first)} rope(s) where {ropes} lie in view (and no retrace setting finds "
                f"{ropes}): the diagram is likely wrong")  # fmt: skip
        return dataclasses.replace(first, warnings=(note, *first.warnings))

    def _decode(self, maps: RopeMaps) -> DecodeResult:
        """Decode one image's maps with this decoder's settings."""
        import cv2

        if not isinstance(maps, RopeMaps):
            raise PerceptionError(f"the tracing decoder reads RopeMaps, got {type(maps).__name__}")
        h, w = maps.shape
        mask = (np.asarray(maps.rope) > self.threshold).astype(np.uint8)
        if self.close > 1:  # a network's rope map can be hollow along a wide rope: close it
            disc = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (self.close, self.close))
            mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, disc)
        n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
        small = np.flatnonzero(stats[:, cv2.CC_STAT_AREA] < self.min_rope_area)
        mask[np.isin(labels, small[small > 0])] = 0
        if not mask.any():
            return DecodeResult(None, ("no rope is visible: the rope map is empty",))
        d = np.asarray(maps.direction, dtype=np.float64)
        on = mask.astype(bool)
        ux, uy = np.zeros((h, w)), np.zeros((h, w))  # the direction is only read on the mask: only made there
        phi = 0.5 * np.arctan2(d[on][:, 1], d[on][:, 0])
        ux[on], uy[on] = np.cos(phi), np.sin(phi)
        overlap = (np.asarray(maps.overlap) > self.overlap_threshold).astype(np.uint8)
        near = cv2.dilate(overlap, np.ones((5, 5), np.uint8)) > 0  # the network's overlaps are a little small
        field = _Field(on, ux, uy, overlap > 0, near)
        starts = find_starts(mask, maps.ends, threshold=self.threshold, end_threshold=self.end_threshold)
        warnings: list[str] = []
        # per start: 0 free, 1 taken, 2 the start of a trace that got lost (a later trace may end there and
        # replace it: tracing the same rope from its other end often passes where the first trace failed)
        state = [0] * len(starts)
        owner: dict[int, int] = {}
        pieces: list[_Piece | None] = []
        done = np.zeros((h, w, 3), np.float32)  # ropes traced from start to start: no later trace runs along them
        for i in sorted(range(len(starts)), key=lambda i: starts[i].point):
            if state[i]:
                continue
            state[i] = 1
            p0, h0 = self._start_heading(field, starts[i])
            pts, hit = self._trace(field, p0, h0, starts, state, done)
            if hit is not None:
                if state[hit] == 2:
                    pieces[owner.pop(hit)] = None
                state[hit] = 1
                draw_rope(done, pts, max(3.0, 0.8 * field.width_along(pts)))
            else:
                state[i], owner[i] = 2, len(pieces)
            pieces.append(_Piece(pts, False, hit is None))
        pieces = self._once([q for q in pieces if q is not None and len(q.pts) >= 3], field)
        used = [st != 0 for st in state]
        pieces += self._untraced(field, pieces, starts, used)
        pieces = [q for q in pieces if len(q.pts) >= 3]
        # a ring that touches no other rope (a can's rim; not a rope's loop, which meets its tails at a crossing)
        rings = [q for q in pieces if q.head_loose and q.tail_loose and _closed(q.pts, self.end_radius)
                 and not _touches(q.pts, [o.pts for o in pieces if o is not q], field.width_along(q.pts))]  # fmt: skip
        pieces = [q for q in pieces if not any(q is r for r in rings)]  # before they are joined to rope
        if self.max_loop_gap > 0:
            pieces = self._splice_loops(pieces, field)
        capped = None
        if self.cap_end > 0 and pieces:
            ends_map = np.asarray(maps.ends, dtype=float)
            reach = self.cap_stop * float(np.median([field.width_along(q.pts) for q in pieces]))

            judged: dict[tuple[int, int], bool] = {}  # (the joining asks again for every end each round)

            def capped(p: np.ndarray) -> bool:  # a loose end where the rope ends (see the class)
                x, y = round(float(p[0])), round(float(p[1]))
                if (x, y) not in judged:
                    win = ends_map[max(0, y - 6) : y + 7, max(0, x - 6) : x + 7]
                    judged[x, y] = bool(win.size and win.max() > self.cap_end and _mask_arcs(mask, (x, y), reach) == 1)
                return judged[x, y]

        traces, dangling = self._join(pieces, (w, h), capped)
        width = float(np.median([field.width_along(p) for p in traces])) if traces else 0.0

        def drop(bad: list[int], what: str | None) -> None:
            nonlocal traces, dangling
            if bad:
                if what:
                    warnings.append(f"{len(bad)} {what} dropped")
                traces = [p for k, p in enumerate(traces) if k not in bad]
                dangling = [d for k, d in enumerate(dangling) if k not in bad]

        # a short stretch loose at both ends, after joining, is a speck the rope map took for rope
        drop([k for k, p in enumerate(traces) if dangling[k] and _length(p) < self.min_piece * width
              and not self._at_start(p, starts)], "short piece(s) of rope with no end in view")  # fmt: skip
        # a short trace much thinner than the rope is a speck or a thread of the cloth's pattern, even where the
        # end map marks an end on it
        if self.thin < 1.0 and traces:  # (the rope's width: along all traced rope, the long traces weigh most)
            rope_width = field.width_along(np.vstack(traces))
            drop([k for k, p in enumerate(traces) if _length(p) < self.thin_length * rope_width
                  and field.width_along(p) < self.thin * rope_width], "short thin trace(s)")  # fmt: skip
        # a rope has ends: a closed ring with none, touching no other rope, is the rim of a can, a plate
        closed = [k for k, p in enumerate(traces) if dangling[k] and _closed(p, self.end_radius)
                  and not self._at_start(p, starts)
                  and not _touches(p, [o for o in traces if o is not p], width)]  # fmt: skip
        if rings or closed:
            warnings.append(f"{len(rings) + len(closed)} closed ring(s) with no rope end dropped (a rope has ends)")
        drop(closed, None)
        # a short stub that runs in from the border is an object's edge or a fold of cloth
        drop([k for k, p in enumerate(traces) if _length(p) < self.min_stub * width and _at_border(p, w, h)],
             "short stub(s) at the image border")  # fmt: skip
        # a dead straight line with no rope end in view is the cloth's pattern (plaid, stripes), not rope
        lines = [k for k, p in enumerate(traces) if _length(p) > 10 * width and _straightness(p) < self.max_straight
                 and not self._at_start(p, starts, ("end",))]  # fmt: skip
        drop(lines, "dead straight line(s) with no rope end (the cloth's pattern)")
        # an arc of a small circle with no rope end is the rim of a round object; one that touches other rope
        # only if it is open and neither of its ends is at the border (a closed one may be rope's own loop)
        rims = [k for k, p in enumerate(traces) if self._rim(p) and not self._at_start(p, starts, ("end",))
                and (not _touches(p, [o for o in traces if o is not p], width)
                     or not (self._at_start(p, starts) or _closed(p, self.end_radius)))]  # fmt: skip
        drop(rims, f"circular arc(s) of radius under {self.max_rim_radius:g} px with no rope end (a rim)")
        if self.min_rope_prob > 0:  # and a trace along which the rope map is unsure is cloth, not rope
            prob = np.asarray(maps.rope, dtype=float)
            drop(
                [k for k, p in enumerate(traces) if _median_at(prob, p) < self.min_rope_prob],
                f"trace(s) along which the rope map is below {self.min_rope_prob} (median)",
            )
        lost = []  # the traces that stop where no rope end and no border is: rope may go on unseen from there
        for pts, dang in zip(traces, dangling):
            if dang:
                lost.append((tuple(float(v) for v in pts[0]), tuple(float(v) for v in pts[-1])))
                warnings.append(f"the rope traced from {_fmt(pts[0])} ends at {_fmt(pts[-1])}, not at an end or "
                                "the border: it may continue unseen")  # fmt: skip
        details = {"dangling": tuple(lost)}
        if not traces:
            return DecodeResult(None, tuple(warnings) or ("no rope could be traced",), details=details)
        widths = [field.width_along(p) for p in traces]
        heights = [self._heights(field, p) for p in traces]
        # the width rides along as a fourth column through the canonical orientation and order
        rows = canonical_order(
            [np.column_stack([p, z, np.full(len(p), wd)]) for p, z, wd in zip(traces, heights, widths)]
        )
        polylines = [r[:, :3].copy() for r in rows]
        widths = [float(r[0, 3]) for r in rows]
        rng = np.random.default_rng(0)
        for q in polylines:  # pixel-grid coordinates make exact degeneracies likely (knotcore.curve), and
            q[:, :2] += rng.uniform(-1e-6, 1e-6, size=(len(q), 2))  # equal heights would be refused
            q[:, 2] += rng.uniform(-1e-3, 1e-3, size=len(q))

        def make(lines: list[np.ndarray]) -> Scene:  # the scene of traced polylines
            return Scene.from_polylines(lines, widths=widths, image_size=(w, h), source="tracer")

        try:
            scene = make(polylines)
            cut = _without_kinks(polylines, scene, self.min_loop) if self.min_loop > 0 else None
            if cut is not None:  # loops shorter than a rope can make: the trace wavered at a sharp crossing
                polylines = cut
                scene = make(polylines)
            if self.max_sliver_length > 0:  # lenses no rope makes: the trace wavered across a rope beside it
                undone = _without_slivers(polylines, scene, self.max_sliver_length, self.max_sliver_gap, make)
                if undone is not None:
                    polylines, scene = undone
            # second pass: each crossing decided by the direction map over the whole spot where the two
            # passages overlap (steadier than the heights at the few vertices nearest the crossing)
            votes = {label: _vote(field, d, c, scene) for label, c in scene.crossings.items()}
            if any(v < 0 for v in votes.values()):
                polylines = _set_heights(polylines, scene, votes)
                scene = make(polylines)
                votes = {label: _vote(field, d, c, scene) for label, c in scene.crossings.items()}
        except KnotcoreError as e:
            return DecodeResult(None, (*warnings, f"the traced ropes do not make a diagram: {e}"), details=details)
        scene, unsure = _with_confidence(scene, votes)
        scene = _centred(scene, field)
        for label in unsure:
            warnings.append(f"crossing {label}: the direction map hardly tells which passage is over; guessed")
        regions = unexplained_regions(scene, min_area=self.min_region) if self.min_region > 0 else []
        loose = untraced_rope(scene, mask, min_area=self.min_untraced) if self.min_untraced > 0 else []
        eyes = passed_eyes(scene, mask, min_area=self.min_eye) if self.min_eye > 0 else []
        for r in regions:
            warnings.append(f"the traced rope encloses the table at {_fmt(r.centre)}, a region its diagram does not "
                            "bound: two passages meet there without a crossing")  # fmt: skip
        for r in loose:
            warnings.append(f"rope at {_fmt(r.centre)} ({r.area} px) lies on no traced rope")
        for r in eyes:
            warnings.append(f"the rope map encloses the table at {_fmt(r.centre)} ({r.area} px), but no traced rope "
                            "goes round it: a loop the trace passed by")  # fmt: skip
        details["unexplained"] = tuple(r.centre for r in regions)
        details["untraced"] = tuple(r.centre for r in loose)
        details["eyes"] = tuple(r.centre for r in eyes)
        return DecodeResult(scene, tuple(warnings), details=details)

    # ------------------------------------------------------------------ tracing
    def _start_heading(self, f: _Field, s: Start) -> tuple[np.ndarray, np.ndarray]:
        p = np.array(s.point, float)
        if s.kind == "border":
            heading = np.array(s.inward, float)
            u = f.dir_at(p + 3 * heading)
            if u is not None:
                heading = u if u @ heading >= 0 else -u
            return p, heading
        u = f.dir_at(p)
        if u is None:
            u = np.array([1.0, 0.0])
        ahead = [f.depth(p + k * u) for k in (4, 8, 12)], [f.depth(p - k * u) for k in (4, 8, 12)]
        return p, (u if sum(ahead[0]) >= sum(ahead[1]) else -u)

    def _once(self, pieces: list[_Piece], f: _Field) -> list[_Piece]:
        """The pieces with every stretch that runs along an earlier piece cut out: no rope is traced twice.
        Whole traces (start to start) come first, then the others, longest first; of each later piece the
        longest stretch off the earlier ones is kept, and a cut end is loose."""
        order = sorted(pieces, key=lambda q: (q.head_loose or q.tail_loose, -len(q.pts)))
        width = float(np.median([f.width_along(q.pts) for q in order])) if order else 8.0
        traced = np.zeros((f.h, f.w, 3), np.float32)
        cos_limit = math.cos(2 * math.radians(self.turn_limit))
        out = []
        for q in order:
            t = np.gradient(q.pts, axis=0)
            c2, s2 = t[:, 0] ** 2 - t[:, 1] ** 2, 2 * t[:, 0] * t[:, 1]
            n = np.hypot(c2, s2)
            n[n == 0] = 1.0
            xi = np.clip(np.round(q.pts[:, 0]).astype(int), 0, f.w - 1)
            yi = np.clip(np.round(q.pts[:, 1]).astype(int), 0, f.h - 1)
            tr = traced[yi, xi]
            along = (tr[:, 2] > 0) & ((tr[:, 0] * c2 + tr[:, 1] * s2) / n > cos_limit)
            if not along.any():
                out.append(q)
                draw_rope(traced, q.pts, max(3.0, 0.8 * width))
                continue
            free = ~along
            best, start = (0, 0), None  # the longest run of points off the traced rope
            for k, ok in enumerate(np.append(free, False)):
                if ok and start is None:
                    start = k
                elif not ok and start is not None:
                    if k - start > best[1] - best[0]:
                        best = (start, k)
                    start = None
            lo, hi = best
            if hi - lo >= 3:
                kept = _Piece(q.pts[lo:hi].copy(), q.head_loose or lo > 0, q.tail_loose or hi < len(q.pts))
                out.append(kept)
                draw_rope(traced, kept.pts, max(3.0, 0.8 * width))
        return out

    def _untraced(self, f: _Field, pieces: list[_Piece], starts: list[Start], used: list[bool]) -> list[_Piece]:
        """Pieces of rope that no trace from a start covered (between two hidden stretches): traced both
        ways from their middle."""
        import cv2

        out: list[_Piece] = []
        covered = np.zeros((f.h, f.w), np.uint8)
        width = float(np.median([f.width_along(q.pts) for q in pieces])) if pieces else 8.0
        traced = np.zeros((f.h, f.w, 3), np.float32)  # the direction of the rope already traced, where it is
        for q in pieces:
            draw_rope(traced, q.pts, max(3.0, 0.8 * width))
        drawn = 0  # pieces + out drawn into covered so far
        for _ in range(8):
            for q in (pieces + out)[drawn:]:
                cv2.polylines(covered, [np.round(q.pts).astype(np.int32)], False, 1, int(2 * width + 3))
            drawn = len(pieces) + len(out)
            rest = (f.mask & (covered == 0) & ~f.near).astype(np.uint8)  # seeds away from crossings
            n, labels, stats, _ = cv2.connectedComponentsWithStats(rest, connectivity=8)
            big = [k for k in range(1, n) if stats[k, cv2.CC_STAT_AREA] >= 4 * width * width]
            if not big:
                break
            k = max(big, key=lambda k: stats[k, cv2.CC_STAT_AREA])
            # the seed: the point of component k deepest inside it. Its distances to the background are those
            # inside its bounding box grown by a pixel (the ring round it is background), so only that is read
            bx, by, bw, bh = (int(v) for v in stats[k, :4])
            x0, y0 = max(bx - 1, 0), max(by - 1, 0)
            box = (labels[y0 : by + bh + 1, x0 : bx + bw + 1] == k).astype(np.uint8)
            d = cv2.distanceTransform(box, cv2.DIST_L2, 3)
            y, x = np.unravel_index(int(np.argmax(d)), d.shape)
            p0 = np.array([float(x + x0), float(y + y0)])
            u = f.dir_at(p0)
            if u is None:
                break
            fwd, hit_f = self._trace(f, p0, u, starts, used, traced, ring=True)
            if hit_f is not None:
                used[hit_f] = True
            if hit_f is None and _closed(fwd, self.end_radius):  # round a ring back to where it began
                out.append(_Piece(fwd, True, True))
                draw_rope(traced, fwd, max(3.0, 0.8 * width))
                continue
            ahead = traced.copy()  # nor may the way back run along the way forward (round a ring twice)
            if len(fwd) > 4:
                draw_rope(ahead, fwd[4:], max(3.0, 0.8 * width))
            back, hit_b = self._trace(f, p0, -u, starts, used, ahead)
            if hit_b is not None:
                used[hit_b] = True
            piece = _Piece(np.vstack([back[::-1], fwd[1:]]), hit_b is None, hit_f is None)
            out.append(piece)
            draw_rope(traced, piece.pts, max(3.0, 0.8 * width))
        return out

    def _trace(self, f: _Field, p: np.ndarray, heading: np.ndarray, starts: list[Start], used: list[bool],
               traced: np.ndarray | None = None, ring: bool = False) -> tuple[np.ndarray, int | None]:  # fmt: skip
        """Follow the rope from ``p`` along ``heading``; the points, and the start it ended at (or None).

        With ``traced`` (a direction map of rope already traced, third channel 1 where drawn), the trace
        also stops, loose, once it runs along traced rope for three steps: no rope is traced twice. With
        ``ring`` (a trace from the middle of some rope) it stops where it comes back to ``p``: a ring.
        (The steps are worked in plain floats, not numpy pairs: this loop is most of the decoder's time.)"""
        px, py, hx, hy = float(p[0]), float(p[1]), float(heading[0]), float(heading[1])
        pts: list[tuple[float, float]] = [(px, py)]
        along = 0
        mine = _Visited(max(2.0, 0.4 * f.local_width(p)))  # where this trace has been, and its direction
        cos_along = math.cos(2 * math.radians(self.turn_limit))
        apart = max(3, int(2.0 * f.local_width(p) / self.step))  # steps between two passes through a spot
        origin = (px, py)
        gap, length, cos_limit = 0.0, 0.0, math.cos(math.radians(self.turn_limit))
        cos_bend = math.cos(math.radians(self.bend_limit))
        last_on, omega = 0, 0.0  # omega: the recent turn per step (radians), kept up where the map is not read
        step, w, h, cells, fux, fuy, overlap = self.step, f.w, f.h, f.cells, f.ux, f.uy, f.overlap
        to_start, round_trip = 2 * self.end_radius, 2 * math.pi * self.end_radius  # lengths before a start, a ring
        while length < self.max_length:
            x, y = round(px), round(py)
            steered = False
            if 0 <= x < w and 0 <= y < h and cells[y * w + x]:  # the direction map, read on the mask only
                ux, uy = float(fux[y, x]), float(fuy[y, x])
                dot = ux * hx + uy * hy
                if dot < 0:
                    ux, uy, dot = -ux, -uy, -dot
                if dot >= cos_limit:
                    nx, ny = hx + ux, hy + uy
                    n = math.hypot(nx, ny)
                    nx, ny = nx / n, ny / n
                    omega = 0.7 * omega + 0.3 * math.atan2(hx * ny - hy * nx, hx * nx + hy * ny)
                    hx, hy, steered = nx, ny, True
                elif dot >= cos_bend and not (f.near[y, x] or f.wide(np.array([px, py]), np.array([hx, hy]))):
                    # a sharp bend
                    omega = 0.7 * omega + 0.3 * math.atan2(hx * uy - hy * ux, dot)
                    hx, hy, steered = ux, uy, True
                else:  # the map shows another passage on top: jump to where this one comes out
                    jump = self._jump(f, np.array([px, py]), np.array([hx, hy]), np.array([ux, uy]), omega, cos_limit)
                    if jump is not None:
                        (qx, qy), (hx, hy) = (float(v) for v in jump[0]), (float(v) for v in jump[1])
                        dist = math.hypot(qx - px, qy - py)
                        for t in np.linspace(0.0, 1.0, max(1, int(dist // step)) + 1)[1:].tolist():
                            pts.append((px + t * (qx - px), py + t * (qy - py)))
                        length += dist
                        px, py = qx, qy
                        last_on = len(pts)
                        continue
            if not steered:  # off the mask, or no way out found: go on along the same curve
                omega *= 0.95
                c, sn = math.cos(omega), math.sin(omega)
                hx, hy = c * hx - sn * hy, sn * hx + c * hy
            px, py = px + step * hx, py + step * hy
            length += step
            if not (0.0 <= px <= w - 1 and 0.0 <= py <= h - 1):
                pts.append((min(max(px, 0.0), w - 1.0), min(max(py, 0.0), h - 1.0)))
                return np.array(pts), self._nearest(starts, pts[-1], origin, used, border=True)
            x, y = round(px), round(py)
            if cells[y * w + x]:
                gap = 0.0
                if steered and not overlap[y, x]:
                    px, py = f.centre(px, py, hx, hy)
                    x, y = round(px), round(py)
                pts.append((px, py))
                last_on = len(pts)
            else:
                gap += step
                pts.append((px, py))
                if gap > self.max_gap:
                    return np.array(pts[:last_on], float).reshape(-1, 2), None
            # never run along rope traced before, by another trace or (a loop gone round twice) this one
            c2, s2 = hx * hx - hy * hy, 2.0 * hx * hy
            if len(pts) > 6:  # (where it was six steps ago: the last few steps are not "before")
                mine.add(pts[-7], c2, s2)
            t = traced[y, x] if traced is not None and 0 <= x < w and 0 <= y < h else None
            before = t is not None and t[2] > 0 and t[0] * c2 + t[1] * s2 > cos_along
            if before or mine.along((px, py), c2, s2, cos_along):
                along += 1
            else:
                along = 0
            if along >= 3:
                return np.array(pts[: max(1, len(pts) - 3)], float).reshape(-1, 2), None
            # nor pass a third time through one spot (a rope crosses a place at most twice): a trace going
            # round and round, off by a little each time (the rim of a can, the stripes of a book), is cut
            # back to where it came round the first time
            passes = mine.enter((px, py), len(pts) - 1, apart)
            if len(passes) >= 3:
                return np.array(pts[: max(1, passes[1])], float).reshape(-1, 2), None
            if ring and length >= round_trip and math.hypot(px - origin[0], py - origin[1]) <= self.end_radius:
                pts.append(origin)
                return np.array(pts), None
            if length > to_start:
                hit = self._nearest(starts, (px, py), origin, used)
                if hit is not None:
                    pts.append((float(starts[hit].point[0]), float(starts[hit].point[1])))
                    return np.array(pts), hit
        return np.array(pts[:last_on], float).reshape(-1, 2), None

    def _jump(self, f: _Field, p: np.ndarray, heading: np.ndarray, over: np.ndarray, omega: float, cos_limit: float
              ) -> tuple[np.ndarray, np.ndarray] | None:  # fmt: skip
        """The nearest point past the passage on top (direction ``over``) where the map again runs along a
        ray near ``heading``: the way out of an under-passage."""
        reach = 2.5 * f.local_width(p) + 12.0
        bend = omega / self.step  # expected turn per px
        dists = np.arange(self.step, reach + 1e-9, self.step)
        # every ray at once: per distance (rows, nearest first) the angles nearest the expected turn first
        order = np.argsort(np.abs(_JUMP_ANGLES[None, :] - (bend * dists * 0.5)[:, None]), axis=1, kind="stable")
        rx = (_JUMP_COS * heading[0] - _JUMP_SIN * heading[1])[order]
        ry = (_JUMP_SIN * heading[0] + _JUMP_COS * heading[1])[order]
        qx, qy = p[0] + dists[:, None] * rx, p[1] + dists[:, None] * ry
        x, y = np.rint(qx), np.rint(qy)
        inb = (x >= 0) & (x < f.w) & (y >= 0) & (y < f.h)
        yi, xi = np.where(inb, y, 0).astype(np.intp), np.where(inb, x, 0).astype(np.intp)
        ux, uy = f.ux[yi, xi], f.uy[yi, xi]
        along = ux * rx + uy * ry
        ok = inb & f.mask[yi, xi] & (np.abs(along) >= cos_limit) & (np.abs(ux * over[0] + uy * over[1]) < cos_limit)
        if not ok.any():
            return None
        i, j = np.unravel_index(int(np.argmax(ok)), ok.shape)
        u = np.array([ux[i, j], uy[i, j]])
        return np.array([qx[i, j], qy[i, j]]), (u if along[i, j] >= 0 else -u)

    def _splice_loops(self, pieces: list[_Piece], f: _Field) -> list[_Piece]:
        """The pieces with each skipped loop put back into the trace it was skipped from.

        Where two passages meet at a sharp angle a trace can take the other one's way out, skipping the loop
        between the rope's two passes of that crossing; the loop is then traced from its middle and stops,
        loose at both ends, where it meets the trace. A piece loose at both ends whose ends lie within
        ``max_loop_gap`` rope widths of each other and within ``loop_reach`` widths of one spot inside another
        piece (not near its ends) is spliced into that piece there, entered at the end that continues its
        heading."""
        out = list(pieces)
        width = float(np.median([f.width_along(q.pts) for q in out])) if out else 8.0
        changed = True
        while changed:
            changed = False
            for k, q in enumerate(out):
                if not (q.head_loose and q.tail_loose) or len(q.pts) < 5:
                    continue
                a, b = q.pts[0], q.pts[-1]
                if math.hypot(*(a - b)) > self.max_loop_gap * width:
                    continue
                mid = 0.5 * (a + b)
                best = None
                for j, t in enumerate(out):
                    if j == k or len(t.pts) < 5:
                        continue
                    d = np.hypot(t.pts[:, 0] - mid[0], t.pts[:, 1] - mid[1])
                    i = int(np.argmin(d))
                    far = min(_length(t.pts[: i + 1]), _length(t.pts[i:]))
                    if d[i] <= self.loop_reach * width and far > 2 * width and (best is None or d[i] < best[0]):
                        best = (float(d[i]), j, i)
                if best is None:
                    continue
                _, j, i = best
                t = out[j]
                heading = t.pts[min(i + 2, len(t.pts) - 1)] - t.pts[max(i - 2, 0)]
                # enter the loop at the end whose way in (against its outward direction) continues the heading
                loop = q.pts if -(q.outward(False) @ heading) >= -(q.outward(True) @ heading) else q.pts[::-1]
                pts = np.vstack([t.pts[: i + 1], loop, t.pts[i + 1 :]])
                out[j] = _Piece(pts, t.head_loose, t.tail_loose)
                del out[k]
                changed = True
                break
        return out

    def _join(self, pieces: list[_Piece], size: tuple[int, int] | None = None,
              capped: Callable[[np.ndarray], bool] | None = None) -> tuple[list[np.ndarray], list[bool]]:  # fmt: skip
        """Join pieces whose loose ends face each other across a gap (rope hidden under an object); the
        joined polylines, and whether each still has a loose end. A loose end for which ``capped`` is true
        is a rope end: it is never joined (but stays loose)."""
        pieces = list(pieces)
        while True:
            ends = [(k, tail) for k, q in enumerate(pieces) for tail in (False, True) if q.loose(tail)
                    and (capped is None or not capped(q.end(tail)))]  # fmt: skip
            best = None
            for ia, (a, ta) in enumerate(ends):
                for b, tb in ends[ia + 1 :]:
                    if a == b:
                        continue
                    pa, pb = pieces[a].end(ta), pieces[b].end(tb)
                    gap = pb - pa
                    dist = math.hypot(*gap)
                    if dist > self.max_join:
                        continue
                    ha, hb = pieces[a].outward(ta), pieces[b].outward(tb)
                    # across a gap the ends face each other; a short gap may hide a bend (a U-turn); ends
                    # that touch are one rope whatever their directions
                    least = -0.5 if dist <= self.max_turn_join else 0.5
                    touching = dist <= 2.0 * self.end_radius
                    if not touching and (ha @ gap / dist < least or -(hb @ gap) / dist < least):
                        continue
                    if best is None or dist < best[0]:
                        best = (dist, a, ta, b, tb)
            cut = 0
            if best is None and self.graze > 0 and size is not None:
                # a rope that grazes the border: the trace that came first stopped at the border start there,
                # and the one that came next, finding it taken, ran on along the first and stopped beside it.
                # It is joined where it stopped, the first cut back to that point (no doubling back)
                for a, ta in ends:
                    pa = pieces[a].end(ta)
                    for b, q in enumerate(pieces):
                        for tb in (False, True):
                            if b == a or q.loose(tb) or not _at_border(q.end(tb)[None], *size):
                                continue
                            pts = q.pts[::-1] if tb else q.pts  # from the border end
                            arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
                            near = np.flatnonzero(arc <= self.graze * self.end_radius)
                            d = np.hypot(*(pts[near] - pa).T)
                            i = int(np.argmin(d))
                            if d[i] <= self.end_radius and (best is None or d[i] < best[0]):
                                best, cut = (float(d[i]), a, ta, b, tb), int(near[i])
            if best is None:
                return [q.pts for q in pieces], [q.head_loose or q.tail_loose for q in pieces]
            _, a, ta, b, tb = best
            qa = pieces[a] if ta else pieces[a].reversed()  # qa ends at the joint
            qb = pieces[b].reversed() if tb else pieces[b]  # qb starts at it
            if cut:
                qb = _Piece(qb.pts[cut:], qb.head_loose, qb.tail_loose)
            joined = _Piece(np.vstack([qa.pts, qb.pts]), qa.head_loose, qb.tail_loose)
            pieces = [q for k, q in enumerate(pieces) if k not in (a, b)] + [joined]

    def _rim(self, pts: np.ndarray) -> bool:
        """Whether a polyline is an arc of a circle of radius at most ``max_rim_radius`` (see the class)."""
        if self.max_rim_radius <= 0 or len(pts) < 5:
            return False
        fit = _circle(pts)
        if fit is None:
            return False
        (cx, cy), r, rms = fit
        if r > self.max_rim_radius or rms > self.rim_fit * r:
            return False
        turn = np.unwrap(np.arctan2(pts[:, 1] - cy, pts[:, 0] - cx))
        return math.degrees(abs(turn[-1] - turn[0])) >= self.min_rim_arc

    def _at_start(self, pts: np.ndarray, starts: list[Start], kinds: tuple[str, ...] = ("end", "border")) -> bool:
        """Whether either end of a traced polyline is at a start of one of ``kinds``."""
        return any(s.kind in kinds and math.hypot(s.point[0] - p[0], s.point[1] - p[1]) <= 2 * self.end_radius
                   for s in starts for p in (pts[0], pts[-1]))  # fmt: skip

    def _nearest(self, starts: list[Start], p: _Point, origin: _Point, used: list[bool], border: bool = False
                 ) -> int | None:  # fmt: skip
        best, best_d = None, self.end_radius * (2.0 if border else 1.0)
        for j, s in enumerate(starts):
            if used[j] is True or used[j] == 1 or (border and s.kind != "border"):
                continue
            if math.hypot(s.point[0] - origin[0], s.point[1] - origin[1]) < 2 * self.end_radius:
                continue
            dist = math.hypot(s.point[0] - p[0], s.point[1] - p[1])
            if dist <= best_d:
                best, best_d = j, dist
        return best

    def _heights(self, f: _Field, pts: np.ndarray) -> np.ndarray:
        """Per vertex: the agreement of the direction map with the trace's direction (1 on top)."""
        t = np.gradient(pts, axis=0)
        n = np.hypot(t[:, 0], t[:, 1])
        n[n == 0] = 1.0
        t = t / n[:, None]
        xi = np.clip(np.round(pts[:, 0]).astype(int), 0, f.w - 1)
        yi = np.clip(np.round(pts[:, 1]).astype(int), 0, f.h - 1)
        cos = np.abs(f.ux[yi, xi] * t[:, 0] + f.uy[yi, xi] * t[:, 1])
        z = 2.0 * cos * cos - 1.0  # cos 2(φ_map - φ_trace)
        return np.where(f.mask[yi, xi], z, 0.0)


def _vote(f: _Field, direction: np.ndarray, c, scene: Scene) -> float:
    """How much better the direction map agrees with the over passage than with the under one, in [-2, 2],
    over the pixels of the rope mask within half a rope width of the crossing."""
    from perception.rope_maps import doubled_angle

    r = 0.5 * max(scene.ropes[c.over.strand].width, scene.ropes[c.under.strand].width)
    x, y = c.centre
    x0, x1 = max(0, int(x - r)), min(f.w, int(x + r) + 1)
    y0, y1 = max(0, int(y - r)), min(f.h, int(y + r) + 1)
    ys, xs = np.mgrid[y0:y1, x0:x1]
    disc = ((xs - x) ** 2 + (ys - y) ** 2 <= r * r) & f.mask[y0:y1, x0:x1]
    if not disc.any():
        return 0.0
    mean = direction[y0:y1, x0:x1][disc].mean(axis=0)
    return float(mean @ doubled_angle(np.array(c.over.tangent)) - mean @ doubled_angle(np.array(c.under.tangent)))


def _without_kinks(polylines: list[np.ndarray], scene: Scene, min_loop: float) -> list[np.ndarray] | None:
    """The polylines with each loop shorter than ``min_loop`` rope widths cut out (a crossing of a rope with
    itself whose two passages lie that close along it, no other passage between them: the trace goes on
    straight where it crossed), or None when there is none."""
    from perception.scene import arc_lengths

    passages: dict[int, list[float]] = {}
    for c in scene.crossings.values():
        for q in (c.over, c.under):
            passages.setdefault(q.strand, []).append(q.arc_length)
    cuts: dict[int, list[tuple[float, float]]] = {}
    for c in scene.crossings.values():
        k = c.over.strand
        a, b = sorted((c.over.arc_length, c.under.arc_length))
        if c.under.strand == k and b - a < min_loop * scene.ropes[k].width and not any(a < t < b for t in passages[k]):
            cuts.setdefault(k, []).append((a, b))
    if not cuts:
        return None
    out = []
    for k, p in enumerate(polylines):
        along = arc_lengths(p)
        keep = np.ones(len(p), bool)
        for a, b in cuts.get(k, ()):
            keep &= ~((along > a) & (along < b))
        out.append(p[keep])
    return out


def _lens(scene: Scene, k1: int, s1: tuple[float, float], k2: int, s2: tuple[float, float]) -> tuple[float, float]:
    """The longer of two stretches of rope between the same two crossings (px), and the mean gap between them
    (the area of the lens they bound over that length, px)."""
    import cv2

    from perception.scene import arc_lengths

    def stretch(k: int, a: float, b: float) -> np.ndarray:
        rope = scene.ropes[k]
        along = arc_lengths(rope.polyline)
        inner = rope.polyline[(along > a) & (along < b)]
        return np.vstack([rope.point_at(a)[None], inner, rope.point_at(b)[None]])

    a, b = stretch(k1, *s1), stretch(k2, *s2)
    if math.hypot(*(b[0] - a[0])) > math.hypot(*(b[-1] - a[0])):
        b = b[::-1]
    area = cv2.contourArea(np.vstack([a, b[::-1]]).astype(np.float32))  # the lens's polygon
    longer = max(s1[1] - s1[0], s2[1] - s2[0])
    return longer, area / max(longer, 1e-9)


def _slivers(scene: Scene, max_length: float, max_gap: float) -> list[tuple[frozenset[int], tuple, tuple]]:
    """The slivers of a traced scene: two crossings that follow each other along both of their passages, each
    stretch between them at most ``max_length`` rope widths long, the lens they bound narrower on average than
    ``max_gap`` widths. Each as its two crossings' labels and its two stretches ``(strand, from, to)`` (arc
    lengths, px), the narrowest lens first."""
    passages: dict[int, list[tuple[float, int]]] = {}
    for c in scene.crossings.values():
        for q in (c.over, c.under):
            passages.setdefault(q.strand, []).append((q.arc_length, c.label))
    between: dict[frozenset[int], list[tuple[int, float, float]]] = {}
    for k, seq in passages.items():
        seq.sort()
        for (a, la), (b, lb) in zip(seq, seq[1:]):
            if la != lb:
                between.setdefault(frozenset((la, lb)), []).append((k, a, b))
    found = []
    for labels, stretches in between.items():
        if len(stretches) != 2:
            continue
        (k1, a1, b1), (k2, a2, b2) = stretches
        if k1 == k2 and not (b1 < a2 or b2 < a1):  # one stretch: the crossings' two passages are not a lens
            continue
        c = scene.crossings[min(labels)]
        width = max(scene.ropes[c.over.strand].width, scene.ropes[c.under.strand].width)
        longer, gap = _lens(scene, k1, (a1, b1), k2, (a2, b2))
        if longer <= max_length * width and gap <= max_gap * width:
            found.append((gap, sorted(labels), (labels, (k1, a1, b1), (k2, a2, b2))))
    return [s for *_, s in sorted(found, key=lambda f: (f[0], f[1]))]


def _without_slivers(polylines: list[np.ndarray], scene: Scene, max_length: float, max_gap: float,
                     make: Callable[[list[np.ndarray]], Scene]) -> tuple[list[np.ndarray], Scene] | None:  # fmt: skip
    """The polylines (and their scene, made by ``make``) with each sliver (:func:`_slivers`) undone, or None
    when none is.

    A trace that wavers across a rope it runs beside, or crosses at a shallow angle, crosses it two or three
    times where the rope crosses it once or not at all; a rope cannot make such a lens without lying on the
    other. One of the two stretches (the shorter first) is made straight from half a rope width before the lens
    to half a width after it (then one width, then one and a half); the change is kept only if it leaves every
    other crossing where it was (within half a width) and no new one."""
    from perception.scene import arc_lengths

    changed = False
    for _ in range(len(scene.crossings) // 2):
        done = False
        for labels, *stretches in _slivers(scene, max_length, max_gap):
            others = np.array([c.centre for label, c in scene.crossings.items() if label not in labels]).reshape(-1, 2)
            for (k, a, b), grow in itertools.product(sorted(stretches, key=lambda s: s[2] - s[1]), (0.5, 1.0, 1.5)):
                margin = grow * scene.ropes[k].width
                along = arc_lengths(polylines[k][:, :2])
                keep = ~((along > a - margin) & (along < b + margin))
                if keep.sum() < 2 or keep.all():
                    continue
                trial = [p[keep] if j == k else p for j, p in enumerate(polylines)]
                try:
                    again = make(trial)
                except KnotcoreError:
                    continue
                now = np.array([c.centre for c in again.crossings.values()]).reshape(-1, 2)
                if len(now) == len(others) and (len(now) == 0 or _matched(others, now, 0.5 * scene.ropes[k].width)):
                    polylines, scene, done = trial, again, True
                    break
            if done:
                break
        if not done:
            break
        changed = True
    return (polylines, scene) if changed else None


def _matched(a: np.ndarray, b: np.ndarray, radius: float) -> bool:
    """Whether every point of ``a`` has a point of ``b`` within ``radius``, and every point of ``b`` one of ``a``."""
    d = np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])
    return bool((d.min(axis=1) <= radius).all() and (d.min(axis=0) <= radius).all())


def _set_heights(polylines: list[np.ndarray], scene: Scene, votes: dict[int, float]) -> list[np.ndarray]:
    """Copies of the polylines whose heights near each crossing put the passage the vote favours on top."""
    from perception.scene import arc_lengths

    out = [p.copy() for p in polylines]
    for label, c in scene.crossings.items():
        top, bottom = (c.over, c.under) if votes[label] >= 0 else (c.under, c.over)
        reach = max(scene.ropes[c.over.strand].width, scene.ropes[c.under.strand].width)
        for q, z in ((top, 2.0), (bottom, -2.0)):  # a tent of height z: near crossings add up, not overwrite
            p = out[q.strand]
            p[:, 2] += z * np.clip(1.0 - np.abs(arc_lengths(p[:, :2]) - q.arc_length) / reach, 0.0, None)
    return out


def _centred(scene: Scene, f: _Field) -> Scene:
    """The scene with each crossing's centre (and box) moved to the middle of the overlap spot it lies in,
    when there is one within a rope width: traced lines run a little off the rope's axis, and at a shallow
    crossing that moves their intersection along the ropes."""
    import dataclasses

    crossings = {}
    for label, c in scene.crossings.items():
        r = max(scene.ropes[c.over.strand].width, scene.ropes[c.under.strand].width)
        x, y = c.centre
        x0, x1 = max(0, int(x - r)), min(f.w, int(x + r) + 1)
        y0, y1 = max(0, int(y - r)), min(f.h, int(y + r) + 1)
        ys, xs = np.nonzero(f.overlap[y0:y1, x0:x1])
        if len(xs):
            nx, ny = float(xs.mean() + x0), float(ys.mean() + y0)
            dx, dy = nx - x, ny - y
            b = c.box
            c = dataclasses.replace(c, centre=(nx, ny), box=(b[0] + dx, b[1] + dy, b[2] + dx, b[3] + dy))
        crossings[label] = c
    return dataclasses.replace(scene, crossings=crossings)


def _with_confidence(scene: Scene, votes: dict[int, float], sure: float = 0.5) -> tuple[Scene, list[int]]:
    """The scene with each crossing's confidence ``min(1, vote / sure)`` (the direction map's preference for
    the over passage); and the labels of crossings below 0.2."""
    import dataclasses

    crossings, unsure = {}, []
    for label, c in scene.crossings.items():
        conf = float(np.clip(votes[label] / sure, 0.0, 1.0))
        crossings[label] = dataclasses.replace(c, confidence=conf)
        if conf < 0.2:
            unsure.append(label)
    return dataclasses.replace(scene, crossings=crossings), unsure


class _Visited:
    """Points a trace has passed, on a grid of ``cell`` px, with the doubled-angle direction it had there,
    and how many separate times it passed through each cell."""

    def __init__(self, cell: float) -> None:
        self.cell = cell
        self.seen: dict[tuple[int, int], tuple[float, float]] = {}
        self.passes: dict[tuple[int, int], list[int]] = {}  # cell: the first step of each pass through it
        self.last: dict[tuple[int, int], int] = {}  # cell: the latest step in it

    def enter(self, p: _Point, step: int, apart: int) -> list[int]:
        """Record that the trace is at ``p`` at ``step``; a visit more than ``apart`` steps after the latest
        one in the cell is a new pass. Returns the first step of every pass through the cell so far."""
        key = int(p[0] // self.cell), int(p[1] // self.cell)
        passes = self.passes.setdefault(key, [])
        if step - self.last.get(key, -apart - 1) > apart:
            passes.append(step)
        self.last[key] = step
        return passes

    def add(self, p: _Point, c2: float, s2: float) -> None:
        self.seen[int(p[0] // self.cell), int(p[1] // self.cell)] = (c2, s2)

    def along(self, p: _Point, c2: float, s2: float, cos_limit: float) -> bool:
        """Whether the trace passed next to ``p`` before, running the same way (either sense)."""
        i, j = int(p[0] // self.cell), int(p[1] // self.cell)
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                v = self.seen.get((i + di, j + dj))
                if v is not None and v[0] * c2 + v[1] * s2 > cos_limit:
                    return True
        return False


@dataclass(frozen=True)
class _Piece:
    """A traced polyline; an end is loose when it stopped neither at a start nor at the border."""

    pts: np.ndarray
    head_loose: bool
    tail_loose: bool

    def loose(self, tail: bool) -> bool:
        return self.tail_loose if tail else self.head_loose

    def end(self, tail: bool) -> np.ndarray:
        return self.pts[-1] if tail else self.pts[0]

    def outward(self, tail: bool, back: int = 4) -> np.ndarray:
        p = self.pts if tail else self.pts[::-1]
        d = p[-1] - p[max(0, len(p) - 1 - back)]
        n = math.hypot(*d)
        return d / n if n else np.zeros(2)

    def reversed(self) -> _Piece:
        return _Piece(self.pts[::-1].copy(), self.tail_loose, self.head_loose)


def _median_at(a: np.ndarray, pts: np.ndarray) -> float:
    xi = np.clip(np.round(pts[:, 0]).astype(int), 0, a.shape[1] - 1)
    yi = np.clip(np.round(pts[:, 1]).astype(int), 0, a.shape[0] - 1)
    return float(np.median(a[yi, xi]))


def _at_border(pts: np.ndarray, w: int, h: int, within: float = 2.0) -> bool:
    """Whether either end of a polyline lies on the image border."""
    return any(p[0] <= within or p[1] <= within or p[0] >= w - 1 - within or p[1] >= h - 1 - within
               for p in (pts[0], pts[-1]))  # fmt: skip


def _straightness(pts: np.ndarray) -> float:
    """How far a polyline strays from the line through its ends, as a share of its length (0: straight)."""
    chord = pts[-1] - pts[0]
    n = math.hypot(*chord)
    if n == 0:
        return 1.0
    normal = np.array([-chord[1], chord[0]]) / n
    return float(np.abs((pts - pts[0]) @ normal).max()) / max(_length(pts), 1e-9)


def _touches(pts: np.ndarray, others: list[np.ndarray], radius: float) -> bool:
    """Whether any of the polylines ``others`` comes within ``radius`` px of the polyline ``pts``."""
    for o in others:
        d = np.hypot(pts[:, None, 0] - o[None, :, 0], pts[:, None, 1] - o[None, :, 1])
        if d.size and d.min() <= radius:
            return True
    return False


def _closed(pts: np.ndarray, radius: float) -> bool:
    """Whether a polyline comes back to where it began (ends within ``radius`` px, after going at least
    ``2 pi radius`` round): a ring."""
    return len(pts) > 2 and math.hypot(*(pts[-1] - pts[0])) <= radius and _length(pts) >= 2 * math.pi * radius


def _circle(pts: np.ndarray) -> tuple[tuple[float, float], float, float] | None:
    """The least-squares circle through the points (n, 2) (the algebraic fit: linear in the centre and
    ``r^2 - |c|^2``): centre, radius and the RMS distance of the points from it; None for collinear points."""
    x, y = pts[:, 0].astype(float), pts[:, 1].astype(float)
    a = np.column_stack([x, y, np.ones_like(x)])
    sol, _, rank, _ = np.linalg.lstsq(a, x * x + y * y, rcond=None)
    if rank < 3:
        return None
    cx, cy = sol[0] / 2.0, sol[1] / 2.0
    r2 = sol[2] + cx * cx + cy * cy
    if r2 <= 0:
        return None
    r = math.sqrt(r2)
    return (float(cx), float(cy)), r, float(np.sqrt(np.mean((np.hypot(x - cx, y - cy) - r) ** 2)))


def _length(pts: np.ndarray) -> float:
    return float(np.hypot(*np.diff(pts, axis=0).T).sum()) if len(pts) > 1 else 0.0


def _fmt(p: object) -> str:
    x, y = p  # type: ignore[misc]
    return f"({float(x):.0f}, {float(y):.0f})"


class _Field:
    """The maps in the forms the tracer reads: mask, unit direction (ux, uy), overlap, distance to background."""

    def __init__(self, mask: np.ndarray, ux: np.ndarray, uy: np.ndarray, overlap: np.ndarray, near: np.ndarray
                 ) -> None:  # fmt: skip
        import cv2

        self.mask, self.ux, self.uy, self.overlap, self.near = mask, ux, uy, overlap, near
        self.h, self.w = mask.shape
        self.dist = cv2.distanceTransform(mask.astype(np.uint8), cv2.DIST_L2, 3)
        self.cells = mask.astype(np.uint8).tobytes()  # the mask row by row: a byte is read faster than an array

    def _ij(self, p: np.ndarray) -> tuple[int, int] | None:
        x, y = round(float(p[0])), round(float(p[1]))  # Python's round of a float: numpy's, and much quicker
        if 0 <= x < self.w and 0 <= y < self.h:
            return y, x
        return None

    def on(self, p: np.ndarray) -> bool:
        ij = self._ij(p)
        return ij is not None and bool(self.mask[ij])

    def wide(self, p: np.ndarray, heading: np.ndarray, factor: float = 1.6) -> bool:
        """Whether the mask across ``p`` (along the normal to ``heading``) is much wider than the rope there:
        another passage crosses (a bend keeps the rope's width)."""
        nrm = np.array([-heading[1], heading[0]])
        width = self.local_width(p - 4.0 * heading)
        reach = int(2 * width) + 2
        run = 0
        for sign in (1.0, -1.0):
            for k in range(1, reach + 1):
                if not self.on(p + sign * k * nrm):
                    break
                run += 1
        return run + 1 > factor * width

    def depth(self, p: np.ndarray) -> float:
        ij = self._ij(p)
        return float(self.dist[ij]) if ij is not None else 0.0

    def dir_at(self, p: np.ndarray) -> np.ndarray | None:
        ij = self._ij(p)
        if ij is None or not self.mask[ij]:
            return None
        return np.array([self.ux[ij], self.uy[ij]])

    def centre(self, px: float, py: float, hx: float, hy: float, reach: int = 12, limit: float = 1.5
               ) -> tuple[float, float]:  # fmt: skip
        """The point (px, py) moved (at most ``limit`` px) toward the middle of the mask along the normal to
        the heading (hx, hy)."""
        nx, ny = -hy, hx
        cells, w, h = self.cells, self.w, self.h
        x, y = round(px), round(py)
        if not (0 <= x < w and 0 <= y < h and cells[y * w + x]):
            return px, py
        lo = 0  # the run of mask on either side of the point, in px along the normal
        while lo > -reach:
            x, y = round(px + (lo - 1) * nx), round(py + (lo - 1) * ny)
            if not (0 <= x < w and 0 <= y < h and cells[y * w + x]):
                break
            lo -= 1
        hi = 0
        while hi < reach:
            x, y = round(px + (hi + 1) * nx), round(py + (hi + 1) * ny)
            if not (0 <= x < w and 0 <= y < h and cells[y * w + x]):
                break
            hi += 1
        if lo == -reach or hi == reach:  # wider than the reach: a crossing or a blob, leave it
            return px, py
        shift = max(-limit, min(limit, 0.5 * (lo + hi)))
        return px + shift * nx, py + shift * ny

    def local_width(self, p: np.ndarray, back: float = 6.0) -> float:
        """Twice the largest distance to the background near ``p``: the rope's width there."""
        x0, y0 = max(0, int(p[0] - back)), max(0, int(p[1] - back))
        win = self.dist[y0 : int(p[1] + back) + 1, x0 : int(p[0] + back) + 1]
        return float(2.0 * win.max()) if win.size else 8.0

    def width_along(self, pts: np.ndarray) -> float:
        xi = np.clip(np.round(pts[:, 0]).astype(int), 0, self.w - 1)
        yi = np.clip(np.round(pts[:, 1]).astype(int), 0, self.h - 1)
        d = self.dist[yi, xi]
        d = d[d > 0]
        return float(2.0 * np.median(d)) if d.size else 1.0
