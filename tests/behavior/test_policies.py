"""Each policy's decision on constructed cases: one table per policy, from FACTS §5 (peer
teams), the thesis §5.2.1.4, and the definitions of `ours`, `stand` and `oracle`."""

from __future__ import annotations

import dataclasses
import math

import pytest
from hypothesis import given
from hypothesis import settings as hsettings
from hypothesis import strategies as st

from goalie.behavior.policies import POLICY_NAMES, make_policy, truth_channel
from goalie.geometry.frames import Pose2D, RobotXY
from goalie.representations.motion import MotionStatus
from goalie.representations.perception import BallPercept, Percepts, diag_cov
from tests.behavior.policy_cases import KEEPER, make_inputs, truth_for


def test_make_policy_builds_every_policy(settings, field):
    for name in POLICY_NAMES:
        p = make_policy(name, settings, field)
        assert p.name == name
        p.reset()


def test_make_policy_unknown_name(settings, field):
    with pytest.raises(ValueError, match="known: ours"):
        make_policy("nobody", settings, field)


# --- B-Human (FACTS §5) ----------------------------------------------------------------------
# (x, y, vx, vy, extra, expected action); times follow the 0.30 m/s^2 friction model.
BHUMAN = [
    ((2.0, 0.0, -1.5, 0.0), {}, "none"),  # |y| <= 60 mm: stand (t 1.58 s)
    ((1.5, 0.3, -1.5, 0.0), {}, "sidestep"),  # t 1.13 s: walk radius 0.44 m
    ((1.0, 0.55, -1.8, 0.0), {}, "dive_left"),  # t 0.58 s, walk radius 0.31 m: jump
    ((1.0, -0.55, -1.8, 0.0), {}, "dive_right"),
    ((0.7, 0.55, -1.8, 0.0), {}, "sidestep"),  # t 0.40 s < 0.5 s: walk instead of jump
    ((1.0, 0.9, -1.8, 0.0), {}, "none"),  # beyond jump radius + ball radius
    ((1.0, 0.3, 1.0, 0.0), {}, "none"),  # rolling away
    ((3.5, 0.3, -2.5, 0.0), {}, "none"),  # farther than 3 m
    ((1.5, 0.3, -1.5, 0.0), {"seen_s": 9.7}, "none"),  # not seen within 100 ms
    ((2.9, 0.3, -0.9, 0.0), {}, "none"),  # stops before the keeper's axis
    ((1.5, 0.3, -1.5, 0.0), {"in_penalty_area": False}, "none"),
    ((0.2, 0.3, -1.5, 0.0), {}, "none"),  # crosses in 0.14 s < 0.3 s
]


@pytest.mark.parametrize(("ball", "extra", "expected"), BHUMAN)
def test_bhuman_table(settings, field, ball, extra, expected):
    pol = make_policy("bhuman", settings, field)
    first = pol.decide(make_inputs(settings, field, *ball, time_s=10.0, **extra))
    if expected != "none":
        assert first.action == "none" and "prepar" in first.reason  # 100 ms prepare
    extra2 = dict(extra)
    if "seen_s" in extra2:
        extra2["seen_s"] += 0.1
    d = pol.decide(make_inputs(settings, field, *ball, time_s=10.1, **extra2))
    assert d.action == expected, d.reason
    if expected == "sidestep":
        assert d.target_y_m == pytest.approx(ball[1], abs=1e-6)


def test_bhuman_genuflect_when_enabled_first(settings, field):
    from goalie.config import Settings

    s = Settings()
    s.add_override("policy_bhuman.genuflect_enabled=true")
    s.add_override("policy_bhuman.genuflect_before_walk=true")
    pol = make_policy("bhuman", s, field)
    pol.decide(make_inputs(s, field, 1.5, 0.15, -1.5, 0.0, time_s=10.0))
    assert pol.decide(make_inputs(s, field, 1.5, 0.15, -1.5, 0.0, time_s=10.1)).action == "squat"


# --- HULKs (FACTS §5) ------------------------------------------------------------------------
HULKS = [
    ((1.0, 0.1, -1.0, 0.0), "plant", 0.1),  # |y_int| <= 0.25: wide stance
    ((1.0, 0.4, -1.0, 0.0), "dive_left", 0.4),  # 0.25 < |y_int| <= 0.5: jump
    ((1.0, -0.4, -1.0, 0.0), "dive_right", -0.4),
    ((1.0, 0.0, -1.0, 0.3), "dive_left", 0.3),  # y_int = y - x vy / vx = 0.3
    ((2.0, 0.3, -1.0, 0.0), "walk_intercept", 0.3),  # 2 m away: walk to intercept
    ((1.0, 0.1, -0.5, 0.0), "walk_intercept", 0.1),  # approaching 0.5 < 0.6 m/s
    ((1.0, 0.8, -1.0, 0.0), "none", None),  # y_int beyond jump and intercept reach
    ((1.0, 0.1, 1.0, 0.0), "none", None),  # moving away
    ((2.0, 0.3, -0.3, 0.0), "none", None),  # slower than 0.4 m/s
    ((3.5, 0.1, -1.5, 0.0), "none", None),  # farther than 3 m
]


@pytest.mark.parametrize(("ball", "expected", "target"), HULKS)
def test_hulks_table(settings, field, ball, expected, target):
    d = make_policy("hulks", settings, field).decide(make_inputs(settings, field, *ball))
    assert d.action == expected, d.reason
    if target is not None:
        assert d.target_y_m == pytest.approx(target, abs=1e-6)


