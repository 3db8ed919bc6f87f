"""The rendered head-camera image agrees with the camera model it carries."""

import numpy as np
import pytest

from goalie.geometry.frames import FieldXY, Pose2D
from goalie.geometry.kinematics import camera_model
from goalie.sim.session import KeeperSession, camera_rig_world


@pytest.fixture(scope="module")
def session(settings):
    s = KeeperSession(camera_rig_world(settings))  # frames at exactly the poses set
    yield s
    s.close()


def _ball_centroid(img):
    # The ball is the only black-and-white blob inside the green: find its dark and white pixels
    # that are not green, near the expected spot.
    r, g, b = img[..., 0].astype(int), img[..., 1].astype(int), img[..., 2].astype(int)
    not_green = (g - np.maximum(r, b)) < 30
    return not_green


def test_rendered_ball_is_where_the_model_projects_it(session):
    sim = session.sim
    sim.reset(FieldXY(-2.5, 0.4), Pose2D(-4.25, 0.0, 0.0), session.agent.initial_posture())
    sim.step(60)
    img = sim.render()
    assert img.shape == (480, 640, 3) and img.dtype == np.uint8
    cam = sim.camera_model()
    b = sim.ball_position()
    uv, front = cam.project(np.array([[b[0] + 4.25, b[1], b[2]]]))
    assert front[0]
    u, v = uv[0]
    mask = _ball_centroid(img)
    r = 25
    win = mask[int(v) - r : int(v) + r, int(u) - r : int(u) + r]
    ys, xs = np.nonzero(win)
    assert len(xs) > 30
    cu, cv = xs.mean() + int(u) - r, ys.mean() + int(v) - r
    assert abs(cu - u) < 1.5 and abs(cv - v) < 1.5


def test_sim_camera_pose_matches_nao_kinematics(session, nao):
    sim = session.sim
    sim.reset(FieldXY(-2.5, 0.0), Pose2D(-4.25, 0.0, 0.0), session.agent.initial_posture())
    sim.step(60)
    yaw, pitch = sim.joint_angle("head_yaw"), sim.joint_angle("head_pitch")
    knee = session.agent.motion.params.stand_knee_rad
    kin = camera_model(nao, nao.torso_height(knee), yaw, pitch)
    simcam = sim.camera_model()
    assert np.allclose(kin.position, simcam.position, atol=5e-3)
    assert np.allclose(kin.robot_from_camera.rotation, simcam.robot_from_camera.rotation, atol=1e-2)


def test_random_view_is_seeded_and_its_truth_is_the_simulators(session):
    """`render_random_view`: the same seed gives the same frame; the keeper stands at the drawn
    pose, and the truth's ball is where the camera model projects the simulator's ball."""
    from goalie.sim.ground_truth import render_random_view

    sim, posture = session.sim, session.agent.initial_posture()
    a, b, c = (render_random_view(sim, posture, np.random.default_rng(s)) for s in (5, 5, 6))
    assert a.image.shape == (480, 640, 3)
    assert np.array_equal(a.image, b.image) and a.pose == b.pose
    assert c.pose != a.pose and not np.array_equal(c.image, a.image)
    assert c.pose == sim.base_pose  # the last view left the keeper where it was drawn
    tb = c.truth.ball  # seed 6 puts the ball in view
    assert tb is not None
    bx, by, bz = sim.ball_position()
    rel = c.pose.to_robot(FieldXY(bx, by))
    uv, front = c.camera.project(np.array([[rel.x, rel.y, bz]]))
    assert front[0]
    assert np.allclose(tb.pixel, uv[0], atol=1e-6)


def test_truth_counts_the_ball_only_where_the_rendered_frame_shows_it(session, field):
    """The truth's visibility is the rendered frame's: a ball straight behind a goal post
    (which the truth's robot cylinders know nothing of) is not counted; beside it, it is."""
    from goalie.sim.ground_truth import frame_truth, posture_with_head, rendered_ball_visibility

    sim = session.sim
    post = next(p for p in field.goal_posts if p.base.x < 0)
    keeper = Pose2D(post.base.x + 2.0, post.base.y, np.pi)
    posture = posture_with_head(session.agent.initial_posture(), 0.0, 0.35)

    def counted(ball_y: float) -> bool:
        sim.reset(FieldXY(post.base.x - 0.25, ball_y), keeper, posture)
        sim.step(30)
        cam = sim.camera_model()
        t = frame_truth(
            field,
            cam,
            sim.base_pose,
            tuple(sim.ball_position()),
            ball_visible=rendered_ball_visibility(sim, False),
        )
        assert t.ball is not None and cam.in_image(np.array([t.ball.pixel]), 20.0)[0]
        return t.ball.counted

    assert not counted(post.base.y)
    assert counted(post.base.y + 0.5)
