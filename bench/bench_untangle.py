"""Benchmark the perceive-plan-act loop in simulation: how often it untangles, in how many moves, and why not.

Run: ``.venv/bin/python bench/bench_untangle.py`` (defaults: 2 episodes per setting, one rope with 1-6
crossings and two ropes with 1-4 crossings (ends in view), oracle perception, strategies paper and
optimal; about 10-15 min on a 2-core machine). Scale up with ``--episodes 20``; choose settings with
``--one 1-6 --two 1-4 --strategies paper,optimal``; ``--jobs 2`` runs episodes in parallel processes.
``--vision`` adds vision-perception episodes (robot.loop.VisionPerceiver) when perception's models load.
``--set robot.choice.TIP_CARRIES=false`` (any module constant, as in bench_primitives.py; repeatable) runs the
loop with a constant changed; the settings are part of each episode's key.

Every episode is one line of JSON appended to ``--results`` (default ``out/bench_untangle.jsonl``) as soon as
it ends (with ``step_log``, a line per step: the diagram seen, the move, the grasp and any note); a rerun
skips the episodes already there (same ropes, crossings, strategy, perception, seed and
loop options), so an interrupted run resumes. Episode ``i`` of a setting uses tangle seed ``seed0 + i``, the
same for every strategy (paired). At the end a markdown table summarises the results file for the
settings asked for: success rate, moves per success against the optimal plan's length, observations that
differed from the prediction, stops by kind and wall time per episode; for vision, a second table counts the
frames misread (the perceived diagram is not the simulation's) and how many of them the predicted/observed check
caught.
"""

from __future__ import annotations

import argparse
import collections
import json
import math
import multiprocessing
import statistics
import sys
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import bench_settings
from tqdm import tqdm

DEFAULT_RESULTS = Path("out/bench_untangle.jsonl")


def _range(text: str) -> list[int]:
    if not text or text == "none":
        return []
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(v) for v in text.split(",")]


def episode_key(job: dict[str, Any]) -> str:
    """The identity of an episode in the results file."""
    opts = ",".join(f"{k}={job['options'][k]}" for k in sorted(job["options"]))
    opts += "".join(f",set:{item}" for item in sorted(job.get("settings", [])))
    return f"{job['ropes']}r-{job['crossings']}c-{job['strategy']}-{job['perception']}-s{job['seed']}-{opts}"


def run_job(job: dict[str, Any]) -> dict[str, Any]:
    """Make the tangle and run one episode; returns the JSON record (never raises for a failed episode)."""
    from robot.loop import OraclePerceiver, VisionPerceiver, run_episode
    from robot.sim.tangles import TangleError, make_tangle
    from robot.sim.world import World, quiet

    bench_settings.apply(job.get("settings", []))  # again in a spawned worker
    rec: dict[str, Any] = {k: job[k] for k in ("ropes", "crossings", "strategy", "perception", "seed")}
    rec["options"] = dict(job["options"])
    if job.get("settings"):
        rec["settings"] = list(job["settings"])
    rec["key"] = episode_key(job)
    t0 = time.perf_counter()
    perceiver = OraclePerceiver() if job["perception"] == "oracle" else VisionPerceiver()
    with quiet(), World(seed=job["seed"]) as world:
        try:
            make_tangle(world, job["crossings"], ropes=job["ropes"], ends="free", seed=job["seed"])
        except TangleError as e:
            rec.update(success=False, stop="tangle", reason=str(e), wall_s=round(time.perf_counter() - t0, 2))
            return rec
        rec["tangle_s"] = round(time.perf_counter() - t0, 2)
        ep = run_episode(world, perceiver, strategy=job["strategy"], **job["options"])
    rec.update(
        success=ep.success,
        stop=ep.stop,
        reason=ep.reason,
        moves=ep.moves,
        optimal=ep.optimal_moves,
        max_steps=ep.max_steps,
        default_budget=ep.default_budget,
        initial=ep.initial_code,
        final=ep.final_code,
        mismatches=ep.mismatches,
        mismatch_kinds=[s.mismatch for s in ep.steps if s.mismatch],
        crossings_seen=[_crossings(s.observed) for s in ep.steps],  # after each move: the episode's course
        move_kinds=[s.move["kind"] for s in ep.steps if s.move is not None and s.error is None],
        mismatch_after=[
            ep.steps[i - 1].move["kind"]
            for i in range(1, len(ep.steps))
            if ep.steps[i].matched_prediction is False and ep.steps[i - 1].move is not None
        ],
        step_log=[_step_line(s) for s in ep.steps],  # what each step saw and did, one line each
        truth=[s.truth for s in ep.steps],  # the simulation's diagram at each frame (None for the oracle)
        perception_errors=ep.perception_errors(),
        choices=[s.choice for s in ep.steps],  # why each step's move ranked first (None: not ranked)
        wall_s=round(time.perf_counter() - t0, 2),
    )
    return rec


