"""The ``moves`` command line (``python -m moves``): ``plan`` a diagram with a strategy.

``python -m moves plan CODE [--strategy paper|wakamatsu|optimal] [--json] [--closed] [--costs end=2,...]``

CODE is text in any notation knotcore reads (:func:`knotcore.notation.parse` detects which), ``-`` for
standard input, or ``@FILE``. The text output lists each step (kind, crossings, grasp, turn or end,
and the Gauss code it produces) and the result. ``--json`` prints an object with the keys ``strategy``,
``start_code``, ``steps`` (each with ``kind``, ``inverse``, ``crossings``, ``strands``, ``grasp``, ``turn``,
``end``, ``target``, ``over``, ``result`` and more; strands and edges count from 0), ``moves``,
``reached_zero``, ``reason``, ``final_code``, ``final_crossings``, ``cost``, ``costs``, ``grasp_changes``,
``realized``, ``proved_optimal``, ``nodes`` and ``notes``.

Exit status: 0 when a plan was made (whether or not it reaches 0 crossings); 2 on bad input, with one
line ``error: ...`` on standard error.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from knotcore.errors import KnotcoreError
from moves.costs import Costs
from moves.errors import MovesError
from moves.registry import STRATEGIES, plan

__all__ = ["main", "build_parser"]


class _Fail(Exception):
    """A user error outside the error trees of knotcore and moves (a file that cannot be read)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        raise _Fail(message)


def _cmd_plan(args: argparse.Namespace) -> int:
    from knotcore.cli import read_code
    from knotcore.notation import parse

    d = parse(read_code(args.code), notation=args.notation, closed=args.closed)
    costs = Costs.parse(args.costs) if args.costs else None
    options: dict[str, object] = {}
    if args.strategy == "optimal":
        options.update(max_moves=args.max_moves, max_nodes=args.max_nodes)
    elif args.max_nodes != _DEFAULT_NODES or args.max_moves != _DEFAULT_MOVES:
        raise _Fail("--max-moves and --max-nodes only apply to --strategy optimal")
    result = plan(d, args.strategy, costs=costs, **options)
    if args.json:
        print(json.dumps(result.to_json(), indent=2))
    else:
        print(result.describe())
    return 0


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


def _defaults() -> tuple[int, int]:
    from moves.optimal import DEFAULT_MAX_MOVES, DEFAULT_MAX_NODES

    return DEFAULT_MAX_MOVES, DEFAULT_MAX_NODES


_DEFAULT_MOVES, _DEFAULT_NODES = _defaults()


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``python -m moves``."""
    p = _Parser(prog="python -m moves", description="Plans of abstract moves that untangle rope diagrams.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    sp = sub.add_parser("plan", help="Plan the moves that take a diagram to 0 crossings.")
    sp.add_argument("code", help="the diagram in any notation, '-' for stdin, or @FILE")
    sp.add_argument("--strategy", default="optimal", choices=sorted(STRATEGIES), help="the planner (default: optimal)")
    sp.add_argument("--json", action="store_true", help="print JSON")
    sp.add_argument("--closed", action="store_true", help="treat every strand of a text code as closed")
    sp.add_argument(
        "--notation",
        default="auto",
        choices=["auto", "gauss", "knotinfo", "seed", "pd", "json"],
        help="read the code in this notation (default: detect it)",
    )
    sp.add_argument("--costs", help="costs per move, e.g. end=2,r3=1.5 (names: r1 r2 r3 end r1_inverse r2_inverse)")
    sp.add_argument("--max-moves", type=_positive, default=_DEFAULT_MOVES, help="optimal: moves per plan")
    sp.add_argument("--max-nodes", type=_positive, default=_DEFAULT_NODES, help="optimal: search states to generate")
    sp.set_defaults(func=_cmd_plan)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    try:
        args = build_parser().parse_args(argv)
        return args.func(args)
    except (KnotcoreError, MovesError, _Fail) as e:
        msg = " ".join(str(e).split())
        print(f"error: {msg}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"error: {e.strerror or e}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
