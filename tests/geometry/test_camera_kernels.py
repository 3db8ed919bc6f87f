"""The compiled field-point projection against Pose2D and CameraModel."""

import math

import numpy as np

from goalie.geometry.camera import CameraIntrinsics, CameraModel
from goalie.geometry.camera_kernels import project_field_points
from goalie.geometry.frames import FieldXY, Pose2D
from goalie.geometry.kinematics import BODY_FROM_OPTICAL
from goalie.geometry.transforms import Transform3, rot_y, rot_z


def test_matches_pose_and_camera_model() -> None:
    k = CameraIntrinsics.from_fov(640, 480, math.radians(48))
    # a head camera 0.5 m up, turned 0.3 rad left and pitched 0.35 rad down
    rot = rot_z(0.3) @ rot_y(0.35) @ BODY_FROM_OPTICAL
    cam = CameraModel(k, Transform3(rot, np.array([0.05, 0.0, 0.5])))
    pose = Pose2D(-3.5, 0.4, 0.2)
    rng = np.random.default_rng(3)
    pts = np.column_stack(
        [rng.uniform(-4.5, 0.0, 200), rng.uniform(-3, 3, 200), rng.uniform(0, 0.1, 200)]
    )
    rel, uv, vis = np.empty((200, 3)), np.empty((200, 2)), np.empty(200, dtype=np.bool_)
    rc = cam.robot_from_camera
    margin = 5.0
    project_field_points(
        pts, pose.x, pose.y, pose.theta, rc.rotation, rc.translation, k.fx, k.fy, k.cx, k.cy,
        -0.5 + margin, k.width - 0.5 - margin, -0.5 + margin, k.height - 0.5 - margin, 3.0,
        rel, uv, vis,
    )  # fmt: skip
    for i in range(200):
        r = pose.to_robot(FieldXY(pts[i, 0], pts[i, 1]))
        assert abs(rel[i, 0] - r.x) < 1e-12 and abs(rel[i, 1] - r.y) < 1e-12
    ref_uv, front = cam.project(rel)
    near = np.hypot(rel[:, 0], rel[:, 1]) <= 3.0
    in_image = front & cam.in_image(ref_uv, margin)
    np.testing.assert_allclose(uv[front], ref_uv[front], atol=1e-9)
    assert np.all(np.isnan(uv[~front]))
    assert np.array_equal(vis, in_image & near)
    assert np.any(in_image & ~near)  # the range cut-off removed some
    assert 5 < vis.sum() < 195  # some inside, some outside the image


def test_camera_in_robot_matches_the_matrix_form() -> None:
    from goalie.geometry.camera_kernels import camera_in_robot
    from goalie.geometry.transforms import rot_x

    rng = np.random.default_rng(5)
    mjcam_from_optical = np.diag([1.0, -1.0, -1.0])
    for _ in range(20):
        a, b, c = rng.uniform(-math.pi, math.pi, 3)
        xmat = rot_z(a) @ rot_y(b) @ rot_x(c)
        xpos = rng.uniform(-4.0, 4.0, 3)
        bx, by, th = rng.uniform(-4.0, 4.0), rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)
        rot, pos = np.empty((3, 3)), np.empty(3)
        camera_in_robot(xmat.reshape(9), xpos, bx, by, th, rot, pos)
        robot_from_field = rot_z(-th)
        np.testing.assert_allclose(rot, robot_from_field @ xmat @ mjcam_from_optical, atol=1e-14)
        np.testing.assert_allclose(
            pos, robot_from_field @ (xpos - np.array([bx, by, 0.0])), atol=1e-14
        )
