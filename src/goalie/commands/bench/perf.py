"""`goalie bench perf --json PATH`: the speed of the pieces, one measurement module each."""

from __future__ import annotations

import argparse
import importlib
import pkgutil
from typing import Any


def run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    import goalie.bench.perf as perf
    from goalie.commands.common import settings_from_args
    from goalie.output import write_json

    settings = settings_from_args(args)
    results: dict[str, float] = {}
    console = Console(stderr=True)
    for info in sorted(pkgutil.iter_modules(perf.__path__), key=lambda m: m.name):
        if args.only and info.name not in args.only.split(","):
            continue
        console.print(f"measuring {info.name} ...")
        results.update(importlib.import_module(f"goalie.bench.perf.{info.name}").measure(settings))
    table = Table(title="goalie bench perf")
    table.add_column("metric")
    table.add_column("value", justify="right")
    for k, v in results.items():
        table.add_row(k, f"{v:.3f}")
    Console().print(table)
    if args.json:
        write_json(args.json, results)
    return 0


def register(sub: Any, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "perf", parents=[common], help="speed of vision, MCL, the cycle, the simulator"
    )
    p.add_argument("--json", help="write the figures here")
    p.add_argument("--only", help="comma-separated measurement modules, e.g. cycle,vision")
    p.set_defaults(func=run)
