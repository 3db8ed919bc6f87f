"""The walk on the dynamic body: it moves as requested and stays up; the leg IK is exact."""

from __future__ import annotations

import math

import numpy as np
import pytest

from goalie.bench.motions import MotionWorld, walk_once
from goalie.config import Settings
from goalie.motion.walk import THIGH_M, TIBIA_M, leg_ik


def test_leg_ik_reaches_the_target_with_a_flat_foot() -> None:
    for x, y, z in ((0.0, 0.0, -0.18), (0.03, 0.02, -0.17), (-0.02, -0.03, -0.19)):
        roll, hp, knee, ap, ar = leg_ik(x, y, z)
        # forward kinematics in the rolled leg plane
        kx = -THIGH_M * math.sin(hp)
        kz = -THIGH_M * math.cos(hp)
        ax = kx - TIBIA_M * math.sin(hp + knee)
        az = kz - TIBIA_M * math.cos(hp + knee)
        assert ax == pytest.approx(x, abs=1e-6)
        assert az * math.cos(roll) == pytest.approx(z, abs=1e-6)
        assert -az * math.sin(roll) == pytest.approx(y, abs=1e-6)
        assert hp + knee + ap == pytest.approx(0.0, abs=1e-9)
        assert ar == -roll
    # the stand's legs: B-Human's -20/48/-28 deg at 0.23 m from hip to sole
    _, hp, knee, ap, _ = leg_ik(0.0137, 0.0, -(0.2299 - 0.04519))
    assert math.degrees(knee) == pytest.approx(48.0, abs=1.0)


@pytest.mark.slow
def test_walks_forward_sideways_and_turns(settings: Settings) -> None:
    w = MotionWorld(settings)
    rng = np.random.default_rng(0)
    fwd = walk_once(w, (0.18, 0.0, 0.0), 3.0, rng, push_mps=0.0)
    assert fwd.falls == 0 and fwd.vx > 0.12 and abs(fwd.vy) < 0.05
    side = walk_once(w, (0.0, -0.12, 0.0), 3.0, rng, push_mps=0.0)
    assert side.falls == 0 and side.vy < -0.07
    turn = walk_once(w, (0.0, 0.0, 0.6), 3.0, rng, push_mps=0.0)
    assert turn.falls == 0 and turn.vtheta > 0.35


def test_walk_request_clipped_combined_and_nan_stops() -> None:
    from goalie.geometry.nao_model import load_nao_model
    from goalie.motion.walk import Walk, WalkParams

    p = WalkParams()
    w = Walk(load_nao_model(), p)
    w.request(10.0, 0.0, 0.0)
    assert w.target == (p.max_forward_mps, 0.0, 0.0)
    w.request(p.max_forward_mps, p.max_sideways_mps, 0.0)  # both at their limit: scaled in
    vx, vy, _ = w.target
    assert (vx / p.max_forward_mps) ** 2 + (vy / p.max_sideways_mps) ** 2 == pytest.approx(1.0)
    w.request(math.nan, 0.1, 0.0)
    assert w.target == (0.0, 0.0, 0.0)


def test_walk_speed_keeps_the_direction_of_a_request_beyond_the_top_speeds() -> None:
    """A keeper far from its spot asks for metres per second: the walk goes the way it asked,
    not bent to the side (clipped each alone, 0.2 m sideways per metre ahead became 0.66 and
    the keeper walked along the goal line into the post, game-defence seed 1)."""
    from goalie.motion.walk import WalkParams, walk_speed

    p = WalkParams()
    for vx, vy in ((6.66, 1.30), (-3.0, 0.5), (0.4, -2.0), (1.0, 1.0)):
        gx, gy, gt = walk_speed(p, vx, vy, 0.39)
        assert math.atan2(gy, gx) == pytest.approx(math.atan2(vy, vx), abs=1e-9)
        r = (gx / p.max_forward_mps) ** 2 + (gy / p.max_sideways_mps) ** 2
        assert r + (gt / p.max_turn_radps) ** 2 <= 1.0 + 1e-9
        assert gx >= -0.6 * p.max_forward_mps - 1e-9 and abs(gy) <= p.max_sideways_mps + 1e-9
        assert gt > 0.0  # the turn still turns
    # each alone reaches its own top speed; backwards 0.6 of forward; within: as asked
    assert walk_speed(p, 0.0, 5.0, 0.0) == pytest.approx((0.0, p.max_sideways_mps, 0.0))
    assert walk_speed(p, 0.0, 0.0, -9.0) == pytest.approx((0.0, 0.0, -p.max_turn_radps))
    assert walk_speed(p, -1.0, 0.0, 0.0) == pytest.approx((-0.6 * p.max_forward_mps, 0.0, 0.0))
    assert walk_speed(p, 0.05, 0.02, 0.1) == pytest.approx((0.05, 0.02, 0.1))
