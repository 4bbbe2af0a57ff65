"""Compare grasp constructions move by move: the same end pull, planned each way, made on a twin of the same scene.

Whole episodes are chaotic, and a grasp construction is one of many choices in them, so 36 episodes cannot tell
two constructions apart. This script takes saved scenes (``--scenes``, default the loop frames that
``python -m robot sim-dataset`` writes under ``data/``: one JSON per frame, the oracle's reading of the
simulation), keeps those of one rope with at least ``--min-crossings`` crossings, and in each picks one end pull
(seeded) among those whose end passes ``--ends`` (under, over or any) at its crossing and whose grasp the seed's
ring does not place (``--fallback-only``, the default; ``--all-rules`` takes any). For every variant it plans
the pull as the loop would (:func:`robot.choice.grasp_for`, with the variant's settings) and makes it on a twin
of the scene (:mod:`robot.rehearsal`: the ropes laid where the scene has them, settled; every variant from the
same state; the twin is deterministic, so the comparison is paired). A variant is ``NAME:MODULE.NAME=VALUE,...``
(module constants, as bench_untangle.py's ``--set``); ``NAME:`` changes nothing.

Run: ``.venv/bin/python bench/bench_twin_pulls.py --variant ring: --variant near:robot.grasp.FALLBACK_NEAR=true
--limit 200 --jobs 2``. Every pull made is a line of JSON appended to ``--results`` (default
``out/bench_twin_pulls.jsonl``); a rerun makes only the ones not there. The table: per variant, the pulls made,
the mean change in crossings (pulls that ran and kept the rope in view), how many reached the crossings the
move was planned to leave and how many added crossings, the rope dragged out of view, simulation problems; then
each variant against the first, on the scenes where both ran: fewer crossings, more, and the mean difference.

The twin is a foresight, not the loop: its ropes take the shape they were laid in as their rest shape, and in
session 26 a construction it favoured (28 pulls better, 13 worse) did worse in the loop's own episodes
(docs/untangling.md). Confirm a change it favours there.
"""

from __future__ import annotations

import argparse
import collections
import glob
import random
import sys
import time
from pathlib import Path
from typing import Any

import bench_settings
from bench_states import parse_variant
from bench_untangle import append_records, load, pending

DEFAULT_RESULTS = Path("out/bench_twin_pulls.jsonl")
DEFAULT_SCENES = "data/sim-*/scenes/*.json"

_WORLD: dict[str, Any] = {}  # one arm and rope per process: the twin takes the rope's make, the plan the arm's


def _world() -> dict[str, Any]:
    """This process's world (an arm in its park pose and one settled rope: the physics the twins copy), the
    rope's diameter and the arm's reach mask; made on first use."""
    if not _WORLD:
        from robot import loop
        from robot.sim.reach import reach_mask
        from robot.sim.tangles import make_tangle
        from robot.sim.world import World, quiet

        with quiet():
            world = World(seed=0)
            make_tangle(world, 1, ropes=1, ends="free", seed=0)
        diameter = world.ropes[0].spec.diameter
        mask = reach_mask(world.camera, tool=world.tool, heights=(diameter / 2, diameter / 2 + loop.LIFT))
        _WORLD.update(world=world, diameter=diameter, mask=mask)
    return _WORLD


def cases(paths: list[str], min_crossings: int, ends: str, fallback_only: bool, seed: int) -> list[dict[str, Any]]:
    """One end pull per qualifying scene (module docstring), as ``{"scene", "end", "crossing"}``, shuffled by
    ``seed``."""
    from knotcore.primitives import find_moves
    from perception.errors import SceneError
    from perception.scene import Scene
    from robot.grasp import GraspError, GraspRule, end_passage, plan_grasp

    rng = random.Random(seed)
    out = []
    for path in sorted(paths):
        try:
            scene = Scene.from_json(Path(path))
        except SceneError:
            continue
        if len(scene.ropes) != 1 or len(scene.diagram) < min_crossings:
            continue
        pulls = []
        for m in find_moves(scene.diagram, ["END"]):
            strand, side = m.end
            crossing = scene.crossings[m.crossings[0]]
            over = end_passage(scene, strand, side, m.crossings[0]) is crossing.over
            if ends != "any" and over != (ends == "over"):
                continue
            try:
                rule = plan_grasp(scene, m).rule
            except GraspError:
                continue
            if not fallback_only or rule is GraspRule.POLYLINE_FALLBACK:
                pulls.append({"scene": path, "end": list(m.end), "crossing": m.crossings[0]})
        if pulls:
            out.append(rng.choice(pulls))
    rng.shuffle(out)
    return out


