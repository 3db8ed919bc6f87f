import math

import pytest

from goalie.bench.metrics import (
    EpisodeSummary,
    compare_paired,
    failures,
    mcnemar_exact,
    paired_p_values,
    policy_metrics,
    score,
    shot_outcomes,
    wilson_interval,
    wrong_side_dive,
)
from goalie.bench.suites import SUITES, make_suite


def test_wilson_interval_known_values():
    lo, hi = wilson_interval(8, 10)
    # Reference: Wilson 95 % interval for 8/10 is [0.490, 0.943].
    assert lo == pytest.approx(0.490, abs=1e-3) and hi == pytest.approx(0.943, abs=1e-3)
    assert wilson_interval(0, 0) == (0.0, 1.0)
    lo, hi = wilson_interval(0, 20)
    assert lo == 0.0 and hi == pytest.approx(0.161, abs=1e-3)


def _ep(i, outcome, motions=(), kick=1.0):
    return EpisodeSummary(i, "p", outcome, outcome == "save", kick, tuple(motions))


def test_policy_metrics_counts():
    on_target = [True, True, True, False, False]
    eps = [
        _ep(0, "save", [(1.2, "dive_left")]),
        _ep(1, "goal", [(1.5, "squat")]),
        _ep(2, "save", [(1.1, "stand")]),
        _ep(3, "miss", [(1.4, "dive_right")]),  # a dive on a shot that would not score
        _ep(4, "miss"),
    ]
    m = policy_metrics(eps, on_target, oracle_saves=3)
    assert m["on_target"] == 3 and m["saves"] == 2 and m["goals"] == 1
    assert m["save_rate"] == pytest.approx(2 / 3)
    assert m["oracle_ratio"] == pytest.approx(2 / 3)
    assert m["false_dives"] == 1 and m["false_dive_rate"] == pytest.approx(0.5)
    # reaction: kick at 1.0; first defence motions at 1.2 and 1.5 on the on-target shots
    assert m["mean_reaction_s"] == pytest.approx(0.35)
    assert m["save_rate_ci"][0] < 2 / 3 < m["save_rate_ci"][1]


def test_timeouts_are_not_saves_and_own_goals_count_against():
    on_target = [True, True, False, False, False]
    eps = [
        _ep(0, "timeout"),  # on target, undecided: no save
        _ep(1, "save"),
        _ep(2, "goal"),  # would have missed: an own goal
        _ep(3, "timeout"),  # off target: no effect on the save rate
        _ep(4, "miss", [(1.3, "squat")]),  # a squat on a miss is a false dive too
    ]
    m = score(eps, on_target)
    assert m["saves"] == 1 and m["timeouts"] == 2 and m["timeouts_on_target"] == 1
    assert m["own_goals"] == 1 and m["threats"] == 3 and m["goals"] == 1
    assert m["save_rate"] == pytest.approx(1 / 3)
    assert m["false_dives"] == 1 and m["false_dive_rate"] == pytest.approx(1 / 3)
    assert failures(eps, on_target) == [True, False, True, False, False]


def test_shot_outcomes_by_index_and_paired_comparison():
    eps = [_ep(2, "goal"), _ep(0, "save"), _ep(1, "miss")]
    assert shot_outcomes(eps, 3) == ["save", "miss", "goal"]
    with pytest.raises(ValueError, match="shot 2 has no episode"):
        shot_outcomes(eps[1:], 3)
    with pytest.raises(ValueError, match="repeated"):
        shot_outcomes([*eps, _ep(0, "goal")], 3)
    on_target = [True, True, True, False, True]
    a = ["save", "goal", "goal", "goal", "timeout"]  # shot 3: an own goal; 4: timeout fails
    b = ["goal", "save", "save", "miss", "save"]
    c = compare_paired(a, b, on_target)
    assert (c.saves_a, c.saves_b) == (1, 3)
    assert (c.only_a_failed, c.only_b_failed) == (4, 1)
    assert c.mcnemar_p == pytest.approx(mcnemar_exact(4, 1))
    with pytest.raises(ValueError, match="different shots"):
        compare_paired(a, b[:4], on_target)


def test_wrong_side_dive():
    keeper = [(1.0, -4.25, 0.0), (1.3, -4.25, 0.05)]
    ball_right = [(1.0, -2.0, 0.0), (1.5, -4.0, -0.3), (1.6, -4.5, -0.35)]
    ball_left = [(t, x, -y) for t, x, y in ball_right]
    assert wrong_side_dive([(1.3, "dive_left")], keeper, ball_right)
    assert not wrong_side_dive([(1.3, "dive_right")], keeper, ball_right)
    assert not wrong_side_dive([(1.3, "dive_left")], keeper, ball_left)
    assert not wrong_side_dive([(1.3, "plant")], keeper, ball_right)  # not a side dive
    # within the margin of the keeper: not counted
    near = [(1.0, -2.0, 0.0), (1.5, -4.5, 0.0)]
    assert not wrong_side_dive([(1.3, "dive_left")], keeper, near)
    # a ball that never reaches the keeper: undefined, not counted
    assert not wrong_side_dive([(1.3, "dive_left")], keeper, [(1.0, -2.0, 0.0), (2.0, -3.0, 0)])


