"""The keeper's state actions: what each state does every cycle it is active (set the motion
and head requests through the context's skills, record the skill in the trace)."""

from __future__ import annotations

import math
from collections.abc import Callable

from goalie.behavior import head as headctl
from goalie.behavior.framework import Activation, Option
from goalie.behavior.keeper.context import CLEAR_APPROACH_M, KeeperContext, clear_direction
from goalie.geometry.frames import FieldXY, Pose2D, wrap_angle
from goalie.representations.behavior import HeadRequest, MotionRequest, WalkRequest

Act = Activation[KeeperContext]


def act_seeking_goal(c: KeeperContext, a: Act) -> None:
    if c.localized:
        # Turn so the goal is comfortably inside the head's yaw range, and look at it.
        g = c.me.to_robot(c.field.own_goal_centre)
        bearing = math.atan2(g.y, g.x)
        limit = 0.75 * c.robot.head_yaw_limit_rad
        if abs(bearing) > limit:
            turn = c.params.turn_gain_per_s * (bearing - math.copysign(limit, bearing))
            c.motion = MotionRequest("walk", WalkRequest(0.0, 0.0, turn))
        else:
            c.stand()
        c.scan_for_landmarks(max(-limit, min(limit, bearing)))
        a.skill("look_for_goal")
    else:
        c.motion = MotionRequest("walk", WalkRequest(0.0, 0.0, 0.4))
        c.scan_for_landmarks()
        a.skill("scan_landmarks")


def act_positioning(c: KeeperContext, a: Act) -> None:
    c.walk_to(c.target_position())
    c.look_around()
    a.skill("walk_to_position")


def act_seeking_ball(c: KeeperContext, a: Act) -> None:
    c.walk_to(c.target_position())
    if c.localized:
        c.scan_for_ball()
    else:
        c.scan_for_landmarks()
    a.skill("scan_ball")


def act_defending(c: KeeperContext, a: Act) -> None:
    if not c.ball.valid and c.ball_memory is not None:
        # Hidden at the feet: look as far down as the head goes, stay.
        r = c.me.to_robot(c.ball_memory)
        c.head = headctl.look_at_ground(c.robot, r.x, r.y, c.params.camera_height_m)
        c.head_skill = "look_at_feet"
        c.stand()
        a.skill("look_at_feet")
        return
    c.track_ball()
    d = c.decision()
    if d.action in ("sidestep", "walk_intercept") and math.isfinite(d.target_y_m):
        gain = c.params.walk_gain_per_s
        tgt = c.target_position()
        eth = wrap_angle(tgt.theta - c.me.theta)
        vx = gain * d.target_x_m if math.isfinite(d.target_x_m) else 0.0
        c.motion = MotionRequest(
            "sidestep" if d.action == "sidestep" else "walk",
            WalkRequest(vx, gain * d.target_y_m, c.params.turn_gain_per_s * eth),
        )
        a.skill(d.action)
    else:
        c.walk_to(c.target_position())
        a.skill("guard")


def act_moving_to_ball(c: KeeperContext, a: Act) -> None:
    b = c.ball.field_position
    h = clear_direction(c)
    back = CLEAR_APPROACH_M
    tgt = FieldXY(b.x - back * math.cos(h), b.y - back * math.sin(h))
    c.walk_to(Pose2D(tgt.x, tgt.y, h))
    c.track_ball()
    a.skill("approach_ball")


def clearing(clear_ball: Option[KeeperContext]) -> Callable[[KeeperContext, Act], None]:
    """ClearingBall's action: run this keeper's own ClearBall option."""

    def act_clearing(_: KeeperContext, a: Act) -> None:
        a.call(clear_ball)

    return act_clearing


def act_holding(c: KeeperContext, a: Act) -> None:
    c.motion = MotionRequest(c.save_motion)
    if c.ball.valid:
        c.track_ball()
    a.skill("hold")


def act_getting_up(c: KeeperContext, a: Act) -> None:
    c.motion = MotionRequest("get_up")
    c.look_around()
    a.skill("get_up")


# --- ClearBall sub-option -----------------------------------------------------------------------


def act_approach_kick(c: KeeperContext, a: Act) -> None:
    p = c.params
    b = c.ball_for_kick()
    if b is None:
        c.stand()
        c.scan_for_ball()
        a.skill("scan_ball")
        return
    h = clear_direction(c, b)
    # Robot pose that puts the ball at (kick_ball_x, kick_ball_y) in the robot frame.
    ch, sh = math.cos(h), math.sin(h)
    x = b.x - (ch * p.kick_ball_x_m - sh * p.kick_ball_y_m)
    y = b.y - (sh * p.kick_ball_x_m + ch * p.kick_ball_y_m)
    r = c.me.to_robot(FieldXY(x, y))
    eth = wrap_angle(h - c.me.theta)
    g = p.walk_gain_per_s
    c.motion = MotionRequest("walk", WalkRequest(g * r.x, g * r.y, p.turn_gain_per_s * eth))
    rb = c.me.to_robot(b)
    c.head = headctl.look_at_ground(c.robot, rb.x, rb.y, p.camera_height_m)
    c.head_skill = "look_at_ball_memory"
    a.skill("align_kick")


def act_kick(c: KeeperContext, a: Act) -> None:
    c.motion = MotionRequest("kick")
    c.head = HeadRequest(0.0, c.robot.head_pitch_max_rad)
    c.head_skill = "look_down"
    a.skill("kick")


def act_kicked(c: KeeperContext, a: Act) -> None:
    c.stand()
    c.look_around()
    a.skill("watch_ball")
