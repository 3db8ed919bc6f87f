"""Shot prediction against analytic trajectories (constant deceleration, FACTS §3)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from goalie.geometry.frames import Pose2D
from goalie.modeling.ball_filter import BallFilter, BallFilterInputs, BallFilterParams
from goalie.modeling.shot_prediction import (
    ShotPredictionParams,
    ShotPredictor,
    line_crossing_uncertain,
)
from goalie.representations.modeling import RobotPoseEstimate
from tests.behavior.policy_cases import ball_model
from tests.modeling.tracks import DT, track

A = 0.30


def analytic(x0, y0, vx, vy, line_x):
    """Closed form: straight line; s(t) = v t - a t^2 / 2."""
    v = math.hypot(vx, vy)
    dist = (line_x - x0) / vx * v
    if v * v < 2 * A * dist:
        return math.nan, math.inf
    t = (v - math.sqrt(v * v - 2 * A * dist)) / A
    return y0 + vy / vx * (line_x - x0), t


@pytest.fixture(scope="module")
def predictor(settings, field):
    return ShotPredictor(settings.load(ShotPredictionParams, ShotPredictor.NAME), field)


POSE = Pose2D(-4.25, 0.0, 0.0)
EST = RobotPoseEstimate(POSE, ((0.0, 0, 0), (0, 0.0, 0), (0, 0, 0.0)), True)


@pytest.mark.parametrize(
    ("x", "y", "vx", "vy"),
    [(2.0, 0.0, -1.5, 0.0), (1.5, 0.5, -1.2, -0.4), (3.0, -1.0, -2.0, 0.5), (1.0, 0.3, -0.9, 0.1)],
)
def test_crossing_matches_closed_form(predictor, field, x, y, vx, vy):
    b = ball_model(x, y, vx, vy, POSE, 1e-4, 1e-4)
    s = predictor.step(b, EST)
    fx, fy = POSE.to_field(b.position).x, POSE.to_field(b.position).y
    yc, tc = analytic(fx, fy, vx, vy, field.own_goal_line_x)
    assert s.crosses_line
    assert s.crossing_y_m == pytest.approx(yc, abs=1e-9)
    assert s.time_to_cross_s == pytest.approx(tc, rel=1e-9)
    yk, tk = analytic(x, y, vx, vy, 0.0)
    assert s.keeper_crossing_y_m == pytest.approx(yk, abs=1e-9)
    assert s.time_to_keeper_s == pytest.approx(tk, rel=1e-9)
    assert s.on_target == (abs(yc) < field.dims.goal_inner_width_m / 2)


def test_slow_ball_stops_short(predictor):
    s = predictor.step(ball_model(2.0, 0.0, -0.9, 0.0, POSE), EST)  # stops after 1.35 m
    assert not s.crosses_line and s.goal_probability < 0.01 and math.isinf(s.time_to_cross_s)


def test_ball_rolling_away(predictor):
    s = predictor.step(ball_model(2.0, 0.0, 1.0, 0.0, POSE), EST)
    assert not s.crosses_line and s.goal_probability == 0.0


def test_goal_probability(predictor):
    centre = predictor.step(ball_model(2.0, 0.0, -1.5, 0.0, POSE, 0.02, 0.05), EST)
    wide = predictor.step(ball_model(2.0, 1.5, -1.5, 0.0, POSE, 0.02, 0.05), EST)
    post = predictor.step(ball_model(2.0, 0.75, -1.5, 0.0, POSE, 0.02, 0.05), EST)
    assert centre.goal_probability > 0.99
    assert wide.goal_probability < 0.01
    assert 0.3 < post.goal_probability < 0.7


def test_uncertainty_propagation_matches_monte_carlo():
    rng = np.random.default_rng(0)
    x = np.array([-2.5, 0.2, -1.6, -0.15])
    cov = np.diag([0.03, 0.03, 0.08, 0.08]) ** 2
    lc = line_crossing_uncertain(x, cov, -4.5, A)
    ys, ts = [], []
    for s in rng.multivariate_normal(x, cov, 4000):
        yc, tc = analytic(s[0], s[1], s[2], s[3], -4.5)
        ys.append(yc)
        ts.append(tc)
    assert lc.y_std_m == pytest.approx(np.std(ys), rel=0.1)
    assert lc.time_std_s == pytest.approx(np.std(ts), rel=0.15)
    assert lc.reach_probability > 0.99


def test_filter_prediction_converges_to_the_analytic_crossing(settings, field, predictor):
    params = settings.load(BallFilterParams, BallFilter.NAME)
    rng = np.random.default_rng(4)
    origin, vel = (-2.0, 0.4), (-1.7, -0.3)
    frames = track(rng, origin=origin, vel=vel, duration_s=2.0)
    filt = BallFilter(params)
    for f in frames:
        m = filt.step(BallFilterInputs(f.percepts, f.odometry, f.pose, f.t))
    s = predictor.step(m, frames[-1].pose)
    x, y, vx, vy = frames[-1].ball
    yc, tc = analytic(x, y, vx, vy, field.own_goal_line_x)
    assert s.crossing_y_m == pytest.approx(yc, abs=0.05)
    assert s.time_to_cross_s == pytest.approx(tc, abs=0.05)
    assert abs(s.crossing_y_m - yc) < 3 * s.crossing_std_m + 0.01
    assert frames[-1].t == pytest.approx(2.0 - DT)


def test_invalid_ball_gives_no_shot(predictor):
    s = predictor.step(ball_model(2.0, 0.0, -1.5, 0.0, POSE, valid=False), EST)
    assert not s.crosses_line and s.goal_probability == 0.0


@pytest.mark.parametrize(
    "state",
    [
        (-1.0, 0.3, -1.5, 0.2),
        (-2.0, -1.0, -1.6, 0.4),
        (0.5, 0.0, -2.5, -0.6),
        (-3.9, 0.1, -0.6, 0.05),
    ],
)
def test_closed_form_jacobian_matches_central_differences(state: tuple[float, ...]) -> None:
    from goalie.modeling.shot_prediction import _crossing_with_jacobian

    line, decel = -4.5, 0.3
    out = _crossing_with_jacobian(*state, line, decel)
    assert out is not None
    values, rows = out
    assert all(math.isfinite(v) for v in values)
    for k in range(4):
        h = 1e-6
        sp, sm = list(state), list(state)
        sp[k] += h
        sm[k] -= h
        a = _crossing_with_jacobian(*sp, line, decel)
        b = _crossing_with_jacobian(*sm, line, decel)
        assert a is not None and b is not None
        for i in range(3):
            numeric = (a[0][i] - b[0][i]) / (2 * h)
            assert rows[i][k] == pytest.approx(numeric, rel=1e-4, abs=1e-6)


def test_a_ball_that_stops_short_has_no_crossing_time_spread() -> None:
    from goalie.modeling.shot_prediction import _crossing_with_jacobian

    out = _crossing_with_jacobian(-1.0, 0.0, -0.5, 0.0, -4.5, 0.3)  # stops after 0.42 m
    assert out is not None
    (yc, t, margin), rows = out
    assert yc == pytest.approx(0.0) and t == math.inf and margin < 0
    assert all(math.isnan(v) for v in rows[1])
    assert _crossing_with_jacobian(-1.0, 0.0, 0.5, 0.0, -4.5, 0.3) is None  # moving away


def test_float_field_state_matches_the_matrix_form() -> None:
    """The field-frame state and covariance in floats against R B R^T + pose terms."""
    from goalie.geometry.frames import RobotXY
    from goalie.modeling.shot_prediction import _quad_diag, field_state
    from goalie.representations.modeling import BallModel

    rng = np.random.default_rng(9)
    for _ in range(20):
        a = rng.normal(size=(4, 4))
        b = a @ a.T * 0.01
        th = float(rng.uniform(-3.0, 3.0))
        pose_cov = np.diag(rng.uniform(0.0, 0.01, 3))
        pose_cov[0, 1] = pose_cov[1, 0] = 0.001
        rel, v = RobotXY(1.2, -0.4), (-1.1, 0.3)
        me = Pose2D(-3.0, 0.5, th)
        ball = BallModel(
            rel, v, tuple(map(tuple, b.tolist())), me.to_field(rel), (0.0, 0.0), 0.0, True
        )
        est = RobotPoseEstimate(me, tuple(map(tuple, pose_cov.tolist())), True)
        _, got = field_state(ball, est)
        c, s = math.cos(th), math.sin(th)
        r2 = np.array([[c, -s], [s, c]])
        rot = np.block([[r2, np.zeros((2, 2))], [np.zeros((2, 2)), r2]])
        jt = np.array(
            [-s * 1.2 - c * -0.4, c * 1.2 - s * -0.4, -s * -1.1 - c * 0.3, c * -1.1 - s * 0.3]
        )
        ref = rot @ b @ rot.T + pose_cov[2, 2] * np.outer(jt, jt)
        ref[:2, :2] += pose_cov[:2, :2]
        np.testing.assert_allclose(got, ref, atol=1e-15)
        j = rng.normal(size=(3, 4))
        np.testing.assert_allclose(
            _quad_diag(j.tolist(), b.tolist()), np.diag(j @ b @ j.T), rtol=1e-12, atol=1e-15
        )
