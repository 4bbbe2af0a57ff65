"""The simulated world: stepping and settling, the state checks, the hand stand-in, grasps and arm motions."""

from __future__ import annotations

import numpy as np
import pytest

pb = pytest.importorskip("pybullet")

from robot import iiwa  # noqa: E402
from robot.errors import RobotError, UnreachableError  # noqa: E402
from robot.sim.rope import RopeSpec  # noqa: E402
from robot.sim.world import PARK_Q, SimulationError, World  # noqa: E402


def _straight(x: float = 0.5, y0: float = -0.3, y1: float = 0.3, z: float = 0.0065) -> np.ndarray:
    return np.column_stack([np.full(20, x), np.linspace(y0, y1, 20), np.full(20, z)])


@pytest.fixture
def world():
    w = World(seed=1)
    w.add_rope(_straight(), RopeSpec(length=0.6))
    yield w
    w.close()


def test_a_rope_on_the_table_settles_and_passes_every_check(world):
    settle = world.settle(2.0)
    assert settle.settled and settle.max_speed < 0.01 and settle.seconds < 1.0
    assert world.problems() == [] and world.stable()
    assert world.time == pytest.approx(settle.seconds)


def test_the_arm_starts_parked_with_the_hand_on_its_flange(world):
    assert world.arm is not None and world.renderer == "tiny"
    assert np.allclose(world.q, PARK_Q)
    flange = pb.getLinkState(world.arm, 7, computeForwardKinematics=True, physicsClientId=world.client)[4]
    assert np.allclose(flange, iiwa.forward(PARK_Q)[:3, 3], atol=1e-6)  # URDF and robot.iiwa agree
    assert np.allclose(world.tcp_pose(), iiwa.forward(PARK_Q) @ world.tool.flange2tcp, atol=1e-6)
    mass = pb.getDynamicsInfo(world.hand.body, -1, physicsClientId=world.client)[0]
    assert mass == pytest.approx(world.hand.hand.mass)


def test_a_grasp_carries_the_link_with_the_hand(world):
    world.settle(1.0)
    rope = world.ropes[0]
    centres, _ = rope.poses()
    link = rope.n_links // 2
    above = iiwa.top_down_pose(*centres[link, :2], 0.06, yaw=0.0)
    world.move_to(above, seconds=0.8)
    world.move_tcp_along([iiwa.top_down_pose(*centres[link, :2], centres[link, 2])], speed=0.1)
    assert np.allclose(world.tcp_pose()[:3, 3], centres[link], atol=1e-4)
    assert world.grasp(0) == link
    with pytest.raises(SimulationError, match="already holds rope 0"):
        world.grasp(0)
    start = rope.poses()[0][link]
    lift = iiwa.top_down_pose(centres[link, 0] + 0.08, centres[link, 1] - 0.05, 0.08)
    world.move_tcp_along([iiwa.top_down_pose(*centres[link, :2], 0.08), lift], speed=0.1)
    moved = rope.poses()[0][link]
    assert np.linalg.norm(moved - start) > 0.09
    assert np.allclose(moved, lift[:3, 3], atol=0.005)  # the link came along with the TCP
    assert world.hand.grasp_error() < 0.005
    with pytest.raises(SimulationError, match="release it before park"):
        world.park()
    world.release()
    world.settle(2.0)
    assert rope.poses()[0][link][2] < 0.01  # dropped back onto the table
    world.park(seconds=0.5)
    assert np.allclose(world.q, PARK_Q)


def test_a_grasp_needs_the_link_under_the_tcp(world):
    with pytest.raises(SimulationError, match="mm from the TCP"):
        world.grasp(0, 3)
    with pytest.raises(SimulationError, match="no rope 4"):
        world.grasp(4)


def test_unreachable_motions_raise_robot_errors(world):
    with pytest.raises(UnreachableError):
        world.move_to(iiwa.top_down_pose(1.2, 0.5, 0.02))
    with pytest.raises(RobotError):
        world.move_joints(np.full(7, 3.0))


def test_an_explosion_is_reported_and_stops_the_step(world):
    rope = world.ropes[0]
    pb.resetBaseVelocity(rope.bodies[4], [0, 0, 40.0], [0, 0, 0], physicsClientId=world.client)
    kinds = {p.kind for p in world.problems()}
    assert "explosion" in kinds
    with pytest.raises(SimulationError, match=r"rope 0 link \d+ moves at .* m/s") as info:
        world.step(0.2)
    assert any(p.kind == "explosion" for p in info.value.problems)
    assert isinstance(info.value, RobotError)


def test_a_rope_in_the_table_is_reported(world):
    rope = world.ropes[0]
    for b in rope.bodies[3:6]:
        pos, orn = pb.getBasePositionAndOrientation(b, physicsClientId=world.client)
        pb.resetBasePositionAndOrientation(b, [pos[0], pos[1], -0.004], orn, physicsClientId=world.client)
    found = world.problems()
    assert any(p.kind == "penetration" and "in the table" in p.message for p in found)


def test_a_rope_over_the_edge_is_reported():
    with World(arm=False) as world:
        world.add_rope(_straight(y0=0.5, y1=1.0), RopeSpec(length=0.5))
        found = world.problems()
        assert [p.kind for p in found] == ["off_table"]
        assert "off the table" in found[0].message and "rope 0" in found[0].message
        with pytest.raises(SimulationError, match="off the table"):
            world.step(0.1)


def test_world_arguments_are_checked():
    with pytest.raises(ValueError, match="renderer"):
        World(renderer="vulkan")


def test_a_snapshot_brings_back_the_ropes_their_bends_the_arm_and_the_clock(world):
    world.settle(1.0)
    rope = world.ropes[0]
    before, rest, t = rope.points().copy(), rope.rest.copy(), world.time
    snap = world.snapshot()
    centres, _ = rope.poses()
    link = rope.n_links // 2
    world.move_to(iiwa.top_down_pose(*centres[link, :2], 0.06, yaw=0.0), seconds=0.8)
    world.move_tcp_along([iiwa.top_down_pose(*centres[link, :2], centres[link, 2])], speed=0.1)
    world.grasp(0)
    with pytest.raises(SimulationError, match="release it before taking a snapshot"):
        world.snapshot()
    world.move_tcp_along([iiwa.top_down_pose(centres[link, 0] + 0.1, centres[link, 1], 0.05)], speed=0.1)
    world.release()
    world.settle(1.0)
    rope.rest[:] = 0.05  # as if the pull had bent it for good (the rest turns live outside pybullet)
    assert np.abs(rope.points() - before).max() > 0.05
    world.restore(snap)
    assert np.allclose(rope.points(), before, atol=1e-9) and np.array_equal(rope.rest, rest)
    assert np.allclose(world.q, PARK_Q) and world.time == t and world.hand.grasped is None
    assert np.allclose(world.tcp_pose(), iiwa.forward(PARK_Q) @ world.tool.flange2tcp, atol=1e-6)
    world.settle(1.0)
    assert np.abs(rope.points() - before).max() < 0.002  # and it lies still there
    world.add_rope(_straight(x=0.6), RopeSpec(length=0.6))
    with pytest.raises(SimulationError, match="holds 1 rope"):
        world.restore(snap)
