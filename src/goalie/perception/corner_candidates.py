"""Junction candidates on the inverse-perspective image and the squares traced around them
(thesis §4.1.1): white binarization, convexity defects and polygon vertices -> candidates; the
white runs where a square around a candidate crosses the lines -> arms (`corners.py`
classifies them)."""

from __future__ import annotations

import math
from functools import lru_cache

import cv2
import numpy as np
from numpy.typing import NDArray

from goalie.perception import corner_kernels
from goalie.perception.cvtypes import U8, u8
from goalie.perception.params import CornerParams


def white_mask(ipm_rgb: U8, p: CornerParams) -> U8:
    """Line pixels: bright in every channel (the minimum channel measures whiteness)."""
    r, g, b = cv2.split(ipm_rgb)
    mn = cv2.min(cv2.min(r, g), b)
    mx = cv2.max(cv2.max(r, g), b)
    _, bright = cv2.threshold(mn, p.white_value_min - 1, 255, cv2.THRESH_BINARY)
    _, grey = cv2.threshold(
        cv2.subtract(mx, mn), p.white_saturation_max, 255, cv2.THRESH_BINARY_INV
    )
    return u8(cv2.bitwise_and(bright, grey))


def defect_candidates(mask: U8, depth_px: float) -> list[tuple[float, float]]:
    """Far points of convexity defects deeper than `depth_px` on the outer contours of `mask`."""
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    out: list[tuple[float, float]] = []
    for c in contours:
        if len(c) < 5:
            continue
        hull = cv2.convexHull(c, returnPoints=False)
        if hull is None or len(hull) < 3:
            continue
        try:
            defects = cv2.convexityDefects(c, hull)
        except cv2.error:  # self-intersecting simplified contours
            continue
        if defects is None:
            continue
        for _s, _e, f, d in defects.reshape(-1, 4):
            if d / 256.0 >= depth_px:
                x, y = c[f, 0]
                out.append((float(x), float(y)))
    return out


def polygon_corner_candidates(
    mask: U8, epsilon_px: float, limit: int | None = None
) -> list[tuple[float, float]]:
    """Vertices with a turn of 45-135 degrees of the simplified contours (outer and holes) of
    `mask`, largest contours first; with `limit`, the first `limit` of them (the smaller
    contours are then not simplified at all)."""
    contours, _ = cv2.findContours(mask, cv2.RETR_LIST, cv2.CHAIN_APPROX_SIMPLE)
    out: list[tuple[float, float]] = []
    for c in sorted(contours, key=lambda q: -len(q)):
        if limit is not None and len(out) >= limit:
            return out[:limit]
        if len(c) < 4:
            continue
        poly = np.asarray(cv2.approxPolyDP(c, epsilon_px, True), np.float64).reshape(-1, 2)
        n = len(poly)
        if n < 3:
            continue
        prev = poly - np.roll(poly, 1, axis=0)
        nxt = np.roll(poly, -1, axis=0) - poly
        turn = np.abs(
            np.arctan2(
                prev[:, 0] * nxt[:, 1] - prev[:, 1] * nxt[:, 0],
                prev[:, 0] * nxt[:, 0] + prev[:, 1] * nxt[:, 1],
            )
        )
        sel = (turn > math.pi / 4) & (turn < 3 * math.pi / 4)
        out += [(float(x), float(y)) for x, y in poly[sel]]
    return out if limit is None else out[:limit]


def merge_points(points: list[tuple[float, float]], radius: float) -> list[tuple[float, float]]:
    out: list[list[float]] = []
    for x, y in points:
        for m in out:
            if (m[0] / m[2] - x) ** 2 + (m[1] / m[2] - y) ** 2 <= radius * radius:
                m[0] += x
                m[1] += y
                m[2] += 1
                break
        else:
            out.append([x, y, 1.0])
    return [(m[0] / m[2], m[1] / m[2]) for m in out]


@lru_cache(maxsize=256)
def _perimeter(
    half: int, width: int = 0
) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.int64]]:
    """Offsets (dx, dy) of the pixels of a square of half side `half`, clockwise from the
    top-left corner, and their offsets dy * `width` + dx in a flattened image of that width
    (built once per size: the corner search reads thousands of squares a second)."""
    n = 2 * half
    r = np.arange(-half, half)
    xs = np.concatenate([r, np.full(n, half), -r, np.full(n, -half)])
    ys = np.concatenate([np.full(n, -half), r, np.full(n, half), -r])
    flat = ys * width + xs
    for a in (xs, ys, flat):
        a.setflags(write=False)
    return xs, ys, flat


def square_crossings(
    white: U8,
    valid: U8,
    cx: float,
    cy: float,
    half: int,
    min_run: int,
    max_run: int,
    min_valid: float = 0.97,
) -> list[tuple[float, float]] | None:
    """Midpoints (col, row) of the white runs on the square of half side `half` around
    (cx, cy); None when less than `min_valid` of the square lies in the valid region or a run
    touches the unseen part."""
    frac, runs = square_runs(white, valid, cx, cy, half, min_run, max_run)
    return runs if frac >= min_valid else None


