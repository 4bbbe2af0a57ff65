"""Benchmark: detecting all moves of a large diagram, and applying one (local face update vs rebuild).

Run: ``.venv/bin/python bench/bench_moves.py --crossings 2000``. Diagrams come from a random 3D walk
(knotcore.curve) so they look like real tangles, not like a pile of inverse moves.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from knotcore.cmap import Faces
from knotcore.curve import from_curves
from knotcore.diagram import Diagram
from knotcore.primitives import find_moves


def walk_diagram(target: int, seed: int) -> Diagram:
    """A random-walk rope with about ``target`` crossings (grows the walk until it has enough)."""
    rng = np.random.default_rng(seed)
    n = 200
    while True:
        steps = rng.normal(size=(n, 3))
        steps[:, 2] *= 0.3
        pts = np.cumsum(steps, axis=0)
        d = from_curves([pts]).diagram
        if len(d) >= target:
            return d
        n = int(n * 1.3)


def timeit(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def bench_one(target: int, seed: int, repeat: int) -> str:
    """One row of the table: build faces, detect all moves, apply one move, rebuild its faces."""
    d = walk_diagram(target, seed)
    fresh = Diagram._trusted(d.strands, dict(d.signs))
    t_faces = timeit(lambda: Faces.build(fresh.links, fresh.signs), repeat)
    _ = d.faces
    t_detect = timeit(lambda: find_moves(d), repeat)
    moves = find_moves(d)
    pick = next(m for m in moves if m.kind.value in ("R2", "R1", "R3"))

    def apply_once() -> None:
        pick.__dict__.pop("result", None)
        _ = pick.result

    t_apply = timeit(apply_once, repeat)
    r = pick.result
    t_rebuild = timeit(lambda: Faces.build(r.links, r.signs), repeat)
    return (
        f"{len(d):>9} {t_faces * 1e3:>7.2f}ms {t_detect * 1e3:>7.2f}ms {len(moves):>6} "
        f"{t_apply * 1e3:>7.3f}ms {t_rebuild * 1e3:>7.2f}ms   ({pick.kind.value})"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--crossings", type=int, nargs="+", default=[200, 2000])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    print("faces: build the faces from scratch; detect: find every move (faces built);")
    print("apply: one move with its local face update; rebuild: its faces from scratch instead")
    print(f"{'crossings':>9} {'faces':>9} {'detect':>9} {'moves':>6} {'apply':>9} {'rebuild':>9}")
    for target in args.crossings:
        print(bench_one(target, args.seed, args.repeat))


if __name__ == "__main__":
    main()
