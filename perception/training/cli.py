"""The ``train`` and ``evaluate`` subcommands; the package command line calls :func:`register`.

::

    python -m perception train --task gradient --ropes 1 --data data/synth-train-1 --val data/synth-val-1 \\
        --out perception/weights --steps 3000 --batch 4 --lr 1e-3 --seed 1 --max-minutes 14
    python -m perception evaluate perception/weights/gradient-1rope.pt --data data/synth-val-1 --json
"""

from __future__ import annotations

import argparse
import json
import sys

from perception.errors import PerceptionError

__all__ = ["register", "run_train", "run_evaluate", "main"]


def _fail(message: str) -> int:
    print(f"error: {message}", file=sys.stderr)
    return 2


def run_train(args: argparse.Namespace) -> int:
    """Run :func:`perception.training.train.train` from parsed arguments; 0 on success, 2 on bad input."""
    from perception.training.train import TrainConfig, train

    try:
        config = TrainConfig(
            task=args.task,
            ropes=args.ropes,
            data=list(args.data),
            val_data=list(args.val or []),
            out=args.out,
            steps=args.steps,
            batch=args.batch,
            lr=args.lr,
            seed=args.seed,
            base_width=args.width,
            depth=args.depth,
            checkpoint_every=args.checkpoint_every,
            checkpoint_dir=args.checkpoint_dir,
            resume=args.resume,
            max_minutes=args.max_minutes,
            val_samples=args.val_samples,
            val_every=args.val_every,
            overlap_pos_weight=args.overlap_pos_weight,
            crossing_weight=args.crossing_weight,
            progress=not args.no_progress,
            crop=args.crop,
            clip_grad=args.clip_grad,
            init=args.init,
            lr_decay=args.lr_decay,
        )
        weights = train(config)
    except PerceptionError as e:
        return _fail(str(e))
    print(weights)
    return 0


def run_evaluate(args: argparse.Namespace) -> int:
    """Print the metrics of a weights file on a data folder; 0 on success, 2 on bad input."""
    from perception.training.evaluate import evaluate

    try:
        metrics = evaluate(args.weights, args.data, limit=args.limit)
    except PerceptionError as e:
        return _fail(str(e))
    if args.json:
        print(json.dumps(metrics, indent=2))
    else:
        for k, v in metrics.items():
            print(f"{k:>20}: {v:.4f}")
    return 0


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return v


def _positive_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not v > 0:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return v


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``train`` and ``evaluate`` subcommands; each sets ``func`` to a ``run(args) -> int``."""
    t = subparsers.add_parser(
        "train", help="train the gradient-map network, the crossing detector or the rope-maps network"
    )
    t.add_argument(
        "--task",
        choices=["gradient", "detector", "rope"],
        required=True,
        help="gradient / detector: the seed's networks 1 and 2; rope: the tracing pipeline's network",
    )
    t.add_argument("--ropes", type=int, choices=[1, 2], default=1, help="gradient task: the one- or two-rope model")
    t.add_argument("--data", action="append", required=True, help="training data folder (repeat for several)")
    t.add_argument("--val", action="append", help="validation data folder (repeat for several)")
    t.add_argument("--out", required=True, help="folder for NAME.pt and NAME.json")
    t.add_argument("--steps", type=_positive_int, default=600)
    t.add_argument("--batch", type=_positive_int, default=4)
    t.add_argument("--lr", type=_positive_float, default=1e-3)
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--width", type=_positive_int, default=16, help="base width of the network")
    t.add_argument("--depth", type=_positive_int, default=5, help="gradient net: number of levels")
    t.add_argument("--checkpoint-every", type=_positive_int, default=50)
    t.add_argument("--checkpoint-dir", help="default OUT/checkpoints/NAME")
    t.add_argument("--resume", action="store_true", help="continue from the last checkpoint")
    t.add_argument("--max-minutes", type=_positive_float, help="stop cleanly after this much wall time")
    t.add_argument("--val-samples", type=int, default=32, help="validation images per evaluation")
    t.add_argument("--overlap-pos-weight", type=_positive_float, default=1.0, help="weight of overlap pixels")
    t.add_argument(
        "--crossing-weight",
        type=_positive_float,
        default=4.0,
        help="rope task: the direction error inside overlaps counts 1 + this many times (it decides over/under)",
    )
    t.add_argument("--val-every", type=_positive_int, help="validate every N steps (default: each epoch)")
    t.add_argument("--crop", type=_positive_int, help="rope task: train on square crops of this side (px)")
    t.add_argument("--clip-grad", type=_positive_float, help="clip each step's gradient norm to this")
    t.add_argument("--init", help="start from this weights file (same task and architecture): a fine-tune")
    t.add_argument("--lr-decay", choices=["cosine"], help="lower the lr on a cosine to lr/20 over the steps")
    t.add_argument("--no-progress", action="store_true", help="no tqdm bar")
    t.set_defaults(func=run_train)

    e = subparsers.add_parser("evaluate", help="metrics of a trained model on a data folder")
    e.add_argument("weights", help="a NAME.pt with NAME.json beside it")
    e.add_argument("--data", required=True, help="data folder")
    e.add_argument("--limit", type=_positive_int, help="only the first N samples")
    e.add_argument("--json", action="store_true")
    e.set_defaults(func=run_evaluate)


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2
        print(f"error: {message}", file=sys.stderr)
        raise SystemExit(2)


def main(argv: list[str] | None = None) -> int:
    """A stand-alone entry point: ``python -m perception.training.cli train ...``."""
    parser = _Parser(prog="perception.training")
    register(parser.add_subparsers(dest="command", required=True, parser_class=_Parser))
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    raise SystemExit(main())
