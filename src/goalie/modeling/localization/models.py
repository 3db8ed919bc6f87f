"""The particle filter's maths as pure functions over numpy arrays (thesis §4.2.2–§4.2.6).

Particles are an (P, 3) array of field-frame poses (x m, y m, theta rad); weights an (P,) array
summing to 1. Nothing here keeps state; `mcl.MonteCarloLocalization` does.

Sensor model (§4.2.4; the thesis's formula is garbled, this is what it means). For a particle
and a percept associated with map landmark m, let (d_obs, b_obs) be the percept's range and
bearing in the robot frame and (d_map, b_map) those of m seen from the particle. Then

    p(z | x) = N(1 - d_obs / d_map; 0, sigma_rel) * N(e_b; 0, sigma_b) [* N(e_o; 0, sigma_o)]

with the bearing error measured as the chord e_b = 2 sin((b_obs - b_map) / 2) (equal to the
angle within 0.5 % below 20 degrees, wrap-free and cheap: e_b^2 = 2 - 2 cos(b_obs - b_map) is a
dot product of unit vectors), and for L/T/X percepts with an orientation the same chord on the
orientation error in units of the landmark's period (X is defined modulo pi/2). The relative
distance error makes the distance term scale-free: ground projection errors grow with distance,
so a 20 cm error at 4 m counts as much as 5 cm at 1 m. Each percept's sigmas come from its
covariance (`observations.py`).

Landmark hypothesis (§4.2.2): each percept is associated, per particle, with the landmark of its
own type (L, T, X, post, penalty mark) that fits best — the nearest landmark of the
group to where the particle puts the percept on the field (the thesis's rule), looked up in a
precomputed Voronoi grid. Outliers are gated: beyond `gate_chi2` the percept counts as clutter,
and every percept's likelihood is mixed with a clutter floor (`log_likelihood_terms`),

    l = outlier_prob + (1 - outlier_prob) * exp(-chi^2 / 2),

so one false corner cannot wipe out a correct particle; the orientation part has a floor of
its own, so a wrong corner orientation weakens a percept instead of vetoing it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import NDArray

from goalie.fast_init import fast_init
from goalie.modeling.localization import kernels
from goalie.modeling.localization.landmark_map import (
    GROUP_NAMES,
    ORIENTATION_PERIOD_RAD,
    SIDE_NONE,
    LandmarkMap,
)
from goalie.modeling.localization.observations import Observations

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]

MIN_MAP_DISTANCE_M = 0.05
"""d_map is clipped here so the relative error stays finite for a landmark under the feet."""


def wrap(a: F64) -> F64:
    """Angles wrapped to [-pi, pi)."""
    return np.asarray((a + np.pi) % (2.0 * np.pi) - np.pi, dtype=np.float64)


# --- odometry model (§4.2.5) ------------------------------------------------------------------
@dataclass(frozen=True)
class MotionModelParams:
    """Noise of the motion update, proportional to the motion (plus a slow diffusion in time).

    Standard deviations of the odometry delta's components (robot frame of the previous pose)."""

    trans_sigma_per_m: float
    """Per metre moved, on each of dx and dy."""
    trans_sigma_per_rad: float
    """Translation noise (metres) per radian turned."""
    rot_sigma_per_rad: float
    """Heading noise per radian turned (rad / rad)."""
    rot_sigma_per_m: float
    """Heading noise per metre moved (rad / m)."""
    diffusion_xy_m_per_sqrt_s: float
    """Position random walk when standing (m / sqrt(s)): uncertainty grows without percepts."""
    diffusion_theta_rad_per_sqrt_s: float
    """Heading random walk (rad / sqrt(s))."""


def motion_sigmas(
    delta: tuple[float, float, float], dt_s: float, params: MotionModelParams
) -> tuple[float, float, float]:
    """Standard deviations (dx m, dy m, dtheta rad) of the noise added to an odometry delta."""
    dx, dy, dth = delta
    dist = math.hypot(dx, dy)
    rot = abs(dth)
    dt = max(dt_s, 0.0)
    s_xy = (
        params.trans_sigma_per_m * dist
        + params.trans_sigma_per_rad * rot
        + params.diffusion_xy_m_per_sqrt_s * math.sqrt(dt)
    )
    s_th = (
        params.rot_sigma_per_rad * rot
        + params.rot_sigma_per_m * dist
        + params.diffusion_theta_rad_per_sqrt_s * math.sqrt(dt)
    )
    return s_xy, s_xy, s_th


