"""Field extraction (thesis §4.1.3): green segmentation in HSV on a reduced image, narrowed to
the field's own saturation (real cameras see parts of the background as pale green too), a
bottom-up scan per column (the height histogram), column tops far above their neighbours'
running median moved down to it, the convex hull of those points and the two bottom image
corners -> the field boundary (per-column row and polygon) and a field mask."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from goalie.perception.cvtypes import U8, u8
from goalie.perception.params import FieldParams


@dataclass(frozen=True)
class FieldExtraction:
    """Result at full resolution (rows) and at the reduced size (masks)."""

    rows: NDArray[np.float64]
    """Per full-resolution column, the boundary row (pixels); the image height where no field."""
    polygon: NDArray[np.float64]
    """Convex hull (N, 2: col, row), full-resolution pixels."""
    mask_small: U8
    """Field region (inside the hull), reduced size, 0/255."""
    green_small: U8
    """Green pixels, reduced size, 0/255."""
    hsv_small: U8
    scale: int


def green_mask(hsv: U8, p: FieldParams) -> U8:
    lo = np.array([p.hue_min, p.saturation_min, p.value_min], np.uint8)
    hi = np.array([p.hue_max, 255, 255], np.uint8)
    return u8(cv2.inRange(hsv, lo, hi))


def adapt_green(hsv: U8, green: U8, p: FieldParams) -> U8:
    """`green` without the pixels whose saturation is below `adaptive_saturation_fraction` of
    the median saturation of all green pixels: the field is the largest saturated green thing
    in a keeper's view, while grey walls, floors and robots that another camera's colour cast
    makes greenish are paler. (A narrower hue window around the field's hue was tried: on a
    lower-camera view where the keeper's own body fills half the image it picked the body's
    hue.) Unchanged when off or too little green."""
    if p.adaptive_saturation_fraction <= 0:
        return green
    sel = green > 0
    if int(sel.sum()) < 0.05 * sel.size:
        return green
    sat0 = float(np.median(hsv[:, :, 1][sel]))
    lo = np.array([0, round(p.adaptive_saturation_fraction * sat0), 0], np.uint8)
    hi = np.array([180, 255, 255], np.uint8)
    return u8(cv2.bitwise_and(green, cv2.inRange(hsv, lo, hi)))


def column_tops(green: U8, gap: int) -> NDArray[np.int64]:
    """Per column, the top row of the green run that starts at the bottom of the image, allowing
    gaps of up to `gap` non-green rows (so lines and the ball do not stop the scan). A column
    whose bottom rows are not green gives the image height."""
    h = green.shape[0]
    g = green > 0
    if gap > 0:
        # Close vertical gaps (lines, the ball, a foot): the image's bottom edge counts as green
        # so that a thick line at the bottom does not stop the scan.
        k = np.ones((2 * gap + 1, 1), np.uint8)
        padded = np.vstack([g.astype(np.uint8), np.ones((2 * gap + 1, g.shape[1]), np.uint8)])
        g = cv2.morphologyEx(padded, cv2.MORPH_CLOSE, k)[:h] > 0
    run = np.cumprod(g[::-1], axis=0)
    return np.asarray(h - run.sum(axis=0), dtype=np.int64)


def extract_field(image: U8, p: FieldParams, half: U8 | None = None) -> FieldExtraction | None:
    """Boundary and mask of the field in an RGB image; None when too little green is seen.
    `half`, the image at half size, saves a resize when given."""
    h, w = image.shape[:2]
    s = p.downsample
    if half is not None and s % 2 == 0:
        small = u8(cv2.resize(half, (w // s, h // s), interpolation=cv2.INTER_AREA))
    else:
        small = u8(cv2.resize(image, (w // s, h // s), interpolation=cv2.INTER_AREA))
    hsv = u8(cv2.cvtColor(small, cv2.COLOR_RGB2HSV))
    green = adapt_green(hsv, green_mask(hsv, p), p)
    sh, sw = green.shape
    if cv2.countNonZero(green) < p.min_green_fraction * sh * sw:
        return None
    tops = column_tops(green, p.column_gap_px)
    if p.median_columns > 1:
        # Isolated columns whose green reaches far up (green things beyond the field) would
        # pull the convex hull up: a running median removes them.
        k = p.median_columns | 1
        padded = np.pad(tops, k // 2, mode="edge")
        tops = np.median(np.lib.stride_tricks.sliding_window_view(padded, k), axis=1).astype(
            np.int64
        )
    if p.outlier_rows > 0:
        # Green things beyond the field over several columns (a banner, a lit wall, dark
        # clothes in a green cast) stand far above a wide running median of the tops; the
        # hull would follow them. Field corners and slopes move the median too, less so.
        k = max(3, round(p.outlier_window_fraction * sw)) | 1
        padded = np.pad(tops, k // 2, mode="edge")
        wide = np.median(np.lib.stride_tricks.sliding_window_view(padded, k), axis=1)
        tops = np.where(tops < wide - p.outlier_rows, np.round(wide), tops).astype(np.int64)
    cols = np.arange(sw)
    has = tops < sh
    if not has.any():
        return None
    pts = np.column_stack([cols[has], tops[has]]).astype(np.float32)
    pts = np.vstack([pts, [[0, sh], [sw - 1, sh]]]).astype(np.float32)
    hull = np.asarray(cv2.convexHull(pts), np.float32).reshape(-1, 2)
    mask = np.zeros((sh, sw), np.uint8)
    cv2.fillPoly(mask, [np.round(hull).astype(np.int32)], 255)
    # Per-column top of the hull at full resolution: the hull's upper chain, interpolated.
    upper = _upper_chain(hull)
    xs_full = (upper[:, 0] + 0.5) * s - 0.5
    ys_full = upper[:, 1] * s
    cols_full = np.arange(w, dtype=float)
    rows = np.interp(cols_full, xs_full, ys_full)
    poly = np.column_stack([(hull[:, 0] + 0.5) * s - 0.5, hull[:, 1] * s]).astype(np.float64)
    return FieldExtraction(rows, poly, mask, green, hsv, s)


def _upper_chain(hull: NDArray[np.float32]) -> NDArray[np.float64]:
    """The hull vertices on its upper side (smallest row per column), sorted by column."""
    pts = hull.astype(np.float64)
    order = np.lexsort((pts[:, 1], pts[:, 0]))
    pts = pts[order]
    keep = np.ones(len(pts), bool)
    keep[1:] = pts[1:, 0] != pts[:-1, 0]
    pts = pts[keep]
    # Monotone chain, keeping the upper envelope (minimum row in image coordinates).
    chain: list[NDArray[np.float64]] = []
    for p in pts:
        while len(chain) >= 2:
            a, b = chain[-2], chain[-1]
            cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
            if cross <= 0:
                chain.pop()
            else:
                break
        chain.append(p)
    return np.array(chain)
