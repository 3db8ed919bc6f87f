"""`goalie bench shots` with per-shot outcomes kept and an exact McNemar test of `ours` against
every other policy on the same on-target shots (issue 20's report).

    PYTHONPATH=src python scripts/paired_bench.py --suite penalty --n 150 --seed 7 \
        --policy ours,hulks,oracle --workers 1 --json runs/paired_penalty.json"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from goalie.bench.metrics import mcnemar_exact
from goalie.bench.runner import SettingsSpec
from goalie.bench.shots import run_benchmark


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--suite", default="penalty")
    ap.add_argument("--n", type=int, default=150)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--policy", default="ours,hulks,oracle")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--json", required=True)
    a = ap.parse_args()
    pols = a.policy.split(",")
    run = run_benchmark(SettingsSpec(), a.suite, a.n, a.seed, "features", pols, a.workers)
    on = [r.summary.outcome == "goal" for r in run.baseline]
    saved = {
        p: [on[i] and r.summary.outcome != "goal" for i, r in enumerate(rs)]
        for p, rs in run.by_policy.items()
    }
    paired = {}
    for p in pols:
        if p == "ours":
            continue
        b = sum(1 for i in range(a.n) if on[i] and saved["ours"][i] and not saved[p][i])
        c = sum(1 for i in range(a.n) if on[i] and saved[p][i] and not saved["ours"][i])
        paired[p] = {"only_ours": b, "only_other": c, "p_value": mcnemar_exact(b, c)}
    out = {**run.result, "paired_vs_ours": paired, "wall_s": run.wall_s}
    Path(a.json).write_text(json.dumps(out, indent=2))
    for p, m in run.result["policies"].items():
        print(
            f"{p:10s} saves {m['saves']}/{m['on_target']} rate {m['save_rate']:.3f} "
            f"oracle_ratio {m['oracle_ratio']} false_dive_rate {m['false_dive_rate']:.3f}",
            paired.get(p, ""),
        )


if __name__ == "__main__":
    main()
