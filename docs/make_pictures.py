"""Regenerate the pictures of docs/notation.md: ``.venv/bin/python docs/make_pictures.py``."""

from __future__ import annotations

from pathlib import Path

from knotcore.draw import draw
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


def main() -> None:
    IMG.mkdir(exist_ok=True)
    for stem, (code, title) in PICTURES.items():
        closed = stem == "notation-knotinfo-4_1"
        draw(parse(code, closed=closed), IMG / f"{stem}.svg", title=title, signs=True)
        print(f"wrote docs/img/{stem}.svg")


if __name__ == "__main__":
    main()
