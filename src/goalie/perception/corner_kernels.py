"""Compiled kernels of the corner search (`goalie.jit`): the runs on the squares traced around a
junction candidate and the classification of their crossings. Each keeps the arithmetic of the
numpy code it replaces (tests compare them)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from goalie.jit import njit

F64 = NDArray[np.float64]


@njit
def square_runs(
    white: NDArray[np.uint8],
    valid: NDArray[np.uint8],
    rx: int,
    ry: int,
    px: NDArray[np.int64],
    py: NDArray[np.int64],
    min_run: int,
    max_run: int,
    out: F64,
) -> tuple[int, float, int]:
    """`corner_candidates.square_runs` on the square of perimeter offsets (`px`, `py`) around
    pixel (`rx`, `ry`), which lies inside the image: (status, valid fraction, n) with status 0
    (all white or all dark: no reading), 1 (a run longer than `max_run`: no crossings) or 2
    (the midpoints (col, row) of the `n` counted runs in `out[:n]`)."""
    nper = px.shape[0]
    on = np.empty(nper, np.bool_)
    ok = np.empty(nper, np.bool_)
    n_on = 0
    n_ok = 0
    for i in range(nper):
        r = ry + py[i]
        c = rx + px[i]
        on[i] = white[r, c] > 0
        ok[i] = valid[r, c] > 0
        n_on += on[i]
        n_ok += ok[i]
    if n_on == 0 or n_on == nper:
        return 0, 0.0, 0
    frac = n_ok / nper
    # Runs on the closed perimeter, in the order of their begins (dark -> white); each ends
    # at the next white -> dark step after it.
    begins = np.empty(nper, np.int64)
    ends = np.empty(nper, np.int64)
    nb = 0
    ne = 0
    for i in range(nper):
        prev = on[i - 1] if i > 0 else on[nper - 1]
        if on[i] and not prev:
            begins[nb] = i
            nb += 1
        elif prev and not on[i]:
            ends[ne] = i
            ne += 1
    shift = 1 if ends[0] < begins[0] else 0
    n = 0
    for k in range(nb):
        b = begins[k]
        e = ends[(k + shift) % ne]
        length = (e - b + nper) % nper
        if length < min_run:
            continue
        if length > max_run:
            return 1, frac, 0
        if not (ok[(b - 2 + nper) % nper] and ok[(e + 1) % nper]):
            continue
        m = (b + (length - 1) // 2) % nper
        out[n, 0] = px[m] + rx
        out[n, 1] = py[m] + ry
        n += 1
    return 2, frac, n


@njit
def angle_diff(a: float, b: float) -> float:
    """`corner_candidates.angle_diff`: absolute difference of two angles, 0..pi."""
    d = (a - b + np.pi) % (2 * np.pi) - np.pi
    return abs(d)


@njit
def fit_line(pts: F64) -> tuple[float, float, float, float]:
    """Total least squares line through the points (N, 2): (centre x, y, unit direction x, y),
    the direction the principal axis of their scatter (`corners._fit_line` takes it from an
    SVD: the same line, the direction's sign may differ)."""
    n = pts.shape[0]
    cx = 0.0
    cy = 0.0
    for i in range(n):
        cx += pts[i, 0]
        cy += pts[i, 1]
    cx /= n
    cy /= n
    sxx = 0.0
    syy = 0.0
    sxy = 0.0
    for i in range(n):
        dx = pts[i, 0] - cx
        dy = pts[i, 1] - cy
        sxx += dx * dx
        syy += dy * dy
        sxy += dx * dy
    t = 0.5 * np.arctan2(2.0 * sxy, sxx - syy)
    return cx, cy, np.cos(t), np.sin(t)


@njit
def intersect(
    l1: tuple[float, float, float, float], l2: tuple[float, float, float, float]
) -> tuple[bool, float, float]:
    """`corners._intersect` of two lines (point, direction): (ok, x, y); not ok when they are
    parallel (|det| < 1e-6)."""
    px, py, ux, uy = l1
    qx, qy, vx, vy = l2
    det = -ux * vy + vx * uy
    if abs(det) < 1e-6:
        return False, 0.0, 0.0
    t = (-(qx - px) * vy + vx * (qy - py)) / det
    return True, px + t * ux, py + t * uy


@njit
def classify_junction(
    g: F64,
    centre: F64,
    outer_px: F64,
    inner_px: F64,
    inner_from_centre: bool,
    tol: float,
    tol_x: float,
    out: F64,
) -> int:
    """`corners.classify` of the crossings of an outer and an inner square around a candidate,
    given as IPM pixels (N, 2) and mapped to the ground by the affine 3x3 `g` here (with
    `inner_from_centre`, the inner crossings are halfway from `centre` to the outer ones):
    0 (no junction), 1 (L), 2 (T) or 3 (X), its position and orientation in `out[:3]`."""
    n = outer_px.shape[0]
    if n < 2 or n > 4:
        return 0
    cx = centre[0]
    cy = centre[1]
    outer = np.empty((n, 2))
    for i in range(n):
        c = outer_px[i, 0]
        r = outer_px[i, 1]
        outer[i, 0] = g[0, 0] * c + g[0, 1] * r + g[0, 2]
        outer[i, 1] = g[1, 0] * c + g[1, 1] * r + g[1, 2]
    m = n if inner_from_centre else inner_px.shape[0]
    if m == 0:
        return 0
    inner = np.empty((m, 2))
    for i in range(m):
        if inner_from_centre:
            inner[i, 0] = cx + 0.5 * (outer[i, 0] - cx)
            inner[i, 1] = cy + 0.5 * (outer[i, 1] - cy)
        else:
            c = inner_px[i, 0]
            r = inner_px[i, 1]
            inner[i, 0] = g[0, 0] * c + g[0, 1] * r + g[0, 2]
            inner[i, 1] = g[1, 0] * c + g[1, 1] * r + g[1, 2]
    # Each arm: its outer crossing and the inner crossing nearest in direction.
    arms = np.empty((n, 2, 2))
    angs = np.empty(n)
    around = np.empty(n)
    for i in range(n):
        a = np.arctan2(outer[i, 1] - cy, outer[i, 0] - cx)
        around[i] = a
        best = 0
        best_d = np.inf
        for k in range(m):
            d = angle_diff(np.arctan2(inner[k, 1] - cy, inner[k, 0] - cx), a)
            if d < best_d:
                best, best_d = k, d
        if best_d > 0.6:
            return 0
        arms[i, 0, 0] = inner[best, 0]
        arms[i, 0, 1] = inner[best, 1]
        arms[i, 1, 0] = outer[i, 0]
        arms[i, 1, 1] = outer[i, 1]
        angs[i] = np.arctan2(outer[i, 1] - inner[best, 1], outer[i, 0] - inner[best, 0])
    perp = np.pi / 2
    if n == 2:
        if abs(angle_diff(angs[0], angs[1]) - perp) > tol:
            return 0
        ok, x, y = intersect(fit_line(arms[0]), fit_line(arms[1]))
        if not ok:
            return 0
        u1x = arms[0, 1, 0] - x
        u1y = arms[0, 1, 1] - y
        u2x = arms[1, 1, 0] - x
        u2y = arms[1, 1, 1] - y
        n1 = np.sqrt(u1x * u1x + u1y * u1y)
        n2 = np.sqrt(u2x * u2x + u2y * u2y)
        if n1 < 1e-9 or n2 < 1e-9:  # an arm's end on the intersection: no direction
            return 0
        out[0] = x
        out[1] = y
        out[2] = np.arctan2(u1y / n1 + u2y / n2, u1x / n1 + u2x / n2)
        return 1
    if n == 3:
        for i in range(3):
            j = 1 if i == 0 else 0
            k = 1 if i == 2 else 2
            if abs(angle_diff(angs[j], angs[k]) - np.pi) <= tol and (
                abs(angle_diff(angs[i], angs[j]) - perp) <= tol
            ):
                bar = np.empty((4, 2))
                bar[:2] = arms[j]
                bar[2:] = arms[k]
                ok, x, y = intersect(fit_line(bar), fit_line(arms[i]))
                if not ok:
                    return 0
                out[0] = x
                out[1] = y
                out[2] = np.arctan2(arms[i, 1, 1] - y, arms[i, 1, 0] - x)
                return 2
        return 0
    order = np.argsort(around)
    for i in range(2):
        if abs(angle_diff(angs[order[i]], angs[order[i + 2]]) - np.pi) > tol_x:
            return 0
    p1 = np.empty((4, 2))
    p2 = np.empty((4, 2))
    p1[:2] = arms[order[0]]
    p1[2:] = arms[order[2]]
    p2[:2] = arms[order[1]]
    p2[2:] = arms[order[3]]
    l1 = fit_line(p1)
    l2 = fit_line(p2)
    ok, x, y = intersect(l1, l2)
    if not ok:
        return 0
    # X: the direction of the straighter of the two lines (the halfway line at the circle).
    r1 = 0.0
    r2 = 0.0
    for q in range(4):
        r1 += abs((p1[q, 0] - l1[0]) * l1[3] - (p1[q, 1] - l1[1]) * l1[2])
        r2 += abs((p2[q, 0] - l2[0]) * l2[3] - (p2[q, 1] - l2[1]) * l2[2])
    s = l1 if r1 <= r2 else l2
    out[0] = x
    out[1] = y
    out[2] = np.arctan2(s[3], s[2])
    return 3
