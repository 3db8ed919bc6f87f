"""The joint-space layer's get-up logic (motion/joint_engine.py) on synthetic IMU readings: it
waits for a calm gyro, picks the side from the IMU, retries while not upright, at most 6 times,
and starts nothing else meanwhile."""

from __future__ import annotations

import numpy as np
import pytest

from goalie.geometry.frames import Pose2D
from goalie.geometry.nao_joints import LOLA_JOINT_INDEX
from goalie.geometry.nao_model import load_nao_model
from goalie.motion.joint_engine import BalanceParams, GetUpParams, JointController, balance
from goalie.motion.joint_motion import load_joint_motions, parse_joint_motion
from goalie.representations.motion import BodyCommand
from goalie.representations.sensor import ImuReading

DT = 0.01
G = 9.81
ON_BACK = ImuReading((0.0, 0.0, 0.0), (G, 0.0, 0.0), (0.0, -1.57))
ON_FRONT = ImuReading((0.0, 0.0, 0.0), (-G, 0.0, 0.0), (0.0, 1.57))
ON_LEFT_SIDE_FACING_UP = ImuReading((0.0, 0.0, 0.0), (2.0, G * 0.97, 0.0), (1.4, -0.2))
UPRIGHT = ImuReading((0.0, 0.0, 0.0), (0.0, 0.0, G), (0.0, 0.0))
SPINNING = ImuReading((0.5, 0.0, 0.0), (G, 0.0, 0.0), (0.0, -1.57))


def _controller() -> JointController:
    motions = dict(load_joint_motions())
    for name in ("get_up_front", "get_up_back"):
        motions[name] = parse_joint_motion(
            {
                "name": name,
                "side": "both",
                "falls": False,
                "keyframes": [{"t_s": 0.5, "deg": {"LKneePitch": 40.0}}],
            },
            "test",
        )
    return JointController(load_nao_model(), motions, get_up=GetUpParams(calm_s=0.2))


def _cmd(motion: str) -> BodyCommand:
    return BodyCommand(Pose2D(0.0, 0.0, 0.0), (0.0, 0.0, 0.3), 0.0, 0.0, (), motion)


def _run(ctl: JointController, motion: str, imu: ImuReading, seconds: float) -> list[str]:
    """Tick `seconds`; the motion playing at every tick."""
    played = []
    q = np.zeros(25)
    for _ in range(round(seconds / DT)):
        ctl.tick(_cmd(motion), DT, q, imu, None)
        played.append(ctl.playing)
    return played


def _lie(ctl: JointController, imu: ImuReading) -> None:
    # after a dive: the low-passed accelerometer settles on the lying side
    _run(ctl, "dive_left", imu, 2.0)
    assert ctl.down


def test_waits_for_a_calm_gyro_then_gets_up_from_the_back() -> None:
    ctl = _controller()
    _lie(ctl, ON_BACK)
    # the gyro is not calm: it lies, holding the end of the dive (its low stiffness)
    assert _run(ctl, "get_up", SPINNING, 1.0)[-1] == "dive_left"
    assert ctl.get_up_tries == 0
    played = _run(ctl, "get_up", ON_BACK, 0.4)
    assert "get_up_back" in played and "get_up_front" not in played
    first = played.index("get_up_back")
    assert 0.18 <= first * DT <= 0.25  # after calm_s of a calm gyro
    assert ctl.get_up_tries == 1


def test_gets_up_from_the_front_and_from_a_side_by_gravity() -> None:
    ctl = _controller()
    _lie(ctl, ON_FRONT)
    assert "get_up_front" in _run(ctl, "get_up", ON_FRONT, 0.4)
    ctl = _controller()
    _lie(ctl, ON_LEFT_SIDE_FACING_UP)
    assert ctl.state == "fallen_side"
    assert "get_up_back" in _run(ctl, "get_up", ON_LEFT_SIDE_FACING_UP, 0.4)


def test_retries_while_not_up_at_most_six_times_and_nothing_else_starts() -> None:
    ctl = _controller()
    _lie(ctl, ON_BACK)
    played = _run(ctl, "get_up", ON_BACK, 3.0)
    assert ctl.get_up_tries >= 3  # 0.5 s motion + 0.2 s calm per try
    # the keeper asks for a dive meanwhile: the body is on the ground, nothing starts
    assert "dive_right" not in _run(ctl, "dive_right", ON_BACK, 0.3)
    played = _run(ctl, "get_up", ON_BACK, 10.0)
    assert ctl.get_up_tries == 6
    assert not ctl.getting_up and ctl.down  # given up: it lies
    assert played[-1] == ""
    assert ctl.protections == 0  # no fall protection from the ground


def test_done_once_upright_and_then_walks() -> None:
    ctl = _controller()
    _lie(ctl, ON_BACK)
    _run(ctl, "get_up", ON_BACK, 0.4)  # the get-up has started
    # it ends upright (a jump of the IMU: its filter takes a while, so maybe one more try)
    _run(ctl, "get_up", UPRIGHT, 2.0)
    assert not ctl.getting_up and not ctl.down
    assert ctl.get_up_tries <= 2
    assert "dive_right" in _run(ctl, "dive_right", UPRIGHT, 0.2)  # motions start again


def test_a_body_down_that_is_asked_to_stand_gets_up_after_its_motion() -> None:
    ctl = _controller()
    _run(ctl, "stand", UPRIGHT, 0.5)
    _run(ctl, "dive_left", ON_BACK, 0.3)  # still diving: a stand request waits for its end
    assert ctl.playing == "dive_left" and not ctl.getting_up
    _run(ctl, "stand", ON_BACK, 0.3)
    assert ctl.playing == "dive_left" and not ctl.getting_up
    played = _run(ctl, "stand", ON_BACK, 1.5)
    assert ctl.getting_up and "get_up_back" in played


def test_balance_pushes_back_against_the_torso_tipping_and_not_when_lying() -> None:
    q = np.zeros(25)
    fwd = ImuReading((0.0, 0.2, 0.0), (-1.0, 0.0, G), (0.0, 0.1))  # tipping forward
    out = balance(q, fwd)
    a, h = LOLA_JOINT_INDEX["LAnklePitch"], LOLA_JOINT_INDEX["RHipPitch"]
    p = BalanceParams()
    assert out[a] == pytest.approx(p.ankle_per_rad * 0.1 + p.ankle_per_radps * 0.2)  # toes down
    assert out[h] == pytest.approx(p.hip_per_rad * 0.1)
    assert out[LOLA_JOINT_INDEX["LKneePitch"]] == 0.0  # only ankles and hips
    back = ImuReading((0.0, -3.0, 0.0), (1.0, 0.0, G), (0.0, -0.4))
    assert balance(q, back)[a] == pytest.approx(-p.max_rad)  # clipped
    assert np.array_equal(balance(q, ON_BACK), q)  # lying: nothing


def test_after_a_plant_the_body_uses_its_own_get_up() -> None:
    ctl = _controller()
    ctl.motions["get_up_plant"] = ctl.motions["get_up_back"]
    _run(ctl, "stand", UPRIGHT, 0.5)
    _run(ctl, "plant", UPRIGHT, 2.0)  # the genuflect: low, the torso upright
    assert ctl.down
    played = _run(ctl, "get_up", UPRIGHT, 0.6)
    assert "get_up_plant" in played and "get_up_back" not in played
    assert ctl.get_up_tries == 1
    _run(ctl, "get_up", UPRIGHT, 1.0)
    assert not ctl.getting_up and not ctl.down
