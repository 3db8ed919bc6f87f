"""`goalie run --backend lola [--socket PATH] [--duration S] [--json PATH] [--log DIR]`."""

from __future__ import annotations

import argparse
import logging
import signal
import sys
import time
from pathlib import Path
from types import FrameType


def run_lola(args: argparse.Namespace) -> int:
    from goalie.commands.common import CliError, settings_from_args
    from goalie.log.mcap_log import LogLimits, McapLog
    from goalie.output import write_json
    from goalie.port.client import KeeperRuntime, RuntimeParams, summary
    from goalie.port.realtime import MAX_RT_PRIORITY

    if args.duration is not None and args.duration <= 0:
        raise CliError(f"--duration must be positive, got {args.duration}")
    if args.log_image_every < 1:
        raise CliError("--log-image-every must be >= 1")
    if not 0 <= args.rt_priority <= MAX_RT_PRIORITY:
        raise CliError(f"--rt-priority must be 0..{MAX_RT_PRIORITY}, got {args.rt_priority}")
    logging.basicConfig(level=logging.INFO, stream=sys.stderr, format="goalie: %(message)s")
    settings = settings_from_args(args)
    limits = LogLimits(
        file_bytes=int(args.log_file_mb * 1024 * 1024),
        max_bytes=int(args.log_max_mb * 1024 * 1024),
    )
    if args.log:
        meta = McapLog(Path(args.log), limits, prefix="meta")
        meta.put(
            "/meta",
            0,
            {
                "robot": args.robot,
                "scenario": args.scenario,
                "set": list(settings.set_items),
                "seed": args.seed,
                "image_every": args.log_image_every,
                "socket": args.socket,
                "started_unix_s": time.time(),
            },
        )
        meta.close()
    params = RuntimeParams(
        image_every=args.log_image_every, seed=args.seed, motion_rt_priority=args.rt_priority
    )
    rt = KeeperRuntime(settings, args.socket, args.camera, params, args.log, limits)

    def on_signal(signum: int, _frame: FrameType | None) -> None:
        rt.stop.set()

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    print(f"goalie run: keeper on LoLA {args.socket}; Ctrl-C stops", file=sys.stderr, flush=True)
    from goalie.bench.perf.shots import host_reference_ms

    host_before = host_reference_ms(1)
    try:
        stats = rt.run(args.duration)
    except ConnectionError as e:
        raise CliError(str(e)) from None
    except RuntimeError as e:
        raise CliError(str(e)) from None
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    cog = rt.cognition_stats
    out = summary(stats, cog)
    out["host_ref_ms"] = {"before": host_before, "after": host_reference_ms(1)}
    secs = max(1e-9, out["duration_s"])
    out["cognition_events"] = {
        k: v
        for k, v in cog.items()
        if k not in ("cameras", "log", "tally", "tally_first", "decision_latency_s")
    }
    cam_stats = cog.get("cameras", {})
    out["cameras"] = cam_stats
    if args.log:
        from goalie.log.mcap_log import log_files

        files = log_files(Path(args.log))
        size = sum(p.stat().st_size for p in files)
        out["log"] = {
            "dir": args.log,
            "files": [str(p) for p in files],
            "bytes": size,
            "mb_per_min": size / 1e6 / (secs / 60.0),
            "image_every": args.log_image_every,
            "cognition": cog.get("log"),
        }
    print(
        f"goalie run: {out['lola_cycles']} LoLA cycles, {out['lola_late']} late; motion jitter "
        f"p99 {out['motion_jitter_p99_ms']:.2f} ms; cognition {out['cognition_hz']:.1f} Hz "
        f"({out['cognition_missed']} deadlines missed); {out['shots']} shots, {out['saves']} "
        f"saves, {out['goals']} goals; {out['fall_protections']} falls seen; "
        f"dropped {out['rejected'] or 'none'}; "
        f"events {out['events'] or 'none'}; camera {cam_stats}; motion thread "
        f"{out['motion_realtime']}",
        file=sys.stderr,
        flush=True,
    )
    if args.json:
        write_json(Path(args.json), out)
    return 0
