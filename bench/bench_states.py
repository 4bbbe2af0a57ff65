"""Benchmark loop variants from the states where whole episodes get stuck: replay, save, try each variant.

Whole episodes at 4-6 crossings take minutes each and are chaotic, so 18 of them cannot tell two loops apart
that differ by a few successes; most are lost at one crossing (docs/untangling.md, session 12). This script
takes the episodes of a ``bench_untangle.py`` results file (``--source``) that reached a state of ``--at``
crossings (default 1), replays each (same tangle seed, same loop options and settings) until that state, saves
the simulation there, and from it runs every variant for at most ``--moves`` moves (default 3), ``--repeats``
times. A variant is ``NAME:ITEM,ITEM`` where an item is ``MODULE.NAME=VALUE`` (a module constant, as
``--set``) or ``opt.NAME=VALUE`` (a :func:`robot.loop.run_episode` option such as ``opt.end_arc=1.2``);
``default:`` changes nothing. pybullet's restored state is not exact to the last bit (the same variant from the
same saved state can take other moves), so every run is a sample: the table pools them. ``--pictures DIR``
writes each run's step pictures (the camera image with the grasp and target marked) to a folder of its own.

Run: ``.venv/bin/python bench/bench_states.py --source out/bench_untangle.jsonl --variant default:
--variant arc:opt.end_arc=1.2 --jobs 2``. Each run is a line of JSON appended to ``--results`` (default
``out/bench_states.jsonl``) when its state is done; a rerun skips the runs already there. The table: per
variant, the runs, those that reached 0 crossings within the moves, the moves made from ``--at`` crossings and
how many of them left fewer crossings.
"""

from __future__ import annotations

import argparse
import collections
import sys
import time
from pathlib import Path
from typing import Any

import bench_settings
from bench_untangle import _crossings, append_records, load, pending

DEFAULT_RESULTS = Path("out/bench_states.jsonl")


def parse_variant(text: str) -> dict[str, Any]:
    """``NAME:ITEM,ITEM`` as ``{"name", "settings", "options"}`` (an option's value a number where it reads as
    one, None for ``none``: run_episode's default); raises ValueError naming the variant when it is malformed (no
    name, an item without ``=``)."""
    name, colon, spec = text.partition(":")
    if not colon or not name:
        raise ValueError(f"--variant {text!r}: expected NAME:ITEM,ITEM (ITEM: MODULE.NAME=VALUE or opt.NAME=VALUE)")
    settings, options = [], {}
    for item in filter(None, spec.split(",")):
        key, eq, value = item.partition("=")
        if not eq:
            raise ValueError(f"--variant {text!r}: {item!r} has no '='")
        if key.startswith("opt."):
            try:
                options[key[4:]] = None if value == "none" else float(value)
            except ValueError:
                options[key[4:]] = value  # a text option (costs=unit)
        else:
            settings.append(item)
    return {"name": name, "settings": settings, "options": options}


def states_from(records: list[dict[str, Any]], at: int) -> list[dict[str, Any]]:
    """The source episodes that reached ``at`` crossings after at least one move, with the move count to the first
    such state (``replay``)."""
    out = []
    for r in records:
        seen = r.get("crossings_seen") or []
        for i, n in enumerate(seen[1:], start=1):
            if n == at:
                out.append({**r, "replay": i})
                break
    return out


def run_key(source: dict[str, Any], at: int, moves: int, variant: dict[str, Any], repeat: int) -> str:
    """The identity of one run in the results file."""
    spec = ",".join(sorted(variant["settings"]) + [f"opt.{k}={v}" for k, v in sorted(variant["options"].items())])
    return f"{source['key']}|at{at}|m{moves}|{variant['name']}:{spec}|r{repeat}"


