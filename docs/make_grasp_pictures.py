"""Draw the pictures of docs/grasps.md: one grasp plan per primitive on the test scenes (tests/grasp_scenes.py).

Run from the repository root: ``.venv/bin/python docs/make_grasp_pictures.py`` (writes docs/img/grasps/).
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from knotcore.primitives import find_moves  # noqa: E402
from robot import grasp  # noqa: E402
from robot.grasp import plan_grasp, plan_tip_carry, sweep_region  # noqa: E402
from robot.grasp_draw import draw_grasp, save_grasp_picture  # noqa: E402
from tests import grasp_scenes as gs  # noqa: E402

OUT = ROOT / "docs" / "img" / "grasps"


def pick(scene, kind, **attrs):
    """The first move of ``kind`` on the scene whose attributes match ``attrs``."""
    for m in find_moves(scene.diagram, [kind]):
        if all(getattr(m, k) == v for k, v in attrs.items()):
            return m
    raise LookupError(f"no {kind} move with {attrs} on {scene.code}")


def main() -> None:
    mirrored = gs.loop_scene(mirror=True, over_first=False)
    cases = {
        "end-ring": (gs.cross_scene(), pick(gs.cross_scene(), "END", end=(0, "head"))),
        "end-fallback-two-hits": (gs.short_ends_scene(), pick(gs.short_ends_scene(), "END", end=(0, "tail"))),
        "end-along-rope": (gs.border_pull_scene(), pick(gs.border_pull_scene(), "END", end=(0, "head"))),
        "end-clipped": (gs.straight_up_scene(), pick(gs.straight_up_scene(), "END", end=(0, "head"))),
        "end-on-loop": (gs.loop_scene(), pick(gs.loop_scene(), "END", end=(0, "head"))),
        "r2-bisector": (gs.bigon_scene(), pick(gs.bigon_scene(), "R2")),
        "r2-self": (gs.self_bigon_scene(), pick(gs.self_bigon_scene(), "R2")),
        "r1-hough": (gs.loop_scene(), pick(gs.loop_scene(), "R1")),
        "r1-hough-mirror": (mirrored, pick(mirrored, "R1")),
        "r3-mirror": (gs.triangle_scene(), pick(gs.triangle_scene(), "R3")),
    }
    for name, (scene, move) in cases.items():
        plan = plan_grasp(scene, move)
        path = save_grasp_picture(OUT / f"{name}.png", scene, plan)
        print(f"{path.relative_to(ROOT)}: {plan.describe()}")
        for w in plan.warnings:
            print(f"    warning: {w}")
    tip_sweep()


def tip_sweep(scale: int = 2) -> None:
    """The tip carry that the swept-region check refuses (red: its region and path) and the one it takes."""
    scene = gs.tip_sweep_scene()
    move = pick(scene, "END", end=(0, "head"))
    grasp.TIP_SWEEP_CHECK = False
    refused = plan_tip_carry(scene, move)
    grasp.TIP_SWEEP_CHECK = True
    taken = plan_tip_carry(scene, move)
    pic = draw_grasp(scene, taken, scale=scale)
    region = (sweep_region(scene, 0, "head", move.crossings[0], refused.target) * scale).astype(np.int32)
    shade = pic.copy()
    cv2.fillPoly(shade, [region], (40, 40, 200))
    pic = cv2.addWeighted(shade, 0.35, pic, 0.65, 0)
    cv2.polylines(pic, [region], True, (40, 40, 220), 1)
    cv2.arrowedLine(
        pic,
        *(tuple(int(round(v * scale)) for v in p) for p in (refused.grasp, refused.target)),
        (40, 40, 220),
        2,
        tipLength=0.05,
    )
    path = OUT / "tip-sweep.png"
    cv2.imwrite(str(path), pic)
    print(f"{path.relative_to(ROOT)}: refused {refused.describe()}; taken {taken.describe()}")


if __name__ == "__main__":
    main()
