"""The learned patch detector: a small convolutional network over candidate spots.

Each candidate (u, v, r) — a centre and a radius in pixels, from the pose-guided or the
pose-free proposals (`ball_proposals`) — is cut out as the square of half side CONTEXT r around
(u, v), resized to PATCH x PATCH (RGB, borders replicated). The network gives, per patch,
p(background), p(ball), p(robot) and the ball's offset from the candidate: du / r, dv / r and
log(R / r), so the box fits the ball whatever the candidate's scale.

Trained by `scripts/train_ball_cnn.py` (PyTorch, the optional `train` extra), exported to ONNX
and run here with OpenCV's dnn module (no training library at run time). The model file comes
with a JSON card (input size, classes, outputs, context, the images it was trained on); both are
checked when the model loads (`ModelError` with a one-line reason).

The detectors (`vision.ball_detector = "cnn"`): every ball found is reported, best first, after
non-maximum suppression of overlapping circles, and the network's circle fits the ball, so near
balls get their full size.
- The keeper's path (`detect_balls_cnn`, camera pose known): the centre-surround search runs
  only at the radii a ball would have on each image row (`expected_radius_rows`), and a
  detection whose size does not match the size projected at its centre is dropped.
- Without a camera pose (`detect_balls_cnn_without_pose`: image files, labelled real images)
  the search runs over all radii and the network alone decides; positions are NaN."""

from __future__ import annotations

import functools
import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from goalie.geometry.camera import CameraModel
from goalie.perception.ball import (
    BallCandidate,
    expected_radius_at,
    expected_radius_rows,
    refine,
)
from goalie.perception.ball_proposals import ball_proposals
from goalie.perception.params import BallParams, BallSearchParams, FieldParams
from goalie.perception.patches import square_crop

F32 = NDArray[np.float32]
PATCH = 32
"""Side of the patch cut around a candidate (`crop_patch`), pixels."""
INPUT_SIDES = (24, 32)
"""Sides of the network's input a model may have (its card says which): patches are cut at
PATCH and area-resized to it (`to_input`), in training as here."""
CONTEXT = 2.0
"""Half side of the square cut around a candidate, in candidate radii."""
CLASSES = ("background", "ball", "robot")
N_OUT = len(CLASSES) + 3
MODEL_DIR = Path(__file__).resolve().parent / "models"
MODEL_PATH = MODEL_DIR / "ball_cnn.onnx"


class ModelError(RuntimeError):
    """The model file is missing, unreadable or not the network this code expects."""


HALF_FROM_RADIUS = 16.0
"""`crop_patch` with the half-size image: candidates this large or larger are cut from it (the
square is then still at least 2 x PATCH pixels there; area averaging twice is nearly once, at
a quarter of the cost)."""


def crop_patch(
    image: NDArray[np.uint8],
    u: float,
    v: float,
    r: float,
    size: int = PATCH,
    half: NDArray[np.uint8] | None = None,
) -> NDArray[np.uint8] | None:
    """The square of half side CONTEXT r around (u, v), resized to size x size (RGB); borders
    replicated. None for a bad spot or one whose square lies mostly outside the image. With
    `half` (the image at half size, INTER_AREA) a large candidate's square is cut from it."""
    if not (math.isfinite(u) and math.isfinite(v) and math.isfinite(r)) or r < 1.0:
        return None
    if half is not None and r >= HALF_FROM_RADIUS:
        # Pixel centres: full-size x is half-size (x + 0.5) / 2 - 0.5.
        return crop_patch(half, (u + 0.5) / 2 - 0.5, (v + 0.5) / 2 - 0.5, r / 2, size)
    crop = square_crop(image, u, v, CONTEXT * r, 0.25)
    if crop is None:
        return None
    interp = cv2.INTER_AREA if crop.shape[0] > size else cv2.INTER_LINEAR
    return np.asarray(cv2.resize(crop, (size, size), interpolation=interp), np.uint8)


