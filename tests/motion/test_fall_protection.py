"""Fall protection on the dynamic body: a fall the IMU detects outside a motion that falls starts
`fall_protect` (arms in, stiffness low) before the torso reaches the ground; a dive never
triggers it, and standing still never does."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from goalie.bench.motions import Disturbance, MotionWorld
from goalie.config import Settings
from goalie.geometry.frames import Pose2D
from goalie.geometry.nao_joints import LOLA_JOINT_INDEX
from goalie.motion.joint_engine import JointController
from goalie.representations.motion import BodyCommand
from goalie.sim.nao_body import SensorNoise

NOISE = SensorNoise()
PROTECTING: list[tuple[np.ndarray, np.ndarray]] = []
"""The (targets, stiffness) commanded while fall protection played, in the last `_run`."""


@pytest.fixture(scope="module")
def world() -> MotionWorld:
    return MotionWorld(Settings())


def _cmd(motion: str) -> BodyCommand:
    return BodyCommand(Pose2D(0.0, 0.0, 0.0), (0.0, 0.0, 0.3), 0.0, 0.0, (), motion)


def _run(
    world: MotionWorld, motion: str, push_mps: tuple[float, float], seconds: float, seed: int
) -> tuple[JointController, float, float]:
    """Stand, push the torso, run the controller on the body's sensors (with noise) for
    `seconds`; returns the controller, the torso's z-up when protection started (nan if it
    did not) and at the end."""
    world.reset(Disturbance((0.0, 0.0), np.zeros(25), 1.0))
    ctl = JointController(world.nao)
    body = world.body
    rng = np.random.default_rng(seed)
    tick = world.dt * world.steps_per_tick
    v = body.root_vadr
    world.d.qvel[v] += push_mps[0]
    world.d.qvel[v + 1] += push_mps[1]
    up_at = float("nan")
    PROTECTING.clear()
    for _ in range(round(seconds / tick)):
        q, s = ctl.tick(
            _cmd(motion),
            tick,
            body.joint_positions(rng, NOISE),
            body.imu(rng, NOISE),
            body.fsr(rng, NOISE),
        )
        if ctl.protections and up_at != up_at:
            up_at = world.torso_up_height()[0]
        if ctl.playing == "fall_protect":
            PROTECTING.append((q.copy(), s.copy()))
        body.command(q, s, tick)
        mujoco.mj_step(world.m, world.d, world.steps_per_tick)
    return ctl, up_at, world.torso_up_height()[0]


@pytest.mark.parametrize("push", [(-1.2, 0.0), (1.2, 0.0), (0.0, 1.0)])
def test_a_push_over_starts_fall_protection_before_the_ground(
    world: MotionWorld, push: tuple[float, float]
) -> None:
    ctl, up_at, up_end = _run(world, "stand", push, 2.0, 1)
    assert up_end < 0.5  # the push did knock it over
    assert ctl.protections == 1
    # (then, asked to stand, it lies until the gyro is calm and starts a get-up)
    assert ctl.playing.startswith("get_up_") or (ctl.playing in ("fall_protect", "") and ctl.down)
    # started while the torso was still well off the floor (z-up 1 upright, 0 lying)
    assert up_at > 0.6
    # and it commanded the protective pose: arms in front (shoulder pitch), stiffness low
    assert len(PROTECTING) * world.dt * world.steps_per_tick > 0.3  # for over 0.3 s
    q, s = PROTECTING[-1]
    assert q[LOLA_JOINT_INDEX["LShoulderPitch"]] == pytest.approx(np.radians(60.0))
    assert max(s) <= 0.3


def test_no_protection_standing_or_in_a_dive(world: MotionWorld) -> None:
    ctl, _, up_end = _run(world, "stand", (0.0, 0.0), 2.0, 2)
    assert up_end > 0.95 and ctl.protections == 0
    ctl, _, up_end = _run(world, "dive_left", (0.0, 0.0), 1.5, 3)
    assert up_end < 0.5  # it dived
    assert ctl.protections == 0 and ctl.playing == "dive_left"