def run_state(job: dict[str, Any]) -> list[dict[str, Any]]:
    """Replay one source episode to its state and run the variants from there; one record per run."""

    from robot.loop import OraclePerceiver, run_episode, world_crossings
    from robot.sim.tangles import make_tangle
    from robot.sim.world import World, quiet

    src, at = job["source"], job["at"]
    bench_settings.apply(src.get("settings", []))  # the source episode's own settings (in a spawned worker too)
    options = {k: v for k, v in src["options"].items() if k != "max_steps"}
    out = []
    with quiet(), World(seed=src["seed"]) as world:
        make_tangle(world, src["crossings"], ropes=src["ropes"], ends="free", seed=src["seed"])
        t0 = time.perf_counter()
        ep = run_episode(world, OraclePerceiver(), strategy=src["strategy"], max_steps=src["replay"], **options)
        reached = world_crossings(world)
        base = {"source": src["key"], "ropes": src["ropes"], "crossings": src["crossings"], "seed": src["seed"],
                "at": at, "replay": src["replay"], "replay_stop": ep.stop, "reached": reached,
                "replay_s": round(time.perf_counter() - t0, 1)}  # fmt: skip
        if reached != at or ep.success:  # the code changed since the source ran, and the replay went elsewhere
            return [{**base, "key": k, "variant": v["name"], "repeat": r, "skipped": True} for k, v, r in job["runs"]]
        state = world.snapshot()  # pybullet's state and the ropes' rest turns, kept outside it
        for key, variant, repeat in job["runs"]:
            world.restore(state)
            t1 = time.perf_counter()
            with bench_settings.applied(variant["settings"]):
                run = run_episode(
                    world,
                    OraclePerceiver(),
                    strategy=src["strategy"],
                    max_steps=job["moves"],
                    out=Path(job["pictures"]) / f"{src['key']}-{variant['name']}-r{repeat}"
                    if job["pictures"]
                    else None,
                    **{**options, **variant["options"]},
                )
            codes = [s.observed for s in run.steps]
            out.append(
                {**base, "key": key, "variant": variant["name"], "repeat": repeat, "success": run.success,
                 "stop": run.stop, "seen": [_crossings(c) for c in codes], "codes": codes,
                 "rules": [f"{(s.move or {}).get('kind', '')}:{(s.grasp or {}).get('rule')}" for s in run.steps],
                 "choices": [s.choice for s in run.steps], "wall_s": round(time.perf_counter() - t1, 1)}
            )  # fmt: skip
    return out


def table(records: list[dict[str, Any]], at: int) -> str:
    """Per variant: states, runs, runs that reached 0 crossings, and the moves made from ``at`` crossings with how
    many left fewer (and more) crossings after them."""
    by: dict[str, list[dict[str, Any]]] = collections.defaultdict(list)
    for r in records:
        if not r.get("skipped"):
            by[r["variant"]].append(r)
    lines = [
        f"| variant | states | runs | reached 0 | moves from {at} crossing(s) | then fewer | then more |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, rs in by.items():
        made = fewer = more = 0
        for r in rs:
            seen = r["seen"]
            for a, b in zip(seen, seen[1:]):
                if a == at and b is not None:
                    made += 1
                    fewer += b < at
                    more += b > at
        ok = sum(1 for r in rs if r["success"])
        pct = f" ({100 * fewer / made:.0f}%)" if made else ""
        states = len({r["source"] for r in rs})
        lines.append(f"| {name} | {states} | {len(rs)} | {ok} | {made} | {fewer}{pct} | {more} |")
    skipped = {r["source"] for r in records if r.get("skipped")}
    if skipped:
        lines.append(
            f"\n{len(skipped)} source episode(s) did not reach the state on replay (the code changed): skipped"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--source", type=Path, required=True, help="a bench_untangle.py results file")
    p.add_argument("--at", type=int, default=1, help="the crossings of the state to start from (default 1)")
    p.add_argument("--moves", type=int, default=3, help="moves per run (default 3)")
    p.add_argument("--repeats", type=int, default=1, help="runs per variant and state (default 1)")
    p.add_argument("--variant", action="append", default=[], help="NAME:ITEM,ITEM (repeatable; default: default:)")
    p.add_argument("--results", type=Path, default=DEFAULT_RESULTS, help="JSON lines file (appended; resumed)")
    p.add_argument("--jobs", type=int, default=1, help="parallel processes (one source episode each)")
    p.add_argument("--pictures", type=Path, default=None, help="write each run's step pictures under this folder")
    p.add_argument("--table-only", action="store_true", help="print the table of the results file and stop")
    args = p.parse_args(argv)
    try:
        variants = [parse_variant(v) for v in args.variant or ["default:"]]
        for v in variants:  # a constant that does not exist, or a value that does not cast, before anything runs
            with bench_settings.applied(v["settings"]):
                pass
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if not args.source.exists():
        print(f"error: --source {args.source}: no such file", file=sys.stderr)
        return 2
    sources = states_from([r for r in load(args.source) if r.get("perception") == "oracle"], args.at)
    jobs = []
    for src in sources:
        runs = [(run_key(src, args.at, args.moves, v, i), v, i) for v in variants for i in range(args.repeats)]
        pictures = str(args.pictures) if args.pictures else None
        jobs.append({"source": src, "at": args.at, "moves": args.moves, "runs": runs, "pictures": pictures})
    wanted = {k for j in jobs for k, _, _ in j["runs"]}
    args.results.parent.mkdir(parents=True, exist_ok=True)
    if not args.table_only:
        todo = pending(jobs, args.results)
        print(f"{len(sources)} states of {args.at} crossing(s) in {args.source}; {len(todo)} to run", file=sys.stderr)
        append_records(run_state, todo, args.jobs, args.results, "states")
    print(table([r for r in load(args.results) if r["key"] in wanted], args.at))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
