"""`goalie bench prediction --n N --seed S --json PATH`: ball filter and thesis heuristics
against the truth on simulated shots (see `goalie.bench.prediction`)."""

from __future__ import annotations

import argparse
from typing import Any


def run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from goalie.bench.prediction import run_prediction_bench
    from goalie.commands.common import CliError, settings_from_args
    from goalie.output import progress_bar, write_json

    if args.n < 1:
        raise CliError("--n must be at least 1")
    settings = settings_from_args(args)
    console = Console(stderr=True)
    with progress_bar("prediction", console) as prog:
        task = prog.add_task("shots", total=args.n)
        result = run_prediction_bench(
            settings, args.n, args.seed, progress=lambda i: prog.update(task, advance=1)
        )
    table = Table(title=f"goalie bench prediction: {args.n} shots, seed {args.seed}")
    table.add_column("estimator")
    for k in ("crossing err 1 s (m)", "crossing err 0.5 s (m)", "time err (s)", "NEES mean"):
        table.add_column(k, justify="right")
    for name in ("filter", "thesis"):
        d = result[name]
        assert isinstance(d, dict)
        table.add_row(
            name,
            *[
                f"{d[k]:.3f}" if k in d else "-"
                for k in (
                    "crossing_err_m_1s",
                    "crossing_err_m_0_5s",
                    "time_err_s_median",
                    "nees_mean",
                )
            ],
        )
    Console().print(table)
    console.print(
        f"reacquire_frames {result['reacquire_frames']} (max {result['reacquire_frames_max']}),"
        f" state_dim {result['filter']['state_dim']}"  # type: ignore[index]
    )
    if args.json:
        write_json(args.json, result)
    return 0


def register(sub: Any, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "prediction", parents=[common], help="ball filter and thesis heuristics vs the truth"
    )
    p.add_argument("--n", type=int, default=50, help="number of shots")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", help="write the figures here")
    p.set_defaults(func=run)
