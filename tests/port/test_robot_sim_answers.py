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