def sample_motion(
    particles: F64,
    delta: tuple[float, float, float],
    sigmas: tuple[float, float, float],
    rng: np.random.Generator,
) -> F64:
    """Move every particle by the odometry delta (dx, dy, dtheta in its own previous frame) plus
    independent Gaussian noise with standard deviations `sigmas`; returns a new array."""
    z = rng.standard_normal((particles.shape[0], 3))
    out = np.empty_like(particles)
    kernels.sample_motion_kernel(
        np.ascontiguousarray(particles, dtype=np.float64),
        float(delta[0]),
        float(delta[1]),
        float(delta[2]),
        float(sigmas[0]),
        float(sigmas[1]),
        float(sigmas[2]),
        z,
        out,
    )
    return out


# --- sensor model (§4.2.2, §4.2.4) ---------------------------------------------------------
def gaussian_likelihood(
    d_obs: float, d_map: float, bearing_err_rad: float, sigma_rel: float, sigma_b: float
) -> float:
    """The sensor model for one percept and one landmark, unnormalised (1 at a perfect fit):
    exp(-((1 - d_obs/d_map) / sigma_rel)^2 / 2) * exp(-(2 sin(e_b / 2) / sigma_b)^2 / 2)."""
    e_rel = 1.0 - d_obs / max(d_map, MIN_MAP_DISTANCE_M)
    chord = 2.0 * math.sin(bearing_err_rad / 2.0)
    return math.exp(-0.5 * ((e_rel / sigma_rel) ** 2 + (chord / sigma_b) ** 2))


class Association(NamedTuple):
    """Per particle and percept (shapes (P, J))."""

    chi2: F64
    """Range/bearing chi^2 of the associated landmark."""
    chi2_o: F64
    """Orientation chi^2 (0 for percepts without an orientation)."""
    side_mismatch: NDArray[np.bool_]
    """A post percept's side disagrees with the associated post's."""
    landmark: I64
    """The associated landmark's index in the map."""


def association_chi2(particles: F64, obs: Observations, lmap: LandmarkMap) -> Association:
    """Landmark hypothesis and sensor model: per particle and percept, the landmark of the
    percept's group nearest to where the particle puts the percept on the field (the thesis's
    rule, looked up in the map's Voronoi grid, O(P J) whatever the number of landmarks), the
    chi^2 of the range/bearing part of the sensor model for that pair, that of the orientation
    part (0 for percepts without one), whether a post's side disagrees, and the landmark's
    index. Shapes (P, J)."""
    p_n = particles.shape[0]
    j_n = len(obs)
    if j_n == 0:
        z = np.zeros((p_n, 0))
        return Association(z, z.copy(), z.astype(bool), z.astype(np.int64))
    # Computed as (J, P) arrays, returned as their (P, J) transposes: with the particles along
    # the contiguous axis numpy's inner loops run over P elements, not over J (~3x faster).
    px = np.ascontiguousarray(particles[:, 0])
    py = np.ascontiguousarray(particles[:, 1])
    th = np.ascontiguousarray(particles[:, 2])
    c = np.cos(th)
    s = np.sin(th)
    ox = obs.xy[:, 0:1]
    oy = obs.xy[:, 1:2]
    # The percept in the field frame of each particle, and its nearest landmark of the group.
    idx = lmap.nearest_landmark(obs.group[:, None], px + c * ox - s * oy, py + s * ox + c * oy)
    dx = lmap.x[idx] - px
    dy = lmap.y[idx] - py
    rx = c * dx + s * dy
    ry = c * dy - s * dx
    inv_d = 1.0 / np.sqrt(np.maximum(rx * rx + ry * ry, MIN_MAP_DISTANCE_M**2))
    e_rel = 1.0 - obs.dist[:, None] * inv_d
    cos_b = (obs.ux[:, None] * rx + obs.uy[:, None] * ry) * inv_d
    chi2 = (
        e_rel * e_rel * obs.inv_var_rel[:, None]
        + (2.0 - 2.0 * cos_b) * obs.inv_var_bearing[:, None]
    )
    chi2_o = np.zeros((j_n, p_n))
    has_o = obs.inv_var_orientation > 0
    if has_o.any():
        k = obs.orientation_k[has_o][:, None]
        err = k * (obs.orientation[has_o][:, None] - lmap.orientation_filled[idx[has_o]] + th)
        chi2_o[has_o] = (2.0 - 2.0 * np.cos(err)) * (
            obs.inv_var_orientation[has_o][:, None] / (k * k)
        )
    side = obs.side[:, None]
    mismatch = (side != SIDE_NONE) & (lmap.side[idx] != side)
    return Association(chi2.T, chi2_o.T, mismatch.T, idx.T)


