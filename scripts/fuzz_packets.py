"""Feed hostile packets to every decoder and count crashes (goalie.net.fuzz).

    python scripts/fuzz_packets.py [--n 100000] [--seed 0]

--n packets per decoder (GameController v18, v19, return packets, team messages; each
GameController packet also goes through a GameStateTracker). Prints the counts per decoder and
exits 1 if anything raised."""

from __future__ import annotations

import argparse
import logging
import sys
import time
from collections import Counter

from rich.progress import Progress

from goalie.net.fuzz import run_fuzz


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100_000, help="hostile packets per decoder")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    if args.n < 1:
        print(f"fuzz_packets: error: --n must be >= 1, got {args.n}", file=sys.stderr)
        return 2
    logging.getLogger("goalie.net").setLevel(logging.ERROR)  # the tracker's silence warnings
    t0 = time.perf_counter()
    with Progress(transient=True) as prog:
        task = prog.add_task("packets", total=4 * args.n)
        rep = run_fuzz(args.n, args.seed, lambda k: prog.update(task, completed=k))
    dt = time.perf_counter() - t0
    for name in ("gc_v18", "gc_v19", "return", "team", "tracker"):
        top = ", ".join(f"{r} {c}" for r, c in rep.reasons.get(name, Counter()).most_common(4))
        print(
            f"{name:8s} fed {rep.fed[name]:7d}  decoded {rep.decoded[name]:6d}  "
            f"crashes {rep.crashes[name]}" + (f"  rejected: {top}" if top else "")
        )
    total = sum(rep.crashes.values())
    print(f"seed {args.seed}: {sum(rep.fed.values())} packets in {dt:.1f} s, {total} crashes")
    for name, msg in rep.first_crash.items():
        print(f"first crash in {name}: {msg}", file=sys.stderr)
    return 1 if total else 0


if __name__ == "__main__":
    raise SystemExit(main())
