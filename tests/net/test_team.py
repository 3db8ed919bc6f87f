"""Team messages: hand-built vectors, loopback exchange, budget, and the team ball."""

import math
import socket
from dataclasses import replace

import pytest

from goalie.config import Settings
from goalie.geometry.frames import FieldXY, Pose2D, RobotXY
from goalie.modeling.team_ball import TeamBallParams, team_ball
from goalie.net.codec import Rejected, decode_game_control
from goalie.net.params import GameControllerParams
from goalie.net.team_comm import BudgetTracker, TeamComm, send_interval_s
from goalie.net.team_message import (
    TEAM_MESSAGE_SIZE,
    TeamMessage,
    decode_team_message,
    encode_team_message,
    to_teammate,
)
from goalie.representations.modeling import BallModel
from goalie.representations.team import Teammate
from tests.net.helpers import gc_v18, u16


def team_vector() -> bytes:
    b = bytearray(30)
    b[0:2] = b"GK"
    b[2] = 1  # format version
    b[3] = 5  # team
    b[4] = 2  # player
    b[5] = 3  # role: striker
    b[6] = 7  # intent: play_ball
    b[7] = 0b0110  # ball seen, pose confident
    b[8:10] = u16(513)  # sequence
    b[10:12] = u16(-1000)  # pose x mm
    b[12:14] = u16(2500)  # pose y mm
    b[14:16] = u16(-15708)  # theta 1e-4 rad
    b[16:18] = u16(-3000)  # ball x mm
    b[18:20] = u16(400)  # ball y mm
    b[20:22] = u16(-1200)  # ball vx mm/s
    b[22:24] = u16(0)  # ball vy
    b[24:26] = u16(250)  # ball age ms
    b[26:28] = u16(-2900)  # intent target
    b[28:30] = u16(350)
    return bytes(b)


def message() -> TeamMessage:
    return TeamMessage(
        team_number=5,
        player_number=2,
        role="striker",
        intent="play_ball",
        sequence=513,
        pose=Pose2D(-1.0, 2.5, -1.5708),
        pose_confident=True,
        fallen=False,
        penalized=False,
        ball_position=FieldXY(-3.0, 0.4),
        ball_velocity=(-1.2, 0.0),
        ball_age_s=0.25,
        intent_target=FieldXY(-2.9, 0.35),
    )


def test_size_fits_spl_limit():
    assert TEAM_MESSAGE_SIZE == 30 <= 128


def test_team_message_round_trip_is_byte_exact():
    m = decode_team_message(team_vector())
    assert isinstance(m, TeamMessage)
    assert m.role == "striker" and m.intent == "play_ball" and m.sequence == 513
    assert m.pose.x == pytest.approx(-1.0) and m.pose.theta == pytest.approx(-1.5708)
    assert m.ball_position == FieldXY(-3.0, 0.4)
    assert m.ball_velocity == (-1.2, 0.0) and m.ball_age_s == pytest.approx(0.25)
    assert encode_team_message(m) == team_vector()
    assert encode_team_message(message()) == team_vector()


def test_nan_and_huge_values_are_sanitised():
    m = replace(
        message(),
        pose=Pose2D(math.nan, 1e6, math.inf),
        ball_position=FieldXY(math.nan, 0.0),
        ball_age_s=math.nan,
    )
    back = decode_team_message(encode_team_message(m))
    assert isinstance(back, TeamMessage)
    assert back.pose.x == 0.0 and back.pose.y == pytest.approx(32.767)
    assert back.ball_position is None and back.ball_age_s == math.inf


@pytest.mark.parametrize(
    ("offset", "value", "reason"),
    [(0, b"XK", "header"), (2, b"\x02", "version"), (4, b"\x00", "player"), (5, b"\x09", "role"),
     (6, b"\x08", "intent"), (7, b"\x10", "flags"), (14, u16(31417), "angle")],
)  # fmt: skip
def test_bad_team_messages_rejected(offset, value, reason):
    b = bytearray(team_vector())
    b[offset : offset + len(value)] = value
    assert decode_team_message(bytes(b)) == Rejected(reason)


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture
def gc_params() -> GameControllerParams:
    return replace(
        Settings().load(GameControllerParams, "gamecontroller"), bind_address="127.0.0.1"
    )


def pair(gc_params):
    pa, pb = free_port(), free_port()
    ta = replace(gc_params.team, bind_port=pa, destination_port=pb)
    tb = replace(gc_params.team, bind_port=pb, destination_port=pa)
    return TeamComm(ta, "127.0.0.1", 5, 1), TeamComm(tb, "127.0.0.1", 5, 2)


def test_teammates_exchange_on_loopback(gc_params):
    keeper, mate = pair(gc_params)
    try:
        assert keeper.address[0] == "127.0.0.1" and mate.address[0] == "127.0.0.1"
        assert mate.send(10.0, message())
        # Garbage, another team's and our own messages are dropped and counted.
        raw = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        raw.sendto(b"\x00" * 7, keeper.address)
        raw.sendto(encode_team_message(replace(message(), team_number=6)), keeper.address)
        raw.sendto(encode_team_message(replace(message(), player_number=1)), keeper.address)
        raw.close()
        import time

        deadline = time.monotonic() + 1.0
        mates: tuple[Teammate, ...] = ()
        while not mates and time.monotonic() < deadline:
            mates = keeper.receive(10.1)
        assert len(mates) == 1 and mates[0].player_number == 2
        assert mates[0].ball_seen_time_s == pytest.approx(10.1 - 0.25)
        for _ in range(20):
            keeper.receive(10.1)
        assert keeper.rejected == {"truncated": 1, "other_team": 1, "own": 1}
        # A silent teammate is forgotten after keep_s.
        assert keeper.receive(10.1 + gc_params.team.keep_s + 0.1) == ()
    finally:
        keeper.close()
        mate.close()


