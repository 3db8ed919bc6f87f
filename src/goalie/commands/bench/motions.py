"""`goalie bench motions --json PATH [--runs N] [--seed S] [--only NAME ...] [--walk-m M]
[--from-walk]`:
every joint-space motion on the dynamic NAO body under physics (see `goalie.bench.motions`)."""

from __future__ import annotations

import argparse
import math
from typing import Any


def run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from goalie.bench.motions import GET_UP_STARTS, get_up_starts, run_motion_bench
    from goalie.commands.common import CliError, settings_from_args
    from goalie.motion.joint_motion import load_joint_motions
    from goalie.output import progress_bar, write_json

    if args.runs < 1:
        raise CliError("--runs must be at least 1")
    if not 0.0 <= args.walk_m <= 10_000.0:
        raise CliError("--walk-m must be in 0..10000 m")
    names = load_joint_motions()
    sections = ("walk", "walk_start", "get_up", *(f"get_up.{s}" for s in GET_UP_STARTS))
    for n in args.only or ():
        if n not in names and n not in sections:
            raise CliError(f"--only: unknown motion {n!r} (known: {', '.join(sorted(names))})")
    settings = settings_from_args(args)
    console = Console(stderr=True)
    skip = ("fall_protect", *sections)
    count = len([n for n in args.only or names if n not in skip])
    walks = 0
    if not args.only or "walk" in args.only:  # a round of three covers about 1.5 m
        walks = 3 * max(max(1, args.runs // 4), math.ceil(args.walk_m / 1.5))
    starts = get_up_starts(tuple(args.only or ()))
    if starts and any(n.startswith("get_up_") for n in names):
        walks += len(starts) * args.runs  # the get-ups from dives, the plant and pushes
    with progress_bar("motions", console) as prog:
        task = prog.add_task("runs", total=args.runs * count + walks)
        result = run_motion_bench(
            settings,
            args.runs,
            args.seed,
            tuple(args.only or ()),
            progress=lambda _n: prog.update(task, advance=1),
            walk_m=args.walk_m,
            from_walk=args.from_walk,
        )
    table = Table(title=f"goalie bench motions: {args.runs} runs each, seed {args.seed}")
    cols = ("motion", "reach@0.5s (m)", "final reach (m)", "to ground (s)", "success", "dur (s)")
    for c in (*cols, "up at (s)", "ball (m/s)"):
        table.add_column(c, justify="right" if c != "motion" else "left")
    motions = result["motions"]
    assert isinstance(motions, dict)
    for name, d in motions.items():
        g = d["time_to_ground_s"]
        reach = "reach_m" in d  # the kick (from the approach) has its ball figures instead
        table.add_row(
            name,
            f"{d['reach_m_at_0_5s']:.3f}" if reach else "-",
            f"{d['reach_m'][-1][1]:.3f}" if reach else "-",
            "-" if g is None else f"{g:.2f}",
            f"{d['success_rate']:.0%}",
            f"{d['duration_s']:.2f}",
            "-" if d.get("time_to_get_up_s") is None else f"{d['time_to_get_up_s']:.2f}",
            "-" if "ball_speed_mps" not in d else f"{d['ball_speed_mps']:.2f}",
        )
    walk = result.get("walk")
    Console().print(table)
    kick = motions.get("kick")
    if isinstance(kick, dict):
        err, sd = kick["direction_error_deg"], kick["direction_error_sd_deg"]
        console.print(
            f"kick from the approach: ball {kick['ball_speed_mps']:.2f} m/s "
            f"(sd {kick['ball_speed_sd_mps']:.2f}, p10 {kick['ball_speed_p10_mps']:.2f}), "
            + ("direction -" if err is None else f"direction error {err:+.1f} deg (sd {sd:.1f})")
            + f", on its feet {kick['success_rate']:.0%}, aligned {kick['aligned_rate']:.0%}"
        )
    if isinstance(walk, dict):
        console.print(
            "walk: "
            + ", ".join(
                f"{k} {v:.3f}" if isinstance(v, float) else f"{k} {v}" for k, v in walk.items()
            )
        )
    get_up = result.get("get_up")
    if isinstance(get_up, dict):
        for start, g in get_up.items():
            t = g["time_to_get_up_s"]
            console.print(
                f"get up after {start}: {g['success_rate']:.0%} up, "
                f"{g['success_within_5s_rate']:.0%} within 5 s, median "
                + ("never" if t is None else f"{t:.2f} s")
                + f", {g['tries_mean']:.2f} tries, lay on {g['lay_on']}"
            )
    if args.json:
        write_json(args.json, result)
    return 0


def register(sub: Any, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "motions", parents=[common], help="motions and walk on the dynamic NAO body (physics)"
    )
    p.add_argument("--runs", type=int, default=20, help="runs per motion")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--only",
        nargs="+",
        help="only these motions ('walk', 'walk_start': sideways from the stand, "
        "'get_up': from dives, the plant and pushes, 'get_up.START': from one of them)",
    )
    p.add_argument(
        "--walk-m",
        type=float,
        default=0.0,
        help="walk at least this far in all (more rounds of the walk's runs), metres",
    )
    p.add_argument(
        "--from-walk",
        action="store_true",
        help="start the defence motions while the body walks (as the keeper's usually start)",
    )
    p.add_argument("--json", help="write the figures here")
    p.set_defaults(func=run)
