"""The command line of the per-episode diagnostic scripts (`scripts/decision_trace.py`,
`scripts/block_diagnosis.py`): a body, a policy, some shots of a seeded suite by index, and the
session that plays them."""

from __future__ import annotations

import argparse

from goalie.bench.suites import make_suite
from goalie.config import Settings
from goalie.sim.session import KeeperSession, load_world
from goalie.sim.shots import ShotSpec


def add_shot_arguments(ap: argparse.ArgumentParser, default_policy: str) -> None:
    ap.add_argument("--body", choices=("kinematic", "dynamic"), required=True)
    ap.add_argument("--policy", default=default_policy)
    ap.add_argument("--suite", default="standard")
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--shots", required=True, help="comma-separated shot indices")
    ap.add_argument("--set", action="append", default=[])


def open_shots(a: argparse.Namespace) -> tuple[KeeperSession, list[tuple[int, ShotSpec]]]:
    """The session for `--body` and `--policy` (and `--set`), and the `--shots` of the suite
    with their indices. The caller closes the session."""
    s = Settings()
    for o in (f'sim.body="{a.body}"', f'agent.policy="{a.policy}"', *a.set):
        s.add_override(o)
    world = load_world(s)
    shots = make_suite(a.suite, world.field, a.n, a.seed, world.sim_params.ball_deceleration_m_s2)
    picked = [(i, shots[i]) for i in (int(x) for x in a.shots.split(","))]
    return KeeperSession(world), picked
