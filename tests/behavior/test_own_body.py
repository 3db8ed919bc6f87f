"""The `<peer>@own-body` profiles: the same rules, our motions played at the team's timing."""

from __future__ import annotations

import pytest

from goalie.behavior.policies import OWN_BODY_NAMES, make_policy
from goalie.behavior.policies.own_body import (
    OWN_BODY_TIMES_S,
    scale_reach,
    time_scales,
    time_to_full_reach,
)
from goalie.motion.reach import load_motion_reaches


def test_scaled_reach_reaches_full_at_the_published_time(kinematic_settings):
    reaches = load_motion_reaches(kinematic_settings)
    for team, times in OWN_BODY_TIMES_S.items():
        k = time_scales(team, reaches)
        assert set(k) == set(times)
        for m in reaches:
            if m.name in k:
                s = scale_reach(m, k[m.name])
                assert time_to_full_reach(s) == pytest.approx(times[m.name], rel=1e-9)
                assert max(s.lateral_reach_m) == max(m.lateral_reach_m)  # our body's reach


def test_own_body_profiles_need_the_kinematic_body(settings, field):
    assert settings.keeper_body() == "dynamic"
    with pytest.raises(ValueError, match=r"hulks@own-body.*kinematic"):
        make_policy("hulks@own-body", settings, field)


def test_own_body_profiles_keep_the_rules_and_change_the_body(kinematic_settings, field):
    settings = kinematic_settings
    import numpy as np

    from goalie.agent import Agent
    from goalie.geometry.frames import Pose2D
    from goalie.sim.oracle import OracleParams, OraclePerception

    oracle = OraclePerception(
        settings.load(OracleParams, OraclePerception.NAME), field, np.random.default_rng(0)
    )
    from goalie.geometry.kinematics import NaoDimensions

    robot = settings.load(NaoDimensions, "robot")
    for name in OWN_BODY_NAMES:
        pol = make_policy(name, settings, field)
        assert pol.name == name
        assert type(pol) is type(make_policy(name.split("@")[0], settings, field))
        agent = Agent(settings, field, robot, oracle, Pose2D(-4.25, 0, 0), policy=pol)
        team = name.split("@")[0]
        for n, want in OWN_BODY_TIMES_S[team].items():
            r = next(r for r in agent.reaches if r.name == n)
            assert time_to_full_reach(r) == pytest.approx(want)
        base = Agent(settings, field, robot, oracle, Pose2D(-4.25, 0, 0))
        for n in OWN_BODY_TIMES_S[team]:
            k = time_scales(team, base.reaches)[n]
            assert agent.motion.motions[n].duration_s == pytest.approx(
                k * base.motion.motions[n].duration_s
            )
