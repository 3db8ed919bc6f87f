"""The per-percept (float) conversion of landmark percepts against the former vectorised one."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from goalie.config import Settings
from goalie.geometry.frames import Pose2D, RobotXY
from goalie.modeling.localization import LocalizationParams
from goalie.modeling.localization.landmark_map import GROUP_L, GROUP_T, GROUP_X
from goalie.modeling.localization.observations import (
    Observations,
    PerceptModelParams,
    _group_of,
    _row,
    observations_from_percepts,
    shift_percepts,
)
from goalie.representations.perception import LandmarkPercept


def _reference(
    percepts: tuple[LandmarkPercept, ...], params: PerceptModelParams, rejected: Counter[str]
) -> Observations:
    """Validate landmark percepts and convert them to arrays (vectorised); count every dropped
    one in `rejected` by reason."""
    rows: list[tuple[float, ...]] = []
    for p in percepts:
        grp = _group_of(p)
        if grp is None:
            rejected["unknown_landmark_kind"] += 1
            continue
        r = _row(p, grp, None)
        if r is None:
            rejected["bad_covariance"] += 1
            continue
        rows.append(r)
    if not rows:
        return Observations.empty()
    a = np.array(rows, float)
    g, x, y = a[:, 0], a[:, 1], a[:, 2]
    sxx, sxy, syx, syy = a[:, 3], a[:, 4], a[:, 5], a[:, 6]
    ori, has_o, side = a[:, 7], a[:, 8] > 0, a[:, 9]
    keep = np.ones(len(a), bool)

    def drop(bad: NDArray[np.bool_], reason: str) -> None:
        bad = bad & keep
        if bad.any():
            rejected[reason] += int(bad.sum())
            keep[bad] = False

    with np.errstate(invalid="ignore", over="ignore"):
        drop(~(np.isfinite(x) & np.isfinite(y)) | (has_o & ~np.isfinite(ori)), "nonfinite_percept")
        drop(~np.isfinite(a[:, 3:7]).all(axis=1), "bad_covariance")
        d = np.hypot(x, y)
        drop(~((d >= params.min_range_m) & (d <= params.max_range_m)), "percept_out_of_range")
        scale = np.maximum(np.maximum(sxx, syy), 1e-12)
        drop(
            (sxx <= 0.0)
            | (syy <= 0.0)
            | (np.abs(sxy - syx) > 1e-6 * scale)
            | (sxx * syy - sxy * syx <= 0.0),
            "bad_covariance",
        )
    if not keep.any():
        return Observations.empty()
    g, x, y, d = g[keep], x[keep], y[keep], d[keep]
    sxx, sxy, syy = sxx[keep], sxy[keep], syy[keep]
    ori, has_o, side = ori[keep], has_o[keep], side[keep]
    if len(d) > params.max_observations:
        rejected["too_many_percepts"] += len(d) - params.max_observations
        order = np.argsort(d, kind="stable")[: params.max_observations]
        g, x, y, d = g[order], x[order], y[order], d[order]
        sxx, sxy, syy = sxx[order], sxy[order], syy[order]
        ori, has_o, side = ori[order], has_o[order], side[order]
    ux, uy = x / d, y / d
    var_r = ux * ux * sxx + 2 * ux * uy * sxy + uy * uy * syy
    var_t = uy * uy * sxx - 2 * ux * uy * sxy + ux * ux * syy
    floor_t = params.min_sigma_m + params.min_sigma_per_m * d
    floor_r = floor_t + params.radial_sigma_per_m2 * d * d
    s_r = np.maximum(np.sqrt(np.maximum(var_r, 0.0)), floor_r)
    s_t = np.maximum(np.sqrt(np.maximum(var_t, 0.0)), floor_t)
    k = params.sigma_scale
    s_rel = k * np.hypot(params.rel_sigma_floor, s_r / d)
    s_b = k * np.hypot(params.bearing_sigma_floor_rad, s_t / d)
    group = g.astype(np.int64)
    oriented = has_o & ((group == GROUP_L) | (group == GROUP_T) | (group == GROUP_X))
    iv_o = np.where(oriented, 1.0 / (k * params.orientation_sigma_rad) ** 2, 0.0)
    return Observations(
        group=group,
        xy=np.column_stack([x, y]),
        dist=d,
        ux=ux,
        uy=uy,
        inv_var_rel=1.0 / s_rel**2,
        inv_var_bearing=1.0 / s_b**2,
        orientation=np.where(oriented, ori, 0.0),
        inv_var_orientation=iv_o,
        orientation_k=np.where(group == GROUP_X, 4.0, 1.0),
        sigma_xy_m=np.maximum(s_r, s_t),
        side=side.astype(np.int64),
    )


def _params() -> PerceptModelParams:
    return Settings().load(LocalizationParams, "localization").percepts


value = st.one_of(
    st.floats(-8.0, 8.0),
    st.sampled_from([math.nan, math.inf, 0.0, 1e-3]),
)
cov = st.one_of(
    st.tuples(st.floats(1e-4, 0.5), st.floats(-0.05, 0.05), st.floats(1e-4, 0.5)).map(
        lambda t: ((t[0], t[1]), (t[1], t[2]))
    ),
    st.sampled_from([((0.0, 0.0), (0.0, 0.1)), ((0.1, 0.2), (0.0, 0.1)), ((math.nan, 0), (0, 1))]),
)
percept = st.builds(
    LandmarkPercept,
    kind=st.sampled_from(["L", "T", "X", "post", "penalty_mark", "bogus"]),
    position=st.builds(RobotXY, value, value),
    covariance=cov,
    orientation=st.one_of(st.none(), st.floats(-4.0, 4.0), st.just(math.nan)),
    side=st.sampled_from(["left", "right", "unknown"]),
)


@settings(max_examples=300, deadline=None)
@given(st.lists(percept, max_size=24))
def test_matches_the_vectorised_form(percepts: list[LandmarkPercept]) -> None:
    params = _params()
    got_rej: Counter[str] = Counter()
    ref_rej: Counter[str] = Counter()
    got = observations_from_percepts(tuple(percepts), params, got_rej)
    ref = _reference(tuple(percepts), params, ref_rej)
    assert got_rej == ref_rej
    assert len(got) == len(ref)
    for name in Observations.__dataclass_fields__:
        np.testing.assert_allclose(getattr(got, name), getattr(ref, name), rtol=1e-12, atol=0)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(percept, max_size=12),
    st.floats(-0.3, 0.3),
    st.floats(-0.3, 0.3),
    st.floats(-0.5, 0.5),
)
def test_the_shift_inside_matches_shifting_the_percepts_first(
    percepts: list[LandmarkPercept], dx: float, dy: float, dth: float
) -> None:
    """Latency compensation without new percept objects: the same arrays and rejections."""
    params = _params()
    delta = Pose2D(dx, dy, dth)
    got_rej: Counter[str] = Counter()
    ref_rej: Counter[str] = Counter()
    got = observations_from_percepts(tuple(percepts), params, got_rej, delta)
    ref = observations_from_percepts(shift_percepts(tuple(percepts), delta), params, ref_rej)
    assert got_rej == ref_rej
    assert len(got) == len(ref)
    for name in Observations.__dataclass_fields__:
        np.testing.assert_array_equal(getattr(got, name), getattr(ref, name))
