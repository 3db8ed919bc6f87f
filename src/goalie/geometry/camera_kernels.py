"""Field points through a robot pose and a camera into pixels, with the in-image test, in one
compiled pass (`goalie.jit`): what `Pose2D.to_robot`, `CameraModel.project` and
`CameraModel.in_image` compute for a few dozen points, without their dozen small array
operations each. Used where every cycle projects the whole landmark map (the oracle)."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from goalie.jit import njit

F64 = NDArray[np.float64]


@njit
def project_field_points(
    points: F64,
    pose_x: float,
    pose_y: float,
    pose_theta: float,
    robot_rot: F64,
    robot_trans: F64,
    fx: float,
    fy: float,
    cx: float,
    cy: float,
    u_min: float,
    u_max: float,
    v_min: float,
    v_max: float,
    max_range_m: float,
    rel: F64,
    uv: F64,
    visible: NDArray[np.bool_],
) -> None:
    """Field points (N, 3) seen from the robot pose (x, y, theta): robot-frame positions into
    `rel` (N, 3); pixels into `uv` (N, 2), NaN behind the camera, through the camera pose
    `robot_from_camera` (`robot_rot` (3, 3), `robot_trans` (3,)), inverted here, and the
    pinhole (fx, fy, cx, cy); `visible` (N,): in front of the camera, inside
    [u_min, u_max] x [v_min, v_max] and at most `max_range_m` from the robot on the ground."""
    # camera_from_robot = (R^T, -R^T t), as `Transform3.inverse` computes it
    cam_rot = np.empty((3, 3))
    cam_trans = np.empty(3)
    for a in range(3):
        for b in range(3):
            cam_rot[a, b] = robot_rot[b, a]
    for a in range(3):
        cam_trans[a] = (
            -cam_rot[a, 0] * robot_trans[0]
            + -cam_rot[a, 1] * robot_trans[1]
            + -cam_rot[a, 2] * robot_trans[2]
        )
    c = math.cos(pose_theta)
    s = math.sin(pose_theta)
    for i in range(points.shape[0]):
        dx = points[i, 0] - pose_x
        dy = points[i, 1] - pose_y
        rx = c * dx + s * dy
        ry = -s * dx + c * dy
        rz = points[i, 2]
        rel[i, 0] = rx
        rel[i, 1] = ry
        rel[i, 2] = rz
        px = cam_rot[0, 0] * rx + cam_rot[0, 1] * ry + cam_rot[0, 2] * rz + cam_trans[0]
        py = cam_rot[1, 0] * rx + cam_rot[1, 1] * ry + cam_rot[1, 2] * rz + cam_trans[1]
        pz = cam_rot[2, 0] * rx + cam_rot[2, 1] * ry + cam_rot[2, 2] * rz + cam_trans[2]
        if pz > 1e-9:
            u = px / pz * fx + cx
            v = py / pz * fy + cy
            uv[i, 0] = u
            uv[i, 1] = v
            visible[i] = (
                u_min <= u <= u_max and v_min <= v <= v_max and math.hypot(rx, ry) <= max_range_m
            )
        else:
            uv[i, 0] = math.nan
            uv[i, 1] = math.nan
            visible[i] = False


@njit
def camera_in_robot(
    cam_xmat: F64,
    cam_xpos: F64,
    base_x: float,
    base_y: float,
    base_theta: float,
    rot: F64,
    pos: F64,
) -> None:
    """A MuJoCo camera's world pose (`cam_xmat` (9,) row-major, its -z axis the view
    direction; `cam_xpos` (3,)) as the optical frame (z forward, y down) in the robot frame
    of a base at (base_x, base_y, base_theta) on the field: robot_from_field @ (xmat @
    diag(1, -1, -1)), with the position shifted and rotated likewise. Writes `rot` (3, 3) and
    `pos` (3,)."""
    c = math.cos(base_theta)
    s = math.sin(base_theta)
    for j in range(3):
        sign = 1.0 if j == 0 else -1.0
        m0 = sign * cam_xmat[j]
        m1 = sign * cam_xmat[3 + j]
        m2 = sign * cam_xmat[6 + j]
        rot[0, j] = c * m0 + s * m1
        rot[1, j] = -s * m0 + c * m1
        rot[2, j] = m2
    dx = cam_xpos[0] - base_x
    dy = cam_xpos[1] - base_y
    pos[0] = c * dx + s * dy
    pos[1] = -s * dx + c * dy
    pos[2] = cam_xpos[2]
