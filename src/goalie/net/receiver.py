"""GameController receiver: datagrams -> `GameState` for our robot.

`GameStateTracker` is the pure part (packet filtering, staleness, the last state kept through a
silence);
`GameControllerReceiver` adds a non-blocking UDP socket bound to the configured address. Time is
passed in (seconds on any monotonic clock)."""

from __future__ import annotations

import logging
import socket
from collections import Counter
from dataclasses import replace

from goalie.net.codec import (
    KICKING_TEAM_NONE,
    MAX_NUM_PLAYERS,
    GameControlData,
    Rejected,
    TeamInfo,
    decode_game_control,
)
from goalie.net.params import GameControllerParams
from goalie.net.sockets import UdpEndpoint
from goalie.representations.game import GameState

log = logging.getLogger("goalie.net")

Address = tuple[str, int]


def game_state_from_packet(
    p: GameControlData, team_number: int, player_number: int
) -> GameState | None:
    """Our robot's view of a packet; None if neither team is ours."""
    team = p.team(team_number)
    if team is None:
        return None
    me = team.players[player_number - 1] if 1 <= player_number <= MAX_NUM_PLAYERS else None
    return GameState(
        state=p.state_name,
        game_phase=p.game_phase_name,
        set_play=p.set_play_name,
        kicking_team=None if p.kicking_team == KICKING_TEAM_NONE else p.kicking_team,
        secs_remaining=p.secs_remaining,
        secondary_time=p.secondary_time,
        penalty=me.penalty if me is not None else 0,
        secs_till_unpenalised=me.secs_till_unpenalised if me is not None else 0,
        goalkeeper_number=team.goalkeeper,
        team_number=team_number,
        player_number=player_number,
        field_player_colour=team.field_player_colour,
        goalkeeper_colour=team.goalkeeper_colour,
        first_half=p.first_half,
        stopped=p.stopped,
        from_controller=True,
    )


class GameStateTracker:
    """Accepts packets in order, drops the rest (counted in `rejected`), and falls back to the
    configured default after a silence."""

    def __init__(self, params: GameControllerParams, team_number: int, player_number: int) -> None:
        self.params = params
        self.team_number = team_number
        self.player_number = player_number
        self.fallback = GameState(
            state=params.fallback_state,
            team_number=team_number,
            player_number=player_number,
            goalkeeper_number=player_number,
        )
        self.rejected: Counter[str] = Counter()
        self.accepted = 0
        self.reset()

    def reset(self) -> None:
        """Forget the controller (e.g. when the clock restarts)."""
        self.packet: GameControlData | None = None
        self.our_team: TeamInfo | None = None
        self.state: GameState | None = None
        self.controller: Address | None = None
        self.last_time_s: float | None = None
        self._stale_run = 0
        self._silent = True
        self._start_s: float | None = None
        self._told_never = False
        self._held: GameState | None = None

    def accept(self, data: bytes, source: Address, now_s: float) -> bool:
        """Feed one datagram; True if it updated the game state."""
        p = decode_game_control(data)
        if isinstance(p, Rejected):
            self.rejected[p.reason] += 1
            return False
        gs = game_state_from_packet(p, self.team_number, self.player_number)
        if gs is None:
            self.rejected["other_team"] += 1
            return False
        was_silent = self._silent or self._silent_at(now_s)
        if self.packet is not None and not was_silent:
            d = (p.packet_number - self.packet.packet_number) % 256
            if d == 0:
                self.rejected["duplicate"] += 1
                return False
            if d >= 128:
                self._stale_run += 1
                if self._stale_run < self.params.resync_after_stale:
                    self.rejected["stale"] += 1
                    return False
        self._stale_run = 0
        if was_silent:
            log.info(
                "GameController heard from %s:%d (packet version %d): %s",
                source[0],
                source[1],
                p.version,
                gs.state,
            )
        self._silent = False
        self.packet, self.state, self.controller = p, gs, source
        self.our_team = p.team(self.team_number)
        self.last_time_s = now_s
        self.accepted += 1
        return True

    def _silent_at(self, now_s: float) -> bool:
        t = self.last_time_s
        return t is None or not (0.0 <= now_s - t <= self.params.silence_timeout_s)

    def current(self, now_s: float) -> GameState:
        """The game state now: the newest packet's; after a silence the last known one (state
        and penalty kept, `from_controller` False: a robot that was penalised or in SET does not
        start playing because the controller went quiet); the fallback only before any packet."""
        if self._start_s is None or now_s < self._start_s:
            self._start_s = now_s
        if self.state is None:
            if not self._told_never and now_s - self._start_s > self.params.silence_timeout_s:
                log.warning(
                    "no GameController heard for %.1f s: playing as '%s'",
                    self.params.silence_timeout_s,
                    self.params.fallback_state,
                )
                self._told_never = True
            return self.fallback
        if self._silent_at(now_s):
            if not self._silent:
                log.warning(
                    "GameController silent for more than %.1f s: keeping the last state '%s'%s",
                    self.params.silence_timeout_s,
                    self.state.state,
                    f" (penalty {self.state.penalty})" if self.state.penalized else "",
                )
                self._silent = True
                self._held = replace(self.state, from_controller=False)
            return self._held if self._held is not None else self.state
        return self.state

    @property
    def heard(self) -> bool:
        """A controller is being heard (not silent)."""
        return not self._silent


def bound_udp_socket(address: str, port: int, broadcast: bool = False) -> socket.socket:
    """A non-blocking UDP socket bound to exactly (address, port)."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        if broadcast:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
        s.bind((address, port))
        s.setblocking(False)
    except OSError:
        s.close()
        raise
    return s


class GameControllerReceiver:
    """The tracker behind a socket bound to (bind_address, port) of the configuration."""

    def __init__(
        self,
        params: GameControllerParams,
        team_number: int,
        player_number: int,
        port: int | None = None,
    ) -> None:
        self.params = params
        self.tracker = GameStateTracker(params, team_number, player_number)
        self.endpoint = UdpEndpoint(
            "GameController port",
            params.bind_address,
            params.port if port is None else port,
            listen_broadcast=params.listen_broadcast,
        )
        self.sock = self.endpoint.sock

    @property
    def address(self) -> Address:
        host, port = self.sock.getsockname()
        return str(host), int(port)

    def poll(self, now_s: float) -> GameState:
        for data, src in self.endpoint.drain(self.params.max_datagrams_per_poll):
            self.tracker.accept(data, src, now_s)
        return self.tracker.current(now_s)

    def send_to_controller(self, data: bytes) -> bool:
        """Unicast `data` to the controller's source address at `return_port` (from this
        socket); False if no controller is heard or sending failed."""
        c = self.tracker.controller
        if c is None or not self.tracker.heard:
            return False
        try:
            self.sock.sendto(data, (c[0], self.params.return_port))
        except OSError:
            self.tracker.rejected["return_send_failed"] += 1
            return False
        return True

    def close(self) -> None:
        self.endpoint.close()
