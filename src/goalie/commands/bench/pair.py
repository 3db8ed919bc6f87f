"""`goalie bench pair A.json[:POLICY] B.json[:POLICY]`: one policy of one `bench shots --json`
file against one of another on the same shots (e.g. before and after a change), with the exact
McNemar p of the shots where only one of them failed."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

RUN_KEYS = ("suite", "tier", "n", "seed")
"""What must agree for two files to hold the same shots."""


def _load(spec: str) -> tuple[str, dict[str, Any], str]:
    from goalie.commands.common import CliError

    path, _, policy = spec.partition(":")
    try:
        doc = json.loads(Path(path).read_text())
    except (OSError, ValueError) as e:
        raise CliError(f"{path}: cannot read a bench shots JSON ({e})") from None
    if not isinstance(doc, dict) or "on_target" not in doc or "policies" not in doc:
        raise CliError(
            f"{path}: no per-shot outcomes (written by `goalie bench shots --json` before they"
            " were added?)"
        )
    policy = policy or ("ours" if "ours" in doc["policies"] else next(iter(doc["policies"])))
    pm = doc["policies"].get(policy)
    if pm is None or "outcomes" not in pm:
        raise CliError(
            f"{path}: no outcomes of policy {policy!r} (has {', '.join(doc['policies'])})"
        )
    return path, doc, policy


def run(args: argparse.Namespace) -> int:
    from goalie.bench.metrics import compare_paired
    from goalie.commands.common import CliError
    from goalie.output import write_json

    pa, a, name_a = _load(args.a)
    pb, b, name_b = _load(args.b)
    differ = [k for k in RUN_KEYS if a.get(k) != b.get(k)]
    if differ or a["on_target"] != b["on_target"]:
        what = ", ".join(f"{k} {a.get(k)} vs {b.get(k)}" for k in differ) or "the on-target shots"
        raise CliError(f"{pa} and {pb} hold different shots: {what}")
    c = compare_paired(
        a["policies"][name_a]["outcomes"], b["policies"][name_b]["outcomes"], a["on_target"]
    )
    alpha = float(a.get("significance", 0.01))
    verdict = "significant" if c.mcnemar_p < alpha else "not significant"
    print(
        f"{a['suite']} n={a['n']} seed={a['seed']} ({a['tier']}): "
        f"A {name_a} {c.saves_a} saves, B {name_b} {c.saves_b} saves of "
        f"{sum(a['on_target'])} on target; only A failed {c.only_a_failed}, only B failed "
        f"{c.only_b_failed}; McNemar p {c.mcnemar_p:.3g} ({verdict} at {alpha})"
    )
    if args.json:
        write_json(
            args.json,
            {
                "a": {"file": pa, "policy": name_a, "saves": c.saves_a},
                "b": {"file": pb, "policy": name_b, "saves": c.saves_b},
                "only_a_failed": c.only_a_failed,
                "only_b_failed": c.only_b_failed,
                "mcnemar_p": c.mcnemar_p,
            },
        )
    return 0


def register(sub: Any, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser(
        "pair",
        parents=[common],
        help="one policy of one `bench shots --json` file against another's, same shots",
    )
    p.add_argument("a", help="A.json or A.json:POLICY (default ours, else the first)")
    p.add_argument("b", help="B.json or B.json:POLICY")
    p.add_argument("--json", help="write the comparison here")
    p.set_defaults(func=run)
