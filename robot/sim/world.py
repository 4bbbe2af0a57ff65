"""The pybullet world of the untangling experiments: a table, ropes, the iiwa 7 and the RH8D stand-in.

Frames: the table frame of :mod:`robot.camera` (= the iiwa base frame): origin at the iiwa base on the
table surface, z up, x forward into the workspace, y left, metres. The table is a box whose top is the
plane z = 0, covering x in [-0.3, 1.3] and y in [-0.8, 0.8] (the camera sees x in [0.29, 0.71], y in
[-0.42, 0.42]). Gravity -9.81 m/s^2 along z; 240 steps per simulated second; 20 solver iterations (a
third of the time of 50, and a rope end dragged at table height still pushes another rope along rather
than passing through it at up to 1 m/s; at 2 m/s the grasp slips, which is reported).

The arm (``robot/data/iiwa7.urdf``, fixed base at the origin) is kinematic and collides with nothing:
its joints are set from :func:`robot.iiwa.inverse` along each motion, for pictures and for reach. What
touches the rope is the hand: :class:`robot.sim.hand.HandStandIn`, driven along the commanded TCP path
(exactly the path, not the arm's forward kinematics), which grasps by a fixed constraint (see that
module). Without the arm (``arm=False``) the hand moves the same way.

Every :meth:`World.step` applies the ropes' bending torques and checks the state every 0.1 simulated
seconds; a bad state raises :class:`SimulationError`, which lists :class:`Problem` records:

- ``explosion``: a link faster than :attr:`World.max_speed` (5 m/s), a rope torn at a joint (a gap over
  half a link), a coordinate that is not finite, or a point more than 1 m outside the table;
- ``penetration``: a rope centreline point lower than a quarter of its radius (in the table), or two
  links of ropes overlapping by more than half a radius;
- ``off_table``: a rope point beyond the table's edge;
- ``slip``: the held link more than 2 cm from where the grasp holds it.

:meth:`World.problems` returns the same list without raising; :meth:`World.stable` says whether it is empty.
"""

from __future__ import annotations

import contextlib
import importlib.util
import math
import os
import sys
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pybullet as pb

from robot import iiwa
from robot.camera import Camera
from robot.errors import RobotError
from robot.sim.hand import HandStandIn, matrix_from_pose, pose_from_matrix
from robot.sim.rope import Rope, RopeSpec

__all__ = [
    "World", "SimulationError", "Problem", "Settle", "Snapshot", "TABLE_X", "TABLE_Y", "PARK_Q", "ARM_URDF", "quiet",
]  # fmt: skip

TABLE_X = (-0.3, 1.3)  # table top extent along x (m)
TABLE_Y = (-0.8, 0.8)  # along y (m)
TABLE_THICKNESS = 0.04
ARM_URDF = Path(__file__).resolve().parents[1] / "data" / "iiwa7.urdf"
#: the parked arm: leaning back over its base, the hand hanging behind it, nothing in the camera's view
PARK_Q: np.ndarray = np.radians([0.0, -15.0, 0.0, 90.0, 0.0, -75.0, 0.0])
PARK_Q.setflags(write=False)
TABLECLOTH = (0.72, 0.78, 0.70, 1.0)  # a pale green-grey linen
SOLVER_ITERATIONS = 20  # the default (see the module docstring)
_CHECK_EVERY = 24  # steps between state checks (0.1 s)
_IK_EVERY = 12  # steps between arm IK solutions along a motion (0.05 s); joints are interpolated between


class SimulationError(RobotError):
    """The simulation reached a bad state (explosion, penetration, a rope off the table, a slipped grasp).

    ``problems`` holds the :class:`Problem` records; the message lists them.
    """

    def __init__(self, message: str, problems: Sequence[Problem] = ()) -> None:
        super().__init__(message)
        self.problems = tuple(problems)


