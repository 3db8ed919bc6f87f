"""The pose-free ball search (labelled real images): proposals over scales, the patch verifier,
the dataset bench's held-out reporting. No real image is needed: synthetic patches and
rendered frames."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import array_shapes

from goalie.bench.vision_dataset import evaluate_dataset, iou, split_half
from goalie.perception.ball import detect_balls_without_pose
from goalie.perception.ball_proposals import ball_proposals, suppress, suppress_numpy
from goalie.perception.ball_verifier import (
    N_FEATURES,
    PATCH,
    BallVerifier,
    crop_patch,
    features,
    hog,
)
from goalie.perception.params import VisionParams


@pytest.fixture(scope="module")
def params(settings):
    return settings.load(VisionParams, "vision")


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
    dets = detect_balls_without_pose(img, None, params.ball_search, BallVerifier.load())
    assert dets and math.hypot(dets[0].centre_px[0] - 600, dets[0].centre_px[1] - 500) < 25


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


def test_crop_patch_and_features():
    img = _grass()
    p = crop_patch(img, 100.0, 100.0, 10.0)
    assert p is not None and p.shape == (PATCH, PATCH, 3) and p.dtype == np.uint8
    # Partly outside: borders replicated; mostly outside: none.
    assert crop_patch(img, 8.0, 8.0, 10.0) is not None
    assert crop_patch(img, -20.0, -20.0, 10.0) is None
    for bad in ((math.nan, 5.0, 5.0), (5.0, 5.0, math.inf), (5.0, 5.0, 0.5)):
        assert crop_patch(img, *bad) is None
    f = features(img, 100.0, 100.0, 10.0)
    assert f is not None and f.shape == (N_FEATURES,) and np.all(np.isfinite(f))


def test_hog_sees_orientation():
    vertical = np.zeros((PATCH, PATCH))
    vertical[:, PATCH // 2 :] = 200.0
    horizontal = vertical.T.copy()
    hv, hh = hog(vertical), hog(horizontal)
    assert hv.shape == hh.shape and np.all(hv >= 0) and np.all(hv <= 0.2 + 1e-12)
    # An edge of the other orientation fills other bins.
    assert float(np.abs(hv - hh).sum()) > 1.0
    assert float(np.abs(hog(np.zeros((PATCH, PATCH)))).sum()) == 0.0


def test_verifier_prefers_a_ball_to_grass_and_lines():
    ver = BallVerifier.load()
    img = _grass()
    _draw_ball(img, 200, 200, 20)
    cv2.line(img, (0, 400), (639, 400), (230, 230, 230), 6)
    x = np.array(
        [features(img, 200, 200, 20), features(img, 450, 150, 20), features(img, 320, 400, 20)]
    )
    s = ver.scores(x)
    assert s[0] > 0.5 > max(s[1], s[2])


def test_verifier_bad_rows_and_foreign_weights():
    ver = BallVerifier.load()
    assert ver.scores(np.zeros((0, N_FEATURES))).shape == (0,)
    assert np.all(ver.scores(np.zeros((3, 5))) == 0.0)
    x = np.full((2, N_FEATURES), np.nan)
    assert np.all(np.isfinite(ver.scores(x)))
    foreign = BallVerifier({"mean": np.zeros(7), "std": np.ones(7)})
    assert foreign.weights is None  # another feature layout falls back to the rule
    assert foreign.scores(np.zeros((1, N_FEATURES))).shape == (1,)


def test_unreadable_weights_fall_back_to_the_rule(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip file")
    assert BallVerifier.load(bad).weights is None
    partial = tmp_path / "partial.npz"
    np.savez(partial, mean=np.zeros(N_FEATURES))
    assert BallVerifier.load(partial).weights is None
    assert BallVerifier.load(tmp_path / "missing.npz").weights is None


def test_committed_weights_record_their_training_images():
    ver = BallVerifier.load()
    assert ver.weights is not None
    assert all(split_half(Path(s + ".jpg")) == "A" for s in ver.trained_on)


def test_rendered_frames(random_scenes, vision, params):
    """The pose-free search on rendered frames (never trained on: the training script renders
    other views): most balls of radius >= 4 px found, hardly a false one."""
    ver = BallVerifier.load()
    tp = fp = fn = 0
    for s in random_scenes:
        vision.process(s.image, s.camera, 0.0)
        fe = vision.last_debug.field if vision.last_debug else None
        dets = detect_balls_without_pose(s.image, fe.rows if fe else None, params.ball_search, ver)[
            :1
        ]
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
        hit = any(
            iou(
                (
                    c.centre_px[0] - c.radius_px,
                    c.centre_px[1] - c.radius_px,
                    c.centre_px[0] + c.radius_px,
                    c.centre_px[1] + c.radius_px,
                ),
                g,
            )
            >= 0.5
            for c in dets
            for g in gt
        )
        tp += hit
        fp += len(dets) - hit
        fn += len(gt) - hit
    assert tp >= 0.6 * (tp + fn)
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
    out = detect_balls_without_pose(img, None, params.ball_search, BallVerifier.load())
    assert isinstance(out, list)
    assert ball_proposals(img, None, params.ball_search).shape[1] == 4


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**16), h=st.integers(16, 90), w=st.integers(16, 90))
def test_random_small_colour_images_never_raise(params, seed, h, w):
    img = np.random.default_rng(seed).integers(0, 256, (h, w, 3), dtype=np.uint8)
    out = detect_balls_without_pose(img, None, params.ball_search, BallVerifier.load())
    assert all(math.isfinite(c.confidence) and 0 <= c.confidence <= 1 for c in out)


def test_nan_boundary_rows_and_odd_sizes(params):
    img = _grass(97, 131)
    _draw_ball(img, 60, 50, 12)
    rows = np.full(131, np.nan)
    out = detect_balls_without_pose(img, rows, params.ball_search, BallVerifier.load())
    assert isinstance(out, list)
    assert detect_balls_without_pose(
        img, np.zeros(5), params.ball_search, BallVerifier.load()
    ) == detect_balls_without_pose(img, None, params.ball_search, BallVerifier.load())


def test_split_half_is_by_blocks_of_frames():
    assert split_half(Path("frame0004_imageset_431.jpg")) == "A"
    assert split_half(Path("frame0199_imageset_430.jpg")) == "A"
    assert split_half(Path("frame0200_imageset_430.jpg")) == "B"
    assert split_half(Path("frame1600_imageset_430.jpg")) == "A"
    assert split_half(Path("nodigits.png")) == split_half(Path("nodigits.jpg"))


def test_dataset_bench_reports_unseen_images(tmp_path, settings, random_scenes):
    """A small VOC folder of rendered frames: scored, and all of it unseen by the verifier."""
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
    r = evaluate_dataset(settings, tmp_path, "voc")
    assert r["images"] == 8  # the image with a broken XML is skipped
    assert r["unseen_images"] == 8
    b = r["ball"]
    assert b["tp"] + b["fn"] == n
    assert r["ball_unseen"] == b
    assert b["tp"] >= 1


def test_dataset_bench_scores_labelled_images_apart(tmp_path, settings, random_scenes):
    """A VOC image without an XML counts as having no ball in `ball`; `ball_labelled_images`
    scores only the images with a label file: the same frame twice, once labelled and once
    not, gives a false ball in `ball` and none there (on the first near ball the detector
    finds)."""
    near = [s for s in random_scenes if s.truth.ball is not None and s.truth.ball.radius_px >= 8]
    for k, s in enumerate(near[:6]):
        d = tmp_path / str(k)
        d.mkdir()
        tb = s.truth.ball
        for name in ("frame0001_labelled", "frame0002_unlabelled"):
            cv2.imwrite(str(d / f"{name}.png"), s.image[:, :, ::-1])
        x0, y0 = tb.pixel[0] - tb.radius_px, tb.pixel[1] - tb.radius_px
        x1, y1 = tb.pixel[0] + tb.radius_px, tb.pixel[1] + tb.radius_px
        (d / "frame0001_labelled.xml").write_text(
            "<annotation><object><name>ball</name><bndbox>"
            f"<xmin>{x0}</xmin><ymin>{y0}</ymin><xmax>{x1}</xmax><ymax>{y1}</ymax>"
            "</bndbox></object></annotation>"
        )
        r = evaluate_dataset(settings, d, "voc")
        assert r["images"] == 2 and r["unlabelled_images"] == 1
        b, bl = r["ball"], r["ball_labelled_images"]
        assert bl["tp"] == b["tp"] and bl["fn"] == b["fn"]
        if b["tp"] == 1:
            # The same detections in the unlabelled copy: all false there.
            assert b["fp"] == 2 * bl["fp"] + 1
            return
    pytest.fail("the detector found none of the near balls")


def test_compiled_suppression_equals_the_numpy_suppression():
    """Clustered and spread peaks, few and many kept: the same peaks kept in the same order."""
    rng = np.random.default_rng(4)
    sizes = set()
    for _ in range(200):
        m = int(rng.integers(0, 60))
        centres = rng.uniform(0.0, 200.0, (int(rng.integers(1, 6)), 2))
        pts = centres[rng.integers(0, len(centres), m)] + rng.normal(0.0, 8.0, (m, 2))
        radius, n_keep = float(rng.uniform(1.0, 20.0)), int(rng.integers(1, 15))
        got = suppress(pts[:, 0], pts[:, 1], radius, n_keep)
        want = suppress_numpy(pts[:, 0], pts[:, 1], radius, n_keep)
        assert got.tolist() == want.tolist()
        sizes.add(len(got))
    assert 0 in sizes and max(sizes) >= 10
