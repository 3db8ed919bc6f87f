"""World model: the robot's pose, the ball, and the shot prediction."""

from __future__ import annotations

from dataclasses import dataclass

from goalie.fast_init import fast_init
from goalie.geometry.frames import FieldXY, Pose2D, RobotXY

Cov3 = tuple[tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]]
Cov4 = tuple[tuple[float, ...], ...]


@fast_init
@dataclass(frozen=True)
class RobotPoseEstimate:
    """The robot's pose on the field."""

    pose: Pose2D
    """Field frame, metres and radians."""
    covariance: Cov3
    """Of (x, y, theta): m^2, m^2, rad^2."""
    confident: bool
    """True when the estimate can be acted on (e.g. positioning)."""


@fast_init
@dataclass(frozen=True)
class BallModel:
    """The tracked ball, in the robot frame of this cycle."""

    position: RobotXY
    """Robot frame, metres."""
    velocity: tuple[float, float]
    """Robot frame, m/s."""
    covariance: Cov4
    """Of (x, y, vx, vy)."""
    field_position: FieldXY
    """Via the current pose estimate, metres."""
    field_velocity: tuple[float, float]
    """Field frame, m/s."""
    time_last_seen_s: float
    valid: bool
    """Seen recently enough to act on."""
    resting: bool = False
    """The resting hypothesis won: the ball lies still."""


@fast_init
@dataclass(frozen=True)
class ShotPrediction:
    """Where and when the ball crosses the own goal line, if it does."""

    crosses_line: bool
    """The ball reaches the goal line before it stops."""
    on_target: bool
    """Crossing between the posts."""
    crossing_y_m: float
    """Field y of the crossing point (metres); NaN if it does not reach the line."""
    crossing_std_m: float
    time_to_cross_s: float
    """Seconds from now; inf if it does not reach the line."""
    goal_probability: float
    """If the keeper does nothing, 0..1."""
    keeper_crossing_y_m: float = float("nan")
    """Robot-frame lateral offset where the ball passes the keeper's y axis, metres."""
    time_to_keeper_s: float = float("inf")
    """Seconds from now until the ball passes the keeper's y axis; inf if it does not."""
    keeper_crossing_std_m: float = 0.0
    """Standard deviation of `keeper_crossing_y_m`, metres."""
    time_to_cross_std_s: float = 0.0
    """Standard deviation of `time_to_cross_s`, seconds."""
    time_to_keeper_std_s: float = 0.0
    """Standard deviation of `time_to_keeper_s`, seconds."""
    reach_probability: float = 0.0
    """Probability that the ball reaches the goal line before it stops, 0..1."""
