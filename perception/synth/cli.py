"""The ``synth`` subcommand: write a synthetic dataset (``register`` adds it to a parent parser)."""

from __future__ import annotations

import argparse
import sys

from perception.errors import PerceptionError
from perception.synth.generate import SPLITS

__all__ = ["register", "run", "parse_crossings"]


def parse_crossings(text: str) -> tuple[int, int]:
    """``"3"`` or ``"0-8"`` to a (low, high) pair; raises ValueError naming the text on bad input."""
    parts = text.split("-")
    try:
        vals = [int(p) for p in parts]
    except ValueError:
        raise ValueError(f"--crossings expects N or LOW-HIGH with integers in 0..8, got {text!r}") from None
    if len(vals) == 1:
        vals = vals * 2
    if len(vals) != 2 or not 0 <= vals[0] <= vals[1] <= 8:
        raise ValueError(f"--crossings expects N or LOW-HIGH with 0 <= LOW <= HIGH <= 8, got {text!r}")
    return vals[0], vals[1]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``synth`` subcommand to ``subparsers`` (from ``ArgumentParser.add_subparsers``)."""
    p = subparsers.add_parser("synth", help="write synthetic rope scenes with ground truth")
    p.add_argument("--out", required=True, help="dataset folder (created; an interrupted run resumes)")
    p.add_argument("--count", type=int, required=True, help="number of scenes")
    p.add_argument("--ropes", type=int, choices=(1, 2), default=1, help="1: one rope in view; 2: two ropes")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--backgrounds", default=None, help="folder of background photos (replaces the cloths)")
    p.add_argument(
        "--split",
        choices=SPLITS,
        default="train",
        help="train, train-wide (plus pinstripes and trays), train-wider (plus doodled cloth), "
        "train-round (plus plates and tape) or test",
    )
    p.add_argument("--crossings", default="0-8", help="N or LOW-HIGH, within 0-8")
    p.add_argument("--workers", type=int, default=1, help="parallel processes (same files)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Write the dataset; 0 on success, 2 with one ``error:`` line on bad input."""
    from perception.synth.generate import write_dataset

    try:
        crossings = parse_crossings(args.crossings)
        if args.count < 0:
            raise ValueError(f"--count must be >= 0, got {args.count}")
        out = write_dataset(
            args.out,
            args.count,
            ropes=args.ropes,
            seed=args.seed,
            split=args.split,
            backgrounds=args.backgrounds,
            crossings=crossings,
            workers=max(1, args.workers),
            progress=not args.quiet,
        )
    except (ValueError, PerceptionError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote {args.count} scenes to {out}")
    return 0
