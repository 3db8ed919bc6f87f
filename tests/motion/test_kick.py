"""The kick on the dynamic body: asked of a walking body it waits until the walk stands with its
feet side by side (then plays even if the command moved on); from the striker's approach it
sends the ball off at a NAO kick's speed towards the aim and the body stays on its feet."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from goalie.bench.motions import MotionWorld, draw_disturbance, kick_from_approach
from goalie.config import Settings
from goalie.geometry.frames import Pose2D
from goalie.motion.joint_engine import JointController
from goalie.representations.motion import BodyCommand
from goalie.sim.nao_body import SensorNoise


@pytest.fixture(scope="module")
def world() -> MotionWorld:
    return MotionWorld(Settings())


def _cmd(motion: str, vx: float = 0.0, dt: float = 0.0) -> BodyCommand:
    return BodyCommand(Pose2D(vx * dt, 0.0, 0.0), (0.0, 0.0, 0.3), 0.0, 0.0, (), motion)


def test_a_kick_asked_mid_step_starts_when_the_walk_stands(world: MotionWorld) -> None:
    rng = np.random.default_rng(7)
    noise = SensorNoise()
    world.reset(draw_disturbance(rng))
    ctl = JointController(world.nao)
    body = world.body
    tick = world.dt * world.steps_per_tick
    lf, rf = world.m.body("LFoot").id, world.m.body("RFoot").id

    def step(cmd: BodyCommand) -> None:
        q, s = ctl.tick(
            cmd, tick, body.joint_positions(rng, noise), body.imu(rng, noise), body.fsr(rng, noise)
        )
        body.command(q, s, tick)
        mujoco.mj_step(world.m, world.d, world.steps_per_tick)

    for _ in range(round(1.1 / tick)):  # walking forward, mid-step at the request
        step(_cmd("walk", 0.15, tick))
    assert ctl.walk.active and ctl.walk.phase > 0.0
    step(_cmd("kick"))
    assert ctl.pending == "kick" and ctl.playing == ""  # the walk finishes its steps first
    waited = 0
    while ctl.playing != "kick":
        step(_cmd("stand"))  # the command moved on: the kick still comes
        waited += 1
        assert waited * tick < 2.0
    assert not ctl.walk.active
    # it starts with the feet side by side (the kick's ball offset is from their midpoint)
    _, _, yaw = world.robot_frame()
    d = world.d.xpos[lf] - world.d.xpos[rf]
    along = math.cos(yaw) * d[0] + math.sin(yaw) * d[1]
    assert abs(along) < 0.02
    assert waited * tick > 0.1


def test_a_dive_asked_while_walking_starts_at_once(world: MotionWorld) -> None:
    ctl = JointController(world.nao)
    q = ctl.stand.copy()
    for _ in range(60):
        ctl.tick(_cmd("walk", 0.15, 1 / 150), 1 / 150, q, None, None)
    assert ctl.walk.active
    ctl.tick(_cmd("kick"), 1 / 150, q, None, None)
    assert ctl.pending == "kick"
    ctl.tick(_cmd("dive_left"), 1 / 150, q, None, None)  # another motion: no kick after it
    assert ctl.playing == "dive_left" and ctl.pending == ""


def test_kick_from_the_approach_is_a_nao_kick(world: MotionWorld) -> None:
    """Report-style seeds (0...): the ball leaves at 1.0-2.0 m/s (B-Human's kicks 0.49-1.8 m/s,
    FACTS §3), within 12 deg of the aim, the body on its feet."""
    rng = np.random.default_rng([0, 15])
    runs = [kick_from_approach(world, rng) for _ in range(3)]
    for r in runs:
        assert r.aligned and not r.fell
        assert 1.0 <= r.ball_speed_mps <= 2.0
        assert abs(math.degrees(r.direction_error_rad)) < 12.0
        # the walk stopped with the ball in front of the right foot
        assert abs(r.ball_at_kick_m[0] - 0.17) < 0.05 and abs(r.ball_at_kick_m[1] + 0.05) < 0.04
    assert len({round(r.ball_speed_mps, 6) for r in runs}) == 3  # seeded disturbances differ
    again = kick_from_approach(world, np.random.default_rng([0, 15]))
    assert again == runs[0]  # seeded: the same run again
