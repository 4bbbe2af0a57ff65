"""Benchmark single primitive moves in the simulation: how often one R1, R2 or end pull does what it should.

Run: ``.venv/bin/python bench/bench_primitives.py`` (``--seeds 2000-2009 --crossings 2,3 --kinds END,R2,R1``).
For every tangle seed and crossing count it makes the tangle (oracle perception, one rope, free ends),
takes the first move of each kind in the seed's order (``moves._common.seed_order``), plans its grasp as
the loop does (:func:`robot.choice.grasp_for`), executes it from the settled tangle and looks again: the
move did as predicted (the same diagram up to relabelling), made progress (fewer crossings, nothing out of
view), or made things worse (more crossings). One JSON line per (seed, crossings, kind) is appended to
``--results`` (a rerun resumes); the table is printed at the end (``--table-only`` prints it and stops).

``--lift``, ``--end-arc``, ``--choose ranked`` (the loop's own choice of the move, ``robot.choice.ranked_moves``,
instead of the seed's first) and ``--set robot.grasp.RING_RADIUS_PX=60`` (any module constant; booleans as true or
false) try variations; the key of a result holds them, so variations are kept apart in one file.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

import bench_settings
from tqdm import tqdm

DEFAULT_RESULTS = Path("out/bench_primitives.jsonl")


def _ints(text: str) -> list[int]:
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(v) for v in text.split(",")]


def run_one(
    seed: int, crossings: int, kind: str, lift: float, end_arc: float | None = None, choose: str = "seed"
) -> dict[str, Any]:
    """Make the tangle, execute the first ``kind`` move on it (``choose``: "seed", the first in the seed's
    order; "ranked", the loop's choice among the cheapest plans' first moves of that kind) and report what
    became of it."""
    from knotcore.primitives import MoveKind, find_moves
    from moves._common import seed_order
    from moves.abstract import AbstractMove
    from robot import loop
    from robot.choice import grasp_for, parse_costs, ranked_moves
    from robot.errors import RobotError
    from robot.sim.reach import reach_mask
    from robot.sim.tangles import TangleError, make_tangle
    from robot.sim.world import World, quiet

    rec: dict[str, Any] = {"seed": seed, "crossings": crossings, "kind": kind}
    t0 = time.perf_counter()
    with quiet(), World(seed=seed) as world:
        try:
            make_tangle(world, crossings, seed=seed)
        except TangleError:
            return {**rec, "outcome": "no tangle"}
        scene = loop.scene_from_world(world)
        d = world.ropes[0].spec.diameter
        mask = reach_mask(world.camera, tool=world.tool, heights=(d / 2, d / 2 + lift))
        if choose == "ranked":
            ranked = ranked_moves(
                scene, world, parse_costs("arm"), mask=mask, lift=lift, end_arc=end_arc, r1=loop.R1_MODE
            )
            ranked = [c for c in ranked if c.error is None and c.move.kind is MoveKind[kind]]
            if not ranked:
                return {**rec, "outcome": "no such move"}
            step = ranked[0].move
        else:
            found = find_moves(scene.diagram, [MoveKind[kind]])
            if not found:
                return {**rec, "outcome": "no such move"}
            step = AbstractMove.from_move(seed_order(scene.diagram, found)[0])
        try:
            move = step.to_move(scene.diagram)
            gplan, table, kept = grasp_for(scene, move, world, mask=mask, lift=lift, end_arc=end_arc, r1=loop.R1_MODE)
            rec["pull_px"] = round(gplan.pull_px, 1)
            rec["kept"] = round(kept, 3)  # the fraction of the planned pull the view and reach limits left
            rec["rule"] = gplan.rule.value
            if move.kind is MoveKind.END and move.end is not None:  # the rope from the grasp to the end
                rope = scene.ropes[gplan.strand]
                s = gplan.arc_length
                rec["end_arc_px"] = round(s if move.end[1] == "head" else rope.length - s, 1)
            loop._execute(world, move.kind, table, d, lift=lift, r1=loop.R1_MODE)
            world.settle(4.0)
            after = loop.scene_from_world(world)
        except (RobotError, ValueError) as e:
            return {**rec, "outcome": "failed", "error": str(e)[:200], "wall_s": round(time.perf_counter() - t0, 1)}
        before, now = len(scene.diagram), len(after.diagram)
        rec.update(before=before, after=now, as_predicted=loop.same_diagram(step.result, after.diagram))
        rec["left_view"] = loop._has_out_of_view_end(after.diagram)
        rec["outcome"] = "done"
        rec["wall_s"] = round(time.perf_counter() - t0, 1)
    return rec


def table(rows: list[dict[str, Any]]) -> str:
    """The markdown table of the results: per variant and kind, executed, as predicted, progress, worse."""
    by: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        if r.get("outcome") in ("done", "failed"):
            by[(r.get("variant", ""), r["kind"])].append(r)
    lines = [
        "| variant | move | executed | as predicted | fewer crossings (progress) | more crossings | failed |",
        "|---|---|---|---|---|---|---|",
    ]
    for (variant, kind), rs in sorted(by.items()):
        done = [r for r in rs if r["outcome"] == "done"]
        pred = sum(r["as_predicted"] for r in done)
        prog = sum(1 for r in done if r["after"] < r["before"] and not r["left_view"])
        worse = sum(1 for r in done if r["after"] > r["before"])
        failed = len(rs) - len(done)
        lines.append(f"| {variant or 'default'} | {kind} | {len(rs)} | {pred} | {prog} | {worse} | {failed} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; returns the exit code."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seeds", default="2000-2009")
    p.add_argument("--crossings", default="2,3")
    p.add_argument("--kinds", default="END,R2,R1")
    p.add_argument(
        "--lift", type=float, default=None, help="carry height above the rope (m; default the loop's, robot.loop.LIFT)"
    )
    p.add_argument("--end-arc", type=float, default=None, help="end pulls: this x the arc length (loop.end_target)")
    p.add_argument(
        "--choose",
        choices=("seed", "ranked"),
        default="seed",
        help="which move of a kind: the seed's first, or the loop's",
    )
    p.add_argument("--set", action="append", default=[], metavar="MODULE.NAME=VALUE", help="set a module constant")
    p.add_argument("--results", type=Path, default=DEFAULT_RESULTS)
    p.add_argument("--table-only", action="store_true")
    args = p.parse_args(argv)
    try:
        bench_settings.apply(args.set)  # first: a setting may change the defaults below (robot.loop.LIFT)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    from robot import loop

    lift = loop.LIFT if args.lift is None else args.lift
    extra = [f"lift={args.lift}"] if args.lift is not None else []
    extra += [f"end_arc={args.end_arc}"] if args.end_arc is not None else []
    extra += [f"choose={args.choose}"] if args.choose != "seed" else []
    variant = ",".join(sorted(args.set + extra))
    rows = [json.loads(line) for line in args.results.read_text().splitlines()] if args.results.exists() else []
    if not args.table_only:
        done = {(r.get("variant", ""), r["seed"], r["crossings"], r["kind"]) for r in rows}
        jobs = [
            (s, c, k)
            for c in _ints(args.crossings)
            for s in _ints(args.seeds)
            for k in args.kinds.split(",")
            if (variant, s, c, k) not in done
        ]
        args.results.parent.mkdir(parents=True, exist_ok=True)
        for s, c, k in tqdm(jobs, desc="moves"):
            rec = {"variant": variant, **run_one(s, c, k, lift, args.end_arc, args.choose)}
            rows.append(rec)
            with args.results.open("a") as f:
                f.write(json.dumps(rec) + "\n")
    print(table(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
