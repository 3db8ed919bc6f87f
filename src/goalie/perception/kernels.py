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
