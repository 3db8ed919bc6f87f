"""What the robot port delivers each cognition cycle."""

from __future__ import annotations

from dataclasses import dataclass, field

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
    """H x W x 3, RGB, uint8."""
    camera: CameraModel
    """Intrinsics and `robot_from_camera` at exposure."""
    time_s: float
    """Time of exposure, seconds."""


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
    extras: dict[str, float] = field(default_factory=dict)
    """Port-specific diagnostics (not read by the keeper's modules)."""
    game_state: GameState | None = None
    """The game as the GameController tells it (goalie.net); None: no link, play as if
    'playing' (representations.game.DEFAULT_PLAYING)."""
    teammates: tuple[Teammate, ...] = ()
    """Teammates' newest messages (goalie.net team communication)."""
