"""The new suites' episode mechanics: an obstacle deflects the ball, a dribble's pushes move
it before the shot, a shoot-out reaches the policy as the game phase."""

from __future__ import annotations

import dataclasses
import math

from goalie.bench.suites import make_suite
from goalie.sim.episode import run_episode
from goalie.sim.session import load_world
from goalie.sim.simulator import Simulator


def test_obstacle_deflects_and_parks(settings):
    world = load_world(settings)
    sim = Simulator(world.field, world.robot, world.sim_params, False)
    shots = [s for s in make_suite("rebound", world.field, 20, 0, 0.3) if s.obstacle]
    moved = 0
    for s in shots[:4]:
        a = run_episode(sim, None, s, render=False).ball_track
        b = run_episode(sim, None, dataclasses.replace(s, obstacle=None), render=False).ball_track
        n = min(len(a), len(b))
        gap = max(math.hypot(a[k][1] - b[k][1], a[k][2] - b[k][2]) for k in range(n))
        moved += gap > 0.1
        # without it the ball rolls straight (parked far away)
        (_, x0, y0), (_, x1, y1) = b[0], b[-1]
        ux, uy = s.direction
        assert abs((x1 - x0) * uy - (y1 - y0) * ux) < 0.05
    sim.close()
    assert moved >= 3


def test_dribble_pushes_move_the_ball_before_the_shot(settings):
    world = load_world(settings)
    sim = Simulator(world.field, world.robot, world.sim_params, False)
    s = make_suite("dribble", world.field, 1, 3, 0.3)[0]
    r = run_episode(sim, None, s, render=False)
    sim.close()
    at_kick = min(r.ball_track, key=lambda p: abs(p[0] - s.rest_s))
    assert at_kick[1] < s.origin.x - 0.2  # pushed towards the goal before the shot
    gx = world.field.own_goal_line_x
    assert 0.8 <= at_kick[1] - gx <= 2.8


def test_shootout_episodes_are_kept_by_the_penalty_keeper(settings):
    """A `shootout` shot reaches the keeper as the rules' shoot-out with us keeping (named
    goalkeeper, the other team kicks): the game control runs the penalty keeper."""
    from goalie.agent import Agent
    from goalie.behavior.policies import make_policy
    from goalie.geometry.frames import Pose2D
    from goalie.sim.session import KeeperSession

    world = load_world(settings)
    session = KeeperSession(world)
    pol = make_policy("ours", settings, world.field)
    s = make_suite("shootout", world.field, 1, 0, 0.3)[0]
    agent = Agent(
        settings, world.field, world.robot, session.oracle, Pose2D(-4.45, 0, 0), None, pol
    )
    roots: list[str] = []
    run_episode(
        session.sim,
        agent,
        s,
        render=False,
        link=session.link,
        on_cycle=lambda _f, rec: roots.append(rec.behavior.trace[0]),
    )
    session.close()
    assert roots and all(r == "GameControl:penalty_keeper" for r in roots), set(roots)
