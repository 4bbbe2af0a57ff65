"""Regenerate the pictures under docs/img: ``.venv/bin/python docs/make_pictures.py``."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from knotcore.curve import from_curves
from knotcore.diagram import Diagram, End, Passage, Strand
from knotcore.draw import draw
from knotcore.examples import example
from knotcore.notation import parse

IMG = Path(__file__).parent / "img"

PICTURES = {
    "notation-gauss-trefoil": ("(O1+ U2+ O3+ U1+ O2+ U3+)", "gauss: (O1+ U2+ O3+ U1+ O2+ U3+)"),
    "notation-gauss-open": ("O1 U2 O3 U1 O2 U3", "gauss: O1 U2 O3 U1 O2 U3 (open)"),
    "notation-gauss-two-ropes": ("... O1+ U2+ O3+ ... | ... U1+ O2+ U3+ U4+ O4+ ...", "two ropes, out of view"),
    "notation-knotinfo-4_1": ("[-1, 2, -3, 1, -4, 3, -2, 4]", "knotinfo: 4_1"),
    "notation-seed-single": ("1(1) 2(0) 3(1); 1 2 3 1 2 3", "seed: 1(1) 2(0) 3(1); 1 2 3 1 2 3"),
    "notation-seed-two": ("1(X1) 2(Z0); L1: 1 2 2 | L2: 1", "seed: 1(X1) 2(Z0); L1: 1 2 2 | L2: 1"),
    "notation-pd-open": ("X[4,2,5,1] X[6,4,7,3] X[2,6,3,5]", "pd: an open trefoil"),
}


def _passages(word: list[int]) -> tuple[Passage, ...]:
    return tuple(Passage(abs(x), x > 0) for x in word)


def gallery() -> None:
    """The drawing gallery (docs/img/draw-*.svg): classic knots, ends, a split diagram, a curve."""
    closed = {"closed": True}
    trefoil = Diagram.from_gauss_words([[1, -2, 3, -1, 2, -3]], **closed)
    figure_eight = Diagram.from_gauss_words([[1, -2, 3, -4, 2, -1, 4, -3]], **closed)
    ten_123 = Diagram.from_gauss_words(
        [[-1, 2, -3, 4, -5, 6, -7, 1, -8, 3, -9, 5, -10, 7, -2, 8, -4, 9, -6, 10]], **closed
    )
    free_ends = Diagram(
        [
            Strand(_passages([1, -2, 3, -4, 5]), head=End.OUT_OF_VIEW, tail=End.FREE),
            Strand(_passages([-3, 2, -1, 4, -5]), head=End.FREE, tail=End.OUT_OF_VIEW),
        ]
    )
    split = Diagram(
        [
            Strand(_passages([1, -2, 3, -1, 2, -3]), closed=True),
            Strand((), closed=True),
            Strand((), head=End.FREE, tail=End.OUT_OF_VIEW),
        ]
    )
    t = np.linspace(0.0, 2.0 * np.pi, 300, endpoint=False)
    points = np.stack([np.sin(t) + 2 * np.sin(2 * t), np.cos(t) - 2 * np.cos(2 * t), -np.sin(3 * t)], axis=1)
    curve = from_curves([points], closed=True)
    draw(trefoil, IMG / "draw-trefoil.svg", title="trefoil 3_1", signs=True)
    draw(figure_eight, IMG / "draw-figure-eight.svg", title="figure-eight 4_1", signs=True)
    draw(ten_123, IMG / "draw-10_123.svg", title="10_123")
    draw(free_ends, IMG / "draw-free-ends.svg", title="free and out-of-view ends", signs=True)
    draw(example("two-ropes"), IMG / "draw-tangle.svg", title="two ropes, ends out of view")
    draw(split, IMG / "draw-split.svg", title="a split diagram")
    draw(curve.diagram, IMG / "draw-curve.svg", geometry=(curve, [points]), title="from a 3D curve", signs=True)


def main() -> None:
    IMG.mkdir(exist_ok=True)
    for stem, (code, title) in PICTURES.items():
        is_closed = stem == "notation-knotinfo-4_1"
        draw(parse(code, closed=is_closed), IMG / f"{stem}.svg", title=title, signs=True)
    gallery()
    print(f"wrote {len(list(IMG.glob('*.svg')))} pictures to docs/img")


if __name__ == "__main__":
    main()
