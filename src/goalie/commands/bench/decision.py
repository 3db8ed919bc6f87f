"""`goalie bench decision --n N --seed S [--policy a,b] [--json PATH]`: the defence policies
side by side on identical synthetic shots, open loop (see `goalie.bench.decision`)."""

from __future__ import annotations

import argparse
from typing import Any


def run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from goalie.behavior.policies import POLICY_NAMES
    from goalie.bench.decision import run_decision_bench
    from goalie.commands.common import CliError, settings_from_args
    from goalie.output import progress_bar, write_json

    if args.n < 1:
        raise CliError("--n must be at least 1")
    names = [p.strip() for p in args.policy.split(",") if p.strip()]
    unknown = [p for p in names if p not in POLICY_NAMES]
    if unknown or not names:
        raise CliError(f"unknown policy {unknown} (known: {', '.join(POLICY_NAMES)})")
    settings = settings_from_args(args)
    console = Console(stderr=True)
    with progress_bar("decision", console) as prog:
        task = prog.add_task("shots", total=args.n)
        result = run_decision_bench(
            settings, args.n, args.seed, names, lambda i: prog.update(task, advance=1)
        )
    table = Table(
        title=f"goalie bench decision (open loop): {args.n} shots, "
        f"{result['goal_bound']} goal-bound, seed {args.seed}"
    )
    for c in ("policy", "saves", "goals", "save rate", "false falls", "lead (s)"):
        table.add_column(c, justify="right")
    for n in names:
        d = result[n]
        assert isinstance(d, dict)
        table.add_row(
            n,
            str(d["save"]),
            str(d["goal"]),
            f"{d['save_rate']:.3f}",
            str(d["false_fall"]),
            f"{d['decision_lead_s_median']:.2f}",
        )
    Console().print(table)
    if args.json:
        write_json(args.json, result)
    return 0


def register(sub: Any, common: argparse.ArgumentParser) -> None:
    from goalie.behavior.policies import POLICY_NAMES

    p = sub.add_parser(
        "decision", parents=[common], help="defence policies side by side, open loop"
    )
    p.add_argument("--n", type=int, default=200, help="number of shots")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--policy", default=",".join(POLICY_NAMES), help="comma-separated policies")
    p.add_argument("--json", help="write the figures here")
    p.set_defaults(func=run)
