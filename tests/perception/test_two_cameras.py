"""Both cameras and both pixel formats: the lower camera's ball at the feet (rendered with the
simulator's lower camera model), YUYV frames, and a keeper whose ball model is missing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from goalie.geometry.frames import FieldXY, Pose2D
from goalie.perception.image_format import rgb_to_yuyv
from goalie.perception.pipeline import VisionPerception
from goalie.representations.sensor import CameraFrame, JointAngles, SensorFrame
from goalie.sim.ground_truth import frame_truth, posture_with_head
from goalie.sim.lower_render import random_lower_view, render_lower


def _frame(img, cam, lower=None, encoding="rgb"):
    return SensorFrame(
        time_s=1.0,
        joints=JointAngles(0.0, 0.0),
        camera=CameraFrame(img, cam, 1.0, encoding=encoding),
        camera_model=cam,
        odometry=Pose2D(0.0, 0.0, 0.0),
        fallen=False,
        lower_camera=lower,
    )


@pytest.fixture(scope="module")
def feet_view(renderer):
    """The ball 0.25 m in front of the keeper's feet: below the upper camera's view, in the
    lower camera's."""
    sim = renderer.session.sim
    sim.reset(
        FieldXY(-3.75, 0.02), Pose2D(-4.0, 0.0, 0.0), posture_with_head(renderer.posture, 0.0, 0.35)
    )
    sim.step(30)
    up, ucam = sim.render(), sim.camera_model()
    low, lcam = render_lower(sim), sim.camera_model(lower=True)
    lt = frame_truth(sim.field, lcam, sim.base_pose, tuple(sim.ball_position()))
    ut = frame_truth(sim.field, ucam, sim.base_pose, tuple(sim.ball_position()))
    return up, ucam, low, lcam, ut, lt


def test_the_ball_at_the_feet_is_seen_by_the_lower_camera(feet_view, vision):
    up, ucam, low, lcam, ut, lt = feet_view
    assert low.shape == (240, 320, 3)
    assert ut.ball is None and lt.ball is not None and lt.ball.radius_px > 30

    def at_feet(percepts):
        return [
            b
            for b in percepts.balls
            if math.dist((b.position.x, b.position.y), lt.ball.robot_xy) < 0.15
        ]

    # (The upper camera reports a weak false ball 0.7 m ahead in this view, p ~ 0.53.)
    assert at_feet(vision.step(_frame(up, ucam))) == []
    p = vision.step(_frame(up, ucam, CameraFrame(low, lcam, 1.0, name="lower")))
    assert len(at_feet(p)) == 1
    b = at_feet(p)[0]
    assert math.dist(b.pixel, lt.ball.pixel) < 0.15 * lt.ball.radius_px
    assert abs(b.radius_px - lt.ball.radius_px) < 0.2 * lt.ball.radius_px
    assert math.dist((b.position.x, b.position.y), lt.ball.robot_xy) < 0.04
    # In YUYV, as the NAO's cameras deliver it, both cameras: the same ball.
    py = vision.step(
        _frame(
            rgb_to_yuyv(up),
            ucam,
            CameraFrame(rgb_to_yuyv(low), lcam, 1.0, encoding="yuyv", name="lower"),
            encoding="yuyv",
        )
    )
    assert len(at_feet(py)) == 1 and math.dist(at_feet(py)[0].pixel, b.pixel) < 2.0


def test_lower_views_are_seeded_and_mostly_found(renderer, vision):
    sim = renderer.session.sim
    a = random_lower_view(sim, renderer.posture, np.random.default_rng(4))
    b = random_lower_view(sim, renderer.posture, np.random.default_rng(4))
    assert np.array_equal(a.image, b.image)
    rng = np.random.default_rng(11)
    seen = found = 0
    for _ in range(30):
        v = random_lower_view(sim, renderer.posture, rng)
        tb = v.truth.ball
        balls = vision.lower_balls(v.image, v.camera)
        if tb is None or not tb.counted:
            continue
        seen += 1
        found += any(math.dist(c.centre_px, tb.pixel) < max(4, tb.radius_px) for c in balls)
    assert seen >= 8 and found >= seen - 1


def test_bad_lower_and_yuyv_frames_are_counted_not_fatal(feet_view, vision):
    up, ucam, _low, lcam, _ut, _lt = feet_view
    vision.reset()
    # A lower image of the upper camera's size: counted, the upper camera's percepts kept.
    p = vision.step(_frame(up, ucam, CameraFrame(up, lcam, 1.0, name="lower")))
    assert p.rejected.get("lower_image_size_mismatch") == 1 and p.landmarks
    # YUYV of the wrong layout (odd width, three channels).
    for bad in (np.zeros((480, 639, 2), np.uint8), np.zeros((480, 640, 3), np.uint8)):
        q = vision.step(_frame(bad, ucam, encoding="yuyv"))
        assert q.balls == () and q.rejected == {"image_format": 1}
    q = vision.step(_frame(up.astype(np.float32)[:, :, :2], ucam, encoding="yuyv"))
    assert q.rejected == {"image_dtype": 1}
    assert vision.rejected["image_format"] == 2


def test_a_keeper_without_its_ball_model_goes_on_without_balls(
    feet_view, settings, field, monkeypatch, tmp_path
):
    import goalie.perception.ball_cnn as ball_cnn

    monkeypatch.setattr(ball_cnn, "MODEL_PATH", tmp_path / "missing.onnx")
    monkeypatch.setattr(ball_cnn, "load", lambda path=None: ball_cnn.BallCnn(tmp_path / "x.onnx"))
    vp = VisionPerception.from_settings(settings, field)
    assert vp.model_error is not None and "not found" in vp.model_error
    up, ucam, low, lcam, _ut, _lt = feet_view
    p = vp.step(_frame(up, ucam, CameraFrame(low, lcam, 1.0, name="lower")))
    assert p.balls == () and p.rejected == {"ball_model": 1} and p.landmarks
    assert vp.rejected["ball_model"] == 1
