"""`goalie run --backend sim --team N --player P [--gc-bind ADDR] [--gc-port PORT]`: the keeper
as a long-running process that an external GameController drives (issue 8).

The simulator runs in real time (shot after shot); the keeper listens for the controller on
(gc-bind, gc-port), answers with return packets at 1 Hz to the controller's address, and sends
team messages within the budget. Ctrl-C (SIGINT) or SIGTERM stops it cleanly (exit 0)."""

from __future__ import annotations

import argparse
import logging
import signal
import sys
import time
from dataclasses import replace
from types import FrameType
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from goalie.agent import CycleRecord
    from goalie.net.link import GameLink
    from goalie.representations.game import GameState
    from goalie.representations.sensor import SensorFrame
    from goalie.representations.team import Teammate


class _Stop(Exception):
    """Raised inside the episode loop when a stop was requested."""


class PacedLink:
    """A `GameLink` on the wall clock that also paces the simulation to real time."""

    def __init__(self, link: GameLink, speed: float, cycle_s: float) -> None:
        self.link = link
        self.speed = speed
        self.cycle_s = cycle_s
        self.stop = False
        self.deadline: float | None = None
        self.wall0 = time.monotonic()
        self.sim_total = 0.0
        self.last_sim = 0.0

    def begin_episode(self) -> None:
        self.link.begin_episode()

    def begin_cycle(self, time_s: float) -> tuple[GameState, tuple[Teammate, ...]]:
        dt = time_s - self.last_sim
        self.sim_total += dt if 0.0 <= dt <= 1.0 else self.cycle_s
        self.last_sim = time_s
        if self.stop or (self.deadline is not None and time.monotonic() >= self.deadline):
            raise _Stop
        wait = self.wall0 + self.sim_total / self.speed - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        return self.link.begin_cycle(time_s)

    def end_cycle(self, frame: SensorFrame, rec: CycleRecord) -> None:
        self.link.end_cycle(frame, rec)

    def close(self) -> None:
        self.link.close()


def run(args: argparse.Namespace) -> int:
    from goalie.cli import CliError, _settings
    from goalie.net.link import GameLink
    from goalie.net.params import GameControllerParams, check_address
    from goalie.sim.session import KeeperSession, baseline_outcomes, load_world, summarize
    from goalie.sim.shots import random_shots

    if not 0 <= args.team <= 255:
        raise CliError(f"--team must be 0..255, got {args.team}")
    if not 1 <= args.player <= 20:
        raise CliError(f"--player must be 1..20, got {args.player}")
    if args.speed <= 0:
        raise CliError(f"--speed must be positive, got {args.speed}")
    settings = _settings(args)
    gc = settings.load(GameControllerParams, "gamecontroller")
    bind = gc.bind_address if args.gc_bind is None else args.gc_bind
    check_address(bind, "--gc-bind")
    port = gc.port if args.gc_port is None else args.gc_port
    if not 0 <= port <= 65535:
        raise CliError(f"--gc-port must be 0..65535, got {port}")
    gc = replace(gc, team_number=args.team, player_number=args.player, bind_address=bind, port=port)

    logging.basicConfig(level=logging.INFO, stream=sys.stderr, format="goalie: %(message)s")
    log = logging.getLogger("goalie.run")
    world = load_world(settings)
    try:
        link = GameLink(gc, clock=time.monotonic)
    except OSError as e:
        tp = gc.team.bind_port or gc.team.port_base + args.team
        what = f"{bind}:{port}" + (f" and team port {tp}" if gc.team.enabled else "")
        raise CliError(f"cannot listen on {what}: {e.strerror or e}") from None
    p = world.sim_params
    paced = PacedLink(link, args.speed, p.physics_dt_s * p.cycle_steps)
    if args.duration is not None:
        paced.deadline = time.monotonic() + args.duration
    session = KeeperSession(world, seed=args.seed)
    if session.link is not None:
        session.link.close()
    session.link = paced

    def on_signal(signum: int, _frame: FrameType | None) -> None:
        paced.stop = True

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    host, lport = link.receiver.address
    team = f", team messages on port {link.team.address[1]}" if link.team is not None else ""
    print(
        f"goalie run: team {args.team} player {args.player}: listening for the GameController "
        f"on {host}:{lport}; return packets to the controller's port {gc.return_port}{team}; "
        "Ctrl-C stops",
        file=sys.stderr,
        flush=True,
    )
    shots = 0
    played: list[tuple[Any, Any]] = []
    try:
        batch = 0
        while not paced.stop:
            for shot in random_shots(world.field, 100, seed=args.seed * 1000 + batch):
                r = session.run(shot, render=args.render)
                shots += 1
                played.append((shot, r))
                log.info("shot %d: %s (game %s)", shots, r.outcome, link.game.state)
            batch += 1
    except _Stop:
        pass
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        session.close()
    if played:
        # The benchmark's one definition of the save rate (each shot also run without keeper).
        m = summarize([r for _, r in played], baseline_outcomes(world, [s for s, _ in played]))
        print(
            f"goalie run: saves {m['saves']} of {m['threats']} threats (save rate "
            f"{m['save_rate']:.3f}; own goals {m['own_goals']}, timeouts {m['timeouts']})",
            file=sys.stderr,
            flush=True,
        )
    tr = link.receiver.tracker
    dropped = dict(link.rejected)
    print(
        f"goalie run: stopped after {shots} shots; {tr.accepted} controller packets accepted, "
        f"dropped {dropped or 'none'}; {link.returns_sent} return packets sent"
        + (f"; {link.team.sent} team messages sent" if link.team is not None else ""),
        file=sys.stderr,
        flush=True,
    )
    return 0


def register(sub: Any, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "run",
        parents=[common],
        help="run the keeper until Ctrl-C, driven by an external GameController",
    )
    p.add_argument("--backend", choices=["sim"], default="sim", help="robot port (sim only)")
    p.add_argument("--team", type=int, required=True, help="our team number")
    p.add_argument("--player", type=int, default=1, help="our player number (1-20)")
    p.add_argument("--gc-bind", help="address to listen on (default gamecontroller.bind_address)")
    p.add_argument("--gc-port", type=int, help="GameController port (default 3838; 0 = any)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--render", action="store_true", help="render the head camera")
    p.add_argument("--speed", type=float, default=1.0, help="simulated seconds per second")
    p.add_argument("--duration", type=float, help="stop after this many seconds")
    p.set_defaults(func=run)
