"""The learned patch detector: a small convolutional network over candidate spots.

Each candidate (u, v, r) — a centre and a radius in pixels, from the pose-guided or the
pose-free proposals (`ball_proposals`) — is cut out as the square of half side CONTEXT r around
(u, v), resized to PATCH x PATCH (RGB, borders replicated). The network gives, per patch,
p(background), p(ball), p(robot) and the ball's offset from the candidate: du / r, dv / r and
log(R / r), so the box fits the ball whatever the candidate's scale.

Trained by `scripts/train_ball_cnn.py` (PyTorch, the optional `train` extra), exported to ONNX
and run here with OpenCV's dnn module (no training library at run time). The model file comes
with a JSON card (input size, classes, outputs, context, the images it was trained on); both are
checked when the model loads (`ModelError` with a one-line reason)."""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

F32 = NDArray[np.float32]
PATCH = 32
"""Side of the network's input patch, pixels."""
CONTEXT = 2.0
"""Half side of the square cut around a candidate, in candidate radii."""
CLASSES = ("background", "ball", "robot")
N_OUT = len(CLASSES) + 3
MODEL_DIR = Path(__file__).resolve().parent / "models"
MODEL_PATH = MODEL_DIR / "ball_cnn.onnx"


class ModelError(RuntimeError):
    """The model file is missing, unreadable or not the network this code expects."""


def crop_patch(
    image: NDArray[np.uint8], u: float, v: float, r: float, size: int = PATCH
) -> NDArray[np.uint8] | None:
    """The square of half side CONTEXT r around (u, v), resized to size x size (RGB); borders
    replicated. None for a bad spot or one whose square lies mostly outside the image."""
    if not (math.isfinite(u) and math.isfinite(v) and math.isfinite(r)) or r < 1.0:
        return None
    h, w = image.shape[:2]
    half = CONTEXT * r
    x0, x1 = math.floor(u - half), math.ceil(u + half) + 1
    y0, y1 = math.floor(v - half), math.ceil(v + half) + 1
    cx0, cy0, cx1, cy1 = max(0, x0), max(0, y0), min(w, x1), min(h, y1)
    if cx1 - cx0 < 2 or cy1 - cy0 < 2:
        return None
    if (cx1 - cx0) * (cy1 - cy0) < 0.25 * (x1 - x0) * (y1 - y0):
        return None
    crop = image[cy0:cy1, cx0:cx1]
    if (cx0, cy0, cx1, cy1) != (x0, y0, x1, y1):
        crop = np.asarray(
            cv2.copyMakeBorder(
                np.ascontiguousarray(crop),
                cy0 - y0,
                y1 - cy1,
                cx0 - x0,
                x1 - cx1,
                cv2.BORDER_REPLICATE,
            ),
            np.uint8,
        )
    interp = cv2.INTER_AREA if crop.shape[0] > size else cv2.INTER_LINEAR
    return np.asarray(cv2.resize(crop, (size, size), interpolation=interp), np.uint8)


@dataclass(frozen=True)
class PatchOutput:
    """The network's answer for N patches."""

    p_ball: F32
    p_robot: F32
    du: F32
    """Ball centre offset / candidate radius, column."""
    dv: F32
    log_scale: F32
    """log(ball radius / candidate radius)."""


class BallCnn:
    """The ONNX patch network, run with cv2.dnn (one thread when the caller sets it)."""

    def __init__(self, path: Path = MODEL_PATH) -> None:
        card_path = path.with_suffix(".json")
        if not path.is_file():
            raise ModelError(f"ball model not found: {path}")
        if not card_path.is_file():
            raise ModelError(f"ball model card not found: {card_path}")
        try:
            card = json.loads(card_path.read_text())
        except (OSError, json.JSONDecodeError) as e:
            raise ModelError(f"ball model card unreadable: {card_path}: {e}") from None
        if not isinstance(card, dict):
            raise ModelError(f"ball model card is not a JSON object: {card_path}")
        if card.get("input") != [3, PATCH, PATCH]:
            raise ModelError(
                f"ball model input {card.get('input')}, expected [3, {PATCH}, {PATCH}]"
            )
        if tuple(card.get("classes", ())) != CLASSES:
            raise ModelError(f"ball model classes {card.get('classes')}, expected {list(CLASSES)}")
        if card.get("context") != CONTEXT:
            raise ModelError(f"ball model context {card.get('context')}, expected {CONTEXT}")
        data = path.read_bytes()
        sha = card.get("sha256")
        if sha is not None and sha != hashlib.sha256(data).hexdigest():
            raise ModelError(f"ball model {path.name} does not match its card (sha256)")
        try:
            self.net = cv2.dnn.readNetFromONNX(str(path))
        except cv2.error as e:
            last = str(e).strip().splitlines()[-1] if str(e).strip() else "cv2 error"
            raise ModelError(f"ball model unreadable: {path}: {last}") from None
        self.card = card
        self.trained_on: frozenset[str] = frozenset(card.get("trained_on", []))
        # The output shape is checked on a blank batch: a network of another shape fails here.
        try:
            out = self._forward(np.zeros((2, PATCH, PATCH, 3), np.uint8))
        except cv2.error as e:
            raise ModelError(f"ball model cannot run on {PATCH}x{PATCH} RGB patches: {e}") from None
        if out.shape != (2, N_OUT):
            raise ModelError(f"ball model output shape {out.shape[1:]}, expected ({N_OUT},)")

    def _forward(self, patches: NDArray[np.uint8]) -> F32:
        blob = np.ascontiguousarray(patches.transpose(0, 3, 1, 2), dtype=np.float32)
        self.net.setInput(blob)
        out = np.asarray(self.net.forward(), np.float32)
        return out.reshape(len(patches), -1)

    def predict(self, patches: NDArray[np.uint8]) -> PatchOutput:
        """Outputs for patches (N, PATCH, PATCH, 3) RGB uint8."""
        n = len(patches)
        if n == 0:
            z = np.zeros(0, np.float32)
            return PatchOutput(z, z, z, z, z)
        out = self._forward(patches)
        logits = out[:, : len(CLASSES)]
        e = np.exp(logits - logits.max(axis=1, keepdims=True))
        p = e / e.sum(axis=1, keepdims=True)
        reg = out[:, len(CLASSES) :]
        return PatchOutput(
            p[:, 1].copy(),
            p[:, 2].copy(),
            reg[:, 0].copy(),
            reg[:, 1].copy(),
            np.clip(reg[:, 2], -1.5, 1.5).copy(),
        )


_CACHE: dict[Path, BallCnn] = {}


def load(path: Path = MODEL_PATH) -> BallCnn:
    """The model at `path`, loaded once per process."""
    if path not in _CACHE:
        _CACHE[path] = BallCnn(path)
    return _CACHE[path]
