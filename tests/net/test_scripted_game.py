"""A scripted game of both protocols (SPL v18, HSL v19) driven by our own packet writer over UDP
on loopback into the receiver, and the keeper's behaviour checked in every state: initial,
standby, ready, set, playing, finished, penalties, a timeout, set plays of both teams, the HSL
stop, a shoot-out with both roles (and with another player named goalkeeper), and a silence."""

import socket
import time
from dataclasses import dataclass, replace

import pytest

from goalie.config import Settings
from goalie.geometry.frames import Pose2D
from goalie.net.codec import (
    KICKING_TEAM_NONE,
    MAX_NUM_PLAYERS,
    GameControlData,
    RobotInfo,
    TeamInfo,
    encode_game_control,
    game_phase_code,
    set_play_code,
    state_code,
)
from goalie.net.params import GameControllerParams
from goalie.net.receiver import GameControllerReceiver
from goalie.representations.behavior import DefenceDecision
from goalie.representations.game import GameState
from tests.behavior.keeper_helpers import HOME, FakePolicy, ball_at, inputs, make_keeper

US, THEM, ME = 5, 7, 1
LINE = Pose2D(-4.5, 0.0, 0.0)
DIVES = ("dive_left", "dive_right", "squat", "plant")
WALK_OR_STAND = ("walk", "stand", "sidestep")


@dataclass(frozen=True)
class Step:
    """One scripted controller announcement and what the keeper must do."""

    state: str
    root: str
    """GameControl's state."""
    motion: tuple[str, ...]
    """Allowed motion kinds in every cycle of the step."""
    phase: str = "normal"
    set_play: str = "none"
    kicking: int | None = None
    penalty: int = 0
    stopped: bool = False
    goalkeeper: int = ME
    pose: Pose2D = HOME
    shot: bool = False
    """A ball rolls at the goal from 1 m during the step."""
    sub: str = ""
    """Expected second trace entry at the end of the step ('' = unchecked)."""


def packet(version: int, n: int, s: Step) -> bytes:
    ours = [RobotInfo()] * MAX_NUM_PLAYERS
    ours[ME - 1] = RobotInfo(s.penalty, 20 if s.penalty else 0)
    us = TeamInfo(US, 0, 2, s.goalkeeper, message_budget=1000, players=tuple(ours))
    them = TeamInfo(THEM, 1, 3, 1, message_budget=1000)
    return encode_game_control(
        GameControlData(
            version=version,
            packet_number=n % 256,
            players_per_team=7 if version == 18 else 4,
            competition_phase=0,
            competition_type=0,
            stopped=s.stopped,
            game_phase=game_phase_code(s.phase),
            state=state_code(version, s.state),
            set_play=set_play_code(version, s.set_play),
            first_half=True,
            kicking_team=KICKING_TEAM_NONE if s.kicking is None else s.kicking,
            secs_remaining=300,
            secondary_time=0,
            teams=(them, us) if n % 2 else (us, them),  # either side of the field
        )
    )


def common_steps(free_kick: str) -> list[Step]:
    walk_or_stand = ("walk", "stand", "sidestep")
    return [
        Step("initial", "initial", ("stand",)),
        Step("ready", "ready", ("walk",), pose=Pose2D(-3.0, -2.0, 1.0)),
        Step("set", "set", ("stand",)),
        Step("playing", "playing", walk_or_stand),
        Step("playing", "playing", DIVES + walk_or_stand, shot=True),
        Step("playing", "penalized", ("stand",), penalty=5),
        # Their free kick: the keeper plays on (may dive) but never goes for the ball.
        Step("playing", "playing", walk_or_stand, set_play=free_kick, kicking=THEM),
        Step("playing", "playing", walk_or_stand, set_play="goal_kick", kicking=THEM),
        Step("playing", "playing", walk_or_stand, set_play="corner_kick", kicking=US),
        # Their penalty kick in the game: to the goal line, then the penalty keeper.
        Step("ready", "ready", ("walk",), set_play="penalty_kick", kicking=THEM),
        Step("set", "set", ("stand",), set_play="penalty_kick", kicking=THEM, pose=LINE),
        Step(
            "playing", "penalty_keeper", ("stand",), set_play="penalty_kick", kicking=THEM,
            pose=LINE, sub="PenaltyKeeper:wait",
        ),
        Step("initial", "timeout", ("stand",), phase="timeout"),
        Step("finished", "finished", ("stand",)),
        # The shoot-out: waiting, keeping (the shot comes: a dive), kicking, not named keeper.
        Step("set", "shootout_wait", ("stand",), phase="penalty_shootout", kicking=THEM, pose=LINE),
        Step(
            "playing", "penalty_keeper", ("stand", "dive_left", "dive_right", "squat"),
            phase="penalty_shootout", kicking=THEM, pose=LINE, shot=True,
        ),
        Step(
            "playing", "penalty_striker", ("walk",), phase="penalty_shootout", kicking=US,
            pose=Pose2D(2.2, 0.0, 0.0), sub="PenaltyStriker:approach",
        ),
        Step(
            "playing", "shootout_wait", ("stand",), phase="penalty_shootout", kicking=THEM,
            goalkeeper=2, pose=LINE, shot=True,
        ),
    ]  # fmt: skip


