"""The robot port's keeper side without a simulator: the motion thread against a scripted LoLA
(socketpair), the motion history ring, the camera pose at exposure, the puppet mapping."""

from __future__ import annotations

import math
import multiprocessing as mp
import socket
import threading
import time
from dataclasses import replace

import msgpack
import numpy as np
import pytest

from goalie.config import Settings
from goalie.geometry.camera import CameraIntrinsics
from goalie.geometry.frames import Pose2D
from goalie.geometry.kinematics import NaoDimensions, camera_model
from goalie.geometry.nao_joints import LOLA_JOINT_INDEX
from goalie.motion.engine import MotionEngine, MotionParams
from goalie.port import puppet
from goalie.port.client import (
    HistoryRing,
    MotionSample,
    MotionSide,
    RunStats,
    RuntimeParams,
    camera_at,
    sample_at,
    summary,
)
from goalie.port.lola import LolaStream, decode_actuators, default_sensors, encode_sensors
from goalie.representations.behavior import HeadRequest, MotionRequest, WalkRequest
from goalie.representations.motion import MotionStatus


def _sample(t: float, yaw: float, odo_x: float, episode: int = 0) -> MotionSample:
    return MotionSample(
        t,
        episode,
        (yaw, 0.2),
        (0.0, 0.05),
        (0.0, 0.0, 0.32),
        Pose2D(odo_x, 0, 0),
        False,
        default_sensors(),
    )


def test_sample_at_interpolates_between_cycles() -> None:
    h = [_sample(1.0, 0.0, 0.0), _sample(1.012, 0.12, 0.012)]
    s, inside = sample_at(h, 1.006)
    assert inside and s.head[0] == pytest.approx(0.06) and s.odometry.x == pytest.approx(0.006)
    s, inside = sample_at(h, 2.0)
    assert not inside and s.head[0] == 0.12


def test_camera_at_matches_the_kinematic_model_upright() -> None:
    dims = Settings().load(NaoDimensions, "robot")
    uc = dims.upper_camera
    k = CameraIntrinsics.from_fov(uc.width, uc.height, uc.vfov_rad)
    s = replace(_sample(0.0, 0.3, 0.0), angles=(0.0, 0.1))
    got = camera_at(dims, s, True, k).robot_from_camera
    want = camera_model(dims, 0.32, 0.3, 0.2, 0.1, True, k).robot_from_camera
    assert np.allclose(got.rotation, want.rotation) and np.allclose(
        got.translation, want.translation
    )


def test_history_ring_round_trip_and_wrap() -> None:
    ring = HistoryRing(mp.get_context("spawn"), slots=8)
    st = MotionStatus("dive_left", 0.25, False, True)
    for i in range(20):
        ring.write(_sample(float(i), 0.01 * i, 0.1 * i, episode=3), st)
    got = ring.read()
    assert [m.t for m, _ in got] == [float(i) for i in range(13, 20)]
    m, s = got[-1]
    assert m.episode == 3 and m.head[0] == pytest.approx(0.19) and s == st
    assert m.sensors.position == default_sensors().position
    assert len(ring.read(2)) == 2


def test_puppet_mapping_round_trip() -> None:
    joints = (("l_knee", 1.0), ("l_shoulder_pitch", -0.5), ("head_yaw", 0.3))
    lola = puppet.to_lola(joints, puppet.default_positions())
    assert lola[LOLA_JOINT_INDEX["LKneePitch"]] == 1.0
    assert lola[LOLA_JOINT_INDEX["LShoulderPitch"]] == pytest.approx(math.pi / 2 - 0.5)
    assert lola[LOLA_JOINT_INDEX["LElbowRoll"]] == puppet.UNMAPPED_DEFAULTS["LElbowRoll"]
    back = dict(puppet.from_lola(lola))
    assert back["l_shoulder_pitch"] == pytest.approx(-0.5) and back["head_yaw"] == 0.3


