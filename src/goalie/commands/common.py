"""What every sub-command shares: the user-error exception, the argument parser that reports
errors in one line, the common options (profiles, world, `--set`) and the settings they choose,
and the camera frame as RGB for pictures. The progress bar and the JSON writer are in
`goalie.output` (the benchmarks' library code writes JSON too)."""

from __future__ import annotations

import argparse
import sys
from typing import Any, NoReturn

from goalie.config import Settings


class CliError(Exception):
    """A user error: one line on stderr, exit code 2."""


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line `goalie: error: ...` and exit code 2."""

    def error(self, message: str) -> NoReturn:
        print(f"goalie: error: {message}", file=sys.stderr)
        raise SystemExit(2)


def common_parser() -> argparse.ArgumentParser:
    """The options every simulator command takes (a parent parser)."""
    common = Parser(add_help=False)
    common.add_argument("--robot", help="robot profile (config/robots/NAME)")
    common.add_argument("--scenario", help="scenario profile (config/scenarios/NAME)")
    common.add_argument(
        "--world",
        choices=("clean", "realistic"),
        default=None,
        help="the simulated world (default: realistic where the camera is rendered)",
    )
    common.add_argument(
        "--set",
        action="append",
        metavar="MODULE.KEY=VALUE",
        help='override a parameter, e.g. --set sim.ball_style="orange"',
    )
    return common


def settings_from_args(args: argparse.Namespace, default_world: str | None = None) -> Settings:
    """Profiles and `--set` overrides; `--world` (or the command's `default_world`, which a
    `--set sim.world=...` overrides) chooses the simulated world."""
    s = Settings(robot=args.robot, scenario=args.scenario)
    world = getattr(args, "world", None)
    if world is None and default_world is not None:
        s.add_override(f'sim.world="{default_world}"')
    for item in args.set or []:
        s.add_override(item)
    if world is not None:
        s.add_override(f'sim.world="{world}"')
    return s


def frame_rgb(cf: Any) -> Any:
    """A camera frame's image as RGB (the realistic world's frames are YUYV)."""
    if cf.encoding == "yuyv":
        from goalie.perception.image_format import yuyv_to_rgb

        return yuyv_to_rgb(cf.image)
    return cf.image
