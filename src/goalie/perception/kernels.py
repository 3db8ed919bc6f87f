"""Compiled kernels of the vision's hot loops (`goalie.jit`): the work that numpy would do as
dozens of passes over large temporary arrays or as Python loops over small ones. Each keeps
the arithmetic of the numpy code it replaces (tests compare them)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from goalie.jit import njit

F64 = NDArray[np.float64]


@njit
def line_scores(
    m: F64,
    b: F64,
    tops: F64,
    seen: NDArray[np.bool_],
    censored: NDArray[np.bool_],
    tol: float,
    above_weight: float,
    other: F64,
    use_other: bool,
    out: F64,
) -> None:
    """`field_boundary._score` of each line row = m[k] c + b[k] over the columns c of `tops`
    (with `use_other`, of the upper envelope max(line, other)) into `out[k]`: the columns the
    line explains (a seen column's top within `tol`, a censored one under a line at or above
    `tol`) minus `above_weight` times those whose top lies above the line by more than `tol`."""
    n = tops.shape[0]
    for k in range(m.shape[0]):
        mk = m[k]
        bk = b[k]
        fit = 0
        above = 0
        for c in range(n):
            s = seen[c]
            z = censored[c]
            if not (s or z):
                continue
            pred = mk * c + bk
            if use_other and other[c] > pred:
                pred = other[c]
            t = tops[c]
            if s:
                if abs(t - pred) <= tol:
                    fit += 1
            elif pred <= tol:
                fit += 1
            if t < pred - tol:
                above += 1
        out[k] = fit - above_weight * above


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
def disc_mean_shift(
    mask: NDArray[np.uint8], x: float, y: float, r: float, iterations: int, r_count: float
) -> tuple[bool, float, float, int]:
    """`ball.refine`'s mean shift: `iterations` times, (x, y) moves to the mean (col, row) of
    the mask's set pixels within `r` of it; then the set pixels within `r_count` of it are
    counted. (ok, x, y, count); not ok when no set pixel lies within `r` at some step. Sums of
    pixel indices are exact, so the means are those numpy computes."""
    h, w = mask.shape
    r2 = r * r
    for _ in range(iterations):
        sx = 0
        sy = 0
        n = 0
        for row in range(h):
            dy = row - y
            for col in range(w):
                if mask[row, col] == 0:
                    continue
                dx = col - x
                if dx * dx + dy * dy <= r2:
                    sx += col
                    sy += row
                    n += 1
        if n == 0:
            return False, x, y, 0
        x = sx / n
        y = sy / n
    rc2 = r_count * r_count
    count = 0
    for row in range(h):
        dy = row - y
        for col in range(w):
            if mask[row, col] != 0:
                dx = col - x
                if dx * dx + dy * dy <= rc2:
                    count += 1
    return True, x, y, count
