"""The receiver on loopback: our team's state, duplicates, stale and wrapped packet numbers,
the silence fallback, the return packets, and nothing listening beyond the configuration."""

import logging
import math
import time
from dataclasses import replace

import pytest

from goalie.agent import CycleRecord
from goalie.config import ConfigError, Settings
from goalie.geometry.camera import CameraModel
from goalie.geometry.frames import FieldXY, Pose2D, RobotXY
from goalie.net.builtin import SimGameLink
from goalie.net.codec import ReturnData, decode_return
from goalie.net.link import GameLink
from goalie.net.params import GameControllerParams
from goalie.net.receiver import GameControllerReceiver, GameStateTracker
from goalie.representations.behavior import BehaviorOutput, HeadRequest, MotionRequest
from goalie.representations.modeling import BallModel, RobotPoseEstimate, ShotPrediction
from goalie.representations.perception import Percepts
from goalie.representations.sensor import JointAngles, SensorFrame
from tests.net.helpers import gc_v18, loopback_socket

SRC = ("127.0.0.1", 40000)


@pytest.fixture
def params() -> GameControllerParams:
    p = Settings().load(GameControllerParams, "gamecontroller")
    return replace(p, bind_address="127.0.0.1", port=0, team=replace(p.team, enabled=False))


def test_packet_maps_to_our_game_state(params):
    tr = GameStateTracker(params, 7, 3)
    raw = gc_v18(1, state=1, set_play=1, teams=(5, 7), kicking_team=7, secs_remaining=321)
    assert tr.accept(raw, SRC, 0.0)
    g = tr.current(0.1)
    assert g.from_controller and g.state == "ready" and g.set_play == "goal_kick"
    assert g.team_number == 7 and g.our_kick and g.secs_remaining == 321
    assert g.field_player_colour == 1 and g.goalkeeper_colour == 3  # second team's colours
    # Our penalty (player 3 of team 5 is penalised, not us on team 7).
    tr2 = GameStateTracker(params, 5, 3)
    tr2.accept(gc_v18(1, penalty=(3, 5, 25)), SRC, 0.0)
    g2 = tr2.current(0.0)
    assert g2.penalized and g2.penalty == 5 and g2.secs_till_unpenalised == 25


def test_other_team_duplicate_stale_and_wrap(params):
    tr = GameStateTracker(params, 5, 1)
    assert not tr.accept(gc_v18(0, teams=(8, 9)), SRC, 0.0)
    assert tr.rejected["other_team"] == 1
    assert tr.accept(gc_v18(254, state=0), SRC, 0.0)
    assert not tr.accept(gc_v18(254, state=3), SRC, 0.1)
    assert tr.rejected["duplicate"] == 1
    assert tr.accept(gc_v18(255, state=1), SRC, 0.2)
    assert tr.accept(gc_v18(0, state=2), SRC, 0.3)  # wraps
    assert tr.current(0.3).state == "set"
    assert not tr.accept(gc_v18(250, state=0), SRC, 0.4)  # older: stale
    assert tr.rejected["stale"] == 1 and tr.current(0.4).state == "set"


def test_resync_after_controller_restart(params):
    tr = GameStateTracker(params, 5, 1)
    tr.accept(gc_v18(200), SRC, 0.0)
    n = params.resync_after_stale
    for i in range(n - 1):
        assert not tr.accept(gc_v18(100 + i, state=1), SRC, 0.1 * (i + 1))
    assert tr.accept(gc_v18(100 + n - 1, state=1), SRC, 0.1 * n)
    assert tr.current(0.1 * n).state == "ready"


@pytest.mark.parametrize(
    ("packet", "want_state", "want_penalty"),
    [(dict(state=2), "set", 0), (dict(state=3, penalty=(1, 5, 30)), "playing", 5)],
)
def test_a_silent_controller_keeps_the_last_state_and_penalty(
    params, caplog, packet, want_state, want_penalty
):
    """No fallback to 'playing' after 3 s: SET stays SET, a penalised robot stays penalised."""
    tr = GameStateTracker(params, 5, 1)
    assert tr.current(0.0).state == "playing" and not tr.current(0.0).from_controller
    with caplog.at_level(logging.INFO, logger="goalie.net"):
        tr.accept(gc_v18(3, **packet), SRC, 1.0)
        assert tr.current(1.0 + params.silence_timeout_s - 0.1).from_controller
        for k in range(100):  # 30 s of silence
            g = tr.current(1.0 + params.silence_timeout_s + 0.1 + 0.3 * k)
            assert (g.state, g.penalty) == (want_state, want_penalty)
            assert not g.from_controller and not tr.heard
    assert "heard" in caplog.text and caplog.text.count("keeping the last state") == 1
    assert "no GameController heard" not in caplog.text
    # After the silence any packet number is accepted again.
    assert tr.accept(gc_v18(1, state=0), SRC, 40.0)
    assert tr.current(40.0).state == "initial" and tr.current(40.0).from_controller


