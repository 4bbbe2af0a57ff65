"""The knotcore walk-through on the built-in tangled example: parse, validate, moves, invariants, draw.

It reads the ``tangle`` example (an open rope with a loop, a bigon and a trefoil), prints it in every
notation, checks it, lists its moves, then undoes it one primitive move at a time in the seed's order
((b) R2, then (a) R1, then (d) end pull), checking at each step that R1/R2 kept both closures' knot
type. Every step is drawn; a diagram read from a 3D trefoil curve is drawn from its own geometry.
The folder gets ``NN-*.svg`` pictures, ``index.html`` showing them in order, and ``report.json``.
"""

from __future__ import annotations

import html
import json
from pathlib import Path

from knotcore.diagram import Diagram
from knotcore.primitives import Move, MoveKind, find_moves

__all__ = ["run_demo", "SEED_ORDER"]

SEED_ORDER = (MoveKind.R2, MoveKind.R1, MoveKind.END)
"""The seed's priority of primitives: (b), then (a), then (d); (c) removes no crossing."""


def _pick(moves: list[Move]) -> Move | None:
    for kind in SEED_ORDER:
        for m in moves:
            if m.kind is kind:
                return m
    return None


def run_demo(out: Path, *, quiet: bool = False, name: str = "tangle") -> dict:
    """Run the walk-through, write its pictures and report under ``out``, and return the report."""
    from knotcore.curve import from_curves
    from knotcore.draw import draw
    from knotcore.examples import EXAMPLES, example, trefoil_curve
    from knotcore.invariants import invariants, jones_to_string
    from knotcore.layout import Layout
    from knotcore.notation import format as fmt
    from knotcore.planarity import check_planar, realize

    def say(text: str = "") -> None:
        if not quiet:
            print(text)

    out.mkdir(parents=True, exist_ok=True)
    code, description = EXAMPLES[name]
    d = example(name)
    say(f"== the built-in example '{name}': {description}")
    notations = {}
    for notation in ("gauss", "knotinfo", "seed", "pd"):
        notations[notation] = fmt(d, notation)
        say(f"  {notation:<9} {notations[notation]}")

    say("\n== validate")
    check_planar(d)
    unsigned = Diagram(d.strands)
    say(f"  {len(d)} crossings; the signs fit a planar drawing (V - E + F = 2)")
    say(f"  without its signs the code is realizable too, e.g. as {fmt(realize(unsigned), 'gauss')}")

    say("\n== invariants")
    inv = invariants(d)
    say(f"  writhe {inv['writhe']}; over-closure Alexander {inv['alexander']}, Jones {jones_to_string(inv['jones'])}")
    u = inv["under_closure"]
    say(f"  under-closure Alexander {u['alexander']}, Jones {jones_to_string(u['jones'])}")

    pictures = []

    def picture(diagram: Diagram, stem: str, title: str) -> None:
        path = out / f"{len(pictures):02d}-{stem}.svg"
        draw(diagram, path, title=title, signs=True)
        pictures.append({"file": path.name, "title": title, "code": fmt(diagram, "gauss")})

    picture(d, "start", f"{name}: {len(d)} crossings")

    say("\n== moves, then untangling in the seed's order (b) R2, (a) R1, (d) end pull")
    steps = []
    current = d
    while True:
        moves = find_moves(current)
        say(f"  {len(current)} crossings; moves: " + ", ".join(f"{m.kind.value}{list(m.crossings)}" for m in moves))
        m = _pick(moves)
        if m is None:
            break
        nxt = m.result
        before, after = invariants(current), invariants(nxt)
        kept = all(
            before[k]["alexander"] == after[k]["alexander"] and before[k]["jones"] == after[k]["jones"]
            for k in ("under_closure",)
        ) and (before["alexander"], before["jones"]) == (after["alexander"], after["jones"])
        g = m.grasp
        grasp = f"strand {g.strand + 1}, edge {g.edge}" + (f" ({g.which.value} segment)" if g.which else "")
        extra = f", turn {m.turn.value}" if m.turn else ""
        say(f"  -> {m.kind.value} on {list(m.crossings)}: grasp {grasp}{extra}; now {fmt(nxt, 'gauss') or '(none)'}")
        if m.kind is not MoveKind.END:
            say(f"     both closures kept their Alexander and Jones polynomials: {kept}")
        steps.append(
            {
                "move": m.to_json(),
                "before": fmt(current, "gauss"),
                "after": fmt(nxt, "gauss"),
                "closures_kept": kept,
                "alexander_after": after["alexander"],
            }
        )
        current = nxt
        picture(current, f"after-{m.kind.value}", f"{m.kind.value} {list(m.crossings)}: {len(current)} crossings")
    say(f"  untangled: {len(current)} crossings after {len(steps)} moves")

    say("\n== from a 3D curve: an open trefoil rope")
    pts = trefoil_curve()
    cd = from_curves([pts])
    say(f"  {len(pts)} points -> {fmt(cd.diagram, 'gauss')}")
    for label in cd.diagram.crossings:
        g = cd.crossings[label]
        say(
            f"  crossing {label} at ({g.position[0]:.2f}, {g.position[1]:.2f}): over at arc length "
            f"{g.over.arc_length:.2f}, under at {g.under.arc_length:.2f}, sign {int(g.sign):+d}"
        )
    path = out / f"{len(pictures):02d}-from-curve.svg"
    lay = Layout.from_polylines(cd.diagram, [[p[:2] for p in pts]])
    draw(cd.diagram, path, geometry=lay, title="from a 3D curve", signs=True)
    pictures.append({"file": path.name, "title": "from a 3D curve", "code": fmt(cd.diagram, "gauss")})

    report = {
        "example": name,
        "code": code,
        "notations": notations,
        "invariants": inv,
        "steps": steps,
        "final_code": fmt(current, "gauss"),
        "curve_code": fmt(cd.diagram, "gauss"),
        "pictures": pictures,
    }
    (out / "report.json").write_text(json.dumps(report, indent=2), encoding="utf-8")
    items = "\n".join(
        f'<figure><img src="{html.escape(p["file"])}" width="420"><figcaption>{html.escape(p["title"])}<br>'
        f"<code>{html.escape(p['code'])}</code></figcaption></figure>"
        for p in pictures
    )
    (out / "index.html").write_text(
        f"<!doctype html><meta charset='utf-8'><title>knotcore demo</title>"
        f"<style>figure{{display:inline-block;margin:8px}}</style><h1>knotcore: {html.escape(name)}</h1>{items}\n",
        encoding="utf-8",
    )
    say(f"\nwrote {len(pictures)} pictures, index.html and report.json to {out}")
    return report
