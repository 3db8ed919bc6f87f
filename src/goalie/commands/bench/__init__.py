"""`goalie bench ...`: the benchmarks, one module each in `goalie.commands.bench`."""

from __future__ import annotations

import argparse
import importlib
import pkgutil
from typing import Any


def register(sub: Any, common: argparse.ArgumentParser) -> None:
    import goalie.commands.bench as cmds

    b = sub.add_parser("bench", help="benchmarks (vision, localization, prediction, shots, perf)")
    bsub = b.add_subparsers(dest="bench", required=True, parser_class=type(b))
    for info in sorted(pkgutil.iter_modules(cmds.__path__), key=lambda m: m.name):
        importlib.import_module(f"goalie.commands.bench.{info.name}").register(bsub, common)
