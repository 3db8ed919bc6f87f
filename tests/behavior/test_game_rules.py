"""The rules the GameController states ask for (B2, B3): the shoot-out's keeper and striker by
`kicking_team` and the goalkeeper field, the penalty keeper's start pose and decision, HSL's
stop, set plays of the other team, timeouts."""

import pytest

from goalie.behavior.game_rules import opponent_set_play, shootout_role
from goalie.geometry.frames import FieldXY, Pose2D
from goalie.representations.behavior import DefenceDecision
from goalie.representations.game import GameState
from goalie.representations.motion import MotionStatus
from tests.behavior.keeper_helpers import HOME, FakePolicy, ball_at, force, inputs, make_keeper

US, THEM = 5, 7
LINE = Pose2D(-4.5, 0.0, 0.0)


@pytest.fixture
def policy():
    # A policy that always wants to dive: only the rules may stop the keeper.
    return FakePolicy(DefenceDecision("dive_left"))


@pytest.fixture
def keeper(settings, field, nao, policy):
    return make_keeper(settings, field, nao, policy)


def game(**kw) -> GameState:
    base = dict(state="playing", team_number=US, player_number=1, goalkeeper_number=1)
    base.update(kw)
    return GameState(**base)


def shootout(kicking: int, **kw) -> GameState:
    return game(game_phase="penalty_shootout", kicking_team=kicking, **kw)


def shot_inputs(t, pose, g, rel=(1.0, 0.1), vel=(-2.0, 0.5)):
    return inputs(t, pose, ball_at(pose, rel, vel, seen_s=t), game=g)


# --- roles -------------------------------------------------------------------------------------


def test_shootout_role_by_kicking_team_and_goalkeeper():
    assert shootout_role(shootout(THEM)) == "keeper"
    assert shootout_role(shootout(US)) == "striker"
    assert shootout_role(shootout(THEM, goalkeeper_number=2)) == "none"
    assert shootout_role(shootout(THEM, penalty=14)) == "none"
    assert shootout_role(game(kicking_team=THEM)) == "none"  # not a shoot-out


def test_shootout_never_dives_when_we_kick(keeper):
    """B2: our team kicks: our robot is the striker, whatever comes at it."""
    for i in range(10):
        out = keeper.step(shot_inputs(0.1 * i, LINE, shootout(US)))
        assert out.motion.kind not in ("dive_left", "dive_right", "squat", "plant")
    assert out.trace[0] == "GameControl:penalty_striker"


def test_shootout_never_dives_when_another_player_is_goalkeeper(keeper):
    """B2: the controller names player 2 goalkeeper; we (player 1) are not in this kick."""
    g = shootout(THEM, goalkeeper_number=2)
    for i in range(10):
        out = keeper.step(shot_inputs(0.1 * i, LINE, g))
        assert out.motion.kind == "stand"
    assert out.trace[0] == "GameControl:shootout_wait"


def test_penalty_keeper_keeps_its_feet_still_until_the_ball_is_touched(keeper, field):
    """The policy wants to dive all along; the rules hold it until the ball leaves its spot."""
    g = shootout(THEM)
    off_line = Pose2D(-4.3, 0.3, 0.2)  # misplaced: it still must not walk (motion before the kick)
    spot = off_line.to_robot(field.penalty_mark(own=True))
    for i in range(20):
        out = keeper.step(
            inputs(0.1 * i, off_line, ball_at(off_line, (spot.x, spot.y), seen_s=0.1 * i), game=g)
        )
        assert out.motion.kind == "stand"
        assert out.trace[:2] == ("GameControl:penalty_keeper", "PenaltyKeeper:wait")
    moved = (spot.x - 0.06, spot.y)  # 6 cm towards the goal: touched (HSL: 5 cm)
    out = keeper.step(inputs(2.0, off_line, ball_at(off_line, moved, seen_s=2.0), game=g))
    assert out.trace[1] == "PenaltyKeeper:saving" and out.motion.kind == "dive_left"


