"""The keeper's transition predicates (the thesis's goalFound, ballNear, ...), written apart
from the actions: each reads the `KeeperContext` and the state's `Timing`."""

from __future__ import annotations

from goalie.behavior.framework import Timing
from goalie.behavior.keeper.context import KeeperContext, clear_direction
from goalie.geometry.frames import wrap_angle
from goalie.representations.behavior import DEFENCE_MOTIONS


def goal_found(c: KeeperContext, _: Timing) -> bool:
    """Localized, and the own goal (its posts or the penalty-area features) was seen lately, or
    the pose is so certain that the goal's place is known anyway."""
    seen = c.t - c.goal_seen_s <= c.params.goal_memory_s
    return c.localized and (seen or c.pose_std_m <= c.params.goal_sure_std_m)


def goal_lost(c: KeeperContext, _: Timing) -> bool:
    return not c.localized


def in_position(c: KeeperContext, _: Timing) -> bool:
    tgt = c.target_position()
    d = c.me.position.dist(tgt.position)
    p = c.params
    near = max(p.in_position_m, p.penalty_still_within_m) if c.penalty_stance else p.in_position_m
    return d <= near and abs(wrap_angle(tgt.theta - c.me.theta)) <= p.in_position_rad


def displaced(c: KeeperContext, _: Timing) -> bool:
    return c.me.position.dist(c.target_position().position) > c.params.displaced_m


def ball_found(c: KeeperContext, _: Timing) -> bool:
    return c.ball.valid or c.ball_hidden_near()


def ball_lost(c: KeeperContext, _: Timing) -> bool:
    return not c.ball.valid and not c.ball_hidden_near()


def _playable(c: KeeperContext) -> bool:
    return (
        c.keep_off_ball_m <= 0.0
        and c.ball.valid
        and c.ball_speed < c.params.ball_slow_m_s
        and c.ball_in_area(c.params.area_margin_m)
    )


def _hidden_playable(c: KeeperContext) -> bool:
    m = c.ball_memory
    return (
        c.keep_off_ball_m <= 0.0
        and c.ball_hidden_near()
        and c.ball_memory_speed_m_s < c.params.blind_spot_max_speed_m_s
        and m is not None
        and m.x > c.field.own_goal_line_x + c.params.area_margin_m
        and c.field.in_own_penalty_area(m, -c.params.area_margin_m)
    )


def ball_at_feet(c: KeeperContext, _: Timing) -> bool:
    return (_playable(c) and c.ball_dist <= c.params.ball_at_feet_m) or _hidden_playable(c)


def ball_near(c: KeeperContext, _: Timing) -> bool:
    """Defending: a slow ball in the penalty area close enough to go for."""
    return _playable(c) and c.ball_dist <= c.params.ball_near_m


def ball_near_to_kick(c: KeeperContext, _: Timing) -> bool:
    """MovingToTheBall: close enough to line up the kick."""
    return c.ball.valid and c.ball_dist <= c.params.kick_range_m


def ball_escaped(c: KeeperContext, _: Timing) -> bool:
    """The ball left the penalty area, went far, or is rolling fast: stop going for it."""
    b = c.ball
    return b.valid and (
        not c.ball_in_area(0.0)
        or c.ball_dist > c.params.ball_near_m + 0.5
        or c.ball_speed > 2 * c.params.ball_slow_m_s
    )


def ball_cleared(c: KeeperContext, t: Timing) -> bool:
    pos = c.ball_for_kick()
    if pos is None:
        return t.state_time_s > 1.0
    f = c.field
    inside = pos.x > f.own_goal_line_x and f.in_own_penalty_area(pos, 0.1)
    return c.me.position.dist(pos) > c.params.ball_cleared_m or not inside


def their_set_play(c: KeeperContext, _: Timing) -> bool:
    """The other team takes a set play: hands off the ball (legal distance)."""
    return c.keep_off_ball_m > 0.0


def clear_timeout(c: KeeperContext, t: Timing) -> bool:
    return t.state_time_s > c.params.clear_timeout_s


def ball_in_play(c: KeeperContext) -> bool:
    """A shot is on: the ball is tracked, fresh, and rolling towards the own goal."""
    b, p = c.ball, c.params
    return (
        b.valid
        and c.t - b.time_last_seen_s <= p.shot_seen_within_s
        and c.t - c.ball_tracked_since_s >= p.shot_min_track_s
        and c.ball_speed >= p.shot_min_speed_m_s
        and b.field_velocity[0] < 0.0
    )


def shot_incoming(c: KeeperContext, _: Timing) -> bool:
    """The policy wants a defence motion now, for a ball in play, inside the penalty area
    (only the keeper inside its own penalty area may dive, FACTS §4)."""
    if c.fallen or not c.keeper_in_area() or not ball_in_play(c):
        return False
    d = c.decision()
    if d.action in DEFENCE_MOTIONS:
        c.save_motion = d.action
        c.last_save_s = c.t
        return True
    return False


def fallen(c: KeeperContext, _: Timing) -> bool:
    return c.fallen


def saved_down(c: KeeperContext, t: Timing) -> bool:
    m = c.inp.motion
    return t.state_time_s > 0.1 and m.done and c.fallen


def saved_standing(c: KeeperContext, t: Timing) -> bool:
    m = c.inp.motion
    return t.state_time_s > 0.1 and m.done and not c.fallen and m.active in ("stand", "walk")


def hold_over(c: KeeperContext, t: Timing) -> bool:
    return t.state_time_s >= c.params.hold_s


def upright(c: KeeperContext, t: Timing) -> bool:
    m = c.inp.motion
    return t.state_time_s > 0.1 and not c.fallen and m.done


def up_and_ball_at_feet(c: KeeperContext, t: Timing) -> bool:
    near = _playable(c) and c.ball_dist <= c.params.ball_near_m
    return upright(c, t) and (near or _hidden_playable(c))


def aligned_for_kick(c: KeeperContext, _: Timing) -> bool:
    p = c.params
    pos = c.ball_for_kick()
    if pos is None:
        return False
    r = c.me.to_robot(pos)
    err = wrap_angle(clear_direction(c, pos) - c.me.theta)
    return (
        abs(r.x - p.kick_ball_x_m) <= p.kick_tol_x_m
        and abs(r.y - p.kick_ball_y_m) <= p.kick_tol_y_m
        and abs(err) <= p.kick_tol_rad
    )


def kick_done(c: KeeperContext, t: Timing) -> bool:
    return t.state_time_s > 0.2 and c.inp.motion.done


def ball_still_here(c: KeeperContext, t: Timing) -> bool:
    pos = c.ball_for_kick()
    return (
        t.state_time_s > 1.0
        and pos is not None
        and c.me.position.dist(pos) <= c.params.ball_near_m
        and c.field.in_own_penalty_area(pos, 0.0)
    )
