"""`goalie run --backend sim --team N --player P [--gc-bind ADDR] [--gc-port PORT]`: the keeper
as a long-running process that an external GameController drives (issue 8).

The simulator runs in real time; the simulated opponents play by the controller's game state
(`sim/game_shots.py`: shots only in PLAYING, set plays and shoot-out kicks when it says so), one
log line per game-state change; the keeper listens for the controller on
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

from goalie.sim.game_shots import describe, game_key, plan_kind

if TYPE_CHECKING:
    from goalie.agent import CycleRecord
    from goalie.net.link import GameLink
    from goalie.representations.game import GameState
    from goalie.representations.sensor import SensorFrame
    from goalie.representations.team import Teammate


class _Stop(Exception):
    """Raised inside the episode loop when a stop was requested."""


class _Withdrawn(Exception):
    """Raised inside the episode loop when the game changed before the episode's kick."""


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
        self.kind: str | None = None
        """The running episode's kind (`sim/game_shots.py`), withdrawn if the game changes
        before `kick_time_s` (simulated time of the episode)."""
        self.kick_time_s = 0.0
        self.game_key: tuple[object, ...] | None = None
        self.state_changes = 0
        self.log = logging.getLogger("goalie.run")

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
        game, mates = self.link.begin_cycle(time_s)
        key = game_key(game)
        if key != self.game_key:
            self.game_key = key
            self.state_changes += 1
            self.log.info("%.1f s: game %s", time.monotonic() - self.wall0, describe(game))
        if self.kind is not None and time_s < self.kick_time_s and plan_kind(game) != self.kind:
            raise _Withdrawn
        return game, mates

    def end_cycle(self, frame: SensorFrame, rec: CycleRecord) -> None:
        self.link.end_cycle(frame, rec)

    def close(self) -> None:
        self.link.close()


def run(args: argparse.Namespace) -> int:
    import numpy as np

    from goalie.commands.common import CliError, settings_from_args
    from goalie.geometry.frames import Pose2D
    from goalie.net.link import GameLink
    from goalie.net.params import GameControllerParams, check_address
    from goalie.net.sockets import BindError
    from goalie.sim.game_shots import plan_shot
    from goalie.sim.session import KeeperSession, baseline_outcomes, load_world, summarize
    from goalie.sim.shots import DEFAULT_KEEPER_START

    if args.backend == "lola":
        from goalie.port.run_lola import run_lola

        return run_lola(args)
    if args.team is None:
        raise CliError("--team is required with --backend sim")
    if not 0 <= args.team <= 255:
        raise CliError(f"--team must be 0..255, got {args.team}")
    if not 1 <= args.player <= 20:
        raise CliError(f"--player must be 1..20, got {args.player}")
    if args.speed <= 0:
        raise CliError(f"--speed must be positive, got {args.speed}")
    settings = settings_from_args(args)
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
    except BindError as e:
        # The message names the socket that failed (GameController or team port) and its port.
        raise CliError(str(e)) from None
    except OSError as e:
        raise CliError(f"cannot open the GameController sockets: {e.strerror or e}") from None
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
    rng = np.random.default_rng(args.seed)
    keeper = DEFAULT_KEEPER_START
    played: list[tuple[Any, Any]] = []
    try:
        n = 0
        while not paced.stop:
            kind = plan_kind(link.game)
            shot = plan_shot(kind, world.field, rng, args.seed * 1000003 + n, keeper)
            n += 1
            paced.kind, paced.kick_time_s = kind, shot.rest_s
            try:
                r = session.run(shot, render=args.render)
            except _Withdrawn:
                log.info("%s withdrawn: game %s", kind, describe(link.game))
                continue
            finally:
                paced.kind = None
            if r.keeper_track:
                # The next episode starts the keeper where this one left it (no jump).
                _, kx, ky = r.keeper_track[-1]
                keeper = Pose2D(kx, ky, session.sim.base_pose.theta)
            if kind == "idle":
                continue
            if kind in ("penalty_kick", "shootout_kick"):
                keeper = DEFAULT_KEEPER_START
            shots += 1
            if kind == "our_shootout_kick":
                _, bx, by = r.ball_track[-1]
                log.info(
                    "shot %d: our shoot-out kick %s, ball at (%.2f, %.2f)", shots, r.outcome, bx, by
                )
            else:
                played.append((shot, r))
                log.info("shot %d (%s): %s (game %s)", shots, kind, r.outcome, link.game.state)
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
        f"goalie run: stopped after {shots} shots, {paced.state_changes} game state changes; "
        f"{tr.accepted} controller packets accepted, "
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
    p.add_argument(
        "--backend",
        choices=["sim", "lola"],
        default="sim",
        help="robot port: the in-process simulator, or a NAO's LoLA (or goalie robot-sim)",
    )
    p.add_argument("--team", type=int, help="our team number (sim backend)")
    p.add_argument("--player", type=int, default=1, help="our player number (1-20)")
    p.add_argument("--gc-bind", help="address to listen on (default gamecontroller.bind_address)")
    p.add_argument("--gc-port", type=int, help="GameController port (default 3838; 0 = any)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--render", action="store_true", help="render the head camera")
    p.add_argument("--speed", type=float, default=1.0, help="simulated seconds per second")
    p.add_argument("--duration", type=float, help="stop after this many seconds")
    lola = p.add_argument_group("--backend lola (README: Running the keeper on a NAO)")
    lola.add_argument("--socket", default="/tmp/robocup", help="LoLA socket (/tmp/robocup)")
    lola.add_argument(
        "--camera",
        choices=["auto", "socket", "v4l2"],
        default="auto",
        help="auto: robot-sim's camera socket next to --socket if present, else V4L2 devices",
    )
    lola.add_argument("--json", help="write the run's figures here")
    lola.add_argument("--log", help="write an MCAP log into this directory")
    lola.add_argument(
        "--log-image-every", type=int, default=30, help="log one image in N frames (30: 1 Hz)"
    )
    lola.add_argument("--log-file-mb", type=float, default=64.0, help="rotate files past this")
    lola.add_argument("--log-max-mb", type=float, default=2048.0, help="drop oldest past this")
    lola.add_argument(
        "--rt-priority",
        type=int,
        default=10,
        help="SCHED_FIFO priority of the motion thread, 1-99 (0: normal scheduling; 10)",
    )
    p.set_defaults(func=run)
