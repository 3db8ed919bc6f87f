"""The policies' reach table from `goalie bench motions` runs on the dynamic body.

    goalie bench motions --runs 100 --seed 0 --json out/motions.json
    python scripts/reach_tables.py out/motions.json [more.json ...] [--name dynamic]
        [--times-from OLD.json] [--base OLD.json] [--min-with FROM_WALK.json]

writes src/goalie/motion/data/reach/NAME.json, which `--set motion.reach_table="NAME"` makes the
keeper and every peer policy use (goalie.motion.reach.load_reach_table; the default "auto"
uses "dynamic" whenever the keeper drives the dynamic body): per defence motion what it blocks
over time (the probe balls of goalie.bench.blocking: the outer edge of the ball-centre offsets
blocked in 90 % of the runs at every probe speed, less the ball radius, and the inner edge;
older bench files without them: the 10th percentile of the farthest low body point), its side,
duration and the time it keeps the keeper on the ground; and the walk's measured sideways
speed. The table describes the dynamic body only (the kinematic body's reach is the forward
kinematics of its keyframes, goalie.motion.reach.motion_reach). Several bench files (e.g. the
dives at 100 runs, the rest at fewer) are merged, later files' motions over earlier ones'."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT_DIR = ROOT / "src" / "goalie" / "motion" / "data" / "reach"

SIDES = {"dive_left": "left", "dive_right": "right"}
DEFENCE = ("stand", "squat", "plant", "dive_left", "dive_right")
DOWN_WITHOUT_GET_UP_S = 10.0
"""Time on the ground charged to a motion that falls when no get-up motion succeeds."""


def table(bench: dict[str, object]) -> dict[str, object]:
    motions = bench["motions"]
    assert isinstance(motions, dict)
    get_up = [
        motions[n] for n in ("get_up_front", "get_up_back") if n in motions
    ]  # the slower of the two, if both work
    up_s = max((g["duration_s"] for g in get_up if g["success_rate"] >= 0.95), default=None)
    # measured get-ups after the real motions (`goalie bench motions`' "get_up" section: from
    # the request to upright, the calm-gyro wait and retries included): the expected time down,
    # the median time up where it gets up and `DOWN_WITHOUT_GET_UP_S` where it does not
    after = bench.get("get_up")
    up_after: dict[str, float] = {}
    if isinstance(after, dict):
        for start, g in after.items():
            t = g.get("time_to_get_up_s")
            rate = float(g.get("success_rate", 0.0))
            t_up = float(t) if isinstance(t, float | int) else DOWN_WITHOUT_GET_UP_S
            up_after[start] = rate * t_up + (1.0 - rate) * DOWN_WITHOUT_GET_UP_S
    out: dict[str, object] = {}
    for name in DEFENCE:
        if name not in motions:
            continue
        m = motions[name]
        # what the probe balls say the body blocks (goalie.bench.blocking), where measured;
        # else the farthest low body point (older bench files)
        measured = m.get("block_reach_m", m["reach_m"])
        times = [float(t) for t, _ in measured]
        reach = [float(r) for _, r in measured]
        falls = name.startswith("dive") or name == "plant"
        ground = m["time_to_ground_s"]
        duration = float(m["duration_s"])
        ground_time = 0.0
        if name.startswith("dive"):
            lying = duration - (float(ground) if ground is not None else duration)
            up = up_after.get(name, up_s)
            ground_time = lying + (up if up is not None else DOWN_WITHOUT_GET_UP_S)
            duration += up if up is not None else DOWN_WITHOUT_GET_UP_S
        elif name == "plant":  # it holds the block, then gets up (measured after real plants)
            ground_time = duration + up_after.get("plant", 0.0)
            duration = ground_time
        out[name] = {
            "side": SIDES.get(name, "both"),
            "times_s": times,
            "lateral_reach_m": reach,
            "min_lateral_m": float(m.get("block_min_lateral_m", 0.0)),
            "duration_s": duration,
            "ground_time_s": ground_time,
            "falls": falls,
            "success_rate": m["success_rate"],
        }
    walk = bench.get("walk")
    vy = walk["sideways_mps"] if isinstance(walk, dict) else 0.0
    if not isinstance(vy, float | int) or not math.isfinite(vy):
        vy = 0.0
    blocked = all("block_reach_m" in motions[n] for n in out)
    walk_out: dict[str, object] = {"sideways_mps": vy}
    start = bench.get("walk_start")
    if isinstance(start, dict) and isinstance(start.get("sideways_m"), list):
        walk_out["from_stand_m"] = start["sideways_m"]
    return {
        "source": f"goalie bench motions --runs {bench.get('runs')} --seed {bench.get('seed')}",
        "body": "dynamic",
        "measure": "blocked probe balls" if blocked else "farthest low body point",
        "motions": out,
        "walk": walk_out,
    }


def lower_blocks(motions: dict[str, object], other: dict[str, object]) -> list[str]:
    """Where `other` (a bench file's motions, e.g. the same motions started from a walk) has a
    motion's probe-ball block too, keep per crossing time the smaller reach of the two and the
    larger inner edge (a block counts where it holds from either start); the names changed."""
    changed = []
    for name, m in motions.items():
        o = other.get(name)
        if not (isinstance(m, dict) and isinstance(o, dict)):
            continue
        if "block_reach_m" not in m or "block_reach_m" not in o:
            continue
        theirs = {float(t): float(r) for t, r in o["block_reach_m"]}
        m["block_reach_m"] = [
            [t, min(float(r), theirs.get(float(t), float(r)))] for t, r in m["block_reach_m"]
        ]
        m["block_min_lateral_m"] = max(
            float(m.get("block_min_lateral_m", 0.0)), float(o.get("block_min_lateral_m", 0.0))
        )
        changed.append(name)
    return changed


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("bench_json", type=Path, nargs="+")
    ap.add_argument("--name", default="dynamic")
    ap.add_argument(
        "--times-from",
        type=Path,
        help="a reach table whose motions' durations and ground times, and walk speed, are kept "
        "(the get-ups and the walk measured before, when the bench files do not have them)",
    )
    ap.add_argument(
        "--base",
        type=Path,
        help="a reach table whose motions the bench files do not measure are kept as they are "
        "(e.g. the dives measured again from a walk, the rest as before)",
    )
    ap.add_argument(
        "--min-with",
        type=Path,
        help="a bench file of the same motions started otherwise (`--from-walk`): each motion "
        "it has blocks, per crossing time, only what both starts block",
    )
    args = ap.parse_args(argv)
    bench: dict[str, object] = {"motions": {}}
    runs: list[str] = []
    seeds: list[str] = []
    for path in args.bench_json:
        try:
            b = json.loads(path.read_text())
        except (OSError, ValueError) as e:
            print(f"error: {path}: {e}", file=sys.stderr)
            return 2
        if not isinstance(b, dict) or not isinstance(b.get("motions"), dict):
            print(f"error: {path}: not the JSON of goalie bench motions", file=sys.stderr)
            return 2
        bench["motions"].update(b["motions"])  # type: ignore[attr-defined]
        if "walk" in b:
            bench["walk"] = b["walk"]
        if "walk_start" in b:
            bench["walk_start"] = b["walk_start"]
        if "get_up" in b:
            bench["get_up"] = b["get_up"]
        runs.append(f"{b.get('runs')}" + (" from a walk" if b.get("start") == "walk" else ""))
        seeds.append(f"{b.get('seed')}")
    bench["runs"] = "/".join(runs)
    bench["seed"] = "/".join(seeds)
    lowered: list[str] = []
    if args.min_with is not None:
        try:
            other = json.loads(args.min_with.read_text())["motions"]
        except (OSError, ValueError, KeyError, TypeError) as e:
            print(
                f"error: {args.min_with}: not the JSON of goalie bench motions ({e})",
                file=sys.stderr,
            )
            return 2
        lowered = lower_blocks(bench["motions"], other)  # type: ignore[arg-type]
    out = table(bench)
    if lowered:
        what = f"{', '.join(lowered)}: the smaller block of these and {args.min_with.name}"
        out["source"] = f"{out['source']}; {what}"
    if args.times_from is not None:
        try:
            old = json.loads(args.times_from.read_text())
            old_m, old_walk = old["motions"], old["walk"]
        except (OSError, ValueError, KeyError, TypeError) as e:
            print(f"error: {args.times_from}: not a reach table ({e})", file=sys.stderr)
            return 2
        motions = out["motions"]
        assert isinstance(motions, dict)
        for n, m in motions.items():
            if n in old_m:
                m["duration_s"] = old_m[n]["duration_s"]
                m["ground_time_s"] = old_m[n]["ground_time_s"]
        if "walk" not in bench:
            out["walk"] = {
                **old_walk,
                **{k: v for k, v in out["walk"].items() if k != "sideways_mps"},
            }
        out["source"] = f"{out['source']}; times and walk from {old.get('source')}"
    if args.base is not None:
        try:
            base = json.loads(args.base.read_text())
            base_m = base["motions"]
        except (OSError, ValueError, KeyError, TypeError) as e:
            print(f"error: {args.base}: not a reach table ({e})", file=sys.stderr)
            return 2
        motions = out["motions"]
        assert isinstance(motions, dict)
        new = sorted(motions)
        out["motions"] = {
            n: motions.get(n, base_m.get(n)) for n in DEFENCE if n in motions or n in base_m
        }
        if "walk" not in bench and "walk" in base:
            kept = {k: v for k, v in out["walk"].items() if k != "sideways_mps"}  # type: ignore[union-attr]
            out["walk"] = {**base["walk"], **kept}
        what = ", ".join(new) if new else "walk.from_stand_m"
        out["source"] = f"{what}: {out['source']}; the rest: {base.get('source')}"
    OUT_DIR.mkdir(parents=True, exist_ok=True)
    path = OUT_DIR / f"{args.name}.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
