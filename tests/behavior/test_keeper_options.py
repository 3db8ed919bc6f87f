"""The keeper's options run alone, each on its own engine, from constructed contexts (no
GameControl root, no Keeper module around them)."""

import pytest

from goalie.behavior.framework import Engine, trace_strings
from goalie.behavior.keeper import KeeperContext
from goalie.behavior.keeper.options import clear_ball_option, keeper_option
from goalie.geometry.frames import Pose2D
from tests.behavior.keeper_helpers import HOME, FakePolicy, ball_at, inputs, make_keeper


@pytest.fixture
def keeper(settings, field, nao):
    return make_keeper(settings, field, nao, FakePolicy())


def run(engine: Engine[KeeperContext], ctx: KeeperContext, t: float) -> tuple[str, ...]:
    return trace_strings(engine.execute(ctx, t))


def aligned_pose(keeper, ball_rel=None) -> tuple[Pose2D, tuple[float, float]]:
    """A pose at HOME facing the clear direction with the ball where the kick wants it."""
    p = keeper.params
    return HOME, ball_rel or (p.kick_ball_x_m, p.kick_ball_y_m)


def test_clear_ball_alone_approaches_then_kicks_when_aligned(keeper):
    option = clear_ball_option()
    engine: Engine[KeeperContext] = Engine(option)
    # Ball 0.6 m ahead: not aligned, the option approaches it (walks).
    inp = inputs(0.0, HOME, ball_at(HOME, (0.6, 0.0), seen_s=0.0))
    ctx = keeper.new_context(inp)
    trace = run(engine, ctx, 0.0)
    assert trace == ("ClearBall:approach", "align_kick")
    assert ctx.motion.kind == "walk" and ctx.motion.walk.vx > 0.0
    # Ball where the kick wants it (HOME faces +x, the clear direction through a centred ball).
    pose, rel = aligned_pose(keeper)
    ctx = keeper.new_context(inputs(0.1, pose, ball_at(pose, rel, seen_s=0.1)))
    trace = run(engine, ctx, 0.1)
    assert trace == ("ClearBall:kick", "kick")
    assert ctx.motion.kind == "kick"
    assert option.active == "kick" and not option.done


def test_clear_ball_reaches_its_target_state_after_the_kick(keeper):
    option = clear_ball_option()
    engine: Engine[KeeperContext] = Engine(option)
    pose, rel = aligned_pose(keeper)
    run(engine, keeper.new_context(inputs(0.0, pose, ball_at(pose, rel, seen_s=0.0))), 0.0)
    assert option.active == "kick"
    # The kick motion reports done: kicked, a target state (the caller sees the option done).
    gone = inputs(0.5, pose, ball_at(pose, (2.5, 0.0), seen_s=0.5))
    trace = run(engine, keeper.new_context(gone), 0.5)
    assert trace[0] == "ClearBall:kicked" and option.done


def test_keeper_option_alone_follows_the_thesis_from_seeking_goal(keeper, field):
    clear = clear_ball_option()
    option = keeper_option(clear)
    engine: Engine[KeeperContext] = Engine(option)
    # Localized with a very certain pose: goalFound -> Positioning at once.
    ctx = keeper.new_context(inputs(0.0, HOME, std_m=0.01))
    trace = run(engine, ctx, 0.0)
    assert trace[0] == "Keeper:Positioning"
    # Away from its position and no longer localized: goalLost -> SeekingGoal, turning in
    # place and scanning for landmarks.
    away = Pose2D(-3.0, 1.0, 0.0)
    ctx = keeper.new_context(inputs(0.1, away, confident=False))
    trace = run(engine, ctx, 0.1)
    assert trace == ("Keeper:SeekingGoal", "scan_landmarks")
    assert ctx.motion.kind == "walk" and ctx.motion.walk.vtheta == pytest.approx(0.4)


def test_keeper_option_calls_its_own_clear_ball(keeper):
    clear = clear_ball_option()
    option = keeper_option(clear)
    engine: Engine[KeeperContext] = Engine(option)
    option.active = "ClearingBall"
    option.last_cycle = 0
    ctx = keeper.new_context(inputs(0.0, HOME, ball_at(HOME, (0.6, 0.0), seen_s=0.0)))
    trace = run(engine, ctx, 0.0)
    assert trace[:2] == ("Keeper:ClearingBall", "ClearBall:approach")
    assert clear.last_cycle == engine.cycle


def test_two_keepers_do_not_share_option_state(settings, field, nao):
    a = make_keeper(settings, field, nao)
    b = make_keeper(settings, field, nao)
    assert a.clear_ball_option is not b.clear_ball_option
    a.clear_ball_option.active = "kick"
    b.reset()
    assert a.clear_ball_option.active == "kick"
    assert b.clear_ball_option.active == "approach"


def test_penalty_keeper_alone_waits_on_its_line_for_a_ball_at_rest(keeper, field):
    from goalie.behavior.game_control import penalty_keeper_option

    option = penalty_keeper_option()
    engine: Engine[KeeperContext] = Engine(option)
    line = Pose2D(field.own_goal_line_x, 0.0, 0.0)
    mark = field.penalty_mark(own=True)
    ball = ball_at(line, (mark.x - line.x, mark.y - line.y), seen_s=0.0)
    ctx = keeper.new_context(inputs(0.0, line, ball))
    trace = run(engine, ctx, 0.0)
    assert trace[0] == "PenaltyKeeper:wait"
    assert ctx.motion.kind == "stand" and not option.done


def test_penalty_striker_alone_walks_to_the_ball_first(keeper, field):
    from goalie.behavior.game_control import penalty_striker_option

    option = penalty_striker_option()
    engine: Engine[KeeperContext] = Engine(option)
    mark = field.penalty_mark(own=False)
    me = Pose2D(mark.x - 1.5, 0.0, 0.0)
    ctx = keeper.new_context(inputs(0.0, me, ball_at(me, (1.5, 0.0), seen_s=0.0)))
    trace = run(engine, ctx, 0.0)
    assert trace[0] == "PenaltyStriker:approach"
    assert ctx.motion.kind == "walk" and ctx.motion.walk.vx > 0.0
