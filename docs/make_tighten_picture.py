"""Draw the R1-by-tightening picture of docs/untangling.md: a kink loop on a straight rope, the planned pull on a
leg (``robot.grasp.plan_r1_tighten``) and the rope after it, in the simulation.

Run from the repository root: ``.venv/bin/python docs/make_tighten_picture.py`` (writes
docs/img/untangling/r1-tighten.png). About 20 s.
"""

from __future__ import annotations

import sys
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from knotcore.primitives import MoveKind, find_moves  # noqa: E402
from robot import choice, loop  # noqa: E402
from robot.grasp_draw import draw_grasp  # noqa: E402
from robot.sim.render import render  # noqa: E402
from robot.sim.rope import RopeSpec  # noqa: E402
from robot.sim.tangles import kink_centreline  # noqa: E402
from robot.sim.world import World, quiet  # noqa: E402

OUT = ROOT / "docs" / "img" / "untangling" / "r1-tighten.png"
LIFT = 0.03  # m


def main() -> None:
    line = kink_centreline(0.04, 0.3)
    length = float(np.sum(np.linalg.norm(np.diff(line, axis=0), axis=1)))
    with quiet(), World(seed=1) as world:
        world.add_rope(line, RopeSpec(length=0.999 * length))
        world.settle(2.0)
        scene = loop.scene_from_world(world)
        (move,) = [m for m in find_moves(scene.diagram, [MoveKind.R1]) if not m.inverse]
        gplan, table, _ = choice.grasp_for(scene, move, world, mask=None, lift=LIFT, r1="tighten")
        before = draw_grasp(scene, gplan, image=render(world).rgb, scale=1)
        loop._execute(world, move.kind, table, world.ropes[0].spec.diameter, r1="tighten", lift=LIFT)
        world.settle(3.0)
        after = np.ascontiguousarray(render(world).rgb).copy()
        left = len(loop.scene_from_world(world).diagram)
    cv2.putText(after, f"after: {left} crossing(s)", (6, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (255, 255, 255), 1)
    sheet = np.hstack([before, after])
    OUT.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(OUT), cv2.cvtColor(sheet, cv2.COLOR_RGB2BGR))
    print(OUT)


if __name__ == "__main__":
    main()
