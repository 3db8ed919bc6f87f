"""The `goalie` command."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from datetime import datetime
from pathlib import Path
from typing import Any, NoReturn

from goalie.bench.output import progress_bar, write_json
from goalie.config import ConfigError, Settings
from goalie.sim.errors import RenderUnavailable


class CliError(Exception):
    """A user error: one line on stderr, exit code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        print(f"goalie: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def _settings(args: argparse.Namespace, default_world: str | None = None) -> Settings:
    """Profiles and `--set` overrides; `--world` (or the command's `default_world`, which a
    `--set sim.world=...` overrides) chooses the simulated world."""
    s = Settings(robot=args.robot, scenario=args.scenario)
    world = getattr(args, "world", None)
    if world is None and default_world is not None:
        s.add_override(f'sim.world="{default_world}"')
    for item in args.set or []:
        s.add_override(item)
    if world is not None:
        s.add_override(f'sim.world="{world}"')
    return s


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
    world = load_world(_settings(args, "realistic" if render else None))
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
            camera_image.append(_frame_rgb(frame.camera))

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


def cmd_demo(args: argparse.Namespace) -> int:
    """20 `standard` shots at pixel level with `ours` and `thesis`: table, report, plots, HTML."""
    from rich.console import Console
    from rich.table import Table

    from goalie.bench.plots import plot_trajectories
    from goalie.bench.runner import SettingsSpec
    from goalie.bench.shots import default_workers, run_benchmark, write_outputs

    out = Path(args.out) if args.out else Path("runs") / datetime.now().strftime("%Y%m%d-%H%M%S")
    settings = _settings(args, "realistic")
    _world_for(settings)  # a bad world setting: one error line before any work
    spec = SettingsSpec(args.robot, args.scenario, tuple(settings.set_items))
    policies = ["ours", "thesis"]
    n = 20
    console = Console(stderr=True)
    t0 = time.perf_counter()
    with progress_bar("episodes", console) as prog:
        task = prog.add_task("episodes", total=n * (len(policies) + 1))
        run = run_benchmark(
            spec,
            "standard",
            n,
            args.seed,
            "pixels",
            policies,
            workers=default_workers(),
            progress=lambda r: prog.update(task, advance=1),
        )
    ours = run.by_policy["ours"]
    m = run.result["policies"]["ours"]
    summary = {
        k: m[k]
        for k in ("shots", "on_target", "threats", "saves", "goals", "own_goals", "timeouts")
    }
    summary["misses"] = sum(r.summary.outcome == "miss" for r in ours)
    summary["save_rate"] = m["save_rate"]
    summary["policies"] = run.result["policies"]
    table = Table(title=f"goalie demo: {n} standard shots, pixels tier, seed {args.seed}")
    for col in ("policy", "shots", "on target", "goals", "saves", "save rate", "false dives"):
        table.add_column(col, justify="right")
    for name, pm in run.result["policies"].items():
        table.add_row(
            name,
            str(pm["shots"]),
            str(pm["on_target"]),
            str(pm["goals"]),
            str(pm["saves"]),
            f"{pm['save_rate']:.3f}",
            str(pm["false_dives"]),
        )
    Console().print(table)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "summary.json", summary)
    write_json(out / "benchmark.json", run.result)
    world = _world_for(settings)
    plot_trajectories(
        world.field,
        [(r.summary.outcome, r.ball_track, r.keeper_track) for r in ours],
        out / "trajectories.png",
        title=f"ours: {n} standard shots (own goal on the left)",
    )
    _camera_png(world, run.shots[0], out / "camera.png")
    write_outputs(run, out, out / "report.html", episode_plots=6)
    console.print(
        f"{time.perf_counter() - t0:.0f} s; wrote {out}/summary.json, trajectories.png, camera.png,"
        " report.md, report.html, save_rate.png, heatmaps, episodes/"
    )
    return 0


def _frame_rgb(cf: Any) -> Any:
    """A camera frame's image as RGB (the realistic world's frames are YUYV)."""
    if cf.encoding == "yuyv":
        from goalie.perception.image_format import yuyv_to_rgb

        return yuyv_to_rgb(cf.image)
    return cf.image


def _world_for(settings: Settings) -> Any:
    from goalie.sim.session import load_world

    return load_world(settings)


def _camera_png(world: Any, shot: Any, path: Path) -> None:
    """The keeper's head-camera view of the first shot just after the kick (in the world the
    settings choose: the realistic one by default), with the vision's overlay (boundary,
    corners, posts, ball) drawn on it."""
    import cv2

    from goalie.perception.overlay import draw_overlay
    from goalie.sim.session import KeeperSession

    session = KeeperSession(world)
    frames: list[Any] = []

    def grab(frame: Any, rec: Any) -> None:
        if not frames and frame.camera is not None and frame.time_s >= shot.rest_s + 0.2:
            frames.append(draw_overlay(_frame_rgb(frame.camera), rec.percepts))

    session.run(shot, render=True, on_cycle=grab)
    session.close()
    if frames:
        cv2.imwrite(str(path), frames[0][:, :, ::-1])


def _fmt(v: object) -> str:
    return f"{v:.3f}" if isinstance(v, float) else str(v)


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
    Console().print("  ".join(f"{k} {_fmt(summary[k])}" for k in keys))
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


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="goalie", description="A RoboCup goalkeeper in a MuJoCo simulator.")
    common = _Parser(add_help=False)
    common.add_argument("--robot", help="robot profile (config/robots/NAME)")
    common.add_argument("--scenario", help="scenario profile (config/scenarios/NAME)")
    common.add_argument(
        "--world",
        choices=("clean", "realistic"),
        default=None,
        help="the simulated world (default: realistic where the camera is rendered)",
    )
    common.add_argument(
        "--set",
        action="append",
        metavar="MODULE.KEY=VALUE",
        help='override a parameter, e.g. --set sim.ball_style="orange"',
    )
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    d = sub.add_parser("demo", parents=[common], help="20 rendered shots with plots and a summary")
    d.add_argument("--out", help="output folder (default runs/<time>/)")
    d.add_argument("--seed", type=int, default=1)
    d.set_defaults(func=cmd_demo)
    s = sub.add_parser("sim", parents=[common], help="run shots in the simulator")
    s.add_argument(
        "--shots", type=int, default=None, help="number of shots (default 10; a run mode: its own)"
    )
    s.add_argument("--seed", type=int, default=0)
    s.add_argument("--no-render", action="store_true", help="do not render the head camera")
    s.add_argument("--json", help="write the summary JSON here")
    s.add_argument("--out", help="also write plots and episodes here")
    s.set_defaults(func=cmd_sim)
    _register_command_modules(sub, common)
    return p


def _register_command_modules(sub: Any, common: argparse.ArgumentParser) -> None:
    import importlib
    import pkgutil

    import goalie.commands

    for info in sorted(pkgutil.iter_modules(goalie.commands.__path__), key=lambda m: m.name):
        mod = importlib.import_module(f"goalie.commands.{info.name}")
        mod.register(sub, common)


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except (ConfigError, CliError, RenderUnavailable) as e:
        print(f"goalie: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("goalie: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    # Through the imported module, so `python -m goalie.cli` has the same CliError class as the
    # commands that raise it (else their errors escape as tracebacks).
    from goalie.cli import main as _main

    raise SystemExit(_main())