class _NoPipe:
    def __init__(self, msgs: list[tuple[object, ...]]) -> None:
        self.msgs = msgs

    def poll(self, timeout: float = 0.0) -> bool:
        return bool(self.msgs)

    def recv(self) -> tuple[object, ...]:
        return self.msgs.pop(0)


def test_motion_loop_answers_drops_bad_messages_and_ends_when_lola_closes() -> None:
    ours, lola = socket.socketpair(socket.AF_UNIX, socket.SOCK_STREAM)
    side = MotionSide(Settings(), "unused", RuntimeParams(stale_s=0.05))
    ring = HistoryRing(mp.get_context("spawn"))
    good = encode_sensors(default_sensors())
    bad_map = msgpack.unpackb(good)
    bad_map["Angles"] = [float("nan"), 0.0]
    del_map = msgpack.unpackb(good)
    del del_map["Gyroscope"]
    wrong = msgpack.unpackb(good)
    wrong["Position"] = "x"
    # A request that is already too old: the body must stand.
    pipe = _NoPipe([("request", time.monotonic() - 1.0, MotionRequest("walk"), HeadRequest(0, 0))])
    th = threading.Thread(target=side.motion_loop, args=(ours, ring, pipe), daemon=True)
    th.start()
    answers = []
    stream = LolaStream()
    lola.settimeout(2.0)
    for msg in (
        good,
        msgpack.packb(bad_map),
        good,
        msgpack.packb(del_map),
        msgpack.packb(wrong),
        good,
    ):
        lola.sendall(msg)
        if msg is good:
            data = b""
            while not (objs := stream.feed(data)):
                data = lola.recv(65536)
            answers += objs
        else:
            time.sleep(0.02)
    lola.sendall(good[:400])  # a truncated message, then LoLA goes away
    time.sleep(0.05)
    lola.close()
    th.join(timeout=3.0)
    assert not th.is_alive()  # the socket closing ends the loop, no hang
    assert len(answers) == 3
    a = decode_actuators(msgpack.packb(answers[-1]))
    # a NAO's body (not the simulator's puppet): the joint-space layer's stand, no sim keys
    assert len(a.position) == 25 and a.sim_body is None and a.sim_episode is None
    assert _body_of(a.position) == pytest.approx(_body_of(side.joints.stand), abs=1e-5)
    legs = [LOLA_JOINT_INDEX[j] for j in ("LKneePitch", "RKneePitch", "LAnklePitch")]
    arms = [LOLA_JOINT_INDEX[j] for j in ("LShoulderPitch", "RElbowRoll")]
    assert all(a.stiffness[i] == 1.0 for i in legs) and all(a.stiffness[i] < 1.0 for i in arms)
    st = side.stats
    assert st.lola_cycles == 3 and st.rejected == {"nan": 1, "missing_key": 1, "wrong_type": 1}
    assert st.events["lola_socket_closed"] == 1
    assert side.motion.request.kind == "stand" and st.stood_stale == 1
    assert len(ring.read()) == 3
    st.t_start, st.t_end = 0.0, 1.0
    out = summary(st, {})
    assert out["lola_cycles"] == 3 and out["motion_jitter_p99_ms"] >= 0.0


