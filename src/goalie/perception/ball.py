"""The ball (thesis §5.2.1.1): the black-and-white SPL ball and the thesis's orange ball.

Candidates come from a centre-surround search (`ball_proposals`); the learned patch network
(`ball_cnn`) decides which are balls and moves each candidate's circle onto its ball (centre and
radius), so near balls get their full size; every ball found is reported, best first, after
non-maximum suppression of overlapping circles.
- The keeper's path (`detect_balls`, camera pose known): the search runs only at the radii a
  ball would have on each image row (`expected_radius_rows`), and a detection whose size does
  not match the size projected at its centre is dropped; its position on the ground follows.
- Without a camera pose (image files, labelled real images: `detect_balls_without_pose`) the
  search runs over all radii and the network alone decides; positions are NaN."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from goalie.geometry.camera import CameraModel
from goalie.perception.ball_cnn import BallCnn, crop_patch
from goalie.perception.ball_proposals import ball_proposals
from goalie.perception.cvtypes import U8
from goalie.perception.params import BallParams, BallSearchParams

NMS_IOU = 0.3
"""Two detections whose boxes overlap more than this are one ball."""


@dataclass(frozen=True)
class BallCandidate:
    centre_px: tuple[float, float]
    radius_px: float
    expected_radius_px: float
    """The radius the camera model gives at the centre (the found radius without a pose)."""
    confidence: float
    position: tuple[float, float]
    """Robot frame, metres (ball centre projected on the ground); NaN without a pose."""


def expected_radius_px(
    camera: CameraModel, uv: NDArray[np.float64], radius_m: float
) -> NDArray[np.float64]:
    """Image radius (pixels) of a ball whose centre is seen at pixels `uv` (N, 2); NaN where
    the ray does not meet the plane of ball centres."""
    g, ok = camera.pixel_to_ground(uv, height_m=radius_m)
    c = camera.position
    d = np.sqrt(np.sum((g - c[:2]) ** 2, axis=1) + (c[2] - radius_m) ** 2)
    with np.errstate(invalid="ignore"):
        r = camera.intrinsics.fy * radius_m / np.sqrt(np.maximum(d * d - radius_m**2, 1e-9))
    r[~ok] = np.nan
    return np.asarray(r, dtype=np.float64)


def expected_radius_rows(camera: CameraModel, radius_m: float) -> NDArray[np.float64]:
    """Per image row, the radius (pixels) of a ball seen at the middle column of that row; NaN
    at and above the horizon (the pose-guided search's scale per row)."""
    k = camera.intrinsics
    rows = np.arange(k.height, dtype=np.float64)
    uv = np.column_stack([np.full(k.height, (k.width - 1) / 2.0), rows])
    return expected_radius_px(camera, uv, radius_m)


def _iou(a: tuple[float, float, float], b: tuple[float, float, float]) -> float:
    """IoU of the boxes of two circles (u, v, r)."""
    ix = max(0.0, min(a[0] + a[2], b[0] + b[2]) - max(a[0] - a[2], b[0] - b[2]))
    iy = max(0.0, min(a[1] + a[2], b[1] + b[2]) - max(a[1] - a[2], b[1] - b[2]))
    inter = ix * iy
    union = 4 * a[2] ** 2 + 4 * b[2] ** 2 - inter
    return inter / union if union > 0 else 0.0


def classify_spots(
    image: U8, spots: NDArray[np.float64], cnn: BallCnn, min_confidence: float, max_balls: int
) -> list[tuple[float, float, float, float]]:
    """Balls among candidate spots (N, 3: u, v, r): (p_ball, u, v, r) with the network's circle,
    best first, overlapping ones suppressed."""
    patches: list[U8] = []
    kept: list[int] = []
    for i, (u, v, r) in enumerate(spots):
        p = crop_patch(image, float(u), float(v), float(r))
        if p is not None:
            patches.append(p)
            kept.append(i)
    if not patches:
        return []
    out = cnn.predict(np.stack(patches))
    dets: list[tuple[float, float, float, float]] = []
    for j, i in enumerate(kept):
        c = float(out.p_ball[j])
        if c < min_confidence:
            continue
        u, v, r = (float(x) for x in spots[i])
        dets.append(
            (c, u + float(out.du[j]) * r, v + float(out.dv[j]) * r, r * math.exp(out.log_scale[j]))
        )
    dets.sort(key=lambda d: -d[0])
    final: list[tuple[float, float, float, float]] = []
    for d in dets:
        # Overlapping boxes, or a circle whose centre lies inside a better one (a ball's patch
        # found again at a smaller radius), are the same ball.
        if any(
            _iou(d[1:], f[1:]) > NMS_IOU or math.hypot(d[1] - f[1], d[2] - f[2]) < f[3]
            for f in final
        ):
            continue
        final.append(d)
        if len(final) >= max_balls:
            break
    return final


def detect_balls(
    image: U8,
    camera: CameraModel,
    radius_m: float,
    p: BallParams,
    search: BallSearchParams,
    cnn: BallCnn,
    boundary_rows: NDArray[np.float64] | None = None,
) -> list[BallCandidate]:
    """Balls in an RGB image taken by `camera` (pose known), best first."""
    expected = expected_radius_rows(camera, radius_m)
    props = ball_proposals(image, boundary_rows, search, expected, p.style)
    if len(props) == 0:
        return []
    spots = props[: p.max_candidates, 1:4]
    dets = classify_spots(image, spots, cnn, p.min_confidence, 2 * p.max_balls)
    out: list[BallCandidate] = []
    for c, u, v, r in dets:
        re = float(expected_radius_px(camera, np.array([[u, v]]), radius_m)[0])
        if not (math.isfinite(re) and p.radius_ratio_min <= r / re <= p.radius_ratio_max):
            continue
        g, ok = camera.pixel_to_ground(np.array([[u, v]]), height_m=radius_m)
        if not ok[0] or float(np.hypot(g[0, 0], g[0, 1])) > p.max_distance_m:
            continue
        out.append(BallCandidate((u, v), r, re, c, (float(g[0, 0]), float(g[0, 1]))))
        if len(out) >= p.max_balls:
            break
    return out


def detect_balls_without_pose(
    image: U8,
    boundary_rows: NDArray[np.float64] | None,
    p: BallSearchParams,
    cnn: BallCnn,
) -> list[BallCandidate]:
    """Black-and-white balls in an RGB image whose camera pose is unknown, best first: the
    proposals over all radii below the field boundary, decided and fitted by the network.
    Positions are NaN. An image it cannot read gives no balls."""
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        return []
    props = ball_proposals(image, boundary_rows, p)
    if len(props) == 0:
        return []
    dets = classify_spots(image, props[:, 1:4], cnn, p.min_confidence, p.max_balls)
    return [BallCandidate((u, v), r, r, c, (math.nan, math.nan)) for c, u, v, r in dets]
