"""Goal posts on synthetic images drawn through a camera model: a post is found where it
stands, a robot's leg, a wall's edge and a window are not posts."""

from __future__ import annotations

import dataclasses
import itertools
import math
import warnings

import cv2
import numpy as np
import pytest
from numpy.typing import NDArray

from goalie.config import Settings
from goalie.geometry.camera import CameraModel
from goalie.geometry.transforms import Transform3
from goalie.perception.cvtypes import U8
from goalie.perception.field_boundary import extract_field
from goalie.perception.params import VisionParams
from goalie.perception.posts import _box_means, detect_posts, seen_median
from tests.cameras import camera_looking_at

W, H = 640, 480
R = 0.05  # post radius, m
CROSSBAR_Z = 0.75
GOAL_WIDTH = 1.6


def _box_means_numpy(
    image: U8,
    x0: NDArray[np.float64],
    x1: NDArray[np.float64],
    y0: NDArray[np.float64],
    y1: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """`_box_means` in numpy: the reference its compiled sums are checked against."""
    h, w = image.shape[:2]
    a = np.clip(np.floor(x0), 0, w).astype(np.int64)
    b = np.clip(np.ceil(x1), 0, w).astype(np.int64)
    c = np.clip(np.floor(y0), 0, h).astype(np.int64)
    d = np.clip(np.ceil(y1), 0, h).astype(np.int64)
    area = (b - a) * (d - c)
    if area.size == 0 or not (area > 0).any():
        return np.zeros((*area.shape, 3)), area > 0
    ca, cc = int(a.min()), int(c.min())
    ii = np.asarray(cv2.integral(image[cc : int(d.max()), ca : int(b.max())]), np.float64)
    a, b, c, d = a - ca, b - ca, c - cc, d - cc
    s = ii[d, b] - ii[c, b] - ii[d, a] + ii[c, a]
    return s / np.maximum(area, 1)[..., None], area > 0


@pytest.fixture(scope="module")
def params(settings: Settings) -> VisionParams:
    return settings.load(VisionParams, "vision")


def _hsv(h: int, s: int, v: int) -> tuple[int, int, int]:
    px = cv2.cvtColor(np.array([[[h, s, v]]], np.uint8), cv2.COLOR_HSV2RGB)[0, 0]
    return int(px[0]), int(px[1]), int(px[2])


def _bar(
    img: np.ndarray,
    cam: CameraModel,
    xy: tuple[float, float],
    radius: float,
    z0: float,
    z1: float,
    colour: tuple[int, int, int],
) -> None:
    """Draw an upright cylinder's silhouette (shaded across: a lit side and a dark side)."""
    c = np.array(xy)
    d = c - cam.position[:2]
    side = np.array([-d[1], d[0]]) / np.linalg.norm(d) * radius
    zs = np.linspace(z0, z1, 60)
    for za, zb in itertools.pairwise(zs):
        pts = np.array([[*(c - side), za], [*(c + side), za], [*(c + side), zb], [*(c - side), zb]])
        uv, ok = cam.project(pts)
        if not ok.all():
            continue
        poly = np.round(uv).astype(np.int32)
        cv2.fillConvexPoly(img, poly, colour)
    # Shading: the left third of the bar darker.
    uv, _ = cam.project(np.array([[*(c - side), z0], [*c, z1]]))
    x0, x1 = int(uv[:, 0].min()), int(uv[:, 0].max())
    y0, y1 = int(uv[:, 1].min()), int(uv[:, 1].max())
    xm = x0 + max(1, (x1 - x0) // 3)
    img[max(y0, 0) : y1, max(x0, 0) : xm] = (img[max(y0, 0) : y1, max(x0, 0) : xm] * 0.85).astype(
        np.uint8
    )


def _scene(cam: CameraModel) -> np.ndarray:
    """Carpet up to 5.5 m ahead, a grey wall beyond, a little noise."""
    img = np.empty((H, W, 3), np.uint8)
    img[:] = (110, 104, 98)
    vv, uu = np.mgrid[0:H, 0:W]
    g, ok = cam.pixel_to_ground(np.column_stack([uu.ravel(), vv.ravel()]).astype(float))
    carpet = ok & (g[:, 0] < 5.5) & (np.abs(g[:, 1]) < 4.0)
    img.reshape(-1, 3)[carpet] = _hsv(60, 170, 150)
    return img


def _noisy(img: np.ndarray) -> np.ndarray:
    rng = np.random.default_rng(1)
    return np.clip(img + rng.normal(0.0, 2.5, img.shape), 0, 255).astype(np.uint8)


def _posts(img: np.ndarray, cam: CameraModel, p: VisionParams) -> list[tuple[float, float]]:
    fe = extract_field(img, p.field, camera=cam)
    assert fe is not None
    return [q.position for q in detect_posts(img, fe, cam, R, CROSSBAR_Z, GOAL_WIDTH, p.posts)]


def test_a_post_is_found_where_it_stands(params: VisionParams) -> None:
    cam = camera_looking_at((3.0, 0.0))
    img = _scene(cam)
    _bar(img, cam, (4.0, 0.4), R, 0.0, 0.8, (205, 205, 200))
    found = _posts(_noisy(img), cam, params)
    assert len(found) == 1
    assert math.dist(found[0], (4.0, 0.4)) < 0.15


def test_a_robot_leg_and_a_wall_edge_are_not_posts(params: VisionParams) -> None:
    cam = camera_looking_at((3.0, 0.0))
    img = _scene(cam)
    # A robot 2.5 m ahead: grey legs 0.07 m wide up to 0.3 m, its red jersey and grey torso
    # above them.
    for y in (-0.55, -0.65):
        _bar(img, cam, (2.5, y), 0.035, 0.0, 0.3, (128, 128, 132))
    _bar(img, cam, (2.5, -0.6), 0.1, 0.3, 0.45, (190, 30, 30))
    _bar(img, cam, (2.5, -0.6), 0.1, 0.45, 0.57, (128, 128, 132))
    # A bright window standing out of the wall beyond the carpet.
    img[40:120, 420:470] = (230, 235, 250)
    assert _posts(_noisy(img), cam, params) == []
    # The post among them is still found.
    _bar(img, cam, (4.0, 0.4), R, 0.0, 0.8, (205, 205, 200))
    found = _posts(_noisy(img), cam, params)
    assert len(found) == 1 and math.dist(found[0], (4.0, 0.4)) < 0.15


def test_under_a_warm_light_a_post_is_found_and_a_robot_leg_is_not(params: VisionParams) -> None:
    # A warm hall light tints the white post and the wall behind it orange alike (saturation
    # about 130-150, hue about 15: a jersey's colour by the absolute test, which missed a post
    # in the realistic world's warm light); the robot's red jersey is still far more saturated
    # than its tinted grey leg.
    cam = camera_looking_at((3.0, 0.0))
    img = _scene(cam)
    wall = np.all(img == (110, 104, 98), axis=-1)
    img[wall] = (150, 105, 60)
    _bar(img, cam, (4.0, 0.4), R, 0.0, 0.8, (215, 165, 105))
    found = _posts(_noisy(img), cam, params)
    assert len(found) == 1 and math.dist(found[0], (4.0, 0.4)) < 0.15
    leg = _scene(cam)
    leg[wall] = (150, 105, 60)
    for y in (-0.55, -0.65):
        _bar(leg, cam, (2.5, y), 0.035, 0.0, 0.3, (135, 105, 70))
    _bar(leg, cam, (2.5, -0.6), 0.1, 0.3, 0.45, (190, 30, 30))
    _bar(leg, cam, (2.5, -0.6), 0.1, 0.45, 0.57, (135, 105, 70))
    assert _posts(_noisy(leg), cam, params) == []
    # By the absolute test alone (no margin over the bar) the post is taken for a robot.
    absolute = dataclasses.replace(
        params, posts=dataclasses.replace(params.posts, jersey_saturation_over_bar=0.0)
    )
    assert _posts(_noisy(img), cam, absolute) == []


def test_two_posts_a_goal_apart_get_their_sides(params: VisionParams) -> None:
    cam = camera_looking_at((3.5, 0.0))
    img = _scene(cam)
    for y in (GOAL_WIDTH / 2, -GOAL_WIDTH / 2):
        _bar(img, cam, (4.5, y), R, 0.0, 0.8, (205, 205, 200))
    fe = extract_field(_noisy(img), params.field, camera=cam)
    assert fe is not None
    posts = detect_posts(_noisy(img), fe, cam, R, CROSSBAR_Z, GOAL_WIDTH, params.posts)
    assert len(posts) == 2
    by_side = {q.side: q.position for q in posts}
    # Seen from the field, the post on the image's left is at +y (the robot's left).
    assert by_side["left"][1] > 0 > by_side["right"][1]


def test_no_carpet_noise_and_a_nan_pose_give_no_posts(params: VisionParams) -> None:
    cam = camera_looking_at((3.0, 0.0))
    rng = np.random.default_rng(3)
    noise = rng.integers(0, 256, (H, W, 3), dtype=np.uint8)
    fe = extract_field(noise, params.field, camera=cam)
    if fe is not None:
        assert detect_posts(noise, fe, cam, R, CROSSBAR_Z, GOAL_WIDTH, params.posts) == []
    img = _scene(cam)
    _bar(img, cam, (4.0, 0.4), R, 0.0, 0.8, (205, 205, 200))
    fe = extract_field(img, params.field, camera=cam)
    assert fe is not None
    bad = CameraModel(cam.intrinsics, Transform3(np.full((3, 3), np.nan), np.zeros(3)))
    assert detect_posts(img, fe, bad, R, CROSSBAR_Z, GOAL_WIDTH, params.posts) == []
    assert extract_field(img, params.field, camera=bad) is not None  # no horizon: no limit


def test_box_means_are_the_boxes_exact_means() -> None:
    """The window integral's box means equal each box's own mean (clipped to the image), an
    empty box gives no mean."""
    from goalie.perception.posts import _box_means

    rng = np.random.default_rng(2)
    img = rng.integers(0, 256, (60, 80, 3)).astype(np.uint8)
    x0, y0 = rng.uniform(-10, 90, 40), rng.uniform(-10, 70, 40)
    x1, y1 = x0 + rng.uniform(0, 20, 40), y0 + rng.uniform(0, 20, 40)
    x1[:5] = x0[:5]  # empty
    means, nonempty = _box_means(img, x0, x1, y0, y1)
    for k in range(40):
        a, b = (int(np.clip(f(x), 0, 80)) for f, x in ((np.floor, x0[k]), (np.ceil, x1[k])))
        c, d = (int(np.clip(f(y), 0, 60)) for f, y in ((np.floor, y0[k]), (np.ceil, y1[k])))
        assert nonempty[k] == ((b - a) * (d - c) > 0)
        if nonempty[k]:
            want = img[c:d, a:b].reshape(-1, 3).astype(np.float64).mean(axis=0)
            assert np.allclose(means[k], want, rtol=0, atol=1e-9)


def test_seen_median_equals_numpys_nanmedian() -> None:
    """Odd, even and no seen entries, repeated values: `np.nanmedian` to the bit."""
    rng = np.random.default_rng(3)
    n_empty = 0
    for t in range(300):
        n = int(rng.integers(1, 30))
        values = rng.uniform(0.0, 255.0, (n, 9, 3))
        if t % 2:
            values = np.round(values / 8.0) * 8.0  # ties
        seen = rng.random((n, 9)) < rng.uniform(0.0, 1.0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            want = np.nanmedian(np.where(seen[..., None], values, np.nan), axis=1)
        got = seen_median(values, seen)
        assert np.array_equal(got, want, equal_nan=True)
        n_empty += int((~seen.any(axis=1)).sum())
    assert n_empty > 0


def test_compiled_box_means_equal_the_numpy_box_means() -> None:
    """Boxes inside, across the edge of and outside the image, some empty: the same means to
    the bit and the same empty boxes."""
    rng = np.random.default_rng(8)
    image = rng.integers(0, 256, (120, 160, 3), dtype=np.uint8)
    n_empty = 0
    for _ in range(100):
        shape = (int(rng.integers(1, 6)), 9, 25)
        x0 = rng.uniform(-20.0, 170.0, shape)
        y0 = rng.uniform(-20.0, 130.0, shape)
        x1 = x0 + rng.uniform(-1.0, 12.0, shape)
        y1 = y0 + rng.uniform(-1.0, 12.0, shape)
        for rows in ((y0, y1), (y0[..., :1], y1[..., :1])):  # rows per box or per height
            got, ok = _box_means(image, x0, x1, *rows)
            want, ok_want = _box_means_numpy(image, x0, x1, *rows)
            assert np.array_equal(ok, ok_want)
            assert np.array_equal(got, want)
            n_empty += int((~ok).sum())
    assert n_empty > 0


def test_compiled_post_edges_equal_the_numpy_test() -> None:
    """Profiles of bars of several widths and contrasts on ground, noisy, some flat and some
    unseen: the same edges and the same verdicts, passes and failures both."""
    from goalie.perception.posts import PROFILE_STEPS, _post_edges, _post_edges_numpy

    rng = np.random.default_rng(1)
    steps = np.linspace(-3.0, 3.0, PROFILE_STEPS)
    mid = steps[1:-1]
    n_pass = n_fail = 0
    for _ in range(60):
        n = int(rng.integers(1, 30))
        ground = rng.uniform(0.0, 255.0, (n, 9, 1, 3))
        bar = ground + rng.normal(0.0, 80.0, (n, 9, 1, 3))
        half_width = rng.uniform(0.3, 2.0, (n, 9, 1))
        inside = (np.abs(steps)[None, None, :] <= half_width)[..., None]
        prof = np.where(inside, bar, ground) + rng.normal(
            0.0, rng.uniform(0.0, 20.0), (n, 9, PROFILE_STEPS, 3)
        )
        prof = np.round(prof * 4.0) / 4.0  # ties between steps
        seen = rng.random((n, 9)) < 0.9
        got = _post_edges(prof, seen, mid, 30.0)
        want = _post_edges_numpy(prof, seen, mid, 30.0)
        for g, w in zip(got, want, strict=True):
            assert np.array_equal(g, w)
        n_pass += int(got[0].sum())
        n_fail += int((~got[0] & seen).sum())
    assert n_pass > 50 and n_fail > 50
