"""The simulator's kinematic keeper (14 joints, a torso on a weld) seen through LoLA's 25 joints.

Until the dynamic 25-joint body lands (issue 15) the keeper's motion engine drives the puppet's
joints by name (`goalie.geometry.kinematics.KEEPER_JOINTS`). Each maps to one LoLA joint; the
puppet's shoulder pitch is 0 with the arm hanging down, the NAO's 0 with it pointing forward, so
that joint carries an offset of +pi/2. The other eleven LoLA joints have no puppet joint: the
motion thread sends `UNMAPPED_DEFAULTS` for them and the simulated NAO reports back what it was
last told."""

from __future__ import annotations

import math
from types import MappingProxyType

from goalie.geometry.nao_joints import LOLA_JOINT_INDEX, LOLA_JOINTS, NUM_LOLA_JOINTS

PUPPET_TO_LOLA: MappingProxyType[str, str] = MappingProxyType(
    {
        "head_yaw": "HeadYaw",
        "head_pitch": "HeadPitch",
        "l_shoulder_pitch": "LShoulderPitch",
        "l_shoulder_roll": "LShoulderRoll",
        "r_shoulder_pitch": "RShoulderPitch",
        "r_shoulder_roll": "RShoulderRoll",
        "l_hip_roll": "LHipRoll",
        "l_hip_pitch": "LHipPitch",
        "l_knee": "LKneePitch",
        "l_ankle_pitch": "LAnklePitch",
        "r_hip_roll": "RHipRoll",
        "r_hip_pitch": "RHipPitch",
        "r_knee": "RKneePitch",
        "r_ankle_pitch": "RAnklePitch",
    }
)
"""Puppet joint name -> LoLA joint name."""

OFFSET_RAD: MappingProxyType[str, float] = MappingProxyType(
    {"l_shoulder_pitch": math.pi / 2, "r_shoulder_pitch": math.pi / 2}
)
"""LoLA angle = puppet angle + offset, rad."""

UNMAPPED_DEFAULTS: MappingProxyType[str, float] = MappingProxyType(
    {
        "LElbowYaw": -1.4,
        "LElbowRoll": -0.5,
        "LWristYaw": 0.0,
        "LHipYawPitch": 0.0,
        "LAnkleRoll": 0.0,
        "RAnkleRoll": 0.0,
        "RElbowYaw": 1.4,
        "RElbowRoll": 0.5,
        "RWristYaw": 0.0,
        "LHand": 0.0,
        "RHand": 0.0,
    }
)
"""Standing values (rad; hands 0..1) of the LoLA joints the puppet does not have."""

_IDX = tuple((p, LOLA_JOINT_INDEX[n], OFFSET_RAD.get(p, 0.0)) for p, n in PUPPET_TO_LOLA.items())
assert set(PUPPET_TO_LOLA.values()) | set(UNMAPPED_DEFAULTS) == set(LOLA_JOINTS)


def default_positions() -> list[float]:
    out = [0.0] * NUM_LOLA_JOINTS
    for n, v in UNMAPPED_DEFAULTS.items():
        out[LOLA_JOINT_INDEX[n]] = v
    return out


def to_lola(joints: tuple[tuple[str, float], ...], base: list[float]) -> list[float]:
    """Puppet joint targets by name -> a 25-element LoLA array (joints not named keep `base`)."""
    out = list(base)
    for name, v in joints:
        lola = PUPPET_TO_LOLA.get(name)
        if lola is not None:
            out[LOLA_JOINT_INDEX[lola]] = v + OFFSET_RAD.get(name, 0.0)
    return out


def from_lola(position: tuple[float, ...] | list[float]) -> tuple[tuple[str, float], ...]:
    """A 25-element LoLA array -> puppet joint angles by name."""
    return tuple((p, position[i] - off) for p, i, off in _IDX)