def test_the_run_summary_has_the_motion_threads_and_cognitions_figures() -> None:
    """`goalie run --backend lola --json`: LoLA's counts and jitter from the motion thread,
    cognition's rate from its first frame on and the scoreboard over the run from cognition."""
    st = RunStats(lola_cycles=1000, lola_late=4, t_start=10.0, t_end=22.0)
    st.intervals_ms = [12.0] * 98 + [15.0, 9.0]
    cognition = {
        "cognition_cycles": 50,
        "active_ms": 5000,  # its first frame came 7 s into the 12 s run
        "startup_ms": 7000,
        "camera_timeouts": 2,
        "tally_first": (3, 1, 2),  # robot-sim's shots, saves, goals at the first frame
        "tally": (13, 7, 5),
        "decision_latency_s": {"p10": 0.12, "p50": 0.15, "p90": 0.21},
    }
    out = summary(st, cognition)
    assert out["lola_cycles"] == 1000 and out["lola_late"] == 4
    assert out["lola_in_time_fraction"] == pytest.approx(0.996)
    assert out["motion_jitter_p99_ms"] == pytest.approx(3.0, abs=0.01)
    assert out["motion_jitter_p50_ms"] == 0.0
    assert out["cognition_hz"] == pytest.approx(10.0) and out["cognition_cycles"] == 50
    assert out["cognition_startup_s"] == 7.0 and out["camera_timeouts"] == 2
    assert (out["shots"], out["saves"], out["goals"]) == (10, 6, 3)
    assert out["duration_s"] == pytest.approx(12.0)
    assert out["decision_latency_s"] == {"p10": 0.12, "p50": 0.15, "p90": 0.21}
    # a cognition that never ran (or a robot's, with no scoreboard): zeros, not errors
    none = summary(st, {})
    assert none["cognition_hz"] == 0.0 and (none["shots"], none["saves"], none["goals"]) == (
        0,
        0,
        0,
    )


def _body_of(q: object) -> list[float]:
    """The joints below the head (the head follows the head request)."""
    return [float(v) for v in list(q)[2:]]  # type: ignore[call-overload]


def _answers(
    side: MotionSide,
    sensors: bytes,
    n: int,
    ring: HistoryRing | None = None,
    pipe: _NoPipe | None = None,
) -> list[object]:
    """Run the motion loop for `n` sensor messages; its answers."""
    ours, lola = socket.socketpair(socket.AF_UNIX, socket.SOCK_STREAM)
    ring = ring if ring is not None else HistoryRing(mp.get_context("spawn"))
    pipe = pipe if pipe is not None else _NoPipe([])
    th = threading.Thread(target=side.motion_loop, args=(ours, ring, pipe), daemon=True)
    th.start()
    stream = LolaStream()
    lola.settimeout(2.0)
    out: list[object] = []
    for _ in range(n):
        lola.sendall(sensors)
        data = b""
        while not (objs := stream.feed(data)):
            data = lola.recv(65536)
        out += objs
    lola.close()
    th.join(timeout=3.0)
    assert not th.is_alive()
    return out


def test_the_puppet_gets_its_body_key_and_a_simulated_nao_only_its_placement() -> None:
    from goalie.port.robot_sim import SIM_DYNAMIC_ROBOT_CONFIG, SIM_ROBOT_CONFIG

    side = MotionSide(Settings(), "unused", RuntimeParams())
    a = decode_actuators(
        msgpack.packb(_answers(side, encode_sensors(default_sensors(SIM_ROBOT_CONFIG)), 2)[-1])
    )
    assert a.sim_body is not None and a.sim_episode is None and a.stiffness == (1.0,) * 25
    side = MotionSide(Settings(), "unused", RuntimeParams())
    side.episode_done = 4
    msg = encode_sensors(default_sensors(SIM_DYNAMIC_ROBOT_CONFIG))
    a = decode_actuators(msgpack.packb(_answers(side, msg, 2)[-1]))
    assert a.sim_body is None and a.sim_episode == 4
    assert _body_of(a.position) == pytest.approx(_body_of(side.joints.stand), abs=1e-5)


