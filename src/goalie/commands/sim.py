"""`goalie sim`: shots in the simulator (or a registered run mode, `--scenario NAME`)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from goalie.commands.common import CliError, frame_rgb, settings_from_args
from goalie.config import Settings
from goalie.output import progress_bar, write_json


def register(sub: Any, common: argparse.ArgumentParser) -> None:
    s = sub.add_parser("sim", parents=[common], help="run shots in the simulator")
    s.add_argument(
        "--shots", type=int, default=None, help="number of shots (default 10; a run mode: its own)"
    )
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--no-render", action="store_true", help="do not render the head camera")
    s.add_argument("--json", help="write the summary JSON here")
    s.add_argument("--out", help="also write plots and episodes here")
    s.set_defaults(func=cmd_sim)


def _run_session(
    args: argparse.Namespace, n: int, seed: int, render: bool, out: Path | None
) -> dict[str, Any]:
    from rich.console import Console
    from rich.progress import (
        TextColumn,
    )
    from rich.table import Table

    from goalie.sim.session import baseline_outcomes, load_world, run_shots, summarize
    from goalie.sim.shots import random_shots

    console = Console(stderr=True)
    world = load_world(settings_from_args(args, "realistic" if render else None))
    shots = random_shots(world.field, n, seed)
    camera_image: list[Any] = []

    def grab(frame: Any, rec: Any) -> None:
        # One head-camera frame with the ball in view, for camera.png.
        if (
            not camera_image
            and frame.camera is not None
            and rec.percepts.balls
            and frame.time_s > 0.8
        ):
            camera_image.append(frame_rgb(frame.camera))

    t0 = time.perf_counter()
    with progress_bar("shots", console, TextColumn("{task.fields[last]}")) as prog:
        task = prog.add_task("shots", total=n, last="")
        results = run_shots(
            world,
            shots,
            render,
            progress=lambda i, r: prog.update(task, advance=1, last=r.outcome),
            on_cycle=grab if (render and out is not None) else None,
        )
    wall = time.perf_counter() - t0
    summary = summarize(results, baseline_outcomes(world, shots))
    table = Table(
        title=f"goalie: {n} shots, seed {seed}, {'rendered' if render else 'not rendered'}"
    )
    cols = ("shots", "on_target", "saves", "goals", "own_goals", "timeouts", "save_rate")
    for k in cols:
        table.add_column(k, justify="right")
    table.add_row(*[f"{summary[k]:.3f}" if k == "save_rate" else str(summary[k]) for k in cols])
    Console().print(table)
    console.print(f"wall time {wall:.1f} s ({n / wall:.2f} shots/s)")
    if out is not None:
        from goalie.bench.plots import plot_trajectories

        out.mkdir(parents=True, exist_ok=True)
        write_json(out / "summary.json", summary)
        write_json(out / "episodes.json", [r.to_json() for r in results])
        plot_trajectories(
            world.field,
            [(r.outcome, r.ball_track, r.keeper_track) for r in results],
            out / "trajectories.png",
        )
        if camera_image:
            import cv2

            cv2.imwrite(str(out / "camera.png"), camera_image[0][:, :, ::-1])
        console.print(
            f"wrote {out}/summary.json, trajectories.png" + (", camera.png" if camera_image else "")
        )
    return summary


def _run_mode(args: argparse.Namespace) -> int:
    """`goalie sim --scenario NAME` for a registered run mode (goalie.sim.scenarios)."""
    from rich.console import Console

    from goalie.config.loader import CONFIG_DIR
    from goalie.sim.scenarios import run_modes

    run = run_modes()[args.scenario]
    profile = args.scenario if (CONFIG_DIR / "scenarios" / args.scenario).is_dir() else None
    s = Settings(robot=args.robot, scenario=profile)
    for item in args.set or []:
        s.add_override(item)
    console = Console(stderr=True)
    t0 = time.perf_counter()
    with progress_bar(args.scenario, console) as prog:
        task = prog.add_task("shots", total=None)
        summary = run(
            s,
            seed=args.seed,
            render=not args.no_render,
            progress=lambda i, n: prog.update(task, completed=i, total=n),
            shots=args.shots,
        )
    keys = (
        "shots",
        "on_target",
        "goals",
        "saves",
        "save_rate",
        "misses",
        "clears",
        "invariant_violations",
    )
    Console().print(
        "  ".join(
            f"{k} {v:.3f}" if isinstance(v := summary[k], float) else f"{k} {v}" for k in keys
        )
    )
    console.print(f"wall time {time.perf_counter() - t0:.1f} s, perception {summary['perception']}")
    if args.json:
        write_json(Path(args.json), summary)
    if args.out:
        write_json(Path(args.out) / "summary.json", summary)
    return 0


def cmd_sim(args: argparse.Namespace) -> int:
    if args.shots is not None and args.shots < 1:
        raise CliError(f"--shots must be >= 1, got {args.shots}")
    if args.scenario:
        from goalie.sim.scenarios import run_modes

        if args.scenario in run_modes():
            return _run_mode(args)
    out = Path(args.out) if args.out else None
    n = 10 if args.shots is None else args.shots
    summary = _run_session(args, n, args.seed, render=not args.no_render, out=out)
    if args.json:
        write_json(Path(args.json), summary)
    return 0
