"""In the realistic world the dynamic NAO's camera pose is what the robot computes: forward
kinematics of its noisy encoders on its IMU's tilt estimate, as behind LoLA, not the
simulator's pose with drawn errors."""

from __future__ import annotations

import numpy as np

from goalie.config import Settings
from goalie.geometry.frames import FieldXY, Pose2D
from goalie.geometry.nao_model import load_nao_model
from goalie.modeling.body_state import camera_pose
from goalie.sim.episode import SimPort
from goalie.sim.nao_camera import NaoCameras
from goalie.sim.pose_estimate import PoseErrors
from goalie.sim.session import KeeperSession, load_world
from goalie.sim.shots import ShotSpec


def test_the_dynamic_nao_sees_with_its_own_kinematics() -> None:
    s = Settings()
    s.add_override('sim.body="dynamic"')
    s.add_override('sim.world="realistic"')
    w = load_world(s)
    ks = KeeperSession(w)
    sim = ks.sim
    start = Pose2D(w.field.own_goal_line_x + 0.25, 0.0, 0.0)
    shot = ShotSpec(FieldXY(-2.0, 0.0), FieldXY(-4.5, 0.0), 0.0, 100.0, 5, start)
    ks.agent.reset(start)
    sim.reset(shot.origin, start, ks.agent.initial_posture())
    port = SimPort(sim, np.random.default_rng(0))
    port.begin_episode(shot, True)
    stand = ks.agent.motion.standing_posture()
    dt = w.sim_params.motion_steps * w.sim_params.physics_dt_s
    for _ in range(round(0.5 / dt)):
        port.apply(stand)
        sim.step(w.sim_params.motion_steps)
    port.capture()
    frame = port.sensor_frame(render=True)
    enc, imu = frame.joint_positions_rad, frame.imu
    assert enc is not None and imu is not None and frame.camera is not None
    fk = camera_pose(load_nao_model(), enc, *imu.angles_rad, w.robot.upper_camera)
    got = frame.camera_model.robot_from_camera
    assert np.allclose(got.rotation, fk.rotation) and np.allclose(got.translation, fk.translation)
    # the image carries the pose at its exposure, the same one here (no motion in between)
    assert np.allclose(frame.camera.camera.robot_from_camera.translation, fk.translation)
    # ... close to the true camera, but not it (encoder noise, IMU error, compliance)
    cams = port.cameras
    assert isinstance(cams, NaoCameras)
    true = cams.camera_model(False, PoseErrors(0.0, 0.0, 0.0, 0.0)).robot_from_camera
    dist = float(np.linalg.norm(true.translation - got.translation))
    cos = (float(np.trace(true.rotation.T @ got.rotation)) - 1.0) / 2.0
    angle = float(np.arccos(np.clip(cos, -1.0, 1.0)))
    assert 0.0 < dist < 0.03 and 0.0 < angle < np.radians(3.0), (dist, np.degrees(angle))
    assert abs(frame.joints.head_yaw - enc[0]) < 1e-12
    ks.close()
