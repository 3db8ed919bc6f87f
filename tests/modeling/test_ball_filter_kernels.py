"""The compiled IMM steps of the ball filter against the `kalman.py` maths they implement."""

import math

import numpy as np
import pytest

from goalie.modeling import ball_filter_kernels as bk
from goalie.modeling import kalman
from tests.modeling import kalman_reference as kref

H = np.hstack([np.eye(2), np.zeros((2, 2))])


def _spd(rng: np.random.Generator, n: int, scale: float) -> np.ndarray:
    a = rng.normal(0, scale, (n, n))
    return a @ a.T + scale * scale * np.eye(n)


def _reference_predict(x, p, mu, dt, prm):
    """IMM mixing and prediction written with the numpy reference (kalman_reference.py)."""
    (decel, q_roll, kick_var, rest_q, rest_vv, p_rr, p_rs, p_rs_fast, stop, ref) = prm
    k = max(dt, 0.0) / ref
    b0 = p_rs if math.hypot(*x[0, 2:4]) < stop else p_rs_fast
    a, b = 1 - (1 - p_rr) ** k, 1 - (1 - b0) ** k
    pi = np.array([[1 - b, b], [a, 1 - a]])
    c = np.maximum(pi.T @ mu, 1e-12)
    xo, po = np.zeros((2, 4)), np.zeros((2, 4, 4))
    for j in (0, 1):
        w = pi[:, j] * mu / c[j]
        x0 = w[0] * x[0] + w[1] * x[1]
        p0 = sum(w[i] * (p[i] + np.outer(x[i] - x0, x[i] - x0)) for i in (0, 1))
        if j == 0:
            xp, f = kref.rolling_model(x0, dt, decel)
            g = np.vstack([dt * np.eye(2), np.eye(2)])
            q = kref.white_accel_q(dt, q_roll) + w[1] * kick_var * g @ g.T
            xo[0], po[0] = kref.predict(x0, p0, f, q, xp)
        else:
            xo[1] = x0 * np.array([1.0, 1.0, 0.0, 0.0])
            pp = np.zeros((4, 4))
            pp[:2, :2] = p0[:2, :2]
            po[1] = pp + np.diag([rest_q * dt, rest_q * dt, rest_vv, rest_vv])
    return xo, po, c


@pytest.mark.parametrize("seed", range(6))
def test_imm_predict_matches_the_kalman_functions(seed: int) -> None:
    rng = np.random.default_rng(seed)
    x = rng.normal(0, 1.0, (2, 4))
    if seed % 2:
        x[0, 2:4] *= 0.05  # a slow ball: it may stop within dt
    p = np.stack([_spd(rng, 4, 0.2), _spd(rng, 4, 0.1)])
    mu = np.array([0.3, 0.7])
    dt = [0.033, 0.1, 0.5, 1.0, 0.0, 0.066][seed]
    prm = (0.3, 0.005, 2.25, 1e-4, 4e-4, 0.02, 0.01, 1e-6, 0.15, 1 / 30)
    xo, po, c = np.empty((2, 4)), np.empty((2, 4, 4)), np.empty(2)
    bk.imm_predict(x, p, mu, dt, *prm, xo, po, c)
    rx, rp, rc = _reference_predict(x, p, mu, dt, prm)
    np.testing.assert_allclose(xo, rx, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(po, rp, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(c, rc, rtol=1e-12)
    assert np.allclose(po, np.transpose(po, (0, 2, 1)))


def test_position_update_and_gate_match_the_kalman_functions() -> None:
    rng = np.random.default_rng(7)
    x = rng.normal(0, 1.0, (2, 4))
    p = np.stack([_spd(rng, 4, 0.3), _spd(rng, 4, 0.2)])
    z, r = np.array([0.4, -0.2]), _spd(rng, 2, 0.05)
    d2 = bk.gate_d2(x, p, float(z[0]), float(z[1]), r)
    ref_d2 = min(kref.mahalanobis2(*kref.innovation(x[j], p[j], z, H, r)) for j in (0, 1))
    assert d2 == pytest.approx(ref_d2, rel=1e-12)
    xs, ps, lik = x.copy(), p.copy(), np.empty(2)
    bk.position_update(xs, ps, float(z[0]), float(z[1]), r, lik)
    for j in (0, 1):
        nu, s = kref.innovation(x[j], p[j], z, H, r)
        assert lik[j] == pytest.approx(kref.log_likelihood(nu, s), rel=1e-12)
        rx, rp = kref.update(x[j], p[j], z, H, r)
        np.testing.assert_allclose(xs[j], rx, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(ps[j], rp, rtol=1e-9, atol=1e-12)
    # the update pulls the position towards the measurement and shrinks its variance
    assert np.all(np.linalg.norm(xs[:, :2] - z, axis=1) < np.linalg.norm(x[:, :2] - z, axis=1))
    assert np.all(ps[:, 0, 0] < p[:, 0, 0])


def test_singular_innovation_gives_no_update() -> None:
    x, p = np.zeros((2, 4)), np.zeros((2, 4, 4))
    lik = np.empty(2)
    bk.position_update(x, p, 1.0, 1.0, np.zeros((2, 2)), lik)
    assert np.all(np.isneginf(lik)) and np.all(x == 0.0)
    assert bk.gate_d2(x, p, 1.0, 1.0, np.zeros((2, 2))) == math.inf


@pytest.mark.parametrize("seed", range(4))
def test_imm_mixture_and_float_rotation_match_the_matrix_forms(seed: int) -> None:
    rng = np.random.default_rng(seed)
    x = rng.normal(0, 1, (2, 4))
    p = np.stack([_spd(rng, 4, 0.2), _spd(rng, 4, 0.1)])
    w = rng.uniform(0.05, 1.0)
    mu = np.array([w, 1 - w])
    xo, po = np.empty(4), np.empty((4, 4))
    bk.imm_mixture(x, p, mu, xo, po)
    x_ref = mu[0] * x[0] + mu[1] * x[1]
    p_ref = sum(mu[j] * (p[j] + np.outer(x[j] - x_ref, x[j] - x_ref)) for j in (0, 1))
    np.testing.assert_allclose(xo, x_ref, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(po, p_ref, rtol=1e-12, atol=1e-15)
    th = float(rng.uniform(-math.pi, math.pi))
    c, s = math.cos(th), math.sin(th)
    r = np.kron(np.eye(2), np.array([[c, -s], [s, c]]))
    np.testing.assert_allclose(kalman.rotate_cov4(po.tolist(), th), r @ po @ r.T, atol=1e-14)


def test_the_kick_refits_rolling_prediction_is_the_reference():
    """`ball_filter_kick.roll` (the kick re-fit's one-hypothesis prediction, numpy) is the
    reference rolling model with white-acceleration noise."""
    from goalie.modeling.ball_filter_kick import roll

    rng = np.random.default_rng(4)
    for _ in range(20):
        x = np.array([*rng.normal(0, 2, 2), *rng.normal(0, 1.5, 2)])
        p = _spd(rng, 4, 0.3)
        dt = float(rng.uniform(0.0, 0.5))
        xp, f = kref.rolling_model(x, dt, 0.3)
        want = kref.predict(x, p, f, kref.white_accel_q(dt, 0.005), xp)
        got = roll(x, p, dt, 0.3, 0.005)
        np.testing.assert_allclose(got[0], want[0], atol=1e-12)
        np.testing.assert_allclose(got[1], want[1], atol=1e-12)
