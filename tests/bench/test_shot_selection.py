"""The diagnostic scripts' shot selection: the shots asked for, by index, from the seeded suite."""

from __future__ import annotations

import argparse

from goalie.bench.shot_selection import add_shot_arguments, open_shots
from goalie.bench.suites import make_suite


def test_the_shots_asked_for_in_that_order():
    ap = argparse.ArgumentParser()
    add_shot_arguments(ap, "oracle")
    a = ap.parse_args(["--body", "kinematic", "--shots", "3,0", "--n", "5", "--seed", "7"])
    assert a.policy == "oracle"
    session, picked = open_shots(a)
    try:
        field = session.world.field
        suite = make_suite("standard", field, 5, 7, session.world.sim_params.ball_deceleration_m_s2)
        assert [i for i, _ in picked] == [3, 0]
        assert [s for _, s in picked] == [suite[3], suite[0]]
        assert session.world.sim_params.body == "kinematic"
    finally:
        session.close()
