"""The simulated opponents of `goalie run` play by the game: shots only in PLAYING, set plays from
their spots, shoot-out kicks by the kicking team; an episode is withdrawn before its kick when
the game changes; one log line per game-state change."""

import logging

import numpy as np
import pytest

from goalie.commands.run import PacedLink, _Withdrawn
from goalie.geometry.frames import Pose2D
from goalie.representations.game import GameState
from goalie.sim.game_shots import KINDS, describe, plan_kind, plan_shot

US, THEM = 5, 7


def g(state: str = "playing", **kw) -> GameState:
    return GameState(state, team_number=US, from_controller=True, **kw)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("game", "kind"),
    [
        (g("initial"), "idle"),
        (g("ready"), "idle"),
        (g("set"), "idle"),
        (g("finished"), "idle"),
        (g("standby"), "idle"),
        (g(penalty=5), "idle"),
        (g(stopped=True), "idle"),
        (g("initial", game_phase="timeout"), "idle"),
        (g(), "shot"),
        (g(set_play="corner_kick", kicking_team=US), "shot"),
        (g(set_play="corner_kick", kicking_team=THEM), "corner_kick"),
        (g(set_play="penalty_kick", kicking_team=THEM), "penalty_kick"),
        (g(set_play="goal_kick", kicking_team=THEM), "idle"),
        (g(set_play="kick_in", kicking_team=THEM), "kick_in"),
        (g(set_play="throw_in", kicking_team=THEM), "kick_in"),
        (g(set_play="pushing_free_kick", kicking_team=THEM), "free_kick"),
        (g(set_play="indirect_free_kick", kicking_team=THEM), "free_kick"),
        (g(game_phase="penalty_shootout", kicking_team=THEM), "shootout_kick"),
        (g(game_phase="penalty_shootout", kicking_team=US), "our_shootout_kick"),
        (g(game_phase="penalty_shootout", kicking_team=THEM, goalkeeper_number=3), "idle"),
        (g("set", game_phase="penalty_shootout", kicking_team=THEM), "idle"),
    ],
)
def test_plan_kind(game, kind):
    assert plan_kind(game) == kind


@pytest.mark.parametrize("kind", KINDS)
def test_plan_shot_places_each_kind(kind, field):
    rng = np.random.default_rng(1)
    here = Pose2D(-3.9, 0.4, 0.2)
    s = plan_shot(kind, field, rng, 7, here)
    gx = field.own_goal_line_x
    if kind == "idle":
        assert s.speed_m_s == 0.0 and s.origin.x > 0 and s.keeper_start == here
    elif kind in ("penalty_kick", "shootout_kick"):
        assert s.origin == field.penalty_mark(own=True)
        assert s.keeper_start == Pose2D(gx, 0.0, 0.0)  # feet on the goal line
        assert s.target.x == gx and abs(s.target.y) < field.goal_post_y and s.speed_m_s > 1.0
    elif kind == "corner_kick":
        assert abs(s.origin.x - gx) < 0.1 and abs(abs(s.origin.y) - field.half_width) < 0.1
    elif kind == "kick_in":
        assert abs(s.origin.y) == field.half_width and s.origin.x < 0
    elif kind == "our_shootout_kick":
        assert s.origin == field.penalty_mark(own=False) and s.speed_m_s == 0.0
        assert s.keeper_start.x == pytest.approx(s.origin.x - 1.0)
    else:
        assert s.origin.x < 0 and s.speed_m_s > 0.5
        assert s.keeper_start == here


class FakeLink:
    def __init__(self) -> None:
        self.game = g("initial")

    def begin_episode(self) -> None: ...

    def begin_cycle(self, time_s: float):
        return self.game, ()


def test_paced_link_logs_each_change_and_withdraws_a_kick_not_taken(caplog):
    fake = FakeLink()
    paced = PacedLink(fake, speed=1e6, cycle_s=1 / 30)  # type: ignore[arg-type]
    paced.kind, paced.kick_time_s = "idle", 3.0
    with caplog.at_level(logging.INFO, logger="goalie.run"):
        for k in range(10):
            paced.begin_cycle(k / 30)
        fake.game = g("playing")
        with pytest.raises(_Withdrawn):  # the ball still rests: the idle episode ends
            paced.begin_cycle(0.4)
        paced.kind, paced.kick_time_s = "shot", 1.0
        paced.begin_cycle(0.5)
        fake.game = g("playing", set_play="corner_kick", kicking_team=THEM)
        with pytest.raises(_Withdrawn):  # the shot was not kicked yet: withdrawn
            paced.begin_cycle(0.6)
        paced.kind, paced.kick_time_s = "shot", 1.0
        fake.game = g("finished")
        paced.begin_cycle(1.2)  # after the kick: the rolling ball is left alone
    lines = [r.getMessage() for r in caplog.records]
    assert len(lines) == 4  # initial, playing, corner kick, finished: one line each
    assert lines[0].endswith("game initial") and "corner_kick (theirs)" in lines[2]
    assert all(" s: game " in line for line in lines)
    assert paced.state_changes == 4


def test_describe():
    assert describe(g(game_phase="penalty_shootout", kicking_team=US)) == (
        "playing, penalty_shootout, our kick"
    )
    assert describe(g(penalty=5, secs_till_unpenalised=30)) == "playing, penalized (5, 30 s)"


@pytest.mark.parametrize("body", ["dynamic", "kinematic"])
def test_our_striker_walks_to_the_ball_and_scores_in_the_simulator(monkeypatch, body):
    """The shoot-out kick is ours: the keeper's striker walks 1 m to the ball on the far
    penalty mark and kicks it into the opponent's goal (the kick motion and the walk), on the
    NAO under physics (its walk stands, then the joint-space kick) and on the puppet."""
    import goalie.sim.game_shots as gs
    from goalie.config import Settings
    from goalie.net.builtin import ControllerState, SimGameLink
    from goalie.net.params import GameControllerParams
    from goalie.sim.session import KeeperSession, load_world

    # the dynamic NAO walks at 0.2 m/s and stands before it kicks: 1 m takes some 6 s
    monkeypatch.setattr(gs, "STRIKER_REST_S", 10.0 if body == "dynamic" else 7.0)
    st = Settings()
    st.add_override(f'sim.body="{body}"')
    s = KeeperSession(load_world(st))
    gc = Settings().load(GameControllerParams, "gamecontroller")
    link = SimGameLink(
        gc,
        lambda t: ControllerState(
            "playing", game_phase="penalty_shootout", kicking_team=gc.team_number
        ),
    )
    try:
        if s.link is not None:
            s.link.close()
        s.link = link
        shot = plan_shot("our_shootout_kick", s.world.field, np.random.default_rng(0), 3)
        r = s.run(shot, render=False)
        fallen = s.sim.imu_fallen()  # the IMU's verdict (the puppet has none)
        bx, by, _ = s.sim.ball_position().tolist()  # where the referee decided
    finally:
        s.close()
    kinds = [m for _, m in r.motions]
    # the keeper stands until its first request acts (the decision latency), then:
    assert kinds[kinds.index("walk") :][:3] == ["walk", "kick", "stand"]
    assert set(kinds[: kinds.index("walk")]) <= {"stand"}
    assert "get_up" not in kinds and not fallen  # the striker stays on its feet
    f = s.world.field
    assert bx > f.half_length and abs(by) < f.goal_post_y  # in the opponent's goal
    assert r.outcome == "scored"  # our goal, not the keeper's "save"
