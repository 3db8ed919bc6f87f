"""Oracle perception: percepts from the simulator's ground truth through a noise model
(distance-dependent position noise, misses, false positives, latency, only what is inside the
camera's field of view). Provides the same `Percepts` as the OpenCV pipeline."""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from goalie.geometry.camera import CameraModel
from goalie.geometry.camera_kernels import project_field_points
from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import Pose2D, RobotXY, wrap_angle
from goalie.module import Contract
from goalie.representations.perception import (
    BallPercept,
    LandmarkKind,
    LandmarkPercept,
    Percepts,
    Side,
    diag_cov,
)
from goalie.representations.sensor import SensorFrame


@dataclass(frozen=True)
class OracleParams:
    ball_sigma_m: float
    """Position noise at 0 m, metres."""
    ball_sigma_per_m: float
    """Added position noise per metre of distance."""
    landmark_sigma_m: float
    landmark_sigma_per_m: float
    orientation_sigma_rad: float
    miss_rate: float
    """Probability that a visible feature is not reported."""
    false_positive_rate: float
    """Probability per frame of one spurious ball / landmark percept."""
    latency_frames: int
    """Percepts arrive this many cycles late."""
    max_distance_m: float
    image_margin_px: float
    """A feature must be this far inside the image to count as seen."""
    use_lower_camera: bool
    """The ball is also seen through the lower camera (as on a NAO), which covers the feet."""


