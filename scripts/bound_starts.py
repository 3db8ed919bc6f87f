"""A `bench shots` run (the same JSON as `goalie bench shots --json`) that also prints when
each policy starts its defence motion, relative to the kick, on the shots it keeps out, beside
the host's floor (`host_ref_ms`):

    python scripts/bound_starts.py --suite penalty --n 1000 --policy hindsight_causal \
        --json runs/penalty_causal.json

Starts: the first defence motion (`bench.metrics.DEFENCE_MOTIONS`) from 0.5 s before the
kick, on on-target shots kept out with one (a save by standing still has none). For
`hindsight_causal` also how far after its earliest allowed start (`ReactionLimits`) it began.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from goalie.bench.hindsight import ReactionLimits, shot_seen_time
from goalie.bench.metrics import DEFENCE_MOTIONS, KEPT_OUT
from goalie.bench.perf.shots import host_reference_ms
from goalie.bench.runner import SettingsSpec
from goalie.bench.shots import run_benchmark
from goalie.output import write_json
from goalie.sim.oracle import OracleParams
from goalie.sim.session import load_world


def _quantiles(xs: list[float]) -> dict[str, float | int]:
    if not xs:
        return {"count": 0}
    q = np.quantile(xs, [0.1, 0.25, 0.5, 0.75, 0.9])
    return {"count": len(xs), "p10": q[0], "p25": q[1], "median": q[2], "p75": q[3], "p90": q[4]}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--suite", default="penalty")
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--policy", default="ours,hindsight,hindsight_causal")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--json", help="write the bench shots JSON here")
    a = ap.parse_args()
    policies = [p.strip() for p in a.policy.split(",") if p.strip()]
    ref0 = host_reference_ms(1)
    spec = SettingsSpec()
    t0 = time.perf_counter()
    run = run_benchmark(spec, a.suite, a.n, a.seed, "features", policies, a.workers)
    wall = time.perf_counter() - t0
    if a.json:
        write_json(a.json, run.result)
    world = load_world(spec.build())
    lim = ReactionLimits.from_params(world.sim_params, world.settings.load(OracleParams, "oracle"))
    on_target = run.result["on_target"]
    out: dict[str, object] = {"suite": a.suite, "n": a.n, "seed": a.seed, "wall_s": wall}
    for p, recs in run.by_policy.items():
        starts, after_earliest = [], []
        for r in recs:
            s = r.summary
            if not on_target[s.index] or s.outcome not in KEPT_OUT:
                continue
            first = next(
                (t for t, m in s.motions if m in DEFENCE_MOTIONS and t >= s.kick_time_s - 0.5),
                None,
            )
            if first is None:
                continue
            starts.append(first - s.kick_time_s)
            if p == "hindsight_causal":
                # the record's tracks are the standing keeper's episode the search started from
                seen = shot_seen_time(r.ball_track, r.keeper_track, s.kick_time_s, lim)
                after_earliest.append(first - lim.earliest(seen))
        m = run.result["policies"][p]
        out[p] = {
            "saves": m["saves"],
            "threats": m["threats"],
            "bound_ratios": m["bound_ratios"],
            "start_after_kick_s": _quantiles(starts),
            **({"start_after_earliest_s": _quantiles(after_earliest)} if after_earliest else {}),
        }
    out["host_ref_ms"] = [ref0, host_reference_ms(1)]
    print(json.dumps(out, indent=1, default=float))


if __name__ == "__main__":
    main()