SCRIPTS = {
    18: [
        *common_steps("pushing_free_kick"),
        Step("standby", "initial", ("stand",)),
        Step("playing", "playing", ("walk", "stand", "sidestep"), set_play="kick_in", kicking=THEM),
    ],
    19: [
        *common_steps("direct_free_kick"),
        # HSL stop: frozen, whatever the ball does; then set plays without a ready phase.
        Step("playing", "stopped", ("stand",), stopped=True, shot=True),
        Step("playing", "stopped", ("stand",), stopped=True, set_play="throw_in", kicking=THEM),
        Step("playing", "playing", WALK_OR_STAND, set_play="throw_in", kicking=THEM),
        Step(
            "playing", "playing", ("walk", "stand", "sidestep"),
            set_play="indirect_free_kick", kicking=THEM,
        ),
    ],
}  # fmt: skip


@pytest.mark.parametrize("version", [18, 19])
def test_scripted_game(settings, field, nao, version):
    gc = replace(
        Settings().load(GameControllerParams, "gamecontroller"), bind_address="127.0.0.1", port=0
    )
    rx = GameControllerReceiver(gc, US, ME)
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    policy = FakePolicy(DefenceDecision("dive_left"))
    keeper = make_keeper(settings, field, nao, policy)
    t, n = 0.0, 0
    seen: list[str] = []
    try:
        for s in SCRIPTS[version]:
            n += 1
            tx.sendto(packet(version, n, s), rx.address)
            deadline = time.monotonic() + 2.0
            while rx.tracker.accepted < n and time.monotonic() < deadline:
                time.sleep(0.002)
                g = rx.poll(t)
            g = rx.poll(t)
            assert rx.tracker.accepted == n, (s, dict(rx.tracker.rejected))
            assert g.stopped == (s.stopped and version == 19)
            out = None
            kinds = []
            for k in range(15):  # half a second per step
                t += 1 / 30
                ball = None
                if s.shot:
                    ball = ball_at(s.pose, (1.0 - 2.0 * k / 30, 0.1), (-2.0, 0.5), seen_s=t)
                elif s.root in ("penalty_striker",):
                    ball = ball_at(s.pose, (1.0, 0.0), seen_s=t)
                elif s.set_play != "none" and s.kicking == THEM and s.root == "playing":
                    ball = ball_at(s.pose, (0.4, 0.0), seen_s=t)  # resting near its feet
                out = keeper.step(inputs(t, s.pose, ball, game=rx.poll(t)))
                kinds.append(out.motion.kind)
                assert out.trace[0] == f"GameControl:{s.root}", (version, s, out.trace)
                assert out.motion.kind in s.motion, (version, s, out.motion)
                if s.set_play != "none" and s.kicking == THEM and s.root == "playing":
                    assert keeper.state not in ("MovingToTheBall", "ClearingBall")
                    assert out.motion.kind != "kick"
            assert out is not None
            if s.sub:
                assert out.trace[1] == s.sub, (version, s, out.trace)
            if s.shot and s.root == "penalty_keeper":
                assert "dive_left" in kinds  # the ball crosses at y > 0
            if s.shot and s.root not in ("playing", "penalty_keeper"):
                assert not set(kinds) & set(DIVES)  # stopped, not our kick: no dive
            seen.append(s.root)
            t += 0.5
        # Silence after SET: the keeper stays in SET (no fallback to playing).
        last = Step("set", "set", ("stand",))
        n += 1
        tx.sendto(packet(version, n, last), rx.address)
        deadline = time.monotonic() + 2.0
        while rx.tracker.accepted < n and time.monotonic() < deadline:
            time.sleep(0.002)
            rx.poll(t)
        for _ in range(30 * 10):  # 10 s without a packet
            t += 1 / 30
            g = rx.poll(t)
            out = keeper.step(inputs(t, HOME, game=g))
            assert out.trace[0] == "GameControl:set" and out.motion.kind == "stand"
        assert not rx.tracker.heard and not g.from_controller
    finally:
        rx.close()
        tx.close()
    want = {
        "initial", "ready", "set", "playing", "penalized", "timeout", "finished",
        "penalty_keeper", "penalty_striker", "shootout_wait",
    }  # fmt: skip
    if version == 19:
        want.add("stopped")
    assert set(seen) == want
    assert isinstance(g, GameState)
