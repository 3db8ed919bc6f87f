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
    `tol`) minus `above_weight` times those whose top lies above the line by more than `tol`.
    A column is seen or censored, not both (as `fit_boundary` makes them)."""
    n = tops.shape[0]
    # Branch-free over the columns (seen and censored as 0/1 counts) so that the compiler
    # vectorises the inner loops: 2-3 times faster than testing each column.
    sv = np.empty(n, np.int64)
    zv = np.empty(n, np.int64)
    for c in range(n):
        sv[c] = 1 if seen[c] else 0
        zv[c] = 1 if censored[c] else 0
    for k in range(m.shape[0]):
        mk = m[k]
        bk = b[k]
        fit = 0
        above = 0
        if use_other:
            for c in range(n):
                p0 = mk * c + bk
                o = other[c]
                pred = o if o > p0 else p0
                t = tops[c]
                fit += sv[c] * (abs(t - pred) <= tol) + zv[c] * (pred <= tol)
                above += (sv[c] + zv[c]) * (t < pred - tol)
        else:
            for c in range(n):
                pred = mk * c + bk
                t = tops[c]
                fit += sv[c] * (abs(t - pred) <= tol) + zv[c] * (pred <= tol)
                above += (sv[c] + zv[c]) * (t < pred - tol)
        out[k] = fit - above_weight * above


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


@njit
def box_means(
    ii: NDArray[np.int32] | F64,
    a: NDArray[np.int64],
    b: NDArray[np.int64],
    c: NDArray[np.int64],
    d: NDArray[np.int64],
    out: F64,
) -> None:
    """`posts._box_means`' sums: the mean colour of each box (columns [a, b), rows [c, d),
    indices into the integral image `ii` (H + 1, W + 1, 3) of the window that holds them)
    into `out` (N, 3); a box of no area is divided by 1, as there."""
    for i in range(a.shape[0]):
        ai, bi, ci, di = a[i], b[i], c[i], d[i]
        area = (bi - ai) * (di - ci)
        div = area if area > 1 else 1
        for ch in range(3):
            s = ii[di, bi, ch] - ii[ci, bi, ch] - ii[di, ai, ch] + ii[ci, ai, ch]
            out[i, ch] = s / div


@njit
def greedy_suppression(
    us: F64, vs: F64, radius: float, n_keep: int, kept: NDArray[np.int64]
) -> int:
    """The ball proposals' non-maximum suppression of peaks (`us`, `vs`) sorted strongest
    first: each peak not within `radius` (Euclidean) of a kept one is kept, up to `n_keep`;
    their indices into `kept[:n]`, n returned (`ball_proposals.suppress_numpy` is the
    reference)."""
    m = us.shape[0]
    suppressed = np.zeros(m, np.bool_)
    n = 0
    for j in range(m):
        if suppressed[j]:
            continue
        kept[n] = j
        n += 1
        if n >= n_keep:
            break
        for q in range(m):
            if np.hypot(us[q] - us[j], vs[q] - vs[j]) < radius:
                suppressed[q] = True
    return n


@njit
def running_median(padded: NDArray[np.int64], k: int, out: NDArray[np.int64]) -> None:
    """`out[c]` the median of `padded[c : c + k]` (k odd), by an insertion sort of each
    window (`field_boundary.running_median_numpy` is the reference)."""
    win = np.empty(k, np.int64)
    for c in range(out.shape[0]):
        for q in range(k):
            x = padded[c + q]
            j = q
            while j > 0 and win[j - 1] > x:
                win[j] = win[j - 1]
                j -= 1
            win[j] = x
        out[c] = win[k // 2]


@njit
def box_bounds(
    x0: F64,
    x1: F64,
    y0: F64,
    y1: F64,
    w: int,
    h: int,
    a: NDArray[np.int64],
    b: NDArray[np.int64],
    c: NDArray[np.int64],
    d: NDArray[np.int64],
) -> bool:
    """`posts._box_means`' pixel bounds of each box: columns [floor x0, ceil x1) and rows
    [floor y0, ceil y1), clipped to the w x h image; whether any box has a positive area."""
    any_area = False
    for i in range(x0.shape[0]):
        a[i] = int(min(max(np.floor(x0[i]), 0.0), float(w)))
        b[i] = int(min(max(np.ceil(x1[i]), 0.0), float(w)))
        c[i] = int(min(max(np.floor(y0[i]), 0.0), float(h)))
        d[i] = int(min(max(np.ceil(y1[i]), 0.0), float(h)))
        if (b[i] - a[i]) * (d[i] - c[i]) > 0:
            any_area = True
    return any_area


@njit
def column_tops(g: NDArray[np.bool_], min_run: int, out: NDArray[np.int64]) -> None:
    """`field_boundary.column_tops_numpy` after its gap closing: per column of `g`, the top
    row of the run that reaches the bottom; a column whose bottom row is not set, the top of
    its lowest run of at least `min_run` rows, else the height."""
    h, w = g.shape
    for c in range(w):
        n = 0
        while n < h and g[h - 1 - n, c]:
            n += 1
        top = h - n
        if n == 0:
            # From the bottom up, the first run long enough (the lowest).
            r = h - 1
            while r >= 0:
                if not g[r, c]:
                    r -= 1
                    continue
                end = r + 1
                while r >= 0 and g[r, c]:
                    r -= 1
                if end - (r + 1) >= min_run:
                    top = r + 1
                    break
        out[c] = top


@njit
def post_edges(
    prof: F64,
    seen: NDArray[np.bool_],
    mid: F64,
    min_contrast: float,
    passed: NDArray[np.bool_],
    jl: NDArray[np.int64],
    jr: NDArray[np.int64],
) -> None:
    """`posts._check_posts`' test of each colour profile (N, S, 3) across a post hypothesis at
    one height (`seen` (N,) where the image shows it; `mid` the S - 2 offsets of the colour
    steps, in half-widths): the strongest step left (`jl`) and right (`jr`) of the axis, and
    whether the bar passed (`posts._post_edges_numpy` is the reference)."""
    s_n = prof.shape[1]
    grad = np.empty(s_n - 2)
    half = s_n // 2
    for i in range(prof.shape[0]):
        for s in range(s_n - 2):
            e0 = prof[i, s + 2, 0] - prof[i, s, 0]
            e1 = prof[i, s + 2, 1] - prof[i, s, 1]
            e2 = prof[i, s + 2, 2] - prof[i, s, 2]
            grad[s] = np.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
        # First maxima, as np.argmax (-1 outside each side's range).
        bl = -np.inf
        br = -np.inf
        il = 0
        ir = 0
        for s in range(s_n - 2):
            gl = grad[s] if -1.8 <= mid[s] <= -0.4 else -1.0
            gr = grad[s] if 0.4 <= mid[s] <= 1.8 else -1.0
            if gl > bl:
                bl, il = gl, s
            if gr > br:
                br, ir = gr, s
        jl[i] = il
        jr[i] = ir
        width = mid[ir] - mid[il]
        ol = max(il - 2, 0)
        orr = min(ir + 4, s_n - 1)
        d0 = prof[i, ol, 0] - prof[i, half, 0]
        d1 = prof[i, ol, 1] - prof[i, half, 1]
        d2 = prof[i, ol, 2] - prof[i, half, 2]
        far_l = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        d0 = prof[i, orr, 0] - prof[i, half, 0]
        d1 = prof[i, orr, 1] - prof[i, half, 1]
        d2 = prof[i, orr, 2] - prof[i, half, 2]
        far_r = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        far = min(far_l, far_r)
        inner = 0.0
        for s in range(il + 3, ir - 2):
            if grad[s] > inner:
                inner = grad[s]
        edge = min(bl, br)
        passed[i] = (
            seen[i]
            and edge >= min_contrast
            and 1.2 <= width <= 2.9
            and far >= min_contrast
            and inner <= 0.6 * edge
        )
