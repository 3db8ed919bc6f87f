"""IPM view, expected ball size and ground truth against the rendered image."""

from __future__ import annotations

import math

import numpy as np
import pytest

from goalie.perception.ball import expected_radius_at, expected_radius_px, expected_radius_rows
from goalie.perception.ipm import ipm_view
from goalie.perception.params import IpmParams


def test_ipm_view_round_trip(random_scenes):
    p = IpmParams(m_per_px=0.02, max_distance_m=5.0, min_distance_m=0.15, margin_m=0.2)
    for s in random_scenes[:5]:
        v = ipm_view(s.camera, p)
        assert v is not None
        w, h = v.size
        cr = np.array([[0.0, 0.0], [w - 1.0, h - 1.0], [w / 2, h / 2]])
        g = v.to_robot(cr)
        assert np.allclose(v.from_robot(g), cr, atol=1e-6)
        # The IPM -> image homography agrees with the camera model's projection.
        uv, _ = s.camera.ground_to_pixel(g)
        hh = np.column_stack([cr, np.ones(3)]) @ v.image_from_ipm.T
        assert np.allclose(hh[:, :2] / hh[:, 2:], uv, atol=1e-6)
        # Scale: neighbouring IPM pixels are m_per_px apart on the ground.
        d = np.linalg.norm(v.to_robot(np.array([[1.0, 0.0]])) - v.to_robot(np.array([[0.0, 0.0]])))
        assert d == pytest.approx(0.02)


def test_ipm_view_none_when_looking_at_the_sky(nao):
    from goalie.geometry.kinematics import camera_model

    cam = camera_model(nao, 0.5, 0.0, -1.5)
    assert ipm_view(cam, IpmParams(0.02, 5.0, 0.15, 0.2)) is None


def test_expected_ball_radius_matches_truth(random_scenes, field):
    n = 0
    for s in random_scenes:
        b = s.truth.ball
        if b is None:
            continue
        r = expected_radius_px(s.camera, np.array([b.pixel]), field.ball_radius)[0]
        assert r == pytest.approx(b.radius_px, rel=0.02)
        n += 1
    assert n >= 10


def test_scalar_expected_radius_equals_the_array_one(random_scenes, field):
    """`expected_radius_at` (the per-candidate loops' scalar form): the same radius as
    `expected_radius_px`, NaN at and above the horizon alike."""
    grid = np.array([(u, v) for u in range(0, 640, 37) for v in range(0, 480, 23)], float)
    n_nan = 0
    for s in random_scenes[:5]:
        want = expected_radius_px(s.camera, grid, field.ball_radius)
        got = np.array([expected_radius_at(s.camera, u, v, field.ball_radius) for u, v in grid])
        assert np.array_equal(np.isnan(got), np.isnan(want))
        ok = ~np.isnan(want)
        assert np.allclose(got[ok], want[ok], rtol=1e-12, atol=0.0)
        n_nan += int((~ok).sum())
    assert n_nan > 0  # some views see the horizon


def test_expected_radius_rows_equal_the_array_form(random_scenes, field):
    """Per row at the middle column: `expected_radius_px`'s radius, NaN at and above the
    horizon alike."""
    n_nan = 0
    for s in random_scenes[:5]:
        k = s.camera.intrinsics
        uv = np.column_stack([np.full(k.height, (k.width - 1) / 2.0), np.arange(k.height)])
        want = expected_radius_px(s.camera, uv.astype(float), field.ball_radius)
        got = expected_radius_rows(s.camera, field.ball_radius)
        assert np.array_equal(np.isnan(got), np.isnan(want))
        ok = ~np.isnan(want)
        assert np.allclose(got[ok], want[ok], rtol=1e-12, atol=0.0)
        n_nan += int((~ok).sum())
    assert n_nan > 0


def test_column_tops_bridge_lines():
    g = np.full((40, 3), 255, np.uint8)
    g[:10] = 0
    g[25:28, 1] = 0  # a line across column 1
    g[36:, 2] = 0  # a thick line at the bottom of column 2
    from goalie.perception.field_boundary import column_tops

    # Column 2's bottom is not green: the top of the green run above it (the carpet beyond a
    # foot), not "no field".
    assert list(column_tops(g, 0)) == [10, 28, 10]
    assert list(column_tops(g, 3)) == [10, 10, 10]
    # No run as long as twice the gap plus one above a non-green bottom: no field there.
    g2 = np.zeros((40, 2), np.uint8)
    g2[5:10, 0] = 255
    g2[5:30, 1] = 255
    assert list(column_tops(g2, 3)) == [40, 5]


def test_truth_boundary_matches_rendered_green(random_scenes):
    """The truth's carpet edge is where the rendered green ends (columns without occluders)."""
    errs = []
    for s in random_scenes[:15]:
        img = s.image.astype(int)
        green = ((img[:, :, 1] - np.maximum(img[:, :, 0], img[:, :, 2])) > 30).astype(np.uint8)
        tops = np.where(green.any(axis=0), np.argmax(green, axis=0), 480)
        t = s.truth.boundary_rows
        ok = np.isfinite(t) & (tops < 480) & (t > 1)
        if ok.sum() < 200:
            continue
        errs.append(float(np.median(np.abs(tops[ok] - t[ok]))))
    assert len(errs) >= 5
    assert np.median(errs) <= 1.5


def test_truth_corners_project_where_lines_are(random_scenes):
    """Every counted near corner in the truth lies on white paint in the image."""
    n = 0
    for s in random_scenes:
        for c in s.truth.corners:
            if not c.counted or c.distance_m > 3.0:
                continue
            u, v = round(c.pixel[0]), round(c.pixel[1])
            patch = s.image[max(0, v - 1) : v + 2, max(0, u - 1) : u + 2].astype(int)
            assert patch.min(axis=2).max() > 150, c.name
            n += 1
    assert n >= 10
    assert all(math.isfinite(c.orientation_rad) for s in random_scenes for c in s.truth.corners)
