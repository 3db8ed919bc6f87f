"""Typed 2-D points and poses. The frame is in the type, so a robot-relative point cannot be
passed where a field point is meant (DESIGN.md, convention 1). Units: metres and radians."""

from __future__ import annotations

import math
from dataclasses import dataclass

from goalie.fast_init import fast_init


def wrap_angle(a: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@fast_init
@dataclass(frozen=True, slots=True)
class FieldXY:
    """A point in the field frame: origin at the centre spot, x towards the opponent goal, y left.

    x: metres; y: metres."""

    x: float
    y: float

    def dist(self, other: FieldXY) -> float:
        """Euclidean distance in metres."""
        return math.hypot(self.x - other.x, self.y - other.y)


@fast_init
@dataclass(frozen=True, slots=True)
class RobotXY:
    """A point in the robot frame: origin on the ground between the feet, x forward, y left.

    x: metres; y: metres."""

    x: float
    y: float

    @property
    def distance(self) -> float:
        """Distance from the robot origin, metres."""
        return math.hypot(self.x, self.y)

    @property
    def bearing(self) -> float:
        """Bearing from the robot's x axis, radians, counter-clockwise positive."""
        return math.atan2(self.y, self.x)


@fast_init
@dataclass(frozen=True, slots=True)
class Pose2D:
    """A robot pose on the field: position (metres) and heading (radians, from field x, CCW).

    It is the transform robot frame -> field frame."""

    x: float
    y: float
    theta: float

    def to_field(self, p: RobotXY) -> FieldXY:
        """Robot-relative point to the field frame."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return FieldXY(self.x + c * p.x - s * p.y, self.y + s * p.x + c * p.y)

    def to_robot(self, p: FieldXY) -> RobotXY:
        """Field point to the robot frame."""
        dx, dy = p.x - self.x, p.y - self.y
        c, s = math.cos(self.theta), math.sin(self.theta)
        return RobotXY(c * dx + s * dy, -s * dx + c * dy)

    def compose(self, delta: Pose2D) -> Pose2D:
        """This pose followed by a motion `delta` given in this pose's own frame (odometry)."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose2D(
            self.x + c * delta.x - s * delta.y,
            self.y + s * delta.x + c * delta.y,
            wrap_angle(self.theta + delta.theta),
        )

    def inverse(self) -> Pose2D:
        """The inverse transform (field frame -> robot frame), as a pose."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose2D(-c * self.x - s * self.y, s * self.x - c * self.y, wrap_angle(-self.theta))

    def delta_to(self, other: Pose2D) -> Pose2D:
        """The motion, in this pose's frame, that takes this pose to `other` (odometry delta)."""
        return self.inverse().compose(other)

    @property
    def position(self) -> FieldXY:
        """The pose's position as a field point."""
        return FieldXY(self.x, self.y)
