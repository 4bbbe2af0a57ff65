"""Hand-made and random scenes for the grasp-planning tests and pictures (robot.grasp).

Each builder returns a :class:`~perception.scene.Scene` made with :meth:`Scene.from_polylines` from
polylines ``(x, y, height)`` in pixels of the seed's 640 x 320 frame; heights decide over and under.
"""

from __future__ import annotations

import numpy as np

from perception.scene import Scene

__all__ = [
    "smooth",
    "loop_scene",
    "bigon_scene",
    "self_bigon_scene",
    "cross_scene",
    "short_ends_scene",
    "border_pull_scene",
    "straight_up_scene",
    "triangle_scene",
    "tip_sweep_scene",
    "random_scene",
]

WIDTH = 8.0


def smooth(points: np.ndarray, per: int = 30) -> np.ndarray:
    """A Catmull-Rom curve through control points (n, d), ``per`` samples per span, ending at the last point."""
    pts = np.asarray(points, dtype=float)
    p = np.vstack([pts[0], pts, pts[-1]])
    out = []
    for i in range(1, len(p) - 2):
        p0, p1, p2, p3 = p[i - 1], p[i], p[i + 1], p[i + 2]
        for t in np.linspace(0, 1, per, endpoint=False):
            out.append(
                0.5
                * (
                    2 * p1
                    + (p2 - p0) * t
                    + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t * t
                    + (3 * p1 - p0 - 3 * p2 + p3) * t * t * t
                )
            )
    out.append(pts[-1])
    return np.array(out)


def loop_scene(*, over_first: bool = True, mirror: bool = False, angle: float = 0.0) -> Scene:
    """One rope, left to right, with one round kink loop (an R1) above its crossing; ``mirror`` puts the
    loop below (the crossing's sign flips), ``angle`` (radians) turns the picture about the image centre."""
    t = np.linspace(-5.0, 5.0, 600)
    x = 20 * t - 60 * np.sin(t)
    y = -60 * np.cos(t) + 20
    if mirror:
        y = -y
    z = t if over_first else -t
    c, s = np.cos(angle), np.sin(angle)
    xr, yr = c * x - s * y, s * x + c * y
    return Scene.from_polylines([np.column_stack([320 + xr, 160 + yr, -z])], widths=[WIDTH])


def bigon_scene(*, u_over: bool = True) -> Scene:
    """Two ropes: rope 1 straight across, rope 2 a U that dips across it twice (an R2 bigon)."""
    a = np.column_stack([np.linspace(80, 560, 100), np.full(100, 150.0), np.zeros(100)])
    u = smooth(np.array([[240, 30], [280, 120], [320, 210], [360, 120], [400, 30]], dtype=float))
    b = np.column_stack([u, np.full(len(u), 1.0 if u_over else -1.0)])
    return Scene.from_polylines([a, b], widths=[WIDTH, WIDTH])


def self_bigon_scene(*, second_over: bool = True) -> Scene:
    """One rope that runs right, turns back above itself and dips across its first part twice (an R2)."""
    right = [[60, 200], [200, 200], [350, 200], [500, 200], [560, 140], [500, 70], [400, 60]]
    dip = [[360, 150], [320, 270], [280, 150], [240, 60], [120, 50], [60, 80]]
    ctrl = np.array(right + dip, dtype=float)
    c = smooth(ctrl)
    k = np.arange(len(c))
    z = np.where(k > len(c) * 0.5, 1.0, 0.0) * (1 if second_over else -1)
    return Scene.from_polylines([np.column_stack([c, z])], widths=[WIDTH])


def cross_scene(*, a_over: bool = True) -> Scene:
    """Two straight ropes crossing once near the image centre, all four ends free (four end pulls)."""
    a = np.array([[150.0, 100.0, 1.0 if a_over else 0.0], [470.0, 220.0, 1.0 if a_over else 0.0]])
    b = np.array([[200.0, 250.0, 0.5], [440.0, 60.0, 0.5]])
    return Scene.from_polylines([a, b], widths=[WIDTH, WIDTH])


def short_ends_scene() -> Scene:
    """Two ropes crossing once, each ending 20 px past the crossing: the ring meets them in 2 places."""
    a = np.array([[300.0, 160.0, 0.0], [500.0, 160.0, 0.0]])  # head 20 px left of the crossing
    b = np.array([[320.0, 60.0, 1.0], [320.0, 180.0, 1.0]])  # tail 20 px below it
    return Scene.from_polylines([a, b], widths=[WIDTH, WIDTH])


def border_pull_scene() -> Scene:
    """A rope whose head lies far below its first crossing near the top edge, then turns right: pulling its
    end away from the crossing leaves the image, pulling along the rope does not."""
    a = smooth(np.array([[330, 290], [330, 150], [330, 50], [360, 25], [450, 20], [600, 25]], dtype=float))
    b = np.array([[100.0, 80.0, 1.0], [600.0, 80.0, 1.0]])
    return Scene.from_polylines([np.column_stack([a, np.zeros(len(a))]), b], widths=[WIDTH, WIDTH])


def straight_up_scene() -> Scene:
    """A straight rope from near the bottom edge to near the top, crossed near the top: its head pull runs
    out of the image whichever way it goes."""
    a = np.array([[330.0, 300.0, 0.0], [330.0, 8.0, 0.0]])
    b = np.array([[100.0, 60.0, 1.0], [600.0, 60.0, 1.0]])
    return Scene.from_polylines([a, b], widths=[WIDTH, WIDTH])


def triangle_scene() -> Scene:
    """Three straight ropes making a triangle: rope 1 over both others (an R3), rope 2 over rope 3."""
    a = np.array([[80.0, 110.0, 2.0], [560.0, 110.0, 2.0]])
    b = np.array([[200.0, 20.0, 1.0], [440.0, 300.0, 1.0]])
    c = np.array([[440.0, 20.0, 0.0], [200.0, 300.0, 0.0]])
    return Scene.from_polylines([a, b, c], widths=[WIDTH, WIDTH, WIDTH])


def tip_sweep_scene(*, bystander: bool = True) -> Scene:
    """Rope 1's head end (150 px) passes over rope 2 (x = 300); with ``bystander`` a short rope 3 lies just below
    the end segment, where the segment sweeps when its tip is carried down and to the right (the tip carry's first
    way), though neither the tip's path nor the segment's new line touches it."""
    lines = [[[150, 160, 1], [500, 160, 1]], [[300, 60, 0], [300, 260, 0]], [[240, 172, 0], [262, 173, 0]]]
    lines = lines if bystander else lines[:2]
    return Scene.from_polylines([np.array(v, float) for v in lines], widths=[WIDTH] * len(lines))


def random_scene(seed: int, *, n_points: int = 6) -> Scene:
    """One smooth random rope with free ends: a Catmull-Rom curve through random points, height a random wave."""
    rng = np.random.default_rng(seed)
    pts = np.column_stack([rng.uniform(60, 580, n_points), rng.uniform(50, 270, n_points)])
    c = smooth(pts, per=40)
    t = np.linspace(0, 1, len(c))
    z = np.sin(2 * np.pi * (rng.uniform(0.5, 3.0) * t + rng.uniform(0, 1)))
    return Scene.from_polylines([np.column_stack([c, z])], widths=[WIDTH])
