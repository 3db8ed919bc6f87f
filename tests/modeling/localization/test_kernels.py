"""The compiled particle-filter kernels against the numpy reference implementations."""

import math
from collections import Counter

import numpy as np
import pytest

from goalie import jit
from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import Pose2D, RobotXY
from goalie.modeling.localization import LocalizationParams, kernels
from goalie.modeling.localization.landmark_map import LandmarkMap
from goalie.modeling.localization.models import (
    association_chi2,
    log_likelihood_terms,
    sample_motion,
    sensor_kernel_args,
    sensor_log_likelihood,
    weighted_pose_stats,
    wrap,
)
from goalie.modeling.localization.observations import observations_from_percepts
from goalie.representations.perception import LandmarkPercept, diag_cov


def _random_percepts(
    rng: np.random.Generator, field: FieldGeometry
) -> tuple[Pose2D, tuple[LandmarkPercept, ...]]:
    """Percepts of real landmarks seen from a random pose, with noise, plus clutter; some
    corners without orientation, posts with sides right, wrong and unknown."""
    pose = Pose2D(rng.uniform(-4.5, 0.0), rng.uniform(-3.0, 3.0), rng.uniform(-math.pi, math.pi))
    out = []
    for i in field.intersections[::2]:
        r = pose.to_robot(i.position)
        r = RobotXY(r.x + rng.normal(0, 0.1), r.y + rng.normal(0, 0.1))
        o = None if rng.random() < 0.3 else i.orientation - pose.theta + rng.normal(0, 0.2)
        out.append(LandmarkPercept(i.type, r, diag_cov(0.1, 0.05), o, "unknown"))
    for k, p in enumerate(field.goal_posts):
        side = ("left", "right", "unknown")[k % 3]
        out.append(LandmarkPercept("post", pose.to_robot(p.base), diag_cov(0.1, 0.1), None, side))
    out.append(LandmarkPercept("T", RobotXY(1.0, 0.5), diag_cov(0.05, 0.05), 0.3, "unknown"))
    return pose, tuple(out)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_sensor_kernel_equals_the_numpy_sensor_model(
    seed: int, field: FieldGeometry, lmap: LandmarkMap, loc_params: LocalizationParams
) -> None:
    rng = np.random.default_rng(seed)
    pose, percepts = _random_percepts(rng, field)
    obs = observations_from_percepts(percepts, loc_params.percepts, Counter())
    assert len(obs) >= 8
    parts = np.column_stack(
        [rng.uniform(-6, 6, 300), rng.uniform(-4, 4, 300), rng.uniform(-math.pi, math.pi, 300)]
    )
    # the true pose and poses near it
    parts[:20] = np.array([pose.x, pose.y, pose.theta]) + rng.normal(0, 0.05, (20, 3))
    ref = log_likelihood_terms(association_chi2(parts, obs, lmap), 0.05, 0.2, 16.0, 0.3).sum(1)
    got = sensor_log_likelihood(parts, obs, lmap, 0.05, 0.2, 16.0, 0.3)
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-9)
    # not degenerate: the poses near the truth fit far better than the random ones
    assert np.median(got[:20]) > np.median(got[20:]) + 5.0


def test_sample_motion_moves_each_particle_in_its_own_frame() -> None:
    rng = np.random.default_rng(4)
    parts = np.column_stack([rng.normal(0, 1, 50), rng.normal(0, 1, 50), rng.uniform(-3, 3, 50)])
    delta, sig = (0.1, -0.05, 0.2), (0.01, 0.02, 0.03)
    got = sample_motion(parts, delta, sig, np.random.default_rng(9))
    z = np.random.default_rng(9).standard_normal((50, 3))
    dx, dy = delta[0] + z[:, 0] * sig[0], delta[1] + z[:, 1] * sig[1]
    c, s = np.cos(parts[:, 2]), np.sin(parts[:, 2])
    np.testing.assert_allclose(got[:, 0], parts[:, 0] + c * dx - s * dy, atol=1e-12)
    np.testing.assert_allclose(got[:, 1], parts[:, 1] + s * dx + c * dy, atol=1e-12)
    np.testing.assert_allclose(
        got[:, 2], wrap(parts[:, 2] + delta[2] + z[:, 2] * sig[2]), atol=1e-12
    )
    assert np.all(np.abs(got[:, 2]) <= math.pi)


