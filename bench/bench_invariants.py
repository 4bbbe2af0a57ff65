"""Time knotcore.invariants.alexander and jones on random closed knot diagrams.

Run from the repository root::

    .venv/bin/python bench/bench_invariants.py                         # the default sizes, 3 diagrams each
    .venv/bin/python bench/bench_invariants.py --alexander 50 --jones 24 --diagrams 10 --seed 7
    .venv/bin/python bench/bench_invariants.py --source braid          # without spherogram

Diagrams are ``spherogram.random_link(n, num_components=1, initial_map_gives_link=True,
simplify=None)`` (a uniformly random 4-valent planar map, crossings by coin flips, no simplification), read
with :func:`knotcore.notation.pd.parse_pd`; or, with ``--source braid``, closures of random braid words
on five strands whose permutation is one cycle. Diagram ``k`` of size ``n`` uses the seed
``seed + 1000 * n + k``, so runs repeat exactly. Reported per size: the crossings, then the best, median
and worst wall time over the diagrams (each the best of ``--repeats`` calls). Targets: Alexander of a
50-crossing diagram in at most 50 ms; Jones of 16 crossings and more "quickly".
"""

from __future__ import annotations

import argparse
import random
import statistics
import time
from collections.abc import Callable

from knotcore.diagram import Diagram, Passage, Strand
from knotcore.invariants import alexander, jones


def spherogram_knot(n: int, seed: int) -> Diagram:
    """A random knot diagram with exactly ``n`` crossings from spherogram's planar-map model."""
    import spherogram

    from knotcore.notation.pd import parse_pd

    random.seed(seed)
    link = spherogram.random_link(
        n, num_components=1, initial_map_gives_link=True, simplify=None, prime_decomposition=False
    )
    return parse_pd([tuple(x) for x in link.PD_code()])


def braid_knot(n: int, seed: int, strands: int = 5) -> Diagram:
    """The closure of a random ``n``-letter braid word on ``strands`` strands that closes to one component."""
    rng = random.Random(seed)
    while True:
        word = [rng.choice([1, -1]) * rng.randint(1, strands - 1) for _ in range(n)]
        perm = list(range(strands))
        for g in word:
            i = abs(g) - 1
            perm[i], perm[i + 1] = perm[i + 1], perm[i]
        pos, cycle = perm[0], 1
        while pos != 0:
            pos, cycle = perm[pos], cycle + 1
        if cycle == strands:
            break
    passages, pos = [], 0
    for _ in range(strands):
        for k, g in enumerate(word):
            i = abs(g) - 1
            if pos in (i, i + 1):
                # in σ_i the strand moving right (from i to i + 1) is over: a positive crossing
                passages.append(Passage(k + 1, (pos == i) == (g > 0)))
                pos = i + 1 if pos == i else i
    signs = {k + 1: (1 if g > 0 else -1) for k, g in enumerate(word)}
    return Diagram([Strand(tuple(passages), closed=True)], signs)


def best_time(f: Callable[[Diagram], object], d: Diagram, repeats: int) -> float:
    """The best wall time of ``repeats`` calls of ``f(d)``."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        f(d)
        best = min(best, time.perf_counter() - start)
    return best


def main(argv: list[str] | None = None) -> None:
    """Parse the options, time both invariants at every size and print one line per size."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--alexander", type=int, nargs="*", default=[10, 20, 50, 100], help="crossings")
    parser.add_argument("--jones", type=int, nargs="*", default=[10, 16, 24], help="crossings")
    parser.add_argument("--diagrams", type=int, default=3, help="random diagrams per size")
    parser.add_argument("--repeats", type=int, default=3, help="timed calls per diagram (the best counts)")
    parser.add_argument("--seed", type=int, default=0, help="base seed; diagram k of size n uses seed + 1000 n + k")
    parser.add_argument("--source", choices=["spherogram", "braid"], default="spherogram")
    args = parser.parse_args(argv)
    if args.diagrams < 1 or args.repeats < 1 or any(n < 1 for n in args.alexander + args.jones):
        parser.error("need --diagrams >= 1, --repeats >= 1 and sizes >= 1")
    make = spherogram_knot if args.source == "spherogram" else braid_knot
    print(f"source={args.source} diagrams={args.diagrams} repeats={args.repeats} seed={args.seed}")
    print(f"{'invariant':>9} {'crossings':>9} {'best ms':>9} {'median ms':>9} {'worst ms':>9}")
    for name, f, sizes in (("alexander", alexander, args.alexander), ("jones", jones, args.jones)):
        for n in sizes:
            diagrams = [make(n, args.seed + 1000 * n + k) for k in range(args.diagrams)]
            times = [1000 * best_time(f, d, args.repeats) for d in diagrams]
            crossings = "/".join(sorted({str(len(d)) for d in diagrams}))
            print(f"{name:>9} {crossings:>9} {min(times):>9.2f} {statistics.median(times):>9.2f} {max(times):>9.2f}")


if __name__ == "__main__":
    main()
