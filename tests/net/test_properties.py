"""Hostile input: every decoder takes any bytes (random, truncated, oversized, mutated valid
packets) and returns a packet or a `Rejected`, never raises. 10 000 cases each, pure decoding."""

import math

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from goalie.net.codec import (
    GameControlData,
    Rejected,
    ReturnData,
    decode_game_control,
    decode_return,
    encode_game_control,
)
from goalie.net.team_message import TeamMessage, decode_team_message
from tests.net.helpers import gc_v18
from tests.net.test_codec import return_vector, v19_vector
from tests.net.test_team import team_vector

FAST = settings(
    max_examples=10_000,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    database=None,
)


def mutated(valid: bytes) -> st.SearchStrategy[bytes]:
    """A valid packet with up to 4 bytes overwritten, sometimes cut short or extended. One
    cheap draw: byte pairs (position, value), an odd last byte sets the length."""
    n = len(valid)

    def apply(script: bytes) -> bytes:
        b = bytearray(valid)
        for k in range(0, len(script) - 1, 2):
            b[script[k] * n // 256] = script[k + 1]
        if len(script) % 2 == 0:
            return bytes(b)
        length = script[-1] * (n + 4) // 256
        return bytes(b[:length]) + b"\x00" * max(0, length - n)

    return st.binary(max_size=9).map(apply)


def any_bytes(*valid: bytes) -> st.SearchStrategy[bytes]:
    return st.one_of(st.binary(max_size=256), *[mutated(v) for v in valid])


@FAST
@given(any_bytes(gc_v18(17, penalty=(1, 5, 10)), v19_vector()))
def test_gc_decoder_never_raises(data):
    r = decode_game_control(data)
    assert isinstance(r, GameControlData | Rejected)
    if isinstance(r, GameControlData):
        assert len(data) == {18: 118, 19: 198}[r.version]
        assert encode_game_control(r) == data  # accepted packets are exactly understood


@FAST
@given(any_bytes(return_vector()))
def test_return_decoder_never_raises(data):
    r = decode_return(data)
    assert isinstance(r, ReturnData | Rejected)
    if isinstance(r, ReturnData):
        assert r.fallen in (0, 1) and 1 <= r.player_number <= 20
        assert all(
            math.isfinite(v)
            for v in (r.pose_x_mm, r.pose_y_mm, r.pose_theta_rad, r.ball_age_s, r.ball_x_mm)
        )


@FAST
@given(any_bytes(team_vector()))
def test_team_decoder_never_raises(data):
    r = decode_team_message(data)
    assert isinstance(r, TeamMessage | Rejected)
    if isinstance(r, TeamMessage):
        assert 1 <= r.player_number <= 20
        assert abs(r.pose.theta) <= math.pi + 1e-3
        assert r.ball_position is None or math.isfinite(r.ball_position.x)


@settings(max_examples=300, deadline=None, database=None)
@given(
    st.lists(
        st.tuples(
            any_bytes(gc_v18(3), gc_v18(4, teams=(9, 5)), v19_vector()),
            st.floats(0.0, 20.0, allow_nan=False),
        ),
        max_size=30,
    )
)
def test_tracker_takes_any_datagram_sequence(seq):
    from goalie.config import Settings
    from goalie.net.params import GameControllerParams
    from goalie.net.receiver import GameStateTracker

    tr = GameStateTracker(Settings().load(GameControllerParams, "gamecontroller"), 5, 1)
    for data, t in sorted(seq, key=lambda x: x[1]):
        tr.accept(data, ("127.0.0.1", 3838), t)
        g = tr.current(t)
        assert g.state in ("initial", "ready", "set", "playing", "finished", "standby")
    assert tr.accepted + sum(tr.rejected.values()) == len(seq)


def test_hostile_packet_fuzzer_finds_no_crash():
    """A short run of the fuzzer (scripts/fuzz_packets.py runs 100 000 per decoder)."""
    from goalie.net.fuzz import run_fuzz

    rep = run_fuzz(2000, seed=1)
    assert sum(rep.crashes.values()) == 0, rep.first_crash
    for name in ("gc_v18", "gc_v19", "return", "team"):
        assert rep.fed[name] == 2000
        assert rep.decoded[name] > 50  # mutations that keep a valid packet: decoded
        assert len(rep.reasons[name]) >= 3  # and many ways to be rejected
    assert rep.fed["tracker"] == 4000
