"""`goalie robot-sim [--socket PATH]`: the simulated NAO as a LoLA server with its two cameras
(goalie.port.robot_sim); pair it with `goalie run --backend lola --socket PATH`."""

from __future__ import annotations

import argparse
import logging
import signal
import sys
from pathlib import Path
from types import FrameType
from typing import Any


def cmd_robot_sim(args: argparse.Namespace) -> int:
    from goalie.commands.common import CliError, settings_from_args
    from goalie.output import write_json
    from goalie.port.camera_wire import camera_socket_path
    from goalie.port.realtime import MAX_RT_PRIORITY
    from goalie.port.robot_sim import RobotSim
    from goalie.sim.session import load_world

    if args.camera_hz <= 0 or args.lower_camera_hz <= 0:
        raise CliError("--camera-hz and --lower-camera-hz must be positive")
    if not 0 <= args.rt_priority <= MAX_RT_PRIORITY:
        raise CliError(f"--rt-priority must be 0..{MAX_RT_PRIORITY}, got {args.rt_priority}")
    if len(args.socket) > 100:
        raise CliError(f"--socket path too long for a Unix socket: {args.socket}")
    logging.basicConfig(level=logging.INFO, stream=sys.stderr, format="goalie: %(message)s")
    # A NAO sees a real field: the realistic world unless --world or --set says otherwise.
    world = load_world(settings_from_args(args, "realistic"))
    try:
        rs = RobotSim(
            world,
            args.socket,
            args.seed,
            args.camera_hz,
            args.lower_camera_hz,
            rt_priority=args.rt_priority,
        )
    except OSError as e:
        raise CliError(f"cannot listen on {args.socket}: {e.strerror or e}") from None

    if args.trace:
        rs.trace = []

    def on_signal(signum: int, _frame: FrameType | None) -> None:
        rs.stop = True

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    print(
        f"goalie robot-sim: LoLA on {args.socket}, cameras on {camera_socket_path(args.socket)}"
        " (upper 640x480, lower 320x240, YUYV); Ctrl-C stops",
        file=sys.stderr,
        flush=True,
    )
    try:
        stats = rs.serve(args.duration, args.shots)
    except RuntimeError as e:
        raise CliError(str(e)) from None
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        rs.close()
    summary = stats.summary(rs.baseline())
    bad = summary["rejected"] or "none"
    print(
        f"goalie robot-sim: {summary['lola_cycles']} LoLA cycles, {summary['lola_late']} without "
        f"an answer in time; {summary['shots']} shots ({summary['saves']} saves, "
        f"{summary['goals']} goals); frames {summary['frames']}, {summary['frames_skipped']} "
        f"skipped; dropped {bad}; LoLA loop {summary['lola_realtime']}",
        file=sys.stderr,
        flush=True,
    )
    if args.json:
        write_json(Path(args.json), summary)
    if args.trace and rs.trace is not None:
        cols = ["episode", "sim_s", "sent_monotonic_s", "ball_x_m", "ball_y_m"]
        cols += ["keeper_x_m", "keeper_y_m", "keeper_theta_rad", "kicked"]
        write_json(Path(args.trace), {"columns": cols, "rows": rs.trace})
    return 0


def register(sub: Any, common: argparse.ArgumentParser) -> None:
    from goalie.port.lola import DEFAULT_SOCKET

    p = sub.add_parser(
        "robot-sim",
        parents=[common],
        help="the simulated NAO as a LoLA server with its cameras (pair: run --backend lola)",
    )
    p.add_argument("--socket", default=DEFAULT_SOCKET, help="LoLA socket (default /tmp/robocup)")
    p.add_argument("--seed", type=int, default=0, help="shot seed (as goalie run)")
    p.add_argument("--duration", type=float, help="stop after this many seconds")
    p.add_argument("--shots", type=int, help="stop after this many shots")
    p.add_argument("--camera-hz", type=float, default=30.0, help="upper camera rate (30)")
    p.add_argument("--lower-camera-hz", type=float, default=30.0, help="lower camera rate (30)")
    p.add_argument("--json", help="write the summary JSON here")
    p.add_argument(
        "--trace", help="write the truth per cycle here (ball, keeper base; for comparing runs)"
    )
    p.add_argument(
        "--rt-priority",
        type=int,
        default=20,
        help="SCHED_FIFO priority of the LoLA loop, 1-99, as LoLA's own (0: normal; 20)",
    )
    p.set_defaults(func=cmd_robot_sim)
