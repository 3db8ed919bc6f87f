"""Determinism and the referee on constructed shots."""

import numpy as np
import pytest

from goalie.geometry.frames import FieldXY, Pose2D
from goalie.sim.episode import run_episode
from goalie.sim.session import KeeperSession, load_world
from goalie.sim.shots import ShotSpec, random_shots
from goalie.sim.simulator import Simulator


@pytest.fixture(scope="module")
def world(settings):
    return load_world(settings)


@pytest.fixture(scope="module")
def session(world):
    s = KeeperSession(world)
    yield s
    s.close()


@pytest.fixture(scope="module")
def empty_sim(world):
    return Simulator(world.field, world.robot, world.sim_params, with_keeper=False)


def test_same_spec_same_trajectory_bit_for_bit(session, world):
    shot = random_shots(world.field, 1, seed=7)[0]
    a = session.run(shot, render=False)
    b = session.run(shot, render=False)
    assert a.outcome == b.outcome
    assert a.ball_track == b.ball_track
    assert a.keeper_track == b.keeper_track
    # A fresh session gives the same too.
    fresh = KeeperSession(world)
    c = fresh.run(shot, render=False)
    fresh.close()
    assert c.ball_track == a.ball_track and c.keeper_track == a.keeper_track


def test_different_seed_changes_the_noise(session, world):
    shot = random_shots(world.field, 1, seed=7)[0]
    other = ShotSpec(shot.origin, shot.target, shot.speed_m_s, shot.rest_s, shot.seed + 1)
    a = session.run(shot, render=False)
    b = session.run(other, render=False)
    assert a.keeper_track != b.keeper_track


def test_goal_without_keeper(empty_sim):
    shot = ShotSpec(FieldXY(-2.5, 0.0), FieldXY(-4.5, 0.3), 2.0, 0.2, 1)
    r = run_episode(empty_sim, None, shot, render=False)
    assert r.outcome == "goal" and not r.touched
    # It is decided when the ball is wholly behind the line, about (2 m) / (~1.7 m/s) later.
    assert 0.9 < r.decided_time_s - r.kick_time_s < 1.6


def test_wide_shot_is_a_miss(empty_sim):
    shot = ShotSpec(FieldXY(-2.5, 0.0), FieldXY(-4.5, 1.6), 2.0, 0.2, 2)
    r = run_episode(empty_sim, None, shot, render=False)
    assert r.outcome == "miss" and not r.touched


def test_slow_shot_stops_short_is_a_miss(empty_sim):
    shot = ShotSpec(FieldXY(-2.5, 0.0), FieldXY(-4.5, 0.0), 0.6, 0.2, 3)
    r = run_episode(empty_sim, None, shot, render=False)
    assert r.outcome == "miss"


def test_our_kick_into_their_goal_is_scored_and_a_wide_one_missed(empty_sim, field):
    """Our shoot-out kick at the opponent's goal (`ShotSpec.ours`): scored or missed, never
    the keeper's goal/save/miss (a ball in their net is no save)."""
    mark = field.penalty_mark(own=False)
    aim = FieldXY(field.half_length + 0.2, 0.3)
    r = run_episode(empty_sim, None, ShotSpec(mark, aim, 2.0, 0.2, 1, ours=True), render=False)
    assert r.outcome == "scored"
    assert 0.5 < r.decided_time_s - r.kick_time_s < 1.6  # about 1.3 m at ~1.7 m/s
    wide = FieldXY(field.half_length, 1.6)
    r = run_episode(empty_sim, None, ShotSpec(mark, wide, 2.0, 0.2, 2, ours=True), render=False)
    assert r.outcome == "missed"
    short = ShotSpec(mark, aim, 0.4, 0.2, 3, ours=True)
    assert run_episode(empty_sim, None, short, render=False).outcome == "missed"
    # the same wide kick at our goal: the keeper's miss, as before
    theirs = ShotSpec(FieldXY(-mark.x, 0.0), FieldXY(-wide.x, -wide.y), 2.0, 0.2, 2)
    assert run_episode(empty_sim, None, theirs, render=False).outcome == "miss"


def test_shot_over_crossbar_height_is_no_goal(empty_sim, field):
    from goalie.sim.referee import Referee

    ref = Referee(field, 0.3, 0.03, 0.3)
    assert ref.is_goal(-4.7, 0.0, 0.05)
    assert not ref.is_goal(-4.7, 0.0, 0.9)
    assert not ref.is_goal(-4.7, 0.9, 0.05)
    assert not ref.is_goal(-4.5, 0.0, 0.05)  # on the line is not over it


def test_keeper_in_the_path_saves(session, world):
    # Keeper stands on the goal line centre; a straight shot at it bounces off.
    shot = ShotSpec(FieldXY(-2.5, 0.0), FieldXY(-4.5, 0.0), 1.8, 0.5, 4, Pose2D(-4.25, 0.0, 0.0))
    r = session.run(shot, render=False)
    assert r.touched
    assert r.outcome == "save"


def test_ball_bounces_off_keeper_body(world):
    # A ball rolled at the standing keeper's legs stops there: real contact, not a pass-through.
    s = KeeperSession(world)
    sim = s.sim
    sim.reset(FieldXY(-3.5, 0.0), Pose2D(-4.25, 0.0, 0.0), s.agent.initial_posture())
    sim.step(30)
    sim.kick(-1.5, 0.0)
    touched = False
    for _ in range(300):
        touched |= sim.step(2).keeper_touched_ball
    s.close()
    assert touched
    # it comes back off the puppet's legs, or rests against the dynamic NAO's feet and shins
    assert sim.ball_velocity()[0] > -0.01
    assert sim.ball_position()[0] > -4.25 + 0.05


def test_net_stops_the_ball(empty_sim, field):
    empty_sim.reset(FieldXY(-4.0, 0.0), None, None)
    empty_sim.kick(-3.0, 0.0)
    empty_sim.step(600)
    p = empty_sim.ball_position()
    assert -(field.half_length + field.dims.goal_depth_m) - 0.05 < p[0] < -field.half_length
    assert np.hypot(*empty_sim.ball_velocity()[:2]) < 0.5
