"""Game states drive the keeper in the simulator, through the real UDP path on loopback
(built-in controller: encode -> socket -> receiver -> SensorFrame.game_state -> agent)."""

import itertools
import math

import pytest

from goalie.config import Settings
from goalie.geometry.frames import FieldXY, Pose2D
from goalie.net.builtin import ControllerState, SimGameLink
from goalie.net.params import GameControllerParams
from goalie.sim.session import KeeperSession, load_world
from goalie.sim.shots import ShotSpec

HOME = (-4.25, 0.0)


@pytest.fixture(scope="module")
def session():
    s = KeeperSession(load_world(Settings()))
    yield s
    s.close()


def run_scripted(session, script, shot, settings=None):
    gc = (settings or Settings()).load(GameControllerParams, "gamecontroller")
    old = session.link
    link = SimGameLink(gc, script)
    session.link = link
    traces = []
    try:
        res = session.run(shot, render=False, on_cycle=lambda f, r: traces.append((f, r)))
    finally:
        session.link = old
        link.close()
    return res, traces, link


def positions(res, t0, t1):
    return [(x, y) for t, x, y in res.keeper_track if t0 <= t < t1]


def test_initial_ready_set_playing(session):
    def script(t):
        if t < 1.0:
            return ControllerState("initial")
        if t < 3.0:
            return ControllerState("ready")
        if t < 4.0:
            return ControllerState("set")
        return ControllerState("playing")

    shot = ShotSpec(FieldXY(-2.0, 0.5), FieldXY(-4.5, 0.2), 1.5, 5.0, 3, Pose2D(-4.0, 0.8, 0.0))
    res, traces, link = run_scripted(session, script, shot)
    names = [s for _, s in res.game_states]
    assert names == ["initial", "ready", "set", "playing"]
    times = dict((s, t) for t, s in res.game_states)
    # Packets at 2 Hz: each change reaches the keeper within one send period (+ one cycle).
    for state, t in (("ready", 1.0), ("set", 3.0), ("playing", 4.0)):
        assert t - 1e-9 <= times[state] <= t + 0.5 + 0.05
    # Every cycle went through the socket: packets accepted, none dropped.
    assert link.link.receiver.tracker.accepted >= 10 and not link.rejected
    assert all(r.game.from_controller for _, r in traces)
    # initial: stands where it was put.
    start = positions(res, 0.0, times["ready"])
    assert max(math.dist(p, start[0]) for p in start) < 0.01  # the dynamic body settles a few mm
    assert all(
        r.behavior.trace[:2] == ("GameControl:initial", "stand") for f, r in traces if f.time_s < 1
    )
    # ready: walks towards the keeper's start position (sideways walk <= 0.15 m/s).
    ready = positions(res, times["ready"], times["set"])
    dists = [math.dist(p, HOME) for p in ready]
    assert dists[-1] < dists[0] - 0.12  # the dynamic walk shifts its weight first
    assert all(b <= a + 0.02 for a, b in itertools.pairwise(dists))  # the steps' sway
    # set: stands still (after the walk has slowed down).
    still = positions(res, times["set"] + 0.4, times["playing"])
    assert max(math.dist(p, still[0]) for p in still) < 0.03  # the last step's feet settling
    # playing: the keeper behaviour runs.
    assert any(r.behavior.trace[0] == "GameControl:playing" for f, r in traces if f.time_s > 4.6)
    # The keeper answered with return packets (1 Hz) to the built-in controller.
    assert len(link.controller.returns) >= 4 and not link.controller.rejected


def test_penalized_stands_then_plays(session):
    def script(t):
        return ControllerState("playing", penalty=5 if t < 2.0 else 0, secs_till_unpenalised=3)

    shot = ShotSpec(FieldXY(-2.5, 0.0), FieldXY(-4.5, 0.5), 1.8, 3.0, 4, Pose2D(-4.25, -0.5, 0.0))
    res, traces, _ = run_scripted(session, script, shot)
    assert [s for _, s in res.game_states] == ["penalized", "playing"]
    t_back = res.game_states[1][0]
    assert 2.0 - 1e-9 <= t_back <= 2.6
    held = positions(res, 0.0, t_back)
    assert max(math.dist(p, held[0]) for p in held) < 0.01  # the dynamic body settles a few mm
    assert all(r.behavior.trace[1] == "stand" for f, r in traces if f.time_s < t_back)
    # Re-entered: it moves again (towards the ball's side / home) once unpenalised.
    after = positions(res, t_back, t_back + 1.5)
    assert math.dist(after[-1], held[-1]) > 0.05


def test_penalty_shootout_phase_reaches_the_keeper(session):
    def script(t):
        # The other team (the built-in controller's opponent, team 2) kicks; we keep goal.
        return ControllerState(
            "playing", game_phase="penalty_shootout", set_play="penalty_kick", kicking_team=2
        )

    shot = ShotSpec(FieldXY(-3.2, 0.0), FieldXY(-4.5, 0.3), 1.8, 0.5, 5)
    _, traces, _ = run_scripted(session, script, shot)
    assert all(r.game.game_phase == "penalty_shootout" for _, r in traces)
    assert all(r.game.set_play == "penalty_kick" for _, r in traces)
    assert traces[-1][1].behavior.trace[0] == "GameControl:penalty_keeper"


def test_hsl_scenario_uses_packet_v19():
    settings = Settings(scenario="hsl-small")
    s = KeeperSession(load_world(settings))
    try:
        assert s.link is not None
        assert s.link.controller.params.builtin.version == 19
        assert s.link.link.params.team.max_payload_bytes == 512

        def script(t):
            return ControllerState("set" if t < 0.5 else "playing", stopped=t < 0.5)

        shot = ShotSpec(FieldXY(-3.0, 0.0), FieldXY(-4.5, 0.0), 1.5, 1.0, 6)
        res, traces, link = run_scripted(s, script, shot, settings)
        assert [n for _, n in res.game_states] == ["set", "playing"]
        assert traces[0][1].game.stopped and not traces[-1][1].game.stopped
        assert link.link.receiver.tracker.packet.version == 19
    finally:
        s.close()


def test_every_session_goes_through_the_socket(session):
    """`goalie sim` / `goalie demo` use KeeperSession: its built-in controller's packets are
    decoded by the receiver, and the keeper's return packets reach the controller."""
    from goalie.net.builtin import SimGameLink

    link = session.link
    assert isinstance(link, SimGameLink)
    before = link.link.receiver.tracker.accepted
    shot = ShotSpec(FieldXY(-3.0, 0.3), FieldXY(-4.5, -0.2), 1.6, 1.0, 8)
    res = session.run(shot, render=False)
    assert link.link.receiver.tracker.accepted - before >= 3
    assert [s for _, s in res.game_states] == ["playing"]
    link.controller.read_returns()
    assert link.controller.returns_received >= 2 and not link.controller.rejected
    r = link.controller.returns[-1]
    assert r.team_number == 1 and r.player_number == 1 and r.fallen in (0, 1)
