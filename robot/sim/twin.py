"""A twin of a perceived scene: ropes laid in a fresh, arm-less :class:`~robot.sim.world.World` where the camera
saw them, so that a move can be tried there before the robot makes it (:mod:`robot.rehearsal`).

The twin knows only what perception gave: each strand's image polyline, cast onto the table through the camera
model, and each crossing's over passage, lifted one rope diameter with the same bump as a planned tangle's
(:mod:`robot.sim.tangles`). The ropes take the physical rope's diameter, mass, friction and stiffness and its
link length, their flat shape as their rest shape, and are dropped and settled. A rope that runs out of view
is cut at the border in the twin (what lies beyond is not known). The twin is only used when its settled
diagram is still the perceived one (:func:`build_twin` checks it).
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from perception.scene import Scene, arc_lengths
from robot.errors import RobotError
from robot.sim.world import SimulationError, World

__all__ = ["TwinError", "twin_centrelines", "build_twin", "TWIN_SETTLE_S"]

#: how long (s) the twin's ropes settle once laid (a planned tangle settles 4 s; the twin's ropes are laid
#: flat where they were seen and come to rest sooner)
TWIN_SETTLE_S = 2.0
_DROP = 0.002  # spawn height above rest (m), as a planned tangle's
_UNCHECKED_S = 0.25  # simulated before the twin's state is first checked (s)


class TwinError(RobotError):
    """No faithful twin of the scene could be made (a strand too short or too sharply folded, a diagram
    that changed when the twin settled)."""


def twin_centrelines(
    scene: Scene, camera: Any, diameter: float, *, smooth: bool = False
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per strand of ``scene``: its centreline (table frame, (n, 3), over passages lifted one ``diameter``) and
    its flat rest shape, from the image polyline cast onto the table through ``camera``; with ``smooth`` the
    polyline is first smoothed over half a rope diameter (a traced rope can turn back within a pixel or two,
    sharper than the rope's links can follow)."""
    mpp = camera.metres_per_pixel(0.0)
    d_px = diameter / mpp
    flat, ramp = 1.2 * d_px, 2.0 * d_px  # the bump of robot.sim.tangles._heights, in pixels of arc

    def bump(u: np.ndarray) -> np.ndarray:
        t = np.clip((u - flat) / ramp, 0.0, 1.0)
        return 0.5 * (1 + np.cos(math.pi * t))

    out = []
    for k, rope in enumerate(scene.ropes):
        poly = _dense(np.asarray(rope.polyline, dtype=float), 2.0)
        if smooth:
            poly = _smooth(poly, 0.5 * d_px / 2.0)  # sigma in vertices 2 px apart
        arcs = arc_lengths(poly)
        lift = np.zeros(len(poly))
        for c in scene.crossings.values():
            if c.over.strand == k:
                lift = np.maximum(lift, bump(np.abs(arcs - c.over.arc_length)))
        xy = camera.table_from_pixel(poly, z=diameter / 2)[:, :2]  # the camera saw the rope's axis there
        rest = np.column_stack([xy, np.full(len(xy), diameter / 2)])
        line = rest.copy()
        line[:, 2] += diameter * lift + _DROP
        out.append((line, rest))
    return out


def _smooth(poly: np.ndarray, sigma: float) -> np.ndarray:
    """The polyline smoothed along its length by a Gaussian of ``sigma`` vertices, its end points kept."""
    if sigma <= 0 or len(poly) < 5:
        return poly
    import cv2

    out = np.column_stack(
        [cv2.GaussianBlur(poly[:, k].reshape(-1, 1), (1, 0), sigmaX=0, sigmaY=sigma, borderType=cv2.BORDER_REPLICATE)
         for k in range(2)]
    ).reshape(len(poly), 2)  # fmt: skip
    out[0], out[-1] = poly[0], poly[-1]
    return out


def _dense(poly: np.ndarray, step: float) -> np.ndarray:
    """The polyline with vertices at most ``step`` px apart (so that the lift bumps are resolved)."""
    arcs = arc_lengths(poly)
    n = max(2, int(math.ceil(arcs[-1] / step)) + 1)
    s = np.linspace(0.0, arcs[-1], n)
    return np.column_stack([np.interp(s, arcs, poly[:, 0]), np.interp(s, arcs, poly[:, 1])])


def _lay(twin: World, line: np.ndarray, rest: np.ndarray, spec: Any, link: float) -> None:
    """Add a rope along ``line`` (rest shape ``rest``) with ``spec``'s physics and links of about ``link`` m;
    ValueError when the line folds too sharply for such links."""
    length = float(np.sum(np.linalg.norm(np.diff(line, axis=0), axis=1)))
    n = max(2, round(length / link))
    twin.add_rope(line, dataclasses.replace(spec, length=length * (1 - 1e-9), link_length=length / n), rest=rest)


def build_twin(scene: Scene, world: World, *, settle_s: float | None = None) -> World:
    """A new arm-less World (the caller closes it) with ``scene``'s ropes laid and settled, made with the
    physical ropes of ``world`` (their spec and link length); raises :class:`TwinError` when a strand cannot be
    laid or the settled twin's diagram is not the scene's."""
    from robot.loop import PerceptionFailure, same_diagram, scene_from_world

    if not world.ropes:
        raise TwinError("the world holds no rope to copy the twin's from")
    model = world.ropes[0]
    spec, link = model.spec, float(model.link_length)
    twin = World(seed=world.seed, arm=False, camera=world.camera, solver_iterations=world.solver_iterations)
    try:
        lines = twin_centrelines(scene, world.camera, spec.diameter)
        smoothed = None
        for k, (line, rest) in enumerate(lines):
            length = float(np.sum(np.linalg.norm(np.diff(line, axis=0), axis=1)))
            if length < 2 * link:
                raise TwinError(f"strand {k + 1} is {length * 1000:.0f} mm long: too short to lay in the twin")
            try:
                _lay(twin, line, rest, spec, link)
            except ValueError:  # the trace turns back sharper than the links can follow: smooth it and try again
                smoothed = smoothed or twin_centrelines(scene, world.camera, spec.diameter, smooth=True)
                try:
                    _lay(twin, *smoothed[k], spec, link)
                except ValueError as e:
                    raise TwinError(f"strand {k + 1} cannot be laid in the twin: {e}") from e
        # strands seen touching side by side may be laid a little into each other: let the contacts push them
        # apart before the state is checked
        twin.step(_UNCHECKED_S, check=False)
        try:
            twin.settle(TWIN_SETTLE_S if settle_s is None else settle_s)
        except SimulationError as e:
            raise TwinError(f"the twin did not settle: {e}") from e
        try:
            seen = scene_from_world(twin).diagram
        except PerceptionFailure as e:
            raise TwinError(f"the twin's ropes left the view: {e}") from e
        if not same_diagram(seen, scene.diagram):
            n_seen, n_scene = len(seen), len(scene.diagram)
            raise TwinError(f"the twin settled into another diagram ({n_seen} crossing(s), not {n_scene})")
    except BaseException:
        twin.close()
        raise
    return twin
