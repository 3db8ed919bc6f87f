"""Each transition of the keeper's state machine (thesis §5.1.1.1, plus the save sequence of
§5.2, getting up and the game states) from constructed inputs."""

import pytest

from goalie.geometry.frames import Pose2D
from goalie.representations.behavior import DefenceDecision
from goalie.representations.game import GameState
from goalie.representations.motion import MotionStatus
from tests.behavior.keeper_helpers import (
    HOME,
    LYING,
    FakePolicy,
    ball_at,
    force,
    inputs,
    make_keeper,
    own_post_percept,
)


@pytest.fixture
def policy():
    return FakePolicy()


@pytest.fixture
def keeper(settings, field, nao, policy):
    return make_keeper(settings, field, nao, policy)


def step_from(keeper, state, inp):
    force(keeper, state, inp.time_s - 0.5)
    out = keeper.step(inp)
    return keeper.state, out


# --- the thesis's list ---------------------------------------------------------------------------


def test_start_is_seeking_goal(keeper):
    out = keeper.step(inputs(0.0, Pose2D(-3.2, -3.0, 1.57), std_m=0.3))
    assert keeper.state == "SeekingGoal"
    # option -> state -> skill, and the head's skill last
    assert out.trace == (
        "GameControl:playing",
        "Keeper:SeekingGoal",
        "look_for_goal",
        "scan_landmarks",
    )
    assert [r.depth for r in keeper.last_trace] == [0, 1, 2, 2]


def test_seeking_goal_goal_found_positioning(keeper, field):
    me = Pose2D(-3.2, -3.0, 1.57)
    # unsure pose (std 0.3 m): the goal must be seen
    assert step_from(keeper, "SeekingGoal", inputs(1.0, me, std_m=0.3))[0] == "SeekingGoal"
    inp = inputs(1.1, me, landmarks=(own_post_percept(field, me),), std_m=0.3)
    assert step_from(keeper, "SeekingGoal", inp)[0] == "Positioning"
    # not while localization is weak, even seeing the goal
    inp = inputs(1.2, me, confident=False, landmarks=(own_post_percept(field, me),))
    assert step_from(keeper, "SeekingGoal", inp)[0] == "SeekingGoal"
    # a very certain pose knows where the goal is
    keeper.reset()
    assert step_from(keeper, "SeekingGoal", inputs(1.0, me, std_m=0.05))[0] == "Positioning"


def test_positioning_in_position_seeking_ball(keeper):
    assert step_from(keeper, "Positioning", inputs(1.0, HOME))[0] == "SeekingBall"
    away = Pose2D(HOME.x + 0.5, 0.4, 0.0)
    assert step_from(keeper, "Positioning", inputs(1.0, away))[0] == "Positioning"


def test_positioning_goal_lost_seeking_goal(keeper):
    away = Pose2D(-3.5, 0.4, 0.0)
    assert step_from(keeper, "Positioning", inputs(1.0, away, confident=False))[0] == "SeekingGoal"


def test_seeking_ball_ball_found_defending(keeper):
    assert step_from(keeper, "SeekingBall", inputs(1.0, HOME))[0] == "SeekingBall"
    inp = inputs(1.0, HOME, ball_at(HOME, (2.5, 0.3), seen_s=1.0))
    assert step_from(keeper, "SeekingBall", inp)[0] == "Defending"


def test_defending_ball_at_feet_clearing(keeper):
    inp = inputs(1.0, HOME, ball_at(HOME, (0.3, 0.05), seen_s=1.0))
    assert step_from(keeper, "Defending", inp)[0] == "ClearingBall"


def test_defending_ball_near_moving_to_the_ball(keeper):
    inp = inputs(1.0, HOME, ball_at(HOME, (0.8, 0.3), seen_s=1.0))
    assert step_from(keeper, "Defending", inp)[0] == "MovingToTheBall"
    # a ball outside the penalty area is not near, however slow
    inp = inputs(1.0, HOME, ball_at(HOME, (2.5, 0.0), seen_s=1.0))
    assert step_from(keeper, "Defending", inp)[0] == "Defending"
    # nor is a fast one (a shot)
    inp = inputs(1.0, HOME, ball_at(HOME, (0.8, 0.3), (-1.5, 0.0), seen_s=1.0))
    assert step_from(keeper, "Defending", inp)[0] == "Defending"


