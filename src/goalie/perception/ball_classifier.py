"""The ball patch classifier: a tiny two-layer perceptron in numpy over a small grey patch and
colour statistics of the disc where the ball should be and the ring around it.

Trained by `scripts/train_ball_classifier.py` on patches rendered by the simulator; the
weights live in `perception/models/ball_classifier.npz` (a few kilobytes). Without weights a
fixed rule over the colour statistics is used."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from goalie.perception import mlp
from goalie.perception.patches import square_crop

F64 = NDArray[np.float64]
PATCH = 12
"""Side of the grey patch fed to the classifier, pixels."""
N_STATS = 6
MODEL_PATH = Path(__file__).resolve().parent / "models" / "ball_classifier.npz"

_YY, _XX = np.mgrid[0:PATCH, 0:PATCH]
_RR = np.hypot(_XX - (PATCH - 1) / 2, _YY - (PATCH - 1) / 2) / (PATCH / 2.4)
_DISC = _RR <= 0.85
_RING = (_RR >= 1.1) & (_RR <= 1.2 * 1.25)


def patch_features(
    image: NDArray[np.uint8], u: float, v: float, r: float, orange: bool = False
) -> F64 | None:
    """Features of the square of side 2.4 r around (u, v): the grey patch (PATCH x PATCH,
    normalised) and colour statistics. None when the square is mostly outside the image."""
    half = 1.2 * max(r, 1.0)
    if (
        math.ceil(u + half) - math.floor(u - half) < 2
        or math.ceil(v + half) - math.floor(v - half) < 2
    ):
        return None
    crop = square_crop(image, u, v, half, 0.5)
    if crop is None:
        return None
    p = cv2.resize(np.ascontiguousarray(crop), (PATCH, PATCH), interpolation=cv2.INTER_AREA)
    pf = p.astype(np.float64) / 255.0
    mx = pf.max(axis=2)
    mn = pf.min(axis=2)
    green = (pf[:, :, 1] - np.maximum(pf[:, :, 0], pf[:, :, 2])) > 0.08
    dark = mx < 0.3
    white = mn > 0.6
    if orange:
        colour = (pf[:, :, 0] - pf[:, :, 2]) > 0.35
    else:
        # Black and white side by side.
        colour = dark if white[_DISC].mean() >= 0.1 else np.zeros_like(dark)
    stats = np.array(
        [
            dark[_DISC].mean(),
            white[_DISC].mean(),
            green[_DISC].mean(),
            green[_RING].mean(),
            colour[_DISC].mean(),
            (mx - mn)[_DISC].mean(),
        ]
    )
    grey = mx
    g = (grey - grey.mean()) / (grey.std() + 0.05)
    return np.concatenate([g.ravel(), stats])


class BallClassifier:
    """p(ball | patch features)."""

    def __init__(self, weights: dict[str, F64] | None) -> None:
        self.weights = weights

    @staticmethod
    def load(path: Path = MODEL_PATH) -> BallClassifier:
        if not path.is_file():
            return BallClassifier(None)
        with np.load(path) as z:
            return BallClassifier({k: np.asarray(z[k], np.float64) for k in z.files})

    def predict(self, x: F64) -> float:
        w = self.weights
        if w is None:
            return rule_score(x)
        return float(mlp.forward(w, x[None, :])[0])


def rule_score(x: F64) -> float:
    """A fixed rule when no weights exist: some dark and some white in the disc, little green
    in it, green around it."""
    dark, white, green_in, green_ring, colour = x[-N_STATS : len(x) - 1]
    bw = dark >= 0.05 and white >= 0.1
    ok = (bw or colour >= 0.4) and green_in <= 0.35 and green_ring >= 0.2
    return 0.9 if ok else 0.1
