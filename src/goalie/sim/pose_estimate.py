"""The camera pose the robot itself would compute: forward kinematics of the measured head
joints (encoder noise) on a torso whose tilt comes from an IMU estimate (bias and noise), not
the simulator's exact camera pose.

For the current kinematic keeper body the chain is: torso (tilt error about its origin) ->
neck (yaw error about its z axis) -> head (pitch error about its y axis) -> camera. A dynamic
body with 25 encoders and a full IMU replaces `measured_head` and `estimated_camera_world`
with its own kinematics; the rest stays."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

F64 = NDArray[np.float64]


@dataclass(frozen=True)
class PoseErrors:
    """One frame's errors of the robot's own kinematic estimate, radians."""

    head_yaw_rad: float
    """Measured minus true head yaw (encoder noise)."""
    head_pitch_rad: float
    torso_roll_rad: float
    """Estimated minus true torso roll (IMU bias plus noise)."""
    torso_pitch_rad: float


def draw_errors(
    rng: np.random.Generator,
    encoder_noise_rad: float,
    imu_bias_rad: tuple[float, float],
    imu_noise_rad: float,
) -> PoseErrors:
    """This frame's errors: fresh encoder and IMU noise on the episode's IMU bias."""
    z = rng.standard_normal(4)
    return PoseErrors(
        encoder_noise_rad * float(z[0]),
        encoder_noise_rad * float(z[1]),
        imu_bias_rad[0] + imu_noise_rad * float(z[2]),
        imu_bias_rad[1] + imu_noise_rad * float(z[3]),
    )


def axis_rotation(axis: F64, angle: float) -> F64:
    """Rotation by `angle` (rad) about the unit `axis` (Rodrigues)."""
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    out: F64 = np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)
    return out


def estimated_camera_world(
    cam_rot: F64,
    cam_pos: F64,
    head_pos: F64,
    head_pitch_axis: F64,
    neck_pos: F64,
    neck_yaw_axis: F64,
    torso_pos: F64,
    torso_rot: F64,
    err: PoseErrors,
) -> tuple[F64, F64]:
    """The camera's world rotation and position as the robot's estimate puts it: the true
    pose (`cam_rot` (3, 3), `cam_pos`) moved by the pitch error about the head's pitch axis
    through `head_pos`, the yaw error about the neck's axis through `neck_pos`, then the tilt
    error about the torso's x and y axes through `torso_pos` (all world frame)."""
    r, p = np.asarray(cam_rot, float), np.asarray(cam_pos, float)
    for centre, axis, ang in (
        (head_pos, head_pitch_axis, err.head_pitch_rad),
        (neck_pos, neck_yaw_axis, err.head_yaw_rad),
        (torso_pos, torso_rot[:, 0], err.torso_roll_rad),
        (torso_pos, torso_rot[:, 1], err.torso_pitch_rad),
    ):
        if ang:
            q = axis_rotation(axis, ang)
            r = q @ r
            p = centre + q @ (p - centre)
    return r, p


def world_to_robot(
    rot: F64, pos: F64, base_x: float, base_y: float, base_theta: float
) -> tuple[F64, F64]:
    """A world-frame pose in the robot frame of a base at (x, y, theta) on the field."""
    c, s = math.cos(base_theta), math.sin(base_theta)
    rz = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    return rz @ rot, rz @ (pos - np.array([base_x, base_y, 0.0]))
