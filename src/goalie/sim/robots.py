"""The other robots on the field (not the keeper): a NAO-shaped model of capsules, boxes and
spheres (FACTS-NAO §1.6 contact geometry, §7 appearance: grey shell, dark secondary skin, a
jersey), driven kinematically through mocap bodies.

A robot is seven rigid parts (torso with head and arms, two thighs, two shins, two feet); its
pose each instant comes from `robot_parts` (pure maths: a base pose, a gait or kick phase, or
lying fallen). The shooter walks up to the ball and swings its leg so that the toe reaches the
ball at the kick (`shooter_state`); field robots stand, walk on a straight line or lie fallen."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

Activity = Literal["stand", "walk", "fallen", "shooter"]

# Link lengths, metres (FACTS.md §2, B-Human robotDimensions).
THIGH_M = 0.100
TIBIA_M = 0.1029
FOOT_HEIGHT_M = 0.04519
HIP_Y_M = 0.050
HIP_Z_M = 0.085
NECK_Z_M = 0.1265
SHOULDER_Y_M = 0.098
SHOULDER_Z_M = 0.100
TOE_X_M = 0.095
"""Front of the foot box ahead of the ankle (box 150 mm long centred 20 mm ahead)."""
BODY_RADIUS_M = 0.15
"""Footprint radius used to keep robots apart and out of the goals."""

STAND_THIGH_RAD = 0.30
"""Thigh pitched forward (knee ahead of the hip) when standing, rad."""
STAND_SHIN_RAD = -0.30
KICK_CONTACT_THIGH_RAD = 0.55
KICK_CONTACT_SHIN_RAD = 0.20
KICK_SWING_S = 0.35
"""Backswing plus forward swing of the kick, seconds; the toe meets the ball at its end."""
WALK_SPEED_M_S = 0.20
STEP_FREQ_HZ = 2.0

PART_NAMES = ("torso", "l_thigh", "r_thigh", "l_shin", "r_shin", "l_foot", "r_foot")


@dataclass(frozen=True)
class RobotState:
    """A robot's pose at one instant."""

    x: float
    """Base (between the feet, on the ground), field frame, metres."""
    y: float
    theta: float
    """Heading, rad."""
    activity: Activity
    phase: float = 0.0
    """Walk: gait phase, rad; shooter: kick progress 0..1 (1 = toe at the ball), < 0 walking."""


def _leg_angles(activity: Activity, phase: float, left: bool) -> tuple[float, float, float]:
    """(thigh, shin, foot-lift metres) of one leg; thigh/shin pitch forward positive, rad."""
    a, b = STAND_THIGH_RAD, STAND_SHIN_RAD
    if activity == "walk" or (activity == "shooter" and phase < 0):
        g = phase if activity == "walk" else -phase * 2 * math.pi * STEP_FREQ_HZ
        s = math.sin(g + (0.0 if left else math.pi))
        return a + 0.25 * s, b + 0.25 * s, 0.02 * max(0.0, s)
    if activity == "shooter" and not left:  # the right leg kicks
        p = min(max(phase, 0.0), 1.2)
        if p < 0.45:  # backswing
            w = p / 0.45
            return a - 0.6 * w, b - 0.5 * w, 0.03 * w
        if p <= 1.0:  # forward swing to the contact posture
            w = (p - 0.45) / 0.55
            return (
                a - 0.6 + (KICK_CONTACT_THIGH_RAD - a + 0.6) * w,
                b - 0.5 + (KICK_CONTACT_SHIN_RAD - b + 0.5) * w,
                0.03,
            )
        w = (p - 1.0) / 0.2  # follow-through and back
        return (
            KICK_CONTACT_THIGH_RAD * (1 - w) + a * w,
            KICK_CONTACT_SHIN_RAD * (1 - w) + b * w,
            0.0,
        )
    return a, b, 0.0


def hip_height(thigh_rad: float = STAND_THIGH_RAD, shin_rad: float = STAND_SHIN_RAD) -> float:
    """Height of the hip joints above the ground with the support leg at these angles, m."""
    return THIGH_M * math.cos(thigh_rad) + TIBIA_M * math.cos(shin_rad) + FOOT_HEIGHT_M


def kick_toe_reach_m() -> float:
    """How far ahead of the base the kicking toe is at contact (its x in the robot frame), m."""
    return (
        THIGH_M * math.sin(KICK_CONTACT_THIGH_RAD)
        + TIBIA_M * math.sin(KICK_CONTACT_SHIN_RAD)
        + TOE_X_M
    )


