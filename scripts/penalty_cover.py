"""The block motions' closed-loop cover of penalty kicks (`behavior/policies/penalty_cover.py`):
re-simulate penalty shots with each block motion at every start a reacting keeper could make,
as `hindsight_causal` does, and tabulate the share kept out per (lead, crossing y).

    PYTHONPATH=src python scripts/penalty_cover.py record --n 200 --seed 1000000 \\
        --out runs/cover_conceded.json
    PYTHONPATH=src python scripts/penalty_cover.py record --n 200 --seed 1000000 --saved \\
        --out runs/cover_saved.json
    PYTHONPATH=src python scripts/penalty_cover.py build runs/cover_conceded.json \\
        runs/cover_saved.json --out src/goalie/behavior/policies/data/penalty_cover_dynamic.json

`record`: per shot the standing keeper's episode (policy `stand`, states saved every cycle from
the kick); on the shots it concedes (`--saved`: keeps out) every motion of `--motions` is
started `sim.decision_latency_s` after each cycle from 0.09 s after the kick, 0.15-0.75 s
before the ball reaches the keeper's y axis (conceded: the dive towards the crossing only;
saved: both dives). Rows: speed, crossing y relative to the keeper, arrival after the kick, and
per branch (motion, start after the kick, lead, kept out). Tuning seeds only (1 000 000 on).
`build`: the table (lead grid of one cycle, y bins of 0.1 m), share (kept + 0.5) / (tried + 1),
cells with no branch take the nearest lead's share of their bin, bins with none 0; a dive's
bins away from the ball 0 (branched only where standing kept the ball out); shots whose ball
reached the keeper's axis only after coming back are left out."""

from __future__ import annotations

import argparse
import json
import math
from collections import defaultdict
from pathlib import Path
from typing import Any

from goalie.bench.hindsight import HindsightSearch, ReactionLimits, _arrival, _save
from goalie.bench.metrics import KEPT_OUT
from goalie.bench.runner import SettingsSpec
from goalie.bench.suites import make_suite
from goalie.modeling.prediction import time_to_travel
from goalie.sim.session import KeeperSession, load_world

LEADS = tuple(round(k / 30.0, 4) for k in range(5, 23))
"""Lead grid, s (one cycle apart, 0.167-0.733 s)."""
DIVE_EDGES = (-0.85, -0.1, 0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.85)
SYM_EDGES = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.85)
MAX_PATH_M = 2.0
"""A shot whose arrival x speed is longer than this reached the keeper's axis only after
coming back (the mark is 1.3 m from it): left out of the table."""


def record(a: argparse.Namespace) -> None:
    world = load_world(SettingsSpec().build(['agent.policy="stand"']))
    sess = KeeperSession(world)
    shots = make_suite(a.suite, world.field, a.n, a.seed, world.sim_params.ball_deceleration_m_s2)
    lim = ReactionLimits.from_params(sess.sim.params, sess.oracle.params)
    decel = world.sim_params.ball_deceleration_m_s2
    rows: list[dict[str, Any]] = []
    for i, shot in enumerate(shots):
        search = HindsightSearch(sess, shot)

        def grab(
            frame: Any, rec: Any, search: HindsightSearch = search, rest_s: float = shot.rest_s
        ) -> None:
            if frame.time_s >= rest_s - 1e-9:
                search.snapshots.append(_save(sess.sim, sess.agent.motion))

        base = sess.run(shot, render=False, on_cycle=grab)
        kx = base.keeper_track[-1][1] if base.keeper_track else shot.keeper_start.x
        ky = base.keeper_track[-1][2] if base.keeper_track else shot.keeper_start.y
        t_arr, cy = _arrival(base.ball_track, kx)
        if not any(x < kx for _, x, _ in base.ball_track):
            # kept out before the keeper's axis: where and when the untouched ball would pass
            vx, vy = shot.velocity
            speed = math.hypot(vx, vy)
            f = (kx - shot.origin.x) / vx if vx < 0 else math.inf
            t_arr = base.kick_time_s + time_to_travel(f * speed, speed, decel)
            cy = shot.origin.y + f * vy
        y = cy - ky
        row: dict[str, Any] = {
            "i": i,
            "speed": shot.speed_m_s,
            "cy": y,
            "t_arr": t_arr - base.kick_time_s,
            "stand": base.outcome,
            "res": [],
        }
        if ((base.outcome in KEPT_OUT) == a.saved) and math.isfinite(t_arr):
            for snap in search.snapshots:
                ts = snap.time_s + lim.decision_latency_s
                lead = t_arr - ts
                if ts - base.kick_time_s < 0.09 or not 0.15 <= lead <= 0.75:
                    continue
                for m in a.motions.split(","):
                    if not a.saved and m.startswith("dive") and (m == "dive_left") != (y > 0):
                        continue
                    out, _ = search.branch(snap, m, cy, lim.decision_latency_s)
                    row["res"].append((m, ts - base.kick_time_s, lead, out in KEPT_OUT))
        rows.append(row)
        print(
            i,
            f"v {shot.speed_m_s:.2f} y {y:+.3f} t {row['t_arr']:.3f} {base.outcome}",
            sum(k for *_, k in row["res"]),
            "of",
            len(row["res"]),
            flush=True,
        )
    Path(a.out).write_text(json.dumps({"suite": a.suite, "seed": a.seed, "rows": rows}))