def test_garbage_on_the_socket_is_counted_not_raised(params):
    rx = GameControllerReceiver(params, 5, 1)
    tx = loopback_socket()
    try:
        assert rx.address[0] == "127.0.0.1"
        for junk in (b"", b"RGme", gc_v18(1)[:100], gc_v18(1) + b"\0", b"\xff" * 118):
            tx.sendto(junk, rx.address)
        tx.sendto(gc_v18(9, state=4), rx.address)
        deadline = time.monotonic() + 1.0
        while rx.tracker.accepted == 0 and time.monotonic() < deadline:
            g = rx.poll(0.0)
        assert g.state == "finished"
        assert sum(rx.tracker.rejected.values()) == 5
        assert rx.tracker.rejected["truncated"] == 3
    finally:
        rx.close()
        tx.close()


def record(pose: Pose2D, ball_seen_s: float) -> CycleRecord:
    ball = BallModel(
        RobotXY(1.5, -0.2), (0.0, 0.0), ((0.0,) * 4,) * 4, FieldXY(0, 0), (0, 0), ball_seen_s, True
    )
    return CycleRecord(
        0.0,
        Percepts(0.0),
        RobotPoseEstimate(pose, ((0.0,) * 3,) * 3, True),
        ball,
        ShotPrediction(False, False, math.nan, 0.1, math.inf, 0.0),
        BehaviorOutput(MotionRequest("stand"), HeadRequest(0.0, 0.3)),
    )


def frame(t: float, fallen: bool = False) -> SensorFrame:
    from goalie.geometry.camera import CameraIntrinsics
    from goalie.geometry.transforms import Transform3

    cam = CameraModel(CameraIntrinsics(640, 480, 550.0, 550.0, 320.0, 240.0), Transform3.identity())
    return SensorFrame(t, JointAngles(0.0, 0.0), None, cam, Pose2D(0, 0, 0), fallen)


def test_return_packets_unicast_at_1hz_never_nan(params):
    ctl = loopback_socket()
    ctl.settimeout(1.0)
    link = GameLink(replace(params, return_port=ctl.getsockname()[1]), 5, 2)
    try:
        # Nothing is sent before a controller is heard.
        link.begin_cycle(0.0)
        link.end_cycle(frame(0.0), record(Pose2D(-4.0, 0.5, 0.1), 0.0))
        assert link.returns_sent == 0
        ctl.sendto(gc_v18(1), link.receiver.address)
        deadline = time.monotonic() + 1.0
        while not link.receiver.tracker.heard and time.monotonic() < deadline:
            link.begin_cycle(0.0)
        sent_times = []
        for i in range(31):  # 0.0 .. 1.5 s at 20 Hz
            t = i * 0.05
            link.begin_cycle(t)  # the controller stays heard (silence timeout 3 s)
            n = link.returns_sent
            pose = Pose2D(math.nan, -1200.0, 0.25) if i == 0 else Pose2D(-4.0, 0.5, 0.25)
            link.end_cycle(frame(t, fallen=True), record(pose, t - 0.4))
            if link.returns_sent > n:
                sent_times.append(t)
        assert sent_times == [0.0, 1.0]
        first = decode_return(ctl.recvfrom(64)[0])
        second = decode_return(ctl.recvfrom(64)[0])
        assert isinstance(first, ReturnData) and isinstance(second, ReturnData)
        assert (first.team_number, first.player_number, first.fallen) == (5, 2, 1)
        assert first.pose_x_mm == 0.0  # NaN sanitised
        assert second.pose_x_mm == pytest.approx(-4000.0)
        assert second.pose_theta_rad == pytest.approx(0.25)
        assert second.ball_age_s == pytest.approx(0.4, abs=1e-5)
        assert (second.ball_x_mm, second.ball_y_mm) == pytest.approx((1500.0, -200.0))
    finally:
        link.close()
        ctl.close()


def test_nothing_listens_beyond_the_configuration(params):
    from tests.net.test_team import free_port

    team = replace(params.team, enabled=True, bind_port=free_port(), destination_port=0)
    link = GameLink(replace(params, team=team), 5, 1)
    sim = SimGameLink(Settings().load(GameControllerParams, "gamecontroller"))
    try:
        socks = [link.receiver.sock, sim.link.receiver.sock, sim.controller.sock]
        assert link.team is not None
        socks.append(link.team.sock)
        assert link.team.destination == ("127.0.0.1", 10005)  # 10000 + team number
        for s in socks:
            assert s.getsockname()[0] == "127.0.0.1"
        assert sim.link.team is None  # no fixed port in simulation
    finally:
        link.close()
        sim.close()


@pytest.mark.parametrize("key", ["bind_address", "team.destination"])
def test_addresses_must_be_literal(key):
    s = Settings()
    s.add_override(f'gamecontroller.{key}="localhost"')
    with pytest.raises(ConfigError, match="not an IPv4 address"):
        s.load(GameControllerParams, "gamecontroller")


def test_never_heard_is_logged_once(params, caplog):
    tr = GameStateTracker(params, 5, 1)
    with caplog.at_level(logging.INFO, logger="goalie.net"):
        for i in range(100):
            assert tr.current(0.1 * i) == tr.fallback
    assert caplog.text.count("no GameController heard") == 1
