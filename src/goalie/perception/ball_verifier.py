"""The ball verifier for real images: is there a black-and-white ball of radius r at (u, v)?

The square of side 3 r around the spot (the ball and a ring of what lies around it) is resized
to PATCH x PATCH pixels. Features, chosen to survive another camera's colour cast and
exposure: a histogram of oriented gradients of the patch's min(R, G, B) (Dalal and Triggs' layout:
cells of 6 pixels, 9 unsigned bins, blocks of 2 x 2 cells L2-normalised),
the patch's min(R, G, B) at 8 x 8 normalised by its own mean and spread, and colour statistics
of the disc against the ring (saturation, brightness and the spread of brightness, each relative
to the ring's). A two-layer perceptron (numpy) maps them to p(ball).

Trained by `scripts/train_ball_verifier.py` on rendered frames and one half of the labelled
real images (the weights file records the images of that half, so that `goalie bench vision
--dataset` can report the others, never trained on, separately); weights in
`perception/models/ball_verifier.npz`. Without weights a fixed rule over the colour statistics
is used."""

from __future__ import annotations

import math
import zipfile
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from goalie.perception import mlp
from goalie.perception.patches import square_crop

F64 = NDArray[np.float64]
PATCH = 24
"""Side of the resized patch, pixels."""
CONTEXT = 1.5
"""Half side of the square cut around the spot, in ball radii."""
N_STATS = 8
MODEL_PATH = Path(__file__).resolve().parent / "models" / "ball_verifier.npz"