def test_penalty_keeper_leaves_the_choice_to_the_policy(settings, field, nao):
    """After the touch the defence policy decides: one that says 'none' keeps the keeper up,
    one that says 'dive_right' gets that dive, with the shoot-out flag in its inputs."""
    g = shootout(THEM)
    still = FakePolicy(DefenceDecision("none"))
    k = make_keeper(settings, field, nao, still)
    for i in range(10):
        out = k.step(shot_inputs(0.033 * i, LINE, g))
        assert out.motion.kind == "stand"
    assert still.calls > 0 and still.last_inputs.penalty_shootout
    right = make_keeper(settings, field, nao, FakePolicy(DefenceDecision("dive_right")))
    right.step(shot_inputs(0.0, LINE, g))
    out = right.step(shot_inputs(0.033, LINE, g))
    assert out.motion.kind == "dive_right"


def test_penalty_keeper_dives_and_stays_down(keeper):
    g = shootout(THEM)
    out = keeper.step(shot_inputs(0.0, LINE, g))  # enters the option
    out = keeper.step(shot_inputs(0.033, LINE, g))
    assert out.trace[1] == "PenaltyKeeper:saving" and out.motion.kind == "dive_left"
    lying = MotionStatus("dive_left", 1.0, True, True)
    for i in range(30):  # 3 s on the ground: no getting up in a shoot-out (B-Human)
        out = keeper.step(inputs(0.5 + 0.1 * i, LINE, game=g, motion=lying, fallen=True))
    assert out.trace[1] == "PenaltyKeeper:down" and out.motion.kind == "dive_left"


def test_penalty_striker_walks_to_the_ball_and_kicks(keeper, field):
    g = shootout(US)
    mark = field.penalty_mark(own=False)
    me = Pose2D(mark.x - 1.0, 0.0, 0.0)  # placed 1 m behind the ball
    out = keeper.step(inputs(0.0, me, ball_at(me, (1.0, 0.0), seen_s=0.0), game=g))
    assert out.trace[:3] == (
        "GameControl:penalty_striker",
        "PenaltyStriker:approach",
        "walk_to_ball",
    )
    assert out.motion.kind == "walk" and out.motion.walk.vx > 0.1
    # At the kick pose (ball in front of the right foot, facing the aim point): kick.
    pose = keeper_kick_pose(keeper, field, mark)
    rel = pose.to_robot(mark)
    kicking = MotionStatus("kick", 0.3, False, False)
    for i in range(5):
        t = 0.1 + 0.1 * i
        motion = kicking if i else MotionStatus("walk", 1.0, True, False)
        ball = ball_at(pose, (rel.x, rel.y), seen_s=t)
        out = keeper.step(inputs(t, pose, ball, game=g, motion=motion))
        assert out.trace[1] == "PenaltyStriker:kick" and out.motion.kind == "kick"
    out = keeper.step(inputs(1.0, pose, game=g))  # the kick motion is over
    assert out.trace[1] == "PenaltyStriker:done" and out.motion.kind == "stand"


def keeper_kick_pose(keeper, field, ball: FieldXY) -> Pose2D:
    from goalie.behavior import penalty_striker as st

    aim = st.aim_point(keeper.striker_params, field.half_length, field.goal_post_y)
    assert aim.x == field.half_length and 0 < aim.y < field.goal_post_y
    return st.kick_pose(ball, aim, keeper.params.kick_ball_x_m, keeper.params.kick_ball_y_m)


# --- stop, timeout, set plays ---------------------------------------------------------------


def test_hsl_stop_freezes_a_keeper_about_to_dive(keeper):
    """B3: HSL's stopped: no walking, no diving, whatever the ball does."""
    force(keeper, "Defending", 0.0)
    g = game(stopped=True)
    for i in range(10):
        out = keeper.step(shot_inputs(1.0 + 0.033 * i, HOME, g))
        assert out.motion.kind == "stand"
        assert out.trace[0] == "GameControl:stopped"
    out = keeper.step(inputs(2.0, HOME, game=game()))
    assert out.trace[0] == "GameControl:playing"


