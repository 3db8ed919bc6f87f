"""`VisionPerception`: the vision pipeline as a percept provider, the drop-in replacement of the
simulator's oracle (same `Percepts`). One call per camera frame:

field boundary (reduced image) -> balls -> goal posts -> IPM image of the field -> L/T/X
corners -> percepts in the robot frame with a covariance that grows with distance.

The balls (`vision.ball_detector`): "cnn", the learned patch network (`ball_cnn`) over
proposals at the radius the camera pose gives per row, every ball reported, and the lower
camera searched too when the frame has it (with that camera's model: the ball at the feet),
its balls merged with the upper camera's; "mlp", the hand-made candidates and the numpy patch
classifier, upper camera, the best ball. Bad input (no image, wrong shape, dtype or pixel
format, empty, black or saturated image, NaN camera pose, a missing or wrong ball model) gives
empty percepts (or no balls) with the reason counted in `Percepts.rejected` and in
`self.rejected`."""

from __future__ import annotations

import dataclasses
import math
import time
from collections import Counter
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from goalie.config import Settings
from goalie.geometry.camera import CameraModel
from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import RobotXY
from goalie.module import Contract
from goalie.perception import ball_cnn
from goalie.perception.ball import BallCandidate, dark_blob_spots, detect_balls
from goalie.perception.ball_classifier import BallClassifier
from goalie.perception.ball_cnn import (
    BallCnn,
    CnnDetections,
    ModelError,
    detect_balls_cnn,
    detect_balls_cnn_without_pose,
)
from goalie.perception.corners import Corner, detect_corners
from goalie.perception.cvtypes import U8, u8
from goalie.perception.field_boundary import FieldExtraction, extract_field, lower_view_in_field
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
from goalie.representations.sensor import CameraFrame, SensorFrame

SAME_BALL_M = 0.25
"""Balls of the two cameras closer than this on the ground are one."""


@dataclass(frozen=True)
class VisionDebug:
    """Intermediate results of one frame, for overlays and benchmarks."""

    field: FieldExtraction | None
    balls: tuple[BallCandidate, ...]
    posts: tuple[Post, ...]
    corners: tuple[Corner, ...]
    ipm: IpmView | None
    cnn: CnnDetections | None = None
    """What the ball network said of the upper image's candidates (`ball_detector = "cnn"`)."""