def test_a_naos_motion_status_and_odometry_follow_its_joint_layers_kick() -> None:
    """On a NAO (not the puppet) the status cognition reads from the ring is the joint layer's:
    'kick' for the whole joint kick (1.48 s), not the keyframe kick's 0.84 s, and odometry
    without the keyframe kick's 8 cm step (a standing kick does not step)."""
    side = MotionSide(Settings(), "unused", RuntimeParams(stale_s=60.0))
    ring = HistoryRing(mp.get_context("spawn"), slots=512)
    pipe = _NoPipe([("request", time.monotonic(), MotionRequest("kick"), HeadRequest(0, 0.3))])
    kick_s = side.joints.motions["kick"].duration_s
    n = round((kick_s + 0.2) / 0.012)  # LoLA cycles of 12 ms
    _answers(side, encode_sensors(default_sensors()), n, ring, pipe)
    got = ring.read()
    assert len(got) == n
    kicking = [st.active == "kick" and not st.done for _, st in got]
    first_after = kicking.index(False)
    assert first_after == pytest.approx(kick_s / 0.012, abs=1.5)  # within one cycle of its end
    assert not any(kicking[first_after:])
    assert all(m.odometry == Pose2D(0.0, 0.0, 0.0) for m, _ in got)


def test_camera_at_from_the_joints_is_the_forward_kinematics_with_the_sampled_head() -> None:
    from goalie.geometry.nao_model import load_nao_model
    from goalie.modeling.body_state import camera_pose

    dims = Settings().load(NaoDimensions, "robot")
    uc = dims.upper_camera
    k = CameraIntrinsics.from_fov(uc.width, uc.height, uc.vfov_rad)
    nm = load_nao_model()
    side = MotionSide(Settings(), "unused", RuntimeParams())
    stand = side.joints.stand.tolist()
    sensors = replace(default_sensors(), position=tuple(stand))
    s = replace(_sample(0.0, 0.3, 0.0), angles=(0.02, 0.1), sensors=sensors, joint_kinematics=True)
    got = camera_at(dims, s, True, k, nm).robot_from_camera
    q = list(stand)
    q[LOLA_JOINT_INDEX["HeadYaw"]], q[LOLA_JOINT_INDEX["HeadPitch"]] = 0.3, 0.2
    want = camera_pose(nm, tuple(q), 0.02, 0.1, uc)
    assert np.allclose(got.rotation, want.rotation) and np.allclose(
        got.translation, want.translation
    )
    # standing, the upper camera is about a NAO's head height (FACTS: ~0.5 m)
    assert 0.4 < got.translation[2] < 0.6
    with pytest.raises(ValueError, match="body model"):
        camera_at(dims, s, True, k)


def test_the_motion_thread_walks_with_the_limits_of_the_body_lola_names() -> None:
    """`motion.walk_limits = "auto"` is the joint walk's on a NAO (as the in-process keeper of the
    dynamic body has it) and the puppet's own on the puppet: a request of 0.5 m/s ahead and
    0.1 m/s aside keeps its direction on a NAO (the joint walk scales the translation as a
    whole), and is clipped speed by speed on the puppet (0.25 ahead, 0.1 aside)."""
    from goalie.port.robot_sim import SIM_DYNAMIC_ROBOT_CONFIG, SIM_ROBOT_CONFIG

    req = (
        "request",
        time.monotonic(),
        MotionRequest("walk", WalkRequest(0.5, 0.1)),
        HeadRequest(0.0, 0.3),
    )
    ratios = {}
    for name, config in (("nao", SIM_DYNAMIC_ROBOT_CONFIG), ("puppet", SIM_ROBOT_CONFIG)):
        side = MotionSide(Settings(), "unused", RuntimeParams(stale_s=60.0))
        assert side.motion.params.walk_limits == "auto"
        _answers(side, encode_sensors(default_sensors(config)), 3, pipe=_NoPipe([req]))
        tx, ty, _ = side.motion._walk_goal
        ratios[name] = (side.motion.params.walk_limits, ty / tx)
    assert ratios["nao"][0] == "joint_walk" and ratios["nao"][1] == pytest.approx(0.2)
    p = Settings().load(MotionParams, MotionEngine.NAME)
    assert ratios["puppet"][0] == "own"
    assert ratios["puppet"][1] == pytest.approx(0.1 / p.max_vx_m_s)
