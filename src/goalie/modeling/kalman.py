"""Kalman filter helpers on the keeper's path as pure functions (DESIGN.md, convention 3): the
closed-form 2x2 eigenvalues and the 4x4 covariance rotation the ball model uses, and the NEES
consistency metric. The filter's predict / update steps run in the compiled kernels of
`ball_filter_kernels.py`; their numpy reference (and the rolling-friction model's) is kept in the
tests (`tests/modeling/kalman_reference.py`), which hold the kernels to it.

State layout of the ball model: (x, y, vx, vy), metres and m/s."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def nees(x_est: Array, p: Array, x_true: Array) -> float:
    """Normalised estimation error squared e^T P^-1 e (expected value: the state dimension)."""
    e = x_true - x_est
    return float(e @ np.linalg.solve(p, e))


def max_eig_sym2(a: float, b: float, d: float) -> float:
    """Largest eigenvalue of the symmetric 2x2 matrix [[a, b], [b, d]] (closed form)."""
    return 0.5 * (a + d) + math.hypot(0.5 * (a - d), b)


def min_eig_sym2(a: float, b: float, d: float) -> float:
    """Smallest eigenvalue of the symmetric 2x2 matrix [[a, b], [b, d]] (closed form)."""
    return 0.5 * (a + d) - math.hypot(0.5 * (a - d), b)


def rotate_cov4(p: Sequence[Sequence[float]], theta: float) -> list[list[float]]:
    """Covariance of (x, y, vx, vy) under a rotation of both position and velocity by theta:
    R P R^T with R = diag(r, r), block by block in floats (`p` nested floats, e.g. a numpy
    array's `tolist()`; numpy's per-call overhead on a 4x4 would be most of the cost)."""
    c, s = math.cos(theta), math.sin(theta)
    out = [[0.0] * 4 for _ in range(4)]
    for i in (0, 2):
        for j in (0, 2):
            a, b = p[i][j], p[i][j + 1]
            d, e = p[i + 1][j], p[i + 1][j + 1]
            # r B first, then (r B) r^T
            g, h = c * a - s * d, c * b - s * e
            k, m = s * a + c * d, s * b + c * e
            out[i][j], out[i][j + 1] = g * c - h * s, g * s + h * c
            out[i + 1][j], out[i + 1][j + 1] = k * c - m * s, k * s + m * c
    return out
