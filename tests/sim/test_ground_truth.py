"""Vision ground truth: junctions hidden behind the ball or a goal post are not counted."""

from __future__ import annotations

import math

import numpy as np

from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import Pose2D
from goalie.sim.ground_truth import frame_truth, occluded
from tests.cameras import camera_looking_at


def test_occluded_sphere_and_cylinder() -> None:
    eye = np.array([0.0, 0.0, 0.5])
    pts = np.array([[2.0, 0.0, 0.0], [2.0, 0.3, 0.0], [1.0, 0.0, 0.0]])
    ball = [(np.array([2.0, 0.0, 0.05]), 0.05)]
    # The ball resting on a point hides it; a point beside it or before it is seen.
    assert occluded(eye, pts, ball, []).tolist() == [True, False, False]
    post = [(1.5, 0.0, 0.05, 0.8)]
    assert occluded(eye, pts, [], post).tolist() == [True, False, False]
    # A post shorter than where the ray passes does not hide (ray above it).
    low = [(0.2, 0.0, 0.05, 0.1)]
    assert occluded(eye, pts, [], low).tolist() == [False, False, False]
    # A point on the sphere's far side from the eye is hidden, one on the near side is not.
    near_side = np.array([[1.95, 0.0, 0.05]])
    far_side = np.array([[2.05, 0.0, 0.05]])
    assert not occluded(eye, near_side, ball, [])[0]
    assert occluded(eye, far_side, ball, [])[0]


def test_ball_on_a_corner_is_listed_not_counted(field: FieldGeometry) -> None:
    corner = next(i for i in field.intersections if i.name == "own_corner_left")
    cx, cy = corner.position.x, corner.position.y
    # 2 m in front of the robot, straight ahead.
    pose = Pose2D(cx + 2.0, cy, math.pi)
    cam = camera_looking_at((2.0, 0.0))
    r = field.ball_radius

    def counted(ball: tuple[float, float, float] | None) -> bool:
        t = frame_truth(field, cam, pose, ball)
        return next(c for c in t.corners if c.name == "own_corner_left").counted

    assert counted(None)
    assert not counted((cx, cy, r))  # resting on the junction
    assert not counted((cx + 0.3, cy, r))  # in front of it
    assert counted((cx - 0.3, cy, r))  # behind it
    assert counted((cx, cy - 0.4, r))  # beside it


def test_carpet_edge_behind_the_goal_net_is_not_truth(field: FieldGeometry) -> None:
    """Looking at the own goal from 3 m: the carpet's edge behind the goal (its net in front)
    has no truth row; beside the goal it keeps its row."""
    from goalie.sim.ground_truth import boundary_rows, goal_boxes

    pose = Pose2D(-field.half_length + 3.0, 0.0, math.pi)
    cam = camera_looking_at((3.5, 0.0))
    free = boundary_rows(cam, pose, field.carpet_half_extents)
    seen = boundary_rows(cam, pose, field.carpet_half_extents, goal_boxes(field))
    assert np.isfinite(free).all()
    assert np.isnan(seen[300:340]).all()  # straight ahead: through the goal's back net
    # The goal spans about +-16 deg of the +-30 deg view: the outer columns are beside it.
    ok = np.isfinite(seen)
    assert ok[:100].all() and ok[-100:].all()
    assert np.array_equal(seen[ok], free[ok])


def test_skewed_rows_follow_the_rolling_shutter_shear() -> None:
    """A camera panning left at 1 rad/s shears the image: a sloped edge's rows move by the
    slope times the shift of their row, a flat one not at all; small rates leave them."""
    from goalie.sim.ground_truth import skewed_rows

    h, fx, readout = 480, 550.0, 0.037
    cols = np.arange(640, dtype=float)
    flat = np.full(640, 100.0)
    assert np.allclose(skewed_rows(flat, h, (0.0, 1.0), fx, fx, readout), 100.0)
    sloped = 100.0 + 0.5 * cols
    out = skewed_rows(sloped, h, (0.0, 1.0), fx, fx, readout)
    a = -fx * 1.0 * readout / h
    # y = B(x - a (y - h/2)) = 100 + 0.5 (x - a (y - h/2)), solved for y.
    want = (100.0 + 0.5 * cols + 0.5 * a * h / 2) / (1.0 + 0.5 * a)
    inner = slice(20, 620)  # (at the sides the warp repeats the image's edge column)
    assert np.allclose(out[inner], want[inner], atol=0.05)
    assert np.array_equal(skewed_rows(sloped, h, (0.0, 0.001), fx, fx, readout), sloped)


def test_shutter_shift_is_where_the_rolling_shutter_puts_a_point() -> None:
    """A bright dot warped by `skew_and_blur` (a camera panning and tilting) lands where
    `shutter_shift` says; slow rates leave points where they are."""
    import cv2

    from goalie.sim.ground_truth import shutter_shift
    from goalie.sim.nao_camera import skew_and_blur

    h, w, fx, readout = 480, 640, 550.0, 0.037
    omega = (0.3, -1.2)
    shift = shutter_shift(h, omega, fx, fx, readout)
    assert shift is not None
    for u, v in ((320.0, 240.0), (100.0, 40.0), (560.0, 420.0), (300.0, 60.0)):
        img = np.zeros((h, w), np.float32)
        cv2.circle(img, (round(u), round(v)), 3, 1.0, -1)
        out = skew_and_blur(img, omega, fx, fx, readout, 0.0)
        ys, xs = np.nonzero(out > 0.05)
        wgt = out[ys, xs]
        got = (float((xs * wgt).sum() / wgt.sum()), float((ys * wgt).sum() / wgt.sum()))
        want = shift(np.array([[round(u), round(v)]], float))[0]
        assert math.dist(got, want) < 0.3
    # The image top moves by about a column shift of fx w readout / 2 (here 12 px).
    top = shift(np.array([[320.0, 0.0]]))[0]
    assert abs(top[0] - 320.0) > 10.0
    assert shutter_shift(h, (0.0, 0.01), fx, fx, readout) is None


def test_ball_visible_fraction_counts_the_pixels_that_show_the_ball() -> None:
    from goalie.sim.ground_truth import ball_visible_fraction

    ids = np.full((100, 120), 7, np.int32)  # geom 7: a robot's leg everywhere
    ball, net = frozenset({3, 4}), frozenset({9})
    yy, xx = np.mgrid[:100, :120]
    disc = (xx - 50.0) ** 2 + (yy - 40.0) ** 2 <= 10.0**2
    ids[disc] = 4
    assert ball_visible_fraction(ids, ball, (50.0, 40.0), 10.0) == 1.0
    half = ids.copy()
    half[:, 50:] = 7  # the leg in front of the right half
    assert 0.4 < ball_visible_fraction(half, ball, (50.0, 40.0), 10.0) < 0.6
    behind_net = ids.copy()
    behind_net[:, 50:] = 9
    assert ball_visible_fraction(behind_net, ball, (50.0, 40.0), 10.0, net) == 1.0
    assert ball_visible_fraction(ids, ball, (50.0, 40.0), 10.0, frozenset()) == 1.0
    # Only the part inside the image counts; a disc wholly outside shows nothing.
    edge = np.full((100, 120), 7, np.int32)
    edge[(xx - 2.0) ** 2 + (yy - 40.0) ** 2 <= 100.0] = 3
    assert ball_visible_fraction(edge, ball, (2.0, 40.0), 10.0) == 1.0
    assert ball_visible_fraction(ids, ball, (-30.0, 40.0), 10.0) == 0.0
