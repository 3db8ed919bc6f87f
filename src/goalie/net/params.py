"""Parameters of the GameController link and team communication (config `gamecontroller.toml`)."""

from __future__ import annotations

import ipaddress
from dataclasses import dataclass

from goalie.config import ConfigError
from goalie.representations.game import StateName


@dataclass(frozen=True)
class TeamCommParams:
    enabled: bool
    """Send and receive team messages at all."""
    port_base: int
    """Team messages go to UDP port_base + team number (10000, FACTS §6)."""
    bind_port: int
    """Port to receive on; 0 = port_base + team number."""
    destination: str
    """Where messages are sent: 127.0.0.1 by default; a real game uses the team's broadcast
    address, which must be named here (and `broadcast = true`)."""
    destination_port: int
    """0 = port_base + team number."""
    broadcast: bool
    """Set SO_BROADCAST on the socket (only for a broadcast destination)."""
    max_payload_bytes: int
    """128 (SPL) or 512 (HSL)."""
    min_interval_s: float
    """Never send more often than this, seconds."""
    budget_reserve: int
    """Messages of the team budget never spent (margin for teammates' bursts)."""
    half_duration_s: float
    """Length of a half, seconds, to estimate the time left in the game during the first half."""
    time_margin_s: float
    """Extra seconds assumed left in the game (stoppage, overtime)."""
    keep_s: float
    """Forget a teammate not heard from for this long, seconds."""


@dataclass(frozen=True)
class BuiltinParams:
    """The built-in controller of `goalie sim` / `goalie demo` (loopback only)."""

    enabled: bool
    version: int
    """18 (SPL GameController3) or 19 (HSL GameController 2026)."""
    send_period_s: float
    """Simulated seconds between packets (the real controller sends at about 2 Hz)."""
    opponent_team_number: int
    message_budget: int
    """Team message budget announced at the start (1200 per SPL game)."""
    players_per_team: int


@dataclass(frozen=True)
class GameControllerParams:
    team_number: int
    """Our team number (goalie run --team overrides)."""
    player_number: int
    """Our player number, 1..20 (goalie run --player overrides)."""
    bind_address: str
    """Address the sockets bind to. 0.0.0.0 (all interfaces) on a real field: the controller
    broadcasts, and only a wildcard-bound socket hears broadcasts. A unicast address (127.0.0.1
    in tests) also listens on that address's broadcast address when `listen_broadcast`."""
    port: int
    """GameController data port, 3838 (FACTS §6); 0 = ephemeral."""
    return_port: int
    """Return packets go to the controller's source address at this port, 3939."""
    return_period_s: float
    """Seconds between return packets (1 Hz; the controller wants 0.5–2 Hz)."""
    silence_timeout_s: float
    """After this long without a valid packet the controller counts as silent (logged): the
    last known state and penalty are kept."""
    fallback_state: StateName
    """The state played before any controller was heard (no controller at all: `playing`)."""
    resync_after_stale: int
    """Accept an 'older' packet number after this many in a row (the controller restarted)."""
    max_datagrams_per_poll: int
    """Read at most this many datagrams per socket and cycle."""
    team: TeamCommParams
    builtin: BuiltinParams
    listen_broadcast: bool = True
    """With a unicast `bind_address`, also bind each port on its broadcast address (the /8 of
    loopback, the interface's subnet otherwise), so broadcasts are heard too."""

    def __post_init__(self) -> None:
        for name in ("bind_address",):
            check_address(getattr(self, name), f"gamecontroller.{name}")
        check_address(self.team.destination, "gamecontroller.team.destination")
        if not 1 <= self.player_number <= 20:
            raise ConfigError(
                f"gamecontroller.player_number must be 1..20, got {self.player_number}"
            )
        if not 0 <= self.team_number <= 255:
            raise ConfigError(f"gamecontroller.team_number must be 0..255, got {self.team_number}")
        if self.builtin.version not in (18, 19):
            raise ConfigError("gamecontroller.builtin.version must be 18 or 19")


def check_address(text: str, key: str) -> None:
    """A literal IPv4 address (no host names: nothing is resolved, nothing unnamed listens)."""
    try:
        ipaddress.IPv4Address(text)
    except ValueError:
        raise ConfigError(f"{key}: not an IPv4 address: {text!r}") from None
