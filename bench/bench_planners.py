"""Benchmark: plan lengths and planning times of the three strategies on random rope diagrams.

Run: ``.venv/bin/python bench/bench_planners.py`` (``--help`` for the options). Diagrams come from random
3D walks (knotcore.curve): for each crossing count wanted, walks are drawn with a seeded generator until one
has exactly that many crossings (one rope: 1-12 crossings; two ropes: 1-8 in all), so a run is
reproducible. All ends are free unless ``--ends out_of_view`` (then only R3 and inverse moves may help, and
linked ropes cannot be separated). For each diagram the ``paper``, ``wakamatsu`` and ``optimal`` plans are made
with unit costs; the table gives mean plan lengths, how often and by how much the seed's order is longer
than optimal, the median and maximum planning time of each strategy, and how many optimal plans were proved
optimal. Target: ``optimal`` plans one-rope diagrams of up to 12 crossings in at most 1 s each.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from knotcore.curve import from_curves  # noqa: E402
from knotcore.diagram import Diagram  # noqa: E402
from knotcore.errors import GeometryError  # noqa: E402
from moves import plan  # noqa: E402

STRATEGIES = ("paper", "wakamatsu", "optimal")


def _walk(rng: np.random.Generator, points: int, start: np.ndarray) -> np.ndarray:
    steps = rng.normal(size=(points, 3))
    steps[0] = start
    steps[1:, 2] *= 0.5
    return np.cumsum(steps, axis=0)


def random_diagram(ropes: int, crossings: int, seed: int, ends: str = "free", max_tries: int = 20_000) -> Diagram:
    """A diagram of ``ropes`` random-walk ropes with exactly ``crossings`` crossings (deterministic in ``seed``).

    The walks get longer while they give too few crossings and shorter while they give too many.
    """
    rng = np.random.default_rng([seed, ropes, crossings])
    points = 3
    for tries in range(1, max_tries + 1):
        starts = rng.normal(scale=0.5, size=(ropes, 3))
        curves = [_walk(rng, points, starts[r]) for r in range(ropes)]
        try:
            d = from_curves(curves, ends=[(ends, ends)] * ropes).diagram
        except GeometryError:  # a near-degenerate crossing of the random walk: draw another
            continue
        if len(d) == crossings:
            return d
        if tries % 10 == 0:
            points = points + 1 if len(d) < crossings else max(2, points - 1)
    raise RuntimeError(f"no walk of {ropes} rope(s) gave {crossings} crossings in {max_tries} tries")


@dataclass
class Result:
    ropes: int
    crossings: int
    length: dict[str, int]
    reached: dict[str, bool]
    seconds: dict[str, float]
    proved: bool


def run_one(d: Diagram, max_nodes: int) -> tuple[dict[str, int], dict[str, bool], dict[str, float], bool]:
    """Plan ``d`` with every strategy: lengths, whether 0 was reached, seconds, and whether optimal was proved."""
    length, reached, seconds = {}, {}, {}
    proved = False
    for name in STRATEGIES:
        options = {"max_nodes": max_nodes} if name == "optimal" else {}
        t = time.perf_counter()
        p = plan(d, name, **options)
        seconds[name] = time.perf_counter() - t
        length[name], reached[name] = len(p), p.reached_zero
        if name == "optimal":
            proved = p.proved_optimal
    return length, reached, seconds, proved


def _progress(items: list, enabled: bool) -> Iterable:
    if not enabled:
        return items
    try:
        from tqdm import tqdm
    except ImportError:
        return items
    return tqdm(items, desc="planning", unit="diagram", leave=False)


def _cases(args: argparse.Namespace) -> Iterator[tuple[int, int, int]]:
    for ropes, top in ((1, args.one_rope), (2, args.two_ropes)):
        for n in range(1, top + 1):
            for i in range(args.per_count):
                yield ropes, n, args.seed * 1_000_003 + i


def _fmt_time(values: list[float]) -> str:
    return f"{statistics.median(values) * 1e3:7.1f} {max(values) * 1e3:7.1f}"


def table(results: list[Result]) -> str:
    """The table: one row per (ropes, crossings)."""
    head = (
        f"{'ropes':>5} {'cr':>3} {'n':>3} | {'zero p/w/o':>10} | {'paper':>5} {'waka':>5} {'opt':>5} | "
        f"{'p>opt':>5} {'+mv':>4} | {'paper ms med max':>16} | {'waka ms med max':>16} | {'opt ms med max':>16} | "
        f"{'proved':>6}"
    )
    lines = [head, "-" * len(head)]
    groups: dict[tuple[int, int], list[Result]] = {}
    for r in results:
        groups.setdefault((r.ropes, r.crossings), []).append(r)
    for (ropes, n), rs in sorted(groups.items()):
        every = [r for r in rs if all(r.reached.values())]
        longer = [r.length["paper"] - r.length["optimal"] for r in every if r.length["paper"] > r.length["optimal"]]
        mean = {s: f"{statistics.mean(r.length[s] for r in every):5.2f}" if every else "    -" for s in STRATEGIES}
        times = {s: [r.seconds[s] for r in rs] for s in STRATEGIES}
        cells = [
            f"{ropes:>5} {n:>3} {len(rs):>3}",
            f"{'/'.join(str(sum(r.reached[s] for r in rs)) for s in STRATEGIES):>10}",
            " ".join(mean[s] for s in STRATEGIES),
            f"{len(longer):>5} {(statistics.mean(longer) if longer else 0):4.2f}",
            *(f"{_fmt_time(times[s]):>16}" for s in STRATEGIES),
            f"{sum(r.proved for r in rs):>6}",
        ]
        lines.append(" | ".join(cells))
    return "\n".join(lines)


def summary(results: list[Result]) -> str:
    """How often the seed's order is longer than optimal and by how much, and the 1 s target."""
    both = [r for r in results if r.reached["paper"] and r.reached["optimal"]]
    excess = [r.length["paper"] - r.length["optimal"] for r in both]
    longer = [x for x in excess if x > 0]
    waka = [
        r.length["wakamatsu"] - r.length["optimal"] for r in results if r.reached["wakamatsu"] and r.reached["optimal"]
    ]
    one = [r.seconds["optimal"] for r in results if r.ropes == 1 and r.crossings <= 12]
    lines = [
        f"diagrams: {len(results)}; paper and optimal both reach 0 on {len(both)}",
        f"paper longer than optimal: {len(longer)}/{len(both)} ({100 * len(longer) / max(1, len(both)):.1f}%), "
        f"by {statistics.mean(longer) if longer else 0:.2f} moves on average (max {max(longer, default=0)}); "
        f"{100 * sum(excess) / max(1, sum(r.length['optimal'] for r in both)):.1f}% more moves in all",
        f"wakamatsu longer than optimal: {sum(x > 0 for x in waka)}/{len(waka)}",
        f"optimal, one rope <= 12 crossings: {sum(t <= 1.0 for t in one)}/{len(one)} within 1 s, "
        f"max {max(one, default=0):.3f} s",
        f"optimal proved optimal: {sum(r.proved for r in results)}/{len(results)}",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--per-count", type=int, default=10, help="diagrams per (ropes, crossings) (default 10)")
    ap.add_argument("--one-rope", type=int, default=12, help="one rope: 1..N crossings (default 12)")
    ap.add_argument("--two-ropes", type=int, default=8, help="two ropes: 1..N crossings in all (default 8)")
    ap.add_argument("--seed", type=int, default=0, help="base seed (default 0)")
    ap.add_argument("--ends", choices=["free", "out_of_view"], default="free", help="what the rope ends are")
    ap.add_argument("--max-nodes", type=int, default=100_000, help="optimal: states to generate (default 100000)")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    cases = list(_cases(args))
    results = []
    for ropes, n, seed in _progress(cases, not args.no_progress):
        d = random_diagram(ropes, n, seed, args.ends)
        length, reached, seconds, proved = run_one(d, args.max_nodes)
        results.append(Result(ropes, n, length, reached, seconds, proved))
    print(f"ends: {args.ends}; {args.per_count} diagram(s) per row; seed {args.seed}; unit costs")
    print("zero: how many plans of paper/wakamatsu/optimal reach 0 crossings; lengths: mean moves where all three do;")
    print("p>opt: how many of those the seed's order does in more moves than optimal, +mv: by how many on average")
    print(table(results))
    print()
    print(summary(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