def to_input(patches: NDArray[np.uint8], side: int) -> NDArray[np.uint8]:
    """Patches (N, S, S, 3) area-resized to (N, side, side, 3), all in one resize: stacked
    into one tall image, no output row straddles two patches when S / side is 4 / 3 or an
    integer (the same pixels as one resize per patch)."""
    n, s = len(patches), patches.shape[1]
    if s == side or n == 0:
        return patches
    tall = np.ascontiguousarray(patches).reshape(n * s, s, 3)
    out = cv2.resize(tall, (side, n * side), interpolation=cv2.INTER_AREA)
    return np.asarray(out, np.uint8).reshape(n, side, side, 3)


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
        inp = card.get("input")
        if not (isinstance(inp, list) and len(inp) == 3 and inp[0] == 3 and inp[1] == inp[2]) or (
            inp[1] not in INPUT_SIDES
        ):
            raise ModelError(
                f"ball model input {inp}, expected [3, S, S] with S one of {list(INPUT_SIDES)}"
            )
        self.side = int(inp[1])
        """The network's input side, pixels."""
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
        patches = to_input(patches, self.side)
        blob = np.ascontiguousarray(patches.transpose(0, 3, 1, 2), dtype=np.float32)
        self.net.setInput(blob)
        out = np.asarray(self.net.forward(), np.float32)
        return out.reshape(len(patches), -1)

    def predict(self, patches: NDArray[np.uint8]) -> PatchOutput:
        """Outputs for patches (N, PATCH, PATCH, 3) RGB uint8 (`crop_patch`)."""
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


@functools.lru_cache(maxsize=4)
def load(path: Path = MODEL_PATH) -> BallCnn:
    """The model at `path`, loaded once per process (a failed load is not cached)."""
    return BallCnn(path)


NMS_IOU = 0.3
"""Two detections whose boxes overlap more than this are one ball."""
ROBOT_MIN_P = 0.5
"""A candidate with p(robot) above this is a robot part (`CnnDetections.robots`)."""


def box_iou(a: tuple[float, float, float], b: tuple[float, float, float]) -> float:
    """IoU of the boxes of two circles (u, v, r)."""
    ix = max(0.0, min(a[0] + a[2], b[0] + b[2]) - max(a[0] - a[2], b[0] - b[2]))
    iy = max(0.0, min(a[1] + a[2], b[1] + b[2]) - max(a[1] - a[2], b[1] - b[2]))
    inter = ix * iy
    union = 4 * a[2] ** 2 + 4 * b[2] ** 2 - inter
    return inter / union if union > 0 else 0.0


@dataclass(frozen=True)
class CnnDetections:
    """What the network found among one image's candidates."""

    balls: tuple[tuple[float, float, float, float], ...]
    """(p_ball, u, v, r) with the network's circle, pixels, best first, overlaps suppressed."""
    robots: tuple[tuple[float, float, float, float], ...]
    """(p_robot, u, v, r) of candidates the network takes for a part of a robot."""


def classify_spots(
    image: NDArray[np.uint8],
    spots: NDArray[np.float64],
    cnn: BallCnn,
    min_confidence: float,
    max_balls: int,
    half_rgb: NDArray[np.uint8] | None = None,
) -> CnnDetections:
    """The network over candidate spots (N, 3: u, v, r) of an RGB image (`half_rgb`: the image
    at half size, for large candidates' patches)."""
    patches: list[NDArray[np.uint8]] = []
    kept: list[int] = []
    for i, (u, v, r) in enumerate(spots):
        p = crop_patch(image, float(u), float(v), float(r), half=half_rgb)
        if p is not None:
            patches.append(p)
            kept.append(i)
    if not patches:
        return CnnDetections((), ())
    out = cnn.predict(np.stack(patches))
    dets: list[tuple[float, float, float, float]] = []
    robots: list[tuple[float, float, float, float]] = []
    for j, i in enumerate(kept):
        u, v, r = (float(x) for x in spots[i])
        if float(out.p_robot[j]) > ROBOT_MIN_P:
            robots.append((float(out.p_robot[j]), u, v, r))
        c = float(out.p_ball[j])
        if c < min_confidence:
            continue
        du, dv, ls = float(out.du[j]), float(out.dv[j]), float(out.log_scale[j])
        dets.append((c, u + du * r, v + dv * r, r * math.exp(ls)))
    dets.sort(key=lambda d: -d[0])
    final: list[tuple[float, float, float, float]] = []
    for d in dets:
        # Overlapping boxes, or a circle whose centre lies inside a better one (a ball's patch
        # found again at a smaller radius), are the same ball.
        if any(
            box_iou(d[1:], f[1:]) > NMS_IOU or math.hypot(d[1] - f[1], d[2] - f[2]) < f[3]
            for f in final
        ):
            continue
        final.append(d)
        if len(final) >= max_balls:
            break
    return CnnDetections(tuple(final), tuple(robots))


