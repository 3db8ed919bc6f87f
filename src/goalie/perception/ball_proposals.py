"""Ball proposals without a camera pose: a centre-surround search over scales.

A black-and-white ball is brighter than the grass around it in min(R, G, B) (white is bright in
every channel, green is dark in red and blue), whatever the camera's colour cast and whatever
the dark patches look like. At each radius of a geometric series the mean of a square of side
~1.5 r (the ball's core) minus the mean of the square ring out to ~3.2 r (the grass around it)
is computed with box filters, on the half-size image for small radii and the quarter-size one
for large radii; local maxima of that contrast, below the field boundary, are proposals:
the strongest few per radius after non-maximum suppression at that radius. The patch verifier
(`ball_verifier`) or the patch network (`ball_cnn`) decides which proposal is a ball."""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from goalie.perception import kernels
from goalie.perception.cvtypes import U8, f64
from goalie.perception.params import BallSearchParams

F64 = NDArray[np.float64]
F32 = NDArray[np.float32]
EXPECTED_STEP = 1.3
"""Pose-guided search: radii a factor EXPECTED_STEP^2 apart, each taking the peaks whose row
expects a radius within a factor EXPECTED_STEP of it."""
REFERENCE_WIDTH_PX = 640.0
"""The radii searched are given for an image this wide and scale with the image width."""


def _min_channel(rgb: U8, size: tuple[int, int], style: str = "bw") -> NDArray[np.float32]:
    """min(R, G, B) at `size`; for the orange ball R - G (orange is far redder than grass)."""
    same = rgb.shape[:2] == (size[1], size[0])
    small = rgb if same else cv2.resize(rgb, size, interpolation=cv2.INTER_AREA)
    if style == "orange":
        return np.asarray(small[:, :, 0], np.float32) - np.asarray(small[:, :, 1], np.float32)
    # cv2.min per channel pair: numpy's min over the last axis costs ten times more here.
    lo = cv2.min(cv2.min(small[:, :, 0], small[:, :, 1]), small[:, :, 2])
    return np.asarray(lo, np.float32)


