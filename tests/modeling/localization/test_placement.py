"""Localization that uses the game (issue 17): placements by state and role, and no jump of the
reported pose when the keeper stayed where it was (INITIAL after a half, the shoot-out)."""

import math

import numpy as np

from goalie.bench.synthetic_percepts import synthetic_percepts
from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import Pose2D
from goalie.modeling.localization import LocalizationInputs, MonteCarloLocalization
from goalie.representations.game import GameState
from goalie.representations.perception import Percepts

US, THEM = 5, 7


def game(state: str, **kw: object) -> GameState:
    return GameState(state, team_number=US, **kw)  # type: ignore[arg-type]


def run(
    mcl: MonteCarloLocalization, field: FieldGeometry, truth: Pose2D, script, t0: float, s: float
):
    """30 Hz with percepts of `truth`; `script(t)` the game state. Returns the estimates."""
    rng = np.random.default_rng(3)
    out = []
    for k in range(round(s * 30)):
        t = t0 + k / 30
        lms = synthetic_percepts(field, truth, rng, n_max=6, fov_rad=math.radians(120))
        est = mcl.step(LocalizationInputs(t, truth, Percepts(t, landmarks=lms), game=script(t)))
        out.append(est)
    return out


def test_a_keeper_in_its_goal_never_jumps_through_the_game_states(make_mcl, field) -> None:
    """INITIAL (e.g. after half time, the keeper left standing in its goal), READY, SET,
    PLAYING: the reported pose stays on the keeper in its penalty area every cycle (the old
    touchline reset at INITIAL made it jump to a touchline guess)."""
    truth = Pose2D(-4.2, 0.1, 0.0)
    mcl = make_mcl(21, start=truth)
    run(mcl, field, truth, lambda t: game("playing"), 0.0, 1.0)

    def script(t: float) -> GameState:
        if t < 3.0:
            return game("initial")
        if t < 5.0:
            return game("ready")
        if t < 6.0:
            return game("set")
        return game("playing")

    ests = run(mcl, field, truth, script, 1.0, 6.0)
    worst = max(math.hypot(e.pose.x - truth.x, e.pose.y - truth.y) for e in ests)
    assert worst < 0.3
    assert all(field.in_own_penalty_area(e.pose.position, 0.0) for e in ests)
    assert mcl.resets["initial_touchline_kept"] == 1 and mcl.resets["initial_touchline"] == 0


def test_a_lost_robot_at_initial_is_placed_on_a_touchline(make_mcl, field) -> None:
    mcl = make_mcl(22)
    mcl.reset_region("own_half")  # not confident anywhere
    truth = Pose2D(-2.0, -field.half_width, math.pi / 2)
    mcl.step(LocalizationInputs(0.0, truth, Percepts(0.0), game=game("initial")))
    assert mcl.resets["initial_touchline"] == 1
    assert np.all(np.abs(np.abs(mcl.particles[:, 1]) - field.half_width) < 0.5)
    ests = run(mcl, field, truth, lambda t: game("initial"), 0.1, 3.0)
    assert math.hypot(ests[-1].pose.x - truth.x, ests[-1].pose.y - truth.y) < 0.2


def test_shootout_placements_by_role(make_mcl, field) -> None:
    # We keep goal: the goal line, own half only.
    mcl = make_mcl(23, start=Pose2D(-2.0, 2.0, 0.0))
    line = Pose2D(field.own_goal_line_x, 0.0, 0.0)
    run(mcl, field, Pose2D(-2.0, 2.0, 0.0), lambda t: game("playing"), 0.0, 0.5)
    g = game("set", game_phase="penalty_shootout", kicking_team=THEM)
    ests = run(mcl, field, line, lambda t: g, 1.0, 2.0)
    assert mcl.resets["shootout_goal_line"] == 1
    assert all(math.hypot(e.pose.x - line.x, e.pose.y) < 0.3 for e in ests)
    # We kick: behind the ball on the opponent's penalty mark, in the opponent half.
    striker = Pose2D(field.penalty_mark(own=False).x - 1.0, 0.0, 0.0)
    g = game("set", game_phase="penalty_shootout", kicking_team=US)
    ests = run(mcl, field, striker, lambda t: g, 4.0, 2.0)
    assert mcl.resets["shootout_striker"] == 1
    assert all(math.hypot(e.pose.x - striker.x, e.pose.y) < 0.3 for e in ests)
    assert ests[-1].confident
    # The next kick is theirs again: back to the goal line.
    g = game("set", game_phase="penalty_shootout", kicking_team=THEM)
    ests = run(mcl, field, line, lambda t: g, 7.0, 1.0)
    assert mcl.resets["shootout_goal_line"] == 2
    assert math.hypot(ests[-1].pose.x - line.x, ests[-1].pose.y) < 0.3