# --- Nao Devils (FACTS §5) -------------------------------------------------------------------
NAODEVILS = [
    ((1.5, 0.1, -1.0, 0.0), {}, "plant"),  # |y| <= 300 mm: block
    ((1.5, 0.5, -1.0, 0.0), {}, "dive_left"),  # beyond: dive
    ((1.5, -0.5, -1.0, 0.0), {}, "dive_right"),
    ((1.5, 0.25, -1.0, 0.0), {}, "plant"),
    ((1.5, 0.25, -1.0, 0.0), {"shootout": True}, "dive_left"),  # 180 mm in a shoot-out
    ((1.5, 1.0, -1.0, 0.0), {}, "none"),  # closest approach 1.0 >= 0.8 m
    ((1.5, 0.0, -1.0, -0.6), {}, "none"),  # goal-line crossing outside posts + 100 mm
    ((1.5, 0.1, -0.05, 0.0), {}, "none"),  # slower than 100 mm/s
    ((1.5, 0.1, -1.0, 0.0), {"pose": Pose2D(-3.5, 0.0, 0.0)}, "none"),  # out of goal area
    ((1.5, 0.1, -1.0, 0.0), {"seen_s": 6.0}, "none"),  # not seen within 3 s
]


@pytest.mark.parametrize(("ball", "extra", "expected"), NAODEVILS)
def test_naodevils_table(settings, field, ball, extra, expected):
    d = make_policy("naodevils", settings, field).decide(
        make_inputs(settings, field, *ball, **extra)
    )
    assert d.action == expected, d.reason


def test_naodevils_lockout_between_block_motions_not_proposals(settings, field):
    """FACTS §5: the interval runs between block *motions*; proposing does not start it."""
    pol = make_policy("naodevils", settings, field)
    case = (1.5, 0.1, -1.0, 0.0)
    # proposals every cycle (no motion started): never locked out
    for k in range(5):
        d = pol.decide(make_inputs(settings, field, *case, time_s=10.0 + k / 30))
        assert d.action == "plant"
    # the block motion starts at 10.2 s and runs: locked out until 17.2 s (7 s, the config)
    running = MotionStatus("plant", 0.3, False, False)
    i = dataclasses.replace(make_inputs(settings, field, *case, time_s=10.5), motion=running)
    assert pol.decide(i).action == "none"
    assert pol.decide(make_inputs(settings, field, *case, time_s=17.1)).action == "none"
    assert pol.decide(make_inputs(settings, field, *case, time_s=17.3)).action == "plant"


def test_naodevils_dive_needs_heading(settings, field):
    pol = make_policy("naodevils", settings, field)
    turned = Pose2D(-4.25, 0.0, math.radians(40))
    d = pol.decide(make_inputs(settings, field, 1.5, 0.5, -1.0, 0.0, pose=turned))
    assert d.action == "none" and "heading" in d.reason


# --- rUNSWift (FACTS §5) ---------------------------------------------------------------------
_APPROACH_X = 0.2 * (1.0 - 0.15 / math.hypot(0.2, 0.1))  # stops 0.15 m behind the ball
RUNSWIFT = [
    ((0.2, 0.1), KEEPER, "plant", None, None),  # centre dive: ball within 300 mm
    # no centre dive (heading 45 deg; 0.6 m off the line): the ball is near, approach it
    ((0.2, 0.1), Pose2D(-4.25, 0.0, math.radians(45)), "walk_intercept", 0.1, _APPROACH_X),
    ((0.2, 0.1), Pose2D(-3.9, 0.0, 0.0), "walk_intercept", 0.1, _APPROACH_X),
    ((1.0, 0.5), KEEPER, "walk_intercept", 0.5, 1.0 - 0.15 / math.hypot(1.0, 0.5)),  # approach
    # track y 300 mm inside the posts, 300 mm off the goal line (keeper at 250 mm: 50 mm ahead)
    ((3.0, 2.0), KEEPER, "walk_intercept", 0.45, 0.05),
    ((3.0, -0.2), KEEPER, "walk_intercept", -0.2, 0.05),
]


@pytest.mark.parametrize(("ball", "pose", "expected", "target", "target_x"), RUNSWIFT)
def test_runswift_table(settings, field, ball, pose, expected, target, target_x):
    d = make_policy("runswift", settings, field).decide(
        make_inputs(settings, field, *ball, 0.0, 0.0, pose=pose)
    )
    assert d.action == expected, d.reason
    if target is not None:
        assert d.target_y_m == pytest.approx(target, abs=1e-6)
    if target_x is not None:
        assert d.target_x_m == pytest.approx(target_x, abs=1e-6)


def test_runswift_approach_hysteresis_and_one_dive(settings, field):
    pol = make_policy("runswift", settings, field)
    d = pol.decide(make_inputs(settings, field, 1.4, 0.0, 0.0, 0.0))
    assert "approach" in d.reason
    d = pol.decide(make_inputs(settings, field, 1.8, 0.0, 0.0, 0.0))  # 1.5-2 m: still going
    assert "approach" in d.reason
    d = pol.decide(make_inputs(settings, field, 2.1, 0.0, 0.0, 0.0))  # beyond 2 m: back
    assert "track" in d.reason
    # one dive until the ball is cleared
    diving = MotionStatus("plant", 0.2, False, True)
    i = dataclasses.replace(make_inputs(settings, field, 0.2, 0.1, 0.0, 0.0), motion=diving)
    pol.decide(i)
    assert pol.decide(make_inputs(settings, field, 0.2, 0.1, 0.0, 0.0)).action != "plant"
    pol.decide(make_inputs(settings, field, 2.5, 0.0, 0.0, 0.0))  # cleared
    assert pol.decide(make_inputs(settings, field, 0.2, 0.1, 0.0, 0.0)).action == "plant"


def test_hulks_penalty_keeper(settings, field):
    pol = make_policy("hulks", settings, field)
    still = make_inputs(settings, field, 3.0, 0.0, 0.0, 0.0, shootout=True)
    assert pol.decide(still).action == "none"
    # rolling at 1 m/s and already 0.1 m to the keeper's left of its spot: jump left
    d = pol.decide(make_inputs(settings, field, 2.5, 0.1, -1.0, 0.0, shootout=True))
    assert d.action == "dive_left"
    pol.reset()
    pol.decide(still)
    d = pol.decide(make_inputs(settings, field, 2.5, 0.02, -1.0, 0.0, shootout=True))
    assert d.action == "plant"  # within 0.04 m of the spot: centre jump


