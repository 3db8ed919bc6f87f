"""The NAO V6's 25 joints in the order of its LoLA interface (FACTS-NAO §2.2): the order of
every 25-element joint array that crosses the robot port. There is no RHipYawPitch entry: the
right hip's yaw-pitch joint shares the left one's motor."""

from __future__ import annotations

from types import MappingProxyType

LOLA_JOINTS: tuple[str, ...] = (
    "HeadYaw",
    "HeadPitch",
    "LShoulderPitch",
    "LShoulderRoll",
    "LElbowYaw",
    "LElbowRoll",
    "LWristYaw",
    "LHipYawPitch",
    "LHipRoll",
    "LHipPitch",
    "LKneePitch",
    "LAnklePitch",
    "LAnkleRoll",
    "RHipRoll",
    "RHipPitch",
    "RKneePitch",
    "RAnklePitch",
    "RAnkleRoll",
    "RShoulderPitch",
    "RShoulderRoll",
    "RElbowYaw",
    "RElbowRoll",
    "RWristYaw",
    "LHand",
    "RHand",
)
"""Joint names, LoLA order."""

LOLA_JOINT_INDEX: MappingProxyType[str, int] = MappingProxyType(
    {name: i for i, name in enumerate(LOLA_JOINTS)}
)
"""Name -> position in a LoLA joint array."""

NUM_LOLA_JOINTS = len(LOLA_JOINTS)
