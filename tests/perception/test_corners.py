"""Corner detection on synthetic inverse-perspective images (fast, no rendering)."""

from __future__ import annotations

import dataclasses
import math

import cv2
import numpy as np

from goalie.config import Settings
from goalie.perception.corner_candidates import (
    polygon_corner_candidates,
    square_runs,
    square_runs_numpy,
)
from goalie.perception.corners import classify, classify_px, detect_corners
from goalie.perception.ipm import IpmView
from goalie.perception.params import VisionParams
from goalie.perception.shadows import mask_ball_shadow, mask_posts

S = 0.02  # metres per IPM pixel


def _view(a_max: float = 4.0, b_max: float = 2.0, size: int = 200) -> IpmView:
    """A top-down view, camera heading along robot x: pixel (c, r) is x = a_max - (r+.5) s,
    y = b_max - (c+.5) s."""
    g = np.array([[0.0, -S, a_max - 0.5 * S], [-S, 0.0, b_max - 0.5 * S], [0.0, 0.0, 1.0]])
    return IpmView(0.0, a_max, b_max, S, (size, size), g, np.eye(3))


def _field(
    view: IpmView, lines: list[tuple[tuple[float, float], tuple[float, float]]]
) -> np.ndarray:
    img = np.zeros((view.size[1], view.size[0], 3), np.uint8)
    img[:] = (40, 140, 50)
    for a, b in lines:
        pa, pb = view.from_robot(np.array([a, b]))
        cv2.line(
            img, (round(pa[0]), round(pa[1])), (round(pb[0]), round(pb[1])), (255, 255, 255), 2
        )
    return img


def _params() -> VisionParams:
    return Settings().load(VisionParams, "vision")


def test_square_runs_reads_runs_around_the_square() -> None:
    white = np.zeros((40, 40), np.uint8)
    valid = np.full((40, 40), 255, np.uint8)
    white[:, 19:22] = 255  # a vertical line through the centre: crosses top and bottom
    frac, runs = square_runs(white, valid, 20.0, 20.0, 8, 1, 10)
    assert frac == 1.0
    assert runs is not None and sorted(r[1] for r in runs) == [12.0, 28.0]
    # Next to the unseen part a run may be cut: it is not listed.
    valid[:14, :] = 0
    frac, runs = square_runs(white, valid, 20.0, 20.0, 8, 1, 10)
    assert frac < 1.0 and runs is not None and [r[1] for r in runs] == [28.0]
    # A square leaving the image or lying along a line is not read.
    assert square_runs(white, valid, 3.0, 20.0, 8, 1, 10)[1] is None
    white[:] = 0
    white[12:15, :] = 255
    assert square_runs(white, np.full_like(valid, 255), 20.0, 20.0, 8, 1, 10)[1] is None


def test_compiled_square_runs_equal_the_numpy_reference() -> None:
    """Random line masks with unseen parts: the same fraction and the same runs."""
    rng = np.random.default_rng(11)
    for _ in range(60):
        white = np.zeros((60, 60), np.uint8)
        for _ in range(int(rng.integers(0, 4))):
            p0, p1 = rng.integers(0, 60, 2), rng.integers(0, 60, 2)
            cv2.line(white, (int(p0[0]), int(p0[1])), (int(p1[0]), int(p1[1])), 255, 3)
        valid = np.full((60, 60), 255, np.uint8)
        valid[: int(rng.integers(0, 40)), :] = 0
        for _ in range(10):
            cx, cy = rng.uniform(0, 60, 2)
            half, min_run, max_run = int(rng.integers(3, 15)), 1, int(rng.integers(3, 12))
            args = (white, valid, float(cx), float(cy), half, min_run, max_run)
            assert square_runs(*args) == square_runs_numpy(*args)


def _rotated_view(heading: float) -> IpmView:
    """A view at a heading, offset from the robot: a general affine ground mapping."""
    ch, sh = math.cos(heading), math.sin(heading)
    rot = np.array([[ch, -sh, 0.3], [sh, ch, -0.2], [0.0, 0.0, 1.0]])
    return dataclasses.replace(_view(), ground_from_ipm=rot @ _view().ground_from_ipm)


def _crossings(
    rng: np.random.Generator, centre: np.ndarray
) -> tuple[list[tuple[float, float]], list[tuple[float, float]]]:
    """Outer and inner square crossings (IPM pixels) of 1-5 arms of an L, T or X, bent and
    noisy, some arms missing on the inner square."""
    n = int(rng.integers(1, 6))
    base = rng.uniform(-math.pi, math.pi)
    steps = rng.choice([math.pi / 2, math.pi], n) + rng.normal(0.0, 0.25, n)
    angs = base + np.cumsum(steps)
    outer = [
        (centre[0] + 10 * math.cos(a) + rng.normal(0, 0.5), centre[1] + 10 * math.sin(a))
        for a in angs
    ]
    inner = [
        (centre[0] + 5 * math.cos(a + rng.normal(0, 0.2)), centre[1] + 5 * math.sin(a))
        for a in angs
        if rng.random() < 0.85
    ]
    return outer, inner


