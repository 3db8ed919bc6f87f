"""scripts/dive_from_walk.py's transitions: the dive's keyframes as the options change them."""

from __future__ import annotations

import math
from types import ModuleType

import pytest

from goalie.motion.joint_motion import load_joint_motions
from tests.scripts import load_script


@pytest.fixture(scope="module")
def dfw() -> ModuleType:
    return load_script("dive_from_walk")


def test_no_option_keeps_the_dive(dfw: ModuleType) -> None:
    m = load_joint_motions()["dive_left"]
    assert dfw.variant(m, None, 0.0, 0.0, ()) == m


def test_first_keyframe_sooner_shifts_the_rest(dfw: ModuleType) -> None:
    m = load_joint_motions()["dive_left"]
    v = dfw.variant(m, 0.16, 0.0, 0.0, ())
    times = [k.t_s for k in v.keyframes]
    old = [k.t_s for k in m.keyframes]
    assert times[0] == pytest.approx(0.16)
    assert times[1:] == pytest.approx([t - (old[0] - 0.16) for t in old[1:]])


@pytest.mark.parametrize(("name", "sign"), [("dive_left", -1.0), ("dive_right", 1.0)])
def test_roll_turns_both_ankles_mirrored(dfw: ModuleType, name: str, sign: float) -> None:
    m = load_joint_motions()[name]
    before = dict(m.keyframes[0].angles)
    after = dict(dfw.variant(m, None, 0.1, 0.0, ()).keyframes[0].angles)
    for j in ("LAnkleRoll", "RAnkleRoll"):
        assert after[j] - before[j] == pytest.approx(sign * 0.1)
    assert after["LKneePitch"] == before["LKneePitch"]


def test_feet_down_first_delays_the_dive(dfw: ModuleType) -> None:
    m = load_joint_motions()["dive_left"]
    legs = (("LKneePitch", 0.5), ("RKneePitch", 0.5))
    v = dfw.variant(m, None, 0.0, 0.05, legs)
    assert v.keyframes[0].t_s == pytest.approx(0.05)
    assert v.keyframes[0].angles == legs
    assert v.duration_s == pytest.approx(m.duration_s + 0.05)
    assert math.isclose(v.keyframes[1].t_s, m.keyframes[0].t_s + 0.05)
