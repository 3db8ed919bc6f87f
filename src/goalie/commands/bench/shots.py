"""`goalie bench shots`: the save-rate benchmark."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any


def _spec(args: argparse.Namespace) -> Any:
    from goalie.bench.runner import SettingsSpec
    from goalie.commands.common import settings_from_args

    # The pixels tier runs in the realistic world unless --world or --set says otherwise.
    world = "realistic" if args.tier == "pixels" else None
    return SettingsSpec(args.robot, args.scenario, tuple(settings_from_args(args, world).set_items))


def run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from goalie.bench.shots import (
        ALL_POLICIES,
        default_workers,
        run_benchmark,
        write_outputs,
    )
    from goalie.bench.suites import SUITES
    from goalie.commands.common import CliError
    from goalie.output import progress_bar, write_json
    from goalie.sim.session import load_world

    # Validates --set / profiles and the world (robots, light, texture) before any work.
    settings = _spec(args).build()
    load_world(settings)
    if args.suite not in SUITES:
        raise CliError(f"unknown suite '{args.suite}' (known: {', '.join(sorted(SUITES))})")
    if args.tier not in ("features", "pixels"):
        raise CliError(f"unknown tier '{args.tier}' (features or pixels)")
    policies = [p.strip() for p in args.policy.split(",") if p.strip()]
    if not policies:
        raise CliError(f"no policy given (known: {', '.join(ALL_POLICIES)})")
    check_policies(policies, settings)
    if args.n <= 0:
        raise CliError("--n must be positive")
    workers = args.workers or default_workers()
    console = Console(stderr=True)
    total = args.n * (len(policies) + 1)
    with progress_bar("episodes", console) as prog:
        task = prog.add_task("episodes", total=total)
        result = run_benchmark(
            _spec(args),
            args.suite,
            args.n,
            args.seed,
            args.tier,
            policies,
            workers=workers,
            ray_address=args.ray,
            progress=lambda r: prog.update(task, advance=1),
            shared=not args.no_shared_trunk,
        )
    table = Table(title=f"suite {args.suite}, tier {args.tier}, n {args.n}, seed {args.seed}")
    pol = result.result["policies"]
    more_bounds = list(next(iter(pol.values()))["bound_ratios"])[1:]
    for col in (
        "policy",
        "threats",
        "saves",
        "save rate",
        "95 % CI",
        "oracle ratio",
        "own goals",
        "timeouts",
        "false dives",
        "wrong side",
        "errors",
        "reaction [s]",
        *(f"ratio to {b}" for b in more_bounds),
    ):
        table.add_column(col, justify="right")
    for name, m in pol.items():
        table.add_row(
            name,
            str(m["threats"]),
            str(m["saves"]),
            f"{m['save_rate']:.3f}",
            f"[{m['save_rate_ci'][0]:.2f}, {m['save_rate_ci'][1]:.2f}]",
            "–" if m["oracle_ratio"] is None else f"{m['oracle_ratio']:.3f}",
            str(m["own_goals"]),
            str(m["timeouts"]),
            str(m["false_dives"]),
            str(m["wrong_side_dives"]),
            str(m["errors"]),
            "–" if m["mean_reaction_s"] is None else f"{m['mean_reaction_s']:.2f}",
            *(
                "–" if m["bound_ratios"][b] is None else f"{m['bound_ratios'][b]:.3f}"
                for b in more_bounds
            ),
        )
    Console().print(table)
    _print_significance(result.result, policies)
    for name, rs in result.by_policy.items():
        bad = [r.summary.error for r in rs if r.summary.error]
        if bad:
            print(
                f"goalie: policy '{name}' raised or returned garbage in {len(bad)} of "
                f"{len(rs)} episodes (counted as its errors; first: {bad[0]})",
                file=sys.stderr,
            )
    episodes = total
    console.print(
        f"{episodes} episodes in {result.wall_s:.1f} s ({episodes / result.wall_s:.1f} episodes/s, "
        f"{workers if not args.ray else 'ray'} workers; simulated {result.sim_s:.0f} s, "
        f"{result.sim_s / result.wall_s:.1f}x real time)"
    )
    if args.json:
        write_json(Path(args.json), result.result)
    if args.out or args.html:
        out = Path(args.out) if args.out else Path(args.html).with_suffix("").parent / "report"
        files = write_outputs(
            result, out, Path(args.html) if args.html else None, args.episode_plots
        )
        console.print(
            f"wrote {len(files)} files under {out}" + (f" and {args.html}" if args.html else "")
        )
    return 0


def check_policies(policies: list[str], settings: Any) -> None:
    """Build each policy once in this process: an unknown name or a plug-in that cannot be
    loaded is one CliError line naming it, before any work."""
    from goalie.behavior.policies import make_policy
    from goalie.commands.common import CliError
    from goalie.sim.session import load_world

    field = load_world(settings).field
    for name in policies:
        if name in ("hindsight", "hindsight_causal"):
            continue
        try:
            make_policy(name, settings, field)
        except ValueError as e:
            raise CliError(str(e)) from None


def _print_significance(result: dict[str, Any], policies: list[str]) -> None:
    """One line per policy pair with `ours` (or the first policy): the paired p and whether it
    is significant at the run's level."""
    first = "ours" if "ours" in policies else policies[0]
    alpha = result["significance"]
    m = result["policies"][first]
    for b, p in m.get("mcnemar_p", {}).items():
        d = m["saves"] - result["policies"][b]["saves"]
        verdict = "significant" if p < alpha else "not significant"
        print(f"{first} vs {b}: {d:+d} saves, McNemar p {p:.3g} ({verdict} at {alpha})")


def register(sub: Any, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "shots", parents=[common], help="save rate of defence policies on shot suites"
    )
    p.add_argument(
        "--suite",
        default="standard",
        help="penalty, standard, hard, no-threat, long, rebound, shootout, dribble",
    )
    p.add_argument("--n", type=int, default=100, help="shots in the suite")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--tier",
        default="features",
        help="features (oracle percepts) or pixels (rendered + vision)",
    )
    p.add_argument(
        "--policy",
        default="ours,thesis,bhuman,hulks,naodevils,runswift,stand,oracle",
        help="comma-separated policies: built-in names, <peer>@own-body, hindsight (the upper "
        "bound, features tier), hindsight_causal (the bound of a keeper that reacts), or a "
        "team's own package.module:Class",
    )
    p.add_argument("--workers", type=int, default=0, help="worker processes (default: all cores)")
    p.add_argument(
        "--ray", metavar="ADDRESS", help="run episodes as Ray tasks ('local' starts one)"
    )
    p.add_argument(
        "--no-shared-trunk",
        action="store_true",
        help="run every policy's episode apart (default: the built-in policies share each "
        "shot's episode until their decisions part; the same results, faster)",
    )
    p.add_argument("--json", help="write {suite, tier, n, seed, policies} here")
    p.add_argument("--out", help="folder for report.md, plots and episode pictures")
    p.add_argument("--html", help="write one self-contained HTML page here")
    p.add_argument("--episode-plots", type=int, default=8, help="episodes drawn per policy")
    p.set_defaults(func=run)
