"""`goalie bench shots` with per-shot outcomes kept and an exact McNemar test of `ours` against
every other policy on the same on-target shots (issue 20's report); with `--against` also of
each policy against the same policy in an earlier run of this script (the same suite, n and
seed: a branch point against a change).

    PYTHONPATH=src python scripts/paired_bench.py --suite penalty --n 150 --seed 7 \
        --policy ours,hulks,oracle --workers 1 --json runs/paired_penalty.json \
        [--set sim.decision_latency_s=0] [--against runs/paired_penalty_before.json]"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from goalie.bench.metrics import mcnemar_exact
from goalie.bench.runner import SettingsSpec
from goalie.bench.shots import run_benchmark


def paired(a: list[bool], b: list[bool], on: list[bool]) -> dict[str, float]:
    """Shots only `a` saves, only `b` saves, and the exact McNemar p-value of the difference."""
    x = sum(1 for i, o in enumerate(on) if o and a[i] and not b[i])
    y = sum(1 for i, o in enumerate(on) if o and b[i] and not a[i])
    return {"only_first": x, "only_second": y, "p_value": mcnemar_exact(x, y)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--suite", default="penalty")
    ap.add_argument("--n", type=int, default=150)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--policy", default="ours,hulks,oracle")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--set", action="append", default=[], help="MODULE.KEY=VALUE")
    ap.add_argument("--against", help="an earlier JSON of this script: pair each policy with it")
    ap.add_argument("--json", required=True)
    a = ap.parse_args()
    pols = a.policy.split(",")
    spec = SettingsSpec(overrides=tuple(a.set))
    run = run_benchmark(spec, a.suite, a.n, a.seed, "features", pols, a.workers)
    on = [r.summary.outcome == "goal" for r in run.baseline]
    saved = {
        p: [on[i] and r.summary.outcome != "goal" for i, r in enumerate(rs)]
        for p, rs in run.by_policy.items()
    }
    vs_ours = {}
    for p in pols:
        if p != "ours" and "ours" in saved:
            r = paired(saved["ours"], saved[p], on)
            vs_ours[p] = {"only_ours": r["only_first"], "only_other": r["only_second"]}
            vs_ours[p]["p_value"] = r["p_value"]
    vs_before = {}
    if a.against:
        before = json.loads(Path(a.against).read_text())
        if (before["suite"], before["n"], before["seed"]) != (a.suite, a.n, a.seed):
            raise SystemExit("--against: a run of another suite, n or seed")
        for p in pols:
            if p in before.get("saved", {}):
                vs_before[p] = paired(saved[p], before["saved"][p], on)
    out = {
        **run.result,
        "paired_vs_ours": vs_ours,
        "paired_vs_before": vs_before,
        "wall_s": run.wall_s,
        "on_target": on,
        "saved": saved,
        "reaction_s": {p: [r.summary.reaction_s for r in rs] for p, rs in run.by_policy.items()},
        "first_motion": {
            p: [next((m for _, m in r.summary.motions if m != "stand"), "") for r in rs]
            for p, rs in run.by_policy.items()
        },
    }
    Path(a.json).parent.mkdir(parents=True, exist_ok=True)
    Path(a.json).write_text(json.dumps(out, indent=1))
    for p, m in run.result["policies"].items():
        print(
            f"{p:10s} saves {m['saves']}/{m['on_target']} rate {m['save_rate']:.3f} "
            f"oracle_ratio {m['oracle_ratio']} false_dive_rate {m['false_dive_rate']:.3f}",
            vs_ours.get(p, ""),
            "before:" if p in vs_before else "",
            vs_before.get(p, ""),
        )
    print(f"wall {run.wall_s:.0f} s")


if __name__ == "__main__":
    main()
