"""The `goalie` command: the sub-commands are the modules of `goalie.commands` (shared helpers
in `goalie.commands.common`)."""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Sequence

import goalie.commands
from goalie.commands.common import CliError, Parser, common_parser
from goalie.config import ConfigError
from goalie.sim.errors import RenderUnavailable

FIRST = ("demo", "sim")
"""Listed first in the help (the two a user starts with); the others follow by name."""
HELPERS = frozenset({"common"})
"""Modules of `goalie.commands` that are not sub-commands."""


def build_parser() -> argparse.ArgumentParser:
    p = Parser(prog="goalie", description="A RoboCup goalkeeper in a MuJoCo simulator.")
    common = common_parser()
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)
    names = sorted(m.name for m in pkgutil.iter_modules(goalie.commands.__path__))
    names = [n for n in FIRST if n in names] + [
        n for n in names if n not in FIRST and n not in HELPERS
    ]
    for name in names:
        importlib.import_module(f"goalie.commands.{name}").register(sub, common)
    return p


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
    raise SystemExit(main())