@dataclass(frozen=True)
class Problem:
    """One thing wrong with the state: ``kind`` (see the module docstring), where, and a readable message."""

    kind: str
    rope: int | None
    link: int | None
    message: str

    def __str__(self) -> str:
        return self.message


@dataclass(frozen=True)
class Snapshot:
    """A saved state of a :class:`World` (:meth:`World.snapshot`): pybullet's saved state id, the ropes' rest
    turns, the arm's joints and the clock."""

    state: int
    rests: tuple[np.ndarray, ...]
    q: np.ndarray
    time: float


@dataclass(frozen=True)
class Settle:
    """The outcome of :meth:`World.settle`: whether every link came to rest, after how many simulated
    seconds, and the fastest link speed (m/s) at the end."""

    settled: bool
    seconds: float
    max_speed: float


@contextlib.contextmanager
def quiet() -> Iterator[None]:
    """Silence the C-level chatter (stdout) of pybullet's plugins."""
    sys.stdout.flush()
    try:
        fd = os.dup(1)
    except OSError:  # no stdout to silence
        yield
        return
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(fd, 1)
        os.close(fd)


def _slerp(q0: np.ndarray, q1: np.ndarray, t: float) -> np.ndarray:
    d = float(np.dot(q0, q1))
    if d < 0:
        q1, d = -q1, -d
    if d > 0.9995:
        q = q0 + t * (q1 - q0)
        return q / np.linalg.norm(q)
    a = math.acos(d)
    return (math.sin((1 - t) * a) * q0 + math.sin(t * a) * q1) / math.sin(a)


