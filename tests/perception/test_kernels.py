"""The vision's compiled kernels against the numpy code they replace."""

from __future__ import annotations

import cv2
import numpy as np

from goalie.perception.ball import mean_shift_numpy
from goalie.perception.kernels import disc_mean_shift


def test_disc_mean_shift_equals_the_numpy_mean_shift() -> None:
    """Blobs, lines and noise: the same centre to the last bit and the same count, and no
    result where the disc holds nothing."""
    rng = np.random.default_rng(5)
    n_ok = n_none = 0
    for _ in range(80):
        fg = np.zeros((int(rng.integers(10, 80)), int(rng.integers(10, 80))), np.uint8)
        h, w = fg.shape
        for _ in range(int(rng.integers(0, 3))):
            c = (int(rng.integers(0, w)), int(rng.integers(0, h)))
            cv2.circle(fg, c, int(rng.integers(2, 15)), 255, -1)
        if rng.random() < 0.5:
            cv2.line(fg, (0, int(rng.integers(0, h))), (w - 1, int(rng.integers(0, h))), 255, 2)
        fg[rng.random(fg.shape) < 0.02] = 255
        x, y, r = float(rng.uniform(0, w)), float(rng.uniform(0, h)), float(rng.uniform(2, 20))
        want = mean_shift_numpy(fg, x, y, r, 5, 1.15 * r)
        got = disc_mean_shift(fg, x, y, r, 5, 1.15 * r)
        assert got[0] == want[0]
        if want[0]:
            assert (got[1], got[2], got[3]) == (want[1], want[2], want[3])
            n_ok += 1
        else:
            n_none += 1
    assert n_ok > 20 and n_none > 0
