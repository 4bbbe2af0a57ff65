"""Time knotcore.curve.from_curves on open 3D random walks (unit steps in uniformly random directions).

Run from the repository root::

    .venv/bin/python bench/bench_curve.py                  # 1k, 5k and 20k vertices, 7 repeats each
    .venv/bin/python bench/bench_curve.py --sizes 5000 --repeats 20 --seed 3

Each size uses its own seed (``seed + size``), so the walks are the same from run to run. Reported per
size: the number of crossings, then the best, median and worst wall time over the repeats (one warm-up
call first, not counted). The target is a 5,000-vertex walk in at most 0.1 s on one core.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from knotcore.curve import from_curves


def random_walk(n: int, *, seed: int, step: float = 1.0) -> np.ndarray:
    """``n`` points of a 3D walk from the origin with steps of length ``step`` in uniformly random directions."""
    rng = np.random.default_rng(seed)
    steps = rng.normal(size=(n - 1, 3))
    steps *= step / np.linalg.norm(steps, axis=1)[:, None]
    return np.concatenate([np.zeros((1, 3)), np.cumsum(steps, axis=0)])


def time_size(n: int, *, seed: int, repeats: int) -> tuple[int, list[float]]:
    """The number of crossings of the walk of ``n`` vertices and the wall times of ``repeats`` conversions."""
    points = random_walk(n, seed=seed + n)
    crossings = len(from_curves([points]).diagram)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        from_curves([points])
        times.append(time.perf_counter() - start)
    return crossings, times


def main(argv: list[str] | None = None) -> None:
    """Parse the options, time every size and print one line per size."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 5000, 20000], help="vertices per walk")
    parser.add_argument("--repeats", type=int, default=7, help="timed calls per size (after one warm-up)")
    parser.add_argument("--seed", type=int, default=0, help="base seed; size n uses seed + n")
    args = parser.parse_args(argv)
    if args.repeats < 1 or any(n < 2 for n in args.sizes):
        parser.error("need --repeats >= 1 and sizes >= 2")
    print(f"{'vertices':>9} {'crossings':>9} {'best s':>9} {'median s':>9} {'worst s':>9}  (repeats={args.repeats})")
    for n in args.sizes:
        crossings, times = time_size(n, seed=args.seed, repeats=args.repeats)
        print(f"{n:>9} {crossings:>9} {min(times):>9.4f} {statistics.median(times):>9.4f} {max(times):>9.4f}")


if __name__ == "__main__":
    main()