class World:
    """A pybullet world; see the module docstring.

    Parameters
    ----------
    gui
        Open pybullet's window instead of the headless DIRECT client.
    seed
        Seeds :attr:`rng` (used by tangle generation and jitter).
    renderer
        ``"tiny"`` (pybullet's software TinyRenderer, the default), ``"auto"`` (EGL if its plugin loads,
        else tiny, silently) or ``"egl"`` (EGL or an error). EGL has to be loaded before any body, so it
        is chosen here; :attr:`renderer` says which is used. On the 2-core CPU machines EGL runs on
        Mesa's llvmpipe and is slower than tiny (see ``bench/bench_sim.py``), and it draws neither the
        cloth sheet of :func:`robot.sim.render.tablecloth_texture` nor smooth shading on the table box.
    arm
        Load the iiwa 7 (``True``), or not (``False``).
    camera
        The overhead camera (default :meth:`robot.camera.Camera.default`).
    solver_iterations
        pybullet's constraint solver iterations per step (default :data:`SOLVER_ITERATIONS`, 20).
    """

    max_speed = 5.0  # m/s: a faster link is an explosion
    time_step = 1.0 / 240.0

    def __init__(
        self,
        *,
        gui: bool = False,
        seed: int = 0,
        renderer: str = "tiny",
        arm: bool = True,
        camera: Camera | None = None,
        table_color: Sequence[float] = TABLECLOTH,
        solver_iterations: int | None = None,
    ) -> None:
        if renderer not in ("auto", "egl", "tiny"):
            raise ValueError(f"renderer must be 'auto', 'egl' or 'tiny', got {renderer!r}")
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.camera = camera or Camera.default()
        with quiet():
            self.client = pb.connect(pb.GUI if gui else pb.DIRECT)
        if self.client < 0:
            raise SimulationError("pybullet could not connect (a GUI needs a display)")
        self.gui = gui
        self._egl_plugin: int | None = None
        self.renderer = "opengl" if gui else "tiny"
        if not gui and renderer != "tiny":
            self._load_egl(required=renderer == "egl")
        c = self.client
        pb.setGravity(0, 0, -9.81, physicsClientId=c)
        pb.setTimeStep(self.time_step, physicsClientId=c)
        self.solver_iterations = int(solver_iterations or SOLVER_ITERATIONS)
        pb.setPhysicsEngineParameter(numSolverIterations=self.solver_iterations, physicsClientId=c)
        self.time = 0.0
        self.ropes: list[Rope] = []
        self._body_owner: dict[int, tuple[int, int]] = {}
        self.table = self._make_table(table_color)
        self.arm: int | None = None
        self._arm_joints: list[int] = []
        self.q = PARK_Q.copy()
        if arm:
            self._load_arm()
        self.hand = HandStandIn(c, iiwa.forward(self.q))
        self.tool = iiwa.Tool(self.hand.flange2tcp, name="rh8d-standin")
        self._tcp_target = iiwa.forward(self.q) @ self.hand.flange2tcp

    # -- set-up -----------------------------------------------------------------------------------
    def _load_egl(self, *, required: bool) -> None:
        try:
            spec = importlib.util.find_spec("eglRenderer")
            if spec is None or spec.origin is None:
                raise ImportError("pybullet's eglRenderer module is not installed")
            with quiet():
                plugin = pb.loadPlugin(spec.origin, "_eglRendererPlugin", physicsClientId=self.client)
        except Exception as e:  # any failure to find or load the plugin means no EGL
            plugin, reason = -1, f"{type(e).__name__}: {e}"
        else:
            reason = "loadPlugin returned -1"
        if plugin < 0:
            if required:
                raise SimulationError(f"the EGL renderer plugin did not load ({reason}); use renderer='tiny'")
            return
        self._egl_plugin = plugin
        self.renderer = "egl"

    def _make_table(self, color: Sequence[float]) -> int:
        c = self.client
        half = [(TABLE_X[1] - TABLE_X[0]) / 2, (TABLE_Y[1] - TABLE_Y[0]) / 2, TABLE_THICKNESS / 2]
        centre = [(TABLE_X[0] + TABLE_X[1]) / 2, (TABLE_Y[0] + TABLE_Y[1]) / 2, -TABLE_THICKNESS / 2]
        col = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=c)
        vis = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=list(color), physicsClientId=c)
        table = pb.createMultiBody(0, col, vis, centre, physicsClientId=c)
        pb.changeDynamics(table, -1, lateralFriction=0.6, physicsClientId=c)
        return table

    def _load_arm(self) -> None:
        c = self.client
        if not ARM_URDF.exists():
            raise SimulationError(f"the iiwa URDF is missing: {ARM_URDF}; pass arm=False to work without the arm")
        self.arm = pb.loadURDF(str(ARM_URDF), [0, 0, 0], useFixedBase=True, physicsClientId=c)
        names = {pb.getJointInfo(self.arm, j, physicsClientId=c)[1].decode(): j for j in range(self._n_arm_joints())}
        missing = [n for n in iiwa.JOINT_NAMES if n not in names]
        if missing:
            raise SimulationError(f"{ARM_URDF} lacks the joints {missing}")
        self._arm_joints = [names[n] for n in iiwa.JOINT_NAMES]
        for link in range(-1, self._n_arm_joints()):
            pb.setCollisionFilterGroupMask(self.arm, link, 0, 0, physicsClientId=c)
        self._set_arm(self.q)

    def _n_arm_joints(self) -> int:
        return 0 if self.arm is None else pb.getNumJoints(self.arm, physicsClientId=self.client)

    def _set_arm(self, q: np.ndarray) -> None:
        self.q = np.array(q, dtype=float)
        if self.arm is None:
            return
        for j, v in zip(self._arm_joints, self.q):
            pb.resetJointState(self.arm, j, float(v), 0.0, physicsClientId=self.client)
        pb.setJointMotorControlArray(
            self.arm,
            self._arm_joints,
            pb.POSITION_CONTROL,
            targetPositions=self.q.tolist(),
            forces=[500.0] * 7,
            physicsClientId=self.client,
        )

    def close(self) -> None:
        """Disconnect from pybullet (the world cannot be used afterwards)."""
        if self.client >= 0:
            with quiet(), contextlib.suppress(pb.error):
                if self._egl_plugin is not None:
                    pb.unloadPlugin(self._egl_plugin, physicsClientId=self.client)
                pb.disconnect(physicsClientId=self.client)
            self.client = -1

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- ropes ------------------------------------------------------------------------------------
    def add_rope(
        self, centreline: npt.ArrayLike, spec: RopeSpec | None = None, *, rest: npt.ArrayLike | None = None
    ) -> Rope:
        """Build a rope along ``centreline`` (table frame, (m, 3), at least ``spec.length`` long) and add it;
        ``rest`` is its unstressed shape (default: the centreline; see :mod:`robot.sim.rope`)."""
        rope = Rope.along(self.client, centreline, spec, rest=rest, time_step=self.time_step)
        k = len(self.ropes)
        self.ropes.append(rope)
        for i, b in enumerate(rope.bodies):
            self._body_owner[b] = (k, i)
        return rope

    def remove_ropes(self) -> None:
        """Remove every rope (and release the hand)."""
        self.hand.release()
        for rope in self.ropes:
            rope.remove()
        self.ropes.clear()
        self._body_owner.clear()

    def owner_of(self, body: int) -> tuple[int, int] | None:
        """``(rope index, link index)`` of a pybullet body id, or None when it is not a rope link."""
        return self._body_owner.get(body)

    def points(self) -> list[np.ndarray]:
        """Each rope's centreline points, head to tail ((n + 1, 3) each, table frame)."""
        return [rope.points() for rope in self.ropes]

    def snapshot(self) -> Snapshot:
        """The world's present state, to come back to with :meth:`restore` (the hand must be empty): pybullet's
        bodies, the ropes' rest turns (their plastic bends, kept outside pybullet), the arm's joints and the
        clock. Ropes added or removed after it are not undone."""
        if self.hand.grasped is not None:
            raise SimulationError("the hand holds a rope: release it before taking a snapshot")
        state = pb.saveState(physicsClientId=self.client)
        return Snapshot(state, tuple(r.rest.copy() for r in self.ropes), self.q.copy(), self.time)

    def restore(self, snapshot: Snapshot) -> None:
        """Put the world back into a :meth:`snapshot`'s state (the hand is opened first)."""
        if len(snapshot.rests) != len(self.ropes):
            raise SimulationError(
                f"the snapshot holds {len(snapshot.rests)} rope(s), the world {len(self.ropes)}: ropes were "
                "added or removed since"
            )
        self.hand.release()
        pb.restoreState(stateId=snapshot.state, physicsClientId=self.client)
        for rope, rest in zip(self.ropes, snapshot.rests):
            rope.rest[:] = rest
        self.put_arm(snapshot.q)
        self.time = snapshot.time

    def put_arm(self, q: npt.ArrayLike) -> None:
        """Set the arm's joints to ``q`` at once, the hand with them, at rest (the hand must be empty): no
        motion is simulated (a rehearsal starts its carry above the grasp, :func:`robot.loop._execute`)."""
        if self.hand.grasped is not None:
            raise SimulationError("the hand holds a rope: release it before putting the arm elsewhere")
        self._set_arm(iiwa.check_limits(q))
        flange = iiwa.forward(self.q)
        self.hand.teleport(flange)
        self._tcp_target = flange @ self.tool.flange2tcp

    # -- stepping ---------------------------------------------------------------------------------
    def _step_once(self) -> None:
        for rope in self.ropes:
            rope.apply_bending()
        pb.stepSimulation(physicsClientId=self.client)
        self.time += self.time_step

    def step(self, seconds: float = 0.0, *, steps: int | None = None, check: bool = True) -> None:
        """Advance by ``seconds`` (rounded to whole steps) or by ``steps``; with ``check`` the state is
        checked after the first step and every 0.1 s, and a bad one raises :class:`SimulationError`."""
        n = steps if steps is not None else round(seconds / self.time_step)
        if n < 0:
            raise ValueError(f"cannot step backwards: {seconds} s / {steps} steps")
        for k in range(n):
            self._step_once()
            if check and (k % _CHECK_EVERY == 0 or k == n - 1):
                self.check()

    def settle(self, max_seconds: float = 5.0, *, speed: float = 0.01, hold: float = 0.25) -> Settle:
        """Step until every rope link is slower than ``speed`` (m/s) for ``hold`` seconds, or ``max_seconds``.

        Raises :class:`SimulationError` when the state goes bad on the way.
        """
        chunk = max(1, round(0.05 / self.time_step))
        still = 0.0
        start = self.time
        v = self.max_link_speed()
        while self.time - start < max_seconds - 1e-9:
            self.step(steps=chunk)
            v = self.max_link_speed()
            still = still + chunk * self.time_step if v < speed else 0.0
            if still >= hold - 1e-9:
                return Settle(True, self.time - start, v)
        return Settle(False, self.time - start, v)

    def max_link_speed(self) -> float:
        """The fastest rope link's speed (m/s); 0 without ropes."""
        return max((float(np.linalg.norm(r.velocities()[0], axis=1).max()) for r in self.ropes), default=0.0)

    # -- checks -----------------------------------------------------------------------------------
    def problems(self) -> list[Problem]:
        """Everything wrong with the present state (see the module docstring); empty when all is well."""
        out: list[Problem] = []
        for k, rope in enumerate(self.ropes):
            pts = rope.points()
            lin, _ = rope.velocities()
            if not np.all(np.isfinite(pts)):
                out.append(Problem("explosion", k, None, f"rope {k}: a coordinate is not finite"))
                continue
            speed = np.linalg.norm(lin, axis=1)
            i = int(np.argmax(speed))
            if speed[i] > self.max_speed:
                out.append(
                    Problem(
                        "explosion", k, i, f"rope {k} link {i} moves at {speed[i]:.1f} m/s (limit {self.max_speed})"
                    )
                )
            gap = rope.joint_error()
            if gap > rope.link_length / 2:
                out.append(Problem("explosion", k, None, f"rope {k} is torn: a joint gap of {gap * 1000:.0f} mm"))
            outside = np.maximum.reduce(
                [TABLE_X[0] - pts[:, 0], pts[:, 0] - TABLE_X[1], TABLE_Y[0] - pts[:, 1], pts[:, 1] - TABLE_Y[1]]
            )
            far = np.maximum(outside, np.abs(pts[:, 2]) - 1.0)
            j = int(np.argmax(far))
            if far[j] > 1.0:
                out.append(
                    Problem("explosion", k, j, f"rope {k} point {j} flew to {np.round(pts[j], 2).tolist()} (far off)")
                )
            elif outside[j] > 0 or outside.max() > 0:
                j = int(np.argmax(outside))
                out.append(
                    Problem(
                        "off_table",
                        k,
                        j,
                        f"rope {k} point {j} is off the table at {np.round(pts[j], 3).tolist()} "
                        f"(table x {TABLE_X}, y {TABLE_Y})",
                    )
                )
            low = int(np.argmin(pts[:, 2]))
            if pts[low, 2] < rope.spec.radius / 4 and outside[low] <= 0:
                out.append(
                    Problem(
                        "penetration",
                        k,
                        low,
                        f"rope {k} point {low} is in the table: centre at z = {pts[low, 2] * 1000:.1f} mm "
                        f"(radius {rope.spec.radius * 1000:.1f} mm)",
                    )
                )
        out.extend(self._overlaps())
        if self.hand.grasped is not None and self.hand.grasp_error() > 0.02:
            g = self.hand.grasped
            out.append(
                Problem(
                    "slip",
                    g.rope,
                    g.link,
                    f"rope {g.rope} link {g.link} slipped {self.hand.grasp_error() * 1000:.0f} mm out of the hand",
                )
            )
        return out

    def _overlaps(self) -> list[Problem]:
        out = []
        worst: dict[tuple[int, int, int, int], float] = {}
        for cp in pb.getContactPoints(physicsClientId=self.client):
            a, b, depth = self._body_owner.get(cp[1]), self._body_owner.get(cp[2]), cp[8]
            if a is None or b is None:
                continue
            limit = -0.5 * min(self.ropes[a[0]].spec.radius, self.ropes[b[0]].spec.radius)
            if depth < limit:
                key = (*a, *b)
                worst[key] = min(depth, worst.get(key, 0.0))
        for (ra, la, rb, lb), depth in sorted(worst.items(), key=lambda kv: kv[1])[:3]:
            out.append(
                Problem(
                    "penetration",
                    ra,
                    la,
                    f"rope {ra} link {la} and rope {rb} link {lb} overlap by {-depth * 1000:.1f} mm",
                )
            )
        return out

    def stable(self) -> bool:
        """Whether :meth:`problems` finds nothing."""
        return not self.problems()

    def check(self) -> None:
        """Raise :class:`SimulationError` listing the problems, if there are any."""
        found = self.problems()
        if found:
            text = "; ".join(p.message for p in found)
            raise SimulationError(f"simulation at t = {self.time:.2f} s: {text}", found)

    # -- the hand and the arm ---------------------------------------------------------------------
    def tcp_pose(self) -> np.ndarray:
        """The hand's present TCP pose (4x4, table frame)."""
        return self.hand.base2tcp()

    def grasp(self, rope: int = 0, link: int | None = None, *, tolerance: float = 0.02) -> int:
        """Close the hand on link ``link`` of rope ``rope`` (default: the link nearest the TCP).

        The link's centre must lie within ``tolerance`` (m) of the TCP; returns the link index.
        """
        if not 0 <= rope < len(self.ropes):
            raise SimulationError(f"no rope {rope}: the world has {len(self.ropes)} rope(s)")
        if self.hand.grasped is not None:
            g = self.hand.grasped
            raise SimulationError(f"the hand already holds rope {g.rope} link {g.link}: release it first")
        r = self.ropes[rope]
        tcp = self.tcp_pose()[:3, 3]
        if link is None:
            link = r.link_at(tcp[:2])
        if not 0 <= link < r.n_links:
            raise SimulationError(f"rope {rope} has links 0 to {r.n_links - 1}, not {link}")
        centre = np.asarray(pb.getBasePositionAndOrientation(r.bodies[link], physicsClientId=self.client)[0])
        gap = float(np.linalg.norm(centre - tcp))
        if gap > tolerance:
            text = (
                f"rope {rope} link {link} is {gap * 1000:.0f} mm from the TCP at {np.round(tcp, 3).tolist()}; "
                f"a grasp needs it within {tolerance * 1000:.0f} mm"
            )
            raise SimulationError(text, [Problem("grasp_miss", rope, link, text)])
        self.hand.grasp(rope, link, r.bodies[link])
        return link

    def release(self) -> None:
        """Open the hand (nothing happens when it holds nothing)."""
        self.hand.release()

    def move_tcp_along(
        self,
        poses: Sequence[npt.ArrayLike],
        *,
        speed: float = 0.1,
        angular_speed: float = 1.0,
        check: bool = True,
    ) -> None:
        """Move the TCP through ``poses`` (4x4 ``base2tcp`` each, table frame) from where it is.

        Straight lines between poses at ``speed`` (m/s) with the orientation slerped at most
        ``angular_speed`` (rad/s); the hand follows that path exactly. The arm's joints are solved by
        :func:`robot.iiwa.inverse` every 0.05 s along it (seeded by the previous solution) and interpolated
        between, so an unreachable pose raises :class:`robot.errors.UnreachableError` or
        :class:`robot.errors.JointLimitError` before the hand gets there. Use :meth:`move_to` first to come
        from park (a straight line from there passes too close to the shoulder).
        """
        if speed <= 0 or angular_speed <= 0:
            raise ValueError(f"speeds must be positive, got speed={speed}, angular_speed={angular_speed}")
        start = self._tcp_target
        for n_pose, pose in enumerate(poses):
            end = np.asarray(pose, dtype=float)
            if end.shape != (4, 4):
                raise ValueError(f"pose {n_pose}: expected a 4x4 transform, got shape {end.shape}")
            self._segment(start, end, speed, angular_speed, check)
            start = end

    def _segment(self, a: np.ndarray, b: np.ndarray, speed: float, angular_speed: float, check: bool) -> None:
        dist, angle = iiwa.pose_error(a, b)
        n = max(1, math.ceil(max(dist / speed, angle / angular_speed) / self.time_step))
        qa, qb = _quat(a), _quat(b)

        def at(t: float) -> np.ndarray:
            return matrix_from_pose(a[:3, 3] + t * (b[:3, 3] - a[:3, 3]), _slerp(qa, qb, t))

        knots = [*range(0, n, _IK_EVERY), n]  # steps at which the arm's joints are solved exactly
        q0 = self.q
        for k0, k1 in zip(knots[:-1], knots[1:]):
            knot = at(k1 / n)
            q1 = iiwa.inverse(knot, q_seed=q0, tool=self.tool)
            jump = float(np.abs(q1 - q0).max())
            if jump > 0.5:
                raise SimulationError(
                    f"the arm would turn a joint {math.degrees(jump):.0f} deg in 0.05 s of the path "
                    f"(near {np.round(knot[:3, 3], 3).tolist()}): the path passes a singularity or a branch change"
                )
            for k in range(k0 + 1, k1 + 1):
                self._set_arm(q0 + (k - k0) / (k1 - k0) * (q1 - q0))  # joints interpolated between knots
                self._tcp_target = at(k / n)
                self.hand.drive(self._tcp_target @ self.tool.tcp2flange, self.time_step)
                self._step_once()
                if check and (k % _CHECK_EVERY == 0 or k == n):
                    self.check()
            q0 = q1

    def move_joints(self, q: npt.ArrayLike, *, seconds: float = 1.0, check: bool = True) -> None:
        """Move the arm to joint angles ``q`` (7, radians) in a straight line in joint space over ``seconds``;
        the hand follows the flange (:func:`robot.iiwa.forward`), holding what it holds."""
        target = iiwa.check_limits(q)
        q0, n = self.q.copy(), max(1, round(seconds / self.time_step))
        for k in range(1, n + 1):
            self._set_arm(q0 + (k / n) * (target - q0))
            flange = iiwa.forward(self.q)
            self.hand.drive(flange, self.time_step)
            self._tcp_target = flange @ self.tool.flange2tcp
            self._step_once()
            if check and (k % _CHECK_EVERY == 0 or k == n):
                self.check()

    def move_to(self, base2tcp: npt.ArrayLike, *, seconds: float = 1.0, check: bool = True) -> None:
        """Bring the TCP to ``base2tcp`` (4x4) by a joint-space motion (from park, say), over ``seconds``."""
        self.move_joints(iiwa.inverse(base2tcp, q_seed=self.q, tool=self.tool), seconds=seconds, check=check)

    def park(self, *, seconds: float = 1.0) -> None:
        """Move the arm to :data:`PARK_Q`, out of the camera's view, over ``seconds``; the hand must be empty."""
        if self.hand.grasped is not None:
            g = self.hand.grasped
            raise SimulationError(f"the hand still holds rope {g.rope} link {g.link}: release it before park()")
        self.move_joints(PARK_Q, seconds=seconds)


def _quat(m: np.ndarray) -> np.ndarray:
    return np.array(pose_from_matrix(m)[1])
