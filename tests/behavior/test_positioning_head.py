"""Positioning (bisector rule, inside the goal area) and head control (limits, scan speed)."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from goalie.behavior import head
from goalie.behavior.positioning import bisector_position
from goalie.geometry.frames import FieldXY


def pos(field, bx, by):
    return bisector_position(field, FieldXY(bx, by), 0.2, 0.2, 0.15)


def test_ball_straight_ahead_keeper_on_the_centre_line(field):
    p = pos(field, -1.0, 0.0)
    assert p.y == pytest.approx(0.0, abs=1e-9)
    # far ball: at the goal-area line minus 150 mm (B-Human's cap)
    assert p.x == pytest.approx(field.own_goal_line_x + 0.6 - 0.15)


def test_symmetric_and_on_the_bisector(field):
    a, b = pos(field, -3.0, 1.2), pos(field, -3.0, -1.2)
    assert a.x == pytest.approx(b.x) and a.y == pytest.approx(-b.y)
    # the keeper sees both posts' directions from the ball at equal angles
    ball = FieldXY(-3.0, 1.2)
    py = field.goal_post_y - field.post_radius
    gx = field.own_goal_line_x

    def ang(px, py_):
        return math.atan2(py_ - ball.y, px - ball.x)

    k = ang(a.x, a.y)
    assert abs(k - ang(gx, py)) == pytest.approx(abs(ang(gx, -py) - k), abs=1e-6)


def test_close_ball_is_covered_by_the_keeper_width(field):
    """Near the goal the rule puts the keeper where the post-to-post angle from the ball spans
    exactly 2 x 0.2 m around it (unless clamped)."""
    ball = FieldXY(field.own_goal_line_x + 0.7, 0.0)
    p = bisector_position(field, ball, 0.2, 0.05, 0.0)
    py = field.goal_post_y - field.post_radius
    half = math.atan2(py, ball.x - field.own_goal_line_x)
    d = ball.x - p.x
    assert math.atan2(0.2, d) == pytest.approx(half, abs=1e-6)


@settings(max_examples=200, deadline=None)
@given(st.floats(-4.45, 4.5), st.floats(-3.0, 3.0))
def test_always_inside_the_goal_area(field, bx, by):
    p = pos(field, bx, by)
    assert field.in_own_goal_area(p)
    assert p.x >= field.own_goal_line_x + 0.2 - 1e-9
    assert abs(p.y) < field.goal_post_y


def test_head_requests_stay_within_nao_limits(nao):
    for t in [i * 0.05 for i in range(200)]:
        h = head.scan(nao, t, 3.0, 4.0, 1.0)
        assert abs(h.yaw) <= nao.head_yaw_limit_rad
        assert nao.head_pitch_min_rad <= h.pitch <= nao.head_pitch_max_rad
    h = head.look_at_ground(nao, 0.05, 0.0, 0.5)
    assert h.pitch == pytest.approx(nao.head_pitch_max_rad)
    h = head.look_at_ground(nao, -1.0, 0.1, 0.5)  # behind: clamped yaw
    assert abs(h.yaw) == pytest.approx(nao.head_yaw_limit_rad)


def test_look_at_ground_centres_the_point(nao):
    from goalie.geometry.kinematics import camera_model

    h = head.look_at_ground(nao, 2.0, 0.5, nao.torso_height(0.8) + 0.19)
    cam = camera_model(nao, nao.torso_height(0.8), h.yaw, h.pitch)
    import numpy as np

    uv, front = cam.project(np.array([[2.0, 0.5, 0.0]]))
    assert front[0]
    assert abs(uv[0, 0] - cam.intrinsics.width / 2) < 20
    assert abs(uv[0, 1] - cam.intrinsics.height / 2) < 40


def test_configured_scan_is_slower_than_the_head():
    from goalie.behavior.keeper import KeeperParams
    from goalie.config import Settings
    from goalie.geometry.kinematics import NaoDimensions

    s = Settings()
    p = s.load(KeeperParams, "keeper")
    nao = s.load(NaoDimensions, "robot")
    assert head.scan_speed(p.scan_yaw_rad, p.scan_period_s) < nao.head_yaw_speed_rad_s
    assert head.triangle(0.0, 4.0) == 0.0 and head.triangle(1.0, 4.0) == pytest.approx(1.0)
    assert head.triangle(3.0, 4.0) == pytest.approx(-1.0)


def test_fixation_yaw_holds_each_fixation_for_its_transit_plus_the_dwell():
    fix = head.ball_search_fixations(0.0, -1.0, 0.8)
    assert fix == (0.0, -0.8, 0.8, 0.0)
    # from yaw 0: ahead for the dwell, then right (0.2 s transit at 4 rad/s + 0.25 s), then
    # left (0.4 + 0.25), then ahead (0.2 + 0.25), then right again (repeating from index 1)
    ends = [0.25, 0.7, 1.35, 1.8, 2.25]
    want = [0.0, -0.8, 0.8, 0.0, -0.8]
    for t_end, w in zip(ends, want, strict=True):
        assert head.fixation_yaw(t_end - 1e-6, 0.0, fix, 0.25, 4.0) == w
    for t_end, w in zip(ends, want[1:], strict=False):
        assert head.fixation_yaw(t_end + 1e-6, 0.0, fix, 0.25, 4.0) == w
    assert head.fixation_yaw(1.8 + 1.55 * 100 + 0.1, 0.0, fix, 0.25, 4.0) == -0.8
    # the first fixation also waits for the head to arrive from where it was
    assert head.fixation_yaw(0.4, 1.2, fix, 0.25, 4.0) == 0.0
    assert head.fixation_yaw(0.6, 1.2, fix, 0.25, 4.0) == -0.8
    with pytest.raises(ValueError, match="dwell_s"):
        head.fixation_yaw(0.0, 0.0, fix, 0.0, 4.0)


@pytest.mark.parametrize("side_y", [1.0, -1.0])
def test_ball_search_sees_either_side_within_a_second(settings, field, nao, side_y):
    """A ball never seen, lying 1.5 m out and 1.2 m to one side: the search turns the head's
    field of view over it within a second (the clock-tied sweep went left first: a ball on
    the right was out of view for more than a second)."""
    from tests.behavior.keeper_helpers import HOME, inputs, make_keeper

    keeper = make_keeper(settings, field, nao)
    ball_bearing = math.atan2(side_y * 1.2, 1.5)
    cam = nao.upper_camera
    half_fov = math.atan(math.tan(cam.vfov_rad / 2) * cam.width / cam.height)
    yaw = 0.0
    seen_at = None
    t = 0.0
    while t < 1.0 and seen_at is None:
        out = keeper.step(inputs(t, HOME))
        assert out.trace[-1] == "scan_ball"
        # the head slews towards the request at its speed limit
        step = nao.head_yaw_speed_rad_s / 30.0
        yaw += max(-step, min(step, out.head.yaw - yaw))
        if abs(yaw - ball_bearing) < half_fov - 0.05:
            seen_at = t
        t += 1 / 30
    assert seen_at is not None and seen_at < 1.0


def test_ball_search_starts_where_the_ball_was_last_seen(settings, field, nao):
    from tests.behavior.keeper_helpers import HOME, ball_at, inputs, make_keeper

    keeper = make_keeper(settings, field, nao)
    seen = ball_at(HOME, (1.5, -1.0))
    keeper.step(inputs(0.0, HOME, seen))
    out = keeper.step(inputs(0.5, HOME))  # lost
    bearing = math.atan2(-1.0, 1.5)
    assert out.trace[-1] == "scan_ball"
    assert out.head.yaw == pytest.approx(bearing, abs=1e-6)
    # then the same side further out, before the other side (the head already looked at
    # the ball: the first fixation needs no transit)
    p = keeper.params
    out = keeper.step(inputs(0.5 + p.ball_scan_dwell_s + 0.05, HOME))
    assert out.head.yaw == pytest.approx(-p.ball_scan_side_yaw_rad)
