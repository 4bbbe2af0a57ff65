"""Training scenes rendered from the simulation, in the synthetic data folders' layout (docs/synthetic.md).

The perception networks are trained on `perception.synth` scenes; the simulated camera sees another rope
(a chain of capsules on a plain table). :func:`write_sim_dataset` drops seeded tangles, renders the
overhead camera and writes, per scene, ``images/{id}.png``, the true rope ``masks/{id}.png`` (rope index
+ 1, from the renderer), ``overlap/{id}.png`` (drawn from the true scene), ``ends/{id}.png`` (a disc of
the rope's width at each in-view free end) and ``scenes/{id}.json`` (the oracle's scene,
:func:`robot.loop.scene_from_world`), the scene file last: it marks a complete sample, so an interrupted
run resumes where it stopped. ``python -m perception train --task rope --data DIR`` reads the folder.

With ``moves`` the untangling loop then works on each tangle, with the oracle's perception, for up to that
many moves (:func:`robot.loop.run_episode`), and every frame it looks at is a sample too
(``{id}-{k:02d}``, k = 1, 2, ...): the states the robot's camera meets in the loop (ropes pulled, knots
tightened, ends carried over the rope), which freshly dropped tangles do not show. With ``loop="vision"``
the loop chooses its moves on what the vision pipeline reads instead (:class:`robot.loop.VisionPerceiver`),
so that the frames are those a vision episode meets, misreadings and their moves included; each frame's
ground truth is still the oracle's scene. A tangle's frames are written together once its episode ends,
its first scene file last.
"""

from __future__ import annotations

import contextlib
import json
from pathlib import Path

import numpy as np

__all__ = ["write_sim_dataset", "LOOPS"]

#: how the loop of ``write_sim_dataset(moves=...)`` perceives: the oracle's scene, or the vision pipeline
LOOPS = ("oracle", "vision")


def write_sim_dataset(
    out: str | Path,
    count: int,
    *,
    ropes: int = 1,
    crossings: tuple[int, int] = (1, 6),
    seed: int = 0,
    moves: int = 0,
    loop: str = "oracle",
    progress: bool = True,
) -> Path:
    """Write ``count`` rendered tangles of ``ropes`` rope(s) with ``crossings`` (lo, hi) crossings to ``out``,
    each followed by the frames of up to ``moves`` moves of the loop on it, perceiving by ``loop``
    (``"oracle"`` or ``"vision"``; see the module docstring).

    Scene ``i`` uses tangle seed ``seed * 100_000 + i``; a tangle that cannot be made is skipped (its id
    left out). Returns ``out``.
    """
    from tqdm import tqdm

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
    if not (isinstance(moves, int) and moves >= 0):
        raise ValueError(f"moves must be a non-negative integer, got {moves!r}")
    if loop not in LOOPS:
        raise ValueError(f"loop must be one of {', '.join(LOOPS)}, got {loop!r}")
    out = Path(out)
    for sub in ("images", "masks", "overlap", "ends", "scenes"):
        (out / sub).mkdir(parents=True, exist_ok=True)
    manifest = {"source": "robot.sim", "ropes": ropes, "crossings": [lo, hi], "seed": seed, "count": count}
    if moves:
        manifest["moves"] = moves
        manifest["loop"] = loop
    (out / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
    pipeline = _vision_pipeline() if moves and loop == "vision" else None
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
                samples = [(sid, frame, scene_from_world(world))]
            except RobotError:
                continue
            if moves:
                samples += _loop_frames(world, sid, moves, pipeline)
        for name, frame, scene in reversed(samples):  # the first scene file last: it marks the tangle done
            _write_sample(out, name, frame, scene)
    return out


def _vision_pipeline():
    """The pipeline a default :class:`robot.loop.VisionPerceiver` reads with (made once: it loads weights)."""
    from robot.loop import VisionPerceiver

    return VisionPerceiver().pipeline


def _loop_frames(world, sid: str, moves: int, pipeline=None) -> list:
    """The (id, frame, true scene) of every frame after the first that the loop looks at in up to ``moves``
    moves on ``world``: the oracle loop, or with ``pipeline`` the vision loop reading with it."""
    from robot.errors import RobotError
    from robot.loop import OraclePerceiver, VisionPerceiver, run_episode

    seen: list = []
    oracle = OraclePerceiver()

    class Recorder(OraclePerceiver if pipeline is None else VisionPerceiver):
        def __call__(self, world, frame):
            scene, picture = super().__call__(world, frame)
            seen.append((frame, scene if pipeline is None else oracle(world, frame)[0]))
            return scene, picture

    perceiver = Recorder() if pipeline is None else Recorder(pipeline)
    with contextlib.suppress(RobotError):  # an episode that breaks keeps the frames it saw
        run_episode(world, perceiver, strategy="optimal", costs="arm", max_steps=moves)
    return [(f"{sid}-{k:02d}", frame, scene) for k, (frame, scene) in enumerate(seen[1:], start=1)]


def _write_sample(out: Path, sid: str, frame, scene) -> None:
    """One sample's five files (see the module docstring), the scene file last."""
    import cv2

    from knotcore.diagram import End
    from perception.rope_maps import overlap_map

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