def test_defending_ball_lost_seeking_ball(keeper):
    assert step_from(keeper, "Defending", inputs(1.0, HOME))[0] == "SeekingBall"


def test_moving_to_the_ball_ball_near_clearing(keeper):
    me = Pose2D(-4.0, 0.2, 0.3)
    inp = inputs(1.0, me, ball_at(me, (0.45, 0.0), seen_s=1.0))
    assert step_from(keeper, "MovingToTheBall", inp)[0] == "ClearingBall"
    inp = inputs(1.0, me, ball_at(me, (0.7, 0.0), seen_s=1.0))
    assert step_from(keeper, "MovingToTheBall", inp)[0] == "MovingToTheBall"


def test_moving_to_the_ball_ball_lost_seeking_ball(keeper):
    me = Pose2D(-4.0, 0.2, 0.3)
    assert step_from(keeper, "MovingToTheBall", inputs(1.0, me))[0] == "SeekingBall"


def test_clearing_ball_cleared_seeking_goal(keeper):
    me = Pose2D(-3.9, 0.2, 0.3)
    inp = inputs(1.0, me, ball_at(me, (2.2, 0.0), seen_s=1.0))
    assert step_from(keeper, "ClearingBall", inp)[0] == "SeekingGoal"
    inp = inputs(1.0, me, ball_at(me, (0.4, 0.0), seen_s=1.0))
    assert step_from(keeper, "ClearingBall", inp)[0] == "ClearingBall"


# --- the save sequence (§5.2), getting up ------------------------------------------------------


def shot_inputs(t, me, motion=None):
    # 1.5 m out, rolling at 1.5 m/s straight at the keeper's left
    kw = {} if motion is None else {"motion": motion}
    return inputs(t, me, ball_at(me, (1.5 - 1.5 * (t - 1.0), 0.4), (-1.5, 0.0), seen_s=t), **kw)


def test_shot_incoming_saving_only_with_a_ball_in_play(keeper, policy):
    policy.decision = DefenceDecision("dive_left")
    # a resting ball: no dive whatever the policy says
    force(keeper, "Defending", 0.0)
    keeper.step(inputs(1.0, HOME, ball_at(HOME, (2.0, 0.4), seen_s=1.0)))
    assert keeper.state == "Defending"
    # a fresh track is not trusted at once ...
    keeper.reset()
    force(keeper, "Defending", 0.0)
    keeper.step(shot_inputs(1.0, HOME))
    assert keeper.state == "Defending"
    # ... but after a few cycles of a rolling ball it is
    for i in range(1, 12):
        keeper.step(shot_inputs(1.0 + i / 30, HOME))
        if keeper.state != "Defending":
            break
    assert keeper.state == "Saving"
    diving = MotionStatus("dive_left", 0.05, False, False)
    out = keeper.step(shot_inputs(1.0 + 13 / 30, HOME, motion=diving))
    assert out.motion.kind == "dive_left" and out.trace[-2:] == ("dive_left", "track_ball")
    assert keeper.state == "Saving"


def test_saving_then_holding_then_getting_up(keeper, policy):
    keeper.save_motion = "dive_left"
    me = HOME
    assert step_from(keeper, "Saving", inputs(2.0, me, motion=LYING, fallen=True))[0] == "Holding"
    force(keeper, "Holding", 2.0)
    keeper.step(inputs(2.3, me, motion=LYING, fallen=True))
    assert keeper.state == "Holding"
    out = keeper.step(inputs(3.0, me, motion=LYING, fallen=True))
    assert keeper.state == "GettingUp"
    out = keeper.step(inputs(3.1, me, motion=LYING, fallen=True))
    assert out.motion.kind == "get_up"


def test_squat_ends_standing_back_to_defending(keeper):
    keeper.save_motion = "squat"
    st = MotionStatus("stand", 0.1, True, False)
    assert step_from(keeper, "Saving", inputs(2.0, HOME, motion=st))[0] == "Defending"


