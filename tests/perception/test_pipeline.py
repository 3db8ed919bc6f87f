"""The vision pipeline on rendered frames against exact ground truth (tolerances stated here;
the benchmark `goalie bench vision` measures the same on more frames)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from goalie.bench.vision_eval import RenderedScores, score_frame
from goalie.geometry.frames import FieldXY, Pose2D
from goalie.perception.params import VisionParams
from goalie.perception.pipeline import VisionPerception
from goalie.representations.sensor import CameraFrame, JointAngles, SensorFrame


def _frame(scene):
    return SensorFrame(
        time_s=1.0,
        joints=JointAngles(0.0, 0.0),
        camera=CameraFrame(scene.image, scene.camera, 1.0),
        camera_model=scene.camera,
        odometry=Pose2D(0.0, 0.0, 0.0),
        fallen=False,
    )


def test_ball_in_front_is_found_at_its_pixel_and_position(renderer, vision):
    s = renderer.scene(Pose2D(-4.2, 0.0, 0.0), FieldXY(-2.7, 0.3), 0.0, 0.3)
    p = vision.step(_frame(s))
    assert s.truth.ball is not None
    assert len(p.balls) == 1
    b = p.balls[0]
    # Pixel centre within 1.5 px, radius within 15 %, ground position within 5 cm.
    assert math.dist(b.pixel, s.truth.ball.pixel) < 1.5
    assert abs(b.radius_px - s.truth.ball.radius_px) < 0.15 * s.truth.ball.radius_px
    assert math.dist((b.position.x, b.position.y), s.truth.ball.robot_xy) < 0.05
    # Covariance grows with distance.
    near = renderer.scene(Pose2D(-4.2, 0.0, 0.0), FieldXY(-3.4, -0.2), 0.0, 0.4)
    pn = vision.step(_frame(near))
    assert pn.balls and pn.balls[0].covariance[0][0] < b.covariance[0][0]


def test_no_ball_no_percept(renderer, vision):
    # Ball far behind the keeper.
    s = renderer.scene(Pose2D(-2.0, 0.0, 0.0), FieldXY(-4.4, 2.5), 0.0, 0.3)
    assert s.truth.ball is None
    assert vision.step(_frame(s)).balls == ()


def test_goal_posts_seen_from_the_penalty_mark(renderer, vision):
    # Keeper 2.2 m in front of its own goal, facing it: both posts and the crossbar in view.
    s = renderer.scene(Pose2D(-2.3, 0.0, math.pi), FieldXY(-1.0, 2.0), 0.0, 0.15)
    assert len(s.truth.posts) == 2
    p = vision.step(_frame(s))
    posts = [lm for lm in p.landmarks if lm.kind == "post"]
    assert len(posts) == 2
    for t in s.truth.posts:
        best = min(posts, key=lambda q: math.dist((q.position.x, q.position.y), t.robot_xy))
        # Base pixel within 3 px and position within 10 cm; sides from the crossbar.
        assert math.dist(best.pixel, t.pixel) < 3.0
        assert math.dist((best.position.x, best.position.y), t.robot_xy) < 0.1
        assert best.side == t.side


def test_goal_area_corners_types(renderer, vision):
    # Near the penalty mark, facing the own goal with the head turned right: goal-area and
    # penalty-area corners (L) and the T junctions on the goal line.
    s = renderer.scene(Pose2D(-3.5, 0.0, math.pi), FieldXY(-1.0, 2.0), 0.9, 0.4)
    truth = [c for c in s.truth.corners if c.distance_m < 3.0]
    assert {c.type for c in truth} >= {"L", "T"}
    p = vision.step(_frame(s))
    dets = [lm for lm in p.landmarks if lm.kind in ("L", "T", "X")]
    hits = 0
    for t in truth:
        d = [lm for lm in dets if math.dist((lm.position.x, lm.position.y), t.robot_xy) < 0.15]
        if d:
            hits += 1
            assert d[0].kind == t.type
            if t.type == "L":
                # The L's orientation (bisector into its inside) within 0.25 rad.
                err = math.remainder(d[0].orientation - t.orientation_rad, 2 * math.pi)
                assert abs(err) < 0.25
    assert hits >= len(truth) - 1


@pytest.mark.parametrize("detector", ["mlp", "cnn"])
def test_random_views_meet_tolerances(random_scenes, settings, field, detector):
    """40 random views of the clean world: looser than the benchmark targets because the
    sample is small. The ball network, trained on the realistic world's frames (noise, blur,
    colour casts), misses more balls in the clean world's noise-free images (`bench vision
    --world clean`: recall 0.83 against the MLP's 0.996): its recall bar here is lower."""
    params = dataclasses.replace(settings.load(VisionParams, "vision"), ball_detector=detector)
    vision = VisionPerception(params, field)
    scores = RenderedScores()
    for s in random_scenes:
        p = vision.step(_frame(s))
        dbg = vision.last_debug
        rows = dbg.field.rows if dbg is not None and dbg.field is not None else None
        score_frame(scores, s.truth, p, rows, s.camera)
    r = scores.to_json()
    ball, corners, fb = r["ball"], r["corners"], r["field_boundary"]
    assert ball["precision"] >= 0.9 and ball["recall"] >= (0.9 if detector == "mlp" else 0.75)
    assert ball["median_px"] <= 2.0
    assert corners["precision"] >= 0.85 and corners["recall"] >= 0.55
    assert corners["type_accuracy"] >= 0.85
    assert fb["median_px"] <= 4.0 and fb["recall"] >= 0.8


def test_field_boundary_matches_truth(random_scenes, vision):
    errs = []
    for s in random_scenes[:10]:
        vision.step(_frame(s))
        fe = vision.last_debug.field
        if fe is None:
            continue
        t = s.truth.boundary_rows
        ok = np.isfinite(t)
        if ok.sum() < 100:
            continue
        errs.append(float(np.median(np.abs(fe.rows[ok] - np.clip(t[ok], 0, 479)))))
    assert len(errs) >= 5
    assert np.median(errs) <= 3.0


def test_orange_ball_and_yellow_goals(settings, field):
    """The thesis's colours: orange ball and yellow goals, through configuration only."""
    from goalie.config import Settings
    from goalie.perception.pipeline import VisionPerception

    from .conftest import Renderer

    s2 = Settings()
    for o in (
        'sim.ball_style="orange"',
        'sim.goal_style="yellow"',
        'vision.ball.style="orange"',
        'vision.posts.colour="yellow"',
    ):
        s2.add_override(o)
    r = Renderer(s2)
    try:
        vp = VisionPerception.from_settings(s2, r.world.field)
        sc = r.scene(Pose2D(-2.3, 0.0, math.pi), FieldXY(-3.6, 0.3), 0.0, 0.2)
        p = vp.step(_frame(sc))
        assert sc.truth.ball is not None and p.balls
        assert math.dist(p.balls[0].pixel, sc.truth.ball.pixel) < 2.0
        posts = [lm for lm in p.landmarks if lm.kind == "post"]
        assert len(posts) >= 1
        for q in posts:
            assert (
                min(math.dist((q.position.x, q.position.y), t.robot_xy) for t in sc.truth.posts)
                < 0.15
            )
    finally:
        r.session.close()


def test_posts_on_a_tilted_image(renderer, vision):
    """The torso rolled by 0.2 rad tilts the image ~11 deg: posts are still found, bases
    within 4 px."""
    import dataclasses

    sim = renderer.session.sim
    from goalie.sim.ground_truth import frame_truth, posture_with_head

    posture = dataclasses.replace(
        posture_with_head(renderer.posture, 0.0, 0.15), torso_roll_rad=0.2
    )
    sim.reset(FieldXY(-1.0, 2.0), Pose2D(-2.3, 0.0, math.pi), posture)
    sim.step(30)
    img = sim.render()
    cam = sim.camera_model()
    truth = frame_truth(renderer.world.field, cam, sim.base_pose, tuple(sim.ball_position()))
    from .conftest import Scene

    s = Scene(img, cam, truth, sim.base_pose)
    up = cam.robot_from_camera.rotation[:, 1]
    assert abs(up[1]) > 0.1  # the image really is tilted
    assert len(truth.posts) == 2
    p = vision.step(_frame(s))
    posts = [lm for lm in p.landmarks if lm.kind == "post"]
    assert len(posts) == 2
    for t in truth.posts:
        best = min(posts, key=lambda q: math.dist((q.position.x, q.position.y), t.robot_xy))
        assert math.dist(best.pixel, t.pixel) < 4.0


def test_a_numeric_failure_inside_a_step_drops_the_frame(renderer, vision, monkeypatch):
    """A NaN deep in a detector (seen once in a dive at the horizon) must not crash the keeper:
    the frame is dropped and counted."""
    import goalie.perception.pipeline as pipeline

    s = renderer.scene(Pose2D(-4.2, 0.0, 0.0), FieldXY(-2.7, 0.3), 0.0, 0.3)

    def broken(*args, **kwargs):
        raise ValueError("cannot convert float NaN to integer")

    monkeypatch.setattr(pipeline, "detect_corners", broken)
    before = vision.rejected["degenerate_geometry"]
    p = vision.step(_frame(s))
    assert p.balls == () and p.landmarks == ()
    assert p.rejected == {"degenerate_geometry": 1}
    assert vision.rejected["degenerate_geometry"] == before + 1


def test_stage_times_add_up_and_leave_the_percepts_alone(random_scenes, vision):
    """Timing a frame's stages (`goalie bench perf`'s `vision_stage_*_ms`) charges every
    stage the upper camera runs and changes nothing of what the frame gives."""
    from goalie.perception.pipeline import StageTimes

    s = next(q for q in random_scenes if q.truth.ball is not None)
    plain = vision.step(_frame(s))
    stages = StageTimes()
    vision.stage_times = stages
    try:
        timed = vision.step(_frame(s))
    finally:
        vision.stage_times = None
    assert timed == plain
    assert {"field", "balls", "posts", "ipm", "corners"} <= set(stages.seconds)
    assert all(t >= 0.0 for t in stages.seconds.values())


def _upper_lower(target_x: float, lower_target_x: float):
    """An upper camera (640x480) 0.5 m up looking at a ground point and a 320x240 lower camera
    below it looking nearer."""
    import dataclasses

    from goalie.geometry.camera import CameraIntrinsics
    from tests.cameras import camera_looking_at

    upper = camera_looking_at((target_x, 0.0), 0.5)
    low = camera_looking_at((lower_target_x, 0.0), 0.45)
    k = CameraIntrinsics(width=320, height=240, fx=275.0, fy=275.0, cx=159.5, cy=119.5)
    return upper, dataclasses.replace(low, intrinsics=k)


def _extraction(rows_px: float):
    from goalie.perception.field_boundary import FieldExtraction

    z = np.zeros((120, 160), np.uint8)
    return FieldExtraction(
        np.full(640, rows_px), np.zeros((0, 2)), z, z, np.zeros((120, 160, 3), np.uint8), 4
    )


def test_lower_view_in_field_only_where_the_upper_boundary_shows_it():
    """The lower camera's far edge projected into the upper image: below the upper boundary,
    the lower camera sees carpet only; above it, beyond the upper image, or a lower camera
    looking above the horizon: not known, its own boundary is extracted."""
    from goalie.perception.field_boundary import lower_view_in_field

    upper, lower = _upper_lower(2.0, 0.6)
    g, ok = lower.pixel_to_ground(np.array([[159.5, 0.0]]))
    assert ok[0]
    v_far = float(upper.project(np.array([[g[0, 0], g[0, 1], 0.0]]))[0][0, 1])
    assert 0.0 < v_far < 480.0
    assert lower_view_in_field(_extraction(v_far - 20.0), upper, lower)
    assert not lower_view_in_field(_extraction(v_far - 2.0), upper, lower)  # within the margin
    assert not lower_view_in_field(_extraction(v_far + 20.0), upper, lower)
    # The upper camera looking far: the lower view's far edge lies below the upper image.
    far_upper, lower = _upper_lower(8.0, 0.3)
    assert not lower_view_in_field(_extraction(0.0), far_upper, lower)
    # A lower camera whose top row looks above the horizon.
    upper, lower_up = _upper_lower(2.0, 30.0)
    assert not lower_view_in_field(_extraction(0.0), upper, lower_up)