class StageTimes:
    """Thread CPU time per stage of the frames processed while it is attached
    (`VisionPerception.stage_times`; `goalie bench perf` reports them): each `mark` charges
    the time since the previous one to its stage."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}
        self._t = time.thread_time()

    def start(self) -> None:
        self._t = time.thread_time()

    def mark(self, stage: str) -> None:
        t = time.thread_time()
        self.seconds[stage] = self.seconds.get(stage, 0.0) + t - self._t
        self._t = t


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

    def __init__(
        self,
        params: VisionParams,
        field: FieldGeometry,
        classifier: BallClassifier | None = None,
        cnn: BallCnn | None = None,
    ) -> None:
        self.params = params
        self.field = field
        self.use_cnn = params.ball_detector == "cnn" and params.ball.style == "bw"
        self.model_error: str | None = None
        self.cnn: BallCnn | None = None
        self.classifier: BallClassifier | None = None
        if self.use_cnn:
            if cnn is None:
                try:
                    cnn = ball_cnn.load()
                except ModelError as e:
                    # The keeper goes on without balls; every frame counts the reason.
                    self.model_error = str(e)
            self.cnn = cnn
        else:
            self.classifier = classifier if classifier is not None else BallClassifier.load()
        self.rejected: Counter[str] = Counter()
        self.last_debug: VisionDebug | None = None
        self.last_lower_balls: tuple[BallCandidate, ...] = ()
        self.reads_lower_camera = self.use_cnn and params.lower_camera
        """Whether the pipeline looks at the lower camera's image (else the simulator need not
        render it; the MLP path does not)."""
        self.lower_field_reused = 0
        """Lower-camera frames whose field boundary the upper camera's made unnecessary."""
        self.stage_times: StageTimes | None = None
        """When set, the time of each stage of every frame is added to it (benchmarks)."""
        self.pose_free = False
        """The cnn detector's pose-free search over all ball sizes instead of the sizes the
        camera pose gives (image files, whose camera pose is only assumed)."""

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
        self.last_lower_balls = ()
        if cf is None:
            return self._reject(t, "no_image")
        image, reason = self._checked(cf)
        if image is None:
            return self._reject(t, reason or "image")
        try:
            percepts = self.process(image, cf.camera, cf.time_s)
        except (cv2.error, FloatingPointError, np.linalg.LinAlgError, ValueError):
            # Degenerate geometry (e.g. a camera looking straight up, a NaN from a projection
            # at the horizon): drop the frame, counted; the keeper goes on.
            return self._reject(t, "degenerate_geometry")
        lf = frame.lower_camera
        if lf is None or not self.reads_lower_camera:
            return percepts
        fe = self.last_debug.field if self.last_debug is not None else None
        return self._with_lower(percepts, lf, None if fe is None else (fe, cf.camera))

    def _checked(self, cf: CameraFrame) -> tuple[U8 | None, str | None]:
        """The RGB image of a camera frame (YUYV converted once, here: the NAO's cameras
        deliver YUYV, FACTS-NAO §3) checked against its camera model, or the reason not."""
        image = cf.image
        if cf.encoding == "yuyv":
            if not isinstance(image, np.ndarray) or image.dtype != np.uint8:
                return None, "image_dtype"
            try:
                image = yuyv_to_rgb(image)
            except (ValueError, cv2.error):
                return None, "image_yuyv_shape"
        reason = check_image(image)
        if reason is not None:
            return None, reason
        assert isinstance(image, np.ndarray)
        cam = cf.camera
        if not cam.is_valid():
            return None, "camera_pose_nan"
        k = cam.intrinsics
        if image.shape[:2] != (k.height, k.width):
            return None, "image_size_mismatch"
        return u8(image), None

    def _with_lower(
        self,
        percepts: Percepts,
        lf: CameraFrame,
        upper: tuple[FieldExtraction, CameraModel] | None = None,
    ) -> Percepts:
        """`percepts` with the balls the lower camera sees (one ball seen by both: the more
        confident); a bad lower frame is counted and leaves `percepts` as they are. `upper`:
        the upper camera's field extraction and camera of the same moment."""
        image, reason = self._checked(lf)
        lower: list[BallCandidate] = []
        if image is None:
            reason = "lower_" + (reason or "image")
        elif self.cnn is None:
            reason = None  # counted once per frame by the upper camera
        else:
            try:
                lower = self.lower_balls(image, lf.camera, upper)
            except (cv2.error, FloatingPointError, np.linalg.LinAlgError, ValueError):
                reason = "lower_degenerate_geometry"
        if reason is not None:
            self.rejected[reason] += 1
            rej = dict(percepts.rejected)
            rej[reason] = rej.get(reason, 0) + 1
            return dataclasses.replace(percepts, rejected=rej)
        self.last_lower_balls = tuple(lower)
        if not lower:
            return percepts
        balls = list(percepts.balls)
        for b in lower:
            bp = self._ball_percept(b)
            same = [
                i
                for i, o in enumerate(balls)
                if math.dist((o.position.x, o.position.y), b.position) < SAME_BALL_M
            ]
            if not same:
                balls.append(bp)
            elif all(balls[i].confidence < b.confidence for i in same):
                for i in reversed(same):
                    balls.pop(i)
                balls.append(bp)
        balls.sort(key=lambda q: -q.confidence)
        return dataclasses.replace(percepts, balls=tuple(balls))

    def _posefree_balls(
        self, image: U8, cam: CameraModel, rows: NDArray[np.float64], half: U8 | None = None
    ) -> list[BallCandidate]:
        """The pose-free search's balls, placed on the ground with `cam` where it projects
        them (an assumed pose: image files)."""
        assert self.cnn is not None
        out = []
        r = self.field.ball_radius
        found = detect_balls_cnn_without_pose(image, rows, self.params.ball_search, self.cnn, half)
        for b in found:
            g, ok = cam.pixel_to_ground(np.array([b.centre_px]), height_m=r)
            if ok[0]:
                out.append(dataclasses.replace(b, position=(float(g[0, 0]), float(g[0, 1]))))
        return out

    def lower_balls(
        self,
        image: U8,
        cam: CameraModel,
        upper: tuple[FieldExtraction, CameraModel] | None = None,
    ) -> list[BallCandidate]:
        """Balls in a checked lower-camera image (the field boundary limits the search when
        enough grass is seen; at the feet it may not be). With `upper` (the upper camera's
        field extraction and camera of the same moment) showing all the lower camera sees to
        be carpet (`lower_view_in_field`), the lower image's own boundary is not extracted
        (counted in `self.lower_field_reused`)."""
        if self.cnn is None:
            return []
        p = self.params
        st = self.stage_times
        if st is not None:
            st.start()
        h, w = image.shape[:2]
        half = u8(cv2.resize(image, (w // 2, h // 2), interpolation=cv2.INTER_AREA))
        fe: FieldExtraction | None = None
        if upper is not None and lower_view_in_field(upper[0], upper[1], cam):
            self.lower_field_reused += 1
        else:
            fe = extract_field(image, p.field, half, cam)
        if st is not None:
            st.mark("lower_field")
        balls, _ = detect_balls_cnn(
            image,
            cam,
            self.field.ball_radius,
            p.ball,
            p.ball_search,
            self.cnn,
            fe.rows if fe is not None else None,
            None,
            p.field,
            half,
            p.ball.cnn_max_candidates_lower,
            p.ball.cnn_min_confidence_lower,
        )
        if st is not None:
            st.mark("lower_balls")
        return balls

    def process(self, image: U8, cam: CameraModel, time_s: float) -> Percepts:
        """Percepts of a checked image taken by `cam`."""
        p = self.params
        st = self.stage_times
        if st is not None:
            st.start()
        image = np.ascontiguousarray(image)
        h, w = image.shape[:2]
        half = u8(cv2.resize(image, (w // 2, h // 2), interpolation=cv2.INTER_AREA))
        fe = extract_field(image, p.field, half, cam)
        if st is not None:
            st.mark("field")
        if fe is None:
            self.last_debug = VisionDebug(None, (), (), (), None)
            self.rejected["no_field"] += 1
            return Percepts(time_s, rejected={"no_field": 1})
        # Half resolution for the ball candidates and the posts.
        half_hsv = u8(cv2.cvtColor(half, cv2.COLOR_RGB2HSV))
        balls: list[BallCandidate] = []
        found: CnnDetections | None = None
        if self.cnn is not None and self.pose_free:
            balls = self._posefree_balls(image, cam, fe.rows, half)
        elif self.cnn is not None:
            field_half = u8(
                cv2.resize(fe.mask_small, (w // 2, h // 2), interpolation=cv2.INTER_NEAREST)
            )
            r = self.field.ball_radius
            blobs = dark_blob_spots(image, half_hsv, field_half, cam, r, p.ball, p.field, fe.rows)
            balls, found = detect_balls_cnn(
                image, cam, r, p.ball, p.ball_search, self.cnn, fe.rows, blobs, p.field, half
            )
        elif self.classifier is not None:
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
        if st is not None:
            st.mark("balls")
        f = self.field
        posts = detect_posts(
            image, fe, cam, f.post_radius, f.crossbar_axis_z, 2 * f.goal_post_y, p.posts
        )
        if st is not None:
            st.mark("posts")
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
            if st is not None:
                st.mark("ipm")
            corners = detect_corners(ipm, valid, view, p.corners, tuple(q.position for q in posts))
            # Post bases on the goal line look like junctions in the IPM image.
            corners = [
                c
                for c in corners
                if all(math.dist(c.position, q.position) > 0.2 for q in posts)
                and all(math.dist(c.position, b.position) > 0.1 for b in balls)
            ]
        if st is not None:
            st.mark("corners")
        self.last_debug = VisionDebug(fe, tuple(balls), tuple(posts), tuple(corners), view, found)
        rejected: dict[str, int] = {}
        if self.use_cnn and self.cnn is None:
            rejected["ball_model"] = 1
            self.rejected["ball_model"] += 1
        return Percepts(
            time_s,
            rejected=rejected,
            # The MLP's candidates beyond its best one mask corners but are not reported.
            balls=tuple(self._ball_percept(b) for b in (balls if self.use_cnn else balls[:1])),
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
