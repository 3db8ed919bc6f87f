"""The thesis's equations (§5.2.1) on worked numbers, and against the camera model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from goalie.geometry.camera import CameraIntrinsics, CameraModel
from goalie.geometry.frames import FieldXY
from goalie.geometry.kinematics import BODY_FROM_OPTICAL
from goalie.geometry.transforms import Transform3, rot_y, rot_z
from goalie.modeling import thesis_heuristics as th
from goalie.modeling.thesis_tracker import ThesisTracker


def test_eq1_distance():
    assert th.ball_from_head_angles(0.5, 0.0, math.radians(45))[1] == pytest.approx(0.5)
    assert th.ball_from_head_angles(0.5, 0.0, math.radians(60))[1] == pytest.approx(0.866, 1e-3)
    assert all(math.isnan(v) for v in th.ball_from_head_angles(0.5, 0.0, math.pi / 2))


def test_eq2_eq3_lateral():
    h, tv, thh = 0.5, math.radians(45), math.radians(30)
    r = 0.5 * math.sqrt(2)  # the slant range H / cos(theta_v)
    assert th.ball_from_head_angles(h, thh, tv)[0] == pytest.approx(r * math.tan(thh))
    assert th.ball_from_head_angles(h, 0.0, tv) == pytest.approx((0.0, 0.5))


def _camera(height, pitch, yaw):
    k = CameraIntrinsics.from_fov(640, 480, math.radians(42.5))
    rot = rot_z(yaw) @ rot_y(pitch) @ BODY_FROM_OPTICAL
    return CameraModel(k, Transform3(rot, np.array([0.0, 0.0, height])))


@pytest.mark.parametrize("pitch_deg", [20.0, 35.0, 50.0])
def test_eq1_agrees_with_the_camera_model_straight_ahead(pitch_deg):
    h, pitch = 0.45, math.radians(pitch_deg)
    cam = _camera(h, pitch, 0.0)
    k = cam.intrinsics
    p = th.ball_from_camera(cam, (k.cx, k.cy), 0.0)
    _, tv = th.head_to_thesis_angles(0.0, pitch)
    assert p is not None
    assert p.x == pytest.approx(th.ball_from_head_angles(h, 0.0, tv)[1], rel=1e-9)
    assert p.y == pytest.approx(0.0, abs=1e-9)


def test_eq3_is_approximate_off_axis():
    """With the head turned, the exact ground point is at distance H tan(theta_v) in direction
    theta_h; eq. 3 overstates the lateral offset by 1 / (sin(theta_v) cos(theta_h))."""
    h, pitch, yaw = 0.45, math.radians(30), math.radians(20)
    cam = _camera(h, pitch, yaw)
    p = th.ball_from_camera(cam, (cam.intrinsics.cx, cam.intrinsics.cy), 0.0)
    thh, tv = th.head_to_thesis_angles(yaw, pitch)
    x_thesis, _ = th.ball_from_head_angles(h, thh, tv)
    assert p is not None
    assert x_thesis / p.y == pytest.approx(1.0 / (math.sin(tv) * math.cos(thh)), rel=1e-9)


def test_eq4_eq5():
    assert th.speed_from_frames(2.0, 1.95) == pytest.approx(0.05)  # per frame
    assert th.speed_from_frames(2.0, 1.95, 1 / 30) == pytest.approx(1.5)
    assert th.acceleration_from_frames(1.5, 1.49, 1 / 30) == pytest.approx(0.3)


def test_eq6_eq7_collision_point():
    assert th.line_slope(0.0, 2.0, 1.0, 1.0) == pytest.approx(-1.0)
    assert th.collision_point(0.0, 2.0, 1.0, 1.0) == pytest.approx(2.0)
    assert th.collision_point(0.3, 2.0, 0.3, 1.0) == pytest.approx(0.3)  # straight at the line
    assert math.isnan(th.collision_point(0.0, 1.0, 1.0, 1.0))  # parallel to the line
    # The printed right-hand side of (7) has the sign flipped (module docstring).
    printed = (1.0 - 0.0) * 1.0 / (1.0 - 2.0) + 1.0
    assert printed != pytest.approx(th.collision_point(0.0, 2.0, 1.0, 1.0))


def test_stop_distance_and_time():
    assert th.reaches_goal(1.5, 1.0, 0.30)  # stops after 1.667 m
    assert not th.reaches_goal(1.8, 1.0, 0.30)
    assert th.time_to_goal(1.3, 1.8, 0.30) == pytest.approx(0.77, abs=0.01)  # FACTS §3
    assert th.time_to_goal(3.0, 1.8, 0.30) == pytest.approx(2.0, abs=0.01)
    assert math.isinf(th.time_to_goal(1.8, 1.0, 0.30))


def test_frames_round_trip():
    p = FieldXY(-3.2, 0.4)
    x, y = th.thesis_from_field(p, -4.5)
    assert (x, y) == pytest.approx((0.4, 1.3))
    q = th.field_from_thesis(x, y, -4.5)
    assert (q.x, q.y) == pytest.approx((p.x, p.y))


def test_tracker_on_an_exact_track():
    tr = ThesisTracker(0.30)
    v, dt = 1.8, 1 / 30
    for k in range(3):
        t = k * dt
        s = v * t - 0.15 * t * t
        e = tr.add(t, 0.2 + 0.1 * s / math.hypot(0.1, 1.0), 1.3 - s / math.hypot(0.1, 1.0))
    assert e.valid and e.reaches
    assert e.collision_x_m == pytest.approx(0.2 + 0.1 * 1.3, abs=1e-6)
    assert e.track_speed_m_s == pytest.approx(v, abs=0.02)
    assert e.accel_y_m_s2 == pytest.approx(0.30 / math.hypot(0.1, 1.0), abs=0.05)
    assert tr.add(math.nan, 0.0, 0.0) == e and tr.rejected == 1
