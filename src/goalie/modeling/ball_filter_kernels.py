"""The ball filter's IMM steps, compiled (`goalie.jit`): mixing and prediction of both
hypotheses, gating, and the measurement update, on stacked arrays x (2, 4) and P (2, 4, 4)
(hypothesis 0 rolling, 1 resting; state (x, y, vx, vy), metres and m/s).

The maths is that of the numpy reference in the tests, `tests/modeling/kalman_reference.py`
(rolling model with its Jacobian, white-acceleration process noise, Joseph-form update with
H = [I 0]), written out for 4x4 matrices: numpy's per-call overhead on matrices this small was
most of the filter's time. The tests hold these kernels to that reference."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from goalie.jit import njit

F64 = NDArray[np.float64]


@njit
def _mul4(a: F64, b: F64, out: F64) -> None:
    """out = a @ b for 4 x 4 matrices."""
    for r in range(4):
        for s in range(4):
            acc = 0.0
            for t in range(4):
                acc += a[r, t] * b[t, s]
            out[r, s] = acc


@njit
def _mul4_bt(a: F64, b: F64, out: F64) -> None:
    """out = a @ b^T for 4 x 4 matrices."""
    for r in range(4):
        for s in range(4):
            acc = 0.0
            for t in range(4):
                acc += a[r, t] * b[s, t]
            out[r, s] = acc


@njit
def imm_mixture(x: F64, p: F64, mu: F64, x_out: F64, p_out: F64) -> None:
    """The moment-matched mixture of both hypotheses with probabilities `mu`:
    x = sum mu_j x_j, P = sum mu_j (P_j + (x_j - x)(x_j - x)^T). Writes x_out (4,), p_out
    (4, 4). The filter's output (mixture mode) and, with the mixing weights, the IMM's mixing
    step."""
    for a in range(4):
        x_out[a] = mu[0] * x[0, a] + mu[1] * x[1, a]
    for a in range(4):
        for b in range(4):
            v = 0.0
            for j in range(2):
                v += mu[j] * (p[j, a, b] + (x[j, a] - x_out[a]) * (x[j, b] - x_out[b]))
            p_out[a, b] = v


@njit
def rolling_predict(x: F64, dt: float, decel_m_s2: float, xp: F64, f: F64) -> None:
    """The reference `rolling_model`: the rolled state into `xp` (4,), its Jacobian into `f`
    (4, 4)."""
    px, py, vx, vy = x[0], x[1], x[2], x[3]
    speed = math.hypot(vx, vy)
    a = max(decel_m_s2, 0.0)
    for i in range(4):
        for j in range(4):
            f[i, j] = 1.0 if i == j else 0.0
    if speed < 1e-9 or a == 0.0:
        f[0, 2] = dt
        f[1, 3] = dt
        xp[0] = px + vx * dt
        xp[1] = py + vy * dt
        xp[2] = vx
        xp[3] = vy
        return
    ux, uy = vx / speed, vy / speed
    uxx, uxy, uyy = ux * ux, ux * uy, uy * uy
    pxx, pxy, pyy = (1.0 - uxx) / speed, -uxy / speed, (1.0 - uyy) / speed
    if speed > a * dt:
        d = speed * dt - 0.5 * a * dt * dt
        v_new = speed - a * dt
        xp[0] = px + ux * d
        xp[1] = py + uy * d
        xp[2] = ux * v_new
        xp[3] = uy * v_new
        b_xx, b_xy, b_yy = d * pxx + dt * uxx, d * pxy + dt * uxy, d * pyy + dt * uyy
        c_xx, c_xy, c_yy = v_new * pxx + uxx, v_new * pxy + uxy, v_new * pyy + uyy
    else:
        d = speed * speed / (2.0 * a)
        k = speed / a
        xp[0] = px + ux * d
        xp[1] = py + uy * d
        xp[2] = 0.0
        xp[3] = 0.0
        b_xx, b_xy, b_yy = d * pxx + k * uxx, d * pxy + k * uxy, d * pyy + k * uyy
        c_xx = c_xy = c_yy = 0.0
    f[0, 2], f[0, 3], f[1, 2], f[1, 3] = b_xx, b_xy, b_xy, b_yy
    f[2, 2], f[2, 3], f[3, 2], f[3, 3] = c_xx, c_xy, c_xy, c_yy


@njit
def imm_predict(
    x: F64,
    p: F64,
    mu: F64,
    dt: float,
    decel_m_s2: float,
    rolling_accel_noise: float,
    kick_var: float,
    resting_pos_noise: float,
    resting_vel_var: float,
    p_rest_to_roll: float,
    p_roll_to_rest: float,
    p_roll_to_rest_fast: float,
    stop_speed_m_s: float,
    reference_cycle_s: float,
    xo: F64,
    po: F64,
    c: F64,
) -> None:
    """IMM mixing and prediction over `dt` seconds: the predicted hypotheses into `xo` (2, 4)
    and `po` (2, 4, 4), the predicted model probabilities (unnormalised) into `c` (2,).

    A slow rolling ball may come to rest by friction, a fast one only when something stops it;
    the rolling hypothesis gets a velocity impulse (the kick) in proportion to its share from
    the resting one."""
    k = max(dt, 0.0) / reference_cycle_s
    slow = math.hypot(x[0, 2], x[0, 3]) < stop_speed_m_s
    b0 = p_roll_to_rest if slow else p_roll_to_rest_fast
    a = 1.0 - (1.0 - p_rest_to_roll) ** k
    b = 1.0 - (1.0 - b0) ** k
    # pi[i, j]: from model i to model j
    pi = np.empty((2, 2))
    pi[0, 0], pi[0, 1], pi[1, 0], pi[1, 1] = 1.0 - b, b, a, 1.0 - a
    for j in range(2):
        c[j] = max(pi[0, j] * mu[0] + pi[1, j] * mu[1], 1e-12)
    x0 = np.empty(4)
    p0 = np.empty((4, 4))
    xp = np.empty(4)
    f = np.empty((4, 4))
    fp = np.empty((4, 4))
    w = np.empty(2)
    for j in range(2):
        w[0] = pi[0, j] * mu[0] / c[j]
        w[1] = pi[1, j] * mu[1] / c[j]
        imm_mixture(x, p, w, x0, p0)
        if j == 0:
            rolling_predict(x0, dt, decel_m_s2, xp, f)
            for r in range(4):
                xo[0, r] = xp[r]
            # F P F^T
            _mul4(f, p0, fp)
            _mul4_bt(fp, f, po[0])
            # white acceleration noise plus the kick's G G^T, G = [dt I; I]
            qa = rolling_accel_noise * dt**3 / 3.0
            qb = rolling_accel_noise * dt**2 / 2.0
            qc = rolling_accel_noise * dt
            kv = w[1] * kick_var
            for i in range(2):
                po[0, i, i] += qa + kv * dt * dt
                po[0, i, i + 2] += qb + kv * dt
                po[0, i + 2, i] += qb + kv * dt
                po[0, i + 2, i + 2] += qc + kv
        else:
            for r in range(4):
                for s in range(4):
                    po[1, r, s] = p0[r, s] if (r < 2 and s < 2) else 0.0
            po[1, 0, 0] += resting_pos_noise * dt
            po[1, 1, 1] += resting_pos_noise * dt
            po[1, 2, 2] += resting_vel_var
            po[1, 3, 3] += resting_vel_var
            xo[1, 0] = x0[0]
            xo[1, 1] = x0[1]
            xo[1, 2] = 0.0
            xo[1, 3] = 0.0
        for r in range(4):
            for s in range(r + 1, 4):
                m = 0.5 * (po[j, r, s] + po[j, s, r])
                po[j, r, s] = m
                po[j, s, r] = m


@njit
def _innovation(
    x: F64, p: F64, j: int, z0: float, z1: float, r: F64
) -> tuple[float, float, float, float, float, float, float]:
    """Hypothesis j's innovation (n0, n1) for the position (z0, z1), its covariance
    S = P[:2, :2] + R as (a, b, c, d) row by row, and det S."""
    n0 = z0 - x[j, 0]
    n1 = z1 - x[j, 1]
    a = p[j, 0, 0] + r[0, 0]
    b = p[j, 0, 1] + r[0, 1]
    c = p[j, 1, 0] + r[1, 0]
    d = p[j, 1, 1] + r[1, 1]
    return n0, n1, a, b, c, d, a * d - b * c


@njit
def gate_d2(x: F64, p: F64, z0: float, z1: float, r: F64) -> float:
    """The smallest squared Mahalanobis distance of the position measurement (z0, z1) with
    covariance `r` (2, 2) over the hypotheses; inf where an innovation covariance is singular."""
    best = math.inf
    for j in range(x.shape[0]):
        n0, n1, a, b, c, d, det = _innovation(x, p, j, z0, z1, r)
        if det != 0.0 and math.isfinite(det):
            best = min(best, (d * n0 * n0 - (b + c) * n0 * n1 + a * n1 * n1) / det)
    return best


@njit
def position_update(x: F64, p: F64, z0: float, z1: float, r: F64, loglik: F64) -> None:
    """Measurement update of every hypothesis (rows of `x`, `p`, in place) with the position
    (z0, z1) of covariance `r`, H = [I 0], Joseph form; each hypothesis's log-likelihood of the
    measurement into `loglik` (-inf for a singular innovation covariance, then no update)."""
    k = np.empty((4, 2))
    ikh = np.empty((4, 4))
    tmp = np.empty((4, 4))
    pn = np.empty((4, 4))
    for j in range(x.shape[0]):
        n0, n1, a, b, c, d, det = _innovation(x, p, j, z0, z1, r)
        if not (det > 0.0 and math.isfinite(det)):
            loglik[j] = -math.inf
            continue
        d2 = (d * n0 * n0 - (b + c) * n0 * n1 + a * n1 * n1) / det
        loglik[j] = -0.5 * (d2 + math.log(det) + 2.0 * math.log(2.0 * math.pi))
        # K = P H^T S^-1: rows of P's first two columns times S^-1
        i00, i01, i10, i11 = d / det, -b / det, -c / det, a / det
        for row in range(4):
            h0 = p[j, row, 0]
            h1 = p[j, row, 1]
            k[row, 0] = h0 * i00 + h1 * i10
            k[row, 1] = h0 * i01 + h1 * i11
        for row in range(4):
            x[j, row] += k[row, 0] * n0 + k[row, 1] * n1
        # (I - K H) P (I - K H)^T + K R K^T
        for row in range(4):
            for col in range(4):
                ikh[row, col] = (1.0 if row == col else 0.0) - (k[row, col] if col < 2 else 0.0)
        _mul4(ikh, p[j], tmp)
        _mul4_bt(tmp, ikh, pn)
        for row in range(4):
            kr0 = k[row, 0] * r[0, 0] + k[row, 1] * r[1, 0]
            kr1 = k[row, 0] * r[0, 1] + k[row, 1] * r[1, 1]
            for col in range(4):
                pn[row, col] = pn[row, col] + kr0 * k[col, 0] + kr1 * k[col, 1]
        for row in range(4):
            for col in range(4):
                p[j, row, col] = 0.5 * (pn[row, col] + pn[col, row])
