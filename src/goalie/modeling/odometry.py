"""The keeper's odometry: the walk's (what the motion layer commanded) with its rotation taken
from the torso's gyroscope where the body has one (issue 15).

A walking NAO's torso turns by more than the walk commands: each step swings it about its
vertical axis, and the feet slip. The ball filter and the localization carry the ball and the
pose from one cycle to the next through the odometry, so a heading the odometry does not know
about turns a ball 3 m away sideways by 3 cm per 0.01 rad, and its estimated velocity (and the
shot's crossing point) with it: on the dynamic NAO the walk's odometry missed a median 0.009 rad
of the torso's heading change per cycle, and the crossing point it predicted was a median
0.25 m off (0.02 m on the kinematic body, whose torso turns as commanded). The teams take the
rotation from the IMU for this reason (rUNSWift's MotionOdometry: the gyro's z rate replaces
the walk's turn each motion frame; HULKs' IMUOdometry: the fused orientation's yaw, the walk's
step for the translation).

Here the turn between two cycles is the gyro's z rate integrated over the interval by the
trapezoid rule (one reading per cycle: the frame's), times `gyro_scale`; the translation
stays the walk's, expressed in the previous fused frame. Without an IMU (the kinematic body,
a frame without one) or with `rotation = "walk"`, the output is the walk's odometry itself.
A non-finite rate, a gap longer than `max_gap_s` or the first cycle keep the walk's turn for
that interval (counted in `rejected`)."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import Literal

from goalie.config.ranges import between, range_field
from goalie.geometry.frames import Pose2D
from goalie.module import Contract
from goalie.representations.sensor import SensorFrame


@dataclass(frozen=True)
class OdometryParams:
    """config/odometry.toml."""

    rotation: Literal["imu", "walk"] = "imu"
    """Where the turn between cycles comes from: the gyro (where the frame has an IMU) or the
    walk's command."""
    gyro_scale: float = range_field(between(0.5, 1.5), default=1.0)
    """The gyro's z rate is multiplied by this (a calibration factor; 1: as measured)."""
    max_gap_s: float = range_field(between(0.0, 1.0), default=0.2)
    """Two readings further apart than this (s) are not integrated: the walk's turn instead."""


def gyro_turn(gz0_radps: float, gz1_radps: float, dt_s: float, scale: float) -> float:
    """Heading change (rad) over `dt_s` from two z-rate readings at its ends (trapezoid)."""
    return 0.5 * (gz0_radps + gz1_radps) * dt_s * scale


def fuse_step(fused: Pose2D, walk_delta: Pose2D, turn_rad: float) -> Pose2D:
    """The fused odometry after one interval: the walk's translation (in the previous robot
    frame) and the measured turn."""
    return fused.compose(Pose2D(walk_delta.x, walk_delta.y, turn_rad))


class ImuOdometry:
    """`sensor_frame` -> `odometry`: the walk's odometry with the gyro's rotation."""

    NAME = "odometry"
    CONTRACT = Contract(("sensor_frame",), ("odometry",), NAME)

    def __init__(self, params: OdometryParams) -> None:
        self.params = params
        self.rejected: Counter[str] = Counter()
        self.reset()

    def reset(self) -> None:
        self._walk: Pose2D | None = None
        """The walk's odometry of the previous cycle."""
        self._gz = math.nan
        self._t = math.nan
        self._fused = Pose2D(0.0, 0.0, 0.0)

    def step(self, frame: SensorFrame) -> Pose2D:
        walk = frame.odometry
        imu = frame.imu
        if self.params.rotation == "walk" or imu is None:
            self._walk = None
            return walk
        gz = float(imu.gyro_radps[2])
        prev, self._walk = self._walk, walk
        if prev is None:  # the first cycle (or the first with an IMU): start from the walk's
            self._fused = walk
            self._gz, self._t = gz, frame.time_s
            return walk
        delta = prev.delta_to(walk)
        dt = frame.time_s - self._t
        turn = delta.theta
        if not (math.isfinite(gz) and math.isfinite(self._gz)):
            self.rejected["nan_gyro"] += 1
        elif not 0.0 <= dt <= self.params.max_gap_s:
            self.rejected["gyro_gap"] += 1
        else:
            turn = gyro_turn(self._gz, gz, dt, self.params.gyro_scale)
        self._gz, self._t = gz, frame.time_s
        self._fused = fuse_step(self._fused, delta, turn)
        return self._fused
