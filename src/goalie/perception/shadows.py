"""The ground that goal posts and the ball hide from the camera, marked invalid on the
inverse-perspective image (the IPM stretches them away from the camera into streaks that look
like lines)."""

from __future__ import annotations

import math

import cv2
import numpy as np
from numpy.typing import NDArray

from goalie.perception.cvtypes import U8
from goalie.perception.ipm import IpmView

Array = NDArray[np.float64]


def mask_posts(
    valid: U8,
    view: IpmView,
    camera_xy: Array,
    posts_xy: list[tuple[float, float]],
    radius_m: float,
    margin_m: float,
    length_m: float = 8.0,
) -> None:
    """Mark as invalid, in place, the ground each goal post hides (where the IPM stretches the
    post away from the camera): from the near side of its base, as wide as the post's
    silhouette (widening with distance), `margin_m` around it for the base's position error.
    Flat at the near end, so the goal line beside the base stays readable."""
    for x, y in posts_xy:
        _fill_shadow(valid, view, camera_xy, (x, y), radius_m, radius_m, length_m, margin_m)


def _fill_shadow(
    valid: U8,
    view: IpmView,
    camera_xy: Array,
    xy: tuple[float, float],
    half_width_m: float,
    before_m: float,
    after_m: float,
    margin_m: float,
) -> None:
    """Fill with 0 the quadrilateral from `before_m` nearer than `xy` to `after_m` beyond it
    along the ray from the camera, `half_width_m` wide at `xy` and widening in proportion to
    the distance (a constant angular width), `margin_m` added around."""
    c = np.asarray(camera_xy[:2], float)
    d = np.array(xy, float) - c
    n = float(np.hypot(d[0], d[1]))
    if n < 1e-6:
        return
    u = d / n
    v = np.array([-u[1], u[0]])
    near = max(0.0, n - before_m - margin_m)
    far = n + after_m + margin_m
    w_near = half_width_m * near / n + margin_m
    w_far = half_width_m * far / n + margin_m
    quad = np.array(
        [
            c + near * u + w_near * v,
            c + far * u + w_far * v,
            c + far * u - w_far * v,
            c + near * u - w_near * v,
        ]
    )
    px = np.round(view.from_robot(quad)).astype(np.int32)
    cv2.fillConvexPoly(valid, px, 0)


def mask_ball_shadow(
    valid: U8,
    view: IpmView,
    camera_xyz: Array,
    balls_xy: list[tuple[float, float]],
    radius_m: float,
    margin_m: float,
) -> None:
    """Mark as invalid, in place, the ground each ball hides from the camera (where the IPM
    paints the ball): from just before its contact point, r tan(a/2) nearer, to
    r (1 + cos a) / sin a beyond it, a the elevation of the ball seen from the camera, and as
    wide as the ball's silhouette; `margin_m` around it for the ball's position error."""
    h_cam = float(camera_xyz[2])
    if h_cam <= 2 * radius_m:
        return
    for x, y in balls_xy:
        n = math.hypot(x - float(camera_xyz[0]), y - float(camera_xyz[1]))
        a = math.atan2(h_cam - radius_m, n)
        before = radius_m * math.tan(a / 2)
        after = min(8.0, radius_m * (1 + math.cos(a)) / max(math.sin(a), 1e-3))
        _fill_shadow(valid, view, camera_xyz[:2], (x, y), radius_m, before, after, margin_m)