def test_compiled_classify_equals_classify_on_the_ground() -> None:
    """Random arms of L, T and X junctions (and of none): the compiled classification of the
    IPM crossings gives `classify`'s type, position and orientation of the crossings mapped
    to the ground (an X's orientation modulo pi / 2), to rounding."""
    rng = np.random.default_rng(21)
    kinds: dict[str, int] = {}
    for _ in range(400):
        view = _rotated_view(float(rng.uniform(-math.pi, math.pi)))
        c_px = rng.uniform(40, 160, 2)
        centre = view.to_robot(c_px[None, :])[0]
        outer, inner = _crossings(rng, c_px)
        tol, tol_x = 0.35, 0.7
        pts_o = view.to_robot(np.array(outer))
        pts_i = view.to_robot(np.array(inner)) if inner else centre + 0.5 * (pts_o - centre)
        want = classify(centre, list(pts_o), list(pts_i), tol, tol_x)
        got = classify_px(view, centre, outer, inner, tol, tol_x)
        assert (got is None) == (want is None)
        if want is None or got is None:
            kinds["none"] = kinds.get("none", 0) + 1
            continue
        assert got[0] == want[0]
        np.testing.assert_allclose(got[1], want[1], atol=1e-9)
        period = math.pi / 2 if want[0] == "X" else 2 * math.pi
        d = (got[2] - want[2]) % period
        assert min(d, period - d) < 1e-9
        kinds[want[0]] = kinds.get(want[0], 0) + 1
    assert all(kinds.get(k, 0) >= 10 for k in ("L", "T", "X", "none")), kinds


def test_l_t_x_and_not_the_centre_mark() -> None:
    p = _params().corners
    view = _view()
    valid = np.full((view.size[1], view.size[0]), 255, np.uint8)
    # An L at (2, 0.5), a T at (2, -0.8), an X at (3, 0).
    lines = [
        ((2.0, 0.5), (2.0, 1.5)),
        ((2.0, 0.5), (1.0, 0.5)),
        ((2.0, -1.8), (2.0, -0.2)),
        ((2.0, -0.8), (1.0, -0.8)),
        ((3.0, -0.6), (3.0, 0.6)),
        ((2.4, 0.0), (3.6, 0.0)),
    ]
    found = detect_corners(_field(view, lines), valid, view, p)
    kinds = {c.type: c.position for c in found}
    assert set(kinds) == {"L", "T", "X"}, found
    assert math.dist(kinds["L"], (2.0, 0.5)) < 0.05
    assert math.dist(kinds["T"], (2.0, -0.8)) < 0.05
    assert math.dist(kinds["X"], (3.0, 0.0)) < 0.05
    # The centre mark: a 10 cm tick across a line is no junction.
    mark = [((1.0, 0.0), (3.5, 0.0)), ((2.0, -0.05), (2.0, 0.05))]
    assert detect_corners(_field(view, mark), valid, view, p) == []


def test_t_beside_a_post_whose_streak_hides_its_bar() -> None:
    """The goal-area T 0.3 m from a post, the goal line seen at 26 deg to the camera ray: the
    post's IPM streak hides the bar toward the post and the T looks like an L (rejected, it
    could be a T); with the post known it is the T, stem perpendicular to the goal line."""
    p = _params().corners
    view = _view()
    cam = np.zeros(2)
    post = np.array([2.0, 0.0])
    u = np.array([math.cos(0.45), math.sin(0.45)])  # goal line, post -> T
    n = np.array([-u[1], u[0]])  # the stem, into the field
    t = post + 0.3 * u
    lines = [
        ((float(post[0] - u[0]), float(post[1] - u[1])), tuple(t + 1.5 * u)),
        (tuple(t), tuple(t + 0.8 * n)),
    ]
    img = _field(view, lines)
    valid = np.full((view.size[1], view.size[0]), 255, np.uint8)
    mask_posts(valid, view, cam, [(2.0, 0.0)], 0.05, p.post_margin_m)
    found = detect_corners(img, valid, view, p, ((2.0, 0.0),))
    ts = [c for c in found if math.dist(c.position, t) < 0.05]
    assert len(ts) == 1 and ts[0].type == "T", found
    assert abs(ts[0].orientation_rad - (0.45 + math.pi / 2)) < 0.15
    assert not detect_corners(img, valid, view, p)


def test_ball_shadow_covers_the_hidden_ground_only() -> None:
    view = _view()
    valid = np.full((view.size[1], view.size[0]), 255, np.uint8)
    cam = np.array([0.0, 0.0, 0.5])
    mask_ball_shadow(valid, view, cam, [(2.0, 0.0)], 0.05, 0.02)

    def seen(x: float, y: float) -> bool:
        c, r = view.from_robot(np.array([[x, y]]))[0]
        return bool(valid[round(r), round(c)])

    # Hidden: the contact point and well beyond the ball (r (1 + cos a) / sin a ~ 0.4 m).
    assert not seen(2.0, 0.0) and not seen(2.3, 0.0)
    # Seen: in front of the ball and beside it.
    assert seen(1.9, 0.0) and seen(2.0, 0.12) and seen(2.0, -0.12)


def test_polygon_candidates_with_a_limit_are_the_first_of_all() -> None:
    """Line masks of several contours: the limited search gives the first vertices of the
    full one."""
    rng = np.random.default_rng(13)
    n_cut = 0
    for _ in range(40):
        white = np.zeros((120, 120), np.uint8)
        for _ in range(int(rng.integers(1, 8))):
            x, y = (int(q) for q in rng.integers(0, 100, 2))
            cv2.rectangle(white, (x, y), (x + int(rng.integers(5, 40)), y + 20), 255, 2)
        full = polygon_corner_candidates(white, 1.5)
        for limit in (0, 3, 12, 100):
            got = polygon_corner_candidates(white, 1.5, limit)
            assert got == full[:limit]
            n_cut += len(full) > limit
    assert n_cut > 20
