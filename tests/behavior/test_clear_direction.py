"""The keeper's clearing kick goes away from its goal, and never from a spot inside its goal:
a ball beside a post is kicked to the side from in front of the line."""

from __future__ import annotations

import math

import pytest

from goalie.behavior.keeper.context import CLEAR_APPROACH_M, GOAL_CLEARANCE_M, clear_of_goal
from goalie.geometry.frames import FieldXY


def _approach(ball: FieldXY, h: float) -> FieldXY:
    return FieldXY(ball.x - CLEAR_APPROACH_M * math.cos(h), ball.y - CLEAR_APPROACH_M * math.sin(h))


def _off_goal_m(field, s: FieldXY) -> float:
    """How far the point is from the own posts and (behind the line) the side nets."""
    d = min(s.dist(p.base) for p in field.goal_posts if p.own)
    if s.x < field.own_goal_line_x:
        d = min(d, abs(abs(s.y) - field.goal_post_y))
    return d


def test_a_ball_beside_the_post_is_cleared_to_the_side_from_off_the_goal(field) -> None:
    for ball in (FieldXY(-4.25, 0.96), FieldXY(-4.3, -0.9), FieldXY(-4.1, 1.1)):
        preferred = max(-1.0, min(1.0, math.atan2(ball.y, ball.x - field.own_goal_centre.x)))
        # the old direction put the keeper against the post or the net
        assert _off_goal_m(field, _approach(ball, preferred)) < GOAL_CLEARANCE_M
        h = clear_of_goal(field, ball, preferred)
        assert _off_goal_m(field, _approach(ball, h)) >= GOAL_CLEARANCE_M - 1e-9
        assert math.copysign(1.0, h) == math.copysign(1.0, ball.y)  # away from the goal's middle
        assert abs(preferred) <= abs(h) <= math.pi / 2  # never back towards the goal line
        assert abs(h - preferred) <= math.radians(40.0)


def test_a_ball_in_front_of_the_goal_keeps_the_kick_straight_away(field) -> None:
    for ball in (FieldXY(-3.9, 0.2), FieldXY(-3.5, -1.2), FieldXY(-4.0, 0.0)):
        preferred = max(-1.0, min(1.0, math.atan2(ball.y, ball.x - field.own_goal_centre.x)))
        assert clear_of_goal(field, ball, preferred) == pytest.approx(preferred)
