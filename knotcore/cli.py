"""The ``knotcore`` command line (``python -m knotcore``): parse, validate, moves, apply, invariants,
from-curve, draw and demo, each with ``--json``.

A CODE argument is text in any notation (:func:`knotcore.notation.parse` detects which), ``-`` for
standard input, or ``@FILE`` to read it from a file. Exit status: 0 on success; 2 on invalid input,
with a one-line ``error: ...`` on standard error (``validate`` also exits 2 when the code is not
realizable).

JSON keys (``--json``):

- ``parse``: ``code`` (Gauss code), ``knotinfo``, ``seed``, ``pd`` (``null`` where a notation cannot hold
  the diagram), ``strands``, ``crossings`` (labels), ``signed``, ``diagram`` (the knotcore.diagram/1 JSON).
- ``validate``: ``valid``, ``realizable``, ``code``, ``signed_code`` (with inferred signs), ``error``.
- ``moves``: a list; each item has ``kind`` (``R1``/``R2``/``R3``/``END``), ``crossings``, ``strands``,
  ``rule`` (``face``/``sequence``), ``grasp`` (``strand``, ``edge``, and ``which`` first/second for R2),
  ``turn`` (R1), ``end`` (END), ``inverse``, ``result`` (the Gauss code it produces).
- ``apply``: ``move`` (as above) and ``code`` (the result).
- ``invariants``: ``crossings``, ``writhe``, ``drawn_linking`` (half the mutual signs of each pair, as
  drawn), ``closure``, and of the closure ``linking``, ``alexander`` (list of ints, lowest power first),
  ``jones`` (``min_power``, ``coefficients``); ``under_closure`` holds the same for the other closure.
- ``from-curve``: ``code`` (signed Gauss code), ``crossings`` (per crossing ``label``, ``position``, ``sign``,
  ``over`` and ``under`` with ``strand``, ``segment``, ``arc_length``, ``z``, ``tangent``), ``lengths``.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from knotcore.diagram import Diagram
from knotcore.errors import KnotcoreError

__all__ = ["main", "build_parser", "read_code"]


class _Fail(Exception):
    """A user error outside knotcore's own tree (a missing file, bad JSON)."""


def read_code(arg: str) -> str:
    """The text of a CODE argument: ``-`` reads standard input, ``@FILE`` a file, anything else is the code."""
    if arg == "-":
        return sys.stdin.read()
    if arg.startswith("@"):
        try:
            return Path(arg[1:]).read_text(encoding="utf-8")
        except OSError as e:
            raise KnotcoreError(f"cannot read {arg[1:]}: {e.strerror}") from e
    return arg


def _load(args: argparse.Namespace) -> Diagram:
    from knotcore.notation import parse

    return parse(read_code(args.code), notation=args.notation, closed=args.closed)


def _emit(args: argparse.Namespace, obj: object, text: str) -> None:
    if args.json:
        print(json.dumps(obj, indent=2))
    else:
        print(text)


def _try_format(d: Diagram, notation: str) -> str | None:
    from knotcore.notation import format as fmt

    try:
        return fmt(d, notation)
    except KnotcoreError:
        return None


def _cmd_parse(args: argparse.Namespace) -> int:
    from knotcore.notation import format as fmt
    from knotcore.notation import to_json

    d = _load(args)
    if args.to:
        out = fmt(d, args.to)
        _emit(args, {"notation": args.to, "text": out}, out)
        return 0
    obj = {
        "code": fmt(d, "gauss"),
        "knotinfo": _try_format(d, "knotinfo"),
        "seed": _try_format(d, "seed"),
        "pd": _try_format(d, "pd"),
        "strands": d.n_strands,
        "crossings": list(d.crossings),
        "signed": d.is_signed,
        "diagram": to_json(d),
    }
    lines = [f"gauss:    {obj['code']}"]
    for key in ("knotinfo", "seed", "pd"):
        lines.append(f"{key + ':':<9} {obj[key] if obj[key] is not None else '(not expressible)'}")
    lines.append(f"{d.n_strands} strand(s), {len(d)} crossing(s), {'signed' if d.is_signed else 'unsigned'}")
    _emit(args, obj, "\n".join(lines))
    return 0


def _cmd_validate(args: argparse.Namespace) -> int:
    from knotcore.notation import to_gauss
    from knotcore.planarity import realize

    try:
        d = _load(args)
    except KnotcoreError as e:
        if args.json:
            print(json.dumps({"valid": False, "realizable": False, "error": str(e)}, indent=2))
        raise
    try:
        signed = realize(d)
    except KnotcoreError as e:
        if args.json:
            print(json.dumps({"valid": True, "realizable": False, "code": to_gauss(d), "error": str(e)}, indent=2))
        raise
    obj = {"valid": True, "realizable": True, "code": to_gauss(d), "signed_code": to_gauss(signed), "error": None}
    text = f"valid and realizable: {len(d)} crossing(s)"
    if not d.is_signed:
        text += f"\nsigns of one realization (not always unique): {to_gauss(signed)}"
    _emit(args, obj, text)
    return 0


