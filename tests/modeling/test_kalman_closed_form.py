"""The closed-form small-matrix maths of the ball filter against numpy's general routines."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from goalie.modeling import kalman
from tests.modeling import kalman_reference as kref

finite = st.floats(-5.0, 5.0, allow_nan=False, allow_infinity=False)


def _spd2(a: float, b: float, c: float) -> np.ndarray:
    m = np.array([[a, b], [c, a * 0.5]])
    return m @ m.T + 1e-3 * np.eye(2)


def _reference_rolling(x: np.ndarray, dt: float, a: float) -> tuple[np.ndarray, np.ndarray]:
    """The general (numpy) formulation of the rolling model and its Jacobian."""
    px, py, vx, vy = x
    speed = math.hypot(vx, vy)
    f = np.eye(4)
    if speed < 1e-9 or a == 0.0:
        f[0, 2] = f[1, 3] = dt
        return np.array([px + vx * dt, py + vy * dt, vx, vy]), f
    u = np.array([vx, vy]) / speed
    perp = (np.eye(2) - np.outer(u, u)) / speed
    if speed > a * dt:
        d = speed * dt - 0.5 * a * dt * dt
        v_new = speed - a * dt
        f[0:2, 2:4] = d * perp + dt * np.outer(u, u)
        f[2:4, 2:4] = v_new * perp + np.outer(u, u)
        return np.concatenate([np.array([px, py]) + u * d, u * v_new]), f
    d = speed * speed / (2.0 * a)
    f[0:2, 2:4] = d * perp + (speed / a) * np.outer(u, u)
    f[2:4, 2:4] = 0.0
    return np.concatenate([np.array([px, py]) + u * d, np.zeros(2)]), f


@settings(max_examples=200, deadline=None)
@given(finite, finite, finite, finite, finite)
def test_mahalanobis_and_likelihood_match_numpy(
    a: float, b: float, c: float, n0: float, n1: float
) -> None:
    s = _spd2(a, b, c)
    nu = np.array([n0, n1])
    ref_d2 = float(nu @ np.linalg.solve(s, nu))
    assert kref.mahalanobis2(nu, s) == pytest.approx(ref_d2, rel=1e-7, abs=1e-9)
    _, logdet = np.linalg.slogdet(s)
    ref_ll = -0.5 * (ref_d2 + float(logdet) + 2 * math.log(2 * math.pi))
    assert kref.log_likelihood(nu, s) == pytest.approx(ref_ll, rel=1e-7, abs=1e-7)
    inv = kref.inv2(s)
    assert inv is not None
    np.testing.assert_allclose(inv @ s, np.eye(2), atol=1e-6)


def test_singular_innovation_is_not_a_likelihood() -> None:
    s = np.array([[1.0, 1.0], [1.0, 1.0]])
    assert kref.inv2(s) is None
    assert kref.log_likelihood(np.array([0.1, 0.2]), s) == -math.inf


@settings(max_examples=100, deadline=None)
@given(finite, finite, finite, finite)
def test_update_matches_the_general_solve(a: float, b: float, z0: float, z1: float) -> None:
    rng = np.random.default_rng(abs(int(a * 1000)) + 1)
    m = rng.standard_normal((4, 4))
    p = m @ m.T + 0.01 * np.eye(4)
    x = rng.standard_normal(4)
    h = np.hstack([np.eye(2), np.zeros((2, 2))])
    r = _spd2(a, b, 0.3)
    z = np.array([z0, z1])
    xn, pn = kref.update(x, p, z, h, r)
    s = h @ p @ h.T + r
    k = np.linalg.solve(s, h @ p).T
    ikh = np.eye(4) - k @ h
    ref_p = ikh @ p @ ikh.T + k @ r @ k.T
    np.testing.assert_allclose(xn, x + k @ (z - h @ x), rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(pn, 0.5 * (ref_p + ref_p.T), rtol=1e-9, atol=1e-9)


@settings(max_examples=300, deadline=None)
@given(
    finite,
    finite,
    st.floats(-3.0, 3.0),
    st.floats(-3.0, 3.0),
    st.floats(0.0, 0.5),
    st.floats(0.0, 1.0),
)
def test_rolling_model_matches_the_matrix_form(
    px: float, py: float, vx: float, vy: float, dt: float, a: float
) -> None:
    x = np.array([px, py, vx, vy])
    xp, f = kref.rolling_model(x, dt, a)
    ref_x, ref_f = _reference_rolling(x, dt, a)
    np.testing.assert_allclose(xp, ref_x, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(f, ref_f, rtol=1e-12, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(finite, finite, finite)
def test_sym2_eigenvalues_match_eigvalsh(a: float, b: float, d: float) -> None:
    w = np.linalg.eigvalsh(np.array([[a, b], [b, d]]))
    assert kalman.min_eig_sym2(a, b, d) == pytest.approx(w[0], abs=1e-9)
    assert kalman.max_eig_sym2(a, b, d) == pytest.approx(w[1], abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(st.floats(-3.2, 3.2), st.floats(0.0, 0.5), st.floats(-0.2, 0.2), st.floats(0.0, 0.5))
def test_measurement_covariance_in_the_odometry_frame(
    theta: float, sxx: float, sxy: float, syy: float
) -> None:
    from goalie.config import Settings
    from goalie.geometry.frames import Pose2D, RobotXY
    from goalie.modeling.ball_filter import BallFilter, BallFilterParams

    bf = BallFilter(Settings().load(BallFilterParams, BallFilter.NAME))
    bf._odometry.append((0.0, Pose2D(0.3, -0.2, theta)))
    out = bf._to_odometry(RobotXY(1.0, 0.5), ((sxx, sxy), (sxy, syy)), 0.0)
    assert out is not None
    # The general form: symmetrise, lift the smallest eigenvalue to the floor, rotate.
    floor = bf.params.min_measurement_sigma_m**2
    r = np.array([[sxx, sxy], [sxy, syy]])
    w = np.linalg.eigvalsh(r)
    # On the floor itself the two eigen-solvers' rounding decides whether to lift.
    assume(abs(w[0] - floor) > 1e-12)
    if w[0] < floor:
        r = r + np.eye(2) * (floor - min(w[0], 0.0))
    c, s = math.cos(theta), math.sin(theta)
    rot = np.array([[c, -s], [s, c]])
    np.testing.assert_allclose(out[1], rot @ r @ rot.T, rtol=1e-9, atol=1e-12)