def test_getting_up_then_back_to_goal_or_clear(keeper):
    up = MotionStatus("stand", 0.2, True, False)
    me = Pose2D(-4.1, 0.3, 0.0)
    assert step_from(keeper, "GettingUp", inputs(5.0, me, motion=up))[0] == "SeekingGoal"
    inp = inputs(5.0, me, ball_at(me, (0.3, 0.1), seen_s=5.0), motion=up)
    assert step_from(keeper, "GettingUp", inp)[0] == "ClearingBall"
    getting = MotionStatus("get_up", 0.5, False, True)
    assert step_from(keeper, "GettingUp", inputs(5.0, me, motion=getting))[0] == "GettingUp"


@pytest.mark.parametrize("state", ["SeekingGoal", "Positioning", "SeekingBall", "Defending"])
def test_fallen_gets_up(keeper, state):
    assert step_from(keeper, state, inputs(1.0, HOME, fallen=True))[0] == "GettingUp"


def test_displaced_while_defending_repositions(keeper):
    me = Pose2D(-3.6, 0.8, 0.0)
    inp = inputs(1.0, me, ball_at(me, (3.0, -0.8), seen_s=1.0))
    assert step_from(keeper, "Defending", inp)[0] == "Positioning"


def test_hidden_ball_at_feet_is_still_there(keeper):
    """The ball vanished just in front of the feet (below the camera): clear it, do not seek."""
    force(keeper, "Defending", 0.0)
    # the ball was last seen 0.4 m ahead (then the model lost it)
    keeper.step(inputs(1.0, HOME, ball_at(HOME, (0.4, 0.0), (-0.5, 0.0), seen_s=1.0)))
    assert keeper.state == "Defending"
    keeper.step(inputs(2.0, HOME))
    assert keeper.state == "ClearingBall"
    # far from where it vanished, it is lost
    keeper.reset()
    force(keeper, "Defending", 0.0)
    keeper.step(inputs(1.0, HOME, ball_at(HOME, (1.4, 0.0), (-0.5, 0.0), seen_s=1.0)))
    keeper.step(inputs(2.0, HOME))
    assert keeper.state == "SeekingBall"


# --- game states ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("state", "kind", "skill"),
    [("initial", "stand", "stand"), ("set", "stand", "stand"), ("finished", "stand", "stand")],
)
def test_still_game_states(keeper, state, kind, skill):
    out = keeper.step(inputs(0.0, HOME, game=GameState(state=state)))
    assert out.trace[0] == f"GameControl:{state}" and out.motion.kind == kind


def test_ready_walks_to_the_start_position(keeper):
    out = keeper.step(inputs(0.0, Pose2D(-3.0, -3.0, 1.57), game=GameState(state="ready")))
    assert out.trace == ("GameControl:ready", "walk_to_start", "scan_ball")
    assert out.motion.kind == "walk" and out.motion.walk.vx > 0
    out = keeper.step(inputs(0.1, HOME, game=GameState(state="ready")))
    assert out.motion.kind == "stand"


def test_penalized_stands_and_reenters_seeking_goal(keeper):
    force(keeper, "Defending", 0.0)
    keeper.step(inputs(1.0, HOME, ball_at(HOME, (2.0, 0.0), seen_s=1.0)))
    assert keeper.state == "Defending"
    out = keeper.step(inputs(1.1, HOME, game=GameState(state="playing", penalty=5)))
    assert out.trace[0] == "GameControl:penalized" and out.motion.kind == "stand"
    out = keeper.step(inputs(40.0, HOME, game=GameState(state="playing"), std_m=0.3))
    assert out.trace[:2] == ("GameControl:playing", "Keeper:SeekingGoal")
    assert keeper.last_trace[1].option_time_s == 0.0  # the Keeper option started afresh


def test_penalty_shootout_keeper_ignores_the_defence_policy(keeper, policy):
    """The shoot-out keeper has its own decision (behavior/penalty_keeper.py): the policy's
    walk_intercept never moves it off its line."""
    so = GameState(state="playing", game_phase="penalty_shootout", team_number=1, kicking_team=2)
    line = Pose2D(-4.5, 0.0, 0.0)
    out = keeper.step(inputs(0.0, line, game=so))
    assert out.trace[:2] == ("GameControl:penalty_keeper", "PenaltyKeeper:wait")
    policy.decision = DefenceDecision("walk_intercept", target_y_m=0.5)
    out = keeper.step(inputs(0.5, line, ball_at(line, (1.3, 0.0), seen_s=0.5), game=so))
    assert out.trace[1] == "PenaltyKeeper:wait" and out.motion.kind == "stand"
