"""The ball search: proposals over scales (pose-free) and per row (pose-guided), the learned
patch network (ball_cnn), the dataset bench. No real image is needed: synthetic balls and
rendered frames."""

from __future__ import annotations

import json
import math
from pathlib import Path

import cv2
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import array_shapes

from goalie.bench.vision_dataset import evaluate_dataset, iou, split_half
from goalie.perception import ball_cnn
from goalie.perception.ball import (
    detect_balls,
    detect_balls_without_pose,
    expected_radius_px,
    expected_radius_rows,
)
from goalie.perception.ball_cnn import PATCH, BallCnn, ModelError, crop_patch
from goalie.perception.ball_proposals import ball_proposals
from goalie.perception.params import VisionParams


@pytest.fixture(scope="module")
def params(settings):
    return settings.load(VisionParams, "vision")


def CNN() -> BallCnn:
    return ball_cnn.load()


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


@pytest.mark.parametrize("r", [6, 14, 30, 55])
def test_a_ball_on_grass_is_proposed_at_its_centre_and_size(params, r):
    img = _grass()
    _draw_ball(img, 300, 260, r)
    cv2.line(img, (0, 400), (639, 380), (230, 230, 230), 5)  # a field line
    props = ball_proposals(img, None, params.ball_search)
    assert props.shape[1] == 4 and len(props) > 0
    ok = [
        (u, v, rr)
        for _c, u, v, rr in props
        if math.hypot(u - 300, v - 260) < 0.35 * r and 0.7 < rr / r < 1.45
    ]
    assert ok, f"no proposal near the ball of radius {r}"


def test_radii_scale_with_the_image_width(params):
    """A 1280-pixel-wide image with a ball of radius 110 px (55 px in a 640-wide one)."""
    img = _grass(960, 1280)
    _draw_ball(img, 600, 500, 110)
    props = ball_proposals(img, None, params.ball_search)
    assert any(
        math.hypot(u - 600, v - 500) < 0.35 * 110 and 0.7 < r / 110 < 1.45 for _c, u, v, r in props
    )
    dets = detect_balls_without_pose(img, None, params.ball_search, CNN())
    assert dets and math.hypot(dets[0].centre_px[0] - 600, dets[0].centre_px[1] - 500) < 25
    assert abs(dets[0].radius_px - 110) < 0.2 * 110


def test_proposals_respect_the_field_boundary(params):
    img = _grass()
    _draw_ball(img, 300, 100, 15)
    rows = np.full(640, 200.0)

    def near(rws):
        props = ball_proposals(img, rws, params.ball_search)
        return [q for q in props if math.hypot(q[1] - 300, q[2] - 100) < 10]

    assert near(rows) == []
    assert near(None)


def test_plain_grass_gives_no_proposal(params):
    assert len(ball_proposals(_grass(), None, params.ball_search)) == 0


def test_crop_patch():
    img = _grass()
    p = crop_patch(img, 100.0, 100.0, 10.0)
    assert p is not None and p.shape == (PATCH, PATCH, 3) and p.dtype == np.uint8
    # Partly outside: borders replicated; mostly outside: none.
    assert crop_patch(img, 8.0, 8.0, 10.0) is not None
    assert crop_patch(img, -40.0, -40.0, 10.0) is None
    for bad in ((math.nan, 5.0, 5.0), (5.0, 5.0, math.inf), (5.0, 5.0, 0.5)):
        assert crop_patch(img, *bad) is None


def test_network_tells_a_ball_from_grass_and_lines_and_fits_its_circle():
    img = _grass()
    _draw_ball(img, 200, 200, 20)
    cv2.line(img, (0, 400), (639, 400), (230, 230, 230), 6)
    spots = [(200, 200, 20), (450, 150, 20), (320, 400, 20), (212, 192, 13)]
    out = CNN().predict(np.stack([crop_patch(img, *s) for s in spots]))
    assert out.p_ball[0] > 0.5 > max(out.p_ball[1], out.p_ball[2])
    # An off-centre, too small candidate on the ball: moved onto it and scaled up.
    u, v, r = spots[3]
    assert out.p_ball[3] > 0.5
    assert math.hypot(u + out.du[3] * r - 200, v + out.dv[3] * r - 200) < 5
    assert abs(r * math.exp(out.log_scale[3]) - 20) < 5
    assert np.all((out.p_ball >= 0) & (out.p_ball <= 1)) and out.p_robot.shape == (4,)
    assert CNN().predict(np.zeros((0, PATCH, PATCH, 3), np.uint8)).p_ball.shape == (0,)