def _prepare_for_moves(args: argparse.Namespace) -> Diagram:
    from knotcore.planarity import check_planar, realize

    d = _load(args)
    if d.is_signed:
        check_planar(d)
    elif args.realize:
        d = realize(d)
    return d


def _move_json(m) -> dict:  # type: ignore[no-untyped-def]
    from knotcore.notation import to_gauss

    out = m.to_json()
    out["result"] = to_gauss(m.result)
    return out


def _move_line(i: int, m) -> str:  # type: ignore[no-untyped-def]
    from knotcore.notation import to_gauss

    j = m.to_json()
    extra = []
    g = j["grasp"]
    which = f" ({g['which']} segment)" if "which" in g else ""
    extra.append(f"grasp strand {g['strand'] + 1} edge {g['edge']}{which}")
    if "turn" in j:
        extra.append(f"turn {j['turn']}")
    if "end" in j:
        extra.append(f"{j['end']['side']} of strand {j['end']['strand'] + 1}")
    crossings = ",".join(str(c) for c in m.crossings)
    return (
        f"[{i}] {m.kind.value:<3} crossings {crossings:<8} {'; '.join(extra)}  [{m.rule.value}] -> {to_gauss(m.result)}"
    )


def _cmd_moves(args: argparse.Namespace) -> int:
    from knotcore.primitives import find_moves

    d = _prepare_for_moves(args)
    ms = find_moves(d, args.kind)
    lines = [_move_line(i, m) for i, m in enumerate(ms)] or ["no moves"]
    if not d.is_signed:
        lines.append("(unsigned code: the seed's sequence rules were used; --realize infers signs and uses faces)")
    _emit(args, [_move_json(m) for m in ms], "\n".join(lines))
    return 0


def _cmd_apply(args: argparse.Namespace) -> int:
    from knotcore.notation import to_gauss
    from knotcore.primitives import find_moves

    d = _prepare_for_moves(args)
    ms = find_moves(d, [args.kind] if args.kind else None)
    if args.crossings:
        try:
            wanted = {int(x) for x in args.crossings.split(",") if x.strip()}
        except ValueError as e:
            raise _Fail(f"--crossings expects labels like 1,2; got {args.crossings!r}") from e
        ms = [m for m in ms if set(m.crossings) == wanted]
    if args.index is not None:
        if not 0 <= args.index < len(ms):
            raise _Fail(f"move index {args.index} is out of range: there are {len(ms)} matching move(s)")
        m = ms[args.index]
    elif not ms:
        raise _Fail("no move matches (list them with `knotcore moves CODE`)")
    else:
        m = ms[0]
    obj = {"move": _move_json(m), "code": to_gauss(m.result)}
    _emit(args, obj, to_gauss(m.result))
    return 0


def _cmd_invariants(args: argparse.Namespace) -> int:
    from knotcore.invariants import invariants, jones_to_string

    d = _load(args)
    inv = invariants(d, closure=args.closure)
    lines = [
        f"crossings: {inv['crossings']}",
        f"writhe:    {inv['writhe']}",
        *(
            f"linking as drawn ({i['strands'][0] + 1},{i['strands'][1] + 1}): {i['value']}"
            for i in inv["drawn_linking"]
        ),
        f"closure:   {inv['closure']}",
    ]

    def block(prefix: str, part: dict) -> None:
        for item in part["linking"]:
            a, b = item["strands"]
            lines.append(f"{prefix}linking({a + 1},{b + 1}): {item['value']}")
        lines.append(f"{prefix}alexander: {part['alexander']}")
        lines.append(f"{prefix}jones:     {jones_to_string(part['jones'])}")

    block("", inv)
    for key in ("under_closure", "over_closure"):
        if key in inv:
            block(f"{key.split('_')[0]}-closure ", inv[key])
    _emit(args, inv, "\n".join(lines))
    return 0


def _curve_input(path: str) -> tuple[list, dict]:
    try:
        text = sys.stdin.read() if path == "-" else Path(path).read_text(encoding="utf-8")
    except OSError as e:
        raise _Fail(f"cannot read {path}: {e.strerror}") from e
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as e:
        raise _Fail(f"{path} is not JSON: {e.msg} at line {e.lineno}, column {e.colno}") from e
    if not isinstance(obj, dict) or not isinstance(obj.get("strands"), list):
        raise _Fail(f'{path}: expected a JSON object {{"strands": [[[x, y, z], ...], ...]}}')
    kw = {}
    if "closed" in obj:
        kw["closed"] = obj["closed"]
    if "ends" in obj:
        kw["ends"] = obj["ends"]
    return obj["strands"], kw


