"""The simulated NAO's side of a cycle: a valid actuator answer is applied, bad ones are counted,
no answer by the deadline is a late cycle, a closed socket ends the session (no simulator
needed: the method runs on a stand-in)."""

from __future__ import annotations

import socket
import time
from types import SimpleNamespace

import msgpack

from goalie.port.lola import LolaActuators, LolaStream, encode_actuators
from goalie.port.robot_sim import RobotSim, RobotSimStats, torso_angles


def _stub() -> SimpleNamespace:
    applied: list[LolaActuators] = []
    return SimpleNamespace(stats=RobotSimStats(), apply=applied.append, applied=applied)


def test_answers_bad_answers_late_and_closed() -> None:
    ours, client = socket.socketpair(socket.AF_UNIX, socket.SOCK_STREAM)
    ours.setblocking(False)
    stub = _stub()
    stream = LolaStream()
    good = encode_actuators(LolaActuators((0.1,) * 25, (1.0,) * 25))
    bad = msgpack.unpackb(good)
    bad["Stiffness"] = [float("nan")] * 25
    client.sendall(msgpack.packb(bad) + good)
    assert RobotSim._await_answer(stub, ours, stream, time.perf_counter() + 0.5) is True  # type: ignore[arg-type]
    assert len(stub.applied) == 1 and stub.stats.rejected == {"nan": 1}
    t = time.perf_counter()
    assert RobotSim._await_answer(stub, ours, stream, t + 0.05) is False  # type: ignore[arg-type]
    assert time.perf_counter() - t < 1.0
    client.sendall(b"\xc1garbage")
    RobotSim._await_answer(stub, ours, stream, time.perf_counter() + 0.05)  # type: ignore[arg-type]
    assert stub.stats.rejected["malformed"] == 1
    client.close()
    assert RobotSim._await_answer(stub, ours, stream, time.perf_counter() + 0.5) is None  # type: ignore[arg-type]


def test_torso_angles_of_a_pitched_and_rolled_torso() -> None:
    import numpy as np

    from goalie.geometry.transforms import rot_x, rot_y

    r = rot_y(0.3) @ rot_x(-0.2)
    roll, pitch = torso_angles(np.asarray(r))
    assert abs(roll + 0.2) < 1e-12 and abs(pitch - 0.3) < 1e-12


def test_the_dynamic_nao_obeys_answers_for_its_placement_and_holds_the_stand_otherwise() -> None:
    import numpy as np

    from goalie.config import Settings
    from goalie.geometry.frames import Pose2D
    from goalie.geometry.nao_joints import LOLA_JOINT_INDEX
    from goalie.port.robot_sim import SIM_DYNAMIC_ROBOT_CONFIG
    from goalie.sim.bodies import make_simulator
    from goalie.sim.session import load_world

    s = Settings()
    s.add_override('sim.body="dynamic"')
    w = load_world(s)
    sim = make_simulator(w.field, w.robot, w.sim_params)
    sim.reset(Pose2D(-2.0, 0.0, 0.0), Pose2D(-4.3, 0.0, 0.0), None)
    acks: list[int] = []
    stub = SimpleNamespace(
        sim=sim,
        episode=3,
        stats=RobotSimStats(),
        stiffness=[1.0] * 25,
        commanded=[0.0] * 25,
        robot_config=SIM_DYNAMIC_ROBOT_CONFIG,
        _acknowledged=lambda: acks.append(1),
    )
    stand = sim.controller.stand  # type: ignore[attr-defined]
    knee = LOLA_JOINT_INDEX["LKneePitch"]
    bent = stand.copy()
    bent[knee] += 0.3
    RobotSim._apply_dynamic(stub, LolaActuators(tuple(bent), (0.5,) * 25, sim_episode=2))  # type: ignore[arg-type]
    assert stub.stats.rejected == {"stale_episode": 1} and not acks
    assert stub.commanded[knee] == stand[knee] and stub.stiffness == [1.0] * 25
    RobotSim._apply_dynamic(stub, LolaActuators(tuple(bent), (0.5,) * 25, sim_episode=3))  # type: ignore[arg-type]
    assert acks == [1] and stub.stiffness == [0.5] * 25
    assert sim.body.target[knee] > stand[knee]  # type: ignore[attr-defined]  # on its way
    for _ in range(60):  # 0.2 s standing on the carpet
        RobotSim._apply_dynamic(stub, LolaActuators(tuple(stand), (1.0,) * 25, sim_episode=3))  # type: ignore[arg-type]
        sim.step(1)
    out = RobotSim._dynamic_sensors(stub)  # type: ignore[arg-type]
    assert out.robot_config == SIM_DYNAMIC_ROBOT_CONFIG and out.stiffness == (1.0,) * 25
    # the encoders (with their noise) near the placed stand, the raw accelerometer's sign
    assert np.allclose(out.position[2:], stand[2:], atol=0.05)
    assert out.accelerometer[2] < -9.0 and sum(out.fsr) > 3.0
