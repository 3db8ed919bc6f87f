"""The learned ball network (`ball_cnn`): its model card and file checked on load, the patches,
every ball found with a circle that fits, the pose-guided proposals, both cameras and YUYV
through the pipeline, a keeper without its model, and the dataset bench's every-ball scoring.
No real image is needed: synthetic balls and rendered frames."""

from __future__ import annotations

import dataclasses
import json
import math
import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest

from goalie.bench.vision_dataset import score_balls
from goalie.bench.vision_eval import FeatureScore, score_robots
from goalie.config import ConfigError, Settings
from goalie.geometry.frames import FieldXY, Pose2D
from goalie.perception import ball_cnn
from goalie.perception.ball import BallCandidate, expected_radius_px, expected_radius_rows
from goalie.perception.ball_cnn import (
    CLASSES,
    INPUT_SIDES,
    MODEL_PATH,
    PATCH,
    BallCnn,
    ModelError,
    box_iou,
    crop_patch,
    detect_balls_cnn_without_pose,
    to_input,
)
from goalie.perception.ball_proposals import ball_proposals
from goalie.perception.image_format import rgb_to_yuyv
from goalie.perception.params import VisionParams
from goalie.perception.pipeline import VisionPerception
from goalie.representations.sensor import CameraFrame, JointAngles, SensorFrame
from goalie.sim.ground_truth import frame_truth

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def params(settings):
    return settings.load(VisionParams, "vision")


@pytest.fixture(scope="module")
def cnn_vision(params, field):
    return VisionPerception(dataclasses.replace(params, ball_detector="cnn"), field)


def _grass(h=480, w=640, seed=0):
    rng = np.random.default_rng(seed)
    img = np.zeros((h, w, 3), np.float64)
    img[:] = (40, 120, 35)
    img += rng.normal(0, 8, img.shape)
    return np.clip(img, 0, 255).astype(np.uint8)


