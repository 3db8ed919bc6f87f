"""NAO V6 kinematics (FACTS §2, B-Human robotDimensions.cfg): the camera pose in the robot frame
from the stance (torso height and pitch) and the head yaw/pitch."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from goalie.geometry.camera import CameraIntrinsics, CameraModel
from goalie.geometry.transforms import Transform3, rot_y, rot_z

# The joints of our NAO-sized keeper body, in actuator order (shared by the simulator's model
# and the motion data, so neither has to import the other).
KEEPER_JOINTS = (
    "head_yaw",
    "head_pitch",
    "l_shoulder_pitch",
    "l_shoulder_roll",
    "r_shoulder_pitch",
    "r_shoulder_roll",
    "l_hip_roll",
    "l_hip_pitch",
    "l_knee",
    "l_ankle_pitch",
    "r_hip_roll",
    "r_hip_pitch",
    "r_knee",
    "r_ankle_pitch",
)

# Camera optical frame (OpenCV: x right, y down, z forward) expressed in a body frame
# (x forward, y left, z up).
BODY_FROM_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


@dataclass(frozen=True)
class CameraMount:
    """A camera on the head: offset from the head-pitch joint (metres) and downward tilt (rad)."""

    offset_m: tuple[float, float, float]
    tilt_rad: float
    width: int
    height: int
    vfov_rad: float
    """Vertical field of view, rad (the horizontal one follows from the aspect, square pixels)."""


@dataclass(frozen=True)
class NaoDimensions:
    """NAO V6 link lengths in metres and joint limits in radians (FACTS §2)."""

    neck_offset_z_m: float
    hip_offset_z_m: float
    hip_offset_y_m: float
    thigh_m: float
    tibia_m: float
    foot_height_m: float
    shoulder_offset_y_m: float
    shoulder_offset_z_m: float
    upper_arm_m: float
    lower_arm_m: float
    hand_offset_x_m: float
    head_yaw_limit_rad: float
    head_pitch_min_rad: float
    head_pitch_max_rad: float
    head_yaw_speed_rad_s: float
    """Conservative slew rate for head control."""
    head_pitch_speed_rad_s: float
    upper_camera: CameraMount
    lower_camera: CameraMount

    def torso_height(self, knee_bend_rad: float) -> float:
        """Height of the torso origin above the ground with the torso upright and both legs bent
        symmetrically (hip and ankle pitch each -knee/2), metres."""
        return (
            self.foot_height_m
            + (self.thigh_m + self.tibia_m) * math.cos(knee_bend_rad / 2.0)
            + self.hip_offset_z_m
        )

    def clamp_head(self, yaw: float, pitch: float) -> tuple[float, float]:
        return (
            max(-self.head_yaw_limit_rad, min(self.head_yaw_limit_rad, yaw)),
            max(self.head_pitch_min_rad, min(self.head_pitch_max_rad, pitch)),
        )


def robot_from_torso(torso_height_m: float, torso_pitch_rad: float = 0.0) -> Transform3:
    """Torso frame in the robot frame (torso straight above the origin)."""
    return Transform3(rot_y(torso_pitch_rad), np.array([0.0, 0.0, torso_height_m]))


def torso_from_camera(
    dims: NaoDimensions, head_yaw: float, head_pitch: float, upper: bool = True
) -> Transform3:
    """Camera optical frame in the torso frame. Positive head pitch looks down (NAO)."""
    mount = dims.upper_camera if upper else dims.lower_camera
    neck = Transform3(rot_z(head_yaw), np.array([0.0, 0.0, dims.neck_offset_z_m]))
    pitch = Transform3(rot_y(head_pitch), np.zeros(3))
    cam = Transform3(rot_y(mount.tilt_rad) @ BODY_FROM_OPTICAL, np.array(mount.offset_m))
    return neck @ pitch @ cam


def camera_model(
    dims: NaoDimensions,
    torso_height_m: float,
    head_yaw: float,
    head_pitch: float,
    torso_pitch_rad: float = 0.0,
    upper: bool = True,
    intrinsics: CameraIntrinsics | None = None,
) -> CameraModel:
    """The camera model for a stance and head angles (robot frame at the feet)."""
    mount = dims.upper_camera if upper else dims.lower_camera
    k = intrinsics or CameraIntrinsics.from_fov(mount.width, mount.height, mount.vfov_rad)
    pose = robot_from_torso(torso_height_m, torso_pitch_rad) @ torso_from_camera(
        dims, head_yaw, head_pitch, upper
    )
    return CameraModel(k, pose)
