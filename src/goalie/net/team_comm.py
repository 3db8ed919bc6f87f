"""Team communication: our messages out at a rate the team's message budget allows, teammates'
messages in.

The budget (FACTS §6: 1200 messages per SPL game, shared by the team; an oversized message or
one sent with the budget at 0 is penalised hard) is read from our TeamInfo in each controller
packet. The send interval spreads the remaining budget, minus a reserve, over the estimated time
left in the game, assuming every player of the team sends at our rate; messages we sent since the
last controller packet are subtracted. Without a controller (no budget known) we do not send."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, replace

from goalie.net.codec import GameControlData, Rejected
from goalie.net.params import TeamCommParams
from goalie.net.sockets import Address, UdpEndpoint
from goalie.net.team_message import (
    TeamMessage,
    decode_team_message,
    encode_team_message,
    to_teammate,
)
from goalie.representations.team import Teammate


def game_time_left_s(p: GameControlData, params: TeamCommParams) -> float:
    """Seconds the budget must last: the half's remaining time, a second half if in the first,
    and a margin."""
    left = max(0.0, float(p.secs_remaining))
    if p.first_half and p.game_phase_name == "normal":
        left += params.half_duration_s
    return left + params.time_margin_s


def send_interval_s(budget: int, time_left_s: float, players: int, params: TeamCommParams) -> float:
    """Seconds between our messages so the team's budget lasts; inf if none may be sent."""
    usable = budget - params.budget_reserve
    if usable <= 0:
        return math.inf
    return max(params.min_interval_s, time_left_s * max(1, players) / usable)


@dataclass
class BudgetTracker:
    """The team's budget as the controller last announced it, less what we sent since."""

    budget: int | None = None
    time_left_s: float = 0.0
    players: int = 1
    sent_since_packet: int = 0

    def update(self, p: GameControlData, team_number: int, params: TeamCommParams) -> None:
        team = p.team(team_number)
        if team is None:
            return
        if team.message_budget != self.budget:
            # The controller counted our messages into the new figure.
            self.sent_since_packet = 0
        self.budget = team.message_budget
        self.time_left_s = game_time_left_s(p, params)
        self.players = p.players_per_team

    def forget(self) -> None:
        self.budget = None
        self.sent_since_packet = 0

    def interval_s(self, params: TeamCommParams) -> float:
        if self.budget is None:
            return math.inf
        return send_interval_s(
            self.budget - self.sent_since_packet, self.time_left_s, self.players, params
        )


class TeamComm:
    """One robot's team socket, bound to (bind address, port_base + team) unless configured."""

    def __init__(
        self,
        params: TeamCommParams,
        bind_address: str,
        team_number: int,
        player_number: int,
        max_datagrams: int = 64,
        listen_broadcast: bool = True,
    ) -> None:
        self.params = params
        self.team_number = team_number
        self.player_number = player_number
        self.max_datagrams = max_datagrams
        port = params.port_base + team_number
        self.endpoint = UdpEndpoint(
            f"team port (team {team_number})",
            bind_address,
            params.bind_port or port,
            broadcast=params.broadcast,
            listen_broadcast=listen_broadcast,
        )
        self.sock = self.endpoint.sock
        self.destination: Address = (params.destination, params.destination_port or port)
        self.budget = BudgetTracker()
        self.last_sent_s = -math.inf
        self.sequence = 0
        self.sent = 0
        self.rejected: Counter[str] = Counter()
        self.teammates: dict[int, Teammate] = {}

    @property
    def address(self) -> Address:
        host, port = self.sock.getsockname()
        return str(host), int(port)

    def receive(self, now_s: float) -> tuple[Teammate, ...]:
        """Decode waiting messages; the newest per teammate, forgetting the silent ones."""
        for data, _src in self.endpoint.drain(self.max_datagrams):
            m = decode_team_message(data)
            if isinstance(m, Rejected):
                self.rejected[m.reason] += 1
            elif m.team_number != self.team_number:
                self.rejected["other_team"] += 1
            elif m.player_number == self.player_number:
                self.rejected["own"] += 1  # our own broadcast coming back
            else:
                self.teammates[m.player_number] = to_teammate(m, now_s)
        for k in [
            k
            for k, t in self.teammates.items()
            if not 0.0 <= now_s - t.received_time_s <= self.params.keep_s
        ]:
            del self.teammates[k]
        return tuple(self.teammates[k] for k in sorted(self.teammates))

    def may_send(self, now_s: float, playing: bool) -> bool:
        """Whether a message may go out now (playing, budget known and left, interval elapsed)."""
        if not (self.params.enabled and playing):
            return False
        interval = self.budget.interval_s(self.params)
        return math.isfinite(interval) and now_s - self.last_sent_s >= interval

    def send(self, now_s: float, message: TeamMessage) -> bool:
        """Send `message` (sequence number set here); False if it was not sent (counted)."""
        data = encode_team_message(replace(message, sequence=self.sequence & 0xFFFF))
        if len(data) > self.params.max_payload_bytes:
            self.rejected["oversized_own"] += 1
            return False
        try:
            self.sock.sendto(data, self.destination)
        except OSError:
            self.rejected["send_failed"] += 1
            return False
        self.sequence += 1
        self.sent += 1
        self.budget.sent_since_packet += 1
        self.last_sent_s = now_s
        return True

    def close(self) -> None:
        self.endpoint.close()