def _size(w: int, h: int, s: int) -> tuple[int, int]:
    return max(1, w // s), max(1, h // s)


def _level_rgb(image: U8, s: int, pyramid: dict[int, U8], half_rgb: U8 | None) -> U8:
    """The image `s` (a power of two) times smaller, INTER_AREA: the caller's half-size image
    for 2, else halved from the next finer level (each level once per image: a full-size
    area resize per level was most of the search's cost)."""
    h, w = image.shape[:2]
    if s <= 1:
        return image
    got = pyramid.get(s)
    if got is not None:
        return got
    size = _size(w, h, s)
    if s == 2 and half_rgb is not None and half_rgb.shape[:2] == size[::-1]:
        out = half_rgb
    else:
        finer = _level_rgb(image, s // 2, pyramid, half_rgb)
        out = np.asarray(cv2.resize(finer, size, interpolation=cv2.INTER_AREA), np.uint8)
    pyramid[s] = out
    return out


def centre_surround(img: NDArray[np.float32], r: float) -> NDArray[np.float32]:
    """Mean of the square of side ~1.5 r around each pixel minus the mean of the ring around
    it out to side ~3.2 r (pixels of `img`)."""
    k1 = max(1, round(1.5 * r)) | 1
    k2 = max(k1 + 2, round(3.2 * r) | 1)
    a1 = cv2.boxFilter(img, -1, (k1, k1), borderType=cv2.BORDER_REPLICATE)
    a2 = cv2.boxFilter(img, -1, (k2, k2), borderType=cv2.BORDER_REPLICATE)
    ring = (a2 * float(k2 * k2) - a1 * float(k1 * k1)) / float(k2 * k2 - k1 * k1)
    return np.asarray(a1 - ring, np.float32)


@dataclass(frozen=True)
class _LevelRows:
    """Per row and column of a level `s` times smaller, what the peaks there are checked
    against (the same for every radius searched on that level: computed once)."""

    vs: F64
    """The full-resolution row of each level row."""
    expected: F64 | None
    """The radius expected at it (pose-guided search), full-resolution pixels."""
    boundary: F64 | None
    """The field boundary's row at each level column's full-resolution column."""
    boundary_min: float | None
    """The highest boundary row anywhere (None: no boundary or a NaN in it)."""


def _level_rows(
    expected_rows: F64 | None, boundary_rows: F64 | None, w: int, h: int, level: U8 | F32, s: int
) -> _LevelRows:
    lh, lw = level.shape[:2]
    vs = np.asarray((np.arange(lh) + 0.5) * s - 0.5, np.float64)
    re = None
    if expected_rows is not None:
        re = expected_rows[np.clip(np.round(vs).astype(np.int64), 0, h - 1)]
    bcol = bmin = None
    if boundary_rows is not None and len(boundary_rows) == w:
        us = (np.arange(lw) + 0.5) * s - 0.5
        bcol = boundary_rows[np.clip(np.round(us).astype(np.int64), 0, w - 1)]
        if np.isfinite(boundary_rows).all():
            bmin = float(boundary_rows.min())
    return _LevelRows(vs, re, bcol, bmin)


def _band(rows: _LevelRows, r_full: float) -> tuple[int, int] | None:
    """Rows [y0, y1) of a level where a peak of radius `r_full` can count: the rows expecting
    a radius within a factor EXPECTED_STEP of it, not above the field boundary everywhere;
    None if there are none."""
    assert rows.expected is not None
    re = rows.expected
    with np.errstate(invalid="ignore"):
        ok = (re >= r_full / EXPECTED_STEP) & (re <= r_full * EXPECTED_STEP)
    if rows.boundary_min is not None:
        ok &= rows.vs >= rows.boundary_min - r_full
    idx = np.flatnonzero(ok)
    if len(idx) == 0:
        return None
    return int(idx[0]), int(idx[-1]) + 1


def suppress(us: F64, vs: F64, radius: float, n_keep: int) -> NDArray[np.int64]:
    """Indices of the peaks (`us`, `vs`, strongest first) that greedy non-maximum
    suppression keeps: each one farther than `radius` from every kept one, at most `n_keep`
    (`kernels.greedy_suppression`)."""
    kept = np.empty(min(max(n_keep, 1), len(us)), np.int64)  # the first is always kept
    if len(kept) == 0:
        return kept
    n = kernels.greedy_suppression(
        np.ascontiguousarray(us, np.float64),
        np.ascontiguousarray(vs, np.float64),
        radius,
        n_keep,
        kept,
    )
    return kept[:n]


def suppress_numpy(us: F64, vs: F64, radius: float, n_keep: int) -> NDArray[np.int64]:
    """`suppress` in numpy: the kept peaks' neighbours marked at once (the reference)."""
    kept: list[int] = []
    suppressed = np.zeros(len(us), bool)
    for j in range(len(us)):
        if suppressed[j]:
            continue
        kept.append(j)
        if len(kept) >= n_keep:
            break
        suppressed |= np.hypot(us - us[j], vs - vs[j]) < radius
    return np.array(kept, np.int64)


def ball_proposals(
    image: U8,
    boundary_rows: F64 | None,
    p: BallSearchParams,
    expected_rows: F64 | None = None,
    style: str = "bw",
    per_radius: int | None = None,
    band: bool = True,
    half_rgb: U8 | None = None,
) -> F64:
    """Proposals (N, 4): contrast, centre u, v and radius (full-resolution pixels), strongest
    first, at most `p.proposals_per_radius` per radius (the contrast is not comparable across
    radii: the white between a ball's black patches wins at small radii). Empty for an image
    it cannot read.

    With `expected_rows` (the keeper's path: the radius a ball would have, per image row, from
    the camera pose; NaN above the horizon) only the radii some row expects are searched, a
    peak counts only where its row expects about that radius, and its radius is the expected
    one. `style` "orange" searches R - G instead of min(R, G, B). `per_radius` overrides
    `p.proposals_per_radius`. `band` False filters the whole image at every radius (the same
    proposals, slower; for tests). `half_rgb`: the image at half size (INTER_AREA), when the
    caller has it already."""
    empty = np.zeros((0, 4), np.float64)
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        return empty
    h, w = image.shape[:2]
    if h < 16 or w < 16:
        return empty
    image = np.ascontiguousarray(image)
    levels: dict[int, NDArray[np.float32]] = {}
    pyramid: dict[int, U8] = {}
    tables: dict[int, _LevelRows] = {}
    found: list[tuple[float, float, float, float]] = []
    size = w / REFERENCE_WIDTH_PX
    n_keep = p.proposals_per_radius if per_radius is None else per_radius
    radii = [r * size for r in p.radii_px]
    if expected_rows is not None:
        if len(expected_rows) != h:
            return empty
        ok = np.isfinite(expected_rows)
        if not ok.any():
            return empty
        lo, hi = float(expected_rows[ok].min()), float(expected_rows[ok].max())
        step = EXPECTED_STEP
        radii = []
        r = max(2.0, lo)
        while r <= hi * step:
            radii.append(r)
            r *= step * step
    for r_full in radii:
        if not (math.isfinite(r_full) and 2.0 <= r_full <= 0.5 * min(h, w)):
            continue
        # The coarsest level (half size or smaller) where the radius spans >= 3.5 pixels.
        s = 2
        while r_full / (2 * s) >= 3.5 and s < 16:
            s *= 2
        if s not in levels:
            levels[s] = _min_channel(_level_rgb(image, s, pyramid, half_rgb), _size(w, h, s), style)
        img = levels[s]
        if s not in tables:
            tables[s] = _level_rows(expected_rows, boundary_rows, w, h, img, s)
        tab = tables[s]
        r = r_full / s
        y0, y1 = 0, img.shape[0]
        if expected_rows is not None and band:
            # Only the band of rows that expect about this radius (and lie below the field
            # boundary) can give a peak: the filters run on it and the rows the filters need
            # around it, the same responses there for a fraction of the work.
            band_rows = _band(tab, r_full)
            if band_rows is None:
                continue
            y0, y1 = band_rows
        pad = round(3.2 * r) // 2 + 3
        c0, c1 = max(0, y0 - pad), min(img.shape[0], y1 + pad)
        resp = centre_surround(img[c0:c1], r)
        peak = cv2.dilate(resp, np.ones((3, 3), np.uint8))
        ys, xs = np.nonzero(((resp >= peak) & (resp > p.min_contrast))[y0 - c0 : y1 - c0])
        if len(xs) == 0:
            continue
        ys = ys + (y0 - c0)
        vals = resp[ys, xs]
        ys = ys + c0
        us = (xs + 0.5) * s - 0.5
        vs = tab.vs[ys]
        keep: list[tuple[float, float, float, float]] = []
        # Peaks above the field boundary, or (pose-guided) on rows expecting another radius,
        # dropped at once; then the strongest, spread out by non-maximum suppression.
        ok = np.ones(len(vals), bool)
        if tab.boundary is not None:
            row = tab.boundary[xs]
            ok &= ~(np.isfinite(row) & (vs < row - r_full))
        rr_all = np.full(len(vals), float(r_full))
        if tab.expected is not None:
            re = tab.expected[ys]
            with np.errstate(invalid="ignore"):
                ok &= (re >= r_full / EXPECTED_STEP) & (re <= r_full * EXPECTED_STEP)
            rr_all = re
        idx = np.flatnonzero(ok)
        order = idx[np.argsort(-vals[idx])][: 20 * n_keep]
        # Greedy suppression, strongest first: a peak within nms_fraction r of a kept one
        # is dropped (one compiled pass).
        for j in suppress(f64(us[order]), vs[order], p.nms_fraction * r_full, n_keep).tolist():
            k = int(order[j])
            keep.append((float(vals[k]), float(us[k]), float(vs[k]), float(rr_all[k])))
        found += keep
    found.sort(key=lambda t: -t[0])
    return np.array(found, np.float64).reshape(-1, 4)
