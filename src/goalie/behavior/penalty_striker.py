"""The penalty striker: when our team kicks in the shoot-out, walk to the ball on the opponent's
penalty mark and shoot it with the kick motion at a point inside a post (parameters in
`config/penalty_striker.toml`). Pure geometry here; the option is in `behavior/game_control.py`.

The kick motion plays the ball in front of the right foot (`KeeperParams.kick_ball_x_m`,
`kick_ball_y_m`), straight ahead, so the striker stands where the ball sits there with the robot
facing the aim point."""

from __future__ import annotations

import math
from dataclasses import dataclass

from goalie.geometry.frames import FieldXY, Pose2D, wrap_angle


@dataclass(frozen=True)
class PenaltyStrikerParams:
    """Config `penalty_striker.toml`. Metres, radians, seconds."""

    aim_inside_post_m: float
    """Aim this far inside the post (the keeper stands in the middle)."""
    aim_left: bool
    """Aim at the left post (else the right), seen from the striker."""
    tol_x_m: float
    """Alignment tolerances before the kick: ball offset along and across the foot, heading."""
    tol_y_m: float
    tol_rad: float
    approach_gain_per_s: float
    """Walk command per metre (and per radian) of remaining error, 1/s."""
    max_speed_m_s: float
    """The walk request is limited to this, m/s."""
    kick_timeout_s: float
    """Give up aligning after this long and kick anyway (the shoot-out clock runs), seconds."""


def aim_point(params: PenaltyStrikerParams, opp_goal_line_x: float, goal_post_y: float) -> FieldXY:
    y = goal_post_y - params.aim_inside_post_m
    return FieldXY(opp_goal_line_x, y if params.aim_left else -y)


def kick_pose(ball: FieldXY, aim: FieldXY, ball_x_m: float, ball_y_m: float) -> Pose2D:
    """The robot pose that has the ball at (ball_x_m, ball_y_m) in the robot frame, facing
    from the ball to `aim`."""
    h = math.atan2(aim.y - ball.y, aim.x - ball.x)
    ch, sh = math.cos(h), math.sin(h)
    return Pose2D(
        ball.x - (ch * ball_x_m - sh * ball_y_m), ball.y - (sh * ball_x_m + ch * ball_y_m), h
    )


def alignment_error(me: Pose2D, target: Pose2D) -> tuple[float, float, float]:
    """(x, y) of the target in the robot frame and the heading error, metres and radians."""
    r = me.to_robot(target.position)
    return r.x, r.y, wrap_angle(target.theta - me.theta)


def aligned(params: PenaltyStrikerParams, me: Pose2D, target: Pose2D) -> bool:
    ex, ey, eth = alignment_error(me, target)
    return abs(ex) <= params.tol_x_m and abs(ey) <= params.tol_y_m and abs(eth) <= params.tol_rad


def approach_command(
    params: PenaltyStrikerParams, me: Pose2D, target: Pose2D
) -> tuple[float, float, float]:
    """Walk request (vx, vy, omega) towards the kick pose, speed limited."""
    ex, ey, eth = alignment_error(me, target)
    g = params.approach_gain_per_s
    vx, vy = g * ex, g * ey
    n = math.hypot(vx, vy)
    if n > params.max_speed_m_s:
        vx, vy = vx * params.max_speed_m_s / n, vy * params.max_speed_m_s / n
    return vx, vy, g * eth