def test_bhuman_penalty_keeper_and_post(settings, field):
    pol = make_policy("bhuman", settings, field)
    d = pol.decide(make_inputs(settings, field, 3.0, 0.3, -2.0, 0.0, shootout=True))
    assert d.action == "dive_left"  # no prepare, time 1.6 s in 0.01-10.5 s
    near = Pose2D(-4.3, -0.7, 0.0)  # 0.22 m from the right post
    pol.reset()
    pol.decide(make_inputs(settings, field, 1.0, 0.55, -1.8, 0.0, time_s=10.0, pose=near))
    d = pol.decide(make_inputs(settings, field, 1.0, 0.55, -1.8, 0.0, time_s=10.1, pose=near))
    assert d.action == "none" and "post" in d.reason


# --- stand -----------------------------------------------------------------------------------
@pytest.mark.parametrize("ball", [(1.0, 0.45, -1.8, 0.0), (0.3, 0.0, -2.0, 0.0), (2.0, 0, 0, 0)])
def test_stand_never_moves(settings, field, ball):
    assert (
        make_policy("stand", settings, field).decide(make_inputs(settings, field, *ball)).action
        == "none"
    )


# --- oracle ----------------------------------------------------------------------------------
# Truth in the field frame (keeper at (-4.25, 0) facing the field).
ORACLE = [
    ((-3.0, 0.5, -1.5, 0.0), {}, "none"),  # 0.92 s away: a dive would still reach, so wait
    ((-3.6, 0.5, -1.5, 0.0), {}, "dive_left"),  # 0.45 s: the last moment, only a dive reaches
    ((-3.6, -0.5, -1.5, 0.0), {}, "dive_right"),
    ((-3.0, 0.3, -1.5, 0.0), {}, "none"),  # a sure block later beats walking now: wait
    ((-3.8, 0.15, -1.5, 0.0), {}, "squat"),  # 0.3 s: the cheapest sure block
    ((-3.0, 0.02, -1.5, 0.0), {}, "none"),  # standing covers it
    ((-3.0, 1.2, -1.5, 0.0), {}, "none"),  # wide: no goal
    ((-2.0, 0.3, -0.5, 0.0), {}, "none"),  # stops before the line: no goal
    ((-4.0, 0.7, -1.5, 0.0), {}, "none"),  # 0.17 s: nothing saves
    ((-3.6, 0.5, -1.5, 0.0), {"in_penalty_area": False}, "none"),  # may not dive there
]


@pytest.mark.parametrize(("truth", "extra", "expected"), ORACLE)
def test_oracle_table(settings, field, truth, extra, expected):
    inputs = make_inputs(settings, field, 1.0, 0.0, 0.0, 0.0, **extra)
    oracle = make_policy("oracle", settings, field)
    chan = truth_channel(oracle)
    assert chan is not None
    chan.put(truth_for(*truth))
    d = oracle.decide(inputs)
    assert d.action == expected, d.reason


def test_oracle_commits_earlier_on_a_slow_robot(settings, field):
    """0.92 s from the line the oracle waits; told that its requests act 0.47 s late, the
    dive must start now (0.45 s left, the last moment of the table above)."""
    oracle = make_policy("oracle", settings, field)
    chan = truth_channel(oracle)
    assert chan is not None
    chan.put(truth_for(-3.0, 0.5, -1.5, 0.0))
    inputs = make_inputs(settings, field, 1.0, 0.0, 0.0, 0.0)
    assert oracle.decide(inputs).action == "none"
    late = dataclasses.replace(inputs, decision_latency_s=0.47)
    assert oracle.decide(late).action == "dive_left"
    # too late for anything: the ball crosses before a motion could start
    chan.put(truth_for(-3.6, 0.5, -1.5, 0.0))
    assert oracle.decide(dataclasses.replace(inputs, decision_latency_s=0.45)).action == "none"


def test_oracle_without_truth_does_nothing(settings, field):
    d = make_policy("oracle", settings, field).decide(
        make_inputs(settings, field, 0.7, 0.45, -1.8, 0.0)
    )
    assert d.action == "none"


# --- ours -----------------------------------------------------------------------------------
OURS = [
    ((0.7, 0.45, -1.8, 0.0), {}, "dive_left"),  # 0.40 s: the last moment for the dive
    ((0.7, -0.45, -1.8, 0.0), {}, "dive_right"),
    ((1.0, 0.45, -1.8, 0.0), {}, "none"),  # 0.58 s: the dive is still in time later: wait
    ((1.0, 0.0, -1.5, 0.0), {}, "none"),  # straight at the keeper: standing covers
    ((1.0, 1.5, -1.5, 0.0), {}, "none"),  # wide of the post: no goal threatens, no dive
    ((0.7, 0.45, -1.8, 0.0), {"in_penalty_area": False}, "none"),  # no dive outside the area
    ((0.7, 0.45, -1.8, 0.0), {"valid": False}, "none"),  # no ball
    ((0.35, 0.13, -1.8, 0.0), {}, "squat"),  # 0.20 s, 130 mm: the squat, no fall
]


REFERENCE = {
    "ground_cost_per_s": 0.05,
    "defer_margin": 0.01,
    "min_time_std_s": 0.02,
    "early_inflation": 1.0,
    "early_s": 0.1,
    "info_shrink": 0.6,
    "start_latency_s": 0.02,
    "min_gain": 0.05,
    "deadline_max_time_std_s": math.inf,
    "penalty_deadline_max_time_std_s": math.inf,
    "deadline_min_value": 0.0,
    "time_nodes": 3.0,
    "penalty_on_target_odds": 1.0,
}
"""The mechanism tests' parameters (the shipped ones are tuned and may move)."""


def _ours(settings, field, **over):
    from goalie.behavior.policies.ours import OursPolicy

    pol = make_policy("ours", settings, field)
    return OursPolicy(dataclasses.replace(pol.params, **{**REFERENCE, **over}), field)