def test_every_ball_is_found_near_ones_at_full_size(params):
    """Three balls, one of them near (radius 80 px, 160 px wide): all found, boxes that fit."""
    img = _grass()
    balls = [(120, 300, 12), (330, 330, 30), (520, 360, 80)]
    for u, v, r in balls:
        _draw_ball(img, u, v, r)
    dets = detect_balls_without_pose(img, None, params.ball_search, CNN())
    for u, v, r in balls:
        hit = [
            d
            for d in dets
            if iou(
                (
                    d.centre_px[0] - d.radius_px,
                    d.centre_px[1] - d.radius_px,
                    d.centre_px[0] + d.radius_px,
                    d.centre_px[1] + d.radius_px,
                ),
                (u - r, v - r, u + r, v + r),
            )
            >= 0.6
        ]
        assert hit, f"ball at {(u, v)} radius {r} not found: {dets}"
    assert len(dets) == 3


def test_model_card_records_the_training_half_and_checks_run():
    cnn = CNN()
    assert cnn.trained_on and all(split_half(Path(s + ".jpg")) == "A" for s in cnn.trained_on)
    assert cnn.card["input"] == [3, PATCH, PATCH]


def _copy_model(tmp_path, card_edit=None, onnx_bytes=None):
    src = ball_cnn.MODEL_PATH
    dst = tmp_path / "m.onnx"
    dst.write_bytes(src.read_bytes() if onnx_bytes is None else onnx_bytes)
    card = json.loads(src.with_suffix(".json").read_text())
    if onnx_bytes is not None:
        card.pop("sha256")
    if card_edit:
        card_edit(card)
    dst.with_suffix(".json").write_text(json.dumps(card))
    return dst


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda c: c.update(input=[3, 24, 24]), "input"),
        (lambda c: c.update(classes=["background", "ball"]), "classes"),
        (lambda c: c.update(context=1.5), "context"),
        (lambda c: c.update(sha256="0" * 64), "sha256"),
    ],
)
def test_a_model_of_another_shape_is_refused_when_it_loads(tmp_path, edit, message):
    with pytest.raises(ModelError, match=message):
        BallCnn(_copy_model(tmp_path, edit))


def test_missing_corrupt_or_wrong_output_models_are_refused(tmp_path):
    with pytest.raises(ModelError, match="not found"):
        BallCnn(tmp_path / "missing.onnx")
    with pytest.raises(ModelError, match="unreadable"):
        BallCnn(_copy_model(tmp_path, onnx_bytes=b"not an onnx file"))
    # A real network whose output is not the (N, 6) this code reads.
    wrong = Path(__file__).parent / "data" / "wrong_output.onnx"
    with pytest.raises(ModelError, match="output shape"):
        BallCnn(_copy_model(tmp_path, onnx_bytes=wrong.read_bytes()))
    (tmp_path / "m.json").write_text("[1, 2]")
    with pytest.raises(ModelError, match="JSON object"):
        BallCnn(tmp_path / "m.onnx")


def test_pose_guided_search_uses_the_expected_size_per_row(renderer, params):
    """On a rendered view the keeper's path finds the ball, and its proposals all carry the
    radius the camera expects on their row."""
    from goalie.geometry.frames import FieldXY, Pose2D

    s = renderer.scene(Pose2D(-4.0, 0.0, 0.0), FieldXY(-2.5, 0.3), 0.0, 0.3)
    exp = expected_radius_rows(s.camera, 0.05)
    props = ball_proposals(s.image, None, params.ball_search, exp)
    assert len(props) > 0
    for _c, _u, v, r in props:
        assert r == pytest.approx(exp[round(v)])
    dets = detect_balls(s.image, s.camera, 0.05, params.ball, params.ball_search, CNN())
    tb = s.truth.ball
    assert tb is not None and dets
    assert math.dist(dets[0].centre_px, tb.pixel) < 0.3 * tb.radius_px
    assert abs(dets[0].radius_px - tb.radius_px) < 0.25 * tb.radius_px
    re = expected_radius_px(s.camera, np.array([dets[0].centre_px]), 0.05)[0]
    assert dets[0].expected_radius_px == pytest.approx(re)
    # A wrong number of rows gives no proposals.
    assert len(ball_proposals(s.image, None, params.ball_search, exp[:-1])) == 0


