"""The numpy reference of the ball model's Kalman maths (predict, innovation, update, the
white-acceleration process noise and the rolling-friction motion model, FACTS §3: constant
deceleration along the velocity until the ball stops). The keeper runs the compiled kernels of
`goalie.modeling.ball_filter_kernels`; the tests hold them to this.

State layout: (x, y, vx, vy), metres and m/s."""

from __future__ import annotations

import math

import numpy as np

from goalie.modeling.kalman import Array


def predict(
    x: Array, p: Array, f: Array, q: Array, x_pred: Array | None = None
) -> tuple[Array, Array]:
    """Prediction step: x' = F x (or `x_pred` for a non-linear model whose Jacobian is F),
    P' = F P F^T + Q."""
    xp = f @ x if x_pred is None else x_pred
    pp = f @ p @ f.T + q
    return xp, 0.5 * (pp + pp.T)


def innovation(x: Array, p: Array, z: Array, h: Array, r: Array) -> tuple[Array, Array]:
    """Innovation z - H x and its covariance S = H P H^T + R."""
    return z - h @ x, h @ p @ h.T + r


def inv2(s: Array) -> Array | None:
    """Closed-form inverse of a 2x2 matrix (the ball filter's innovation covariance); None if
    singular or not finite. Cheaper than numpy.linalg on matrices this small."""
    a, b, c, d = s.ravel().tolist()
    det = a * d - b * c
    if not (det != 0.0 and math.isfinite(det)):
        return None
    return np.array([[d / det, -b / det], [-c / det, a / det]])


def mahalanobis2(nu: Array, s: Array) -> float:
    """Squared Mahalanobis distance nu^T S^-1 nu."""
    if s.shape == (2, 2):
        a, b, c, d = s.ravel().tolist()
        det = a * d - b * c
        if det != 0.0 and math.isfinite(det):
            n0, n1 = nu.tolist()
            # nu^T adj(S) nu / det(S)
            return float((d * n0 * n0 - (b + c) * n0 * n1 + a * n1 * n1) / det)
    return float(nu @ np.linalg.solve(s, nu))


def log_likelihood(nu: Array, s: Array) -> float:
    """log N(nu; 0, S)."""
    k = int(nu.shape[0])
    if s.shape == (2, 2):
        a, b, c, d = s.ravel().tolist()
        det = a * d - b * c
        if not det > 0.0:
            return -math.inf
        logdet = math.log(det)
    else:
        sign, ld = np.linalg.slogdet(s)
        if sign <= 0:
            return -math.inf
        logdet = float(ld)
    return -0.5 * (mahalanobis2(nu, s) + logdet + k * math.log(2.0 * math.pi))


def update(x: Array, p: Array, z: Array, h: Array, r: Array) -> tuple[Array, Array]:
    """Measurement update (Joseph form, stays symmetric positive definite)."""
    nu, s = innovation(x, p, z, h, r)
    s_inv = inv2(s) if s.shape == (2, 2) else None
    k = (s_inv @ (h @ p)).T if s_inv is not None else np.linalg.solve(s, h @ p).T
    xn = x + k @ nu
    ikh = np.eye(p.shape[0]) - k @ h
    pn = ikh @ p @ ikh.T + k @ r @ k.T
    return xn, 0.5 * (pn + pn.T)


def white_accel_q(dt: float, q_m2_s3: float) -> Array:
    """Process noise of a 2-D constant-velocity model driven by white acceleration with spectral
    density q (m^2/s^3), for the state (x, y, vx, vy)."""
    a, b, c = dt**3 / 3.0, dt**2 / 2.0, dt
    return q_m2_s3 * np.array(
        [[a, 0, b, 0], [0, a, 0, b], [b, 0, c, 0], [0, b, 0, c]], dtype=np.float64
    )


def rolling_model(x: Array, dt: float, decel_m_s2: float) -> tuple[Array, Array]:
    """A ball rolling with constant deceleration `decel_m_s2` along its velocity for `dt`
    seconds, stopping when its speed reaches zero (FACTS §3: s(t) = v t - a t^2 / 2).

    Returns the predicted state and the Jacobian d x' / d x (closed form in floats: the
    matrices are too small for numpy to pay off)."""
    px, py, vx, vy = x.tolist()
    speed = math.hypot(vx, vy)
    a = max(decel_m_s2, 0.0)
    if speed < 1e-9 or a == 0.0:
        f = np.array(
            [[1.0, 0.0, dt, 0.0], [0.0, 1.0, 0.0, dt], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
        )
        return np.array([px + vx * dt, py + vy * dt, vx, vy]), f
    ux, uy = vx / speed, vy / speed
    # u u^T and d u / d v = (I - u u^T) / speed
    uxx, uxy, uyy = ux * ux, ux * uy, uy * uy
    pxx, pxy, pyy = (1.0 - uxx) / speed, -uxy / speed, (1.0 - uyy) / speed
    if speed > a * dt:  # still rolling at the end of dt
        d = speed * dt - 0.5 * a * dt * dt
        v_new = speed - a * dt
        state = [px + ux * d, py + uy * d, ux * v_new, uy * v_new]
        # d(u d)/dv = d * du/dv + u (du/dspeed)^T, with d d/d speed = dt; d speed/dv = u^T.
        b_xx, b_xy, b_yy = d * pxx + dt * uxx, d * pxy + dt * uxy, d * pyy + dt * uyy
        c_xx, c_xy, c_yy = v_new * pxx + uxx, v_new * pxy + uxy, v_new * pyy + uyy
    else:  # stops within dt, after rolling v^2 / (2a)
        d = speed * speed / (2.0 * a)
        k = speed / a
        state = [px + ux * d, py + uy * d, 0.0, 0.0]
        b_xx, b_xy, b_yy = d * pxx + k * uxx, d * pxy + k * uxy, d * pyy + k * uyy
        c_xx = c_xy = c_yy = 0.0
    f = np.array(
        [
            [1.0, 0.0, b_xx, b_xy],
            [0.0, 1.0, b_xy, b_yy],
            [0.0, 0.0, c_xx, c_xy],
            [0.0, 0.0, c_xy, c_yy],
        ]
    )
    return np.array(state), f