@pytest.mark.parametrize(("ball", "extra", "expected"), OURS)
def test_ours_table(settings, field, ball, extra, expected):
    d = _ours(settings, field).decide(make_inputs(settings, field, *ball, **extra))
    assert d.action == expected, d.reason


def test_ours_plants_when_cheaper_than_a_dive(settings, field):
    from goalie.behavior.policies.default_reaches import default_reaches

    blocking = tuple(m for m in default_reaches() if m.name not in ("sidestep", "walk"))
    d = _ours(settings, field).decide(
        make_inputs(settings, field, 0.6, 0.25, -1.8, 0.0, motions=blocking)
    )
    assert d.action == "plant", d.reason


def test_ours_walks_to_a_slow_far_ball(settings, field):
    d = make_policy("ours", settings, field).decide(
        make_inputs(settings, field, 2.5, 0.4, -1.6, 0.0)
    )
    assert d.action in ("sidestep", "walk_intercept"), d.reason
    assert d.target_y_m == pytest.approx(0.4, abs=0.02)


def test_ours_uncertainty_matters(settings, field):
    # The same mean crossing, very uncertain: no motion covers it well enough to fall for it.
    d = make_policy("ours", settings, field).decide(
        make_inputs(settings, field, 0.7, 0.45, -1.8, 0.0, sigma_m=0.6)
    )
    assert d.action not in ("dive_left", "dive_right", "plant"), d.reason


def test_ours_keeps_its_candidates_for_traces(settings, field):
    """Each decision leaves the value of every allowed motion now (and, when it weighed waiting,
    the best value after waiting) in `candidates`: what scripts/decision_trace.py records."""
    pol = _ours(settings, field)
    d = pol.decide(make_inputs(settings, field, 0.6, 0.25, -1.8, 0.0))
    assert d.action == "sidestep", d.reason
    c = pol.candidates
    assert {"stand", "squat", "plant", "dive_left", "dive_right", "sidestep", "walk"} == set(c)
    assert c["sidestep"] == max(c.values())
    assert c["dive_left"] > c["dive_right"]  # the ball passes on the left
    assert f"v {c['sidestep']:.2f}" in d.reason
    # a ball that misses: nothing weighed, nothing left over from before
    pol.decide(make_inputs(settings, field, 2.0, 2.5, -1.5, 1.5))
    assert pol.candidates == {}


# --- thesis (§5.2.1.4) -----------------------------------------------------------------------
def _feed(pol, settings, field, y_end, speed=1.5, frames=3, start=(2.0, 0.0), motions=None):
    """Percepts of a ball rolling from `start` (robot frame) towards (0, y_end), noise-free."""
    x0, y0 = start
    dx, dy = -x0, y_end - y0
    n = math.hypot(dx, dy)
    d = None
    for k in range(frames):
        t = 10.0 + k / 30.0
        s = speed * (k / 30.0)
        p = RobotXY(x0 + dx / n * s, y0 + dy / n * s)
        perc = Percepts(t, (BallPercept(p, diag_cov(0.01, 0.01), 0.9),))
        d = pol.decide(
            make_inputs(
                settings, field, 1.0, 0.0, 0.0, 0.0, time_s=t, percepts=perc, motions=motions
            )
        )
    return d


THESIS = [
    (0.1, 1.5, "squat"),  # short range
    (0.3, 1.5, "plant"),  # medium range
    (0.5, 1.5, "dive_left"),  # long range
    (-0.5, 1.5, "dive_right"),
    (0.7, 1.5, "dive_left"),  # beyond every reach, inside the posts: the dive towards it
    (1.5, 1.5, "none"),  # passes outside the posts: does not "collide with goal" (§5.2.1.4)
    (-1.0, 1.5, "none"),
    (0.3, 0.5, "none"),  # stops after 0.42 m: does not reach
]


def test_thesis_judges_reach_over_the_whole_curve(settings, field):
    """A squat whose last sample is standing again still covers what it covered mid-way."""
    from goalie.behavior.policies.default_reaches import default_reaches
    from goalie.representations.motion import MotionReach

    squat = MotionReach("squat", "both", (0.0, 0.35, 1.0), (0.06, 0.2, 0.06), 0.0, 1.2, 0.0, False)
    motions = tuple(squat if m.name == "squat" else m for m in default_reaches())
    pol = make_policy("thesis", settings, field)
    assert _feed(pol, settings, field, 0.18, motions=motions).action == "squat"


@pytest.mark.parametrize(("y_end", "speed", "expected"), THESIS)
def test_thesis_table(settings, field, y_end, speed, expected):
    pol = make_policy("thesis", settings, field)
    d = _feed(pol, settings, field, y_end, speed)
    assert d.action == expected, d.reason


def test_thesis_ignores_ball_moving_away(settings, field):
    pol = make_policy("thesis", settings, field)
    d = None
    for k in range(3):
        t = 10.0 + k / 30.0
        perc = Percepts(t, (BallPercept(RobotXY(1.0 + 0.05 * k, 0.0), diag_cov(0.01, 0.01), 0.9),))
        d = pol.decide(make_inputs(settings, field, 1.0, 0.0, 0.0, 0.0, time_s=t, percepts=perc))
    assert d is not None and d.action == "none"


def test_thesis_drops_nan_percepts(settings, field):
    pol = make_policy("thesis", settings, field)
    _feed(pol, settings, field, 0.5, 1.5)
    bad = Percepts(10.2, (BallPercept(RobotXY(math.nan, 0.0), diag_cov(0.01, 0.01), 0.9),))
    d = pol.decide(make_inputs(settings, field, 1.0, 0.0, 0.0, 0.0, time_s=10.2, percepts=bad))
    assert pol.rejected == 1
    assert d.action == "dive_left"