def test_rendered_frames(random_scenes, vision, params):
    """The pose-free search on rendered frames (never trained on: the training script renders
    other views): nearly every ball of radius >= 4 px found, hardly a false one."""
    tp = fp = fn = 0
    for s in random_scenes:
        vision.process(s.image, s.camera, 0.0)
        fe = vision.last_debug.field if vision.last_debug else None
        dets = detect_balls_without_pose(
            s.image, fe.rows if fe else None, params.ball_search, CNN()
        )
        tb = s.truth.ball
        gt = (
            []
            if tb is None or tb.radius_px < 4
            else [
                (
                    tb.pixel[0] - tb.radius_px,
                    tb.pixel[1] - tb.radius_px,
                    tb.pixel[0] + tb.radius_px,
                    tb.pixel[1] + tb.radius_px,
                )
            ]
        )
        boxes = [
            (
                c.centre_px[0] - c.radius_px,
                c.centre_px[1] - c.radius_px,
                c.centre_px[0] + c.radius_px,
                c.centre_px[1] + c.radius_px,
            )
            for c in dets
        ]
        hit = any(iou(b, g) >= 0.5 for b in boxes for g in gt)
        tp += hit
        fp += len(dets) - hit
        fn += len(gt) - hit
    assert tp >= 0.85 * (tp + fn)
    assert fp <= 0.1 * (tp + fp)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    shape=array_shapes(min_dims=1, max_dims=4, min_side=0, max_side=40),
    dtype=st.sampled_from([np.uint8, np.float32, np.float64, np.int16]),
    seed=st.integers(0, 2**16),
    nan=st.booleans(),
)
def test_bad_images_never_raise(params, shape, dtype, seed, nan):
    img = np.random.default_rng(seed).uniform(0, 255, shape).astype(dtype)
    if nan and img.size and np.issubdtype(dtype, np.floating):
        img.flat[0] = np.nan
    out = detect_balls_without_pose(img, None, params.ball_search, CNN())
    assert isinstance(out, list)
    assert ball_proposals(img, None, params.ball_search).shape[1] == 4


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**16), h=st.integers(16, 90), w=st.integers(16, 90))
def test_random_small_colour_images_never_raise(params, seed, h, w):
    img = np.random.default_rng(seed).integers(0, 256, (h, w, 3), dtype=np.uint8)
    out = detect_balls_without_pose(img, None, params.ball_search, CNN())
    assert all(math.isfinite(c.confidence) and 0 <= c.confidence <= 1 for c in out)


def test_nan_boundary_rows_and_odd_sizes(params):
    img = _grass(97, 131)
    _draw_ball(img, 60, 50, 12)
    rows = np.full(131, np.nan)
    out = detect_balls_without_pose(img, rows, params.ball_search, CNN())
    assert isinstance(out, list)
    assert detect_balls_without_pose(
        img, np.zeros(5), params.ball_search, CNN()
    ) == detect_balls_without_pose(img, None, params.ball_search, CNN())


def test_split_half_is_by_blocks_of_frames():
    assert split_half(Path("frame0004_imageset_431.jpg")) == "A"
    assert split_half(Path("frame0199_imageset_430.jpg")) == "A"
    assert split_half(Path("frame0200_imageset_430.jpg")) == "B"
    assert split_half(Path("frame1600_imageset_430.jpg")) == "A"
    assert split_half(Path("nodigits.png")) == split_half(Path("nodigits.jpg"))


def test_dataset_bench_reports_unseen_images(tmp_path, settings, random_scenes):
    """A small VOC folder of rendered frames: every ball scored, all of it unseen by the
    network; a corrupt image file is counted, not fatal."""
    n = 0
    for i, s in enumerate(random_scenes[:8]):
        tb = s.truth.ball
        name = f"frame{i:04d}_rendered"
        cv2.imwrite(str(tmp_path / f"{name}.png"), s.image[:, :, ::-1])
        if tb is None or tb.radius_px < 4:
            continue
        n += 1
        x0, y0 = tb.pixel[0] - tb.radius_px, tb.pixel[1] - tb.radius_px
        x1, y1 = tb.pixel[0] + tb.radius_px, tb.pixel[1] + tb.radius_px
        (tmp_path / f"{name}.xml").write_text(
            "<annotation><object><name>ball</name><bndbox>"
            f"<xmin>{x0}</xmin><ymin>{y0}</ymin><xmax>{x1}</xmax><ymax>{y1}</ymax>"
            "</bndbox></object></annotation>"
        )
    (tmp_path / "broken.xml").write_text("<annotation><object>")
    cv2.imwrite(str(tmp_path / "broken.png"), random_scenes[0].image[:, :, ::-1])
    good = (tmp_path / "frame0000_rendered.png").read_bytes()
    (tmp_path / "truncated.png").write_bytes(good[: len(good) // 3])
    (tmp_path / "garbage.jpg").write_bytes(b"\xff\xd8 not a jpeg")
    r = evaluate_dataset(settings, tmp_path, "voc")
    assert r["images"] == 10  # the image with a broken XML is skipped
    assert r["unreadable_images"] >= 1
    b = r["ball"]
    assert b["tp"] + b["fn"] == n
    assert r["ball_unseen"]["tp"] == b["tp"]
    assert b["tp"] >= 0.6 * n and b["precision"] >= 0.9
    assert r["ball_best_per_image"]["tp"] <= b["tp"]
    assert r["robots"] is None