def run_key(case: dict[str, Any], variant: dict[str, Any]) -> str:
    """The identity of one pull in the results file."""
    end = f"{case['end'][0]}{case['end'][1]}"
    return f"{case['scene']}|{end}|c{case['crossing']}|{variant['name']}:{','.join(sorted(variant['settings']))}"


def run_case(job: dict[str, Any]) -> list[dict[str, Any]]:
    """Plan the case's pull with each variant and make each on a twin of its scene; one record per variant."""
    from knotcore.primitives import MoveKind, find_moves
    from perception.scene import Scene
    from robot import loop
    from robot.choice import grasp_for
    from robot.errors import RobotError
    from robot.rehearsal import rehearse
    from robot.sim.twin import TwinError
    from robot.sim.world import quiet

    w = _world()
    world, diameter = w["world"], w["diameter"]
    case = job["case"]
    scene = Scene.from_json(Path(case["scene"]))
    move = next(m for m in find_moves(scene.diagram, ["END"]) if list(m.end) == case["end"])
    base = {"scene": case["scene"], "end": case["end"], "crossing": case["crossing"], "crossings": len(scene.diagram),
            "planned": len(move.result)}  # fmt: skip
    made, records = [], []
    for key, variant in job["runs"]:
        rec = {**base, "key": key, "variant": variant["name"]}
        try:
            with bench_settings.applied(variant["settings"]):
                gplan, table, kept = grasp_for(scene, move, world, mask=w["mask"], lift=loop.LIFT, r1=loop.R1_MODE)
                motion = loop._motion(world, MoveKind.END, table, diameter, lift=loop.LIFT)
        except (RobotError, ValueError) as e:
            records.append({**rec, "error": f"not planned: {e}"})
            continue
        rec.update(rule=gplan.rule.value, grasp=gplan.grasp, target=gplan.target, pull_px=round(gplan.pull_px, 1),
                   kept=round(kept, 3))  # fmt: skip
        made.append(((table, motion, variant), rec))

    def run(twin: Any, option: tuple[Any, Any, dict[str, Any]]) -> None:
        table, motion, variant = option
        with bench_settings.applied(variant["settings"]):
            loop._execute(twin, MoveKind.END, table, diameter, motion=motion, rehearsal=True, lift=loop.LIFT)
            twin.settle(loop.REHEARSAL_SETTLE_S, speed=loop.SETTLE_SPEED, hold=loop.SETTLE_HOLD)

    t0 = time.perf_counter()
    try:
        with quiet():
            outcomes = rehearse(scene, world, [option for option, _ in made], run)
    except TwinError as e:
        return records + [{**rec, "error": f"no twin: {e}"} for _, rec in made]
    wall = (time.perf_counter() - t0) / max(1, len(outcomes))
    out = []
    for (_, rec), o in zip(made, outcomes):
        seen = {("crossings_after" if k == "crossings" else k): v for k, v in o.to_json().items()}
        out.append({**rec, **seen, "wall_s": round(wall, 1)})
    return records + out


def _change(r: dict[str, Any]) -> int | None:
    """The pull's change in crossings, or None when it did not run, met a simulation problem or left the view."""
    if "error" in r or r.get("problem") or r.get("left_view") or r.get("crossings_after") is None:
        return None
    return int(r["crossings_after"]) - int(r["crossings"])


