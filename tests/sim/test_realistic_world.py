"""The realistic world: seeded generation, the ball's print, the robots, the NAO cameras,
the estimated camera pose, odometry drift and the bad-input errors."""

import dataclasses
import math

import numpy as np
import pytest

from goalie.config import ConfigError, Settings
from goalie.sim import robots as rb
from goalie.sim.nao_camera import auto_exposure, skew_and_blur
from goalie.sim.pose_estimate import PoseErrors, estimated_camera_world
from goalie.sim.realism import (
    WorldParams,
    check_robot_positions,
    draw_episode_world,
    in_pentagon,
    kelvin_rgb,
)

FIELD_HALF, CARPET_HALF, GOAL_Y = (4.5, 3.0), (5.2, 3.7), 0.8


@pytest.fixture(scope="module")
def realistic() -> Settings:
    s = Settings()
    s.add_override('sim.world="realistic"')
    return s


@pytest.fixture(scope="module")
def world_params(realistic: Settings) -> WorldParams:
    return realistic.load(WorldParams, "world")


def _draw(wp: WorldParams, seed: int, n: int = 4):
    return draw_episode_world(
        wp,
        n,
        np.random.default_rng(seed),
        FIELD_HALF,
        CARPET_HALF,
        GOAL_Y,
        ((-4.25, 0.0, 0.6), (-2.0, 0.5, 0.35)),
    )


def test_world_draw_is_seeded_and_keeps_its_ranges(world_params):
    a, b, c = _draw(world_params, 3), _draw(world_params, 3), _draw(world_params, 4)
    assert a == b
    assert a != c
    for w in (a, c):
        lo, hi = world_params.colour_temperature_k
        assert lo <= w.colour_temperature_k <= hi
        assert w.light_dir[2] < 0  # shines down
        for r in w.robots:
            s = r.start
            assert math.dist((s.x, s.y), (-4.25, 0.0)) > 0.6  # off the keeper
            assert math.dist((s.x, s.y), (-2.0, 0.5)) > 0.35  # off the ball
            assert not (abs(s.x) > FIELD_HALF[0] - 0.2 and abs(s.y) < GOAL_Y + 0.25)
        for i, r in enumerate(w.robots):
            for q in w.robots[:i]:
                assert math.dist((r.start.x, r.start.y), (q.start.x, q.start.y)) >= 0.3


def test_colour_temperature_warm_to_cold():
    warm, cold = kelvin_rgb(3000), kelvin_rgb(8000)
    assert warm[0] > warm[2] and cold[2] > cold[0]