def test_timeout_stands(keeper):
    out = keeper.step(shot_inputs(0.0, HOME, game(state="initial", game_phase="timeout")))
    assert out.trace[0] == "GameControl:timeout" and out.motion.kind == "stand"


def test_their_corner_kick_keeps_the_distance_and_never_plays_the_ball(keeper, settings):
    g = game(set_play="corner_kick", kicking_team=THEM)
    assert opponent_set_play(g) == "corner_kick"
    force(keeper, "Defending", 0.0)
    # A resting ball 0.5 m in front of the keeper inside the area: normally it would go for it.
    for i in range(10):
        out = keeper.step(
            inputs(1.0 + 0.1 * i, HOME, ball_at(HOME, (0.5, 0.0), seen_s=1.0 + 0.1 * i), game=g)
        )
        assert keeper.state not in ("MovingToTheBall", "ClearingBall")
        assert out.motion.kind != "kick"
    # The same ball once the set play is over: it clears it.
    for i in range(5):
        keeper.step(
            inputs(
                3.0 + 0.1 * i, HOME, ball_at(HOME, (0.3, 0.0), seen_s=3.0 + 0.1 * i), game=game()
            )
        )
    assert keeper.state in ("MovingToTheBall", "ClearingBall")


def test_keep_off_target_is_the_legal_distance_from_the_ball(keeper, field):
    from goalie.behavior.keeper import keep_off_position

    def target(ball: FieldXY) -> Pose2D:
        inp = inputs(0.0, HOME, ball_at(HOME, (ball.x - HOME.x, ball.y - HOME.y)))
        return keep_off_position(keeper.new_context(inp), 0.75)

    ball = FieldXY(-3.5, 0.1)
    t = target(ball)
    assert t.position.dist(ball) == pytest.approx(0.75, abs=1e-6)
    assert t.x < ball.x  # between the ball and the goal
    # Too near the goal to keep 0.75 m: it waits 0.2 m in front of its goal line.
    t = target(FieldXY(-4.0, 0.0))
    assert t.x == pytest.approx(field.own_goal_line_x + keeper.params.min_from_goal_line_m)


def test_their_goal_kick_and_penalty_kick_keep_the_keeper_in_its_goal(keeper):
    # Goal kick at the far end: the keeper waits at home, even with a ball in its area.
    g = game(set_play="goal_kick", kicking_team=THEM)
    far = Pose2D(-3.6, 0.8, 0.0)
    out = keeper.step(inputs(0.0, far, ball_at(far, (0.4, 0.0), seen_s=0.0), game=g))
    assert out.trace[0] == "GameControl:playing"
    assert keeper.state not in ("MovingToTheBall", "ClearingBall")
    # Their penalty kick: READY walks to the goal line, PLAYING is the penalty keeper.
    g = game(state="ready", set_play="penalty_kick", kicking_team=THEM)
    out = keeper.step(inputs(1.0, HOME, game=g))
    assert out.trace[:2] == ("GameControl:ready", "walk_to_goal_line") and out.motion.walk.vx < 0
    out = keeper.step(inputs(2.0, LINE, game=g))
    assert out.motion.kind == "stand"
    g = game(set_play="penalty_kick", kicking_team=THEM)
    out = keeper.step(inputs(3.0, LINE, game=g))
    assert out.trace[:2] == ("GameControl:penalty_keeper", "PenaltyKeeper:wait")
    # Our own penalty kick: the keeper plays as usual.
    out = keeper.step(inputs(4.0, LINE, game=game(set_play="penalty_kick", kicking_team=US)))
    assert out.trace[0] == "GameControl:playing"
