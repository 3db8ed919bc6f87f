"""The built-in GameController of the simulator: it encodes real packets and sends them over
UDP on loopback to the keeper's receiver (encode -> socket -> receiver), so the codec and the
receiver run in every `goalie sim` / `goalie demo`. It also reads the keeper's return packets.

A script (a function of the simulated time) says what the controller announces; the default
is 'playing' throughout, which is also the receiver's fallback, so a lost packet can never
change an episode (determinism)."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from goalie.net.codec import (
    KICKING_TEAM_NONE,
    MAX_NUM_PLAYERS,
    GameControlData,
    Rejected,
    ReturnData,
    RobotInfo,
    TeamInfo,
    decode_return,
    encode_game_control,
    game_phase_code,
    set_play_code,
    state_code,
)
from goalie.net.link import GameLink
from goalie.net.params import GameControllerParams
from goalie.net.receiver import bound_udp_socket
from goalie.net.sockets import drain
from goalie.representations.game import GamePhaseName, GameState, StateName
from goalie.representations.team import Teammate

if TYPE_CHECKING:
    from goalie.agent import CycleRecord
    from goalie.representations.sensor import SensorFrame

LOOPBACK = "127.0.0.1"


@dataclass(frozen=True)
class ControllerState:
    """What the controller announces (for our team; the opponent is never penalised)."""

    state: StateName = "playing"
    game_phase: GamePhaseName = "normal"
    set_play: str = "none"
    kicking_team: int | None = None
    penalty: int = 0
    """Our player's penalty code (numbering of the packet version)."""
    secs_till_unpenalised: int = 0
    secs_remaining: int = 600
    first_half: bool = True
    stopped: bool = False


Script = Callable[[float], ControllerState]
PLAYING = ControllerState()


def always_playing(_t: float) -> ControllerState:
    return PLAYING


def build_packet(
    params: GameControllerParams,
    team_number: int,
    player_number: int,
    packet_number: int,
    cs: ControllerState,
    message_budget: int,
) -> GameControlData:
    b = params.builtin
    v = b.version
    ours = [RobotInfo()] * MAX_NUM_PLAYERS
    ours[player_number - 1] = RobotInfo(cs.penalty, cs.secs_till_unpenalised)
    us = TeamInfo(
        team_number=team_number,
        field_player_colour=0,
        goalkeeper_colour=2,
        goalkeeper=player_number,
        message_budget=message_budget,
        players=tuple(ours),
    )
    them = TeamInfo(b.opponent_team_number, 1, 3, 1, message_budget=b.message_budget)
    return GameControlData(
        version=v,
        packet_number=packet_number % 256,
        players_per_team=b.players_per_team,
        competition_phase=0,
        competition_type=0,
        stopped=cs.stopped if v == 19 else False,
        game_phase=game_phase_code(cs.game_phase),
        state=state_code(v, cs.state),
        set_play=set_play_code(v, cs.set_play),
        first_half=cs.first_half,
        kicking_team=KICKING_TEAM_NONE if cs.kicking_team is None else cs.kicking_team,
        secs_remaining=cs.secs_remaining,
        secondary_time=0,
        teams=(us, them),
    )


class BuiltinController:
    """Sends packets to `target` every `send_period_s` of the time it is ticked with."""

    def __init__(
        self,
        params: GameControllerParams,
        target: tuple[str, int],
        team_number: int,
        player_number: int,
        script: Script = always_playing,
    ) -> None:
        self.params = params
        self.target = target
        self.team_number = team_number
        self.player_number = player_number
        self.script = script
        self.sock = bound_udp_socket(LOOPBACK, 0)
        self.packet_number = 0
        self.sent = 0
        self.message_budget = params.builtin.message_budget
        self.returns: list[ReturnData] = []
        """The newest return packets (at most 16)."""
        self.returns_received = 0
        self.rejected: Counter[str] = Counter()
        self.next_send_s = -math.inf
        self._encoded = bytearray()
        self._encoded_for: ControllerState | None = None

    @property
    def address(self) -> tuple[str, int]:
        host, port = self.sock.getsockname()
        return str(host), int(port)

    def restart_clock(self) -> None:
        """The time restarts (a new episode): send at the next tick."""
        self.next_send_s = -math.inf

    def tick(self, now_s: float) -> bool:
        """Send the next packet if it is due (and read the return packets then); True if a
        packet went out."""
        if now_s < self.next_send_s:
            return False
        self.read_returns()
        self.next_send_s = now_s + self.params.builtin.send_period_s
        cs = self.script(now_s)
        if cs != self._encoded_for:
            p = build_packet(
                self.params, self.team_number, self.player_number, 0, cs, self.message_budget
            )
            self._encoded = bytearray(encode_game_control(p))
            self._encoded_for = cs
        self._encoded[5] = self.packet_number  # packetNumber (FACTS §6 offset 5)
        try:
            self.sock.sendto(self._encoded, self.target)
        except OSError:
            self.rejected["send_failed"] += 1
            return False
        self.packet_number = (self.packet_number + 1) % 256
        self.sent += 1
        return True

    def read_returns(self) -> None:
        for data, _src in drain(self.sock, 64):
            r = decode_return(data)
            if isinstance(r, Rejected):
                self.rejected[r.reason] += 1
            else:
                self.returns_received += 1
                self.returns.append(r)
                del self.returns[:-16]

    def close(self) -> None:
        self.sock.close()


class SimGameLink:
    """The keeper's `GameLink` on an ephemeral loopback port, driven by a `BuiltinController`
    on the simulated clock. Team communication is off (one robot; no fixed port is bound, so
    parallel runs never collide)."""

    def __init__(self, params: GameControllerParams, script: Script = always_playing) -> None:
        # Loopback and an ephemeral port whatever the configuration says for real games.
        p = replace(params, bind_address=LOOPBACK, port=0)
        self.link = GameLink(p, team_comm=False)
        self.controller = BuiltinController(
            p, self.link.receiver.address, self.link.team_number, self.link.player_number, script
        )
        # Our return packets go to the built-in controller's socket.
        self.link.params = replace(p, return_port=self.controller.address[1])
        self.link.receiver.params = self.link.params
        self._sent_last = False

    def begin_episode(self) -> None:
        self.link.begin_episode()
        self.controller.restart_clock()

    def begin_cycle(self, time_s: float) -> tuple[GameState, tuple[Teammate, ...]]:
        # The receiver reads its socket when a packet is in flight: in the cycle it was sent
        # and the next (loopback delivers at once; the second read is a margin).
        sent = self.controller.tick(time_s)
        poll = sent or self._sent_last
        self._sent_last = sent
        return self.link.begin_cycle(time_s, poll=poll)

    def end_cycle(self, frame: SensorFrame, rec: CycleRecord) -> None:
        self.link.end_cycle(frame, rec)

    @property
    def rejected(self) -> Counter[str]:
        return self.link.rejected

    def close(self) -> None:
        self.link.close()
        self.controller.close()