class OraclePerception:
    """Percepts from truth. `step` needs `frame.truth`; without it, it returns no percepts."""

    NAME = "oracle"
    CONTRACT = Contract(("sensor_frame",), ("percepts",), NAME)
    reads_lower_camera = False
    """Percepts come from truth: no image is read (the lower camera is not rendered for it)."""

    def __init__(
        self, params: OracleParams, field: FieldGeometry, rng: np.random.Generator
    ) -> None:
        self.params = params
        self.field = field
        self.rng = rng
        pts = [(i.position.x, i.position.y, 0.0) for i in field.intersections]
        pts += [(p.base.x, p.base.y, 0.0) for p in field.goal_posts]
        pts += [(m.x, m.y, 0.0) for m in field.penalty_marks]
        self._lm_points = np.array(pts)
        self._points = np.vstack([np.zeros((1, 3)), self._lm_points])
        """Row 0: the ball (set each cycle); then the landmarks (field frame)."""
        n = len(self._points)
        self._rel, self._uv = np.empty((n, 3)), np.empty((n, 2))
        self._seen = np.empty(n, dtype=np.bool_)
        self._lm_kinds: list[tuple[LandmarkKind, float | None, Side]] = [
            (i.type, i.orientation, "unknown") for i in field.intersections
        ]
        self._lm_kinds += [("post", None, p.side) for p in field.goal_posts]
        self._lm_kinds += [("penalty_mark", None, "unknown") for _ in field.penalty_marks]
        self.reset()

    def reset(self) -> None:
        self._queue: deque[Percepts] = deque()

    def _sigma(self, base: float, per_m: float, d: float) -> float:
        return base + per_m * d

    def _project(
        self,
        cam: CameraModel,
        pts: NDArray[np.float64],
        pose: Pose2D,
        rel: NDArray[np.float64],
        uv: NDArray[np.float64],
        seen: NDArray[np.bool_],
    ) -> None:
        """Field points through the true pose and `cam` (see `project_field_points`); seen:
        in front, at least `image_margin_px` inside the image and within `max_distance_m`."""
        k = cam.intrinsics
        m = self.params.image_margin_px
        rc = cam.robot_from_camera
        project_field_points(
            pts,
            pose.x,
            pose.y,
            pose.theta,
            rc.rotation,
            rc.translation,
            k.fx,
            k.fy,
            k.cx,
            k.cy,
            -0.5 + m,
            k.width - 0.5 - m,
            -0.5 + m,
            k.height - 0.5 - m,
            self.params.max_distance_m,
            rel,
            uv,
            seen,
        )

    def _now(self, frame: SensorFrame) -> Percepts:
        truth = frame.truth
        if truth is None:
            return Percepts(frame.time_s, rejected={"no_truth": 1})
        p = self.params
        rng = self.rng
        cams = [frame.camera_model]
        if p.use_lower_camera and frame.lower_camera_model is not None:
            cams.append(frame.lower_camera_model)
        pose = truth.robot_pose

        # The ball (row 0) and every landmark projected in one go.
        pts = self._points
        pts[0, 0] = truth.ball_position.x
        pts[0, 1] = truth.ball_position.y
        pts[0, 2] = truth.ball_height_m
        rel3, uv_all, seen = self._rel, self._uv, self._seen  # filled anew, read within this call
        self._project(cams[0], pts, pose, rel3, uv_all, seen)
        ball_uv = (float(uv_all[0, 0]), float(uv_all[0, 1]))
        # The ball also through the lower camera, which sees the feet.
        for cam in cams[1:]:
            if seen[0]:
                break
            r1, uv1, seen1 = np.empty((1, 3)), np.empty((1, 2)), np.empty(1, dtype=np.bool_)
            self._project(cam, pts[:1], pose, r1, uv1, seen1)
            if seen1[0]:
                seen[0] = True
                ball_uv = (float(uv1[0, 0]), float(uv1[0, 1]))
        rx, ry = rel3[:, 0], rel3[:, 1]
        balls: list[BallPercept] = []
        bx, by = float(rx[0]), float(ry[0])
        d = math.hypot(bx, by)
        if seen[0] and d <= p.max_distance_m and rng.random() >= p.miss_rate:
            sg = self._sigma(p.ball_sigma_m, p.ball_sigma_per_m, d)
            pos = RobotXY(bx + sg * rng.standard_normal(), by + sg * rng.standard_normal())
            balls.append(BallPercept(pos, diag_cov(sg, sg), 0.95, ball_uv))
        if rng.random() < p.false_positive_rate:
            fp = RobotXY(rng.uniform(0.3, 4.0), rng.uniform(-2.0, 2.0))
            balls.append(BallPercept(fp, diag_cov(0.3, 0.3), 0.4))

        lx, ly, uv = rx[1:], ry[1:], uv_all[1:]
        idx = np.flatnonzero(seen[1:])  # in the image and within max_distance_m
        # One draw of each kind for all visible landmarks: miss, x and y noise, orientation.
        kept = rng.random(len(idx)) >= p.miss_rate
        noise = rng.standard_normal((len(idx), 3)).tolist()
        landmarks: list[LandmarkPercept] = []
        lx_l, ly_l, uv_l = lx.tolist(), ly.tolist(), uv.tolist()
        for k, i in enumerate(idx.tolist()):
            if not kept[k]:
                continue
            kind, ori, side = self._lm_kinds[i]
            x, y = lx_l[i], ly_l[i]
            sg = p.landmark_sigma_m + p.landmark_sigma_per_m * math.hypot(x, y)
            nx, ny, no = noise[k]
            o = None
            if ori is not None:
                o = wrap_angle(ori - pose.theta + p.orientation_sigma_rad * no)
            cov = ((sg * sg, 0.0), (0.0, sg * sg))
            landmarks.append(
                LandmarkPercept(
                    kind, RobotXY(x + sg * nx, y + sg * ny), cov, o, side, (uv_l[i][0], uv_l[i][1])
                )
            )
        if rng.random() < p.false_positive_rate:
            kinds: tuple[LandmarkKind, ...] = ("L", "T", "X")
            landmarks.append(
                LandmarkPercept(
                    kinds[int(rng.integers(3))],
                    RobotXY(rng.uniform(0.5, 4.0), rng.uniform(-2.0, 2.0)),
                    diag_cov(0.3, 0.3),
                )
            )
        return Percepts(frame.time_s, tuple(balls), tuple(landmarks))

    def step(self, frame: SensorFrame) -> Percepts:
        self._queue.append(self._now(frame))
        if len(self._queue) > self.params.latency_frames:
            return self._queue.popleft()
        return Percepts(frame.time_s)
