"""Shots per second of the `hindsight` bound in one process (wall and CPU), beside the host's
floor (`host_ref_ms`, as `goalie bench perf` measures it) and the standing keeper's episode:

    python scripts/hindsight_speed.py [--suite standard] [--n 30]
"""

from __future__ import annotations

import argparse
import json
import time

from goalie.bench.hindsight import HindsightStats, run_hindsight
from goalie.bench.perf.shots import host_reference_ms
from goalie.bench.runner import EpisodeTask, SettingsSpec, _session
from goalie.bench.suites import make_suite
from goalie.sim.session import load_world


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--suite", default="standard")
    ap.add_argument("--n", type=int, default=30)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    ref0 = host_reference_ms(1)
    w = load_world(SettingsSpec().build())
    shots = make_suite(a.suite, w.field, a.n, a.seed, w.sim_params.ball_deceleration_m_s2)
    s = _session(EpisodeTask(SettingsSpec(), "hindsight", "features", shots[0], 0))
    s.run(shots[0], render=False)  # warm-up: compiled kernels, caches
    st = HindsightStats()
    t0, c0 = time.perf_counter(), time.process_time()
    for sh in shots:
        run_hindsight(s, sh, st)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    c1 = time.process_time()
    for sh in shots:
        s.run(sh, render=False)
    stand_cpu = (time.process_time() - c1) / len(shots)
    out = {
        "suite": a.suite,
        "shots": len(shots),
        "shots_per_s_wall": len(shots) / wall,
        "shots_per_s_cpu": len(shots) / cpu,
        "stand_episode_cpu_s": stand_cpu,
        "searched_shots": st.searched_shots,
        "branches": st.branches,
        "branch_simulated_s": st.simulated_s,
        "host_ref_ms": [ref0, host_reference_ms(1)],
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
