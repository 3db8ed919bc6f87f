"""`goalie replay LOG [--from S --to S] [--out DIR] [--html PATH]`: a `run --backend lola` log
through the keeper again; where its decisions differ from the logged ones (goalie.log.replay)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any


def cmd_replay(args: argparse.Namespace) -> int:
    from goalie.commands.common import CliError
    from goalie.log.mcap_log import log_files
    from goalie.log.replay import replay, replay_html
    from goalie.output import write_json

    path = Path(args.log)
    if not path.exists() or not log_files(path) or not all(p.is_file() for p in log_files(path)):
        raise CliError(f"no log at {path} (a directory of .mcap files or one .mcap file)")
    if args.t_from is not None and args.t_to is not None and args.t_to < args.t_from:
        raise CliError("--to must not be before --from")
    res = replay(path, args.set or [], args.t_from, args.t_to)
    s = res.summary()
    if res.cycles == 0:
        raise CliError(
            f"{path}: no cognition cycle could be replayed (log problems: "
            f"{s['log_problems'] or 'none'}; skipped: {s['skipped'] or 'none'})"
        )
    print(
        f"goalie replay: {res.cycles} cycles replayed ({res.with_image} with their image), "
        f"{res.compared} compared, {len(res.differences)} decisions differ; "
        f"percepts re-run and different: {res.percept_differences}; "
        f"log problems {s['log_problems'] or 'none'}; skipped {s['skipped'] or 'none'}",
        file=sys.stderr,
    )
    for d in res.differences[:5]:
        print(
            f"  t={d['time_s']:.3f} s: logged {d['logged']['motion']['kind']} "
            f"{d['logged']['trace']}, replayed {d['replayed']['motion']['kind']} "
            f"{d['replayed']['trace']}",
            file=sys.stderr,
        )
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        write_json(out / "replay.json", {**s, "differences": res.differences})
    if args.html:
        replay_html(res, path, Path(args.html), [])
    if args.json:
        write_json(Path(args.json), s)
    return 0


def register(sub: Any, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "replay",
        parents=[common],
        help="feed a run --backend lola log through the keeper again and compare its decisions",
    )
    p.add_argument("log", help="log directory (run --log DIR) or one .mcap file")
    p.add_argument("--from", dest="t_from", type=float, help="compare from this time, s")
    p.add_argument("--to", dest="t_to", type=float, help="compare up to this time, s")
    p.add_argument("--out", help="write replay.json (every difference) here")
    p.add_argument("--html", help="draw the replay as the benchmark report's HTML page")
    p.add_argument("--json", help="write the summary JSON here")
    p.set_defaults(func=cmd_replay)
