"""The ``perception`` command line (``python -m perception``): recognize, plus synth, train and evaluate.

``recognize IMAGE`` runs the pipeline on a 640 x 320 colour image and prints the diagram in Gauss code and
in the seed's notation; ``--json`` prints ``code``, ``seed`` (``null`` when no diagram was read), ``ropes``,
``crossings`` (counts), ``scene_type`` (the rule's choice), ``scene_type_rules`` (both rules and the end
count), ``warnings``, ``dropped`` (boxes, from 1, that gave no crossing) and ``scene`` (the scene JSON);
``-o FILE.png`` writes the annotated picture. ``--method`` picks the pipeline: ``trace`` (default; one
network predicts local rope maps and the rope is traced, :mod:`perception.trace_pipeline`) or ``seed`` (the
seed's gradient map, detector and decoder, :mod:`perception.pipeline`); ``--flips`` averages the trace
method's network over four flips of the image (:mod:`perception.averaging`). ``--oracle DIR`` answers the
networks from a synthetic data folder's ground truth for the image with the same name
(DIR/scenes/{stem}.json), to test the decoder.

``synth`` (perception.synth.cli) and ``train``/``evaluate`` (perception.training.cli) are added when those
modules are present. Exit status: 0 with a diagram; 1 when none could be read (the warnings say why);
2 on bad input, with one line ``error: ...`` on standard error.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from knotcore.errors import KnotcoreError
from perception.errors import PerceptionError

__all__ = ["main", "build_parser", "recognize_json"]

PLUGINS = (("perception.synth.cli", "synth"), ("perception.training.cli", "train, evaluate"))


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, exit 2
        print(f"error: {message}", file=sys.stderr)
        raise SystemExit(2)


def recognize_json(result: Any) -> dict[str, Any]:
    """The ``--json`` object of a :class:`~perception.decoder.DecodeResult`."""
    scene = result.scene
    rules = result.details.get("scene_type")
    return {
        "code": scene.code if scene is not None else None,
        "seed": scene.seed_code if scene is not None else None,
        "ropes": scene.diagram.n_strands if scene is not None else 0,
        "crossings": len(scene.diagram.crossings) if scene is not None else 0,
        "scene_type": rules["chosen"] if rules else (scene.scene_type if scene is not None else None),
        "scene_type_rules": rules,
        "warnings": list(result.warnings),
        "dropped": [i + 1 for i in result.dropped],
        "scene": scene.to_json() if scene is not None else None,
    }


def _pipeline(args: argparse.Namespace, image_path: Path):
    from perception.pipeline import Pipeline
    from perception.trace_pipeline import TracePipeline

    if args.oracle is None:
        if args.method == "trace":
            return TracePipeline.default(rule=args.rule, average_flips=args.flips)
        return Pipeline.default(rule=args.rule)
    from perception.oracle import OracleDetector, OracleGradient, OracleRopeMaps, load_folder_sample

    sample = load_folder_sample(args.oracle, image_path.stem)
    if args.method == "trace":
        return TracePipeline(OracleRopeMaps(sample), rule=args.rule)
    mapper = OracleGradient(sample)
    return Pipeline({1: mapper, 2: mapper}, OracleDetector(sample), rule=args.rule)


def run_recognize(args: argparse.Namespace) -> int:
    """The ``recognize`` subcommand."""
    from perception.images import read_image

    path = Path(args.image)
    if args.flips and (args.method != "trace" or args.oracle is not None):
        raise PerceptionError("--flips averages the trace method's network over flips: it needs --method trace "
                              "and no --oracle")  # fmt: skip
    image, notes = read_image(path, resize=args.resize)
    pipeline = _pipeline(args, path)
    if args.ropes is not None:  # the seed method decodes this many; the tracing method checks its count
        if args.method == "trace":
            pipeline.ropes_in_view = args.ropes
        else:
            pipeline.ropes = args.ropes
    result = pipeline(image)
    if notes:
        import dataclasses

        result = dataclasses.replace(result, warnings=tuple(notes) + result.warnings)
    if args.output:
        from perception.annotate import save_annotated

        save_annotated(args.output, image, result)
    if args.json:
        print(json.dumps(recognize_json(result), indent=2))
    else:
        rules = result.details.get("scene_type") or {}
        ends = f", {rules['ends']} end(s) seen" if rules.get("ends") is not None else ""
        print(f"scene type: {rules.get('chosen')} (seed rule: {rules.get('seed')}; extended rule: "
              f"{rules.get('extended')}{ends})")  # fmt: skip
        if result.scene is not None:
            print(f"gauss: {result.scene.code}")
            print(f"seed:  {result.scene.seed_code}")
        else:
            print("no diagram")
        for w in result.warnings:
            print(f"warning: {w}")
    return 0 if result.scene is not None else 1


def build_parser() -> tuple[argparse.ArgumentParser, list[str]]:
    """The parser, and notes on the subcommand modules that were not found."""
    parser = _Parser(prog="python -m perception", description="Images of ropes to knot diagrams (the seed's pipeline).")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    r = sub.add_parser("recognize", help="the diagram in a 640x320 colour image")
    r.add_argument("image", help="a 640x320 colour image (PNG, JPEG, ...)")
    r.add_argument("--json", action="store_true", help="print JSON")
    r.add_argument("-o", "--output", help="write the annotated picture (PNG) here")
    r.add_argument("--oracle", metavar="DIR", help="take networks 1 and 2 from this synthetic data folder's truth")
    r.add_argument("--resize", action="store_true", help="resize an image of another size to 640x320")
    r.add_argument(
        "--method",
        choices=["trace", "seed"],
        default="trace",
        help="trace: rope maps and tracing (default); seed: the seed's gradient map, detector and decoder",
    )
    r.add_argument("--rule", choices=["extended", "seed"], default="extended", help="the scene-type rule")
    r.add_argument(
        "--flips",
        action="store_true",
        help="trace method: average the network's maps over four flips of the image (about 2x slower)",
    )
    r.add_argument(
        "--ropes",
        type=int,
        choices=[1, 2],
        help="the ropes in view: the seed method decodes this many (skipping the rule); the trace method "
        "traces again with other settings when it finds another number",
    )
    r.set_defaults(func=run_recognize)
    missing = []
    for module, names in PLUGINS:
        try:
            mod = importlib.import_module(module)
        except ImportError as e:  # a part still missing, or one whose own dependencies are
            missing.append(f"{names}: {module} cannot be imported ({e})")
            continue
        mod.register(sub)
    if missing:
        parser.epilog = "not available: " + "; ".join(missing)
    return parser, missing


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser, _ = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except (PerceptionError, KnotcoreError) as e:
        print(f"error: {' '.join(str(e).split())}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"error: {e.strerror or e}: {getattr(e, 'filename', '') or ''}".rstrip(": "), file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
