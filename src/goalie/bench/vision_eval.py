"""Vision benchmark: the pipeline's percepts against exact ground truth on rendered frames, and
against labelled real images (`goalie bench vision`)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from goalie.geometry.camera import CameraModel
from goalie.perception.head_angle import head_angle_ball_from_pixel
from goalie.perception.pipeline import VisionPerception
from goalie.representations.perception import Percepts
from goalie.representations.sensor import CameraFrame, JointAngles, SensorFrame
from goalie.sim.ground_truth import FrameTruth, TruthBall

MAX_DISTANCE_M = 4.0
"""Features within this distance are scored (issue 3's targets)."""
BALL_GATE_RADII = 1.0
"""A ball detection matches when its centre is within this many true radii (at least 4 px)."""
CORNER_GATE_M = 0.3
CORNER_GATE_PER_M = 0.05
POST_GATE_M = 0.4
BOUNDARY_HIT_PX = 4.0
"""A frame's boundary is right when its median column error is at most this."""


@dataclass
class FeatureScore:
    """Counts and errors of one feature over many frames."""

    tp: int = 0
    fp: int = 0
    fn: int = 0
    errors_px: list[float] = field(default_factory=list)
    errors_m: list[float] = field(default_factory=list)
    type_ok: int = 0

    def to_json(self, with_type: bool = False) -> dict[str, float | int | None]:
        def q(v: list[float], p: float) -> float | None:
            return float(np.percentile(v, p)) if v else None

        out: dict[str, float | int | None] = {
            "precision": self.tp / (self.tp + self.fp) if self.tp + self.fp else None,
            "recall": self.tp / (self.tp + self.fn) if self.tp + self.fn else None,
            "median_px": q(self.errors_px, 50),
            "p95_px": q(self.errors_px, 95),
            "median_m": q(self.errors_m, 50),
            "tp": self.tp,
            "fp": self.fp,
            "fn": self.fn,
        }
        if with_type:
            out["type_accuracy"] = self.type_ok / self.tp if self.tp else None
        return out


def _greedy_match(dist: np.ndarray, gate: np.ndarray) -> list[tuple[int, int]]:
    """Pairs (detection, truth) by increasing distance within each truth's gate."""
    pairs: list[tuple[int, int]] = []
    if dist.size == 0:
        return pairs
    used_d: set[int] = set()
    used_t: set[int] = set()
    for flat in np.argsort(dist, axis=None):
        i, j = np.unravel_index(flat, dist.shape)
        if i in used_d or j in used_t or dist[i, j] > gate[j]:
            continue
        used_d.add(int(i))
        used_t.add(int(j))
        pairs.append((int(i), int(j)))
    return pairs


INNER_MARGIN_PX = 24.0
"""`corners_inner`: corners at least this far inside the image (room for the square test)."""


@dataclass
class RenderedScores:
    ball: FeatureScore = field(default_factory=FeatureScore)
    corners: FeatureScore = field(default_factory=FeatureScore)
    corners_inner: FeatureScore = field(default_factory=FeatureScore)
    posts: FeatureScore = field(default_factory=FeatureScore)
    field_boundary: FeatureScore = field(default_factory=FeatureScore)
    ball_head_angle: FeatureScore = field(default_factory=FeatureScore)
    """The thesis's head-angle estimator (§5.2.1.2) applied to the detected ball pixels."""
    frames: int = 0
    vision_ms: list[float] = field(default_factory=list)
    ball_lower: FeatureScore = field(default_factory=FeatureScore)
    """The ball in lower-camera views (ball near the feet), the pipeline run on that image."""
    lower_frames: int = 0
    robots: FeatureScore = field(default_factory=FeatureScore)
    """Robots (the field robots and the shooter) within MAX_DISTANCE_M in the upper image:
    found (tp) when a candidate the ball network takes for a robot part lies in the robot's
    box (arms and toes included), else missed (fn); `ball_detector = "cnn"` only."""
    robot_spots: FeatureScore = field(default_factory=FeatureScore)
    """The candidates the ball network takes for robot parts: in some robot's box, at any
    distance (tp), or in none (fp): the robot class's precision."""

    def _robots_json(self) -> dict[str, float | int | None] | None:
        """Recall over the robots within MAX_DISTANCE_M, precision over the robot spots."""
        if self.robots.tp + self.robots.fn == 0:
            return None
        sp = self.robot_spots
        return {
            "recall": self.robots.tp / (self.robots.tp + self.robots.fn),
            "precision": sp.tp / (sp.tp + sp.fp) if sp.tp + sp.fp else None,
            "robots_found": self.robots.tp,
            "robots_missed": self.robots.fn,
            "spots_in_robot": sp.tp,
            "spots_elsewhere": sp.fp,
            # The table's columns: robots found and missed, spots in no robot's box.
            "tp": self.robots.tp,
            "fn": self.robots.fn,
            "fp": sp.fp,
        }

    def to_json(self) -> dict[str, object]:
        return {
            "frames": self.frames,
            "lower_frames": self.lower_frames,
            "max_distance_m": MAX_DISTANCE_M,
            "ball": self.ball.to_json(),
            "ball_lower": self.ball_lower.to_json() if self.lower_frames else None,
            "robots": self._robots_json(),
            "corners": self.corners.to_json(with_type=True),
            "corners_inner": self.corners_inner.to_json(with_type=True),
            "posts": self.posts.to_json(),
            "field_boundary": self.field_boundary.to_json(),
            "ball_head_angle_median_m": (
                float(np.median(self.ball_head_angle.errors_m))
                if self.ball_head_angle.errors_m
                else None
            ),
            "vision_ms_median": float(np.median(self.vision_ms)) if self.vision_ms else None,
        }


def score_ball(
    sc: FeatureScore,
    tb: TruthBall | None,
    percepts: Percepts,
    camera: CameraModel,
    ball_radius_m: float,
    head_angle: FeatureScore | None = None,
) -> None:
    """One frame's ball detections against its truth ball (within MAX_DISTANCE_M)."""
    det = [b for b in percepts.balls if b.position.distance <= MAX_DISTANCE_M + 0.3]
    matched = False
    for b in det:
        if b.pixel is None:
            sc.fp += 1
            continue
        if tb is not None and math.dist(b.pixel, tb.pixel) <= max(
            4.0, BALL_GATE_RADII * tb.radius_px
        ):
            if matched:
                sc.fp += 1
                continue
            matched = True
            if tb.distance_m <= MAX_DISTANCE_M and tb.counted:
                sc.tp += 1
                sc.errors_px.append(math.dist(b.pixel, tb.pixel))
                sc.errors_m.append(math.dist((b.position.x, b.position.y), tb.robot_xy))
                if head_angle is not None:
                    ha = head_angle_ball_from_pixel(camera, b.pixel, ball_radius_m)
                    if all(math.isfinite(v) for v in ha):
                        head_angle.errors_m.append(math.dist(ha, tb.robot_xy))
        else:
            sc.fp += 1
    if tb is not None and tb.distance_m <= MAX_DISTANCE_M and tb.counted and not matched:
        sc.fn += 1


def score_robots(
    sc: FeatureScore,
    boxes: list[tuple[float, float, float, float, float]],
    spots: tuple[tuple[float, float, float, float], ...],
    spot_sc: FeatureScore | None = None,
) -> None:
    """Robot boxes (x0, y0, x1, y1, distance) within MAX_DISTANCE_M found by robot-part spots
    (p, u, v, r) (`sc` tp / fn); spots in no box at all are false (`sc.fp`), and with
    `spot_sc` the spots in some box count there as tp, the others as fp."""

    def inside(b: tuple[float, float, float, float, float], u: float, v: float) -> bool:
        return b[0] <= u <= b[2] and b[1] <= v <= b[3]

    for b in boxes:
        if b[4] > MAX_DISTANCE_M:
            continue
        if any(inside(b, u, v) for _p, u, v, _r in spots):
            sc.tp += 1
        else:
            sc.fn += 1
    outside = sum(1 for _p, u, v, _r in spots if not any(inside(b, u, v) for b in boxes))
    sc.fp += outside
    if spot_sc is not None:
        spot_sc.fp += outside
        spot_sc.tp += len(spots) - outside


def score_frame(
    s: RenderedScores,
    truth: FrameTruth,
    percepts: Percepts,
    boundary_rows: np.ndarray | None,
    camera: CameraModel,
    ball_radius_m: float = 0.05,
) -> None:
    """Add one frame's detections against its truth."""
    s.frames += 1
    score_ball(s.ball, truth.ball, percepts, camera, ball_radius_m, s.ball_head_angle)
    # --- corners and posts ---
    k = camera.intrinsics
    for kind, score in (
        ("corner", s.corners),
        ("corner_inner", s.corners_inner),
        ("post", s.posts),
    ):
        if kind == "corner_inner":
            inner = [
                c
                for c in truth.corners
                if min(c.pixel[0], c.pixel[1], k.width - 1 - c.pixel[0], k.height - 1 - c.pixel[1])
                >= INNER_MARGIN_PX
            ]
            dets = [lm for lm in percepts.landmarks if lm.kind in ("L", "T", "X")]
            tr_xy = [c.robot_xy for c in truth.corners]
            tr_px = [c.pixel for c in truth.corners]
            tr_d = [c.distance_m for c in truth.corners]
            tr_type: list[str] = [c.type for c in truth.corners]
            tr_counted = [c in inner for c in truth.corners]
            gate = np.array([CORNER_GATE_M + CORNER_GATE_PER_M * d for d in tr_d])
        elif kind == "corner":
            dets = [lm for lm in percepts.landmarks if lm.kind in ("L", "T", "X")]
            tr_xy = [c.robot_xy for c in truth.corners]
            tr_px = [c.pixel for c in truth.corners]
            tr_d = [c.distance_m for c in truth.corners]
            tr_type = [c.type for c in truth.corners]
            tr_counted = [c.counted for c in truth.corners]
            gate = np.array([CORNER_GATE_M + CORNER_GATE_PER_M * d for d in tr_d])
        else:
            dets = [lm for lm in percepts.landmarks if lm.kind == "post"]
            tr_xy = [c.robot_xy for c in truth.posts]
            tr_px = [c.pixel for c in truth.posts]
            tr_d = [c.distance_m for c in truth.posts]
            tr_type = ["post" for _ in truth.posts]
            tr_counted = [c.counted for c in truth.posts]
            gate = np.full(len(tr_xy), POST_GATE_M)
        dets = [lm for lm in dets if lm.position.distance <= MAX_DISTANCE_M + 0.3]
        dist = np.array(
            [[math.dist((lm.position.x, lm.position.y), t) for t in tr_xy] for lm in dets]
        ).reshape(len(dets), len(tr_xy))
        pairs = _greedy_match(dist, gate)
        md = {i for i, _ in pairs}
        mt = {j for _, j in pairs}
        for i, j in pairs:
            if tr_d[j] > MAX_DISTANCE_M or not tr_counted[j]:
                continue
            score.tp += 1
            score.errors_m.append(float(dist[i, j]))
            px = dets[i].pixel
            if px is not None:
                score.errors_px.append(math.dist(px, tr_px[j]))
            if dets[i].kind == tr_type[j]:
                score.type_ok += 1
        score.fp += sum(1 for i in range(len(dets)) if i not in md)
        score.fn += sum(
            1
            for j in range(len(tr_xy))
            if j not in mt and tr_d[j] <= MAX_DISTANCE_M and tr_counted[j]
        )
    # --- field boundary ---
    fb = s.field_boundary
    have_truth = bool(np.isfinite(truth.boundary_rows).any())
    if boundary_rows is None:
        if have_truth:
            fb.fn += 1
        return
    if not have_truth:
        fb.fp += 1
        return
    h = camera.intrinsics.height
    t = np.clip(truth.boundary_rows, 0.0, h - 1.0)
    ok = np.isfinite(t)
    err = np.abs(boundary_rows[ok] - t[ok])
    med = float(np.median(err))
    if med <= BOUNDARY_HIT_PX:
        fb.tp += 1
    else:
        fb.fp += 1
        fb.fn += 1
    step = 8
    fb.errors_px.extend(float(e) for e in err[::step])
    cols = np.flatnonzero(ok)[::step]
    ge, oke = camera.pixel_to_ground(np.column_stack([cols, boundary_rows[cols]]))
    gt, okt = camera.pixel_to_ground(np.column_stack([cols, t[cols]]))
    both = oke & okt
    fb.errors_m.extend(float(e) for e in np.linalg.norm(ge[both] - gt[both], axis=1))


def evaluate_rendered(
    settings: object,
    n_frames: int,
    seed: int,
    progress: Callable[[int], None] | None = None,
    vision: VisionPerception | None = None,
    lower_frames: int = 0,
) -> RenderedScores:
    """Render `n_frames` random keeper views (own half) and score the pipeline on them; then
    `lower_frames` lower-camera views with the ball near the feet (the pipeline run on that
    image alone, `ball_lower`; their own generator, seeded `seed` + 1000)."""
    import time

    from goalie.config import Settings
    from goalie.sim.ground_truth import ROBOT_VISUAL_MARGIN_M, render_random_view, robot_boxes
    from goalie.sim.session import KeeperSession, camera_rig_world

    assert isinstance(settings, Settings)
    world = camera_rig_world(settings)
    session = KeeperSession(world)
    sim = session.sim
    posture = session.agent.initial_posture()
    vp = vision or VisionPerception.from_settings(settings, world.field)
    rng = np.random.default_rng(seed)
    scores = RenderedScores()
    try:
        for i in range(n_frames):
            view = render_random_view(sim, posture, rng)
            image, cam, pose, truth = view.image, view.camera, view.pose, view.truth
            # The realistic world's frame as the robot gets it (YUYV, estimated pose).
            cf = view.frame if view.frame is not None else CameraFrame(image, cam, sim.time)
            frame = SensorFrame(
                time_s=sim.time,
                joints=JointAngles(sim.joint_angle("head_yaw"), sim.joint_angle("head_pitch")),
                camera=cf,
                camera_model=cf.camera,
                odometry=pose,
                fallen=False,
            )
            t0 = time.perf_counter()
            percepts = vp.step(frame)
            scores.vision_ms.append(1e3 * (time.perf_counter() - t0))
            dbg = vp.last_debug
            rows = dbg.field.rows if dbg is not None and dbg.field is not None else None
            score_frame(scores, truth, percepts, rows, cam, world.field.ball_radius)
            if dbg is not None and dbg.cnn is not None and view.frame is not None:
                boxes = robot_boxes(cam, pose, view.robots, ROBOT_VISUAL_MARGIN_M)
                score_robots(scores.robots, boxes, dbg.cnn.robots, scores.robot_spots)
            if progress is not None:
                progress(i)
        rng = np.random.default_rng(seed + 1000)
        for i in range(lower_frames):
            view = render_random_view(sim, posture, rng, lower=True)
            cf = view.frame if view.frame is not None else CameraFrame(view.image, view.camera, 0)
            frame = SensorFrame(
                time_s=sim.time,
                joints=JointAngles(sim.joint_angle("head_yaw"), sim.joint_angle("head_pitch")),
                camera=cf,
                camera_model=cf.camera,
                odometry=view.pose,
                fallen=False,
            )
            percepts = vp.step(frame)
            scores.lower_frames += 1
            score_ball(
                scores.ball_lower, view.truth.ball, percepts, view.camera, world.field.ball_radius
            )
            if progress is not None:
                progress(n_frames + i)
    finally:
        session.close()
    return scores