def run_jobs(fn: Callable[[Any], Any], todo: list[Any], jobs: int, record: Callable[[Any], None]) -> None:
    """``record(fn(job))`` for every job, in this process (``jobs`` <= 1) or in that many spawned processes (not
    forked: a worker forked after torch has started its threads, for vision, hangs), as each finishes."""
    if jobs <= 1:
        for job in todo:
            record(fn(job))
        return
    with ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        for fut in as_completed([pool.submit(fn, j) for j in todo]):
            record(fut.result())


def pending(jobs: list[dict[str, Any]], results: Path) -> list[dict[str, Any]]:
    """The jobs with only those of their ``runs`` (tuples, each led by its key) that ``results`` does not hold
    yet; jobs left with none are dropped (a rerun resumes)."""
    done = {r["key"] for r in load(results)}
    todo = [{**j, "runs": [run for run in j["runs"] if run[0] not in done]} for j in jobs]
    return [j for j in todo if j["runs"]]


def append_records(
    fn: Callable[[Any], list[dict[str, Any]]], todo: list[Any], jobs: int, results: Path, desc: str
) -> None:
    """Run ``fn`` on every job (:func:`run_jobs`) and append the records each returns to ``results``, one JSON
    line each, as soon as its job ends (so an interrupted run keeps them), with a progress bar of jobs."""
    with results.open("a") as f, tqdm(total=len(todo), desc=desc) as bar:

        def record(recs: list[dict[str, Any]]) -> None:
            for rec in recs:
                f.write(json.dumps(rec) + "\n")
            f.flush()
            bar.update()

        run_jobs(fn, todo, jobs, record)


def _step_line(step: Any) -> str:
    """One step as a line: the diagram seen, the move (kind, crossings, end), the grasp summary, a note."""
    parts = [step.observed or "-"]
    if step.move is not None:
        end = step.move.get("end")
        parts.append(f"{step.move['kind']} {step.move['crossings']}" + (f" {end['side']}" if end else ""))
    if step.grasp is not None:
        parts.append(step.grasp["summary"])
    for text in (step.note, step.error):
        if text:
            parts.append(text)
    return " | ".join(parts)


def _crossings(code: str) -> int | None:
    """The crossing count of an observed diagram's code (None if it does not parse)."""
    from knotcore.notation import parse

    try:
        return len(parse(code))
    except ValueError:
        return None


def load(path: Path) -> list[dict[str, Any]]:
    """The records in a results file (lines that do not parse, from an interrupted write, are skipped)."""
    out = []
    if path.exists():
        for line in path.read_text().splitlines():
            try:
                out.append(json.loads(line))
            except json.JSONDecodeError:
                continue
    return out


def _mean(values: list[float]) -> float:
    return statistics.fmean(values) if values else math.nan


def _default_budget(record: dict[str, Any], step_budget: Callable[[int | None], int]) -> int:
    """The budget the loop would have had by default: the record's (``default_budget``); for records written
    before it was kept, the episode's own budget when it ran with the default, else the optimal plan's."""
    if record.get("default_budget") is not None:
        return int(record["default_budget"])
    if "max_steps" not in record.get("options", {}) and record.get("max_steps") is not None:
        return int(record["max_steps"])
    return step_budget(record.get("optimal"))


