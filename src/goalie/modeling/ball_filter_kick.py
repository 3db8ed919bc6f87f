"""The ball filter's kick re-fit: the rolling hypothesis rebuilt from the last few percepts as a
change point, where the IMM misses a kick (docs/keeper-analysis.md §10, measured offline with
`scripts/ball_filter_replay.py`).

Why: the keeper's own motion shakes the percepts of a resting ball, and in about one `hard` shot
in eight the rolling hypothesis had become the likelier one before the kick. The kick's velocity
spread enters the rolling hypothesis only in proportion to the resting hypothesis's share, so its
velocity spread is then small, the kicked ball's percepts fall outside its gate as outliers, and
the track restarts only after `reinit_after_outliers` of them (0.1 s late, from a two-point
velocity). So the filter keeps its last `kick_refit_percepts` accepted percepts, and a percept
outside both hypotheses' gates is first offered to `kick_refit`: the ball at the resting
hypothesis's position up to kept percept j, kicked at an unknown time between percept j and
j + 1 (uniform: the track starts from the rest position in the interval's middle, with the
position spread of that uncertain start) with a velocity from the kick prior, then a rolling
Kalman filter over the percepts after j. The most likely j wins (the rest percepts' likelihood
under the rest position times the rolled ones' under the re-fitted track), and the kick is taken
if that beats the IMM's likelihood of the same percepts by `kick_glr_nats` (a generalised
likelihood-ratio change detector) and the re-fitted track explains the new percept (inside the
gate); else the percept is an outlier as before. That is the rolling filter the IMM would have
run had it known when the kick was. At the ordinary hand-over from resting to rolling the IMM's
own rolling hypothesis did as well as the re-fit on the replays (slightly better on clean
synthetic tracks: the rest anchor makes the first estimate swing more), so the re-fit is used
only where the IMM fails. A deflection of a rolling ball (a rebound off the keeper) is a kick
too.

Numpy here (the maths of `tests/modeling/kalman_reference.py`, through the compiled rolling
model and update of `ball_filter_kernels`): it runs only at gate failures."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from goalie.modeling import ball_filter_kernels as bk
from goalie.modeling.kalman import Array


@dataclass(frozen=True)
class KickRefitParams:
    """The re-fit's share of `BallFilterParams`."""

    kick_var_m2_s2: float
    """Variance of each kick velocity component (the kick prior), m^2/s^2."""
    spread_speed_m_s: float
    """The start spread of the kick's unknown time is this speed times dt / sqrt(12), m/s."""
    decel_m_s2: float
    """Rolling deceleration, m/s^2."""
    accel_noise_m2_s3: float
    """White acceleration noise of the rolling model, m^2/s^3."""
    glr_nats: float
    """The kick's least log-likelihood ratio against the IMM, nats."""
    gate_chi2: float
    """The new percept must lie within this squared Mahalanobis distance of the re-fit."""


def loglik2(nu: Array, s: Array) -> float:
    """log N(nu; 0, S) of a 2-vector (closed form); -inf for a singular S."""
    a, b, d = float(s[0, 0]), float(s[0, 1]), float(s[1, 1])
    det = a * d - b * b
    if not (det > 0.0 and math.isfinite(det)):
        return -math.inf
    n0, n1 = float(nu[0]), float(nu[1])
    d2 = (d * n0 * n0 - 2.0 * b * n0 * n1 + a * n1 * n1) / det
    return -0.5 * (d2 + math.log(det)) - math.log(2.0 * math.pi)


def logsumexp2(a: float, b: float) -> float:
    """log(e^a + e^b) without overflow."""
    top = max(a, b)
    if top == -math.inf:
        return -math.inf
    return top + math.log(math.exp(a - top) + math.exp(b - top))


def roll(
    x: Array, pm: Array, dt: float, decel_m_s2: float, accel_noise_m2_s3: float
) -> tuple[Array, Array]:
    """The rolling model's prediction of one hypothesis (x (4,), P (4, 4)) over `dt` seconds:
    the compiled rolling model and its Jacobian, white-acceleration process noise."""
    xp = np.empty(4)
    f = np.empty((4, 4))
    bk.rolling_predict(x, dt, decel_m_s2, xp, f)
    g = np.array([[dt**3 / 3.0, dt**2 / 2.0], [dt**2 / 2.0, dt]]) * accel_noise_m2_s3
    pp = f @ pm @ f.T + np.kron(g, np.eye(2))
    return xp, 0.5 * (pp + pp.T)