def table(records: list[dict[str, Any]], names: list[str]) -> str:
    """The markdown summary (module docstring) for the variants ``names``, the first the reference."""
    by: dict[str, dict[str, dict[str, Any]]] = collections.defaultdict(dict)
    for r in records:
        by[r["variant"]][f"{r['scene']}|{r['end']}|{r['crossing']}"] = r
    lines = [
        "| variant | pulls made | mean change | reached planned | added | out of view | problem | not made |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name in names:
        rs = list(by[name].values())
        made = [r for r in rs if "error" not in r]
        d = [c for c in map(_change, made) if c is not None]
        reached = sum(1 for r in made if _change(r) is not None and r["crossings_after"] <= r["planned"])
        mean = f"{sum(d) / len(d):+.2f}" if d else "-"
        lines.append(
            f"| {name} | {len(made)} | {mean} | {reached} | {sum(c > 0 for c in d)} | "
            f"{sum(1 for r in made if r.get('left_view'))} | {sum(1 for r in made if r.get('problem'))} | "
            f"{len(rs) - len(made)} |"
        )
    if len(names) > 1:
        lines += ["", f"| variant against {names[0]} | scenes | fewer crossings | more | mean difference |",
                  "|---|---|---|---|---|"]  # fmt: skip
        ref = by[names[0]]
        for name in names[1:]:
            pairs = [(_change(ref[k]), _change(r)) for k, r in by[name].items() if k in ref]
            pairs = [(a, b) for a, b in pairs if a is not None and b is not None]
            diff = f"{sum(b - a for a, b in pairs) / len(pairs):+.2f}" if pairs else "-"
            fewer, more = sum(b < a for a, b in pairs), sum(b > a for a, b in pairs)
            lines.append(f"| {name} | {len(pairs)} | {fewer} | {more} | {diff} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scenes", default=DEFAULT_SCENES, help=f"a glob of scene JSON files (default {DEFAULT_SCENES})")
    p.add_argument("--min-crossings", type=int, default=3, help="scenes with at least this many crossings (3)")
    p.add_argument("--ends", choices=("under", "over", "any"), default="under", help="the pulled end passes (under)")
    p.add_argument("--all-rules", action="store_true", help="any end pull, not only those the seed's ring fails")
    p.add_argument("--limit", type=int, default=200, help="at most this many scenes (default 200)")
    p.add_argument("--seed", type=int, default=7, help="picks and shuffles the pulls (default 7)")
    p.add_argument("--variant", action="append", default=[], help="NAME:MODULE.NAME=VALUE,... (repeatable)")
    p.add_argument("--results", type=Path, default=DEFAULT_RESULTS, help="JSON lines file (appended; resumed)")
    p.add_argument("--jobs", type=int, default=1, help="parallel processes (one scene each)")
    p.add_argument("--table-only", action="store_true", help="print the table of the results file and stop")
    args = p.parse_args(argv)
    try:
        variants = [parse_variant(v) for v in args.variant or ["default:"]]
        for v in variants:
            if v["options"]:
                raise ValueError(f"--variant {v['name']}: only module constants (MODULE.NAME=VALUE), not opt.")
            with bench_settings.applied(v["settings"]):  # a constant that does not exist, before anything runs
                pass
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if len({v["name"] for v in variants}) < len(variants):
        print("error: two variants have the same name", file=sys.stderr)
        return 2
    paths = glob.glob(args.scenes)
    if not paths:
        print(f"error: --scenes {args.scenes}: no files (python -m robot sim-dataset writes them)", file=sys.stderr)
        return 2
    picked = cases(paths, args.min_crossings, args.ends, not args.all_rules, args.seed)[: args.limit]
    jobs = [{"case": c, "runs": [(run_key(c, v), v) for v in variants]} for c in picked]
    wanted = {k for j in jobs for k, _ in j["runs"]}
    args.results.parent.mkdir(parents=True, exist_ok=True)
    if not args.table_only:
        todo = pending(jobs, args.results)
        print(f"{len(picked)} end pulls picked from {len(paths)} scene files; {len(todo)} to run", file=sys.stderr)
        append_records(run_case, todo, args.jobs, args.results, "scenes")
    print(table([r for r in load(args.results) if r["key"] in wanted], [v["name"] for v in variants]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
