"""Pinhole camera model: project / unproject, pixel <-> ground plane, and the ground-plane
(inverse-perspective) homography.

Frames: the camera frame is OpenCV's (x right, y down, z forward). `robot_from_camera` maps
camera coordinates to the robot frame (origin on the ground between the feet, x forward, y left,
z up). Pixel coordinates follow OpenCV: the centre of pixel (col u, row v) is at (u, v)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from goalie.fast_init import fast_init
from goalie.geometry.transforms import Transform3

Array = NDArray[np.float64]


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics. width/height: pixels; fx, fy, cx, cy: pixels; distortion: OpenCV's
    (k1, k2, p1, p2, k3), zero for the simulator's ideal camera."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    distortion: tuple[float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0)

    @staticmethod
    def from_fov(width: int, height: int, vertical_fov_rad: float) -> CameraIntrinsics:
        """Square pixels, principal point at the image centre (as an OpenGL renderer draws)."""
        f = (height / 2.0) / math.tan(vertical_fov_rad / 2.0)
        return CameraIntrinsics(width, height, f, f, width / 2.0 - 0.5, height / 2.0 - 0.5)

    @property
    def matrix(self) -> Array:
        """The 3x3 camera matrix K."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def horizontal_fov_rad(self) -> float:
        return 2.0 * math.atan(self.width / (2.0 * self.fx))

    @property
    def vertical_fov_rad(self) -> float:
        return 2.0 * math.atan(self.height / (2.0 * self.fy))


@fast_init
@dataclass(frozen=True)
class CameraModel:
    """A camera at a pose: intrinsics plus `robot_from_camera` at the time of exposure."""

    intrinsics: CameraIntrinsics
    robot_from_camera: Transform3

    @cached_property
    def camera_from_robot(self) -> Transform3:
        """The inverse pose (computed once per model: every projection needs it)."""
        return self.robot_from_camera.inverse()

    @property
    def position(self) -> Array:
        """Camera centre in the robot frame, metres."""
        return self.robot_from_camera.translation

    def is_valid(self) -> bool:
        return self.robot_from_camera.is_finite()

    # --- 3-D <-> pixels ---------------------------------------------------------------------
    def project(self, points_robot: Array) -> tuple[Array, NDArray[np.bool_]]:
        """Robot-frame points (N, 3) -> pixels (N, 2) and a mask of points in front of the camera.

        Pixels of points behind the camera are NaN."""
        p = np.atleast_2d(np.asarray(points_robot, float))
        pc = self.camera_from_robot.apply(p)
        z = pc[:, 2]
        front = z > 1e-9
        # NaN depth behind the camera: those pixels come out NaN without a division by zero.
        inv_z = 1.0 / np.where(front, z, np.nan)
        k = self.intrinsics
        uv = np.empty((len(pc), 2))
        uv[:, 0] = pc[:, 0] * inv_z * k.fx + k.cx
        uv[:, 1] = pc[:, 1] * inv_z * k.fy + k.cy
        return uv, front

    def unproject(self, pixels: Array) -> Array:
        """Pixels (N, 2) -> unit ray directions (N, 3) in the robot frame."""
        uv = np.atleast_2d(np.asarray(pixels, float))
        k = self.intrinsics
        d = np.stack([(uv[:, 0] - k.cx) / k.fx, (uv[:, 1] - k.cy) / k.fy, np.ones(len(uv))], axis=1)
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        return d @ self.robot_from_camera.rotation.T

    def in_image(self, pixels: Array, margin_px: float = 0.0) -> NDArray[np.bool_]:
        uv = np.atleast_2d(pixels)
        k = self.intrinsics
        with np.errstate(invalid="ignore"):
            return (
                (uv[:, 0] >= -0.5 + margin_px)
                & (uv[:, 0] <= k.width - 0.5 - margin_px)
                & (uv[:, 1] >= -0.5 + margin_px)
                & (uv[:, 1] <= k.height - 0.5 - margin_px)
            )

    # --- ground plane -------------------------------------------------------------------------
    def pixel_to_ground(
        self, pixels: Array, height_m: float = 0.0
    ) -> tuple[Array, NDArray[np.bool_]]:
        """Pixels (N, 2) -> robot-frame points (N, 2) on the plane z = height_m, and a mask of
        pixels whose ray meets that plane in front of the camera (others are NaN)."""
        d = self.unproject(pixels)
        c = self.position
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (height_m - c[2]) / d[:, 2]
        ok = np.isfinite(t) & (t > 0)
        xy = c[:2] + d[:, :2] * t[:, None]
        xy[~ok] = np.nan
        return xy, ok

    def ground_to_pixel(
        self, points_xy: Array, height_m: float = 0.0
    ) -> tuple[Array, NDArray[np.bool_]]:
        """Robot-frame ground points (N, 2) on z = height_m -> pixels (N, 2), mask in front."""
        p = np.atleast_2d(np.asarray(points_xy, float))
        return self.project(np.column_stack([p, np.full(len(p), height_m)]))

    def ground_homography(self) -> Array:
        """H (3x3) with pixel ~ H @ (x, y, 1) for robot-frame ground points (z = 0)."""
        cr = self.camera_from_robot
        m = np.column_stack([cr.rotation[:, 0], cr.rotation[:, 1], cr.translation])
        return self.intrinsics.matrix @ m

    def horizon_row(self, u: float) -> float:
        """Image row of the horizon (rays parallel to the ground) at column u; NaN if none."""
        k = self.intrinsics
        r = self.robot_from_camera.rotation
        # A ray direction d_cam = ((u-cx)/fx, (v-cy)/fy, 1) is horizontal when (R d_cam)_z = 0.
        a = (u - k.cx) / k.fx
        denom = r[2, 1] / k.fy
        if abs(denom) < 1e-12:
            return float("nan")
        return float(k.cy - (r[2, 0] * a + r[2, 2]) / denom)


def ipm_homography(
    camera: CameraModel,
    x_range_m: tuple[float, float],
    y_range_m: tuple[float, float],
    m_per_px: float,
) -> tuple[Array, tuple[int, int]]:
    """Homography from an inverse-perspective (top-down) image to the camera image.

    The IPM image's row 0 is the far edge (x = x_max) and column 0 the left edge (y = y_max), so
    it looks like the ground seen from above with the robot at the bottom. Returns (H, (w, h))
    with camera_pixel ~ H @ (col, row, 1); use cv2.warpPerspective(img, H, (w, h),
    flags=cv2.WARP_INVERSE_MAP)."""
    x0, x1 = x_range_m
    y0, y1 = y_range_m
    w = max(1, round((y1 - y0) / m_per_px))
    h = max(1, round((x1 - x0) / m_per_px))
    # ground (x, y) of IPM pixel (c, r): x = x1 - (r + 0.5) * s, y = y1 - (c + 0.5) * s
    s = m_per_px
    g = np.array([[0.0, -s, x1 - 0.5 * s], [-s, 0.0, y1 - 0.5 * s], [0.0, 0.0, 1.0]])
    return camera.ground_homography() @ g, (w, h)


def ipm_pixel_to_ground(
    cols_rows: Array,
    x_range_m: tuple[float, float],
    y_range_m: tuple[float, float],
    m_per_px: float,
) -> Array:
    """IPM image pixels (N, 2: col, row) -> robot-frame ground points (N, 2)."""
    cr = np.atleast_2d(np.asarray(cols_rows, float))
    x = x_range_m[1] - (cr[:, 1] + 0.5) * m_per_px
    y = y_range_m[1] - (cr[:, 0] + 0.5) * m_per_px
    return np.column_stack([x, y])
