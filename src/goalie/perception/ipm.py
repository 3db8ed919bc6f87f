"""Inverse-perspective (top-down) image of the ground from the camera model (thesis §4.2.7),
aligned with the camera's heading and cropped to the ground the camera sees, at a known
metres-per-pixel scale. Unlike a fixed homography it follows every head and body motion."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from goalie.geometry.camera import CameraModel
from goalie.perception.params import IpmParams

Array = NDArray[np.float64]


@dataclass(frozen=True)
class IpmView:
    """Where the IPM image lies on the ground.

    IPM pixel (col c, row r) is the ground point, in a frame rotated by `heading_rad` from the
    robot frame, a = a_max - (r + 0.5) * s forward and b = b_max - (c + 0.5) * s left."""

    heading_rad: float
    a_max_m: float
    b_max_m: float
    m_per_px: float
    size: tuple[int, int]
    """(width, height), pixels."""
    ground_from_ipm: Array
    """3x3: robot-frame ground (x, y, 1) ~ G @ (c, r, 1)."""
    image_from_ipm: Array
    """3x3: camera pixel ~ H @ (c, r, 1)."""

    def to_robot(self, cols_rows: Array) -> Array:
        """IPM pixels (N, 2) -> robot-frame ground points (N, 2), metres."""
        return _affine(self.ground_from_ipm, cols_rows)

    def from_robot(self, xy: Array) -> Array:
        return _affine(self.ipm_from_ground, xy)

    @functools.cached_property
    def ipm_from_ground(self) -> Array:
        """The inverse of `ground_from_ipm`, computed once (the corner search maps hundreds
        of points a frame)."""
        return np.asarray(np.linalg.inv(self.ground_from_ipm), np.float64)

    def warp(
        self, image: NDArray[np.uint8], interpolation: int = cv2.INTER_LINEAR
    ) -> NDArray[np.uint8]:
        return np.asarray(
            cv2.warpPerspective(
                image,
                self.image_from_ipm,
                self.size,
                flags=interpolation | cv2.WARP_INVERSE_MAP,
                borderMode=cv2.BORDER_CONSTANT,
                borderValue=0,
            )
        )


def _affine(m: Array, points: Array) -> Array:
    """Points (N, 2) through the 3x3 matrix `m` in homogeneous coordinates (no division: the
    IPM's ground mapping is affine), the first two coordinates."""
    p = np.asarray(points, float)
    if p.ndim < 2:
        p = p.reshape(1, -1)
    h = np.ones((len(p), 3))
    h[:, :2] = p
    return np.asarray((h @ m.T)[:, :2], np.float64)


def camera_heading(camera: CameraModel) -> float:
    """Direction of the optical axis projected on the ground, robot frame, radians."""
    z = camera.robot_from_camera.rotation[:, 2]
    return math.atan2(float(z[1]), float(z[0]))


@functools.lru_cache(maxsize=8)
def _grid(width: int, height: int) -> Array:
    """9 x 9 pixels spread over the image, corners included (built once per image size)."""
    us = np.linspace(0, width - 1, 9)
    vs = np.linspace(0, height - 1, 9)
    g = np.array([(u, v) for v in vs for u in us], float)
    g.setflags(write=False)
    return g


def ipm_view(camera: CameraModel, p: IpmParams) -> IpmView | None:
    """The IPM image covering the ground the camera sees up to `max_distance_m`; None when the
    camera sees no ground."""
    k = camera.intrinsics
    grid = _grid(k.width, k.height)
    rays = camera.unproject(grid)
    c = camera.position
    down = rays[:, 2] < -1e-6
    if not down.any():
        return None
    t = -c[2] / rays[down, 2]
    pts = c[:2] + rays[down, :2] * t[:, None]
    rel = pts - c[:2]
    d = np.linalg.norm(rel, axis=1)
    # Rays that meet the ground too far are cut at the maximum distance.
    far = d > p.max_distance_m
    rel[far] *= (p.max_distance_m / d[far])[:, None]
    # Upward rays (above the horizon) still bound the sideways extent at the maximum distance.
    up = rays[~down, :2]
    n = np.linalg.norm(up, axis=1)
    up = up[n > 1e-9] / n[n > 1e-9, None] * p.max_distance_m
    rel = np.vstack([rel, up])
    heading = camera_heading(camera)
    ch, sh = math.cos(heading), math.sin(heading)
    a = ch * rel[:, 0] + sh * rel[:, 1]
    b = -sh * rel[:, 0] + ch * rel[:, 1]
    # A margin beyond the footprint lets the corner test trace squares that leave the view
    # (their unseen part is then invalid rather than off the image).
    m = p.margin_m
    a0 = max(float(a.min()), p.min_distance_m) - m
    a1 = min(float(a.max()), p.max_distance_m) + m
    b0 = max(float(b.min()), -p.max_distance_m) - m
    b1 = min(float(b.max()), p.max_distance_m) + m
    if a1 - a0 < 0.2 or b1 - b0 < 0.2:
        return None
    s = p.m_per_px
    w = max(1, round((b1 - b0) / s))
    h = max(1, round((a1 - a0) / s))
    # robot (x, y) = c_xy + R(heading) (a, b)
    rot = np.array([[ch, -sh, c[0]], [sh, ch, c[1]], [0.0, 0.0, 1.0]])
    g = np.array([[0.0, -s, a1 - 0.5 * s], [-s, 0.0, b1 - 0.5 * s], [0.0, 0.0, 1.0]])
    ground_from_ipm = rot @ g
    image_from_ipm = camera.ground_homography() @ ground_from_ipm
    return IpmView(heading, a1, b1, s, (w, h), ground_from_ipm, image_from_ipm)
