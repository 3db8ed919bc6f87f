"""Every policy on one keeper body, with per-shot outcomes kept, and the paired comparison of
two such runs (the dynamic NAO against the kinematic puppet on the same shots, issue 15).

    PYTHONPATH=src python scripts/body_compare.py run --body dynamic --n 300 --seed 0 \\
        --workers 2 --json docs/results/standard_n300_seed0_dynamic.json
    PYTHONPATH=src python scripts/body_compare.py run --body kinematic ... --json K.json
    PYTHONPATH=src python scripts/body_compare.py compare K.json D.json

`run` writes what `goalie bench shots --json` writes (suite, tier, n, seed, policies) plus
`on_target` (per shot) and `episodes` (per policy and shot: outcome and the defence motions the
keeper started); `compare` prints per policy the saves on both bodies, the shots only one
saved (an exact McNemar test) and, for those, the first defence motion on each body."""

from __future__ import annotations

import argparse
import json
from collections import Counter
from pathlib import Path

from goalie.bench.metrics import mcnemar_exact
from goalie.bench.runner import SettingsSpec
from goalie.bench.shots import run_benchmark
from goalie.motion.params import MotionParams
from goalie.motion.reach import resolve_reach_table

POLICIES = "ours,thesis,bhuman,hulks,naodevils,runswift,stand,oracle"
DEFENCE = ("dive_left", "dive_right", "plant", "squat", "kick")


def run(a: argparse.Namespace) -> None:
    spec = SettingsSpec(None, None, (f'sim.body="{a.body}"', *a.set))
    pols = a.policy.split(",")
    r = run_benchmark(spec, a.suite, a.n, a.seed, "features", pols, a.workers)
    out = dict(r.result)
    out["body"] = a.body
    # the reach table the policies decided with ('': forward kinematics of the keyframes)
    out["reach_table"] = resolve_reach_table(
        spec.build().load(MotionParams, "motion").reach_table, spec.build()
    )
    out["wall_s"] = round(r.wall_s, 1)
    out["overrides"] = list(spec.overrides)
    out["on_target"] = [x.summary.outcome == "goal" for x in r.baseline]
    out["episodes"] = {
        p: [[x.summary.outcome, [m for _, m in x.summary.motions if m in DEFENCE]] for x in rs]
        for p, rs in r.by_policy.items()
    }
    Path(a.json).write_text(json.dumps(out, indent=1))
    for p, m in r.result["policies"].items():
        print(f"{p:10s} saves {m['saves']}/{m['on_target']} rate {m['save_rate']:.3f}")
    print(f"wall {r.wall_s:.0f} s")


def compare(a: argparse.Namespace) -> None:
    k, d = (json.loads(Path(f).read_text()) for f in (a.first, a.second))
    if k["on_target"] != d["on_target"]:
        raise SystemExit("the two runs are not on the same shots")
    on = k["on_target"]
    for p in k["episodes"]:
        if p not in d["episodes"]:
            continue
        ek, ed = k["episodes"][p], d["episodes"][p]
        sk = [on[i] and ek[i][0] != "goal" for i in range(len(on))]
        sd = [on[i] and ed[i][0] != "goal" for i in range(len(on))]
        only_k = [i for i in range(len(on)) if sk[i] and not sd[i]]
        only_d = [i for i in range(len(on)) if sd[i] and not sk[i]]

        def first(e: list[object]) -> str:
            motions = e[1]
            assert isinstance(motions, list)
            return str(motions[0]) if motions else "none"

        print(
            f"{p:10s} {k['body']} {sum(sk)} {d['body']} {sum(sd)} of {sum(on)}; "
            f"only {k['body']} {len(only_k)}, only {d['body']} {len(only_d)}, "
            f"McNemar p {mcnemar_exact(len(only_k), len(only_d)):.3g}"
        )
        pairs = Counter((first(ek[i]), first(ed[i])) for i in only_k)
        print(f"    only {k['body']} saved (its first motion, the other's): {dict(pairs)}")
        pairs = Counter((first(ek[i]), first(ed[i])) for i in only_d)
        print(f"    only {d['body']} saved: {dict(pairs)}")


def main() -> None:
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(required=True)
    r = sub.add_parser("run")
    r.add_argument("--body", choices=("kinematic", "dynamic"), required=True)
    r.add_argument("--suite", default="standard")
    r.add_argument("--n", type=int, default=300)
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--policy", default=POLICIES)
    r.add_argument("--workers", type=int, default=1)
    r.add_argument("--json", required=True)
    r.add_argument("--set", action="append", default=[], help="a setting, as goalie --set")
    r.set_defaults(func=run)
    c = sub.add_parser("compare")
    c.add_argument("first")
    c.add_argument("second")
    c.set_defaults(func=compare)
    a = ap.parse_args()
    a.func(a)


if __name__ == "__main__":
    main()
