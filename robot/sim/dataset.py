"""Training scenes rendered from the simulation, in the synthetic data folders' layout (docs/synthetic.md).

The perception networks are trained on `perception.synth` scenes; the simulated camera sees another rope
(a chain of capsules on a plain table). :func:`write_sim_dataset` drops seeded tangles, renders the
overhead camera and writes, per scene, ``images/{id}.png``, the true rope ``masks/{id}.png`` (rope index
+ 1, from the renderer), ``overlap/{id}.png`` (drawn from the true scene), ``ends/{id}.png`` (a disc of
the rope's width at each in-view free end) and ``scenes/{id}.json`` (the oracle's scene,
:func:`robot.loop.scene_from_world`), the scene file last: it marks a complete sample, so an interrupted
run resumes where it stopped. ``python -m perception train --task rope --data DIR`` reads the folder.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

__all__ = ["write_sim_dataset"]


def write_sim_dataset(
    out: str | Path,
    count: int,
    *,
    ropes: int = 1,
    crossings: tuple[int, int] = (1, 6),
    seed: int = 0,
    progress: bool = True,
) -> Path:
    """Write ``count`` rendered tangles of ``ropes`` rope(s) with ``crossings`` (lo, hi) crossings to ``out``.

    Scene ``i`` uses tangle seed ``seed * 100_000 + i``; a tangle that cannot be made is skipped (its id
    left out). Returns ``out``.
    """
    import cv2
    from tqdm import tqdm

    from knotcore.diagram import End
    from perception.rope_maps import overlap_map
    from robot.errors import RobotError
    from robot.loop import scene_from_world
    from robot.sim.render import render
    from robot.sim.tangles import make_tangle
    from robot.sim.world import World

    lo, hi = crossings
    if not (isinstance(count, int) and count >= 0):
        raise ValueError(f"count must be a non-negative integer, got {count!r}")
    if ropes not in (1, 2) or not 1 <= lo <= hi:
        raise ValueError(f"need ropes 1 or 2 and 1 <= lo <= hi crossings, got ropes={ropes!r}, crossings={crossings!r}")
    out = Path(out)
    for sub in ("images", "masks", "overlap", "ends", "scenes"):
        (out / sub).mkdir(parents=True, exist_ok=True)
    manifest = {"source": "robot.sim", "ropes": ropes, "crossings": [lo, hi], "seed": seed, "count": count}
    (out / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
    for i in tqdm(range(count), desc="sim scenes", disable=not progress):
        sid = f"{i:06d}"
        if (out / "scenes" / f"{sid}.json").exists():
            continue
        tangle_seed = seed * 100_000 + i
        n = int(np.random.default_rng([seed, i]).integers(lo, hi + 1))
        with World(seed=tangle_seed) as world:
            try:
                make_tangle(world, n, ropes=ropes, ends="free", seed=tangle_seed)
            except RobotError:
                continue
            world.park(seconds=0.5)
            frame = render(world)
            try:
                scene = scene_from_world(world)
            except RobotError:
                continue
        h, w = frame.rgb.shape[:2]
        ends = np.zeros((h, w), np.uint8)
        for rope, strand in zip(scene.ropes, scene.diagram.strands):
            for end, p in ((strand.head, rope.polyline[0]), (strand.tail, rope.polyline[-1])):
                if end is End.FREE:
                    cv2.circle(ends, (int(round(p[0])), int(round(p[1]))), int(round(rope.width)), 255, -1)
        cv2.imwrite(str(out / "images" / f"{sid}.png"), cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR))
        cv2.imwrite(str(out / "masks" / f"{sid}.png"), (frame.rope + 1).clip(0, 255).astype(np.uint8))
        cv2.imwrite(str(out / "overlap" / f"{sid}.png"), (overlap_map(scene, (h, w)) * 255).astype(np.uint8))
        cv2.imwrite(str(out / "ends" / f"{sid}.png"), ends)
        (out / "scenes" / f"{sid}.json").write_text(json.dumps(scene.to_json()))
    return out
