"""Distance perception (thesis §4.2.1) as the filter sees it: landmark percepts, already in the
robot frame, turned into arrays of range, bearing and their uncertainties.

Perception projects each feature's pixel onto the ground plane through the camera model
(`CameraModel.pixel_to_ground`), so the position error grows with distance: a pixel error
delta at ground distance d seen from a camera at height h moves the ground point radially by
about delta * (d^2 + h^2) / (f * h) and tangentially by about delta * sqrt(d^2 + h^2) / f. The
percept carries that as a 2x2 covariance. Here it is checked (finite, symmetric, positive
definite), split into its radial and tangential parts, and never trusted below a floor that
grows with distance (so an over-confident detector cannot pin the filter):

    sigma_r >= min_sigma_m + min_sigma_per_m * d + radial_sigma_per_m2 * d^2
    sigma_t >= min_sigma_m + min_sigma_per_m * d

The sensor model (`models.py`) uses the relative distance error and the bearing error, so
    sigma_rel = sigma_scale * sqrt(rel_sigma_floor^2 + (sigma_r / d)^2)
    sigma_b   = sigma_scale * sqrt(bearing_sigma_floor_rad^2 + (sigma_t / d)^2).
Bad percepts are dropped and counted by reason, never raised."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, replace
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray

from goalie.fast_init import fast_init
from goalie.geometry.frames import Pose2D, RobotXY
from goalie.modeling.localization.landmark_map import (
    GROUP_L,
    GROUP_PENALTY_MARK,
    GROUP_POST_ANY,
    GROUP_T,
    GROUP_X,
    SIDE_LEFT,
    SIDE_NONE,
    SIDE_RIGHT,
)
from goalie.representations.perception import LandmarkPercept

F64 = NDArray[np.float64]


@dataclass(frozen=True)
class PerceptModelParams:
    """How far percepts are trusted. Metres, radians."""

    min_range_m: float
    """Percepts nearer than this are dropped (the projection is degenerate at the feet)."""
    max_range_m: float
    """Percepts farther than this are dropped."""
    min_sigma_m: float
    """Floor of the position standard deviation at 0 m."""
    min_sigma_per_m: float
    """Floor growth per metre of distance."""
    radial_sigma_per_m2: float
    """Extra radial floor growth per square metre (ground projection)."""
    rel_sigma_floor: float
    """Floor of the relative distance error's standard deviation (dimensionless)."""
    bearing_sigma_floor_rad: float
    """Floor of the bearing error's standard deviation."""
    orientation_sigma_rad: float
    """Standard deviation of a percept's orientation (L/T/X)."""
    sigma_scale: float
    """Inflation of every sensor standard deviation (percepts of successive frames are
    correlated; a particle filter needs a smoother likelihood than the raw noise)."""
    max_observations: int
    """At most this many percepts per update, nearest first."""


@fast_init
@dataclass(frozen=True)
class Observations:
    """Valid landmark percepts of one cycle as arrays, length J."""

    group: NDArray[np.int64]
    """Association group (landmark_map.GROUP_*)."""
    xy: F64
    """(J, 2) robot frame, metres."""
    dist: F64
    """(J,) metres."""
    ux: F64
    """(J,) unit direction x."""
    uy: F64
    """(J,) unit direction y."""
    inv_var_rel: F64
    """(J,) 1 / sigma_rel^2 of the relative distance error."""
    inv_var_bearing: F64
    """(J,) 1 / sigma_b^2, rad^-2."""
    orientation: F64
    """(J,) robot frame, radians; 0 where none (then inv_var_orientation is 0)."""
    inv_var_orientation: F64
    """(J,) 1 / sigma_o^2, rad^-2; 0 where the percept has no orientation."""
    orientation_k: F64
    """(J,) 2 pi / period of the orientation (1 for L and T, 4 for X; 1 where none)."""
    sigma_xy_m: F64
    """(J,) the larger of the radial and tangential standard deviations (metres), for sampling
    poses from observations."""
    side: NDArray[np.int64]
    """(J,) a post's side (landmark_map.SIDE_*), SIDE_NONE if unknown or not a post."""

    def __len__(self) -> int:
        return int(self.group.shape[0])

    @staticmethod
    def empty() -> Observations:
        z = np.zeros(0)
        return Observations(
            np.zeros(0, np.int64),
            np.zeros((0, 2)),
            z,
            z,
            z,
            z,
            z,
            z,
            z,
            z,
            z,
            np.zeros(0, np.int64),
        )


