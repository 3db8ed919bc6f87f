"""The keeper's own body from its sensors only (FACTS-NAO §4): torso tilt from the IMU, fallen /
upright from the IMU, and the camera pose from forward kinematics of the measured joints plus
the estimated tilt. Reads `SensorFrame.imu` and `.joint_positions_rad`; never the simulator.

Frames: torso (x forward, y left, z up); the robot frame has its origin on the ground under the
midpoint of the two ankles, z up, x along the torso's heading."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from goalie.geometry.kinematics import BODY_FROM_OPTICAL, CameraMount
from goalie.geometry.nao_joints import LOLA_JOINTS
from goalie.geometry.nao_model import NaoModel, forward_kinematics
from goalie.geometry.transforms import Transform3, rot_x, rot_y
from goalie.representations.sensor import ImuReading

GRAVITY_MPS2 = 9.81


@dataclass(frozen=True)
class TiltParams:
    """Complementary filter of the torso's roll and pitch."""

    gyro_weight: float = 0.98
    """Share of the gyro-integrated angle per step (the accelerometer corrects the rest)."""
    fallen_accel_mps2: float = 7.0
    """Fallen when gravity lies within this of the torso's x or y axis (HULKs: 7.0 m/s^2)."""
    falling_pitch_rad: tuple[float, float] = (-0.45, 0.6)
    """Falling when the pitch leaves this range (HULKs, with catching steps)."""
    falling_roll_rad: float = 0.5
    """Falling when |roll| exceeds this."""
    upright_rad: float = 0.35
    """Upright when roll and pitch are both within this."""
    accel_lowpass: float = 0.05
    """Low-pass factor of the accelerometer per update for the fallen test (HULKs 0.05)."""
    fallen_tilt_rad: float = 0.9
    """Fallen also needs the estimated roll or pitch past this."""


def tilt_from_accel(accel_mps2: tuple[float, float, float]) -> tuple[float, float]:
    """Roll and pitch (rad) of the torso from the specific force at rest (+g up)."""
    ax, ay, az = accel_mps2
    return math.atan2(ay, az), math.atan2(-ax, math.hypot(ay, az))


class TiltEstimator:
    """Roll/pitch of the torso: gyro integrated, corrected towards the accelerometer's tilt
    (only where the accelerometer reads about 1 g, i.e. the torso is not accelerating)."""

    def __init__(self, params: TiltParams = TiltParams()) -> None:
        self.p = params
        self.roll = 0.0
        self.pitch = 0.0
        self.accel_lp = (0.0, 0.0, GRAVITY_MPS2)
        """The specific force low-passed (HULKs: factor 0.05 per cycle), m/s^2."""
        self._started = False

    def update(self, imu: ImuReading, dt_s: float) -> tuple[float, float]:
        f = self.p.accel_lowpass
        acc = imu.accel_mps2
        ax, ay, az = acc
        lx, ly, lz = self.accel_lp
        self.accel_lp = (lx + f * (ax - lx), ly + f * (ay - ly), lz + f * (az - lz))
        ar, ap = tilt_from_accel(acc)
        norm = math.sqrt(ax * ax + ay * ay + az * az)
        resting = abs(norm - GRAVITY_MPS2) < 2.0  # else the accelerometer sees more than g
        if not self._started:
            if resting:
                self.roll, self.pitch, self._started = ar, ap, True
            return self.roll, self.pitch
        gx, gy, _ = imu.gyro_radps
        r = self.roll + gx * dt_s
        p = self.pitch + gy * dt_s
        w = self.p.gyro_weight if resting else 1.0
        self.roll = w * r + (1 - w) * ar
        self.pitch = w * p + (1 - w) * ap
        return self.roll, self.pitch


BodyState = str
"""'upright', 'falling', 'fallen_front', 'fallen_back', 'fallen_side' or 'tilted'."""


def body_state(
    accel_mps2: tuple[float, float, float], roll: float, pitch: float, params: TiltParams
) -> BodyState:
    """What the IMU says about the body (HULKs' fall state rules, FACTS-NAO §4), from the
    low-passed specific force and the estimated tilt."""
    if max(abs(roll), abs(pitch)) > params.fallen_tilt_rad:  # else none of these holds
        ax, ay, az = accel_mps2
        g = GRAVITY_MPS2
        lim2 = params.fallen_accel_mps2**2
        zz = az * az

        def near(x: float, y: float) -> bool:  # the specific force within the limit of (x, y, 0)
            return (ax - x) ** 2 + (ay - y) ** 2 + zz < lim2

        if near(g, 0.0):
            return "fallen_back"  # the ground pushes along +x: lying on the back
        if near(-g, 0.0):
            return "fallen_front"
        if near(0.0, g) or near(0.0, -g):
            return "fallen_side"
    lo, hi = params.falling_pitch_rad
    if not lo <= pitch <= hi or abs(roll) > params.falling_roll_rad:
        return "falling"
    if abs(roll) < params.upright_rad and abs(pitch) < params.upright_rad:
        return "upright"
    return "tilted"


def is_fallen(state: BodyState) -> bool:
    return state.startswith("fallen")


def robot_from_torso(
    model: NaoModel, angles: dict[str, float], roll: float, pitch: float
) -> tuple[Transform3, dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]]:
    """The torso in the robot frame, from the joint angles (rad by name) and the torso tilt:
    the robot origin on the ground under the ankles' midpoint, the lower sole on the ground."""
    links = forward_kinematics(model, angles)
    tilt = rot_y(pitch) @ rot_x(roll)  # the pair tilt_from_accel inverts exactly
    sole = np.array([0.0, 0.0, -model.foot.height_m])
    soles = [tilt @ (links[f][0] @ sole + links[f][1]) for f in ("LFoot", "RFoot")]
    ankles = [tilt @ links[f][1] for f in ("LFoot", "RFoot")]
    mid = (ankles[0] + ankles[1]) / 2
    ground_z = min(soles[0][2], soles[1][2])
    t = np.array([-mid[0], -mid[1], -ground_z])
    return Transform3(tilt, t), links


def camera_pose(
    model: NaoModel,
    joints_rad: tuple[float, ...],
    roll: float,
    pitch: float,
    mount: CameraMount,
) -> Transform3:
    """`robot_from_camera` (optical frame: x right, y down, z forward) of a head camera from the
    measured joints (25, LoLA order) and the torso tilt."""
    angles = dict(zip(LOLA_JOINTS, joints_rad, strict=True))
    rt, links = robot_from_torso(model, angles, roll, pitch)
    rh, ph = links["Head"]
    cam_rot = rh @ rot_y(mount.tilt_rad) @ BODY_FROM_OPTICAL
    cam_pos = rh @ np.array(mount.offset_m) + ph
    return Transform3(rt.rotation @ cam_rot, rt.rotation @ cam_pos + rt.translation)