def log_likelihood_terms(
    a: Association,
    outlier_prob: float,
    orientation_outlier_prob: float,
    gate_chi2: float,
    side_mismatch_factor: float = 1.0,
) -> F64:
    """Per-percept log-likelihood, robust twice: the orientation part is mixed with its own
    floor (a detector's orientation is the least reliable part of a corner: a wrong one weakens
    the percept rather than vetoing it), then the whole with the clutter floor,

        log(eps + (1 - eps) exp(-chi2 / 2) (eps_o + (1 - eps_o) exp(-chi2_o / 2))),

    with range/bearing chi^2 beyond the gate counted as clutter. A post whose reported side
    disagrees with the associated post's is multiplied by `side_mismatch_factor` (sides are
    soft evidence: a detector tells them from the image, which flips when the goal is seen
    from behind)."""
    lik = np.exp(-0.5 * np.minimum(a.chi2, gate_chi2))
    lik[a.chi2 >= gate_chi2] = 0.0
    lik_o = orientation_outlier_prob + (1.0 - orientation_outlier_prob) * np.exp(-0.5 * a.chi2_o)
    lik = lik * lik_o
    if side_mismatch_factor != 1.0:
        lik[a.side_mismatch] *= side_mismatch_factor
    return np.asarray(np.log(outlier_prob + (1.0 - outlier_prob) * lik), dtype=np.float64)


def sensor_kernel_args(
    particles: F64,
    obs: Observations,
    lmap: LandmarkMap,
    outlier_prob: float,
    orientation_outlier_prob: float,
    gate_chi2: float,
    side_mismatch_factor: float = 1.0,
) -> tuple[Any, ...]:
    """The arguments of `kernels.sensor_log_likelihood_kernel` but its output array: the
    particles, the observations and the map as contiguous arrays, the model's constants."""
    nx, ny = lmap.grid_shape
    return (
        np.ascontiguousarray(particles, dtype=np.float64),
        obs.group,
        np.ascontiguousarray(obs.xy[:, 0]),
        np.ascontiguousarray(obs.xy[:, 1]),
        obs.dist,
        obs.ux,
        obs.uy,
        obs.inv_var_rel,
        obs.inv_var_bearing,
        obs.orientation,
        obs.inv_var_orientation,
        obs.orientation_k,
        obs.side,
        lmap.x,
        lmap.y,
        lmap.orientation_filled,
        lmap.side,
        lmap.nearest_flat,
        float(lmap.grid_origin[0]),
        float(lmap.grid_origin[1]),
        1.0 / lmap.grid_cell_m,
        int(nx),
        int(ny),
        MIN_MAP_DISTANCE_M,
        float(outlier_prob),
        float(orientation_outlier_prob),
        float(gate_chi2),
        float(side_mismatch_factor),
        SIDE_NONE,
    )


def sensor_log_likelihood(
    particles: F64,
    obs: Observations,
    lmap: LandmarkMap,
    outlier_prob: float,
    orientation_outlier_prob: float,
    gate_chi2: float,
    side_mismatch_factor: float = 1.0,
) -> F64:
    """Per particle, the sum over percepts of `log_likelihood_terms(association_chi2(...))`
    (shape (P,)), computed in one compiled pass (`kernels.sensor_log_likelihood_kernel`)."""
    out = np.zeros(particles.shape[0])
    if len(obs) == 0:
        return out
    args = sensor_kernel_args(
        particles, obs, lmap, outlier_prob, orientation_outlier_prob, gate_chi2,
        side_mismatch_factor,
    )  # fmt: skip
    kernels.sensor_log_likelihood_kernel(*(*args, out))  # one tuple: mypy checks no *args call
    return out


