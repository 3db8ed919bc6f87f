"""Where `ours` loses the shots `hindsight` saves (issue 20): per episode, hindsight's motion and
start time beside our keeper's first block and when its ball model first gave a crossing.

    PYTHONPATH=src python scripts/hindsight_gap.py --suite penalty --n 300 --seed 0 \
        --policy ours,hulks,oracle,hindsight --out runs/gap/penalty_before
    # after a change: run `ours` only and take the other policies from the first run
    PYTHONPATH=src python scripts/hindsight_gap.py --suite penalty --n 300 --seed 0 \
        --policy ours --reuse runs/gap/penalty_before/run.pkl --out runs/gap/penalty_after

The benchmark is `goalie bench shots`' own (`run_benchmark`, `score_run`), so `result.json` is
the document `goalie bench shots --json` writes. Then every on-target shot that `hindsight` saves
and `ours` concedes is replayed with `scripts/keeper_analysis.py`'s trace (the ball model, the
shot prediction, the policy's reasons per cycle) and classed. Evaluation only: it reads the
simulator's truth; the keeper does not."""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import pickle
import sys
from pathlib import Path
from typing import Any

import numpy as np

from goalie.bench.runner import SettingsSpec
from goalie.bench.shots import run_benchmark, score_run
from goalie.bench.suites import make_suite
from goalie.sim.session import KeeperSession, load_world

BLOCKS = ("dive_left", "dive_right", "plant", "squat", "sidestep")


def _analysis() -> Any:
    p = Path(__file__).with_name("keeper_analysis.py")
    spec = importlib.util.spec_from_file_location("keeper_analysis", p)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules["keeper_analysis"] = mod
    spec.loader.exec_module(mod)
    return mod


def _first_block(motions: Any, kick: float) -> tuple[float, str] | None:
    for t, n in motions:
        if t >= kick - 0.5 and n in BLOCKS:
            return t - kick, n
    return None


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--suite", default="penalty")
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--policy", default="ours,hulks,oracle,hindsight")
    ap.add_argument("--reuse", help="run.pkl of an earlier run: take the other policies from it")
    ap.add_argument("--set", action="append", default=[], help="config override")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    spec = SettingsSpec(overrides=tuple(a.set))
    pols = a.policy.split(",")
    run = run_benchmark(spec, a.suite, a.n, a.seed, "features", pols, a.workers)
    by_policy = dict(run.by_policy)
    baseline = run.baseline
    if a.reuse:
        with Path(a.reuse).open("rb") as fh:
            old = pickle.load(fh)
        for p, rs in old["by_policy"].items():
            by_policy.setdefault(p, rs)
    result = score_run(a.suite, "features", a.n, a.seed, baseline, by_policy)
    result["world"] = run.result.get("world")
    result["wall_s"] = run.wall_s
    (out / "result.json").write_text(json.dumps(result, indent=2))
    with (out / "run.pkl").open("wb") as fh:
        pickle.dump({"by_policy": by_policy, "baseline": baseline}, fh)
    for p, m in result["policies"].items():
        print(
            f"{p:10s} saves {m['saves']}/{m['threats']} ratio {m['oracle_ratio']} "
            f"false dives {m['false_dives']} ({m['false_dive_rate']:.3f})"
        )
    if "hindsight" not in by_policy or "ours" not in by_policy:
        return
    ka = _analysis()
    on = [r.summary.outcome == "goal" for r in baseline]
    lost = [
        i
        for i in range(a.n)
        if on[i]
        and by_policy["hindsight"][i].summary.outcome != "goal"
        and by_policy["ours"][i].summary.outcome == "goal"
    ]
    world = load_world(spec.build())
    shots = make_suite(a.suite, world.field, a.n, a.seed, world.sim_params.ball_deceleration_m_s2)
    session = KeeperSession(
        load_world(SettingsSpec(overrides=(*a.set, 'agent.policy="ours"')).build())
    )
    rows = []
    for i in lost:
        ep = ka._trace(session, shots[i], i)
        hs = by_policy["hindsight"][i].summary
        kick = hs.kick_time_s
        h_t, h_m = hs.motions[-1][0] - kick, hs.motions[-1][1]
        ob = _first_block(by_policy["ours"][i].summary.motions, kick)
        y, t_arr = ka._arrival(ep)
        first_est = next((c.t for c in ep.cycles if c.t > 0 and math.isfinite(c.est_yk)), math.nan)
        reasons = [
            (round(c.t, 3), c.reason)
            for c in ep.cycles
            if 0 < c.t <= (ob[0] if ob else t_arr) + 0.04 and c.reason
        ]
        if math.isnan(first_est) or first_est > t_arr:
            cause = "never seen"
        elif h_t < first_est:
            cause = "hindsight before first estimate"
        elif ob is None:
            cause = "no block"
        elif ob[1] != h_m:
            cause = "other motion" + (", later" if ob[0] > h_t + 0.02 else "")
        elif ob[0] > h_t + 0.02:
            cause = "same motion, later"
        else:
            cause = "same motion, not later"
        rows.append(
            {
                "index": i,
                "true_y_m": round(y, 3),
                "arrival_s": round(t_arr, 3),
                "hindsight": [h_m, round(h_t, 3)],
                "ours": [ob[1], round(ob[0], 3)] if ob else None,
                "first_estimate_s": round(first_est, 3),
                "cause": cause,
                "reasons": reasons[:12],
            }
        )
    session.close()
    causes: dict[str, int] = {}
    for r in rows:
        causes[r["cause"]] = causes.get(r["cause"], 0) + 1
    h_starts = [r["hindsight"][1] for r in rows]
    o_starts = [r["ours"][1] for r in rows if r["ours"]]
    gap = {
        "suite": a.suite,
        "n": a.n,
        "seed": a.seed,
        "lost_to_hindsight": len(rows),
        "causes": causes,
        "hindsight_start_median_s": float(np.median(h_starts)) if h_starts else None,
        "ours_start_median_s": float(np.median(o_starts)) if o_starts else None,
        "hindsight_motions": {
            m: sum(1 for r in rows if r["hindsight"][0] == m)
            for m in {r["hindsight"][0] for r in rows}
        },
        "episodes": rows,
    }
    (out / "gap.json").write_text(json.dumps(gap, indent=1))
    print(json.dumps({k: v for k, v in gap.items() if k != "episodes"}, indent=1))


if __name__ == "__main__":
    main()