def square_runs(
    white: U8,
    valid: U8,
    cx: float,
    cy: float,
    half: int,
    min_run: int,
    max_run: int,
) -> tuple[float, list[tuple[float, float]] | None]:
    """The fraction of the square of half side `half` around (cx, cy) that lies in the valid
    region, and the midpoints (col, row) of the white runs on it (None when the square leaves
    the image, is all white or all dark, or a run is longer than `max_run`). A run next to the
    unseen part of the square may be cut: it is not listed. (One compiled pass,
    `corner_kernels.square_runs`: the corner search reads dozens of squares per frame;
    `square_runs_numpy` is the reference.)"""
    h, w = white.shape
    rx, ry = round(cx), round(cy)
    if rx - half < 0 or ry - half < 0 or rx + half >= w or ry + half >= h:
        return 0.0, None
    px, py, _ = _perimeter(half)
    buf = np.empty((len(px), 2), np.float64)
    status, frac, n = corner_kernels.square_runs(
        white, valid, rx, ry, px, py, min_run, max_run, buf
    )
    if status == 0:
        return 0.0, None
    if status == 1:
        return frac, None
    return frac, [(float(buf[i, 0]), float(buf[i, 1])) for i in range(n)]


def square_runs_numpy(
    white: U8,
    valid: U8,
    cx: float,
    cy: float,
    half: int,
    min_run: int,
    max_run: int,
) -> tuple[float, list[tuple[float, float]] | None]:
    """The fraction of the square of half side `half` around (cx, cy) that lies in the valid
    region, and the midpoints (col, row) of the white runs on it (None when the square leaves
    the image, is all white or all dark, or a run is longer than `max_run`). A run next to the
    unseen part of the square may be cut: it is not listed."""
    h, w = white.shape
    rx, ry = round(cx), round(cy)
    if rx - half < 0 or ry - half < 0 or rx + half >= w or ry + half >= h:
        return 0.0, None
    px, py, off = _perimeter(half, w)
    flat = off + (ry * w + rx)
    on = white.ravel()[flat] > 0
    n_on = int(np.count_nonzero(on))
    nper = len(on)
    if n_on == 0 or n_on == nper:
        return 0.0, None
    ok = valid.ravel()[flat] > 0
    frac = float(np.count_nonzero(ok)) / nper
    # Runs on the closed perimeter: begins where dark -> white, ends where white -> dark.
    prev = np.empty_like(on)
    prev[0] = on[-1]
    prev[1:] = on[:-1]
    begins = np.flatnonzero(on & ~prev)
    ends = np.flatnonzero(~on & prev)
    if ends[0] < begins[0]:
        ends = np.concatenate([ends[1:], ends[:1]])
    out = []
    for b, e in zip(begins.tolist(), ends.tolist(), strict=True):
        length = (e - b) % nper
        if length < min_run:
            continue
        if length > max_run:
            return frac, None
        # A run next to the unseen part of the square may be cut: it is not counted (the
        # absent-arm check then rejects a junction whose missing arm would lie there).
        if not (ok[(b - 2) % nper] and ok[(e + 1) % nper]):
            continue
        m = (b + (length - 1) // 2) % nper
        # The midpoint of a run that wraps a square corner: take the pixel position itself.
        out.append((float(px[m] + rx), float(py[m] + ry)))
    return frac, out


class Squares:
    """Square readings around one candidate, each half side read once."""

    def __init__(
        self, white: U8, valid: U8, cx: float, cy: float, min_run: int, max_run: int
    ) -> None:
        self.args = (white, valid, cx, cy)
        self.runs = (min_run, max_run)
        self.cache: dict[int, tuple[float, list[tuple[float, float]] | None]] = {}

    def get(self, half: int, min_valid: float) -> list[tuple[float, float]] | None:
        r = self.cache.get(half)
        if r is None:
            r = square_runs(*self.args, half, *self.runs)
            self.cache[half] = r
        return r[1] if r[0] >= min_valid else None


def nested_arms(
    squares: Squares, halves: list[int], min_valid: float
) -> tuple[list[tuple[tuple[float, float], tuple[float, float]]], int]:
    """Arms crossing nested squares of half sides `halves` (pixels, largest first) around
    the candidate of `squares`, using only the visible part of each square: every arm is
    (outermost, innermost) crossing (col, row) and must cross at least two of the squares.
    Also returns the largest half side whose square was usable (0 if none). A square off the
    image, too little in view or lying along a line gives no crossings; a run next to the
    unseen part is not used."""
    cx, cy = squares.args[2], squares.args[3]
    arms: list[list[tuple[float, float]]] = []
    used_half = 0
    for half in halves:
        cr = squares.get(half, min_valid)
        if cr is None:
            continue
        used_half = max(used_half, half)
        taken: set[int] = set()
        for x, y in cr:
            a = math.atan2(y - cy, x - cx)
            best, best_d = -1, 0.6
            for k, arm in enumerate(arms):
                if k in taken:
                    continue
                lx, ly = arm[-1]
                d = angle_diff(math.atan2(ly - cy, lx - cx), a)
                if d < best_d:
                    best, best_d = k, d
            if best >= 0:
                arms[best].append((x, y))
                taken.add(best)
            else:
                arms.append([(x, y)])
                taken.add(len(arms) - 1)
    return [(a[0], a[-1]) for a in arms if len(a) >= 2], used_half


def angle_diff(a: float, b: float) -> float:
    """Absolute difference of two angles, 0..pi."""
    d = (a - b + math.pi) % (2 * math.pi) - math.pi
    return abs(d)