def test_policies_are_deterministic(settings, field):
    for name in POLICY_NAMES:
        a = make_policy(name, settings, field)
        b = make_policy(name, settings, field)
        for case in [(0.7, 0.45, -1.8, 0.0), (1.5, 0.1, -1.0, 0.0), (0.2, 0.1, 0.0, 0.0)]:
            tr = truth_for(-4.25 + case[0], case[1], case[2], case[3])
            for pol in (a, b):
                chan = truth_channel(pol)
                if chan is not None:
                    chan.put(tr)
            i = make_inputs(settings, field, *case)
            assert a.decide(i) == b.decide(i)


_any = st.floats(allow_nan=True, allow_infinity=True, width=64)


@hsettings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(_any, _any, _any, _any, _any), min_size=1, max_size=12))
def test_policies_never_raise_on_odd_input(settings, field, rows):
    """Percepts and ball models with NaN, inf or huge numbers: a decision, never an exception."""
    pols = [make_policy(n, settings, field) for n in POLICY_NAMES]
    t = 10.0
    for px, py, x, vx, vy in rows:
        t += 1 / 30
        perc = Percepts(t, (BallPercept(RobotXY(px, py), diag_cov(0.02, 0.02), 0.9),))
        vals = [v if math.isfinite(v) else 0.0 for v in (x, vx, vy)]
        i = make_inputs(settings, field, *vals, 0.0, time_s=t, percepts=perc)
        for p in pols:
            chan = truth_channel(p)
            if chan is not None:
                chan.put(truth_for(vals[0], vals[1], vals[2], 0.0))
            d = p.decide(i)
            assert d.action in {
                "none",
                "dive_left",
                "dive_right",
                "plant",
                "squat",
                "sidestep",
                "walk_intercept",
            }


def test_naodevils_lockout_from_the_keepers_save_start(settings, field):
    """The keeper does not ask the policy while it dives; its save start still locks out."""
    pol = make_policy("naodevils", settings, field)
    case = (1.5, 0.1, -1.0, 0.0)
    i = dataclasses.replace(make_inputs(settings, field, *case, time_s=14.0), last_save_s=10.0)
    assert pol.decide(i).action == "none" and "interval" in pol.decide(i).reason
    i = dataclasses.replace(make_inputs(settings, field, *case, time_s=17.1), last_save_s=10.0)
    assert pol.decide(i).action == "plant"


def _rest_then_roll(settings, field, x0, y0, pol):
    """A resting ball at robot (x0, y0), then rolling from there; the policy's two decisions."""
    rest = make_inputs(settings, field, x0, y0, 0.0, 0.0, time_s=10.0)
    rest = dataclasses.replace(rest, ball=dataclasses.replace(rest.ball, resting=True))
    d0 = pol.decide(rest)
    roll = make_inputs(settings, field, x0 - 0.07, y0 + 0.02, -2.0, 0.5, time_s=10.0 + 1 / 30)
    return d0, pol.decide(roll)


def test_ours_recognises_a_penalty_kick(settings, field):
    mark = field.penalty_mark(own=True)
    pol = make_policy("ours", settings, field)
    d0, _ = _rest_then_roll(settings, field, mark.x - KEEPER.x, mark.y - KEEPER.y, pol)
    assert d0.action == "none"
    assert pol.penalty_kick
    pol.reset()
    assert not pol.penalty_kick
    _rest_then_roll(settings, field, 2.5, 1.5, pol)  # a shot from elsewhere
    assert not pol.penalty_kick


def test_ours_is_deterministic(settings, field):
    cases = [
        make_inputs(settings, field, 1.0 - 0.06 * k, 0.3, -1.8, 0.0, time_s=10 + k / 30)
        for k in range(12)
    ]
    a, b = make_policy("ours", settings, field), make_policy("ours", settings, field)
    assert [a.decide(c) for c in cases] == [b.decide(c) for c in cases]


def test_ours_early_track_waits_for_better_data(settings, field):
    # The same uncertain estimate with time to spare: on the first rolling cycle (std inflated)
    # the policy waits; the dive is still in time one cycle later.
    pol = _ours(settings, field)
    d = pol.decide(make_inputs(settings, field, 1.1, 0.45, -1.9, 0.0, sigma_m=0.05))
    assert d.action == "none" and "wait" in d.reason, d.reason


@pytest.mark.parametrize(
    ("key", "value"), [("info_shrink", 1.5), ("deadline_max_time_std_s", -0.1)]
)
def test_ours_rejects_out_of_range_parameters(key, value):
    from goalie.config import ConfigError, Settings

    s = Settings()
    s.add_override(f"policy_ours.{key}={value}")
    with pytest.raises(ConfigError, match=key):
        make_policy("ours", s, None)  # type: ignore[arg-type]


def test_ours_penalty_parameters_leave_other_shots_alone(settings, field):
    # Decisions on a shot that did not start from the penalty mark ignore every penalty_* value.
    cases = [
        make_inputs(settings, field, 1.2 - 0.07 * k, 0.4, -2.0, 0.0, time_s=10 + k / 30)
        for k in range(10)
    ]
    a = _ours(settings, field)
    b = _ours(
        settings,
        field,
        penalty_min_time_std_s=0.5,
        penalty_defer_margin=-0.3,
        penalty_ground_cost_per_s=0.9,
        penalty_lookahead_steps=6.0,
        penalty_info_shrink=0.1,
        penalty_early_inflation=5.0,
        penalty_time_nodes=15.0,
        penalty_prior_truncate=1.0,
        penalty_deadline_max_time_std_s=0.01,
    )
    assert [a.decide(c) for c in cases] == [b.decide(c) for c in cases]


def _rest_then_first_roll(pol, settings, field, x0, y0):
    """`pol` sees the ball rest at (x0, y0) (robot frame), then its first rolling cycle: the
    decision of that cycle."""
    rest = make_inputs(settings, field, x0, y0, 0.0, 0.0, time_s=10.0)
    pol.decide(dataclasses.replace(rest, ball=dataclasses.replace(rest.ball, resting=True)))
    roll = make_inputs(
        settings, field, x0 - 0.07, y0 + 0.01, -2.0, 0.4, time_s=10.0 + 1 / 30, sigma_m=0.1
    )
    return pol.decide(roll)