def shift_percepts(
    percepts: tuple[LandmarkPercept, ...], delta: Pose2D
) -> tuple[LandmarkPercept, ...]:
    """Percepts taken in a robot frame that has since moved by `delta` (odometry, in that
    frame), re-expressed in the current robot frame: position, orientation and covariance.
    Compensates perception latency. Malformed percepts are passed on unchanged (and rejected
    later)."""
    c, s = math.cos(delta.theta), math.sin(delta.theta)
    out = []
    for p in percepts:
        try:
            x, y = p.position.x - delta.x, p.position.y - delta.y
            (sxx, sxy), (syx, syy) = p.covariance
            # R^T S R with R the rotation by delta.theta
            a = c * sxx + s * syx
            b = c * sxy + s * syy
            e = -s * sxx + c * syx
            f = -s * sxy + c * syy
            cov = ((a * c + b * s, -a * s + b * c), (e * c + f * s, -e * s + f * c))
            out.append(
                replace(
                    p,
                    position=RobotXY(c * x + s * y, -s * x + c * y),
                    covariance=cov,
                    orientation=None if p.orientation is None else p.orientation - delta.theta,
                )
            )
        except (TypeError, ValueError):
            out.append(p)
    return tuple(out)


_GROUPS = MappingProxyType(
    {"L": GROUP_L, "T": GROUP_T, "X": GROUP_X, "penalty_mark": GROUP_PENALTY_MARK}
)
_SIDES = MappingProxyType({"left": SIDE_LEFT, "right": SIDE_RIGHT})


def _group_of(p: LandmarkPercept) -> int | None:
    if p.kind == "post":
        return GROUP_POST_ANY
    return _GROUPS.get(p.kind)


def _row(
    p: LandmarkPercept, group: int, shift: tuple[float, float, float, float, float] | None
) -> tuple[float, ...] | None:
    """(group, x, y, sxx, sxy, syx, syy, orientation or NaN, has orientation, side) as floats,
    or None if the percept is malformed (not numbers, not a 2x2 covariance). `shift`
    (dx, dy, dtheta, cos, sin of the frame's motion): re-expressed as `shift_percepts` does."""
    try:
        (sxx, sxy), (syx, syy) = p.covariance
        o = p.orientation
        x, y = float(p.position.x), float(p.position.y)
        sxx, sxy, syx, syy = float(sxx), float(sxy), float(syx), float(syy)
        ori = math.nan if o is None else float(o)
    except (TypeError, ValueError):
        return None
    if shift is not None:
        dx, dy, dth, c, s = shift
        x, y = x - dx, y - dy
        x, y = c * x + s * y, -s * x + c * y
        a = c * sxx + s * syx
        b = c * sxy + s * syy
        e = -s * sxx + c * syx
        f = -s * sxy + c * syy
        sxx, sxy, syx, syy = a * c + b * s, -a * s + b * c, e * c + f * s, -e * s + f * c
        ori -= dth
    return (
        float(group),
        x,
        y,
        sxx,
        sxy,
        syx,
        syy,
        ori,
        0.0 if o is None else 1.0,
        float(_SIDES.get(p.side, SIDE_NONE)) if p.kind == "post" else float(SIDE_NONE),
    )


