"""`goalie bench localization --json PATH [--seeds N] [--png PATH]`: the keeper script of
`goalie.bench.localization_eval` with oracle percepts and with the vision pipeline on rendered
frames; figures under `oracle` and `pixels` (null when the vision pipeline is not installed)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any


def _vision(settings: Any, field: Any) -> Any | None:
    """The vision pipeline if this checkout has it (built on another branch), else None."""
    import importlib

    try:
        mod = importlib.import_module("goalie.perception.pipeline")
    except ImportError:
        return None
    return mod.VisionPerception.from_settings(settings, field)


def run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from goalie.bench.localization_eval import (
        make_mcl,
        make_oracle,
        run_trajectory,
        score,
    )
    from goalie.commands.common import CliError, settings_from_args
    from goalie.output import progress_bar, write_json
    from goalie.sim.bodies import make_simulator
    from goalie.sim.session import load_world

    if args.seeds < 1:
        raise CliError("--seeds must be at least 1")
    if args.cycles is not None and args.cycles < 1:
        raise CliError("--cycles must be at least 1")
    settings = settings_from_args(args)
    world = load_world(settings)
    console = Console(stderr=True)
    vision = _vision(settings, world.field)
    tiers: list[str] = ["oracle"] + (
        ["pixels"] if vision is not None and not args.oracle_only else []
    )
    if vision is None:
        console.print("pixels tier unavailable: goalie.perception.pipeline is not installed")
    # Cycles per run, for the progress bar (the script's length is fixed; a run may end early).
    per_run = args.cycles if args.cycles is not None else 2100
    results: dict[str, Any] = {"oracle": None, "pixels": None}
    traces_by_tier: dict[str, list[Any]] = {}
    sim = make_simulator(world.field, world.robot, world.sim_params, realism=world.world_params)
    try:
        with progress_bar("{task.fields[tier]}", console) as prog:
            for tier in tiers:
                task = prog.add_task("cycles", total=per_run * args.seeds, tier=tier)

                def advance(task_id: Any = task) -> None:
                    prog.advance(task_id)

                traces = []
                for k in range(args.seeds):
                    seed = args.seed + k
                    perceiver: Any = make_oracle(world, seed) if tier == "oracle" else vision
                    if tier == "pixels" and hasattr(perceiver, "reset"):
                        perceiver.reset()
                    tr = run_trajectory(
                        world,
                        sim,
                        perceiver,
                        make_mcl(world, seed),
                        seed,
                        render=tier == "pixels",
                        on_cycle=advance,
                        max_cycles=args.cycles,
                    )
                    traces.append(tr)
                prog.update(task, completed=per_run * args.seeds)
                traces_by_tier[tier] = traces
                results[tier] = score(traces, world.field)
    finally:
        sim.close()
    table = Table(title="goalie bench localization")
    table.add_column("metric")
    for tier in ("oracle", "pixels"):
        table.add_column(tier, justify="right")
    keys = [
        "mean_pos_err_m",
        "p95_pos_err_m",
        "mean_heading_err_deg",
        "frac_good",
        "recovery_s",
        "near_goal_mean_pos_err_m",
        "near_goal_mean_heading_err_deg",
        "near_goal_mirror_cycles",
        "frac_confident",
    ]

    def fmt(v: Any) -> str:
        if v is None:
            return "—"
        if isinstance(v, float):
            return f"{v:.3f}" if math.isfinite(v) else str(v)
        return str(v)

    for key in keys:
        table.add_row(
            key,
            *[
                fmt(results[t][key]) if results[t] is not None else "—"
                for t in ("oracle", "pixels")
            ],
        )
    from rich.console import Console as Out

    Out().print(table)
    if args.json:
        path = Path(args.json)
        write_json(path, {"world": world.sim_params.world, **results})
        console.print(f"wrote {path}")
    if args.png:
        from goalie.bench.localization_plots import plot_localization

        tier = "pixels" if "pixels" in traces_by_tier else "oracle"
        plot_localization(world.field, traces_by_tier[tier][0], Path(args.png), tier)
        console.print(f"wrote {args.png}")
    return 0


def register(sub: Any, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "localization",
        parents=[common],
        help="MCL accuracy on scripted keeper trajectories (oracle and vision percepts)",
    )
    p.add_argument("--json", help="write the figures here")
    p.add_argument("--png", help="write a picture of estimate, truth and particle clouds here")
    p.add_argument(
        "--seeds", type=int, default=4, help="runs of the script per tier (kidnap direction cycles)"
    )
    p.add_argument("--seed", type=int, default=0, help="first seed")
    p.add_argument("--oracle-only", action="store_true", help="skip the pixels tier")
    p.add_argument(
        "--cycles", type=int, default=None, help="stop each run after N cycles (smoke tests)"
    )
    p.set_defaults(func=run)
