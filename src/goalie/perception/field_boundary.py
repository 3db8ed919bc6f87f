"""Field extraction (thesis §4.1.3, made robust): green segmentation in HSV on a reduced image,
narrowed to this image's carpet (its hue and saturation learned from the green in the lower
part of the image, so that a greenish wall, floor or person beyond the carpet is not taken for
grass), a bottom-up scan per column (the height histogram), then the boundary as one line or
the upper envelope of two (the carpet's edges are straight, a corner makes two) fitted robustly
to the column tops: columns where a robot or the ball stands in front of the edge end lower
and fall out as outliers, so the boundary goes over them. Result: the per-column row, its
polygon and the field mask below it."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from goalie.geometry.camera import CameraModel
from goalie.perception import kernels
from goalie.perception.cvtypes import U8, u8
from goalie.perception.kernels import line_scores
from goalie.perception.params import FieldParams


@dataclass(frozen=True)
class FieldExtraction:
    """Result at full resolution (rows) and at the reduced size (masks)."""

    rows: NDArray[np.float64]
    """Per full-resolution column, the boundary row (pixels); the image height where no field."""
    polygon: NDArray[np.float64]
    """The field region's outline (N, 2: col, row), full-resolution pixels: the boundary's
    vertices and the two bottom image corners."""
    mask_small: U8
    """Field region (below the boundary), reduced size, 0/255."""
    green_small: U8
    """Carpet-green pixels, reduced size, 0/255."""
    hsv_small: U8
    scale: int


def green_mask(hsv: U8, p: FieldParams) -> U8:
    lo = np.array([p.hue_min, p.saturation_min, p.value_min], np.uint8)
    hi = np.array([p.hue_max, 255, 255], np.uint8)
    return u8(cv2.inRange(hsv, lo, hi))


def median_of_counts(values: NDArray[np.float64], scale: float = 1.0) -> float:
    """`np.median(values)` of values that are whole multiples of 1 / `scale` between 0 and
    511 / `scale` (pixel channels, their distances to a median), by counting: the same
    figure (the middle value, or the mean of the two middle ones), without the partition
    (the carpet's colour takes seven medians of thousands of pixels a frame)."""
    n = len(values)
    if n == 0:
        return math.nan
    counts = np.bincount(np.rint(values * scale).astype(np.int64), minlength=512)
    cum = np.cumsum(counts)
    lo = int(np.searchsorted(cum, (n - 1) // 2, side="right"))
    hi = int(np.searchsorted(cum, n // 2, side="right"))
    return (lo + hi) / 2 / scale


def _split_modes(
    hue: NDArray[np.float64], val: NDArray[np.float64], p: FieldParams
) -> NDArray[np.bool_]:
    """Of the green sample, the pixels that are the carpet: when their hues fall into two
    groups (Otsu's split) at least `carpet_mode_separation` apart whose smaller holds at least
    `carpet_mode_min_share` of them, two surfaces are in the sample and the darker is the
    carpet: the other is something white under a colour cast (the robot's own foot filling a
    lower camera's image, a line, a goal), brighter than a pigmented carpet. Else all."""
    everything = np.ones(len(hue), bool)
    if len(hue) < 32 or np.ptp(hue) < p.carpet_mode_separation:
        return everything
    h8 = np.clip(np.round(hue), 0, 180).astype(np.uint8).reshape(-1, 1)
    t, _ = cv2.threshold(h8, 0, 255, cv2.THRESH_BINARY | cv2.THRESH_OTSU)
    hi = hue > t
    n_hi = int(np.count_nonzero(hi))
    if min(n_hi, len(hue) - n_hi) < p.carpet_mode_min_share * len(hue):
        return everything
    if abs(median_of_counts(hue[hi]) - median_of_counts(hue[~hi])) < p.carpet_mode_separation:
        return everything
    return hi if median_of_counts(val[hi]) < median_of_counts(val[~hi]) else ~hi


def carpet_mask(hsv: U8, green: U8, p: FieldParams) -> U8:
    """The green pixels whose hue and saturation are this image's carpet's: learned from the
    green in the lower `carpet_sample_fraction` of the image (at a keeper's eye height the
    carpet fills it; of two surfaces there, the darker, see `_split_modes`), median and spread
    of the hue, median of the saturation. Too few green pixels there: `green` as it is."""
    sh = hsv.shape[0]
    r0 = int(sh * (1.0 - p.carpet_sample_fraction))
    g = green[r0:] > 0
    n = int(np.count_nonzero(g))
    if n < max(16, 0.1 * g.size):
        return green
    hue = hsv[r0:, :, 0][g].astype(np.float64)
    sat = hsv[r0:, :, 1][g].astype(np.float64)
    keep = _split_modes(hue, hsv[r0:, :, 2][g].astype(np.float64), p)
    hue, sat = hue[keep], sat[keep]
    hm = median_of_counts(hue)
    # Distances to a median of whole numbers are multiples of a half.
    spread = 1.4826 * median_of_counts(np.abs(hue - hm), 2.0)
    tol = float(np.clip(p.carpet_hue_spreads * spread, p.carpet_hue_tolerance_min, 90.0))
    s_min = max(float(p.saturation_min), p.carpet_saturation_fraction * median_of_counts(sat))
    h_all = hsv[:, :, 0].astype(np.int16)
    ok = (np.abs(h_all - hm) <= tol) & (hsv[:, :, 1] >= s_min) & (green > 0)
    return u8(ok.astype(np.uint8) * 255)


def _closed_columns(green: U8, gap: int) -> NDArray[np.bool_]:
    """`green` set, its vertical gaps of up to `gap` rows closed (lines, the ball, a foot):
    the image's bottom edge counts as green so that a thick line at the bottom does not stop
    the scan."""
    h = green.shape[0]
    g = green > 0
    if gap > 0:
        k = np.ones((2 * gap + 1, 1), np.uint8)
        padded = np.vstack([g.astype(np.uint8), np.ones((2 * gap + 1, g.shape[1]), np.uint8)])
        g = cv2.morphologyEx(padded, cv2.MORPH_CLOSE, k)[:h] > 0
    return np.asarray(g, np.bool_)


def column_tops(green: U8, gap: int) -> NDArray[np.int64]:
    """Per column, the top row of the green run that starts at the bottom of the image, allowing
    gaps of up to `gap` non-green rows (so lines and the ball do not stop the scan). A column
    whose bottom rows are not green: the top of its lowest long green run; none, the image
    height."""
    g = _closed_columns(green, gap)
    tops = np.empty(g.shape[1], np.int64)
    # One compiled pass over the columns (`column_tops_numpy` is the reference).
    kernels.column_tops(np.ascontiguousarray(g), 2 * gap + 1, tops)
    return tops


def column_tops_numpy(green: U8, gap: int) -> NDArray[np.int64]:
    """`column_tops` in numpy."""
    h = green.shape[0]
    g = _closed_columns(green, gap)
    run = np.cumprod(g[::-1], axis=0)
    tops = np.asarray(h - run.sum(axis=0), dtype=np.int64)
    # A column whose bottom is not carpet (the robot's own foot filling a lower camera's image,
    # a robot close in front): the top of its lowest run of carpet at least as long as a
    # bridged gap twice over, so that the carpet beyond still tells where its edge is.
    min_run = 2 * gap + 1
    for c in np.flatnonzero(tops >= h).tolist():
        col = np.concatenate([[False], g[:, c], [False]]).astype(np.int8)
        d = np.diff(col)
        starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
        long = np.flatnonzero(ends - starts >= min_run)
        if len(long):
            tops[c] = int(starts[long[-1]])
    return tops


Line = tuple[float, float]
"""row = slope * column + intercept."""


ABOVE_WEIGHT = 2.0
"""A column whose carpet reaches above a boundary counts against it this many times as much
as a fitting column counts for it: something can stand in front of the carpet's edge (a robot,
a goal and its net), but the carpet cannot go on beyond it."""


def _inliers(
    pred: NDArray[np.float64],
    tops: NDArray[np.float64],
    seen: NDArray[np.bool_],
    censored: NDArray[np.bool_],
    tol: float,
) -> NDArray[np.bool_]:
    """Columns a boundary `pred` (.., columns) explains: the top within `tol` of it, or a
    column green up to the image's top (`censored`) under a boundary at or above it."""
    return (seen & (np.abs(tops - pred) <= tol)) | (censored & (pred <= tol))


def _score(
    pred: NDArray[np.float64],
    tops: NDArray[np.float64],
    seen: NDArray[np.bool_],
    censored: NDArray[np.bool_],
    tol: float,
) -> NDArray[np.float64]:
    """Fitting columns minus `ABOVE_WEIGHT` times the columns whose carpet goes on above it."""
    fit = _inliers(pred, tops, seen, censored, tol).sum(axis=-1)
    above = ((seen | censored) & (tops < pred - tol)).sum(axis=-1)
    return np.asarray(fit - ABOVE_WEIGHT * above, np.float64)


@functools.lru_cache(maxsize=64)
def _pairs(n: int) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """`np.triu_indices(n, 1)`, built once per size."""
    i, j = np.triu_indices(n, 1)
    i.setflags(write=False)
    j.setflags(write=False)
    return i, j


def _best_line(
    cols: NDArray[np.float64],
    tops: NDArray[np.float64],
    candidates: NDArray[np.bool_],
    seen: NDArray[np.bool_],
    censored: NDArray[np.bool_],
    tol: float,
    other: NDArray[np.float64] | None,
    max_points: int = 40,
) -> tuple[Line, float] | None:
    """The line through two of the `candidates` columns' tops with the best `_score` (with
    `other`, as the upper envelope max(line, other)); every pair of an even subsample is
    tried, so the result is deterministic."""
    idx = np.flatnonzero(candidates)
    if len(idx) < 2:
        return None
    pick = idx[np.round(np.linspace(0, len(idx) - 1, min(max_points, len(idx)))).astype(int)]
    i, j = _pairs(len(pick))
    x0, x1 = cols[pick[i]], cols[pick[j]]
    keep = x1 - x0 >= 3.0
    if not keep.any():
        return None
    x0, x1 = x0[keep], x1[keep]
    y0, y1 = tops[pick[i[keep]]], tops[pick[j[keep]]]
    m = (y1 - y0) / (x1 - x0)
    b = y0 - m * x0
    # One compiled pass over the pairs and columns (the numpy form, `_score` of a
    # (pairs, columns) array, was most of the field boundary's time).
    score = np.empty(len(m), np.float64)
    env = tops if other is None else other
    line_scores(m, b, tops, seen, censored, tol, ABOVE_WEIGHT, env, other is not None, score)
    k = int(np.argmax(score))
    return (float(m[k]), float(b[k])), float(score[k])


def _refit(
    line: Line,
    cols: NDArray[np.float64],
    tops: NDArray[np.float64],
    sel: NDArray[np.bool_],
) -> Line:
    """Least squares through the selected columns' tops (the line itself if too few)."""
    if np.count_nonzero(sel) < 3 or np.ptp(cols[sel]) < 2.0:
        return line
    x, y = cols[sel], tops[sel]
    # Least squares in closed form about the means (np.polyfit's figures to rounding, at a
    # tenth of its time).
    xm, ym = float(x.mean()), float(y.mean())
    dx = x - xm
    m = float(dx @ (y - ym)) / float(dx @ dx)
    return m, ym - m * xm


def running_median(tops: NDArray[np.int64], k: int) -> NDArray[np.int64]:
    """The median of each `k` (odd) consecutive column tops centred on each column, the
    edges replicated (`kernels.running_median`; `running_median_numpy` is the reference)."""
    padded = np.pad(tops, k // 2, mode="edge").astype(np.int64)
    out = np.empty(len(tops), np.int64)
    kernels.running_median(padded, k, out)
    return out


def running_median_numpy(tops: NDArray[np.int64], k: int) -> NDArray[np.int64]:
    padded = np.pad(tops, k // 2, mode="edge")
    win = np.lib.stride_tricks.sliding_window_view(padded, k)
    return np.asarray(np.median(win, axis=1).astype(np.int64), np.int64)


def fit_boundary(tops: NDArray[np.int64], height: int, tol: float, min_gain: int) -> list[Line]:
    """One line, or two whose upper envelope (the larger row) is the boundary (a corner of the
    carpet in view), fitted to the column tops of a `height`-row image by exhaustive pair
    sampling; a top below the line (a robot in front of the edge) is an outlier, not evidence.
    The second line is kept only when it explains `min_gain` more columns. Empty: no green
    column; a column green to the top puts the boundary at or above the image's top."""
    w = len(tops)
    cols = np.arange(w, dtype=np.float64)
    t = tops.astype(np.float64)
    has = tops < height
    censored = has & (tops <= 0)
    seen = has & ~censored
    if not seen.any():
        return [(0.0, 0.0)] if censored.any() else []
    if np.count_nonzero(seen) < 2:
        return [(0.0, float(t[seen][0]))]
    # Columns green to the top are candidates at row 0 (the boundary at the image's top).
    found = _best_line(cols, t, seen | censored, seen, censored, tol, None)
    if found is None:
        return [(0.0, float(np.median(t[seen])))]
    l1, _ = found
    p1 = l1[0] * cols + l1[1]
    in1 = _inliers(p1, t, seen, censored, tol)
    l1 = _refit(l1, cols, t, in1 & seen)
    p1 = l1[0] * cols + l1[1]
    score1 = float(_score(p1, t, seen, censored, tol))
    rest = (seen | censored) & ~_inliers(p1, t, seen, censored, tol)
    second = _best_line(cols, t, rest, seen, censored, tol, p1)
    if second is None or second[1] < score1 + min_gain:
        return [l1]
    l2 = second[0]
    p2 = l2[0] * cols + l2[1]
    env = np.maximum(p1, p2)
    ok = _inliers(env, t, seen, censored, tol) & seen
    # Each line refitted on the columns where it is the envelope.
    l1 = _refit(l1, cols, t, ok & (p1 >= p2))
    l2 = _refit(l2, cols, t, ok & (p2 > p1))
    return [l1, l2]


def boundary_rows(lines: list[Line], width: int) -> NDArray[np.float64]:
    """Per column (of `width`), the upper envelope of `lines` (the largest row)."""
    return _envelope_at(lines, np.arange(width, dtype=np.float64))


def extract_field(
    image: U8, p: FieldParams, half: U8 | None = None, camera: CameraModel | None = None
) -> FieldExtraction | None:
    """Boundary and mask of the field in an RGB image; None when too little green is seen.
    `half`, the image at half size, saves a resize when given. With `camera`, green above its
    horizon is not carpet."""
    h, w = image.shape[:2]
    s = p.downsample
    if half is not None and s % 2 == 0:
        small = u8(cv2.resize(half, (w // s, h // s), interpolation=cv2.INTER_AREA))
    else:
        small = u8(cv2.resize(image, (w // s, h // s), interpolation=cv2.INTER_AREA))
    hsv = u8(cv2.cvtColor(small, cv2.COLOR_RGB2HSV))
    green = green_mask(hsv, p)
    sh, sw = green.shape
    if cv2.countNonZero(green) < p.min_green_fraction * sh * sw:
        return None
    carpet = carpet_mask(hsv, green, p)
    tops = column_tops(carpet, p.column_gap_px)
    if camera is not None:
        horizon = _horizon_small(camera, sw, s)
        if horizon is not None:
            tops = np.where(tops < sh, np.maximum(tops, horizon), tops)
    if p.median_columns > 1:
        # Isolated columns whose green reaches far up (green things beyond the field) are
        # removed before the fit.
        tops = running_median(tops, p.median_columns | 1)
    lines = fit_boundary(tops, sh, p.fit_tolerance_px / s, p.second_line_min_columns)
    if not lines:
        return None
    rows_small = np.clip(boundary_rows(lines, sw), 0.0, float(sh))
    # Reduced column c covers full columns [c s, (c + 1) s); a top row r is the full row r s.
    cols_full = np.arange(w, dtype=np.float64)
    rows = np.clip(_envelope_at(lines, (cols_full + 0.5) / s - 0.5) * s, 0.0, float(h))
    mask = (np.arange(sh)[:, None] >= np.ceil(rows_small)[None, :] - 0.5).astype(np.uint8) * 255
    poly = _polygon(lines, w, h, s)
    return FieldExtraction(rows, poly, u8(mask), carpet, hsv, s)


def _envelope_at(lines: list[Line], x: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.asarray(np.max(np.array([m * x + b for m, b in lines]), axis=0), np.float64)


def _polygon(lines: list[Line], w: int, h: int, s: int) -> NDArray[np.float64]:
    """Outline of the region below the boundary: its ends, the lines' crossing when inside the
    image, the bottom corners; full-resolution pixels."""
    xs = [0.0, float(w - 1)]
    if len(lines) == 2:
        (m1, b1), (m2, b2) = lines
        if abs(m1 - m2) > 1e-9:
            xc = ((b2 - b1) / (m1 - m2) + 0.5) * s - 0.5
            if 0.0 < xc < w - 1:
                xs.insert(1, float(xc))
    x = np.array(xs)
    y = np.clip(_envelope_at(lines, (x + 0.5) / s - 0.5) * s, 0.0, float(h))
    pts = [(float(a), float(b)) for a, b in zip(x, y, strict=True)]
    pts += [(float(w - 1), float(h)), (0.0, float(h))]
    return np.array(pts, np.float64)


def _horizon_small(camera: CameraModel, sw: int, s: int) -> NDArray[np.int64] | None:
    """Per reduced column, the first reduced row below the camera's horizon (None when the
    horizon is not defined)."""
    us = np.array([0.0, (sw - 1) * s + s / 2.0])
    hz = np.array([camera.horizon_row(float(u)) for u in us])
    if not np.isfinite(hz).all():
        return None
    cols_full = (np.arange(sw) + 0.5) * s - 0.5
    row_full = np.interp(cols_full, us, hz)
    return np.asarray(np.clip(np.ceil(row_full / s), 0, None), np.int64)


LOWER_IN_FIELD_MARGIN_PX = 8.0
"""`lower_view_in_field`: the lower camera's far edge lies this far (upper-image pixels) below
the upper camera's field boundary."""


def lower_view_in_field(
    upper: FieldExtraction, upper_cam: CameraModel, lower_cam: CameraModel
) -> bool:
    """Whether the upper camera's field boundary of the same moment shows the ground the lower
    camera sees to be carpet: the far edge of the lower image (its top corners and middle, on
    the ground) lies inside the upper image, `LOWER_IN_FIELD_MARGIN_PX` below the upper
    boundary. The carpet is convex and holds the robot's feet, so the nearer ground the lower
    camera sees lies on it too; its own field boundary then need not be extracted (the lower
    camera's search is limited by nothing, as when too little grass is seen). False where the
    upper camera does not show that edge (its top above the horizon, beyond the upper image)."""
    k = lower_cam.intrinsics
    far = np.array([[0.0, 0.0], [(k.width - 1) / 2.0, 0.0], [k.width - 1.0, 0.0]])
    g, ok = lower_cam.pixel_to_ground(far)
    if not ok.all():
        return False
    uv, front = upper_cam.project(np.column_stack([g, np.zeros(len(g))]))
    if not front.all():
        return False
    ku = upper_cam.intrinsics
    u, v = uv[:, 0], uv[:, 1]
    if not (np.all(u >= 0.0) and np.all(u <= ku.width - 1.0) and np.all(v <= ku.height - 1.0)):
        return False
    cols = np.clip(np.round(u).astype(np.int64), 0, len(upper.rows) - 1)
    return bool(np.all(v >= upper.rows[cols] + LOWER_IN_FIELD_MARGIN_PX))
