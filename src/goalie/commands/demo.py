"""`goalie demo`: 20 rendered shots with plots and a summary."""

from __future__ import annotations

import argparse
import time
from datetime import datetime
from pathlib import Path
from typing import Any

from goalie.commands.common import frame_rgb, settings_from_args
from goalie.config import Settings
from goalie.output import progress_bar, write_json


def register(sub: Any, common: argparse.ArgumentParser) -> None:
    d = sub.add_parser("demo", parents=[common], help="20 rendered shots with plots and a summary")
    d.add_argument("--out", help="output folder (default runs/<time>/)")
    d.add_argument("--seed", type=int, default=1)
    d.set_defaults(func=cmd_demo)


def cmd_demo(args: argparse.Namespace) -> int:
    """20 `standard` shots at pixel level with `ours` and `thesis`: table, report, plots, HTML."""
    from rich.console import Console
    from rich.table import Table

    from goalie.bench.plots import plot_trajectories
    from goalie.bench.runner import SettingsSpec
    from goalie.bench.shots import default_workers, run_benchmark, write_outputs

    out = Path(args.out) if args.out else Path("runs") / datetime.now().strftime("%Y%m%d-%H%M%S")
    settings = settings_from_args(args, "realistic")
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


def _world_for(settings: Settings) -> Any:
    from goalie.sim.session import load_world

    return load_world(settings)


def _camera_png(world: Any, shot: Any, path: Path) -> None:
    """The keeper's head-camera view of the first shot just after the kick (in the world the
    settings choose: the realistic one by default), with the vision's overlay (boundary,
    corners, posts, ball) drawn on it: the first frame from 0.2 s after the kick in which the
    vision found a ball, else the first frame from then (a diving keeper's frames are
    blurred)."""
    import cv2

    from goalie.perception.overlay import draw_overlay
    from goalie.sim.session import KeeperSession

    session = KeeperSession(world)
    first: dict[str, Any] = {}

    def grab(frame: Any, rec: Any) -> None:
        if frame.camera is None or frame.time_s < shot.rest_s + 0.2 or "ball" in first:
            return
        image = draw_overlay(frame_rgb(frame.camera), rec.percepts)
        first.setdefault("any", image)
        if rec.percepts.balls:
            first["ball"] = image

    session.run(shot, render=True, on_cycle=grab)
    session.close()
    image = first.get("ball", first.get("any"))
    if image is not None:
        cv2.imwrite(str(path), image[:, :, ::-1])