CELL = 6
"""HOG cell side, pixels of the patch; blocks of 2 x 2 cells, stride one cell."""
BINS = 9
"""Unsigned orientation bins over 0..pi."""
_NC = PATCH // CELL
_CELL_OF = ((np.arange(PATCH)[:, None] // CELL) * _NC + np.arange(PATCH)[None, :] // CELL).ravel()
_YY, _XX = np.mgrid[0:PATCH, 0:PATCH]
_RR = np.hypot(_XX - (PATCH - 1) / 2, _YY - (PATCH - 1) / 2) / (PATCH / (2 * CONTEXT))
"""Distance from the patch centre in ball radii."""
_DISC = _RR <= 0.8
_RING = (_RR >= 1.15) & (_RR <= 1.5)


def crop_patch(image: NDArray[np.uint8], u: float, v: float, r: float) -> NDArray[np.uint8] | None:
    """The square of half side CONTEXT r around (u, v), resized to PATCH x PATCH (RGB); borders
    replicated. None for a bad spot or when the square lies mostly outside the image."""
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        return None
    if not (math.isfinite(u) and math.isfinite(v) and math.isfinite(r)) or r < 1.0:
        return None
    crop = square_crop(image, u, v, CONTEXT * r, 0.4)
    if crop is None:
        return None
    return np.asarray(cv2.resize(crop, (PATCH, PATCH), interpolation=cv2.INTER_AREA), np.uint8)


def hog(grey: NDArray[np.float64]) -> F64:
    """Histogram of oriented gradients of a PATCH x PATCH image, orientation votes split
    linearly between the two nearest bins, weighted by the gradient magnitude."""
    gx = cv2.Sobel(grey, cv2.CV_64F, 1, 0, ksize=1)
    gy = cv2.Sobel(grey, cv2.CV_64F, 0, 1, ksize=1)
    mag = np.hypot(gx, gy).ravel()
    ang = (np.arctan2(gy, gx).ravel() % math.pi) * (BINS / math.pi) - 0.5
    b0 = np.floor(ang)
    f = ang - b0
    b0i = b0.astype(np.int64) % BINS
    b1i = (b0i + 1) % BINS
    n = _NC * _NC * BINS
    hist = np.bincount(_CELL_OF * BINS + b0i, mag * (1.0 - f), n) + np.bincount(
        _CELL_OF * BINS + b1i, mag * f, n
    )
    cells = hist.reshape(_NC, _NC, BINS)
    blocks = np.concatenate(
        [cells[:-1, :-1], cells[:-1, 1:], cells[1:, :-1], cells[1:, 1:]], axis=2
    ).reshape(-1, 4 * BINS)
    blocks = blocks / np.sqrt((blocks * blocks).sum(axis=1, keepdims=True) + 1e-2)
    return np.asarray(np.minimum(blocks, 0.2).ravel(), np.float64)


def patch_vector(patch: NDArray[np.uint8]) -> F64:
    """Features of a PATCH x PATCH RGB patch (see the module docstring)."""
    mn = np.ascontiguousarray(patch.min(axis=2))
    hog_v = hog(mn.astype(np.float64))
    small = cv2.resize(mn, (8, 8), interpolation=cv2.INTER_AREA).astype(np.float64)
    small = (small - small.mean()) / (small.std() + 8.0)
    pf = patch.astype(np.float64) / 255.0
    mx = pf.max(axis=2)
    lo = pf.min(axis=2)
    sat = (mx - lo) / (mx + 0.05)
    green = pf[:, :, 1] - np.maximum(pf[:, :, 0], pf[:, :, 2])
    d_lo, r_lo = lo[_DISC], lo[_RING]
    stats = np.array(
        [
            sat[_DISC].mean() - sat[_RING].mean(),
            d_lo.mean() - r_lo.mean(),
            d_lo.std() - r_lo.std(),
            green[_DISC].mean() - green[_RING].mean(),
            (green[_RING] > 0.04).mean(),
            (d_lo > r_lo.mean() + 0.25).mean(),
            (lo[_DISC] < 0.5 * r_lo.mean() + 0.02).mean(),
            mx[_DISC].std(),
        ]
    )
    return np.concatenate([hog_v, small.ravel(), stats])


def features(image: NDArray[np.uint8], u: float, v: float, r: float) -> F64 | None:
    """Features of the spot (u, v) with radius r (pixels), None where no patch can be cut."""
    p = crop_patch(image, u, v, r)
    return None if p is None else patch_vector(p)


N_FEATURES = len(patch_vector(np.zeros((PATCH, PATCH, 3), np.uint8)))


def rule_scores(x: F64) -> F64:
    """A fixed rule when no weights exist: the disc less saturated, brighter and more varied
    than the ring, and grass around it."""
    s = x[:, -N_STATS:]
    ok = (s[:, 0] < -0.1) & (s[:, 1] > 0.1) & (s[:, 4] > 0.3)
    return np.where(ok, 0.8, 0.1).astype(np.float64)


class BallVerifier:
    """p(ball | patch) for rows of features; `trained_on`: stems of the real images of the
    half the weights were fitted on."""

    def __init__(self, weights: dict[str, F64] | None, trained_on: frozenset[str] = frozenset()):
        if weights is not None and weights["mean"].shape != (N_FEATURES,):
            weights = None  # weights of another feature layout: not usable
        self.weights = weights
        self.trained_on = trained_on

    @staticmethod
    def load(path: Path = MODEL_PATH) -> BallVerifier:
        """The weights at `path`; the fixed rule when the file is missing or unreadable."""
        if not path.is_file():
            return BallVerifier(None)
        try:
            with np.load(path, allow_pickle=False) as z:
                w = {k: np.asarray(z[k], np.float64) for k in z.files if k != "trained_on"}
                seen = (
                    frozenset(str(s) for s in z["trained_on"])
                    if "trained_on" in z.files
                    else frozenset()
                )
        except (OSError, ValueError, KeyError, zipfile.BadZipFile):
            return BallVerifier(None)
        if not {"mean", "std", "w1", "b1", "w2", "b2"} <= w.keys():
            return BallVerifier(None, seen)
        return BallVerifier(w, seen)

    def scores(self, x: F64) -> F64:
        if x.ndim != 2 or x.shape[1] != N_FEATURES or len(x) == 0:
            return np.zeros(len(x) if x.ndim >= 1 else 0, np.float64)
        out = rule_scores(x) if self.weights is None else mlp.forward(self.weights, x)
        return np.where(np.isfinite(out), out, 0.0)
