"""``python -m robot``: the untangling loop in simulation.

``python -m robot untangle [--seed S] [--ropes 1|2] [--crossings N] [--oracle] [--strategy optimal|paper|wakamatsu]
[--costs arm|unit|r1=4,...] [--max-steps K] [--out DIR] [--json] [--gui]`` makes a random tangle (seeded),
then perceives, plans and acts until 0 crossings or a failure, printing each step and writing a run folder:
one picture per step (the camera image with grasp and target marked; for vision also the annotated
recognition), ``summary.gif`` and ``report.json``. Bad input exits 2 with one ``error:`` line; an episode
that does not reach 0 exits 1.

``python -m robot sim-dataset --out DIR --count N [--ropes 1|2] [--crossings LO HI] [--seed S] [--moves K]
[--loop oracle|vision]``
writes rendered tangles with their ground truth in the synthetic data folders' layout (:mod:`robot.sim.dataset`),
for training perception on the simulated camera; with ``--moves`` also the frames of up to K moves of the
loop on each (choosing its moves on the oracle's scene, or with ``--loop vision`` on the vision pipeline's).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from robot.sim.dataset import LOOPS

__all__ = ["main", "build_parser", "DEFAULT_SCENE"]

#: the built-in default scene of the README's main command: one rope, two crossings, seed 3
DEFAULT_SCENE = {"seed": 3, "ropes": 1, "crossings": 2}


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``python -m robot``."""
    parser = argparse.ArgumentParser(prog="python -m robot", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("untangle", help="untangle a random tangle in simulation")
    p.add_argument("--seed", type=int, default=DEFAULT_SCENE["seed"], help="seeds the tangle (default 3)")
    p.add_argument("--ropes", type=int, choices=(1, 2), default=DEFAULT_SCENE["ropes"])
    p.add_argument("--crossings", type=int, default=DEFAULT_SCENE["crossings"], help="1-8 (one rope), 1-6 (two)")
    p.add_argument("--ends", choices=("free", "out"), default="free", help="two ropes: ends in view or out of view")
    p.add_argument("--oracle", action="store_true", help="perceive from the ropes' links instead of the camera image")
    p.add_argument(
        "--vision",
        choices=("trace", "seed"),
        default="trace",
        help="the vision pipeline without --oracle: trace (default) or the seed's",
    )
    p.add_argument("--strategy", default="optimal", help="a moves strategy: optimal (default), paper, wakamatsu")
    p.add_argument("--costs", default="arm", help="move costs: arm (default: end pulls first), unit, or e.g. r1=4,r2=2")
    p.add_argument(
        "--max-steps", type=int, default=None, help="step budget in moves (default: max(12, 3 x the optimal plan))"
    )
    p.add_argument(
        "--rehearse",
        type=int,
        default=None,
        help="candidate moves tried on a twin of the scene before a move at <= 2 crossings, up to the first "
        "that does as planned (default 3; 0: none)",
    )
    p.add_argument("--out", default="out/untangle", help="run folder (pictures, summary.gif, report.json)")
    p.add_argument("--json", action="store_true", help="print the report as JSON instead of the step lines")
    p.add_argument("--gui", action="store_true", help="open pybullet's window (needs a display)")
    d = sub.add_parser("sim-dataset", help="write rendered tangles with ground truth, for training perception")
    d.add_argument("--out", required=True, help="data folder (resumes an interrupted run)")
    d.add_argument("--count", type=int, required=True)
    d.add_argument("--ropes", type=int, choices=(1, 2), default=1)
    d.add_argument("--crossings", type=int, nargs=2, default=(1, 6), metavar=("LO", "HI"))
    d.add_argument("--seed", type=int, default=0)
    d.add_argument(
        "--moves",
        type=int,
        default=0,
        help="then let the loop work on each tangle for up to this many moves and write every frame it sees",
    )
    d.add_argument(
        "--loop",
        choices=LOOPS,
        default="oracle",
        help="with --moves: the loop chooses its moves on the oracle's scene (default) or on the vision "
        "pipeline's reading (the frames a vision episode meets; the ground truth is the oracle's)",
    )
    d.add_argument("--no-progress", action="store_true")
    return parser


def _sim_dataset(args: argparse.Namespace) -> int:
    from robot.sim.dataset import write_sim_dataset

    try:
        out = write_sim_dataset(args.out, args.count, ropes=args.ropes, crossings=tuple(args.crossings),
                                seed=args.seed, moves=args.moves, loop=args.loop,
                                progress=not args.no_progress)  # fmt: skip
    except ValueError as e:
        return _error(str(e))
    print(f"{out}: {len(list((out / 'scenes').glob('*.json')))} scene(s)")
    return 0


def _rehearsed(t: dict) -> str:
    """What one rehearsal (a step's ``choice.rehearsal`` entry) left, in a few words: its simulation problem, or
    the crossings seen, for a rope dragged out of view those of its whole length."""
    if t["problem"]:
        return str(t["problem"])
    if t["crossings"] is None:
        return "no rope in view"
    if t["left_view"]:
        return f"{t.get('whole_crossings', t['crossings'])}, rope out of view"
    return str(t["crossings"])


def _error(message: str) -> int:
    print(f"error: {message}", file=sys.stderr)
    return 2


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    args = build_parser().parse_args(argv)
    if args.command == "sim-dataset":
        return _sim_dataset(args)
    limit = 8 if args.ropes == 1 else 6
    if not 1 <= args.crossings <= limit:
        return _error(f"--crossings must be 1-{limit} for {args.ropes} rope(s), got {args.crossings}")
    if args.max_steps is not None and args.max_steps < 1:
        return _error(f"--max-steps must be at least 1, got {args.max_steps}")
    if args.rehearse is not None and args.rehearse < 0:
        return _error(f"--rehearse must be 0 or more (candidate moves rehearsed), got {args.rehearse}")
    import moves

    if args.strategy not in moves.STRATEGIES:
        return _error(f"unknown strategy {args.strategy!r}; choose from {', '.join(sorted(moves.STRATEGIES))}")
    try:
        from robot.choice import parse_costs

        costs = parse_costs(args.costs)
    except moves.MovesError as e:
        return _error(f"--costs: {e}")
    from robot.loop import OraclePerceiver, VisionPerceiver, run_episode, write_run
    from robot.sim.tangles import TangleError, make_tangle
    from robot.sim.world import World

    if args.oracle:
        perceiver = OraclePerceiver()
    else:
        from perception.errors import PerceptionError

        try:
            perceiver = VisionPerceiver(method=args.vision)
        except PerceptionError as e:
            return _error(f"the vision pipeline could not start ({e}); use --oracle to run without it")

    def show(record) -> None:  # noqa: ANN001
        if args.json:
            return
        line = f"step {record.index}: {record.observed or '(no crossings)'}"
        if record.matched_prediction is False:
            line += "  [differs from the prediction: replanning]"
        print(line)
        if record.seen_right is False:
            print(f"  truth  {record.truth or '(no rope in view)'}  [the simulation's diagram: this frame was misread]")
        tried = (record.choice or {}).get("rehearsal")
        if tried:
            said = ", ".join(f"{t['move']}: {_rehearsed(t)}" + (" (made)" if t["made"] else "") for t in tried)
            print(f"  rehearsed on a twin: {said}")
        if record.move is not None and "note" in record.move:  # a recovery carry: not a diagram move
            print(f"  move   {record.move['kind']}: {record.move['note']}")
        elif record.move is not None:
            print(
                f"  move   {record.move['kind']} on crossing(s) {record.move['crossings']} -> {record.predicted or '-'}"
            )
        if record.note:
            print(f"  note   {record.note}")
        if record.grasp is not None:
            print(f"  grasp  {record.grasp['summary']}")
        if record.error:
            print(f"  failed {record.error}")
        sys.stdout.flush()

    ends = "out_of_view" if args.ends == "out" else "free"
    names = ("seed", "ropes", "crossings", "ends", "strategy", "max_steps", "costs", "rehearse")
    settings = {k: getattr(args, k) for k in names}
    with World(seed=args.seed, gui=args.gui) as world:
        try:
            tangle = make_tangle(world, args.crossings, ropes=args.ropes, ends=ends, seed=args.seed)
        except TangleError as e:
            return _error(str(e))
        settings["tangle_attempts"] = tangle.attempts
        if not args.json:
            print(
                f"tangle: {args.ropes} rope(s), {args.crossings} crossing(s), seed {args.seed}, "
                f"{'oracle' if args.oracle else 'vision'} perception, {args.strategy} strategy"
            )
        episode = run_episode(
            world,
            perceiver,
            strategy=args.strategy,
            max_steps=args.max_steps,
            out=args.out,
            on_step=show,
            settings=settings,
            costs=costs,
            rehearse=args.rehearse,
        )
    write_run(episode, args.out)
    if args.json:
        print(json.dumps(episode.to_json(), indent=2))
    else:
        verdict = "untangled" if episode.success else f"not untangled ({episode.stop})"
        print(
            f"{verdict} in {episode.moves} move(s) of a budget of {episode.max_steps} (optimal plan: "
            f"{episode.optimal_moves}); {episode.mismatches} observation(s) differed from the prediction; "
            f"{episode.wall_s:.0f} s"
        )
        print(f"stopped: {episode.reason}")
        for failure in episode.failures:
            print(f"  {failure}")
        print(f"run folder: {args.out} (step pictures, summary.gif, report.json)")
    return 0 if episode.success else 1
