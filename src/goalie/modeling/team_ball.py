"""The team's ball: when the keeper has no ball of its own, the freshest ball a teammate saw
(from team messages), rolled forward with the friction model to now."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from goalie.geometry.frames import FieldXY, Pose2D
from goalie.module import Contract
from goalie.representations.modeling import BallModel
from goalie.representations.team import Teammate

CONTRACT = Contract(("own_ball_model", "sensor_frame", "robot_pose"), ("ball_model",), "team_ball")
"""`team_ball` as a stage of the cycle: the own ball model, else a teammate's."""


@dataclass(frozen=True)
class TeamBallParams:
    max_age_s: float
    """Use a teammate's ball seen at most this long ago, seconds."""
    decel_m_s2: float
    """Rolling deceleration (FACTS §3), positive m/s^2."""
    position_std_m: float
    """Standard deviation assumed for a teammate's ball position, metres."""
    use_fallen: bool
    """Also trust teammates that report being fallen."""


def roll(
    p: FieldXY, v: tuple[float, float], dt: float, decel: float
) -> tuple[FieldXY, tuple[float, float]]:
    """Position and velocity after `dt` seconds of rolling with constant deceleration."""
    speed = math.hypot(*v)
    if dt <= 0.0:
        return p, v
    if speed < 1e-9:
        return p, (0.0, 0.0)
    t = min(dt, speed / decel)
    d = speed * t - 0.5 * decel * t * t
    ux, uy = v[0] / speed, v[1] / speed
    s = max(0.0, speed - decel * t)
    return FieldXY(p.x + ux * d, p.y + uy * d), (ux * s, uy * s)


def team_ball(
    own: BallModel,
    teammates: Sequence[Teammate],
    pose: Pose2D,
    now_s: float,
    params: TeamBallParams,
) -> BallModel:
    """`own` if valid; else the freshest teammate ball within `max_age_s`, in our robot frame;
    else `own` unchanged."""
    if own.valid:
        return own
    best: Teammate | None = None
    for t in teammates:
        if t.ball_position is None or (t.fallen and not params.use_fallen):
            continue
        age = now_s - t.ball_seen_time_s
        if not (0.0 <= age <= params.max_age_s) or not (
            math.isfinite(t.ball_position.x) and math.isfinite(t.ball_position.y)
        ):
            continue
        if best is None or t.ball_seen_time_s > best.ball_seen_time_s:
            best = t
    if best is None or best.ball_position is None:
        return own
    fp, fv = roll(
        best.ball_position, best.ball_velocity, now_s - best.ball_seen_time_s, params.decel_m_s2
    )
    c, s = math.cos(-pose.theta), math.sin(-pose.theta)
    rv = (c * fv[0] - s * fv[1], s * fv[0] + c * fv[1])
    var = params.position_std_m**2
    cov = tuple(
        tuple((var if i < 2 else 4 * var) if i == j else 0.0 for j in range(4)) for i in range(4)
    )
    return BallModel(
        pose.to_robot(fp),
        rv,
        cov,
        fp,
        fv,
        best.ball_seen_time_s,
        True,
        math.hypot(*fv) < 0.05,
    )
