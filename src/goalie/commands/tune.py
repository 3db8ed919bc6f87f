"""`goalie tune`: search the `ours` policy's parameters on tuning seeds (goalie.bench.tune)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any


def run(args: argparse.Namespace) -> int:
    from rich.console import Console

    from goalie.bench.runner import SettingsSpec
    from goalie.bench.suites import SUITES
    from goalie.bench.tune import SPACES, TuneError, parse_ranges, tune, write_toml
    from goalie.commands.common import CliError, settings_from_args
    from goalie.output import progress_bar

    settings_from_args(args)
    if args.policy != "ours":
        raise CliError(f"goalie tune tunes the policy 'ours' only, got '{args.policy}'")
    if args.suite not in SUITES:
        raise CliError(f"unknown suite '{args.suite}' (known: {', '.join(sorted(SUITES))})")
    if args.budget <= 0:
        raise CliError(f"--budget must be positive, got {args.budget}")
    if args.workers <= 0:
        raise CliError(f"--workers must be positive, got {args.workers}")
    try:
        if args.space not in SPACES:
            raise TuneError(f"unknown --space '{args.space}' (known: {', '.join(SPACES)})")
        space = parse_ranges(args.param or (), SPACES[args.space])
    except TuneError as e:
        raise CliError(str(e)) from None
    try:
        import optuna  # noqa: F401
    except ImportError:
        raise CliError("goalie tune needs optuna: pip install 'goalie[tune]'") from None
    console = Console(stderr=True)
    spec = SettingsSpec(args.robot, args.scenario, tuple(args.set or ()))
    failed = 0
    with progress_bar("trials", console) as prog:
        task = prog.add_task("trials", total=args.budget)

        def tick(done: int, r: Any) -> None:
            nonlocal failed
            failed += r.error is not None
            prog.update(task, completed=done)

        try:
            result = tune(
                spec,
                args.suite,
                args.budget,
                args.n,
                args.seed,
                space,
                args.workers,
                args.ray,
                args.report_n,
                args.report_seed,
                progress=tick,
            )
        except TuneError as e:
            raise CliError(str(e)) from None
    r = result.report
    b = r["best"]
    out = Path(args.out) if args.out else Path("runs") / f"tuned_ours_{args.suite}.toml"
    files = write_toml(result, out)
    console.print(
        f"{len(r['trials'])} trials ({r['failed']} failed) in {r['wall_s']:.1f} s: "
        f"{r['trials_per_minute']:.2f} trials/min on {r['workers']} workers (shared machine)"
    )
    console.print(
        f"best trial {b['number']}: score {b['score']:.3f} (save rate {b['save_rate']:.3f}, "
        f"false-dive rate {b['false_dive_rate']:.3f}) on tuning seed {r['tuning_seed']}"
    )
    if "report" in r:
        rep = r["report"]
        console.print(
            f"report seed {rep['seed']}, n {rep['n']}: untuned {rep['untuned']['score']:.3f}, "
            f"tuned {rep['tuned']['score']:.3f}"
        )
    console.print(f"wrote {', '.join(str(f) for f in files)}")
    return 0


def register(sub: Any, common: argparse.ArgumentParser) -> None:
    from goalie.bench.tune import DEFAULT_TUNING_SEED

    p = sub.add_parser(
        "tune",
        parents=[common],
        help="search the ours policy's parameters on tuning seeds (Optuna)",
    )
    p.add_argument("--policy", default="ours", help="the policy to tune (ours)")
    p.add_argument("--suite", default="hard", help="penalty, standard, hard")
    p.add_argument("--budget", type=int, default=20, help="number of trials")
    p.add_argument("--n", type=int, default=60, help="shots per trial")
    p.add_argument(
        "--seed",
        type=int,
        default=DEFAULT_TUNING_SEED,
        help="tuning suite seed (goalie.bench.tune.TUNING_SEEDS; disjoint from report seeds)",
    )
    p.add_argument(
        "--param",
        action="append",
        metavar="NAME=LO:HI",
        help="search range of a parameter (replaces or adds to the default space)",
    )
    p.add_argument(
        "--space",
        default="default",
        help="search space: default, or penalty (only the penalty-kick parameters)",
    )
    p.add_argument(
        "--workers", type=int, default=2, help="trials run in parallel (also the batch with --ray)"
    )
    p.add_argument("--ray", metavar="ADDRESS", help="run trials as Ray tasks ('local' starts one)")
    p.add_argument(
        "--report-n",
        type=int,
        default=0,
        help="also score the tuned and untuned parameters on this many report-seed shots",
    )
    p.add_argument("--report-seed", type=int, default=0, help="report suite seed (REPORT_SEEDS)")
    p.add_argument("--out", help="TOML to write (default runs/tuned_ours_<suite>.toml)")
    p.set_defaults(func=run)
