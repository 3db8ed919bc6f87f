"""The field boundary on synthetic images: lines fitted over what stands in front of the
carpet's edge, and only this image's carpet taken for grass."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from goalie.config import Settings
from goalie.perception.field_boundary import (
    ABOVE_WEIGHT,
    _score,
    boundary_rows,
    column_tops,
    column_tops_numpy,
    extract_field,
    fit_boundary,
    median_of_counts,
    running_median,
    running_median_numpy,
)
from goalie.perception.kernels import line_scores
from goalie.perception.params import VisionParams

W, H = 640, 480


@pytest.fixture(scope="module")
def params(settings: Settings) -> VisionParams:
    return settings.load(VisionParams, "vision")


def _hsv_colour(h: int, s: int, v: int) -> tuple[int, int, int]:
    px = cv2.cvtColor(np.array([[[h, s, v]]], np.uint8), cv2.COLOR_HSV2RGB)[0, 0]
    return int(px[0]), int(px[1]), int(px[2])


def _scene(edge: np.ndarray, background: tuple[int, int, int]) -> np.ndarray:
    """Carpet below `edge` (row per column), `background` above, a little noise."""
    rng = np.random.default_rng(0)
    img = np.empty((H, W, 3), np.uint8)
    img[:] = background
    carpet = _hsv_colour(60, 170, 150)
    rows = np.arange(H)[:, None]
    img[rows >= edge[None, :]] = carpet
    noise = rng.normal(0.0, 3.0, img.shape)
    return np.clip(img + noise, 0, 255).astype(np.uint8)


def test_fit_goes_over_occluders_and_ignores_green_beyond() -> None:
    cols = np.arange(160)
    true = np.maximum(40 - 0.3 * cols, 0.4 * cols - 30)  # a carpet corner: two edges
    tops = np.round(true).astype(np.int64)
    tops[50:70] = 90  # a robot in front of the edge
    tops[:8] = 100  # another at the image's side
    tops[120:125] = 3  # green beyond the carpet
    lines = fit_boundary(tops, 120, 1.5, 6)
    assert len(lines) == 2
    assert np.abs(boundary_rows(lines, 160) - true).max() < 1.0
    # A straight edge is one line; no green at all is no boundary; green to the top is row 0.
    assert len(fit_boundary(np.full(160, 30), 120, 1.5, 6)) == 1
    assert fit_boundary(np.full(160, 120), 120, 1.5, 6) == []
    assert np.allclose(boundary_rows(fit_boundary(np.zeros(160, np.int64), 120, 1.5, 6), 160), 0)


@pytest.mark.parametrize("with_other", [False, True])
def test_compiled_line_scores_equal_the_numpy_score(with_other: bool) -> None:
    """The compiled pair scoring gives `_score`'s figures, ties on the tolerance included."""
    rng = np.random.default_rng(3)
    cols = np.arange(160, dtype=np.float64)
    for _ in range(20):
        tops = rng.integers(0, 121, 160).astype(np.float64)
        tops[rng.random(160) < 0.1] = 0.0
        has = tops < 120
        censored = has & (tops <= 0)
        seen = has & ~censored
        m = rng.normal(0.0, 0.5, 200)
        b = rng.uniform(-20.0, 130.0, 200)
        m[:60], b[:60] = np.round(m[:60] * 4) / 4, np.round(b[:60] * 2) / 2  # exact ties
        other = 0.3 * cols + rng.uniform(0.0, 60.0) if with_other else None
        pred = m[:, None] * cols[None, :] + b[:, None]
        if other is not None:
            pred = np.maximum(pred, other[None, :])
        want = _score(pred, tops[None, :], seen[None, :], censored[None, :], 1.5)
        got = np.full(200, np.nan)
        line_scores(
            m,
            b,
            tops,
            seen,
            censored,
            1.5,
            ABOVE_WEIGHT,
            tops if other is None else other,
            other is not None,
            got,
        )
        assert np.array_equal(got, want)


def test_green_to_the_top_with_a_ball_in_front_is_the_image_top() -> None:
    tops = np.zeros(160, np.int64)
    tops[70:80] = 60  # the ball: the scan stops at its bottom
    rows = boundary_rows(fit_boundary(tops, 120, 1.5, 6), 160)
    assert np.abs(rows).max() < 1.0