def test_weighted_pose_stats_circular_mean_and_covariance() -> None:
    rng = np.random.default_rng(5)
    # headings straddling +-pi: the circular mean is near pi, not near 0
    parts = np.column_stack(
        [rng.normal(1.0, 0.2, 400), rng.normal(-2.0, 0.1, 400), wrap(rng.normal(math.pi, 0.1, 400))]
    )
    w = rng.uniform(0.5, 1.5, 400)
    (mx, my, mt), cov = weighted_pose_stats(parts, w)
    wn = w / w.sum()
    assert mx == pytest.approx(float(wn @ parts[:, 0]), abs=1e-12)
    assert my == pytest.approx(float(wn @ parts[:, 1]), abs=1e-12)
    assert abs(wrap(np.array([mt - math.pi]))[0]) < 0.05
    d = parts - np.array([mx, my, mt])
    d[:, 2] = wrap(d[:, 2])
    np.testing.assert_allclose(cov, (d * wn[:, None]).T @ d, atol=1e-12)
    assert cov[2, 2] == pytest.approx(0.01, rel=0.2)


@pytest.mark.skipif(not jit.ENABLED, reason="numba not installed or GOALIE_JIT=0")
def test_compiled_and_plain_python_kernels_agree(
    field: FieldGeometry, lmap: LandmarkMap, loc_params: LocalizationParams
) -> None:
    """numba's float semantics (modulo, truncation to int) are those of Python here."""
    rng = np.random.default_rng(6)
    obs = observations_from_percepts(
        _random_percepts(rng, field)[1], loc_params.percepts, Counter()
    )
    parts = np.column_stack(
        [rng.uniform(-7, 7, 64), rng.uniform(-5, 5, 64), rng.uniform(-7.0, 7.0, 64)]
    )
    fn = kernels.sensor_log_likelihood_kernel
    assert hasattr(fn, "py_func")
    args = sensor_kernel_args(parts, obs, lmap, 0.05, 0.2, 16.0, 0.3)
    a, b = np.zeros(64), np.zeros(64)
    fn(*args, a)
    fn.py_func(*args, b)
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12)
    z = rng.standard_normal((64, 3))
    o1, o2 = np.zeros((64, 3)), np.zeros((64, 3))
    kernels.sample_motion_kernel(parts, 0.1, 0.0, -3.0, 0.1, 0.1, 0.1, z, o1)
    kernels.sample_motion_kernel.py_func(parts, 0.1, 0.0, -3.0, 0.1, 0.1, 0.1, z, o2)
    np.testing.assert_allclose(o1, o2, atol=1e-12)


def test_weight_update_kernel_equals_the_numpy_update() -> None:
    rng = np.random.default_rng(8)
    n, j = 300, 7
    parts = np.column_stack(
        [rng.uniform(-6, 3, n), rng.uniform(-4, 4, n), rng.uniform(-math.pi, math.pi, n)]
    )
    w = rng.uniform(0.1, 1.0, n)
    w /= w.sum()
    ll = rng.normal(-20.0, 5.0, n)
    out = np.empty(n)
    mean_ll, w_avg, neff = kernels.weight_update_kernel(
        w, ll, parts, j, 5.2, 3.7, 0.5, math.log(0.2), out
    )
    allowed = (np.abs(parts[:, 0]) <= 5.2) & (np.abs(parts[:, 1]) <= 3.7) & (parts[:, 0] <= 0.5)
    logw = np.log(w) + ll + np.where(allowed, 0.0, math.log(0.2))
    ref = np.exp(logw - logw.max())
    ref /= ref.sum()
    np.testing.assert_allclose(out, ref, rtol=1e-9, atol=1e-15)
    assert mean_ll == pytest.approx(float(w @ ll), rel=1e-12)
    assert w_avg == pytest.approx(float(w @ np.exp(ll / j)), rel=1e-12)
    assert neff == pytest.approx(1.0 / float(np.sum(ref**2)), rel=1e-9)
    assert not allowed.all() and allowed.any()
