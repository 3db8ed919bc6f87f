"""`VisionPerception`: the vision pipeline as a percept provider, the drop-in replacement of the
simulator's oracle (same `Percepts`). One call per camera frame:

field boundary (reduced image) -> ball candidates (half resolution) -> goal posts -> IPM image
of the field -> L/T/X corners -> percepts in the robot frame with a covariance that grows with
distance. Bad input (no image, wrong shape or dtype, empty, black or saturated image, NaN camera
pose) gives empty percepts with the reason counted in `Percepts.rejected` and in `self.rejected`."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

import cv2
import numpy as np

from goalie.config import Settings
from goalie.geometry.camera import CameraModel
from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import RobotXY
from goalie.module import Contract
from goalie.perception.ball import BallCandidate, detect_balls
from goalie.perception.ball_classifier import BallClassifier
from goalie.perception.corners import Corner, detect_corners
from goalie.perception.cvtypes import U8, u8
from goalie.perception.field_boundary import FieldExtraction, extract_field
from goalie.perception.image_format import yuyv_to_rgb
from goalie.perception.ipm import IpmView, ipm_view
from goalie.perception.params import VisionParams
from goalie.perception.posts import Post, detect_posts
from goalie.perception.shadows import mask_ball_shadow, mask_posts
from goalie.representations.perception import (
    BallPercept,
    FieldBoundary,
    LandmarkPercept,
    Percepts,
    Side,
    diag_cov,
)
from goalie.representations.sensor import SensorFrame


@dataclass(frozen=True)
class VisionDebug:
    """Intermediate results of one frame, for overlays and benchmarks."""

    field: FieldExtraction | None
    balls: tuple[BallCandidate, ...]
    posts: tuple[Post, ...]
    corners: tuple[Corner, ...]
    ipm: IpmView | None


def check_image(image: object) -> str | None:
    """The reason an image cannot be processed, or None."""
    if not isinstance(image, np.ndarray):
        return "image_not_array"
    if image.dtype != np.uint8:
        return "image_dtype"
    if image.ndim != 3 or image.shape[2] != 3:
        return "image_shape"
    if image.shape[0] < 32 or image.shape[1] < 32:
        return "image_too_small"
    # Cheap content checks on a sparse sample.
    sample = image[:: max(1, image.shape[0] // 24), :: max(1, image.shape[1] // 32)]
    m = float(sample.mean())
    if m < 8.0:
        return "image_black"
    if m > 247.0:
        return "image_saturated"
    if float(sample.std()) < 2.0:
        return "image_flat"
    return None


class VisionPerception:
    """The OpenCV vision pipeline (thesis §4.1, §5.2.1.1)."""

    NAME = "vision"
    CONTRACT = Contract(("sensor_frame",), ("percepts",), NAME)
    reads_lower_camera = False
    """The pipeline looks at the upper camera's image only (the simulator need not render the
    lower one for it)."""

    def __init__(
        self,
        params: VisionParams,
        field: FieldGeometry,
        classifier: BallClassifier | None = None,
    ) -> None:
        self.params = params
        self.field = field
        self.classifier = classifier if classifier is not None else BallClassifier.load()
        self.rejected: Counter[str] = Counter()
        self.last_debug: VisionDebug | None = None

    @staticmethod
    def from_settings(settings: Settings, field: FieldGeometry) -> VisionPerception:
        return VisionPerception(settings.load(VisionParams, VisionPerception.NAME), field)

    def reset(self) -> None:
        self.rejected = Counter()
        self.last_debug = None

    def _reject(self, time_s: float, reason: str) -> Percepts:
        self.rejected[reason] += 1
        self.last_debug = None
        return Percepts(time_s, rejected={reason: 1})

    def step(self, frame: SensorFrame) -> Percepts:
        cf = frame.camera
        t = frame.time_s if isinstance(frame.time_s, float | int) else math.nan
        if cf is None:
            return self._reject(t, "no_image")
        image = cf.image
        if cf.encoding == "yuyv":
            # The NAO's cameras deliver YUYV (FACTS-NAO §3): converted once, here.
            if not isinstance(image, np.ndarray) or image.dtype != np.uint8:
                return self._reject(t, "image_dtype")
            try:
                image = yuyv_to_rgb(image)
            except (ValueError, cv2.error):
                return self._reject(t, "image_yuyv_shape")
        reason = check_image(image)
        if reason is not None:
            return self._reject(t, reason)
        cam = cf.camera
        if not cam.is_valid():
            return self._reject(t, "camera_pose_nan")
        k = cam.intrinsics
        if image.shape[:2] != (k.height, k.width):
            return self._reject(t, "image_size_mismatch")
        try:
            return self.process(image, cam, cf.time_s)
        except (cv2.error, FloatingPointError, np.linalg.LinAlgError, ValueError):
            # Degenerate geometry (e.g. a camera looking straight up, a NaN from a projection
            # at the horizon): drop the frame, counted; the keeper goes on.
            return self._reject(t, "degenerate_geometry")

    def process(self, image: U8, cam: CameraModel, time_s: float) -> Percepts:
        """Percepts of a checked image taken by `cam`."""
        p = self.params
        image = np.ascontiguousarray(image)
        h, w = image.shape[:2]
        half = u8(cv2.resize(image, (w // 2, h // 2), interpolation=cv2.INTER_AREA))
        fe = extract_field(image, p.field, half)
        if fe is None:
            self.last_debug = VisionDebug(None, (), (), (), None)
            self.rejected["no_field"] += 1
            return Percepts(time_s, rejected={"no_field": 1})
        # Half resolution for the ball candidates and the posts.
        half_hsv = u8(cv2.cvtColor(half, cv2.COLOR_RGB2HSV))
        field_half = u8(
            cv2.resize(fe.mask_small, (w // 2, h // 2), interpolation=cv2.INTER_NEAREST)
        )
        balls = detect_balls(
            image,
            half_hsv,
            field_half,
            cam,
            self.field.ball_radius,
            p.ball,
            p.field,
            self.classifier,
            fe.rows,
        )
        # Posts on the field-extraction image when it has their resolution, else half size.
        post_hsv = fe.hsv_small if p.posts.downsample == fe.scale else half_hsv
        posts = detect_posts(
            image, post_hsv, post_hsv, fe.rows, cam, self.field.post_radius, p.posts
        )
        corners: list[Corner] = []
        view = ipm_view(cam, p.ipm)
        if view is not None:
            ipm = view.warp(image)
            s = fe.scale
            to_small = np.array(
                [[1.0 / s, 0.0, 0.5 / s - 0.5], [0.0, 1.0 / s, 0.5 / s - 0.5], [0.0, 0.0, 1.0]]
            )
            valid = u8(
                cv2.warpPerspective(
                    fe.mask_small,
                    to_small @ view.image_from_ipm,
                    view.size,
                    flags=cv2.INTER_NEAREST | cv2.WARP_INVERSE_MAP,
                    borderMode=cv2.BORDER_CONSTANT,
                    borderValue=0,
                )
            )
            mask_posts(
                valid,
                view,
                cam.position[:2],
                [q.position for q in posts],
                self.field.post_radius,
                p.corners.post_margin_m,
            )
            mask_ball_shadow(
                valid,
                view,
                cam.position,
                [b.position for b in balls],
                self.field.ball_radius,
                p.corners.ball_margin_m,
            )
            corners = detect_corners(ipm, valid, view, p.corners, tuple(q.position for q in posts))
            # Post bases on the goal line look like junctions in the IPM image.
            corners = [
                c
                for c in corners
                if all(math.dist(c.position, q.position) > 0.2 for q in posts)
                and all(math.dist(c.position, b.position) > 0.1 for b in balls)
            ]
        self.last_debug = VisionDebug(fe, tuple(balls), tuple(posts), tuple(corners), view)
        return Percepts(
            time_s,
            balls=tuple(self._ball_percept(b) for b in balls[:1]),
            landmarks=tuple(self._corner_percept(c, cam) for c in corners)
            + tuple(self._post_percept(q, cam) for q in posts),
            boundary=FieldBoundary(
                tuple(float(r) for r in fe.rows[::8]),
                tuple((float(x), float(y)) for x, y in fe.polygon),
            ),
        )

    def _ball_percept(self, b: BallCandidate) -> BallPercept:
        p = self.params.ball
        d = math.hypot(*b.position)
        sg = p.sigma_m + p.sigma_per_m * d
        return BallPercept(
            RobotXY(*b.position), diag_cov(sg, sg), b.confidence, b.centre_px, b.radius_px
        )

    def _corner_percept(self, c: Corner, cam: CameraModel) -> LandmarkPercept:
        p = self.params.corners
        d = math.hypot(*c.position)
        sg = p.sigma_m + p.sigma_per_m * d
        uv, _ = cam.ground_to_pixel(np.array([c.position]))
        return LandmarkPercept(
            c.type,
            RobotXY(*c.position),
            diag_cov(sg, sg),
            c.orientation_rad,
            "unknown",
            (float(uv[0, 0]), float(uv[0, 1])),
        )

    def _post_percept(self, q: Post, cam: CameraModel) -> LandmarkPercept:
        p = self.params.posts
        d = math.hypot(*q.position)
        sg = p.sigma_m + p.sigma_per_m * d
        side: Side = "left" if q.side == "left" else "right" if q.side == "right" else "unknown"
        uv, _ = cam.ground_to_pixel(np.array([q.position]))
        return LandmarkPercept(
            "post",
            RobotXY(*q.position),
            diag_cov(sg, sg),
            None,
            side,
            (float(uv[0, 0]), float(uv[0, 1])),
        )
