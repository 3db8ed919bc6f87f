"""The ball (thesis §5.2.1.1): the black-and-white SPL ball and the thesis's orange ball.

Candidates are dark blobs (black patches of the SPL ball) or orange blobs inside the field.
For each, the camera model gives the radius a ball would have at that spot; the blob is refined
at full resolution (the silhouette of the non-green pixels around it), its size compared with
the projected size, and a small patch classifier (`ball_classifier`) verifies it.
Without a camera pose (labelled real images) `detect_balls_without_pose` searches over scales
instead (`ball_proposals`) and lets the patch verifier (`ball_verifier`) decide."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from goalie.geometry.camera import CameraModel
from goalie.perception import kernels
from goalie.perception.ball_classifier import BallClassifier, patch_features
from goalie.perception.ball_proposals import ball_proposals
from goalie.perception.ball_verifier import BallVerifier
from goalie.perception.ball_verifier import features as verifier_features
from goalie.perception.cvtypes import U8, f64, u8
from goalie.perception.params import BallParams, BallSearchParams, FieldParams


@dataclass(frozen=True)
class BallCandidate:
    centre_px: tuple[float, float]
    radius_px: float
    expected_radius_px: float
    confidence: float
    position: tuple[float, float]
    """Robot frame, metres (ball centre projected on the ground)."""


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


def expected_radius_at(camera: CameraModel, u: float, v: float, radius_m: float) -> float:
    """`expected_radius_px` of one pixel in scalar arithmetic (the per-candidate loops call it
    once a candidate, where a dozen small array operations cost more than the work)."""
    k = camera.intrinsics
    dx, dy = (u - k.cx) / k.fx, (v - k.cy) / k.fy
    n = math.sqrt(dx * dx + dy * dy + 1.0)
    dx, dy, dz = dx / n, dy / n, 1.0 / n
    r = camera.robot_from_camera.rotation
    rz = float(r[2, 0]) * dx + float(r[2, 1]) * dy + float(r[2, 2]) * dz
    c = camera.position
    cz = float(c[2])
    if rz == 0.0:
        return math.nan
    t = (radius_m - cz) / rz
    if not (math.isfinite(t) and t > 0):
        return math.nan
    rx = float(r[0, 0]) * dx + float(r[0, 1]) * dy + float(r[0, 2]) * dz
    ry = float(r[1, 0]) * dx + float(r[1, 1]) * dy + float(r[1, 2]) * dz
    gx, gy = rx * t, ry * t  # the ground point minus the camera's
    d2 = gx * gx + gy * gy + (cz - radius_m) ** 2
    return float(k.fy * radius_m / math.sqrt(max(d2 - radius_m**2, 1e-9)))


def expected_radius_rows(camera: CameraModel, radius_m: float) -> NDArray[np.float64]:
    """Per image row, the radius (pixels) of a ball seen at the middle column of that row; NaN
    at and above the horizon (the pose-guided search's scale per row). `expected_radius_at`'s
    arithmetic over the rows (`expected_radius_px`'s figures to rounding, in a fraction of
    its array passes)."""
    k = camera.intrinsics
    dx = ((k.width - 1) / 2.0 - k.cx) / k.fx
    dy = (np.arange(k.height, dtype=np.float64) - k.cy) / k.fy
    n = np.sqrt(dx * dx + dy * dy + 1.0)
    r = camera.robot_from_camera.rotation
    rz = (float(r[2, 0]) * dx + float(r[2, 1]) * dy + float(r[2, 2])) / n
    cz = float(camera.position[2])
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (radius_m - cz) / rz
    ok = np.isfinite(t) & (t > 0)
    gx = (float(r[0, 0]) * dx + float(r[0, 1]) * dy + float(r[0, 2])) / n * t
    gy = (float(r[1, 0]) * dx + float(r[1, 1]) * dy + float(r[1, 2])) / n * t
    d2 = gx * gx + gy * gy + (cz - radius_m) ** 2
    with np.errstate(invalid="ignore"):
        out = k.fy * radius_m / np.sqrt(np.maximum(d2 - radius_m**2, 1e-9))
    out[~ok] = np.nan
    return np.asarray(out, np.float64)


def candidate_mask(half_rgb: U8, half_hsv: U8, field_half: U8, p: BallParams) -> U8:
    if p.style == "orange":
        lo = np.array([p.orange_hue_min, p.orange_saturation_min, 60], np.uint8)
        hi = np.array([p.orange_hue_max, 255, 255], np.uint8)
        m = u8(cv2.inRange(half_hsv, lo, hi))
    else:
        lo = np.array([0, 0, 0], np.uint8)
        hi = np.array([180, p.dark_saturation_max, p.dark_value_max], np.uint8)
        m = u8(cv2.inRange(half_hsv, lo, hi))
    return u8(cv2.bitwise_and(m, field_half))


def _non_green(patch_rgb: U8, fp: FieldParams) -> U8:
    hsv = cv2.cvtColor(patch_rgb, cv2.COLOR_RGB2HSV)
    lo = np.array([fp.hue_min, fp.saturation_min, fp.value_min], np.uint8)
    hi = np.array([fp.hue_max, 255, 255], np.uint8)
    return u8(cv2.bitwise_not(cv2.inRange(hsv, lo, hi)))


def _orange(patch_rgb: U8, p: BallParams) -> U8:
    hsv = cv2.cvtColor(patch_rgb, cv2.COLOR_RGB2HSV)
    lo = np.array([p.orange_hue_min, p.orange_saturation_min, 60], np.uint8)
    hi = np.array([p.orange_hue_max, 255, 255], np.uint8)
    return u8(cv2.inRange(hsv, lo, hi))


def refine(
    image: U8,
    u: float,
    v: float,
    r_exp: float,
    p: BallParams,
    fp: FieldParams,
    contour_only: bool = False,
) -> tuple[float, float, float] | None:
    """Centre and radius (full-resolution pixels) of the ball silhouette near (u, v)."""
    h, w = image.shape[:2]
    half = max(4, math.ceil(2.2 * r_exp))
    x0, y0 = max(0, round(u) - half), max(0, round(v) - half)
    x1, y1 = min(w, round(u) + half + 1), min(h, round(v) + half + 1)
    if x1 - x0 < 3 or y1 - y0 < 3:
        return None
    patch = np.ascontiguousarray(image[y0:y1, x0:x1])
    fg = _orange(patch, p) if p.style == "orange" else _non_green(patch, fp)
    cu, cv_ = u - x0, v - y0
    contours, _ = cv2.findContours(fg, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    best: tuple[float, float, float] | None = None
    for c in contours:
        if cv2.pointPolygonTest(c, (float(cu), float(cv_)), True) < -2.0:
            continue
        (ex, ey), er = cv2.minEnclosingCircle(c)
        if er <= 1.4 * r_exp:
            m = cv2.moments(c)
            if m["m00"] > 0:
                ex, ey = m["m10"] / m["m00"], m["m01"] / m["m00"]
                er = max(er * 0.5, math.sqrt(m["m00"] / math.pi))
            best = (ex, ey, er)
            break
        best = None
        break
    if best is None and contour_only:
        return None
    if best is None:
        # Merged with a line or cut by the patch: mean shift of the foreground in a disc
        # (one compiled pass per step; `mean_shift_numpy` is the reference).
        ok, x, y, count = kernels.disc_mean_shift(fg, float(cu), float(cv_), r_exp, 5, 1.15 * r_exp)
        if not ok:
            return None
        best = (float(x), float(y), math.sqrt(float(count) / math.pi))
    return best[0] + x0, best[1] + y0, best[2]


def mean_shift_numpy(
    fg: U8, x: float, y: float, r: float, iterations: int, r_count: float
) -> tuple[bool, float, float, int]:
    """`kernels.disc_mean_shift` in numpy (the reference its test compares with)."""
    ys, xs = np.nonzero(fg)
    if len(xs) == 0:
        return False, x, y, 0
    for _ in range(iterations):
        inside = (xs - x) ** 2 + (ys - y) ** 2 <= r * r
        if not inside.any():
            return False, x, y, 0
        x, y = float(xs[inside].mean()), float(ys[inside].mean())
    inside = (xs - x) ** 2 + (ys - y) ** 2 <= r_count**2
    return True, x, y, int(inside.sum())


def blob_stats(mask: U8) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Per blob of `mask` (external contours; cheaper than labelling a sparse mask):
    (x, y, width, height, area) rows as cv2.connectedComponentsWithStats orders them, and
    centroids."""
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    st: list[tuple[int, int, int, int, int]] = []
    ce: list[tuple[float, float]] = []
    for c in contours:
        x, y, w, h = cv2.boundingRect(c)
        m = cv2.moments(c)
        area = max(1, round(m["m00"]) + len(c) // 2)
        if m["m00"] > 0:
            ce.append((m["m10"] / m["m00"], m["m01"] / m["m00"]))
        else:
            pts = c.reshape(-1, 2)
            ce.append((float(pts[:, 0].mean()), float(pts[:, 1].mean())))
        st.append((x, y, w, h, area))
    return np.array(st, np.int64).reshape(-1, 5), np.array(ce, np.float64).reshape(-1, 2)


def _ball_sized_blobs(
    image: U8, half_hsv: U8, field_half: U8, camera: CameraModel, radius_m: float, p: BallParams
) -> Iterator[tuple[float, float, float, int]]:
    """The dark blobs inside the field, largest first (at most 4 x `max_candidates`), that a
    ball could be: (u, v, expected radius px, blob area in half-resolution pixels) at full
    resolution. A blob where no ball projects, or much larger than a ball there, is skipped."""
    mask = candidate_mask(image, half_hsv, field_half, p)
    stats, cents = blob_stats(mask)
    if len(stats) == 0:
        return
    order = np.argsort(-stats[:, cv2.CC_STAT_AREA])[: 4 * p.max_candidates]
    uv = f64((cents[order] + 0.5) * 2.0 - 0.5)
    r_exp = expected_radius_px(camera, uv, radius_m)
    for (u, v), re, idx in zip(uv, r_exp, order, strict=True):
        if not math.isfinite(re) or re < 1.5:
            continue
        bw, bh = stats[idx, cv2.CC_STAT_WIDTH] * 2, stats[idx, cv2.CC_STAT_HEIGHT] * 2
        if max(bw, bh) > 3.0 * re + 4:
            continue
        yield float(u), float(v), float(re), int(stats[idx, cv2.CC_STAT_AREA])


def dark_blob_spots(
    image: U8,
    half_hsv: U8,
    field_half: U8,
    camera: CameraModel,
    radius_m: float,
    p: BallParams,
    fp: FieldParams,
    boundary_rows: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """Candidate spots (N, 3: u, v, r) for the ball network from the dark blobs inside the
    field (the black patches of the ball; `detect_balls`'s candidates): each blob's silhouette
    centre (`refine`) and the radius projected there, largest blobs first. They find the balls
    whose grey-white is no brighter than what surrounds them (far, dark, against the floor
    beyond the field), which the centre-surround proposals miss."""
    out: list[tuple[float, float, float]] = []
    for u, v, re, _area in _ball_sized_blobs(image, half_hsv, field_half, camera, radius_m, p):
        if boundary_rows is not None:
            col = min(max(round(u), 0), len(boundary_rows) - 1)
            if v < boundary_rows[col] - re:
                continue
        ref = refine(image, float(u), float(v), float(re), p, fp)
        if ref is None:
            continue
        cu, cv_, _cr = ref
        if any(math.hypot(cu - q[0], cv_ - q[1]) < 0.5 * q[2] for q in out):
            continue
        re2 = expected_radius_at(camera, cu, cv_, radius_m)
        if math.isfinite(re2) and re2 >= 1.5:
            out.append((cu, cv_, re2))
        if len(out) >= p.max_candidates:
            break
    return np.array(out, np.float64).reshape(-1, 3)


def detect_balls(
    image: U8,
    half_hsv: U8,
    field_half: U8,
    camera: CameraModel,
    radius_m: float,
    p: BallParams,
    fp: FieldParams,
    classifier: BallClassifier,
    boundary_rows: NDArray[np.float64] | None = None,
) -> list[BallCandidate]:
    """Balls in an RGB image, best first; `half_hsv` and `field_half` at half resolution."""
    out: list[BallCandidate] = []
    for u, v, re, area in _ball_sized_blobs(image, half_hsv, field_half, camera, radius_m, p):
        if any(math.hypot(u - c.centre_px[0], v - c.centre_px[1]) < c.radius_px for c in out):
            continue
        # A ball's black patches cover a good part of its disc (at half size).
        if area < 0.03 * math.pi * (re / 2.0) ** 2:
            continue
        if boundary_rows is not None:
            col = min(max(round(u), 0), len(boundary_rows) - 1)
            if v < boundary_rows[col] - re:
                continue
        ref = refine(image, float(u), float(v), float(re), p, fp)
        if ref is None:
            continue
        cu, cv_, cr = ref
        re2 = expected_radius_at(camera, cu, cv_, radius_m)
        if not math.isfinite(re2):
            continue
        if boundary_rows is not None:
            col = min(max(round(cu), 0), len(boundary_rows) - 1)
            if cv_ < boundary_rows[col] - re2:
                continue
        ratio = cr / re2
        if not (p.radius_ratio_min <= ratio <= p.radius_ratio_max):
            continue
        feats = patch_features(image, cu, cv_, re2, p.style == "orange")
        if feats is None:
            continue
        conf = classifier.predict(feats)
        if conf < p.min_confidence:
            continue
        g, ok = camera.pixel_to_ground(np.array([[cu, cv_]]), height_m=radius_m)
        if not ok[0]:
            continue
        if float(np.hypot(g[0, 0], g[0, 1])) > p.max_distance_m:
            continue
        out.append(BallCandidate((cu, cv_), cr, re2, conf, (float(g[0, 0]), float(g[0, 1]))))
        if len(out) >= p.max_candidates:
            break
    out.sort(key=lambda c: -c.confidence)
    return out


def detect_balls_without_pose(
    image: U8,
    boundary_rows: NDArray[np.float64] | None,
    p: BallSearchParams,
    verifier: BallVerifier,
) -> list[BallCandidate]:
    """Black-and-white balls in an RGB image whose camera pose is unknown (labelled real
    images), best first: centre-surround proposals over scales (`ball_proposals`) below the
    field boundary, each verified by the patch verifier at a few radii around its own; no
    projected size to compare with, so the verifier alone decides. Positions are NaN. An image
    it cannot read gives no balls."""
    if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
        return []
    props = ball_proposals(image, boundary_rows, p)
    if len(props) == 0:
        return []
    feats: list[NDArray[np.float64]] = []
    spots: list[tuple[int, float, float, float]] = []
    for i, (_c, u, v, r) in enumerate(props):
        for k in p.radius_factors:
            f = verifier_features(image, float(u), float(v), float(r * k))
            if f is not None and bool(np.all(np.isfinite(f))):
                feats.append(f)
                spots.append((i, float(u), float(v), float(r * k)))
    if not feats:
        return []
    conf = verifier.scores(np.array(feats))
    best: dict[int, tuple[float, float, float, float]] = {}
    for (i, u, v, r), c in zip(spots, conf, strict=True):
        if i not in best or c > best[i][0]:
            best[i] = (float(c), u, v, r)
    out: list[BallCandidate] = []
    for c, u, v, r in sorted(best.values(), key=lambda t: -t[0]):
        if c < p.min_confidence:
            break
        if any(
            math.hypot(u - o.centre_px[0], v - o.centre_px[1]) < max(r, o.radius_px) for o in out
        ):
            continue
        out.append(BallCandidate((u, v), r, r, c, (math.nan, math.nan)))
        if len(out) >= p.max_balls:
            break
    return out
