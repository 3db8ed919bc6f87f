"""Camera models for tests: a pinhole camera at a given height looking at a ground point."""

from __future__ import annotations

import numpy as np

from goalie.geometry.camera import CameraIntrinsics, CameraModel
from goalie.geometry.transforms import Transform3


def camera_looking_at(target_xy: tuple[float, float], height_m: float = 0.5) -> CameraModel:
    """A 640x480 camera (f 550 px) `height_m` above the robot origin looking at a ground point
    (robot frame), its image x axis level."""
    k = CameraIntrinsics(width=640, height=480, fx=550.0, fy=550.0, cx=319.5, cy=239.5)
    p = np.array([0.0, 0.0, height_m])
    z = np.array([target_xy[0], target_xy[1], 0.0]) - p
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return CameraModel(k, Transform3(np.column_stack([x, y, z]), p))
