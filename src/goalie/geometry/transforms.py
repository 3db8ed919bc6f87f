"""Rigid 3-D transforms as pure functions over numpy arrays (metres, radians)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from goalie.fast_init import fast_init

Vec3 = NDArray[np.float64]
Mat3 = NDArray[np.float64]


def rot_x(a: float) -> Mat3:
    """Rotation about x by `a` radians."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> Mat3:
    """Rotation about y by `a` radians."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> Mat3:
    """Rotation about z by `a` radians."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def quat_zxy(yaw: float, roll: float, pitch: float) -> tuple[float, float, float, float]:
    """The unit quaternion (w, x, y, z) of rot_z(yaw) @ rot_x(roll) @ rot_y(pitch), radians."""
    cz, sz = math.cos(yaw / 2), math.sin(yaw / 2)
    cx, sx = math.cos(roll / 2), math.sin(roll / 2)
    cy, sy = math.cos(pitch / 2), math.sin(pitch / 2)
    # (cz + sz k)(cx + sx i) = cz cx + cz sx i + sz sx j + sz cx k; then times (cy + sy j).
    w, x, y, z = cz * cx, cz * sx, sz * sx, sz * cx
    return (w * cy - y * sy, x * cy - z * sy, y * cy + w * sy, z * cy + x * sy)


@fast_init
@dataclass(frozen=True)
class Transform3:
    """A rigid transform: p_parent = rotation @ p_child + translation.

    The names of the two frames live in the variable name, e.g. `robot_from_camera`.
    rotation: 3x3, orthonormal; translation: metres."""

    rotation: Mat3
    translation: Vec3

    @staticmethod
    def identity() -> Transform3:
        return Transform3(np.eye(3), np.zeros(3))

    @staticmethod
    def from_rt(rotation: Mat3, translation: Vec3 | tuple[float, float, float]) -> Transform3:
        return Transform3(np.asarray(rotation, float), np.asarray(translation, float))

    def __matmul__(self, other: Transform3) -> Transform3:
        return Transform3(
            self.rotation @ other.rotation, self.rotation @ other.translation + self.translation
        )

    def apply(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """Transform points of shape (3,) or (N, 3)."""
        p = np.asarray(points, float)
        return p @ self.rotation.T + self.translation

    def inverse(self) -> Transform3:
        rt = self.rotation.T
        return Transform3(rt, -rt @ self.translation)

    def is_finite(self) -> bool:
        return bool(np.all(np.isfinite(self.rotation)) and np.all(np.isfinite(self.translation)))