def _draw_ball(img, u, v, r):
    cv2.circle(img, (u, v), r, (235, 235, 235), -1, cv2.LINE_AA)
    for a in range(5):
        t = a * 2 * math.pi / 5
        c = (round(u + 0.55 * r * math.cos(t)), round(v + 0.55 * r * math.sin(t)))
        cv2.circle(img, c, max(1, r // 4), (25, 25, 25), -1, cv2.LINE_AA)
    cv2.circle(img, (u, v), max(1, r // 4), (25, 25, 25), -1, cv2.LINE_AA)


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


# ---------------------------------------------------------------- the model file and its card


def _copy_model(tmp_path, card_edit=None, onnx=MODEL_PATH):
    p = tmp_path / "m.onnx"
    shutil.copy(onnx, p)
    card = json.loads(MODEL_PATH.with_suffix(".json").read_text())
    if card_edit is not None:
        card_edit(card)
    p.with_suffix(".json").write_text(json.dumps(card))
    return p


def test_the_shipped_model_loads_with_its_card():
    m = BallCnn(MODEL_PATH)
    assert m.card["input"] == [3, m.side, m.side] and m.side in INPUT_SIDES
    assert tuple(m.card["classes"]) == CLASSES
    assert MODEL_PATH.stat().st_size < 3_000_000
    # NaoTH and TORSO-21 frames are held out: never trained on.
    assert not any("naoth" in t.lower() or "torso" in t.lower() for t in m.trained_on)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda c: c.update(input=[3, 16, 16]), "input"),
        (lambda c: c.update(input=[3, 24, 32]), "input"),
        (lambda c: c.update(input="32"), "input"),
        (lambda c: c.update(classes=["background", "ball"]), "classes"),
        (lambda c: c.update(context=3.0), "context"),
        (lambda c: c.update(sha256="0" * 64), "sha256"),
    ],
)
def test_a_card_of_another_network_is_refused(tmp_path, edit, message):
    with pytest.raises(ModelError, match=message):
        BallCnn(_copy_model(tmp_path, edit))


def test_missing_corrupt_or_wrong_shape_models_are_refused(tmp_path):
    with pytest.raises(ModelError, match="not found"):
        BallCnn(tmp_path / "missing.onnx")
    p = _copy_model(tmp_path)
    p.with_suffix(".json").write_text("{not json")
    with pytest.raises(ModelError, match="card unreadable"):
        BallCnn(p)
    p = _copy_model(tmp_path, lambda c: c.pop("sha256"))
    p.write_bytes(b"\x08\x01garbage")
    with pytest.raises(ModelError, match=r"unreadable|cannot run"):
        BallCnn(p)
    # A network with the right input but 4 outputs instead of 6.
    p = _copy_model(tmp_path, lambda c: c.pop("sha256"), DATA / "wrong_output.onnx")
    with pytest.raises(ModelError, match="output shape"):
        BallCnn(p)


def test_a_keeper_without_its_ball_model_goes_on_without_balls(
    renderer, params, field, monkeypatch, tmp_path
):
    monkeypatch.setattr(ball_cnn, "load", lambda path=None: BallCnn(tmp_path / "x.onnx"))
    vp = VisionPerception(dataclasses.replace(params, ball_detector="cnn"), field)
    assert vp.model_error is not None and "not found" in vp.model_error
    s = renderer.scene(Pose2D(-4.2, 0.0, 0.0), FieldXY(-2.7, 0.3), 0.0, 0.3)
    p = vp.step(_frame(s.image, s.camera))
    assert p.balls == () and p.rejected == {"ball_model": 1} and p.landmarks
    assert vp.rejected["ball_model"] == 1


def test_the_detector_is_a_checked_option():
    s = Settings()
    s.add_override('vision.ball_detector="svm"')
    with pytest.raises(ConfigError, match="ball_detector"):
        s.load(VisionParams, "vision")
    s = Settings()
    s.add_override('vision.ball_detector="mlp"')
    vp = VisionPerception(s.load(VisionParams, "vision"), None)  # type: ignore[arg-type]
    assert vp.cnn is None and vp.classifier is not None and not vp.reads_lower_camera


# ---------------------------------------------------------------- patches and balls


def test_crop_patch():
    img = _grass()
    p = crop_patch(img, 100.0, 100.0, 10.0)
    assert p is not None and p.shape == (PATCH, PATCH, 3) and p.dtype == np.uint8
    # Partly outside: borders replicated; mostly outside: none.
    assert crop_patch(img, 8.0, 8.0, 10.0) is not None
    assert crop_patch(img, -40.0, -40.0, 10.0) is None
    for bad in ((math.nan, 5.0, 5.0), (5.0, 5.0, math.inf), (5.0, 5.0, 0.5)):
        assert crop_patch(img, *bad) is None


def test_patches_are_resized_to_the_network_input_in_one_go():
    rng = np.random.default_rng(3)
    p = rng.integers(0, 256, (9, PATCH, PATCH, 3), dtype=np.uint8)
    for side in INPUT_SIDES:
        one = np.stack([cv2.resize(q, (side, side), interpolation=cv2.INTER_AREA) for q in p])
        assert np.array_equal(to_input(p, side), one)
    assert to_input(p[:0], 24).shape == (0, PATCH, PATCH, 3)


def test_network_tells_a_ball_from_grass_and_lines_and_fits_its_circle():
    img = _grass()
    _draw_ball(img, 200, 200, 20)
    cv2.line(img, (0, 400), (639, 400), (230, 230, 230), 6)
    spots = [(200, 200, 20), (450, 150, 20), (320, 400, 20)]
    out = ball_cnn.load().predict(np.stack([crop_patch(img, *s) for s in spots]))
    assert out.p_ball[0] > 0.5 > max(out.p_ball[1], out.p_ball[2])
    assert np.all((out.p_ball >= 0) & (out.p_ball <= 1)) and out.p_robot.shape == (3,)
    assert ball_cnn.load().predict(np.zeros((0, PATCH, PATCH, 3), np.uint8)).p_ball.shape == (0,)


def test_off_scale_candidates_are_fitted_to_the_rendered_ball(feet_view):
    """The lower camera's ball at the feet (radius > 25 px): candidates 0.8 and 1.2 times its
    size get a circle within 0.2 r of its centre and 20 % of its size. (Candidates 0.2 r off
    its centre at 0.7 r, or at 1.4 r, are not recognised: the pose-guided proposals sit at the
    expected radius, within a factor 1.3.)"""
    _up, _ucam, low, _lcam, _ut, lt = feet_view
    (cu, cv_), rr = lt.ball.pixel, lt.ball.radius_px
    spots = [(cu, cv_, 0.8 * rr), (cu, cv_, 1.2 * rr), (cu + 0.2 * rr, cv_ - 0.2 * rr, 1.2 * rr)]
    out = ball_cnn.load().predict(np.stack([crop_patch(low, *s) for s in spots]))
    for j, (u, v, r) in enumerate(spots):
        assert out.p_ball[j] > 0.5
        assert math.hypot(u + out.du[j] * r - cu, v + out.dv[j] * r - cv_) < 0.2 * rr
        assert abs(r * math.exp(out.log_scale[j]) - rr) < 0.2 * rr


def test_every_ball_is_found_near_ones_at_full_size(params):
    """Three balls, one of them near (radius 70 px, 140 px wide): all found, boxes that fit."""
    img = _grass()
    balls = [(120, 300, 10), (330, 330, 30), (520, 360, 70)]
    for u, v, r in balls:
        _draw_ball(img, u, v, r)
    dets = detect_balls_cnn_without_pose(img, None, params.ball_search, ball_cnn.load())
    for u, v, r in balls:
        hit = [d for d in dets if box_iou((*d.centre_px, d.radius_px), (u, v, r)) >= 0.5]
        assert len(hit) == 1, f"ball at {(u, v)} radius {r}: {dets}"
    assert len(dets) == 3
    assert detect_balls_cnn_without_pose(_grass(), None, params.ball_search, ball_cnn.load()) == []


def test_pose_guided_proposals_take_the_radius_each_row_expects(renderer, params):
    s = renderer.scene(Pose2D(-4.2, 0.0, 0.0), FieldXY(-2.7, 0.3), 0.0, 0.3)
    rows = expected_radius_rows(s.camera, renderer.world.field.ball_radius)
    assert rows.shape == (480,) and np.isfinite(rows[-1]) and rows[-1] > rows[300]
    props = ball_proposals(s.image, None, params.ball_search, rows, "bw", 12)
    assert len(props) > 0
    for _c, _u, v, r in props:
        assert r == pytest.approx(rows[int(np.clip(round(v), 0, 479))])
    # Rows of another image height: no proposals rather than wrong ones.
    assert len(ball_proposals(s.image, None, params.ball_search, rows[:100])) == 0
    # Filtering only the band of rows each radius applies to changes nothing (with and
    # without a field boundary, with and without the caller's half image).
    half = cv2.resize(s.image, (320, 240), interpolation=cv2.INTER_AREA)
    boundary = np.full(640, 150.0)
    for b in (None, boundary):
        for hf in (None, half):
            args = (s.image, b, params.ball_search, rows, "bw", 12)
            full = ball_proposals(*args, band=False, half_rgb=hf)
            fast = ball_proposals(*args, half_rgb=hf)
            assert len(full) > 0 and fast.shape == full.shape
            np.testing.assert_allclose(fast, full, atol=1e-3)
        # The caller's half image is the half-size level itself: the same proposals.
        direct = ball_proposals(s.image, b, params.ball_search, rows, "bw", 12)
        np.testing.assert_allclose(fast, direct, atol=1e-3)


# ---------------------------------------------------------------- the pipeline, both cameras


@pytest.fixture(scope="module")
def feet_view():
    """A realistic-world lower-camera view with the ball near the feet (the first seed that
    has one over 25 px), as the robot gets it (YUYV decoded, estimated pose), and the upper
    camera's clean render of the same moment, where the ball is not."""
    from goalie.perception.image_format import yuyv_to_rgb
    from goalie.sim.ground_truth import render_random_view
    from goalie.sim.session import KeeperSession, camera_rig_world

    st = Settings()
    st.add_override('sim.world="realistic"')
    session = KeeperSession(camera_rig_world(st))
    sim = session.sim
    posture = session.agent.initial_posture()
    try:
        for seed in range(40):
            v = render_random_view(sim, posture, np.random.default_rng(seed), lower=True)
            tb = v.truth.ball
            if tb is None or not tb.counted or tb.radius_px < 25 or v.frame is None:
                continue
            ucam = sim.camera_model()
            ut = frame_truth(sim.field, ucam, sim.base_pose, tuple(sim.ball_position()))
            if ut.ball is not None:
                continue
            low = yuyv_to_rgb(v.frame.image)
            return sim.render(), ucam, low, v.frame.camera, ut, v.truth
    finally:
        session.close()
    raise AssertionError("no lower view with the ball near the feet")


def test_the_ball_at_the_feet_is_seen_by_the_lower_camera(feet_view, cnn_vision):
    up, ucam, low, lcam, ut, lt = feet_view
    assert low.shape == (240, 320, 3)
    assert ut.ball is None and lt.ball is not None and lt.ball.radius_px > 25
    assert cnn_vision.reads_lower_camera

    def at_feet(percepts):
        return [
            b
            for b in percepts.balls
            if math.dist((b.position.x, b.position.y), lt.ball.robot_xy) < 0.15
        ]

    assert at_feet(cnn_vision.step(_frame(up, ucam))) == []
    p = cnn_vision.step(_frame(up, ucam, CameraFrame(low, lcam, 1.0, name="lower")))
    assert len(at_feet(p)) == 1
    b = at_feet(p)[0]
    assert math.dist(b.pixel, lt.ball.pixel) < 0.15 * lt.ball.radius_px
    assert abs(b.radius_px - lt.ball.radius_px) < 0.2 * lt.ball.radius_px
    assert math.dist((b.position.x, b.position.y), lt.ball.robot_xy) < 0.05
    # In YUYV, as the NAO's cameras deliver it, both cameras: the same ball.
    py = cnn_vision.step(
        _frame(
            rgb_to_yuyv(up),
            ucam,
            CameraFrame(rgb_to_yuyv(low), lcam, 1.0, encoding="yuyv", name="lower"),
            encoding="yuyv",
        )
    )
    assert len(at_feet(py)) == 1 and math.dist(at_feet(py)[0].pixel, b.pixel) < 2.0


def test_the_lower_camera_has_its_own_threshold(feet_view, params, field):
    # The lower camera's threshold (vision.ball.cnn_min_confidence_lower) is the one its
    # balls must pass: set above any p(ball), the ball at the feet is not reported.
    up, ucam, low, lcam, _ut, lt = feet_view
    assert params.ball.cnn_min_confidence_lower >= params.ball.cnn_min_confidence
    strict = dataclasses.replace(
        params,
        ball_detector="cnn",
        ball=dataclasses.replace(params.ball, cnn_min_confidence_lower=math.nextafter(1.0, 2.0)),
    )
    v = VisionPerception(strict, field)
    p = v.step(_frame(up, ucam, CameraFrame(low, lcam, 1.0, name="lower")))
    assert all(math.dist((b.position.x, b.position.y), lt.ball.robot_xy) > 0.15 for b in p.balls)


def test_bad_lower_frames_are_counted_not_fatal(feet_view, cnn_vision):
    up, ucam, _low, lcam, _ut, _lt = feet_view
    cnn_vision.reset()
    # A lower image of the upper camera's size: counted, the upper camera's percepts kept.
    p = cnn_vision.step(_frame(up, ucam, CameraFrame(up, lcam, 1.0, name="lower")))
    assert p.rejected.get("lower_image_size_mismatch") == 1 and p.landmarks
    p = cnn_vision.step(
        _frame(up, ucam, CameraFrame(np.zeros((240, 319, 2), np.uint8), lcam, 1.0, "yuyv"))
    )
    assert p.rejected.get("lower_image_yuyv_shape") == 1 and p.landmarks
    assert cnn_vision.rejected["lower_image_size_mismatch"] == 1


def test_the_keepers_ball_is_found_with_its_position(renderer, cnn_vision):
    s = renderer.scene(Pose2D(-4.2, 0.0, 0.0), FieldXY(-2.7, 0.3), 0.0, 0.3)
    p = cnn_vision.step(_frame(s.image, s.camera))
    tb = s.truth.ball
    assert len(p.balls) == 1
    b = p.balls[0]
    assert math.dist(b.pixel, tb.pixel) < 0.2 * tb.radius_px
    assert abs(b.radius_px - tb.radius_px) < 0.2 * tb.radius_px
    assert math.dist((b.position.x, b.position.y), tb.robot_xy) < 0.1
    re = expected_radius_px(s.camera, np.array([b.pixel]), renderer.world.field.ball_radius)
    assert abs(re[0] - tb.radius_px) < 0.1 * tb.radius_px


# ---------------------------------------------------------------- scoring


def _cand(u, v, r, c=0.9):
    return BallCandidate((u, v), r, r, c, (math.nan, math.nan))


def test_every_ball_is_scored_once():
    truth = [(90.0, 90.0, 110.0, 110.0), (290.0, 90.0, 310.0, 110.0)]
    sc = FeatureScore()
    # Two detections of the first ball, one of the second, one on nothing.
    score_balls(
        sc, [_cand(100, 100, 10), _cand(101, 100, 10), _cand(300, 100, 10), _cand(5, 5, 4)], truth
    )
    assert (sc.tp, sc.fp, sc.fn) == (2, 2, 0)
    sc = FeatureScore()
    score_balls(sc, [_cand(100, 100, 30)], truth)  # a box three times too big: IoU 0.11
    assert (sc.tp, sc.fp, sc.fn) == (0, 1, 2)


def test_robots_found_by_their_parts():
    sc = FeatureScore()
    boxes = [(10.0, 10.0, 50.0, 100.0, 2.0), (200.0, 10.0, 240.0, 100.0, 3.0), (0, 0, 5, 5, 6.0)]
    spots = FeatureScore()
    score_robots(
        sc,
        boxes,
        ((0.9, 20.0, 50.0, 5.0), (0.8, 400.0, 50.0, 5.0), (0.7, 2.0, 2.0, 3.0)),
        spots,
    )
    assert (sc.tp, sc.fn, sc.fp) == (1, 1, 1)  # the 6 m robot is not scored
    # Its box still holds a robot part: the robot class's precision counts it as right.
    assert (spots.tp, spots.fp) == (2, 1)


def test_lower_views_are_seeded_and_show_the_ball_near_the_feet(renderer):
    from goalie.sim.ground_truth import render_random_view

    sim = renderer.session.sim
    a = render_random_view(sim, renderer.posture, np.random.default_rng(4), lower=True)
    b = render_random_view(sim, renderer.posture, np.random.default_rng(4), lower=True)
    assert np.array_equal(a.image, b.image) and a.image.shape == (240, 320, 3)
    rng = np.random.default_rng(11)
    near = [render_random_view(sim, renderer.posture, rng, lower=True).truth.ball for _ in range(6)]
    seen = [t for t in near if t is not None]
    assert len(seen) >= 3 and all(t.distance_m < 1.5 for t in seen)


def test_robot_boxes_project_cylinders_and_merge_overlaps(renderer):
    from goalie.sim.ground_truth import ROBOT_VISUAL_MARGIN_M, robot_boxes

    s = renderer.scene(Pose2D(-4.0, 0.0, 0.0), FieldXY(-2.0, 0.0), 0.0, 0.2)
    one = robot_boxes(s.camera, s.pose, ((-2.0, 0.0, 0.09, 0.55),))
    assert len(one) == 1
    x0, y0, x1, y1, d = one[0]
    assert x0 < 320 < x1 and y1 > y0 and d == pytest.approx(2.0, abs=0.05)
    # A fallen robot (three low cylinders in a row) is one box; one behind the camera, none.
    fallen = ((-2.0, 0.5, 0.08, 0.12), (-2.15, 0.5, 0.08, 0.12), (-2.3, 0.5, 0.08, 0.12))
    assert len(robot_boxes(s.camera, s.pose, fallen)) == 1
    assert robot_boxes(s.camera, s.pose, ((-5.0, 0.0, 0.09, 0.55),)) == []
    # The arms' and toes' margin widens the box on both sides and raises its top.
    (wx0, wy0, wx1, _wy1, wd) = robot_boxes(
        s.camera, s.pose, ((-2.0, 0.0, 0.09, 0.55),), ROBOT_VISUAL_MARGIN_M
    )[0]
    assert wx0 < x0 - 5 and wx1 > x1 + 5 and wy0 < y0 and wd == pytest.approx(d)
