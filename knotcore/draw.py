"""SVG drawings of diagrams, written as plain SVG text.

:func:`to_svg` draws a :class:`~knotcore.layout.Layout` (computed by :func:`~knotcore.layout.layout`, or
given as ``geometry``, for example polylines of a curve): each strand in its own colour as smooth Bezier
curves through the layout's points, broken near every crossing it passes under, with the crossing labels
placed in the freest corner next to each crossing, an orientation arrow on the longest stretch of every
strand, and optionally the crossing signs.

End markers:

- a free head is a filled dot, a free tail an open circle (both in the strand's colour);
- an out-of-view end (head or tail) is a dashed fade: the strand goes on past its end point as three
  dashes of falling opacity, pointing where the rope leaves the picture.

Element classes, for styling and for tests: ``strand`` groups (one per strand, ``data-strand`` is its
index, ``stroke`` its colour) of ``strand-piece`` paths; ``arrow`` paths; ``end`` markers (``end-free`` or
``end-out-of-view``, plus ``end-head`` or ``end-tail``); ``crossing-label`` and ``crossing-sign`` texts
(``data-crossing`` is the label, ``data-x`` and ``data-y`` the crossing's point in the picture); a
``title`` text when a title is given.

Examples
--------
>>> import xml.etree.ElementTree as ET
>>> from knotcore.diagram import Diagram
>>> svg = to_svg(Diagram.from_gauss_words([[1, -2, 3, -1, 2, -3]], closed=True), title="trefoil")
>>> root = ET.fromstring(svg)
>>> len([t for t in root.iter("{http://www.w3.org/2000/svg}text") if t.get("class") == "crossing-label"])
3
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING
from xml.sax.saxutils import escape, quoteattr

import numpy as np

from knotcore.diagram import Diagram, End
from knotcore.errors import GeometryError
from knotcore.layout import Layout, layout

if TYPE_CHECKING:
    from knotcore.curve import CurveDiagram

__all__ = ["PALETTE", "to_svg", "draw"]

PALETTE: tuple[str, ...] = (
    "#1f4e96",  # blue
    "#c0392b",  # red
    "#27853c",  # green
    "#e08214",  # orange
    "#7d3c98",  # purple
    "#138d90",  # teal
    "#a0522d",  # brown
    "#d4478f",  # pink
    "#5d6d7e",  # slate
    "#9a8f00",  # olive
)
"""Strand colours, used in order (strand ``s`` gets ``palette[s % len(palette)]``)."""


def _fmt(x: float) -> str:
    s = f"{x:.2f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _smooth_path(points: np.ndarray, closed: bool) -> str:
    """SVG path data for a smooth curve through ``points`` (cubic pieces, tangents from the neighbours,
    handles a third of each piece long so nothing overshoots)."""
    step = np.hypot(*np.diff(points, axis=0).T)
    pts = points[np.concatenate([[True], step > 0.05])]
    if closed and len(pts) > 2 and np.hypot(*(pts[0] - pts[-1])) <= 0.05:
        pts = pts[:-1]
    n = len(pts)
    if n < 2:
        return ""
    if closed:
        prev, nxt = np.roll(pts, 1, axis=0), np.roll(pts, -1, axis=0)
    else:
        prev = np.vstack([pts[:1], pts[:-1]])
        nxt = np.vstack([pts[1:], pts[-1:]])
    tangent = nxt - prev
    tangent /= np.maximum(np.hypot(*tangent.T), 1e-12)[:, None]
    pieces = n if closed else n - 1
    i = np.arange(pieces)
    j = (i + 1) % n
    h = np.hypot(*(pts[j] - pts[i]).T)[:, None] / 3.0
    c1, c2 = pts[i] + tangent[i] * h, pts[j] - tangent[j] * h
    rows = np.concatenate([c1, c2, pts[j]], axis=1)
    body = " ".join("C{:.2f},{:.2f} {:.2f},{:.2f} {:.2f},{:.2f}".format(*row) for row in rows.tolist())
    return f"M{pts[0, 0]:.2f},{pts[0, 1]:.2f} {body}" + (" Z" if closed else "")


def _cumulative(line: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(line, axis=0).T))])


def _cut(line: np.ndarray, acc: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """The part of ``line`` between arc lengths ``lo`` < ``hi`` (``acc`` its cumulative lengths)."""
    inside = line[(acc > lo) & (acc < hi)]
    start = np.array([np.interp(lo, acc, line[:, 0]), np.interp(lo, acc, line[:, 1])])
    stop = np.array([np.interp(hi, acc, line[:, 0]), np.interp(hi, acc, line[:, 1])])
    return np.vstack([start, inside, stop])


def _pieces(line: np.ndarray, closed: bool, gaps: list[tuple[float, float]]) -> list[np.ndarray]:
    """``line`` without the arc-length intervals in ``gaps`` (each (centre, half length))."""
    acc = _cumulative(line)
    total = float(acc[-1])
    if not gaps:
        return [line]
    if closed:
        # unroll twice so a kept piece may run over the start
        double = np.vstack([line, line[1:]])
        dacc = np.concatenate([acc, acc[1:] + total])
        spans = sorted(((c - h) % total, (c - h) % total + 2 * h) for c, h in gaps)
        out = []
        for i, (_lo, hi) in enumerate(spans):
            nxt = spans[i + 1][0] if i + 1 < len(spans) else spans[0][0] + total
            a, b = hi, nxt
            if a >= total:
                a, b = a - total, b - total
            if b > a:
                out.append(_cut(double, dacc, a, b))
        return out
    spans = sorted((c - h, c + h) for c, h in gaps)
    out = []
    pos = 0.0
    for lo, hi in spans:
        if lo > pos:
            out.append(_cut(line, acc, pos, lo))
        pos = max(pos, hi)
    if pos < total:
        out.append(_cut(line, acc, pos, total))
    return out


def _segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from each of ``points`` (k, 2) to the nearest of the segments ``a[i]``-``b[i]``."""
    if len(a) == 0:
        return np.full(len(points), np.inf)
    best = np.full(len(points), np.inf)
    step = max(1, 400_000 // max(len(a), 1))
    ab = b - a
    ll = np.maximum((ab**2).sum(axis=1), 1e-18)
    for k in range(0, len(points), step):
        p = points[k : k + step]
        t = np.clip(((p[:, None, :] - a[None]) * ab[None]).sum(axis=2) / ll[None], 0.0, 1.0)
        near = a[None] + t[:, :, None] * ab[None]
        best[k : k + step] = np.sqrt(((p[:, None, :] - near) ** 2).sum(axis=2)).min(axis=1)
    return best


def to_svg(
    diagram: Diagram,
    *,
    geometry: Layout | tuple[CurveDiagram, Sequence[np.ndarray]] | None = None,
    labels: bool = True,
    signs: bool = False,
    title: str | None = None,
    width: float = 480.0,
    stroke_width: float | None = None,
    gap: float | None = None,
    font_size: float | None = None,
    palette: Sequence[str] = PALETTE,
    background: str | None = "white",
    arrows: bool = True,
) -> str:
    """An SVG picture of ``diagram`` as a string.

    Parameters
    ----------
    diagram
        The diagram; unsigned ones are realized (the drawing then shows one of their realizations).
    geometry
        What to draw instead of a computed layout: a :class:`~knotcore.layout.Layout` (for example
        ``Layout.from_polylines(diagram, polylines)``), or a ``(CurveDiagram, polylines)`` pair from
        :func:`knotcore.curve.from_curves` and the polylines it read. Its strands must be the diagram's.
    labels, signs
        Write each crossing's label; write each crossing's sign (+ or -) next to it.
    title
        A heading drawn above the picture (also the SVG's ``<title>``).
    width
        Picture width in pixels; the height follows the drawing's shape.
    stroke_width, gap, font_size
        Strand width, the clearance (pixels) between an over strand and the broken ends of the under
        strand, and the label size; by default they follow the size of the smallest features.
    palette
        Strand colours (at least one), used in order.
    background
        A fill colour for the background, or ``None`` for a transparent picture.
    arrows
        Draw an orientation arrow on every strand.
    """
    if not palette:
        raise GeometryError("the palette needs at least one colour")
    if geometry is None:
        lay = layout(diagram)
    else:
        if isinstance(geometry, tuple) and len(geometry) == 2 and hasattr(geometry[0], "crossings"):
            geometry = Layout.from_curve(*geometry)
        if not isinstance(geometry, Layout):
            raise GeometryError(
                f"geometry must be a Layout or a (CurveDiagram, polylines) pair, got {type(geometry).__name__}"
            )
        if geometry.diagram.strands != diagram.strands:
            raise GeometryError("the geometry is of another diagram: its strands differ from the diagram's")
        lay = geometry
    drawn = lay.diagram
    strands = drawn.strands

    # -- the frame: layout units to pixels (y flips) ----------------------------------------------------
    x0, y0, x1, y1 = lay.bounds()
    span = max(x1 - x0, y1 - y0, 1e-9)
    rooms = np.array([p.room for p in lay.crossings.values()]) if lay.crossings else np.array([0.15 * span])
    base = max(8.0, 0.04 * width)
    margin = base * 1.6
    scale = (width - 2 * margin) / span
    room_px = rooms * scale
    small = float(np.median(room_px))
    sw = stroke_width if stroke_width is not None else float(np.clip(min(width / 110.0, 0.22 * small), 1.0, 6.0))
    fs = font_size if font_size is not None else float(np.clip(0.55 * float(np.median(room_px)), 9.0, 15.0))
    clearance = gap if gap is not None else 1.4 * sw
    title_h = 1.8 * max(fs, 12.0) if title else 0.0
    height = (y1 - y0) * scale + 2 * margin + title_h
    ox = margin + 0.5 * ((width - 2 * margin) - (x1 - x0) * scale)

    def px(points: np.ndarray) -> np.ndarray:
        out = np.empty_like(points, dtype=float)
        out[..., 0] = ox + (points[..., 0] - x0) * scale
        out[..., 1] = title_h + margin + (y1 - points[..., 1]) * scale
        return out

    lines = [px(np.asarray(line, dtype=float)) for line in lay.polylines]
    accs = [_cumulative(line) for line in lines]

    # -- where the stops are along each strand (arc lengths in pixels) -------------------------------
    def arc(passing) -> float:  # noqa: ANN001 - a Passing
        acc = accs[passing.strand]
        return float(acc[passing.segment] + passing.t * (acc[passing.segment + 1] - acc[passing.segment]))

    stops: list[list[float]] = [[] for _ in strands]
    where = {}
    for label, place in lay.crossings.items():
        ao, au = arc(place.over), arc(place.under)
        stops[place.over.strand].append(ao)
        stops[place.under.strand].append(au)
        where[label] = (ao, au)
    for s in range(len(strands)):
        stops[s].sort()

    stop_arrays = [np.array(x) for x in stops]

    def room_along(s: int, pos: float) -> float:
        """Half the distance from ``pos`` to the nearest other stop (or end) along strand ``s``."""
        total = float(accs[s][-1])
        d = np.abs(stop_arrays[s] - pos)
        d = d[d > 1e-9]
        if strands[s].closed:
            d = np.minimum(d, total - d)
            return 0.5 * float(d.min()) if len(d) else 0.25 * total
        return 0.5 * float(min(d.min() if len(d) else np.inf, pos, total - pos))

    # -- gaps in the under strands ----------------------------------------------------------------
    gaps: list[list[tuple[float, float]]] = [[] for _ in strands]
    points: dict[int, np.ndarray] = {}
    tangents: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    for label, place in lay.crossings.items():
        ao, au = where[label]
        so, su = place.over, place.under
        o = lines[so.strand][so.segment + 1] - lines[so.strand][so.segment]
        u = lines[su.strand][su.segment + 1] - lines[su.strand][su.segment]
        o, u = o / np.hypot(*o), u / np.hypot(*u)
        tangents[label] = (o, u)
        a = lines[so.strand][so.segment]
        points[label] = a + so.t * (lines[so.strand][so.segment + 1] - a)
        sin = max(abs(o[0] * u[1] - o[1] * u[0]), 0.3)
        half = (0.5 * sw + clearance) / sin + 0.5 * sw
        half = min(half, 0.9 * room_along(su.strand, au))
        gaps[su.strand].append((au, half))

    parts = []
    parts.append(
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{_fmt(width)}" height="{_fmt(height)}" '
        f'viewBox="0 0 {_fmt(width)} {_fmt(height)}" class="knot-diagram">'
    )
    plural = ("s" if len(drawn) != 1 else "", "s" if len(strands) != 1 else "")
    summary = f"{len(drawn)} crossing{plural[0]}, {len(strands)} strand{plural[1]}"
    parts.append(f"<title>{escape(title if title else 'diagram: ' + summary)}</title>")
    if background is not None:
        parts.append(f'<rect class="background" x="0" y="0" width="100%" height="100%" fill={quoteattr(background)}/>')
    if title:
        parts.append(
            f'<text class="title" x="{_fmt(width / 2)}" y="{_fmt(0.5 * title_h + margin * 0.4)}" '
            f'text-anchor="middle" dominant-baseline="central" font-family="Helvetica, Arial, sans-serif" '
            f'font-size="{_fmt(max(fs, 12.0) * 1.15)}" fill="#222">{escape(title)}</text>'
        )

    # -- strands ----------------------------------------------------------------------------------
    colours = [palette[s % len(palette)] for s in range(len(strands))]
    parts.append(
        f'<g class="strands" fill="none" stroke-width="{_fmt(sw)}" stroke-linecap="round" stroke-linejoin="round">'
    )
    for s, st in enumerate(strands):
        parts.append(f'<g class="strand" data-strand="{s}" stroke="{colours[s]}">')
        pieces = _pieces(lines[s], st.closed, gaps[s])
        whole = st.closed and not gaps[s]
        for piece in pieces:
            d = _smooth_path(piece, whole)
            if d:
                parts.append(f'<path class="strand-piece" d="{d}"/>')
        parts.append("</g>")
    parts.append("</g>")

    # -- ends ----------------------------------------------------------------------------------------
    parts.append('<g class="ends">')
    for (s, which), end in lay.ends.items():
        kind = strands[s].head if which == "head" else strands[s].tail
        tip = px(np.array(end.point))
        direction = np.array([end.direction[0], -end.direction[1]])
        room = end.room * scale
        if kind is End.OUT_OF_VIEW:
            length = max(min(7.0 * sw, 0.9 * room), 3.0 * sw)
            parts.append(
                f'<g class="end end-out-of-view end-{which}" data-strand="{s}" stroke="{colours[s]}" '
                f'stroke-width="{_fmt(sw)}" stroke-linecap="butt">'
            )
            for k, opacity in enumerate((0.75, 0.5, 0.25)):
                a = tip + direction * length * (k / 3.0 + 0.08)
                b = tip + direction * length * ((k + 0.6) / 3.0)
                parts.append(
                    f'<line x1="{_fmt(a[0])}" y1="{_fmt(a[1])}" x2="{_fmt(b[0])}" y2="{_fmt(b[1])}" '
                    f'stroke-opacity="{opacity}"/>'
                )
            parts.append("</g>")
        else:
            r = max(min(1.8 * sw, 0.8 * room), 0.9 * sw)
            fill = colours[s] if which == "head" else (background or "white")
            parts.append(
                f'<circle class="end end-free end-{which}" data-strand="{s}" cx="{_fmt(tip[0])}" cy="{_fmt(tip[1])}" '
                f'r="{_fmt(r)}" fill={quoteattr(fill)} stroke="{colours[s]}" stroke-width="{_fmt(0.8 * sw)}"/>'
            )
    parts.append("</g>")

    # -- orientation arrows: at the middle of each strand's longest stretch between stops -------------
    if arrows:
        parts.append('<g class="arrows">')
        for s, st in enumerate(strands):
            total = float(accs[s][-1])
            if total <= 0:
                continue
            marks = list(stops[s])
            if st.closed:
                if marks:
                    ring = marks + [marks[0] + total]
                    i = int(np.argmax(np.diff(ring)))
                    pos = (0.5 * (ring[i] + ring[i + 1])) % total
                else:
                    pos = 0.0
            else:
                ring = [0.0, *marks, total]
                i = int(np.argmax(np.diff(ring)))
                pos = 0.5 * (ring[i] + ring[i + 1])
            line, acc = lines[s], accs[s]
            k = int(np.clip(np.searchsorted(acc, pos) - 1, 0, len(line) - 2))
            t = (pos - acc[k]) / max(acc[k + 1] - acc[k], 1e-12)
            at = line[k] + t * (line[k + 1] - line[k])
            ahead = line[k + 1] - line[k]
            ahead = ahead / np.hypot(*ahead)
            side = np.array([-ahead[1], ahead[0]])
            size = max(4.2 * sw, 7.0)
            tip = at + ahead * 0.6 * size
            left, right = at - ahead * 0.4 * size + side * 0.45 * size, at - ahead * 0.4 * size - side * 0.45 * size
            notch = at - ahead * 0.15 * size
            parts.append(
                f'<path class="arrow" data-strand="{s}" fill="{colours[s]}" d="M{_fmt(tip[0])},{_fmt(tip[1])} '
                f"L{_fmt(left[0])},{_fmt(left[1])} L{_fmt(notch[0])},{_fmt(notch[1])} "
                f'L{_fmt(right[0])},{_fmt(right[1])} Z"/>'
            )
        parts.append("</g>")

    # -- labels and signs in the freest corners of each crossing ------------------------------------
    if (labels or signs) and lay.crossings:
        seg_a = np.concatenate([line[:-1] for line in lines])
        seg_b = np.concatenate([line[1:] for line in lines])
        seg_mid = 0.5 * (seg_a + seg_b)
        seg_half = 0.5 * np.hypot(*(seg_b - seg_a).T)
        font = "Helvetica, Arial, sans-serif"
        placed_at = np.zeros((len(lay.crossings) * 2, 2))
        placed_r = np.zeros(len(lay.crossings) * 2)
        n_placed = 0
        label_parts, sign_parts = [], []
        texts = {c: str(c) for c in lay.crossings}
        drawn_signs = drawn.signs if drawn.is_signed else lay.signs()
        for label in lay.crossings:
            o, u = tangents[label]
            p = points[label]
            corners = []
            for v in (o + u, u - o, -o - u, o - u):
                n = np.hypot(*v)
                if n > 1e-9:
                    corners.append(v / n)
            wanted = [("label", texts[label])] if labels else []
            if signs:
                wanted.append(("sign", "+" if drawn_signs[label] > 0 else "\u2212"))
            used: set[int] = set()
            at = f'data-x="{_fmt(p[0])}" data-y="{_fmt(p[1])}"'
            for kind, text in wanted:
                radius = 0.5 * fs * (0.62 * len(text) + 0.5)
                which = [(i, k) for i in range(len(corners)) for k in (1.0, 1.45)]
                cands = np.array([p + corners[i] * (radius + 0.5 * sw + 0.35 * fs) * k for i, k in which])
                reach = 2.0 * (radius + sw + fs) + 2.0 * radius
                near = np.hypot(*(seg_mid - p).T) < reach + seg_half
                free = np.minimum(_segment_distance(cands, seg_a[near], seg_b[near]) - 0.5 * sw, reach)
                if n_placed:
                    apart = np.hypot(*(cands[:, None, :] - placed_at[None, :n_placed]).transpose(2, 0, 1))
                    free = np.minimum(free, (apart - placed_r[None, :n_placed]).min(axis=1))
                # the picture's edges count as obstacles too: a label must not be cut off
                inside = np.minimum.reduce(
                    [cands[:, 0], width - cands[:, 0], cands[:, 1] - title_h, height - cands[:, 1]]
                )
                free = np.minimum(free, inside)
                score = np.minimum(free - radius, 0.0) * 10.0 + np.minimum(free - radius, fs)
                score -= 0.2 * radius * np.array([k for _i, k in which])
                score[[m for m, (i, _k) in enumerate(which) if i in used]] = -np.inf
                pick = int(np.argmax(score))
                best = cands[pick]
                used.add(which[pick][0])
                placed_at[n_placed], placed_r[n_placed] = best, radius
                n_placed += 1
                if kind == "label":
                    label_parts.append(
                        f'<text class="crossing-label" data-crossing="{label}" {at} x="{_fmt(best[0])}" '
                        f'y="{_fmt(best[1])}">{escape(text)}</text>'
                    )
                else:
                    colour = "#b03a2e" if drawn_signs[label] < 0 else "#1e7a34"
                    sign_parts.append(
                        f'<text class="crossing-sign" data-crossing="{label}" {at} x="{_fmt(best[0])}" '
                        f'y="{_fmt(best[1])}" fill="{colour}">{escape(text)}</text>'
                    )
        common = f'text-anchor="middle" dominant-baseline="central" font-family="{font}"'
        if label_parts:
            parts.append(f'<g class="labels" {common} font-size="{_fmt(fs)}" fill="#222">')
            parts.extend(label_parts)
            parts.append("</g>")
        if sign_parts:
            parts.append(f'<g class="signs" {common} font-size="{_fmt(fs * 1.05)}" font-weight="bold">')
            parts.extend(sign_parts)
            parts.append("</g>")
    parts.append("</svg>")
    return "\n".join(parts) + "\n"


def draw(diagram: Diagram, path: str | Path, **kw: object) -> None:
    """Write :func:`to_svg` of ``diagram`` to the file ``path`` (keyword arguments as for :func:`to_svg`)."""
    Path(path).write_text(to_svg(diagram, **kw), encoding="utf-8")  # type: ignore[arg-type]