def test_ball_print_has_twelve_pentagons_covering_about_a_quarter():
    rng = np.random.default_rng(0)
    d = rng.standard_normal((40000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    frac = float(in_pentagon(d).mean())
    # A truncated icosahedron's pentagons are 28 % of its surface (flat faces); the print on
    # the sphere is close to that.
    assert 0.22 < frac < 0.33
    p = (1 + math.sqrt(5)) / 2
    vertex = np.array([[0.0, 1.0, p]]) / math.hypot(1.0, p)
    face = np.array([[1.0, 1.0, 1.0]]) / math.sqrt(3)  # an icosahedron face centre
    assert in_pentagon(vertex)[0] and not in_pentagon(face)[0]


def test_shooter_toe_meets_the_ball_at_the_kick_and_walks_in_before():
    bx, by, ux, uy, kick = -2.0, 0.5, -0.98, -0.2, 1.0
    n = math.hypot(ux, uy)
    ux, uy = ux / n, uy / n
    at = rb.shooter_state(kick, kick, bx, by, ux, uy)
    parts = rb.robot_parts(at)
    foot_pos, _foot_q = parts[rb.PART_NAMES.index("r_foot")]
    toe = foot_pos[:2] + rb.TOE_X_M * np.array([ux, uy])
    # The toe touches the ball's back (ball radius 0.05 m) at the kick.
    assert math.dist(toe, (bx - 0.05 * ux, by - 0.05 * uy)) < 0.02
    early = rb.shooter_state(0.0, kick, bx, by, ux, uy)
    assert math.dist((early.x, early.y), (bx, by)) > math.dist((at.x, at.y), (bx, by)) + 0.05
    # Backswing: the kicking foot is behind the standing one mid-swing.
    mid = rb.robot_parts(rb.shooter_state(kick - 0.6 * rb.KICK_SWING_S, kick, bx, by, ux, uy))
    r_foot = mid[rb.PART_NAMES.index("r_foot")][0]
    l_foot = mid[rb.PART_NAMES.index("l_foot")][0]
    assert (r_foot[:2] - l_foot[:2]) @ np.array([ux, uy]) < -0.02


def test_fallen_robot_lies_low():
    parts = rb.robot_parts(rb.RobotState(0.0, 0.0, 0.0, "fallen"))
    assert max(p[2] for p, _ in parts) < 0.25
    standing = rb.robot_parts(rb.RobotState(0.0, 0.0, 0.0, "stand"))
    assert standing[0][0][2] > 0.3


def test_robot_parts_are_heading_times_pitch_rotations_of_a_rigid_chain():
    import mujoco

    def rot(q):
        m = np.zeros(9)
        mujoco.mju_quat2Mat(m, np.asarray(q, float))
        return m.reshape(3, 3)

    th = 0.7
    rz = np.array([[math.cos(th), -math.sin(th), 0], [math.sin(th), math.cos(th), 0], [0, 0, 1]])
    walk = rb.RobotState(0.4, -0.2, th, "walk", 1.3)
    parts = rb.robot_parts(walk)
    ahead = rb.robot_parts(rb.RobotState(0.4, -0.2, 0.0, "walk", 1.3))
    for (p, q), (p0, q0) in zip(parts, ahead, strict=True):
        assert abs(np.linalg.norm(q) - 1) < 1e-12
        # Turning the robot turns every part about the base: position and orientation.
        assert np.allclose(p - (0.4, -0.2, 0), rz @ (p0 - (0.4, -0.2, 0)), atol=1e-12)
        assert np.allclose(rot(q), rz @ rot(q0), atol=1e-12)
        r0 = rot(q0)  # a pitch about y only: y stays y
        assert np.allclose(r0[:, 1], (0, 1, 0), atol=1e-12)
    # The shin hangs from the knee along its -z: thigh end = shin start.
    hip, knee = parts[rb.PART_NAMES.index("l_thigh")], parts[rb.PART_NAMES.index("l_shin")]
    assert np.allclose(hip[0] + rot(hip[1]) @ (0, 0, -rb.THIGH_M), knee[0], atol=1e-12)


def test_bad_robot_placement_and_ranges_are_one_clear_error(world_params):
    with pytest.raises(ConfigError, match="inside robot 0"):
        check_robot_positions(((0.0, 0.0), (0.1, 0.0)), FIELD_HALF, GOAL_Y, CARPET_HALF)
    with pytest.raises(ConfigError, match="inside a goal"):
        check_robot_positions(((-4.7, 0.2),), FIELD_HALF, GOAL_Y, CARPET_HALF)
    with pytest.raises(ConfigError, match="light_intensity"):
        dataclasses.replace(world_params, light_intensity=(0.5, 5.0))
    with pytest.raises(ConfigError, match="not found"):
        dataclasses.replace(world_params, ball_texture_file="/nonexistent/ball.png")


def test_bad_world_settings_fail_before_the_run(capsys, tmp_path):
    from goalie.cli import main

    bad = tmp_path / "ball.png"
    bad.write_bytes(b"not an image")
    for opt, msg in (
        ("world.robot_positions=[[-4.6, 0.0]]", "inside a goal"),
        ("world.light_intensity=[0.1, 0.5]", "light_intensity"),
        (f'world.ball_texture_file="{bad}"', "not a readable image"),
        ("sim.robots=7", "sim.robots"),
    ):
        code = main(["bench", "vision", "--frames", "1", "--world", "realistic", "--set", opt])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 2
        assert len(err) == 1 and msg in err[0]


def test_rolling_shutter_skews_rows_and_blur_follows_the_motion():
    img = np.zeros((120, 160, 3), np.float32)
    img[:, 78:82] = 255.0  # a vertical bar
    still = skew_and_blur(img, (0.0, 0.0), 150.0, 150.0, 0.037, 0.0)
    assert np.array_equal(still, img)
    turned = skew_and_blur(img, (0.0, 2.0), 150.0, 150.0, 0.037, 0.0)
    top = float(np.argmax(turned[2, :, 0]))
    bottom = float(np.argmax(turned[-3, :, 0]))
    # Turning about the optical y axis moves the scene left in later rows by fx w T.
    assert bottom < top
    assert abs((top - bottom) - 150.0 * 2.0 * 0.037 * (115 / 120)) < 2.5
    blurred = skew_and_blur(img, (0.0, 2.0), 150.0, 150.0, 0.0, 0.02)
    assert (blurred[60, :, 0] > 10).sum() > (img[60, :, 0] > 10).sum() + 3
    assert np.allclose(blurred[:, :, 0].sum(), img[:, :, 0].sum(), rtol=0.02)


def test_auto_exposure_converges_towards_its_target():
    g = 1.0
    scene = 0.8  # a bright scene: mean luma 0.8 at gain 1
    for _ in range(60):
        g = auto_exposure(g, scene * g, 0.45, 0.15)
    assert abs(scene * g - 0.45) < 0.01


def test_estimated_pose_moves_the_camera_by_the_errors():
    rot, pos = np.eye(3), np.array([0.05, 0.0, 0.5])
    head, neck, torso = np.array([0.0, 0.0, 0.45]), np.array([0.0, 0.0, 0.44]), np.zeros(3)
    args = (rot, pos, head, np.array([0.0, 1.0, 0.0]), neck, np.array([0.0, 0.0, 1.0]))
    r0, p0 = estimated_camera_world(*args, torso, np.eye(3), PoseErrors(0, 0, 0, 0))
    assert np.allclose(r0, rot) and np.allclose(p0, pos)
    r1, _p1 = estimated_camera_world(*args, torso, np.eye(3), PoseErrors(0.0, 0.01, 0.0, 0.0))
    ang = math.acos((np.trace(r1.T @ rot) - 1) / 2)
    assert abs(ang - 0.01) < 1e-9
    _r2, p2 = estimated_camera_world(*args, torso, np.eye(3), PoseErrors(0.0, 0.0, 0.0, 0.02))
    # A torso pitch error tilts the camera about the torso origin: it moves by 0.5 m * 0.02.
    assert abs(np.linalg.norm(p2 - pos) - 0.02 * np.linalg.norm(pos)) < 1e-3


@pytest.fixture(scope="module")
def session(realistic):
    from goalie.sim.session import KeeperSession, load_world

    s = KeeperSession(load_world(realistic))
    yield s
    s.close()


@pytest.fixture(scope="module")
def rig(realistic):
    from goalie.sim.session import KeeperSession, camera_rig_world

    s = KeeperSession(camera_rig_world(realistic))
    yield s
    s.close()


def test_realistic_frames_are_seeded_yuyv_with_an_estimated_pose(rig):
    from goalie.sim.ground_truth import render_random_view

    sim, posture = rig.sim, rig.agent.initial_posture()
    a, b = (render_random_view(sim, posture, np.random.default_rng(7)) for _ in range(2))
    assert a.frame is not None and b.frame is not None
    assert a.frame.encoding == "yuyv" and a.frame.image.shape == (480, 640, 2)
    assert np.array_equal(a.frame.image, b.frame.image)  # same seed, same frame
    c = render_random_view(sim, posture, np.random.default_rng(8))
    assert c.frame is not None and not np.array_equal(c.frame.image, a.frame.image)
    est, true = a.frame.camera.robot_from_camera, a.camera.robot_from_camera
    ang = math.acos(min(1.0, (np.trace(est.rotation.T @ true.rotation) - 1) / 2))
    assert 0.0 < ang < 0.05  # not the simulator's pose, but close to it


class _Enough(Exception):
    pass


def _first_frames(session, shot, n):
    frames = []

    def grab(frame, rec):
        frames.append(frame)
        if len(frames) == n:
            raise _Enough

    with pytest.raises(_Enough):
        session.run(shot, render=True, on_cycle=grab)
    return frames


def test_episode_delivers_late_yuyv_frames_from_both_cameras(session):
    from goalie.geometry.frames import FieldXY
    from goalie.sim.episode import SimPort
    from goalie.sim.shots import ShotSpec

    sim = session.sim
    shot = ShotSpec(FieldXY(-2.5, 0.3), FieldXY(-4.5, 0.0), 1.5, 1.0, 11)
    default = _first_frames(session, shot, 6)[5]
    vision = session.agent.perception  # rendered episodes run the vision
    assert vision.NAME == "vision"
    reads = vision.reads_lower_camera  # the default detector reads both cameras
    assert reads and default.lower_camera is not None
    # A vision that reads the upper image only: the lower one is not rendered for it ...
    vision.reads_lower_camera = False
    try:
        only_upper = _first_frames(session, shot, 6)[5]
        assert only_upper.camera is not None and only_upper.lower_camera is None
        # ... and a perception that reads it gets both, the upper image unchanged (each
        # sensor's noise has its own random stream).
        vision.reads_lower_camera = True
        f = _first_frames(session, shot, 6)[5]
    finally:
        vision.reads_lower_camera = reads
    assert f.camera is not None and f.lower_camera is not None
    assert f.camera.encoding == "yuyv" and f.lower_camera.image.shape == (240, 320, 2)
    assert np.array_equal(f.camera.image, only_upper.camera.image)
    lat = session.world.world_params.image_latency_ticks
    tick = sim.params.motion_steps * sim.params.physics_dt_s
    assert abs((f.time_s - f.camera.time_s) - lat * tick) < 1e-6
    assert session.sim.scene is not None and session.sim.scene.world is not None
    assert isinstance(SimPort, type)


def test_odometry_drift_turns_the_odometry_while_walking_straight(session):
    from goalie.geometry.frames import FieldXY, Pose2D
    from goalie.sim.episode import SimPort
    from goalie.sim.shots import ShotSpec

    port = SimPort(session.sim, np.random.default_rng(0))
    shot = ShotSpec(FieldXY(-2.5, 0.3), FieldXY(-4.5, 0.0), 1.5, 1.0, 3)
    session.sim.reset(shot.origin, shot.keeper_start, session.agent.initial_posture())
    port.begin_episode(shot, True)
    assert port.drift_rad_per_m != 0.0
    post = session.agent.initial_posture()
    step = dataclasses.replace(post, base_delta=Pose2D(0.01, 0.0, 0.0))
    # odometry is the command's base motion, or on the dynamic body its walk's steps
    layer = session.sim.joint_layer()
    walked = 0.0
    for _ in range(100):
        port.apply(step)
        own = None if layer is None else layer.odometry_step
        d = step.base_delta if own is None else own
        walked += math.hypot(d.x, d.y)
    assert walked > 0.05
    assert abs(port.odometry.theta - port.drift_rad_per_m * walked) < 1e-9
    dist = math.hypot(port.odometry.x, port.odometry.y)
    assert abs(dist - walked * (1 + port.scale_error)) < 0.01 * walked