def observations_from_percepts(
    percepts: tuple[LandmarkPercept, ...],
    params: PerceptModelParams,
    rejected: Counter[str],
    shift: Pose2D | None = None,
) -> Observations:
    """Validate landmark percepts and convert them to arrays; count every dropped one in
    `rejected` by reason (the first check it fails). `shift`: the robot frame has moved by this
    since the percepts were taken; they are re-expressed in the current frame first, as
    `shift_percepts(percepts, shift)` would (without building new percepts). A cycle has ~10
    percepts: the checks and the sensor-model terms are computed in floats per percept
    (numpy's per-call overhead would dominate), only the result is arrays."""
    sh = None
    if shift is not None:
        sh = (shift.x, shift.y, shift.theta, math.cos(shift.theta), math.sin(shift.theta))
    rows: list[tuple[float, ...]] = []
    for p in percepts:
        grp = _group_of(p)
        if grp is None:
            rejected["unknown_landmark_kind"] += 1
            continue
        r = _row(p, grp, sh)
        if r is None:
            rejected["bad_covariance"] += 1
            continue
        reason = _invalid(r, params)
        if reason is not None:
            rejected[reason] += 1
            continue
        rows.append(r)
    if not rows:
        return Observations.empty()
    if len(rows) > params.max_observations:
        rejected["too_many_percepts"] += len(rows) - params.max_observations
        # nearest first (a stable sort, like numpy's kind="stable")
        rows = sorted(rows, key=lambda r: math.hypot(r[1], r[2]))[: params.max_observations]
    k = params.sigma_scale
    iv_orient = 1.0 / (k * params.orientation_sigma_rad) ** 2
    out: list[tuple[float, ...]] = []
    for g, x, y, sxx, sxy, _syx, syy, ori, has_o, side in rows:
        d = math.hypot(x, y)
        ux, uy = x / d, y / d
        var_r = ux * ux * sxx + 2 * ux * uy * sxy + uy * uy * syy
        var_t = uy * uy * sxx - 2 * ux * uy * sxy + ux * ux * syy
        floor_t = params.min_sigma_m + params.min_sigma_per_m * d
        floor_r = floor_t + params.radial_sigma_per_m2 * d * d
        s_r = max(math.sqrt(max(var_r, 0.0)), floor_r)
        s_t = max(math.sqrt(max(var_t, 0.0)), floor_t)
        s_rel = k * math.hypot(params.rel_sigma_floor, s_r / d)
        s_b = k * math.hypot(params.bearing_sigma_floor_rad, s_t / d)
        group = int(g)
        oriented = has_o > 0 and group in (GROUP_L, GROUP_T, GROUP_X)
        out.append(
            (
                g,
                x,
                y,
                d,
                ux,
                uy,
                1.0 / s_rel**2,
                1.0 / s_b**2,
                ori if oriented else 0.0,
                iv_orient if oriented else 0.0,
                4.0 if group == GROUP_X else 1.0,
                max(s_r, s_t),
                side,
            )
        )
    # One array, one column per field (each a contiguous row of the transpose).
    cols = np.array(out).T.copy()
    return Observations(
        group=cols[0].astype(np.int64),
        xy=cols[1:3].T.copy(),
        dist=cols[3],
        ux=cols[4],
        uy=cols[5],
        inv_var_rel=cols[6],
        inv_var_bearing=cols[7],
        orientation=cols[8],
        inv_var_orientation=cols[9],
        orientation_k=cols[10],
        sigma_xy_m=cols[11],
        side=cols[12].astype(np.int64),
    )


MAX_VARIANCE_M2 = 1e6
"""A percept whose position variance is larger says nothing (a 1 km sigma), and its inverse
variances would underflow or overflow the sensor model's floats, m^2."""


def _invalid(r: tuple[float, ...], params: PerceptModelParams) -> str | None:
    """Why a percept row is dropped (checks in order), or None if it is valid."""
    _, x, y, sxx, sxy, syx, syy, ori, has_o, _ = r
    if not (math.isfinite(x) and math.isfinite(y)) or (has_o > 0 and not math.isfinite(ori)):
        return "nonfinite_percept"
    isfinite = math.isfinite
    if not (isfinite(sxx) and isfinite(sxy) and isfinite(syx) and isfinite(syy)):
        return "bad_covariance"
    d = math.hypot(x, y)
    if not (params.min_range_m <= d <= params.max_range_m) or d <= 0.0:
        return "percept_out_of_range"
    scale = max(sxx, syy, 1e-12)
    if scale > MAX_VARIANCE_M2:
        return "bad_covariance"
    if sxx <= 0.0 or syy <= 0.0 or abs(sxy - syx) > 1e-6 * scale or sxx * syy - sxy * syx <= 0.0:
        return "bad_covariance"
    return None