def test_ours_penalty_early_inflation_applies_to_a_penalty_kick(settings, field):
    # The same first rolling cycle after a rest on the penalty mark: the inflation widens the
    # time's std, so the decision changes with it (and only on a penalty kick).
    mark = field.penalty_mark(own=True)
    x0, y0 = mark.x - KEEPER.x, mark.y - KEEPER.y
    reasons = []
    for infl in (0.0, 3.0):
        pol = _ours(settings, field, penalty_early_inflation=infl, penalty_defer_margin=0.0)
        d = _rest_then_first_roll(pol, settings, field, x0, y0)
        assert pol.penalty_kick
        reasons.append(d.reason)
    assert reasons[0] != reasons[1], reasons


def test_ours_looks_further_ahead_before_committing(settings, field):
    # 0.61 s to the keeper, crossing 0.4 +- 0.2 m: one look-ahead says the dive is worth more
    # now than after one cycle of data; judged over four cycles (the std halves), it waits.
    i = make_inputs(settings, field, 1.1, 0.4, -1.9, 0.0, sigma_m=0.2)
    over = {"ground_cost_per_s": 0.0, "defer_margin": 0.0, "info_shrink": 0.45}
    over["early_inflation"] = 0.0
    d1 = _ours(settings, field, lookahead_steps=1.0, **over).decide(i)
    assert d1.action == "dive_left", d1.reason
    d4 = _ours(settings, field, lookahead_steps=4.0, **over).decide(i)
    assert d4.action == "none" and "wait" in d4.reason, d4.reason


def test_ours_rejects_a_fractional_lookahead():
    from goalie.config import ConfigError, Settings

    s = Settings()
    s.add_override("policy_ours.lookahead_steps=2.5")
    with pytest.raises(ConfigError, match="whole number"):
        make_policy("ours", s, None)  # type: ignore[arg-type]


def _uncertain_time(inputs, t_std_s):
    """The same inputs with the crossing time this uncertain (seconds)."""
    return dataclasses.replace(
        inputs, shot=dataclasses.replace(inputs.shot, time_to_keeper_std_s=t_std_s)
    )


def test_ours_commits_when_waiting_would_be_too_late(settings, field):
    # 0.55 s to the keeper, +-0.15 s: the look-ahead rule alone waits (waiting seems to cost
    # nothing on average), but the arrival's lower bound leaves the dive less than it needs.
    i = _uncertain_time(make_inputs(settings, field, 1.0, 0.45, -1.9, 0.0, sigma_m=0.05), 0.15)
    waits = _ours(settings, field, deadline_z=math.inf).decide(i)
    assert waits.action == "none" and "wait" in waits.reason, waits.reason
    d = _ours(settings, field, deadline_z=1.0).decide(i)
    assert d.action == "dive_left" and "deadline" in d.reason, d.reason


def test_ours_deadline_caps_a_fresh_tracks_time_std(settings, field):
    # The same shot with the time +-0.6 s (a track a few frames old): uncapped, the lower bound
    # says "now"; capped at 0.05 s, 0.55 s leaves time, and the look-ahead rule waits.
    i = _uncertain_time(make_inputs(settings, field, 1.0, 0.45, -1.9, 0.0, sigma_m=0.05), 0.6)
    assert "deadline" in _ours(settings, field, deadline_z=1.0).decide(i).reason
    d = _ours(settings, field, deadline_z=1.0, deadline_max_time_std_s=0.05).decide(i)
    assert d.action == "none" and "wait" in d.reason, d.reason


def test_ours_deadline_needs_a_motion_worth_it(settings, field):
    i = _uncertain_time(make_inputs(settings, field, 1.0, 0.45, -1.9, 0.0, sigma_m=0.05), 0.15)
    d = _ours(settings, field, deadline_z=1.0, deadline_min_value=0.99).decide(i)
    assert d.action == "none" and "wait" in d.reason, d.reason


def test_ours_deadline_keeps_waiting_with_time_to_spare(settings, field):
    i = _uncertain_time(make_inputs(settings, field, 1.2, 0.45, -1.9, 0.0, sigma_m=0.05), 0.05)
    d = _ours(settings, field, deadline_z=1.0).decide(i)
    assert d.action == "none" and "wait" in d.reason, d.reason


@pytest.mark.parametrize("y", [1.2, -1.5])
def test_ours_deadline_never_dives_for_a_wide_ball(settings, field, y):
    i = _uncertain_time(make_inputs(settings, field, 0.8, y, -1.9, 0.0, sigma_m=0.05), 0.2)
    assert _ours(settings, field, deadline_z=3.0).decide(i).action == "none"


def test_time_to_reach_follows_the_reach_curve(settings, field):
    from goalie.behavior.policies.common import find
    from goalie.behavior.policies.default_reaches import default_reaches
    from goalie.behavior.policies.ours import time_to_reach

    dive = find(default_reaches(), "dive_left")
    assert dive is not None
    r = 0.05
    assert time_to_reach(dive, 0.0, r) == dive.times_s[0]  # already covered
    ts = [time_to_reach(dive, y, r) for y in (0.2, 0.3, 0.4, 0.5, 0.6)]
    assert ts == sorted(ts) and ts[0] < ts[-1]
    for y, t in zip((0.2, 0.3, 0.4, 0.5, 0.6), ts, strict=True):
        assert dive.reach_at(t) + r == pytest.approx(y, abs=1e-6)
    full = time_to_reach(dive, 5.0, r)  # never reached: its time to full reach
    assert dive.reach_at(full) == pytest.approx(max(dive.lateral_reach_m))


