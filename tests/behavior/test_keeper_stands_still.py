"""The keeper stands, rather than steps, when it is where it should be: a NAO mid-step starts a
dive only after its step (the dynamic body's reach from a walk); in the penalty stance it keeps
its feet still within `penalty_still_within_m` of the goal line (the rules, and a walk back that
the kick interrupts costs the dive)."""

from __future__ import annotations

import dataclasses

import pytest

from goalie.behavior.keeper import conditions as cond
from goalie.geometry.frames import Pose2D
from tests.behavior.keeper_helpers import HOME, ball_at, inputs, make_keeper


@pytest.fixture
def keeper(settings, field, nao):
    return make_keeper(settings, field, nao)


def _request(keeper, target: Pose2D, penalty: bool = False) -> str:
    c = keeper.new_context(inputs(1.0, HOME))
    c.penalty_stance = penalty
    c.walk_to(target)
    return c.motion.kind


def test_near_its_spot_the_keeper_stands(keeper):
    p = keeper.params
    assert 0.0 < p.still_within_m < p.in_position_m < p.penalty_still_within_m
    near = Pose2D(HOME.x + 0.8 * p.still_within_m, HOME.y, HOME.theta)
    assert _request(keeper, near) == "stand"
    far = Pose2D(HOME.x + 1.5 * p.still_within_m, HOME.y, HOME.theta)
    assert _request(keeper, far) == "walk"
    turned = Pose2D(near.x, near.y, HOME.theta + 2 * p.still_within_rad)
    assert _request(keeper, turned) == "walk"  # facing the wrong way: it turns


def test_in_the_penalty_stance_the_feet_stay_still_near_the_line(keeper):
    p = keeper.params
    behind = Pose2D(HOME.x - 0.8 * p.penalty_still_within_m, HOME.y, HOME.theta)
    assert _request(keeper, behind, penalty=True) == "stand"
    assert _request(keeper, behind, penalty=False) == "walk"
    too_far = Pose2D(HOME.x - 1.2 * p.penalty_still_within_m, HOME.y, HOME.theta)
    assert _request(keeper, too_far, penalty=True) == "walk"


def test_the_penalty_stance_is_in_position_where_the_feet_stay_still(keeper, field):
    """Where the feet stay still the keeper is in position (it defends: tracks the ball with
    its head, instead of looking around as it does while positioning)."""
    p = keeper.params
    at = Pose2D(field.own_goal_line_x + 0.8 * p.penalty_still_within_m, 0.0, 0.0)
    c = keeper.new_context(inputs(1.0, at, ball_at(at, (1.0, 0.0))))
    c.penalty_stance = True
    assert cond.in_position(c, None)  # type: ignore[arg-type]
    c.params = dataclasses.replace(p, penalty_still_within_m=0.0)
    assert not cond.in_position(c, None)  # type: ignore[arg-type]