def test_robot_in_front_of_the_edge(params: VisionParams) -> None:
    cols = np.arange(W, dtype=float)
    edge = np.round(150 + 0.1 * cols).astype(int)
    img = _scene(edge, (150, 150, 148))
    # A grey robot standing in front of the edge, its feet on the carpet at row 260, and one
    # at the image's left side.
    img[90:260, 300:360] = (128, 128, 132)
    img[100:300, 0:40] = (110, 112, 118)
    fe = extract_field(img, params.field)
    assert fe is not None
    assert np.median(np.abs(fe.rows - (150 + 0.1 * cols))) <= 3.0
    assert np.abs(fe.rows - (150 + 0.1 * cols)).max() <= 6.0
    # The field mask is the region below the boundary (the robot's body included).
    s = fe.scale
    assert fe.mask_small[250 // s, 330 // s] == 255
    assert fe.mask_small[100 // s, 330 // s] == 0


def test_greenish_background_is_not_grass(params: VisionParams) -> None:
    """A dull greenish floor beyond the carpet (what real frames show: a hall floor under warm
    light, a wall) passes the broad green thresholds but is not this image's carpet."""
    edge = np.full(W, 200)
    dull = _hsv_colour(45, 75, 140)
    p = params.field
    assert p.hue_min <= 45 <= p.hue_max and p.saturation_min <= 75  # "green" by the thresholds
    img = _scene(edge, dull)
    img[:60] = (200, 200, 205)  # a wall above the floor
    fe = extract_field(img, p)
    assert fe is not None
    assert np.median(np.abs(fe.rows - 200.0)) <= 3.0
    assert np.abs(fe.rows - 200.0).max() <= 6.0


def test_green_above_the_horizon_is_not_carpet(params: VisionParams) -> None:
    """With the camera pose, green above its horizon (a green wall) does not lift the
    boundary."""
    from goalie.geometry.camera import CameraIntrinsics, CameraModel
    from goalie.geometry.transforms import Transform3

    k = CameraIntrinsics(width=W, height=H, fx=550.0, fy=550.0, cx=319.5, cy=239.5)
    # Looking level along x from 0.5 m: the horizon is the centre row.
    rot = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    cam = CameraModel(k, Transform3(rot, np.array([0.0, 0.0, 0.5])))
    assert cam.horizon_row(320.0) == pytest.approx(239.5)
    img = _scene(np.full(W, 0), (0, 0, 0))  # carpet colour everywhere
    fe = extract_field(img, params.field, camera=cam)
    assert fe is not None
    assert np.all(np.abs(fe.rows - 240.0) <= 4.0)
    free = extract_field(img, params.field)
    assert free is not None and np.all(free.rows <= 1.0)


def _foot_scene(edge_row: int) -> np.ndarray:
    """A lower camera's view of real grass (dark, hue 66) up to `edge_row`, a grey wall above,
    and the robot's own white foot under the camera's cyan cast (hue 90: "green" by the broad
    thresholds, brighter than the grass) filling most of the image's bottom."""
    img = _scene(np.full(W, edge_row), (150, 150, 148))
    rng = np.random.default_rng(1)
    grass = _hsv_colour(66, 148, 70)
    foot = _hsv_colour(90, 110, 165)
    img[edge_row:] = grass
    cv2.ellipse(img, (470, H), (330, 300), 0, 180, 360, foot, -1)
    noise = rng.normal(0.0, 3.0, img.shape)
    return np.clip(img + noise, 0, 255).astype(np.uint8)


def test_own_foot_filling_the_bottom_is_not_the_carpet(params: VisionParams) -> None:
    """The carpet's colour sample is mostly the foot here; its hue and brightness set it apart
    and the darker surface is the carpet: the boundary stays at the carpet's edge, over the
    foot, and a ball beyond where a line along the foot's outline would run is found."""
    from goalie.perception.ball import detect_balls_without_pose
    from goalie.perception.ball_verifier import BallVerifier
    from goalie.perception.field_boundary import carpet_mask, green_mask

    p = params.field
    img = _foot_scene(60)
    s = p.downsample
    small = cv2.resize(img, (W // s, H // s), interpolation=cv2.INTER_AREA)
    hsv = cv2.cvtColor(small, cv2.COLOR_RGB2HSV)
    green = green_mask(hsv, p)
    assert green[(H - 10) // s, 470 // s] == 255  # the foot passes the broad thresholds
    carpet = carpet_mask(hsv, green, p)
    assert carpet[(H - 10) // s, 470 // s] == 0
    assert carpet[200 // s, 40 // s] == 255
    fe = extract_field(img, p)
    assert fe is not None
    assert np.median(np.abs(fe.rows - 60.0)) <= 3.0
    assert np.abs(fe.rows - 60.0).max() <= 8.0
    # A ball on the grass left of the foot, above any line along the foot's outline.
    u, v, r = 110, 150, 35
    cv2.circle(img, (u, v), r, (235, 235, 235), -1, cv2.LINE_AA)
    for a in range(5):
        t = a * 2 * np.pi / 5
        c = (round(u + 0.55 * r * np.cos(t)), round(v + 0.55 * r * np.sin(t)))
        cv2.circle(img, c, r // 4, (25, 25, 25), -1, cv2.LINE_AA)
    cv2.circle(img, (u, v), r // 4, (25, 25, 25), -1, cv2.LINE_AA)
    fe = extract_field(img, p)
    assert fe is not None and fe.rows[u] < v - r
    dets = detect_balls_without_pose(img, fe.rows, params.ball_search, BallVerifier.load())
    assert any(np.hypot(d.centre_px[0] - u, d.centre_px[1] - v) < 0.35 * r for d in dets)


def test_median_of_counts_equals_numpys_median() -> None:
    """Pixel values and their half-integer distances to a median, odd and even counts, one
    value: `np.median` to the bit."""
    rng = np.random.default_rng(2)
    for _ in range(300):
        n = int(rng.integers(1, 400))
        hue = rng.integers(0, int(rng.integers(1, 256)), n).astype(np.float64)
        assert median_of_counts(hue) == float(np.median(hue))
        d = np.abs(hue - float(np.median(hue)) - 0.5 * int(rng.integers(0, 2)))
        assert median_of_counts(d, 2.0) == float(np.median(d))


def test_compiled_running_median_equals_the_numpy_median() -> None:
    """Column tops with steps, spikes and the image height, several window lengths."""
    rng = np.random.default_rng(6)
    for _ in range(100):
        n = int(rng.integers(1, 200))
        tops = np.clip(rng.integers(-5, 130, n), 0, 120).astype(np.int64)
        k = int(rng.choice([1, 3, 5, 9, 11]))
        assert np.array_equal(running_median(tops, k), running_median_numpy(tops, k))


def test_refit_is_the_least_squares_line() -> None:
    """The closed-form refit gives np.polyfit's line to rounding."""
    from goalie.perception.field_boundary import _refit

    rng = np.random.default_rng(9)
    for _ in range(100):
        cols = np.arange(160, dtype=np.float64)
        tops = 0.3 * cols + 20.0 + rng.normal(0.0, 3.0, 160)
        sel = rng.random(160) < 0.5
        m, b = _refit((0.0, 0.0), cols, tops, sel)
        want = np.polyfit(cols[sel], tops[sel], 1)
        assert abs(m - want[0]) < 1e-12 and abs(b - want[1]) < 1e-9


def test_compiled_column_tops_equal_the_numpy_scan() -> None:
    """Random carpet masks with gaps, bottoms that are not carpet and empty columns, with and
    without gap closing: the same tops."""
    rng = np.random.default_rng(12)
    n_foot = 0
    for _ in range(150):
        h, w = int(rng.integers(5, 70)), int(rng.integers(1, 60))
        green = np.zeros((h, w), np.uint8)
        top = rng.integers(0, h + 1, w)
        green[np.arange(h)[:, None] >= top[None, :]] = 255
        green[rng.random((h, w)) < rng.uniform(0.0, 0.3)] = 0  # holes, lines
        green[h - int(rng.integers(0, max(1, h // 2))) :, rng.random(w) < 0.3] = 0  # a foot
        for gap in (0, 1, 3, 6):
            got, want = column_tops(green, gap), column_tops_numpy(green, gap)
            assert np.array_equal(got, want)
            n_foot += int((green[-1] == 0).sum())
    assert n_foot > 0