def _cmd_from_curve(args: argparse.Namespace) -> int:
    from knotcore.curve import from_curves
    from knotcore.notation import to_gauss

    strands, kw = _curve_input(args.file)
    cd = from_curves(strands, **kw)
    crossings = []
    for label in cd.diagram.crossings:
        g = cd.crossings[label]
        crossings.append(
            {
                "label": label,
                "position": list(g.position),
                "sign": int(g.sign),
                "over": g.over._asdict(),
                "under": g.under._asdict(),
            }
        )
    obj = {"code": to_gauss(cd.diagram), "crossings": crossings, "lengths": list(cd.lengths)}
    if args.output:
        _draw_curve(cd, strands, args.output)
    lines = [obj["code"]]
    for c in crossings:
        x, y = c["position"]
        lines.append(
            f"crossing {c['label']}: ({x:.4g}, {y:.4g}) sign {c['sign']:+d}, over strand {c['over']['strand'] + 1} "
            f"at s={c['over']['arc_length']:.4g}, under strand {c['under']['strand'] + 1} "
            f"at s={c['under']['arc_length']:.4g}"
        )
    _emit(args, obj, "\n".join(lines))
    return 0


def _draw_curve(cd, strands: list, path: str) -> None:  # type: ignore[no-untyped-def]
    import numpy as np

    from knotcore.draw import draw
    from knotcore.layout import Layout

    polylines = [np.asarray(s, dtype=float)[:, :2] for s in strands]
    draw(cd.diagram, path, geometry=Layout.from_polylines(cd.diagram, polylines), signs=True)


def _cmd_draw(args: argparse.Namespace) -> int:
    from knotcore.draw import draw

    d = _load(args)
    draw(d, args.output, labels=not args.no_labels, signs=args.signs, title=args.title)
    _emit(args, {"output": args.output, "crossings": len(d)}, f"wrote {args.output}")
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from knotcore.demo import run_demo

    report = run_demo(Path(args.out), quiet=args.json)
    if args.json:
        print(json.dumps(report, indent=2))
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``knotcore`` command."""
    p = argparse.ArgumentParser(prog="knotcore", description="Rope diagrams: notations, moves, invariants.")
    sub = p.add_subparsers(dest="command", required=True)

    def add(name: str, help: str, code: bool = True) -> argparse.ArgumentParser:
        sp = sub.add_parser(name, help=help, description=help)
        if code:
            sp.add_argument("code", help="the diagram in any notation, '-' for stdin, or @FILE")
            sp.add_argument(
                "--notation",
                default="auto",
                choices=["auto", "gauss", "knotinfo", "seed", "pd", "json"],
                help="read the code in this notation (default: detect it)",
            )
            sp.add_argument("--closed", action="store_true", help="treat every strand of a text code as closed")
        sp.add_argument("--json", action="store_true", help="print JSON")
        return sp

    sp = add("parse", "Read a code and print it in every notation.")
    sp.add_argument("--to", choices=["gauss", "knotinfo", "seed", "pd", "json"], help="print only this notation")
    sp.set_defaults(func=_cmd_parse)
    sp = add("validate", "Check a code and whether it can be drawn in the plane (exit 2 if not).")
    sp.set_defaults(func=_cmd_validate)
    for name, func, help in (
        ("moves", _cmd_moves, "List every primitive move (R1, R2, R3, END) of a diagram."),
        ("apply", _cmd_apply, "Apply one move and print the diagram it produces."),
    ):
        sp = add(name, help)
        sp.add_argument("--realize", action="store_true", help="infer signs of an unsigned code and use faces")
        if name == "moves":
            sp.add_argument("--kind", nargs="+", choices=["R1", "R2", "R3", "END"], help="only these kinds")
        else:
            sp.add_argument("--kind", choices=["R1", "R2", "R3", "END"], help="the kind of move")
            sp.add_argument("--crossings", help="the move's crossings, e.g. 1,2")
            sp.add_argument("--index", type=int, help="which of the matching moves (from 0, as `moves` lists them)")
        sp.set_defaults(func=func)
    sp = add("invariants", "Crossings, writhe, linking numbers, Alexander and Jones polynomials.")
    sp.add_argument("--closure", choices=["over", "under"], default="over", help="how open strands are closed")
    sp.set_defaults(func=_cmd_invariants)
    sp = add("from-curve", "Read 3D polylines from JSON and print the signed diagram and its geometry.", code=False)
    sp.add_argument("file", help='JSON {"strands": [[[x, y, z], ...], ...]} (optional "closed", "ends"); - for stdin')
    sp.add_argument("-o", "--output", help="also draw the curves to this SVG file")
    sp.set_defaults(func=_cmd_from_curve)
    sp = add("draw", "Draw a diagram as SVG from a planar embedding.")
    sp.add_argument("-o", "--output", required=True, help="the SVG file to write")
    sp.add_argument("--signs", action="store_true", help="write crossing signs")
    sp.add_argument("--no-labels", action="store_true", help="leave out crossing labels")
    sp.add_argument("--title", help="a title above the drawing")
    sp.set_defaults(func=_cmd_draw)
    sp = add("demo", "Walk through the built-in tangled example and write pictures.", code=False)
    sp.add_argument("--out", default="out/demo", help="folder for the pictures and the report")
    sp.set_defaults(func=_cmd_demo)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (KnotcoreError, _Fail) as e:
        msg = " ".join(str(e).split())
        print(f"error: {msg}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"error: {e.strerror or e}: {getattr(e, 'filename', '') or ''}".rstrip(": "), file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
