"""The keeper's odometry with the gyro's turn (issue 15): the walk's without an IMU, the gyro's
heading where there is one, bad readings fall back to the walk's turn, and a ball seen from a
torso that turns without the walk knowing stays still in the ball filter only with the gyro."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from goalie.config import ConfigError, Settings
from goalie.geometry.frames import Pose2D, RobotXY
from goalie.modeling.ball_filter import BallFilter, BallFilterInputs, BallFilterParams
from goalie.modeling.odometry import ImuOdometry, OdometryParams, gyro_turn
from goalie.representations.modeling import RobotPoseEstimate
from goalie.representations.perception import BallPercept, Percepts, diag_cov
from goalie.representations.sensor import ImuReading, SensorFrame
from tests.net.test_receiver import frame

DT = 1.0 / 30.0


def imu(gz: float) -> ImuReading:
    return ImuReading((0.0, 0.0, gz), (0.0, 0.0, 9.81), (0.0, 0.0))


def frames(walk: list[Pose2D], rates: list[float | None]) -> list[SensorFrame]:
    out = []
    for i, (w, gz) in enumerate(zip(walk, rates, strict=True)):
        f = replace(frame(i * DT), odometry=w)
        out.append(replace(f, imu=imu(gz)) if gz is not None else f)
    return out


def test_shipped_config_loads_and_bad_values_are_refused():
    assert Settings().load(OdometryParams, ImuOdometry.NAME) == OdometryParams()
    for bad in ("odometry.gyro_scale=3.0", "odometry.max_gap_s=nan", 'odometry.rotation="x"'):
        s = Settings()
        s.add_override(bad)
        with pytest.raises(ConfigError):
            s.load(OdometryParams, ImuOdometry.NAME)


def test_without_an_imu_it_is_the_walks_odometry():
    walk = [Pose2D(0.01 * i, 0.002 * i, 0.03 * i) for i in range(10)]
    odo = ImuOdometry(OdometryParams())
    assert [odo.step(f) for f in frames(walk, [None] * 10)] == walk
    odo = ImuOdometry(OdometryParams(rotation="walk"))
    assert [odo.step(f) for f in frames(walk, [0.5] * 10)] == walk


def test_the_turn_is_the_gyros_and_the_translation_the_walks():
    # The walk says: straight ahead 0.01 m per cycle, no turn. The torso turns at 0.6 rad/s.
    n = 31
    walk = [Pose2D(0.01 * i, 0.0, 0.0) for i in range(n)]
    odo = ImuOdometry(OdometryParams())
    out = [odo.step(f) for f in frames(walk, [0.6] * n)]
    assert out[0] == walk[0]
    assert out[-1].theta == pytest.approx(0.6 * (n - 1) * DT, abs=1e-9)
    # it walked 0.3 m along an arc of 0.6 rad: the chord, not the straight line
    k = out[-1]
    assert math.hypot(k.x, k.y) == pytest.approx(0.3, abs=0.01)
    assert k.y > 0.05
    assert gyro_turn(0.2, 0.4, 0.1, 1.0) == pytest.approx(0.03)
    odo = ImuOdometry(OdometryParams(gyro_scale=1.1))
    out = [odo.step(f) for f in frames(walk, [0.6] * n)]
    assert out[-1].theta == pytest.approx(1.1 * 0.6 * (n - 1) * DT, abs=1e-9)


def test_bad_readings_and_gaps_keep_the_walks_turn_and_are_counted():
    walk = [Pose2D(0.0, 0.0, 0.01 * i) for i in range(4)]
    odo = ImuOdometry(OdometryParams())
    out = [odo.step(f) for f in frames(walk, [0.0, math.nan, 0.0, 0.0])]
    # the two intervals touching the NaN keep the walk's turn, the last one the gyro's (0)
    assert out[-1].theta == pytest.approx(0.02)
    assert odo.rejected["nan_gyro"] == 2
    odo = ImuOdometry(OdometryParams(max_gap_s=0.01))
    out = [odo.step(f) for f in frames(walk, [1.0] * 4)]
    assert out[-1].theta == pytest.approx(0.03)
    assert odo.rejected["gyro_gap"] == 3
    odo.reset()
    assert odo.step(frames(walk, [1.0] * 4)[2]) == walk[2]  # starts over from the walk's


def test_a_still_ball_seen_from_a_wobbling_torso_stays_still_with_the_gyros_turn():
    """The torso swings +-0.06 rad at 2 Hz (a walking NAO) while the walk commands no turn; the
    ball lies 3 m ahead. The filter's velocity is the shot's direction: with the walk's odometry
    the wobble reads as the ball rolling sideways, with the gyro's turn it does not."""
    params = Settings().load(BallFilterParams, BallFilter.NAME)
    cov = ((1e-4, 0, 0), (0, 1e-4, 0), (0, 0, 1e-4))
    pose = RobotPoseEstimate(Pose2D(-4.2, 0.0, 0.0), cov, True)
    rng = np.random.default_rng(0)
    n = 60
    t = np.arange(n) * DT
    heading = 0.06 * np.sin(2 * math.pi * 2.0 * t)
    rate = 0.06 * 2 * math.pi * 2.0 * np.cos(2 * math.pi * 2.0 * t)
    walk = [Pose2D(0.0, 0.0, 0.0)] * n
    fs = frames(walk, [float(r) for r in rate])
    speeds = {}
    for mode in ("walk", "imu"):
        odo = ImuOdometry(OdometryParams(rotation=mode))  # type: ignore[arg-type]
        filt = BallFilter(params)
        vy = []
        for i, f in enumerate(fs):
            th = float(heading[i])
            # the ball at (3, 0) in the frame that turned by th, with 5 mm of noise
            bx = 3.0 * math.cos(th) + 0.005 * rng.standard_normal()
            by = -3.0 * math.sin(th) + 0.005 * rng.standard_normal()
            p = Percepts(f.time_s, (BallPercept(RobotXY(bx, by), diag_cov(0.05, 0.05), 0.95),))
            m = filt.step(BallFilterInputs(p, odo.step(f), pose, f.time_s))
            if i >= 20:
                vy.append(abs(m.velocity[1]))
        speeds[mode] = float(np.mean(vy))
    assert speeds["imu"] < 0.03
    assert speeds["walk"] > 3 * speeds["imu"]