def robot_parts(state: RobotState) -> list[tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """World position and quaternion (w, x, y, z) of each part in `PART_NAMES` order.

    Part frames: the torso frame sits `HIP_Z_M` above the hip centre; a thigh or shin frame is
    at its upper joint with the link along its -z; a foot frame is at the ankle. Every part is
    pitched about its y axis only, so a part is a point and a pitch in the robot's sagittal
    frame, turned by the heading: float arithmetic, no matrices (the scene places moving robots
    every motion tick)."""
    hz = hip_height()
    lean = 0.08 if state.activity == "shooter" and 0 <= state.phase <= 1.2 else 0.0
    # (x, y, z, pitch) in the robot's frame.
    local = [(0.0, 0.0, hz + HIP_Z_M, lean)]
    legs = []
    for sgn, left in ((1.0, True), (-1.0, False)):
        t, sh, lift = _leg_angles(state.activity, state.phase, left)
        kx, kz = THIGH_M * math.sin(t), hz - THIGH_M * math.cos(t)
        # Lift the swing foot by raising the whole chain's end (a visual approximation).
        ax, az = kx + TIBIA_M * math.sin(sh), kz - TIBIA_M * math.cos(sh) + lift
        legs.append(
            (
                (0.0, sgn * HIP_Y_M, hz, -t),
                (kx, sgn * HIP_Y_M, kz, -sh),
                (ax, sgn * HIP_Y_M, az, 0.0),
            )
        )
    for part in range(3):  # thighs, shins, feet; left then right
        local += [legs[0][part], legs[1][part]]
    if state.activity == "fallen":
        # Lying on its back: the standing skeleton pitched by -90 deg about the base, lifted
        # so the torso's back rests on the carpet.
        local = [(-z, y, x + 0.06, pitch - math.pi / 2) for x, y, z, pitch in local]
    c, s = math.cos(state.theta), math.sin(state.theta)
    cz, sz = math.cos(state.theta / 2), math.sin(state.theta / 2)
    out = []
    for x, y, z, pitch in local:
        cy, sy = math.cos(pitch / 2), math.sin(pitch / 2)
        out.append(
            (
                np.array([state.x + c * x - s * y, state.y + s * x + c * y, z]),
                np.array([cz * cy, -sz * sy, cz * sy, sz * cy]),  # q_z(theta) * q_y(pitch)
            )
        )
    return out


def _f(v: float) -> str:
    return f"{v:.6g}"


def robot_mjcf(prefix: str, jersey_rgba: str, collide: bool, kicker_legs_collide: bool) -> str:
    """The seven mocap bodies of one robot (hidden far below the field until placed).

    `collide`: the parts collide with the ball (as the keeper's do: contype 0, conaffinity 1);
    the shooter's legs do not (its kick is given to the ball, its foot must not hit it twice)."""

    def c(on: bool) -> str:
        return 'contype="0" conaffinity="1"' if on else 'contype="0" conaffinity="0"'

    body = c(collide)
    legs = c(collide and kicker_legs_collide)
    hide = "0 0 -5"
    sy, sz = SHOULDER_Y_M, SHOULDER_Z_M
    hz = NECK_Z_M
    no = 'contype="0" conaffinity="0"'
    # (name, shape and placement, material or rgba, collision) of the torso body's geoms.
    shell, dark = 'material="nao_shell"', 'material="nao_dark"'
    arm = 'type="capsule" size="0.026" fromto'
    l_arm = f'{arm}="0 {_f(sy)} {_f(sz)} 0.03 {_f(sy + 0.01)} {_f(sz - 0.2)}"'
    r_arm = f'{arm}="0 {_f(-sy)} {_f(sz)} 0.03 {_f(-sy - 0.01)} {_f(sz - 0.2)}"'
    # (name, shape and placement, material or rgba, collision) of the torso body's geoms.
    torso_geoms = [
        ("chest", 'type="box" size="0.05 0.06 0.095" pos="0 0 0.02"', dark, body),
        ("jersey", 'type="box" size="0.054 0.062 0.06" pos="0 0 0"', f'rgba="{jersey_rgba}"', body),
        ("head", f'type="sphere" size="0.062" pos="0 0 {_f(hz + 0.055)}"', shell, body),
        ("face", f'type="box" size="0.01 0.045 0.018" pos="0.055 0 {_f(hz + 0.06)}"', dark, no),
        (
            "hips",
            f'type="box" size="0.045 0.075 0.03" pos="0 0 {_f(-HIP_Z_M + 0.01)}"',
            shell,
            body,
        ),
        ("l_arm", l_arm, shell, body),
        ("r_arm", r_arm, shell, body),
        ("l_shoulder", f'type="sphere" size="0.035" pos="0 {_f(sy)} {_f(sz)}"', shell, no),
        ("r_shoulder", f'type="sphere" size="0.035" pos="0 {_f(-sy)} {_f(sz)}"', shell, no),
    ]
    geoms = "".join(
        f'\n      <geom name="{prefix}{n}" {shape} {mat} {col}/>'
        for n, shape, mat, col in torso_geoms
    )
    parts = [f'\n    <body name="{prefix}torso" mocap="true" pos="{hide}">{geoms}\n    </body>']
    limbs = [
        ("thigh", f'type="capsule" size="0.036" fromto="0 0 0 0 0 {_f(-THIGH_M)}"'),
        ("shin", f'type="capsule" size="0.033" fromto="0 0 0 0 0 {_f(-TIBIA_M)}"'),
        ("foot", f'type="box" size="0.075 0.0375 0.015" pos="0.02 0 {_f(-FOOT_HEIGHT_M + 0.015)}"'),
    ]
    for limb, shape in limbs:
        for side in ("l", "r"):
            parts.append(
                f'\n    <body name="{prefix}{side}_{limb}" mocap="true" pos="{hide}">'
                f'\n      <geom {shape} material="nao_shell" {legs}/>\n    </body>'
            )
    return "".join(parts)


def shooter_start(
    ball_x: float, ball_y: float, dir_x: float, dir_y: float, rest_s: float
) -> tuple[float, float, float]:
    """Where the shooter starts (base x, y, heading) so that walking straight at the ball for
    `rest_s - KICK_SWING_S` seconds brings its kicking (right) toe to the ball at the kick."""
    x, y, th = shooter_stance(ball_x, ball_y, dir_x, dir_y)
    walk = max(0.0, rest_s - KICK_SWING_S) * WALK_SPEED_M_S
    return x - dir_x * walk, y - dir_y * walk, th


def shooter_stance(
    ball_x: float, ball_y: float, dir_x: float, dir_y: float, ball_radius_m: float = 0.05
) -> tuple[float, float, float]:
    """The base pose from which the right toe at contact touches the ball's back."""
    reach = kick_toe_reach_m() + ball_radius_m
    # The right foot is HIP_Y_M to the right of the base: shift the base left of the ball line.
    lx, ly = -dir_y, dir_x
    return (
        ball_x - dir_x * reach + lx * HIP_Y_M,
        ball_y - dir_y * reach + ly * HIP_Y_M,
        math.atan2(dir_y, dir_x),
    )


def shooter_state(
    t: float, kick_t: float, ball_x: float, ball_y: float, dir_x: float, dir_y: float
) -> RobotState:
    """The shooter at time `t` of an episode whose kick is at `kick_t`: walking in, then the
    swing (phase 0..1 over the last `KICK_SWING_S`), then the follow-through, then standing."""
    sx, sy, th = shooter_stance(ball_x, ball_y, dir_x, dir_y)
    swing_start = kick_t - KICK_SWING_S
    if t < swing_start:
        back = (swing_start - t) * WALK_SPEED_M_S
        return RobotState(sx - dir_x * back, sy - dir_y * back, th, "shooter", -(swing_start - t))
    phase = (t - swing_start) / KICK_SWING_S
    if phase > 1.2:
        return RobotState(sx, sy, th, "stand")
    return RobotState(sx, sy, th, "shooter", phase)


WALK_LEG_M = 0.8
"""A walker goes back and forth over this distance from its start."""


def field_robot_state(base: RobotState, t: float) -> RobotState:
    """A field robot at time `t`: standing and fallen ones stay; walkers walk at
    `WALK_SPEED_M_S` from their start `base` along its heading for `WALK_LEG_M`, turn round
    and walk back, and so on."""
    if base.activity != "walk":
        return base
    s = (WALK_SPEED_M_S * t) % (2 * WALK_LEG_M)
    back = s > WALK_LEG_M
    d = 2 * WALK_LEG_M - s if back else s
    return RobotState(
        base.x + d * math.cos(base.theta),
        base.y + d * math.sin(base.theta),
        base.theta + (math.pi if back else 0.0),
        "walk",
        2 * math.pi * STEP_FREQ_HZ * t,
    )