def kick_refit(
    pts: Sequence[tuple[float, Array, Array]],
    rest_pos: Array,
    rest_cov: Array,
    imm_ll: float,
    prm: KickRefitParams,
) -> tuple[Array, Array, float] | None:
    """The rolling hypothesis re-fitted as a kick from percepts `pts` (time s, position (2,),
    covariance (2, 2), odometry frame, oldest first, the newest last): (x (4,), P (4, 4), the
    newest percept's log-likelihood under it), or None when no kick beats `imm_ll` (the IMM's
    log-likelihood of `pts[1:]`) by `prm.glr_nats` or the best does not explain the newest
    percept. `rest_pos` / `rest_cov`: the resting hypothesis's position and its covariance after
    `pts[0]`; change point j (0 .. len - 2) puts the kick between percept j and j + 1."""
    best: tuple[float, Array, Array, float, float] | None = None
    rest_ll = 0.0
    for j in range(len(pts) - 1):
        if j > 0:  # percept j still at rest
            rest_ll += loglik2(pts[j][1] - rest_pos, rest_cov + pts[j][2])
        t_j, t_k = pts[j][0], pts[j + 1][0]
        half = 0.5 * (t_k - t_j)
        x = np.array([rest_pos[0], rest_pos[1], 0.0, 0.0])
        pm = np.zeros((4, 4))
        # the kick at an unknown time in (t_j, t_k]: from the interval's middle, with the spread
        # of a uniform start for a ball at `spread_speed_m_s` added to the rest position's
        pm[0:2, 0:2] = rest_cov + np.eye(2) * (prm.spread_speed_m_s * 2.0 * half) ** 2 / 12.0
        pm[2:4, 2:4] = np.eye(2) * prm.kick_var_m2_s2
        ll, last, tt, d2 = 0.0, 0.0, t_j + half, math.inf
        for tp, zp, rp in pts[j + 1 :]:
            x, pm = roll(x, pm, tp - tt, prm.decel_m_s2, prm.accel_noise_m2_s3)
            tt = tp
            xs, ps = x[None, :].copy(), pm[None, :, :].copy()
            d2 = bk.gate_d2(xs, ps, float(zp[0]), float(zp[1]), rp)
            lk = np.empty(1)
            bk.position_update(xs, ps, float(zp[0]), float(zp[1]), rp, lk)
            if not math.isfinite(lk[0]):
                break
            last = float(lk[0])
            ll += last
            x, pm = xs[0], ps[0]
        else:
            if best is None or rest_ll + ll > best[0]:
                best = (rest_ll + ll, x, pm, last, d2)
    if best is None or not all(map(math.isfinite, best[1])):
        return None
    total, x, pm, last, d2 = best
    if total - imm_ll < prm.glr_nats or d2 > prm.gate_chi2:
        return None  # no kick, or not one that explains the new percept (an outlier)
    return x, pm, last


def refit_from_kept(
    kept: Sequence[tuple[float, Array, Array, Array, Array, float]],
    t: float,
    z: Array,
    r: Array,
    imm_ll: float,
    prm: KickRefitParams,
) -> tuple[Array, Array, float] | None:
    """`kick_refit` on the filter's kept percepts (time, position, covariance, the resting
    hypothesis's position and covariance after it, the IMM's log-likelihood of it; oldest
    first) and the new percept (`z`, `r` at `t`, IMM log-likelihood `imm_ll`); None with fewer
    than two kept or the new percept not after them."""
    if len(kept) < 2 or not kept[-1][0] < t:
        return None
    pts = [(e[0], e[1], e[2]) for e in kept] + [(t, z, r)]
    total = sum(e[5] for e in kept[1:]) + imm_ll
    return kick_refit(pts, kept[0][3], kept[0][4], total, prm)
