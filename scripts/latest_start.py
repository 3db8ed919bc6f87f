"""For the shots `ours` lost and `hindsight` saved (scripts/hindsight_gap.py's gap.json): at
which start times after the kick each block motion still keeps the ball out, re-simulated from
the standing keeper's saved states as `hindsight` does (bench/hindsight.py). It answers whether
a keeper that commits at its first estimate (about 0.1 s after the kick) could have saved the
shot with the right motion, or only with information from before.

    PYTHONPATH=src python scripts/latest_start.py --gap runs/gap/hard_before/gap.json

Evaluation only (reads the simulator's truth)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from goalie.bench.hindsight import HindsightSearch, _arrival, _save
from goalie.bench.metrics import KEPT_OUT
from goalie.bench.runner import SettingsSpec
from goalie.bench.suites import make_suite
from goalie.sim.session import KeeperSession, load_world

MOTIONS = ("squat", "plant", "dive_left", "dive_right")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--gap", required=True)
    ap.add_argument("--max-after-kick", type=float, default=0.3)
    a = ap.parse_args()
    gap = json.loads(Path(a.gap).read_text())
    world = load_world(SettingsSpec().build())
    shots = make_suite(
        gap["suite"], world.field, gap["n"], gap["seed"], world.sim_params.ball_deceleration_m_s2
    )
    session = KeeperSession(load_world(SettingsSpec().build(['agent.policy="stand"'])))
    rows = []
    for ep in gap["episodes"]:
        shot = shots[ep["index"]]
        search = HindsightSearch(session, shot)
        kick = shot.rest_s

        def grab(
            frame: object, rec: object, search: HindsightSearch = search, kick: float = kick
        ) -> None:
            t = session.sim.time
            if kick - 1e-9 <= t <= kick + a.max_after_kick + 1e-9:
                search.snapshots.append(_save(session.sim, session.agent.motion))

        base = session.run(shot, render=False, on_cycle=grab)
        kx = base.keeper_track[-1][1] if base.keeper_track else shot.keeper_start.x
        _, cross_y = _arrival(base.ball_track, kx)
        saving: dict[str, list[float]] = {}
        for m in MOTIONS:
            if (m == "dive_left" and cross_y < -0.1) or (m == "dive_right" and cross_y > 0.1):
                continue
            ok = []
            for snap in search.snapshots:
                outcome, _ = search.branch(snap, m, cross_y)
                if outcome in KEPT_OUT:
                    ok.append(round(snap.time_s - kick, 3))
            saving[m] = ok
        latest = {m: (max(v) if v else None) for m, v in saving.items()}
        row = {
            **{k: ep[k] for k in ("index", "true_y_m", "arrival_s", "hindsight", "ours")},
            "first_estimate_s": ep["first_estimate_s"],
            "saving_starts": saving,
            "latest": latest,
        }
        rows.append(row)
        print(json.dumps(row))
    session.close()
    out = Path(a.gap).with_name("latest_start.json")
    out.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