def table(records: list[dict[str, Any]]) -> str:
    """The markdown summary: one row per (ropes, crossings, strategy, perception). "in default budget" counts the
    successes within the budget the loop gives by default (:func:`robot.loop.step_budget` of the longer of the
    optimal plan and the plan it follows), for runs made with a larger ``--max-steps``."""
    from robot.loop import step_budget

    groups: dict[tuple, list[dict[str, Any]]] = collections.defaultdict(list)
    for r in records:
        groups[(r["ropes"], r["crossings"], r["strategy"], r["perception"])].append(r)
    lines = [
        "| ropes | crossings | strategy | perception | episodes | success | moves / success | optimal | "
        "mismatches / episode | stops (not success) | in default budget | wall s / episode |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for (ropes, crossings, strategy, perception), rs in sorted(groups.items()):
        made = [r for r in rs if r["stop"] != "tangle"]
        ok = [r for r in made if r["success"]]
        stops = collections.Counter(r["stop"] for r in rs if not r["success"])
        rate = f"{len(ok)}/{len(made)} ({100 * len(ok) / len(made):.0f}%)" if made else "-"
        moves = _mean([r["moves"] for r in ok])
        opt = _mean([r["optimal"] for r in ok if r.get("optimal") is not None])
        mism = _mean([r["mismatches"] for r in made])
        wall = _mean([r["wall_s"] for r in made])
        stop_text = ", ".join(f"{k} {v}" for k, v in stops.most_common()) or "-"
        in_budget = sum(1 for r in ok if r["moves"] <= _default_budget(r, step_budget))
        lines.append(
            f"| {ropes} | {crossings} | {strategy} | {perception} | {len(rs)} | {rate} | {moves:.2f} | {opt:.2f} | "
            f"{mism:.2f} | {stop_text} | {in_budget}/{len(made)} | {wall:.0f} |"
        )
    return "\n".join(lines)


def totals(records: list[dict[str, Any]]) -> str:
    """Mismatch kinds and the move that came before each mismatch, over all records."""
    kinds = collections.Counter(k for r in records for k in r.get("mismatch_kinds", []))
    after = collections.Counter(k for r in records for k in r.get("mismatch_after", []))
    done = collections.Counter(k for r in records for k in r.get("move_kinds", []))
    rows = ["| move | executed | followed by a mismatch |", "|---|---|---|"]
    for k in sorted(done):
        rows.append(f"| {k} | {done[k]} | {after[k]} ({100 * after[k] / done[k]:.0f}%) |")
    text = "\n".join(rows)
    if kinds:
        text += "\n\nMismatch kinds: " + ", ".join(f"{k}: {v}" for k, v in kinds.most_common())
    return text


def perception_table(records: list[dict[str, Any]]) -> str:
    """Perception errors of the episodes that recorded them (vision; robot.loop.Episode.perception_errors), per
    (ropes, crossings): frames misread, and how the predicted/observed check met them; "" when none did."""
    groups: dict[tuple, list[dict[str, int]]] = collections.defaultdict(list)
    for r in records:
        if r.get("perception_errors", {}).get("frames"):
            groups[(r["ropes"], r["crossings"], r["perception"])].append(r["perception_errors"])
    if not groups:
        return ""
    lines = [
        "| ropes | crossings | perception | frames | misread | caught by the check | no prediction to check | "
        "read as predicted | read right, not as predicted |",
        "|---|---|---|---|---|---|---|---|---|",
    ]

    def pct(k: int, n: int) -> str:
        return f"{k} ({100 * k / n:.0f}%)" if n else f"{k}"

    for (ropes, crossings, perception), es in sorted(groups.items()):
        n = {k: sum(e[k] for e in es) for k in es[0]}
        checkable = n["misread"] - n["unchecked"]
        lines.append(
            f"| {ropes} | {crossings} | {perception} | {n['frames']} | {pct(n['misread'], n['frames'])} | "
            f"{pct(n['caught'], checkable)} | {n['unchecked']} | {n['missed']} | {n['right_but_mismatched']} |"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--episodes", type=int, default=2, help="episodes per setting (default 2)")
    p.add_argument("--one", default="1-6", help="crossings for one rope (e.g. 1-6, 2,4 or none)")
    p.add_argument("--two", default="1-4", help="crossings for two ropes, ends in view (e.g. 1-4 or none)")
    p.add_argument("--strategies", default="paper,optimal")
    p.add_argument("--vision", action="store_true", help="also run with the vision pipeline, if its models load")
    p.add_argument("--vision-only", action="store_true", help="run the vision episodes only (no oracle ones)")
    p.add_argument("--seed0", type=int, default=1000, help="episode i uses tangle seed seed0 + i")
    p.add_argument("--results", type=Path, default=DEFAULT_RESULTS, help="JSON lines file (appended; resumed)")
    p.add_argument("--jobs", type=int, default=1, help="parallel processes")
    p.add_argument("--flip-beyond", type=float, default=None, help="robot.loop.flip_target's beyond")
    p.add_argument("--lift", type=float, default=None, help="carry height above the rope (m)")
    p.add_argument("--carry-speed", type=float, default=None, help="carry speed (m/s)")
    p.add_argument("--costs", default="arm", help="move costs: arm (robot.choice.ARM_COSTS), unit, or r1=4,r2=2")
    p.add_argument("--end-arc", type=float, default=None, help="end pull: x arc length (loop.end_target)")
    p.add_argument("--choose", choices=("geometry", "plan"), default=None, help="optimal: first move by")
    p.add_argument(
        "--max-steps", type=int, default=None, help="step budget (default robot.loop.step_budget: max(12, 3 x optimal))"
    )
    p.add_argument("--set", action="append", default=[], metavar="MODULE.NAME=VALUE", help="set a module constant")
    p.add_argument("--table-only", action="store_true", help="print the table of the results file and stop")
    args = p.parse_args(argv)
    try:
        bench_settings.apply(args.set)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2

    options: dict[str, Any] = {}
    for name in ("flip_beyond", "lift", "carry_speed", "costs", "end_arc", "choose", "max_steps"):
        if getattr(args, name) is not None:
            options[name] = getattr(args, name)
    perceptions = [] if args.vision_only else ["oracle"]
    if args.vision or args.vision_only:
        try:
            from robot.loop import VisionPerceiver

            VisionPerceiver()
            perceptions.append("vision")
        except Exception as e:  # any failure to load the models means no vision episodes
            print(f"vision: not run, the pipeline did not load ({type(e).__name__}: {e})", file=sys.stderr)
    jobs = [
        {"ropes": ropes, "crossings": n, "strategy": s, "perception": pc, "seed": args.seed0 + i, "options": options}
        | ({"settings": args.set} if args.set else {})
        for i in range(args.episodes)  # episode index outermost: an interrupted run covers every setting
        for ropes, ns in ((1, _range(args.one)), (2, _range(args.two)))
        for n in ns
        for s in args.strategies.split(",")
        for pc in perceptions
    ]
    wanted = {episode_key(j) for j in jobs}
    args.results.parent.mkdir(parents=True, exist_ok=True)
    if not args.table_only:
        done = {r["key"] for r in load(args.results)}
        todo = [j for j in jobs if episode_key(j) not in done]
        print(f"{len(jobs)} episodes asked for, {len(jobs) - len(todo)} already in {args.results}", file=sys.stderr)
        with args.results.open("a") as f, tqdm(total=len(todo), desc="episodes") as bar:

            def record(rec: dict[str, Any]) -> None:
                f.write(json.dumps(rec) + "\n")
                f.flush()
                bar.set_postfix_str(f"{rec['key'][:28]} {'ok' if rec['success'] else rec['stop']}")
                bar.update()

            run_jobs(run_job, todo, args.jobs, record)
    records = [r for r in load(args.results) if r["key"] in wanted]
    print(table(records))
    print()
    print(totals(records))
    errors = perception_table(records)
    if errors:
        print()
        print("Perception errors (frames whose diagram is not the simulation's; caught: of those with a prediction)")
        print(errors)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