# --- resampling (§4.2.6) ----------------------------------------------------------------------
def low_variance_resample(weights: F64, n: int, rng: np.random.Generator) -> I64:
    """Low-variance (systematic) resampling: `n` indices drawn with probability proportional to
    `weights`, one random offset and n equally spaced pointers (Thrun et al., Probabilistic
    Robotics, table 4.4). Each index i appears floor(n w_i) or ceil(n w_i) times."""
    w = np.asarray(weights, float)
    total = float(w.sum())
    if not math.isfinite(total) or total <= 0.0:
        return np.asarray(rng.integers(len(w), size=n), dtype=np.int64)
    cum = np.cumsum(w / total)
    cum[-1] = 1.0
    pointers = (rng.random() + np.arange(n)) / n
    return np.asarray(np.searchsorted(cum, pointers, side="right"), dtype=np.int64)


def kld_sample_count(bins: int, epsilon: float, z: float) -> float:
    """Particles needed so that, with probability given by the normal quantile `z`, the
    Kullback-Leibler divergence between the particle approximation and the true posterior
    stays below `epsilon`, when the posterior covers `bins` histogram bins (Fox, "Adapting
    the sample size in particle filters through KLD-sampling", IJRR 2003, eq. 12, with the
    Wilson-Hilferty approximation of the chi-square quantile):

        n = (k - 1) / (2 eps) * (1 - 2 / (9 (k - 1)) + sqrt(2 / (9 (k - 1))) z)^3.

    One bin needs no spread: 1."""
    k = bins - 1
    if k <= 0:
        return 1.0
    a = 2.0 / (9.0 * k)
    return k / (2.0 * epsilon) * (1.0 - a + math.sqrt(a) * z) ** 3


def occupied_bins(particles: F64, bin_m: float, bin_rad: float) -> int:
    """Number of distinct (x, y, theta) histogram cells the particles fall in."""
    ix = np.floor(particles[:, 0] * (1.0 / bin_m)).astype(np.int64)
    iy = np.floor(particles[:, 1] * (1.0 / bin_m)).astype(np.int64)
    it = np.floor((particles[:, 2] + math.pi) * (1.0 / bin_rad)).astype(np.int64)
    # Field cells stay within +-2^20 on every axis: one int64 key per cell.
    key = ((ix + (1 << 20)) << 42) | ((iy + (1 << 20)) << 21) | (it & ((1 << 21) - 1))
    return int(np.unique(key).shape[0])


def effective_sample_size(weights: F64) -> float:
    """1 / sum(w^2) of normalised weights."""
    return float(1.0 / np.sum(np.square(weights)))


# --- sensor resetting ---------------------------------------------------------------------------
def poses_from_observations(
    obs: Observations, lmap: LandmarkMap, n: int, rng: np.random.Generator
) -> F64:
    """`n` poses each consistent with one percept: a random percept, a random landmark of its
    group, the heading from the orientations where both have one (one of the period's
    solutions, e.g. 4 for X), else uniform; the position that puts the landmark where the
    percept saw it, with the percept's noise. Shape (n, 3). Empty observations: empty array."""
    j_n = len(obs)
    if j_n == 0 or n <= 0:
        return np.zeros((0, 3))
    j = rng.integers(j_n, size=n)
    g = obs.group[j]
    groups = range(len(GROUP_NAMES))
    starts = np.array([lmap.slices[k].start for k in groups])
    sizes = np.array([lmap.slices[k].stop - lmap.slices[k].start for k in groups])
    m = starts[g] + np.floor(rng.random(n) * sizes[g]).astype(np.int64)
    theta = rng.uniform(-math.pi, math.pi, n)
    has_o = (obs.inv_var_orientation[j] > 0) & np.isfinite(lmap.orientation[m])
    if np.any(has_o):
        period = np.array([ORIENTATION_PERIOD_RAD.get(int(k), 2 * math.pi) for k in g[has_o]])
        turns = np.floor(rng.random(int(has_o.sum())) * np.round(2 * math.pi / period))
        sig_o = 1.0 / np.sqrt(obs.inv_var_orientation[j][has_o])
        theta[has_o] = (
            lmap.orientation[m][has_o]
            - obs.orientation[j][has_o]
            + period * turns
            + sig_o * rng.standard_normal(int(has_o.sum()))
        )
    c, s = np.cos(theta), np.sin(theta)
    ox, oy = obs.xy[j, 0], obs.xy[j, 1]
    sig = obs.sigma_xy_m[j]
    out = np.empty((n, 3))
    out[:, 0] = lmap.xy[m, 0] - (c * ox - s * oy) + sig * rng.standard_normal(n)
    out[:, 1] = lmap.xy[m, 1] - (s * ox + c * oy) + sig * rng.standard_normal(n)
    out[:, 2] = wrap(theta)
    return out