@pytest.mark.parametrize(
    ("latency_s", "period_s"), [(0.2, 0.0), (0.0, 0.2)], ids=["latency", "period"]
)
def test_ours_commits_earlier_on_a_slow_robot(settings, field, latency_s, period_s):
    # The case above waits on a robot that acts at once and decides every 33 ms; a robot whose
    # requests act 0.2 s late, or whose next decision is 0.2 s away, has no time to wait.
    pol = _ours(settings, field)
    base = make_inputs(settings, field, 1.1, 0.45, -1.9, 0.0, sigma_m=0.05)
    assert pol.decide(base).action == "none"
    slow = dataclasses.replace(base, decision_latency_s=latency_s, frame_period_s=period_s)
    d = pol.decide(slow)
    assert d.action == "dive_left", d.reason


def _exact_cover(m, mu, sd, tk, ts, delay, r, n=4001):
    """`_covered` by brute force: the arrival time on a fine grid over +-6 standard deviations."""
    from goalie.behavior.policies.common import coverage_probability

    p = tot = 0.0
    for k in range(n):
        z = -6.0 + 12.0 * k / (n - 1)
        w = math.exp(-0.5 * z * z)
        tot += w
        p += w * coverage_probability(m, mu, sd, max(max(tk + ts * z, 0.0) - delay, 0.0), r)
    return p / tot


def test_ours_time_nodes_follow_the_dives_reach_step(settings, field):
    # A dive whose reach jumps within a cycle or two, a ball 0.4 m out in 0.5 +- 0.1 s, started
    # 0 .. 5 cycles later: nine nodes over the arrival time give the cover within 0.01 of the
    # brute-force integral at every delay; three are off by more than 0.05 (they see the step
    # only where the middle node crosses it: waiting looks free, then costs at once).
    from goalie.behavior.policies.common import find
    from goalie.behavior.policies.default_reaches import default_reaches
    from goalie.behavior.policies.ours import _covered, gauss_nodes

    dive = find(default_reaches(), "dive_left")
    assert dive is not None
    err = {3: 0.0, 9: 0.0}
    for k in range(6):
        args = (dive, 0.4, 0.05, 0.5, 0.1, 0.06 + k / 30, 0.05)
        exact = _exact_cover(*args)
        for n in err:
            err[n] = max(err[n], abs(_covered(*args, gauss_nodes(n)) - exact))
    assert err[9] < 0.01 and err[3] > 0.05, err


def test_ours_time_nodes_see_what_a_cycle_of_waiting_costs(settings, field):
    # 0.55 +- 0.15 s to the keeper at the NAO's 0.04 s latency, the look-ahead rule alone (no
    # deadline): with three time nodes waiting a cycle looks as good as the dive now; with nine
    # it costs the dive's cover, and the policy dives.
    i = _uncertain_time(make_inputs(settings, field, 1.0, 0.45, -1.9, 0.0, sigma_m=0.05), 0.15)
    i = dataclasses.replace(i, decision_latency_s=0.04)
    over = {"deadline_z": math.inf, "early_inflation": 0.0}
    d3 = _ours(settings, field, time_nodes=3.0, **over).decide(i)
    assert d3.action == "none" and "wait" in d3.reason, d3.reason
    d9 = _ours(settings, field, time_nodes=9.0, **over).decide(i)
    assert d9.action == "dive_left", d9.reason


def test_ours_penalty_time_nodes_apply_to_a_penalty_kick(settings, field):
    # The same first rolling cycle after a rest on the penalty mark, and after a rest elsewhere:
    # `penalty_time_nodes` changes the motions' values on the penalty kick only.
    mark = field.penalty_mark(own=True)
    vals = {}
    for start in ("mark", "elsewhere"):
        x0, y0 = mark.x - KEEPER.x, mark.y - KEEPER.y + (0.0 if start == "mark" else 0.8)
        for n in (1.0, 9.0):
            pol = _ours(settings, field, penalty_time_nodes=n, penalty_min_time_std_s=0.15)
            _rest_then_first_roll(pol, settings, field, x0, y0)
            assert pol.penalty_kick == (start == "mark")
            vals[start, n] = dict(pol.candidates)
    assert vals["mark", 1.0] != pytest.approx(vals["mark", 9.0])
    assert vals["elsewhere", 1.0] == pytest.approx(vals["elsewhere", 9.0])


@pytest.mark.parametrize("value", [2.5, 0.0, 16.0])
def test_ours_rejects_bad_time_nodes(value):
    from goalie.config import ConfigError, Settings

    s = Settings()
    s.add_override(f"policy_ours.penalty_time_nodes={value}")
    with pytest.raises(ConfigError, match="penalty_time_nodes"):
        make_policy("ours", s, None)  # type: ignore[arg-type]


def test_ours_shipped_first_estimate_is_not_inflated(settings, field):
    # The shipped parameters take the ball model's first rolling estimate as it comes (its
    # stds are already wider than its errors, keeper-analysis.md section 9): the value of each
    # motion on a track's first cycle is the value on any later cycle with the same estimate.
    pol = make_policy("ours", settings, field)
    first = make_inputs(settings, field, 1.0, 0.4, -1.9, 0.0, sigma_m=0.15)
    pol.decide(first)
    a = dict(pol.candidates)
    pol.decide(dataclasses.replace(first, time_s=first.time_s + 0.2))
    b = dict(pol.candidates)
    for k in ("dive_left", "plant", "squat"):
        assert a[k] == pytest.approx(b[k], abs=1e-9), (k, a, b)


def test_ours_shipped_ground_cost_lets_the_dynamic_dive_through(settings, field):
    # The dynamic body's dive lies 5.5 s on the ground: at 0.05 per second it cost 0.27 goals,
    # and a ball 0.45 m out, 0.41 s away, g 0.84, got a sidestep no step could finish in time
    # (keeper-analysis.md section 12).
    i = make_inputs(settings, field, 1.0, 0.45, -2.5, 0.0, sigma_m=0.3)
    pol = make_policy("ours", settings, field)
    assert pol.decide(i).action == "dive_left"
    old = type(pol)(dataclasses.replace(pol.params, ground_cost_per_s=0.05), field)
    assert old.decide(i).action == "sidestep"


