"""Draw the carry-height picture of docs/untangling.md: one end pull from the same settled tangle, carried at the
seed's 100 mm (the loop's default, ``robot.loop.LIFT``) and at 30 mm, before and after.

Run from the repository root: ``.venv/bin/python docs/make_lift_pictures.py [SEED CROSSINGS]`` (default the
6-crossing tangle of seed 3006, where the 100 mm carry made 9 crossings of 6 and the 30 mm one 5; writes
docs/img/untangling/lift-SEED-CROSSINGS.png). About a minute.
"""

from __future__ import annotations

import sys
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from robot import choice, loop  # noqa: E402
from robot.grasp_draw import draw_grasp  # noqa: E402
from robot.sim.reach import reach_mask  # noqa: E402
from robot.sim.render import render  # noqa: E402
from robot.sim.tangles import make_tangle  # noqa: E402
from robot.sim.world import World, quiet  # noqa: E402

OUT = ROOT / "docs" / "img" / "untangling"
LOW = 0.03  # m, the lower carry measured in docs/untangling.md


def pull(seed: int, crossings: int, lift: float) -> tuple[np.ndarray, np.ndarray, str]:
    """The planned end pull drawn on the first frame, the frame after it is carried at ``lift``, and a caption."""
    with quiet(), World(seed=seed) as world:
        make_tangle(world, crossings, seed=seed)
        scene = loop.scene_from_world(world)
        d = world.ropes[0].spec.diameter
        mask = reach_mask(world.camera, tool=world.tool, heights=(d / 2, d / 2 + lift))
        ranked = choice.ranked_moves(scene, world, choice.parse_costs("arm"), mask=mask, lift=lift)
        best = next(c for c in ranked if c.error is None)
        before = draw_grasp(scene, best.gplan, image=render(world).rgb, scale=1)
        loop._execute(world, best.move.kind, best.table, d, lift=lift)
        world.settle(4.0)
        after = loop.scene_from_world(world)
        text = f"{len(scene.diagram)} -> {len(after.diagram)} crossings"
        return before, np.ascontiguousarray(render(world).rgb), text


def _caption(image: np.ndarray, text: str) -> np.ndarray:
    out = np.ascontiguousarray(image).copy()
    cv2.putText(out, text, (8, out.shape[0] - 10), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (0, 0, 0), 1, cv2.LINE_AA)
    return out


def main(argv: list[str]) -> None:
    seed, crossings = (int(argv[0]), int(argv[1])) if len(argv) >= 2 else (3006, 6)
    choice.TIP_CARRIES = False  # the seed's ring pull, as in the single-pull table
    before, high, high_text = pull(seed, crossings, 0.100)
    _, low, low_text = pull(seed, crossings, LOW)
    panels = [
        _caption(before, "the planned end pull"),
        _caption(high, f"carried 100 mm up (the seed's): {high_text}"),
        _caption(low, f"carried {1000 * LOW:.0f} mm up: {low_text}"),
    ]
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / f"lift-{seed}-{crossings}.png"
    cv2.imwrite(str(path), cv2.cvtColor(np.vstack(panels), cv2.COLOR_RGB2BGR))
    print(path)


if __name__ == "__main__":
    main(sys.argv[1:])