def _bin(edges: tuple[float, ...], y: float) -> int | None:
    for j in range(len(edges) - 1):
        if edges[j] <= y < edges[j + 1]:
            return j
    return None


def build(a: argparse.Namespace) -> None:
    counts: dict[str, dict[tuple[int, int], list[int]]] = defaultdict(
        lambda: defaultdict(lambda: [0, 0])
    )
    seeds, seen = [], set()
    for f in a.files:
        d = json.loads(Path(f).read_text())
        seeds.append(d["seed"])
        for r in d["rows"]:
            if not r["t_arr"] * r["speed"] < MAX_PATH_M:
                continue  # the ball came back to the keeper's axis (a post, a rebound)
            if (d["seed"], r["i"]) not in seen:
                # standing: the share each |y| bin keeps out, at every lead (each shot once)
                seen.add((d["seed"], r["i"]))
                j = _bin(SYM_EDGES, abs(r["cy"]))
                if j is not None:
                    for i in range(len(LEADS)):
                        c = counts["stand"][(i, j)]
                        c[0] += int(r["stand"] in KEPT_OUT)
                        c[1] += 1
            for m, _, lead, kept in r["res"]:
                kind = "dive" if m.startswith("dive") else m
                y = r["cy"] if m != "dive_right" else -r["cy"]
                edges = DIVE_EDGES if kind == "dive" else SYM_EDGES
                j = _bin(edges, y if kind == "dive" else abs(y))
                i = min(range(len(LEADS)), key=lambda k: abs(LEADS[k] - lead))
                if j is None or abs(LEADS[i] - lead) > 1 / 60 + 1e-6:
                    continue
                c = counts[kind][(i, j)]
                c[0] += int(kept)
                c[1] += 1
    kinds: dict[str, Any] = {}
    for kind, cells in sorted(counts.items()):
        edges = DIVE_EDGES if kind == "dive" else SYM_EDGES
        p = [[0.0] * (len(edges) - 1) for _ in LEADS]
        tried = [[0] * (len(edges) - 1) for _ in LEADS]
        for j in range(len(edges) - 1):
            if kind == "dive" and edges[j + 1] <= -0.1 + 1e-9:
                continue  # away from the ball: branched only where standing kept it out
            have = [i for i in range(len(LEADS)) if cells.get((i, j), [0, 0])[1] > 0]
            for i in range(len(LEADS)):
                if not have:
                    continue
                src = min(have, key=lambda k: abs(k - i))
                k, n = cells[(src, j)]
                p[i][j] = round((k + 0.5) / (n + 1), 4)
                tried[i][j] = cells.get((i, j), [0, 0])[1]
        kinds[kind] = {
            "lead_s": list(LEADS),
            "edges_m": list(edges),
            "p": p,
            "tried": tried,
            "symmetric": kind != "dive",
        }
    out = {
        "what": "share of penalty shots kept out per (lead before the ball's arrival at the "
        "keeper's y axis, crossing y: |y| or, for a dive, towards its side); "
        f"scripts/penalty_cover.py, suite penalty, tuning seeds {sorted(set(seeds))}, "
        f"{len(seen)} shots",
        "kinds": kinds,
    }
    Path(a.out).write_text(json.dumps(out, indent=1) + "\n")


def main() -> None:
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record")
    r.add_argument("--suite", default="penalty")
    r.add_argument("--n", type=int, default=200)
    r.add_argument("--seed", type=int, default=1000000)
    r.add_argument("--motions", default="plant,dive_left,dive_right,squat")
    r.add_argument("--saved", action="store_true", help="branch the shots standing keeps out")
    r.add_argument("--out", required=True)
    b = sub.add_parser("build")
    b.add_argument("files", nargs="+")
    b.add_argument("--out", required=True)
    a = ap.parse_args()
    if a.cmd == "record":
        if a.seed < 1_000_000:
            ap.error("record on tuning seeds (1000000 and on), not report seeds")
        record(a)
    else:
        build(a)


if __name__ == "__main__":
    main()
