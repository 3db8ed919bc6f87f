"""Fuzz the LoLA sensor decoder: `python scripts/fuzz_lola.py [N] [SEED]` (default 10000, 0)."""

from __future__ import annotations

import json
import sys

from goalie.port.fuzz import run_fuzz

if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 10000
    seed = int(sys.argv[2]) if len(sys.argv) > 2 else 0
    r = run_fuzz(n, seed)
    print(json.dumps(r, indent=1))
    assert r["accepted"] + sum(r["rejected"].values()) == n
    print(
        f"fuzz_lola: {n} hostile messages, {r['accepted']} valid accepted, "
        f"{n - r['accepted']} dropped and counted, no exception ({r['seconds']:.1f} s)"
    )
