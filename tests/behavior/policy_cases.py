"""Builders for constructed defence cases (robot frame numbers, keeper near its goal)."""

from __future__ import annotations

import math

from goalie.behavior.defence_policy import DefenceInputs
from goalie.behavior.policies.default_reaches import default_reaches
from goalie.config import Settings
from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import Pose2D, RobotXY
from goalie.modeling.shot_prediction import ShotPredictionParams, ShotPredictor
from goalie.representations.modeling import BallModel, RobotPoseEstimate
from goalie.representations.motion import MotionReach
from goalie.representations.perception import Percepts
from goalie.representations.sensor import GroundTruth

KEEPER = Pose2D(-4.25, 0.0, 0.0)


def ball_model(
    x: float,
    y: float,
    vx: float,
    vy: float,
    pose: Pose2D = KEEPER,
    sigma_m: float = 0.01,
    sigma_v: float = 0.02,
    seen_s: float = 10.0,
    valid: bool = True,
) -> BallModel:
    rel = RobotXY(x, y)
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    cov = tuple(
        tuple((sigma_m**2 if i < 2 else sigma_v**2) if i == j else 0.0 for j in range(4))
        for i in range(4)
    )
    return BallModel(
        rel,
        (vx, vy),
        cov,
        pose.to_field(rel),
        (c * vx - s * vy, s * vx + c * vy),
        seen_s,
        valid,
    )


def make_inputs(
    settings: Settings,
    field: FieldGeometry,
    x: float,
    y: float,
    vx: float,
    vy: float,
    *,
    time_s: float = 10.0,
    seen_s: float | None = None,
    pose: Pose2D = KEEPER,
    sigma_m: float = 0.01,
    in_penalty_area: bool = True,
    shootout: bool = False,
    percepts: Percepts | None = None,
    valid: bool = True,
    motions: tuple[MotionReach, ...] | None = None,
) -> DefenceInputs:
    ball = ball_model(
        x, y, vx, vy, pose, sigma_m, seen_s=time_s if seen_s is None else seen_s, valid=valid
    )
    est = RobotPoseEstimate(pose, ((1e-4, 0, 0), (0, 1e-4, 0), (0, 0, 1e-4)), True)
    shot = ShotPredictor(settings.load(ShotPredictionParams, ShotPredictor.NAME), field).step(
        ball, est
    )
    return DefenceInputs(
        time_s=time_s,
        ball=ball,
        shot=shot,
        pose=est,
        percepts=percepts if percepts is not None else Percepts(time_s),
        motions=default_reaches() if motions is None else motions,
        in_own_penalty_area=in_penalty_area,
        penalty_shootout=shootout,
    )


def truth_for(fx: float, fy: float, fvx: float, fvy: float, pose: Pose2D = KEEPER) -> GroundTruth:
    from goalie.geometry.frames import FieldXY

    return GroundTruth(pose, FieldXY(fx, fy), (fvx, fvy), 0.05)
