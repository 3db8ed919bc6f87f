"""The particle filter's per-particle loops, compiled (`goalie.jit`): the motion update, the
sensor model summed over a cycle's percepts, and the weighted pose statistics.

Each computes exactly what its numpy reference in `models.py` computes (`sample_motion`,
`association_chi2` + `log_likelihood_terms` summed over percepts, `weighted_pose_stats`) in one
pass over the particles instead of dozens of small array operations: with 500 particles and ~10
percepts per cycle, numpy's per-call overhead was most of the filter's time. The tests hold
each kernel to its reference."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from goalie.jit import njit

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]

_TWO_PI = 2.0 * math.pi


@njit
def _wrap(a: float) -> float:
    return (a + math.pi) % _TWO_PI - math.pi


@njit
def sample_motion_kernel(
    particles: F64,
    dx: float,
    dy: float,
    dth: float,
    s_xy: float,
    s_yy: float,
    s_th: float,
    z: F64,
    out: F64,
) -> None:
    """`models.sample_motion` with its Gaussian draws `z` (n, 3) given: each particle moves by
    (dx + z0 s_xy, dy + z1 s_yy) in its own frame and turns by dth + z2 s_th; into `out`."""
    for i in range(particles.shape[0]):
        th = particles[i, 2]
        c = math.cos(th)
        s = math.sin(th)
        mx = dx + z[i, 0] * s_xy
        my = dy + z[i, 1] * s_yy
        out[i, 0] = particles[i, 0] + c * mx - s * my
        out[i, 1] = particles[i, 1] + s * mx + c * my
        out[i, 2] = _wrap(th + dth + z[i, 2] * s_th)


@njit
def sensor_log_likelihood_kernel(
    particles: F64,
    group: I64,
    obs_x: F64,
    obs_y: F64,
    dist: F64,
    ux: F64,
    uy: F64,
    inv_var_rel: F64,
    inv_var_bearing: F64,
    orientation: F64,
    inv_var_orientation: F64,
    orientation_k: F64,
    side: I64,
    lm_x: F64,
    lm_y: F64,
    lm_orientation: F64,
    lm_side: I64,
    nearest: NDArray[np.int16],
    grid_x0: float,
    grid_y0: float,
    inv_cell: float,
    nx: int,
    ny: int,
    min_map_distance_m: float,
    outlier_prob: float,
    orientation_outlier_prob: float,
    gate_chi2: float,
    side_mismatch_factor: float,
    side_none: int,
    out: F64,
) -> None:
    """Per particle, the sum over percepts of the robust log-likelihood of
    `models.log_likelihood_terms` for the association of `models.association_chi2` (the
    nearest landmark of the percept's group through the map's Voronoi grid `nearest`, flat
    (groups * nx * ny)); into `out` (P,)."""
    d_min2 = min_map_distance_m * min_map_distance_m
    for i in range(particles.shape[0]):
        px = particles[i, 0]
        py = particles[i, 1]
        th = particles[i, 2]
        c = math.cos(th)
        s = math.sin(th)
        acc = 0.0
        for j in range(group.shape[0]):
            ox = obs_x[j]
            oy = obs_y[j]
            fx = px + c * ox - s * oy
            fy = py + s * ox + c * oy
            ix = int((fx - grid_x0) * inv_cell)
            iy = int((fy - grid_y0) * inv_cell)
            ix = min(max(ix, 0), nx - 1)
            iy = min(max(iy, 0), ny - 1)
            m = nearest[(group[j] * nx + ix) * ny + iy]
            ddx = lm_x[m] - px
            ddy = lm_y[m] - py
            rx = c * ddx + s * ddy
            ry = c * ddy - s * ddx
            inv_d = 1.0 / math.sqrt(max(rx * rx + ry * ry, d_min2))
            e_rel = 1.0 - dist[j] * inv_d
            cos_b = (ux[j] * rx + uy[j] * ry) * inv_d
            chi2 = e_rel * e_rel * inv_var_rel[j] + (2.0 - 2.0 * cos_b) * inv_var_bearing[j]
            lik = 0.0 if chi2 >= gate_chi2 else math.exp(-0.5 * chi2)
            if inv_var_orientation[j] > 0.0:
                k = orientation_k[j]
                err = k * (orientation[j] - lm_orientation[m] + th)
                chi2_o = (2.0 - 2.0 * math.cos(err)) * (inv_var_orientation[j] / (k * k))
                lik *= orientation_outlier_prob + (1.0 - orientation_outlier_prob) * math.exp(
                    -0.5 * chi2_o
                )
            if side[j] != side_none and lm_side[m] != side[j]:
                lik *= side_mismatch_factor
            acc += math.log(outlier_prob + (1.0 - outlier_prob) * lik)
        out[i] = acc


@njit
def weighted_pose_stats_kernel(
    particles: F64, weights: F64, cov: F64
) -> tuple[float, float, float]:
    """`models.weighted_pose_stats`: the weighted mean (x, y, circular theta) returned, the
    weighted covariance into `cov` (3, 3)."""
    n = particles.shape[0]
    total = 0.0
    for i in range(n):
        total += weights[i]
    inv = 1.0 / max(total, 1e-300)
    mx = my = ss = cs = 0.0
    for i in range(n):
        w = weights[i] * inv
        mx += w * particles[i, 0]
        my += w * particles[i, 1]
        ss += w * math.sin(particles[i, 2])
        cs += w * math.cos(particles[i, 2])
    mt = math.atan2(ss, cs)
    for a in range(3):
        for b in range(3):
            cov[a, b] = 0.0
    for i in range(n):
        w = weights[i] * inv
        d0 = particles[i, 0] - mx
        d1 = particles[i, 1] - my
        d2 = _wrap(particles[i, 2] - mt)
        cov[0, 0] += w * d0 * d0
        cov[0, 1] += w * d0 * d1
        cov[0, 2] += w * d0 * d2
        cov[1, 1] += w * d1 * d1
        cov[1, 2] += w * d1 * d2
        cov[2, 2] += w * d2 * d2
    cov[1, 0] = cov[0, 1]
    cov[2, 0] = cov[0, 2]
    cov[2, 1] = cov[1, 2]
    return mx, my, mt


@njit
def weight_update_kernel(
    weights: F64,
    ll: F64,
    particles: F64,
    n_obs: int,
    half_x: float,
    half_y: float,
    max_x: float,
    log_outside: float,
    out: F64,
) -> tuple[float, float, float]:
    """The sensor update of the weights: w' ~ w exp(ll) times exp(`log_outside`) for a particle
    off the carpet (|x| > half_x or |y| > half_y) or beyond `max_x`, normalised, into `out`.
    Returns the weighted mean log-likelihood, the weighted mean per-percept likelihood
    (exp(ll / n_obs), for w_slow and w_fast) and the effective sample size of `out`."""
    n = weights.shape[0]
    mean_ll = 0.0
    w_avg = 0.0
    top = -math.inf
    for i in range(n):
        w = weights[i]
        mean_ll += w * ll[i]
        w_avg += w * math.exp(ll[i] / n_obs)
        x = particles[i, 0]
        ok = abs(x) <= half_x and abs(particles[i, 1]) <= half_y and x <= max_x
        lw = math.log(max(w, 1e-300)) + ll[i] + (0.0 if ok else log_outside)
        out[i] = lw
        top = max(top, lw)
    total = 0.0
    for i in range(n):
        out[i] = math.exp(out[i] - top)
        total += out[i]
    sq = 0.0
    for i in range(n):
        out[i] /= total
        sq += out[i] * out[i]
    return mean_ll, w_avg, 1.0 / sq
