"""What the robot port delivers each cognition cycle."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from goalie.fast_init import fast_init
from goalie.geometry.camera import CameraModel
from goalie.geometry.frames import FieldXY, Pose2D
from goalie.representations.game import GameState
from goalie.representations.team import Teammate


@dataclass(frozen=True)
class CameraFrame:
    """One camera image with the camera model (intrinsics and pose) at the time of exposure."""

    image: NDArray[np.uint8]
    """uint8: H x W x 3 RGB (encoding "rgb"), or H x W x 2 packed YUYV (YUV422, Y0 U Y1 V per
    pixel pair, the layout of OpenCV's COLOR_YUV2RGB_YUYV) as the NAO's cameras deliver it
    (encoding "yuyv")."""
    camera: CameraModel
    """Intrinsics and `robot_from_camera` at exposure."""
    time_s: float
    """Time of exposure, seconds."""
    encoding: Literal["rgb", "yuyv"] = "rgb"
    """The pixel layout of `image`."""
    name: Literal["upper", "lower"] = "upper"
    """Which of the head's two cameras took it."""


@fast_init
@dataclass(frozen=True)
class JointAngles:
    """Measured joint angles, radians."""

    head_yaw: float
    head_pitch: float


@fast_init
@dataclass(frozen=True)
class GroundTruth:
    """Simulator-only truth, for oracle providers and evaluation; None on a real robot."""

    robot_pose: Pose2D
    """True robot pose on the field (metres, radians)."""
    ball_position: FieldXY
    """True ball centre projected on the ground, field frame, metres."""
    ball_velocity: tuple[float, float]
    """True ball velocity in the field frame, m/s."""
    ball_height_m: float
    """Height of the ball centre above the ground, metres."""


@fast_init
@dataclass(frozen=True)
class ImuReading:
    """The torso's inertial unit as LoLA reports it (FACTS-NAO §2.2, §4), torso frame
    (x forward, y left, z up)."""

    gyro_radps: tuple[float, float, float]
    """Angular velocity about x, y, z, rad/s."""
    accel_mps2: tuple[float, float, float]
    """Specific force, m/s^2, sign as B-Human and HULKs use it after negating LoLA's raw
    values: about (0, 0, +9.81) when standing upright."""
    angles_rad: tuple[float, float]
    """The IMU board's own attitude estimate: roll (about x), pitch (about y), rad."""


@fast_init
@dataclass(frozen=True)
class FootPressure:
    """The eight force-sensitive resistors (FACTS-NAO §1.5, §2.2), kg as B-Human reads them."""

    left_kg: tuple[float, float, float, float]
    """Left foot: front-left, front-right, rear-left, rear-right, kg."""
    right_kg: tuple[float, float, float, float]
    """Right foot: front-left, front-right, rear-left, rear-right, kg."""


@fast_init
@dataclass(frozen=True)
class SensorFrame:
    """The inputs of one cognition cycle."""

    time_s: float
    """Time of the cycle, seconds since the start of the run."""
    joints: JointAngles
    camera: CameraFrame | None
    """The newest camera image, or None when not rendered."""
    camera_model: CameraModel
    """The head camera's model now (also valid when no image was rendered)."""
    odometry: Pose2D
    """Accumulated odometry: the robot's pose in its odometry frame (metres, radians)."""
    fallen: bool
    """The robot lies on the ground (after a dive or a fall)."""
    truth: GroundTruth | None = None
    """Only in simulation."""
    lower_camera_model: CameraModel | None = None
    """The lower head camera (it sees the ground at the feet, where the upper one cannot)."""
    game_state: GameState | None = None
    """The game as the GameController tells it (goalie.net); None: no link, play as if
    'playing' (representations.game.DEFAULT_PLAYING)."""
    teammates: tuple[Teammate, ...] = ()
    """Teammates' newest messages (goalie.net team communication)."""
    lower_camera: CameraFrame | None = None
    """The newest lower-camera image, or None when not rendered or not captured."""
    joint_positions_rad: tuple[float, ...] | None = None
    """Measured angles of the 25 joints in LoLA order (goalie.geometry.nao_joints), rad;
    None where the body has no such encoders."""
    imu: ImuReading | None = None
    """The torso IMU, None where the body has none."""
    fsr: FootPressure | None = None
    """The foot sensors, None where the body has none."""
    decision_latency_s: float = 0.0
    """The port's estimate of the time from `time_s` until the motion acts on a request made
    from this frame (delivery, this cycle's computation, the motion thread's pick-up), s. 0:
    at once (the simulator's own loop, whose cycle takes no simulated time)."""
    frame_period_s: float = 0.0
    """The port's estimate of the time until the next frame's decision, s (0: unknown)."""
