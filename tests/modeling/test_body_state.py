"""Keeper-side body estimates from the dynamic body's sensors: tilt, fallen, camera pose."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from goalie.geometry.kinematics import NaoDimensions
from goalie.geometry.nao_joints import LOLA_JOINT_INDEX
from goalie.geometry.nao_model import load_nao_model
from goalie.modeling.body_state import (
    TiltEstimator,
    TiltParams,
    body_state,
    camera_pose,
    is_fallen,
    tilt_from_accel,
)
from goalie.representations.sensor import ImuReading
from goalie.sim.nao_body import NaoBody, SensorNoise, standalone_mjcf

DT = 1.0 / 300.0


def _stand() -> np.ndarray:
    q = np.zeros(25)
    for s in "LR":
        q[LOLA_JOINT_INDEX[f"{s}HipPitch"]] = -0.35
        q[LOLA_JOINT_INDEX[f"{s}KneePitch"]] = 0.84
        q[LOLA_JOINT_INDEX[f"{s}AnklePitch"]] = -0.49
        q[LOLA_JOINT_INDEX[f"{s}ShoulderPitch"]] = 1.57
    q[LOLA_JOINT_INDEX["HeadYaw"]] = 0.4
    q[LOLA_JOINT_INDEX["HeadPitch"]] = 0.3
    return q


def test_tilt_from_accel_and_states() -> None:
    g = 9.81
    assert tilt_from_accel((0.0, 0.0, g)) == pytest.approx((0.0, 0.0))
    r, p = tilt_from_accel((-g * math.sin(0.3), 0.0, g * math.cos(0.3)))
    assert p == pytest.approx(0.3) and r == pytest.approx(0.0)
    tp = TiltParams()
    assert body_state((0.0, 0.0, g), 0.0, 0.0, tp) == "upright"
    assert body_state((g, 0.0, 0.5), 0.0, -1.5, tp) == "fallen_back"
    assert body_state((-g, 0.0, 0.5), 0.0, 1.5, tp) == "fallen_front"
    assert is_fallen(body_state((0.0, -g, 0.3), 1.5, 0.0, tp))
    assert body_state((-5.0, 0.0, 8.0), 0.0, 0.7, tp) == "falling"
    # a jolt of the accelerometer while upright is not a fall
    assert body_state((-7.0, 0.8, 5.0), 0.0, 0.1, tp) == "upright"
    est = TiltEstimator()
    for _ in range(5):
        est.update(ImuReading((0.0, 0.0, 0.0), (0.0, 0.0, g), (0.0, 0.0)), 0.01)
    est.update(ImuReading((0.0, 0.0, 0.0), (-7.0, 0.8, 5.0), (0.0, 0.0)), 0.01)
    assert est.accel_lp[0] > -1.0  # low-passed


def test_camera_pose_and_tilt_match_the_simulated_body(nao: NaoDimensions) -> None:
    nm = load_nao_model()
    m = mujoco.MjModel.from_xml_string(standalone_mjcf(nm, nao, DT))
    d = mujoco.MjData(m)
    body = NaoBody(m, d, nm)
    q = _stand()
    body.place(q)
    rng = np.random.default_rng(3)
    est = TiltEstimator()
    for _ in range(300):
        body.command(q, np.ones(25), DT)
        mujoco.mj_step(m, d)
        roll, pitch = est.update(body.imu(rng, SensorNoise()), DT)
    rot, _ = body.torso_pose()
    true_pitch = math.atan2(-rot[2, 0], rot[2, 2])
    assert pitch == pytest.approx(true_pitch, abs=0.02)
    assert roll == pytest.approx(0.0, abs=0.02)
    enc = tuple(body.joint_positions(rng, SensorNoise()).tolist())
    cam = camera_pose(nm, enc, roll, pitch, nao.upper_camera)
    # the truth: MuJoCo's camera in the frame under the ankles' midpoint, yaw removed
    la, ra = d.xpos[m.body("LFoot").id], d.xpos[m.body("RFoot").id]
    mid = (la + ra) / 2
    yaw = math.atan2(rot[1, 0], rot[0, 0])
    c, s = math.cos(yaw), math.sin(yaw)
    world_from_robot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    cid = m.camera("head_cam").id
    true_pos = world_from_robot.T @ (d.cam_xpos[cid] - np.array([mid[0], mid[1], 0.0]))
    assert cam.translation == pytest.approx(true_pos, abs=0.01)
    optical = np.array(d.cam_xmat[cid]).reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
    true_rot = world_from_robot.T @ optical
    err = np.arccos(np.clip((np.trace(cam.rotation.T @ true_rot) - 1) / 2, -1, 1))
    assert err < 0.03