# --- pose estimate --------------------------------------------------------------------------------
@fast_init
@dataclass(frozen=True)
class ModeEstimate:
    mean: tuple[float, float, float]
    """x m, y m, theta rad."""
    covariance: F64
    """(3, 3) of (x, y, theta)."""
    weight: float
    """Share of the total weight in the mode, 0..1."""


def weighted_pose_stats(particles: F64, weights: F64) -> tuple[tuple[float, float, float], F64]:
    """Weighted mean (circular in theta) and covariance of poses."""
    cov = np.empty((3, 3))
    mean = kernels.weighted_pose_stats_kernel(
        np.ascontiguousarray(particles, dtype=np.float64),
        np.ascontiguousarray(weights, dtype=np.float64),
        cov,
    )
    return (float(mean[0]), float(mean[1]), float(mean[2])), cov


def best_mode(
    particles: F64,
    weights: F64,
    cell_m: float,
    cell_rad: float,
    radius_m: float,
    radius_rad: float,
    iterations: int = 2,
) -> ModeEstimate:
    """The pose estimate from the heaviest mode, not the mean of a multi-modal cloud: bin the
    particles on an (x, y, theta) grid, start at the heaviest cell's weighted mean and refine it
    by mean-shift steps over the particles within (radius_m, radius_rad). A compact cloud (all
    within half the radii, one standard deviation) is its own mode: the cheap common case."""
    mean, cov = weighted_pose_stats(particles, weights)
    if cov[0, 0] + cov[1, 1] < (0.5 * radius_m) ** 2 and cov[2, 2] < (0.5 * radius_rad) ** 2:
        return ModeEstimate(mean, cov, 1.0)
    x, y, th = particles[:, 0], particles[:, 1], particles[:, 2]
    n_t = max(1, round(2 * math.pi / cell_rad))
    ix = np.floor(x * (1.0 / cell_m)).astype(np.int64)
    iy = np.floor(y * (1.0 / cell_m)).astype(np.int64)
    it = np.floor((th + math.pi) * (n_t / (2 * math.pi))).astype(np.int64) % n_t
    ix -= ix.min()
    iy -= iy.min()
    key = (ix * (int(iy.max()) + 1) + iy) * n_t + it
    sel = key == int(np.argmax(np.bincount(key, weights=weights)))
    ws = weights[sel]
    w_sum = max(float(ws.sum()), 1e-300)
    mx = float(ws @ x[sel]) / w_sum
    my = float(ws @ y[sel]) / w_sum
    mt = math.atan2(float(ws @ np.sin(th[sel])), float(ws @ np.cos(th[sel])))
    r2 = radius_m * radius_m
    cos_r = math.cos(radius_rad)
    cth, sth = np.cos(th), np.sin(th)
    for _ in range(iterations):
        near = ((x - mx) ** 2 + (y - my) ** 2 <= r2) & (
            cth * math.cos(mt) + sth * math.sin(mt) >= cos_r
        )
        if not np.any(near):
            break
        sel = near
        ws = weights[sel]
        w_sum = max(float(ws.sum()), 1e-300)
        mx = float(ws @ x[sel]) / w_sum
        my = float(ws @ y[sel]) / w_sum
        mt = math.atan2(float(ws @ sth[sel]), float(ws @ cth[sel]))
    mean, cov = weighted_pose_stats(particles[sel], weights[sel])
    return ModeEstimate(mean, cov, float(weights[sel].sum() / max(float(weights.sum()), 1e-300)))


def mirror_poses(particles: F64) -> F64:
    """The field's point symmetry: (x, y, theta) -> (-x, -y, theta + pi)."""
    out = particles.copy()
    out[:, 0] = -particles[:, 0]
    out[:, 1] = -particles[:, 1]
    out[:, 2] = wrap(particles[:, 2] + math.pi)
    return out