def test_oversized_payload_is_never_sent(gc_params):
    keeper, mate = pair(gc_params)
    try:
        keeper.params = replace(keeper.params, max_payload_bytes=16)
        assert not keeper.send(0.0, message())
        assert keeper.rejected["oversized_own"] == 1 and keeper.sent == 0
    finally:
        keeper.close()
        mate.close()


def test_budget_gives_a_conservative_rate(gc_params):
    tp = gc_params.team
    # 1200 messages, 7 players, first half with 600 s left: the whole team must fit.
    p = decode_game_control(gc_v18(budget=1200, secs_remaining=600, first_half=1))
    b = BudgetTracker()
    assert b.interval_s(tp) == math.inf  # no controller, no sending
    b.update(p, 5, tp)
    interval = b.interval_s(tp)
    left = 600 + tp.half_duration_s + tp.time_margin_s
    assert interval == pytest.approx(left * 7 / (1200 - tp.budget_reserve))
    # Sending at that rate, all 7 players together stay within the budget with the reserve.
    assert 7 * (left / interval) <= 1200 - tp.budget_reserve + 1e-9
    # What we sent since the packet counts; a new figure from the controller resets it.
    b.sent_since_packet = 100
    assert b.interval_s(tp) > interval
    b.update(decode_game_control(gc_v18(budget=1100)), 5, tp)
    assert b.sent_since_packet == 0
    # Budget at the reserve: never send.
    assert send_interval_s(tp.budget_reserve, 100.0, 7, tp) == math.inf
    assert send_interval_s(5000, 1.0, 1, tp) == tp.min_interval_s


def test_may_send_only_when_playing_with_budget(gc_params):
    keeper, mate = pair(gc_params)
    try:
        assert not keeper.may_send(0.0, playing=True)  # budget unknown
        keeper.budget.update(decode_game_control(gc_v18()), 5, gc_params.team)
        assert keeper.may_send(0.0, playing=True)
        assert not keeper.may_send(0.0, playing=False)
        keeper.send(0.0, message())
        assert not keeper.may_send(0.5, playing=True)
        assert keeper.may_send(keeper.budget.interval_s(gc_params.team) + 0.01, playing=True)
    finally:
        keeper.close()
        mate.close()


def ball(valid: bool) -> BallModel:
    return BallModel(
        RobotXY(1.0, 0.0), (0.0, 0.0), ((0.0,) * 4,) * 4, FieldXY(-3.0, 0.0), (0.0, 0.0), 5.0, valid
    )


def test_team_ball_only_without_own_ball():
    params = Settings().load(TeamBallParams, "team_ball")
    m = decode_team_message(team_vector())
    assert isinstance(m, TeamMessage)
    mate = to_teammate(m, received_time_s=10.0)
    me = Pose2D(-4.25, 0.0, 0.0)
    own = ball(True)
    assert team_ball(own, [mate], me, 10.0, params) is own
    got = team_ball(ball(False), [mate], me, 10.0, params)
    assert got.valid
    # Seen 0.25 s before, rolling at 1.2 m/s towards our goal, decelerating at 0.3 m/s^2.
    d = 1.2 * 0.25 - 0.5 * 0.3 * 0.25**2
    assert got.field_position.x == pytest.approx(-3.0 - d)
    assert got.position.x == pytest.approx(-3.0 - d + 4.25)
    assert got.field_velocity[0] == pytest.approx(-1.2 + 0.3 * 0.25)
    # Too old: no team ball.
    stale = team_ball(ball(False), [mate], me, 10.0 + params.max_age_s + 0.1, params)
    assert not stale.valid
    fallen = replace(mate, fallen=True)
    assert not team_ball(ball(False), [fallen], me, 10.0, params).valid


class _Blind:
    """A perception that never sees anything."""

    def step(self, frame):
        from goalie.representations.perception import Percepts

        return Percepts(frame.time_s)

    def reset(self):
        pass


def test_agent_takes_the_team_ball_when_blind(settings, field, nao):
    from goalie.agent import Agent
    from tests.net.test_receiver import frame

    agent = Agent(settings, field, nao, _Blind(), Pose2D(-4.25, 0.0, 0.0))
    m = decode_team_message(team_vector())
    assert isinstance(m, TeamMessage)
    mate = to_teammate(m, received_time_s=1.0)
    alone = agent.cycle(frame(1.0))
    assert not alone.ball.valid
    f = replace(frame(1.0), teammates=(mate,))
    rec = agent.cycle(f)
    assert rec.ball.valid
    assert rec.ball.field_position.x == pytest.approx(-3.0 - (1.2 * 0.25 - 0.15 * 0.25**2))
    # The keeper reacts to it: it tracks the team ball with the head.
    assert rec.behavior.trace[-1] == "track_ball"