def test_ours_shipped_deadline_allows_for_a_long_first_time(settings, field):
    # 0.65 m out, 0.72 +- 0.16 s to the keeper: the arrival's lower bound at 2 stds leaves the
    # dive too little time, so the shipped keeper commits; at 1 std with a 0.02 s floor (before)
    # it waited, and a fast close shot's first estimates run 0.1-0.4 s long (section 12).
    i = make_inputs(settings, field, 1.0, 0.65, -1.5, 0.0, sigma_m=0.2)
    assert i.shot.time_to_keeper_std_s == pytest.approx(0.156, abs=0.01)
    pol = make_policy("ours", settings, field)
    d = pol.decide(i)
    assert d.action == "dive_left" and "deadline" in d.reason, d.reason
    old = type(pol)(dataclasses.replace(pol.params, deadline_z=1.0, min_time_std_s=0.02), field)
    assert old.decide(i).action == "none"


@pytest.mark.parametrize(
    ("mu", "s", "lo", "hi"),
    [(0.0, 1.0, -1.0, 1.0), (1.32, 0.61, -0.85, 0.85), (-0.2, 0.1, -0.85, 0.85)],
)
def test_truncated_normal_matches_a_numerical_integral(mu, s, lo, hi):
    import numpy as np

    from goalie.behavior.policies.ours import truncated_normal

    y = np.linspace(lo, hi, 200_001)
    w = np.exp(-0.5 * ((y - mu) / s) ** 2)
    m = float(np.sum(w * y) / np.sum(w))
    sd = float(np.sqrt(np.sum(w * (y - m) ** 2) / np.sum(w)))
    got = truncated_normal(mu, s, lo, hi)
    assert got[0] == pytest.approx(m, abs=1e-5)
    assert got[1] == pytest.approx(sd, abs=1e-5)


def test_truncated_normal_far_outside_the_window_is_its_edge():
    from goalie.behavior.policies.ours import truncated_normal

    assert truncated_normal(9.0, 0.1, -0.85, 0.85) == (0.85, 0.0)
    assert truncated_normal(-9.0, 0.1, -0.85, 0.85) == (-0.85, 0.0)


def test_ours_penalty_prior_truncate_narrows_a_wide_first_estimate(settings, field):
    # A penalty kick's first estimate beyond the post and uncertain (1.3 +- 0.6 m): clamped,
    # the policy keeps the 0.6 m std about the window's edge (0.85 m), beyond the dive's reach;
    # conditioned on the goal mouth, it is 0.50 +- 0.29 m, and the left dive covers more of it.
    mark = field.penalty_mark(own=True)
    x0, y0 = mark.x - KEEPER.x, mark.y - KEEPER.y
    values = {}
    for k in (0.0, 1.0):
        pol = _ours(settings, field, penalty_prior_truncate=k)
        rest = make_inputs(settings, field, x0, y0, 0.0, 0.0, time_s=10.0)
        pol.decide(dataclasses.replace(rest, ball=dataclasses.replace(rest.ball, resting=True)))
        roll = make_inputs(settings, field, x0 - 0.07, y0 + 0.02, -2.0, 0.5, time_s=10.0 + 1 / 30)
        wide = dataclasses.replace(roll.shot, keeper_crossing_y_m=1.3, keeper_crossing_std_m=0.6)
        pol.decide(dataclasses.replace(roll, shot=wide))
        assert pol.penalty_kick
        values[k] = pol.candidates["dive_left"]
    assert values[1.0] > values[0.0] + 0.05, values


def test_ours_penalty_deadline_cap_applies_to_a_penalty_kick_only(settings, field):
    i = _uncertain_time(make_inputs(settings, field, 1.0, 0.45, -1.9, 0.0, sigma_m=0.05), 0.6)
    d = _ours(settings, field, deadline_z=1.0, penalty_deadline_max_time_std_s=0.05).decide(i)
    assert "deadline" in d.reason, d.reason


def _penalty_roll(pol, settings, field, time_s, **shot):
    """`pol` sees a ball rest on the penalty mark, then rolling at `time_s` with the shot
    prediction's fields replaced by `shot`; the decision."""
    mark = field.penalty_mark(own=True)
    x0, y0 = mark.x - KEEPER.x, mark.y - KEEPER.y
    rest = make_inputs(settings, field, x0, y0, 0.0, 0.0, time_s=10.0)
    pol.decide(dataclasses.replace(rest, ball=dataclasses.replace(rest.ball, resting=True)))
    roll = make_inputs(settings, field, x0 - 0.07, y0 + 0.02, -2.0, 0.5, time_s=time_s)
    return pol.decide(dataclasses.replace(roll, shot=dataclasses.replace(roll.shot, **shot)))


def test_ours_penalty_goal_probability_floors_the_first_estimates_only(settings, field):
    # The first rolling cycle of a penalty kick says p_goal 0.15: without the floor no threat;
    # with it the kick is a threat. Once the track is older than the floor's time, 0.15 holds.
    low = {"goal_probability": 0.15}
    d = _penalty_roll(_ours(settings, field), settings, field, 10.0 + 1 / 30, **low)
    assert "no threat" in d.reason, d.reason
    kw = {"penalty_goal_probability": 1.0, "penalty_goal_probability_s": 0.1}
    pol = _ours(settings, field, **kw)
    d = _penalty_roll(pol, settings, field, 10.0 + 1 / 30, **low)
    assert pol.penalty_kick and "no threat" not in d.reason, d.reason
    later = pol.decide(
        dataclasses.replace(
            make_inputs(settings, field, 0.5, 0.1, -2.0, 0.5, time_s=10.0 + 1 / 30 + 0.2),
            shot=dataclasses.replace(
                make_inputs(settings, field, 0.5, 0.1, -2.0, 0.5).shot, goal_probability=0.15
            ),
        )
    )
    assert pol.penalty_kick and "no threat" in later.reason, later.reason