def detect_balls_cnn(
    image: NDArray[np.uint8],
    camera: CameraModel,
    radius_m: float,
    p: BallParams,
    search: BallSearchParams,
    cnn: BallCnn,
    boundary_rows: NDArray[np.float64] | None = None,
    extra_spots: NDArray[np.float64] | None = None,
    fp: FieldParams | None = None,
    half_rgb: NDArray[np.uint8] | None = None,
    max_candidates: int | None = None,
    min_confidence: float | None = None,
) -> tuple[list[BallCandidate], CnnDetections]:
    """Balls in an RGB image taken by `camera` (pose known), best first, and what the network
    said of the candidates: the centre-surround proposals at the radius each row expects, and
    `extra_spots` (N, 3: u, v, r; the dark-blob candidates, `dark_blob_spots`). With `fp` a
    ball's circle is the silhouette's where that agrees with the network's. `half_rgb`: the
    image at half size when the caller has it; `max_candidates` overrides
    `p.cnn_max_candidates`, `min_confidence` `p.cnn_min_confidence`."""
    expected = expected_radius_rows(camera, radius_m)
    props = ball_proposals(
        image,
        boundary_rows,
        search,
        expected,
        "bw",
        search.cnn_proposals_per_radius,
        half_rgb=half_rgb,
    )
    h, w = image.shape[:2]
    if half_rgb is not None and half_rgb.shape[:2] != (h // 2, w // 2):
        half_rgb = None
    n_max = p.cnn_max_candidates if max_candidates is None else max_candidates
    spots = props[:n_max, 1:4]
    if extra_spots is not None and len(extra_spots):
        spots = np.concatenate([np.asarray(extra_spots, np.float64).reshape(-1, 3), spots])
    if len(spots) == 0:
        return [], CnnDetections((), ())
    conf = p.cnn_min_confidence if min_confidence is None else min_confidence
    found = classify_spots(image, spots, cnn, conf, 2 * p.max_balls, half_rgb)
    out: list[BallCandidate] = []
    for c, u0, v0, r0 in found.balls:
        u, v, r = u0, v0, r0
        if fp is not None:
            # The network's circle is good to about a tenth of the radius; the ball's own
            # silhouette (`refine`, contour only) is sharper where it stands apart.
            ref = refine(image, u0, v0, r0, p, fp, contour_only=True)
            near = ref is not None and math.hypot(ref[0] - u0, ref[1] - v0) < 0.35 * r0
            if ref is not None and near and 0.75 < ref[2] / r0 < 1.33:
                u, v, r = ref
        re = expected_radius_at(camera, u, v, radius_m)
        if not (math.isfinite(re) and p.radius_ratio_min <= r / re <= p.radius_ratio_max):
            continue
        g, ok = camera.pixel_to_ground(np.array([[u, v]]), height_m=radius_m)
        if not ok[0] or float(np.hypot(g[0, 0], g[0, 1])) > p.max_distance_m:
            continue
        out.append(BallCandidate((u, v), r, re, c, (float(g[0, 0]), float(g[0, 1]))))
        if len(out) >= p.max_balls:
            break
    return out, found


def detect_balls_cnn_without_pose(
    image: NDArray[np.uint8],
    boundary_rows: NDArray[np.float64] | None,
    p: BallSearchParams,
    cnn: BallCnn,
    half_rgb: NDArray[np.uint8] | None = None,
) -> list[BallCandidate]:
    """Black-and-white balls in an RGB image whose camera pose is unknown, best first: the
    proposals over all radii below the field boundary, decided and fitted by the network.
    Positions are NaN. An image it cannot read gives no balls. `half_rgb`: the image at half
    size (INTER_AREA) when the caller has it."""
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        return []
    h, w = image.shape[:2]
    if half_rgb is not None and half_rgb.shape[:2] != (h // 2, w // 2):
        half_rgb = None
    props = ball_proposals(
        image, boundary_rows, p, per_radius=p.cnn_proposals_per_radius, half_rgb=half_rgb
    )
    if len(props) == 0:
        return []
    found = classify_spots(image, props[:, 1:4], cnn, p.cnn_min_confidence, p.max_balls, half_rgb)
    return [BallCandidate((u, v), r, r, c, (math.nan, math.nan)) for c, u, v, r in found.balls]