def test_mcnemar_exact_known_values():
    assert mcnemar_exact(0, 5) == pytest.approx(2 / 32)
    assert mcnemar_exact(1, 9) == pytest.approx(2 * 11 / 1024)
    assert mcnemar_exact(9, 1) == mcnemar_exact(1, 9)
    assert mcnemar_exact(4, 4) == 1.0 and mcnemar_exact(0, 0) == 1.0
    assert 0.0 <= mcnemar_exact(0, 1500) < 1e-300  # no overflow at large n
    with pytest.raises(ValueError):
        mcnemar_exact(-1, 2)


def test_paired_p_values_use_only_discordant_shots():
    a = [True] * 10 + [False] * 90
    b = [False] * 10 + [False] * 90  # b saves the 10 shots a concedes, nothing else differs
    c = list(a)
    p = paired_p_values({"a": a, "b": b, "c": c})
    assert p["a"]["b"] == p["b"]["a"] == pytest.approx(2 / 1024)
    assert p["a"]["c"] == 1.0
    with pytest.raises(ValueError):
        paired_p_values({"a": a, "short": a[:5]})


@pytest.mark.parametrize("name", sorted(SUITES))
def test_suites_are_fixed_lists(name, field):
    a = make_suite(name, field, 40, 3, 0.3)
    b = make_suite(name, field, 40, 3, 0.3)
    assert a == b and len(a) == 40
    assert make_suite(name, field, 40, 4, 0.3) != a
    assert len({s.seed for s in a}) == 40


def test_standard_suite_shape(field):
    shots = make_suite("standard", field, 400, 0, 0.3)
    gx = field.own_goal_line_x
    d = [s.origin.x - gx for s in shots]
    assert min(d) >= 1.0 and max(d) <= 4.5
    assert max(abs(s.origin.y) for s in shots) <= 3.0
    assert all(0.8 <= s.speed_m_s <= 2.5 for s in shots)
    off = sum(abs(s.target.y) > field.dims.goal_inner_width_m / 2 for s in shots) / len(shots)
    assert 0.18 < off < 0.32  # about a quarter off target
    # every on-target shot is fast enough to reach the line
    for s in shots:
        dist = math.hypot(s.target.x - s.origin.x, s.target.y - s.origin.y)
        assert s.speed_m_s**2 / (2 * 0.3) >= dist or s.speed_m_s == 2.5


def test_penalty_suite_from_the_mark(field):
    for s in make_suite("penalty", field, 10, 0, 0.3):
        assert s.origin == field.penalty_mark(own=True)


def test_long_suite_shape(field):
    shots = make_suite("long", field, 300, 0, 0.3)
    gx = field.own_goal_line_x
    d = [s.origin.x - gx for s in shots]
    assert min(d) >= 4.5 and max(d) <= 9.0
    for s in shots:  # fast enough to reach the line (friction model) unless capped at 3.5
        dist = math.hypot(s.target.x - s.origin.x, s.target.y - s.origin.y)
        assert s.speed_m_s**2 / (2 * 0.3) >= dist or s.speed_m_s == pytest.approx(3.5)


def test_shootout_suite_is_the_penalty_shootout(field):
    shots = make_suite("shootout", field, 100, 0, 0.3)
    for s in shots:
        assert s.origin == field.penalty_mark(own=True) and s.penalty_shootout
        assert abs(s.keeper_start.x - field.own_goal_line_x) < 0.1  # on the goal line
        assert 2.0 <= s.rest_s <= 6.0 and 1.2 <= s.speed_m_s <= 1.8
    assert len({round(s.rest_s, 3) for s in shots}) > 50  # the striker's timing varies


def test_dribble_suite_pushes_then_shoots_from_1_to_2_5_m(field):
    gx = field.own_goal_line_x
    for s in make_suite("dribble", field, 100, 0, 0.3):
        times = [t for t, _, _ in s.pushes]
        assert times and times == sorted(set(times))
        x = s.origin.x
        for _, vx, vy in s.pushes:
            x += vx * math.hypot(vx, vy) / (2 * 0.3)  # where the friction model stops it
        assert 1.0 - 1e-6 <= x - gx <= 2.5 + 0.15 + 1e-6
        assert s.rest_s > s.pushes[-1][0]


def test_rebound_suite_half_posts_half_robots(field):
    shots = make_suite("rebound", field, 100, 0, 0.3)
    robots = [s for s in shots if s.obstacle is not None]
    assert len(robots) == 50
    for s in robots:
        assert 0.9 <= s.obstacle[0] - field.own_goal_line_x <= 1.6
    for s in shots:
        if s.obstacle is None:  # aimed at a post, within its radius plus the ball's
            near = abs(abs(s.target.y) - field.goal_post_y)
            assert near <= field.post_radius + field.ball_radius
