"""Late LoLA cycles, injected: a motion thread that answers only some of the sensor messages (a
loaded host), and an answer that comes after its cycle's deadline. The body is robot-sim's
dynamic NAO, driven in lockstep (`RobotSim.lockstep`: no socket, no clock), so the same cycles
are late in every run."""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import socket
import tempfile
import threading
from collections.abc import Iterator
from dataclasses import replace

import numpy as np
import pytest

from goalie.config import Settings
from goalie.port.client import HistoryRing, MotionSide, RuntimeParams
from goalie.port.lola import (
    CYCLE_S,
    LolaActuators,
    LolaSensors,
    LolaStream,
    decode_sensors,
    default_sensors,
    encode_actuators,
    encode_sensors,
)
from goalie.port.robot_sim import SIM_DYNAMIC_ROBOT_CONFIG, RobotSim
from goalie.representations.behavior import HeadRequest, MotionRequest, WalkRequest
from goalie.sim.session import load_world
from goalie.sim.shots import ShotSpec, iter_random_shots


class _Pipe:
    """Cognition's end of the pipe, scripted."""

    def __init__(self) -> None:
        self.msgs: list[tuple[object, ...]] = []

    def poll(self, timeout: float = 0.0) -> bool:
        return bool(self.msgs)

    def recv(self) -> tuple[object, ...]:
        return self.msgs.pop(0)


class _NoShot(RobotSim):
    """robot-sim's first placement with the kick put off: the body alone on the field."""

    def _shot_source(self) -> Iterator[ShotSpec]:
        return (replace(s, rest_s=1e6) for s in iter_random_shots(self.world.field, self.seed))


def _robot_sim(body: str = "dynamic") -> RobotSim:
    s = Settings()
    s.add_override(f'sim.body="{body}"')
    s.add_override('sim.world="clean"')
    d = tempfile.mkdtemp()
    return _NoShot(load_world(s), os.path.join(d, "robocup"), seed=0, cameras=False)


def _walk_answering_every(
    every: int, catch_up_cycles: int, cycles: int = 550, late: range = range(150, 450)
) -> tuple[list[tuple[float, str]], MotionSide]:
    """The keeper walking forward at 0.15 m/s on robot-sim's dynamic NAO; within `late` its
    motion thread answers one sensor message in `every` (the others pile up and come with the
    next). Per cycle: the torso's z axis up (1 upright) and what the joint layer plays."""
    rs = _robot_sim()
    side = MotionSide(Settings(), "unused", RuntimeParams(catch_up_cycles=catch_up_cycles))
    pipe = _Pipe()
    ring = HistoryRing(mp.get_context("spawn"), slots=8)
    answer: LolaActuators | None = None
    waiting: list[LolaSensors] = []
    out = []
    try:
        for k in range(cycles):
            s = decode_sensors(encode_sensors(rs.lockstep(answer)))  # float32, as on the wire
            answer = None
            if k == 0:
                pipe.msgs.append(("reset", rs.episode))
            t = k * CYCLE_S
            if k % 6 == 0:  # cognition: a fresh request every 72 ms, walking after 0.5 s
                req = MotionRequest("walk", WalkRequest(0.15)) if k >= 40 else MotionRequest()
                pipe.msgs.append(("request", t, req, HeadRequest(0.0, 0.3)))
            waiting.append(s)
            if k not in late or k % every == 0:
                answer = side.answer(waiting, t, pipe)
                side.record(t, waiting[-1], answer, ring)
                waiting = []
            up, _ = rs.sim.torso_up_and_height()
            out.append((up, side.joints.playing))
    finally:
        rs.close()
    return out, side


@pytest.mark.slow
def test_a_motion_thread_answering_one_cycle_in_three_keeps_the_walk_on_its_feet() -> None:
    """The motions advance by the cycles since the last answer: the walk keeps its timing."""
    trace, side = _walk_answering_every(3, RuntimeParams().catch_up_cycles)
    assert min(up for up, _ in trace) > 0.9
    assert side.joints.protections == 0 and side.joints.state == "upright"
    assert side.stats.lola_late == 200  # two of every three cycles of the 300 unanswered


@pytest.mark.slow
def test_the_fall_detector_sees_a_fall_at_any_answer_rate() -> None:
    """Ticked 12 ms an answer (the old timing), the walk at a third of its pace tips the body
    over sideways: the fall detector, fed every cycle's IMU reading, starts fall protection
    while the torso is still well up (it saw a third of the roll before: protection came with
    the body on the ground)."""
    trace, side = _walk_answering_every(3, catch_up_cycles=1)
    assert min(up for up, _ in trace) < 0.5  # it falls
    first = next(i for i, (_, playing) in enumerate(trace) if playing == "fall_protect")
    assert trace[first][0] > 0.6 and side.joints.protections == 1
    assert side.stats.fall_protections == 1  # in the run's JSON


def test_readings_not_answered_still_reach_the_tilt_estimate_and_time_runs_by_cycles() -> None:
    """Three sensor messages answered together leave the joint layer where three answers one
    by one leave it: the same tilt (every gyro reading integrated), the same walk phase."""
    base = default_sensors(SIM_DYNAMIC_ROBOT_CONFIG)
    rolling = [replace(base, gyroscope=(0.4 * (i + 1), 0.1, 0.0)) for i in range(3)]
    walk = ("request", 0.0, MotionRequest("walk", WalkRequest(0.1)), HeadRequest(0.0, 0.3))

    def side_after(batches: list[list[LolaSensors]]) -> MotionSide:
        side = MotionSide(Settings(), "unused", RuntimeParams())
        pipe = _Pipe()
        pipe.msgs.append(walk)
        side.answer([base], 0.0, pipe)  # the walk starts, the tilt estimate takes the first
        for i, b in enumerate(batches):
            side.answer(b, (i + 1) * CYCLE_S, pipe)
        return side

    one_by_one = side_after([[s] for s in rolling])
    together = side_after([rolling])
    a, b = one_by_one.joints, together.joints
    assert b.tilt.roll == pytest.approx(a.tilt.roll, abs=1e-12) and abs(a.tilt.roll) > 0.02
    assert b.tilt.pitch == pytest.approx(a.tilt.pitch, abs=1e-12)
    assert b.walk.phase == pytest.approx(a.walk.phase, abs=1e-12) and a.walk.phase > 0.0
    assert together.stats.lola_late == 2 and one_by_one.stats.lola_late == 0
    # past `catch_up_cycles` the motions advance no further (the body held its targets)
    long_gap = side_after([[base] * 10])
    four = side_after([[base] * 4])
    assert long_gap.joints.walk.phase == pytest.approx(four.joints.walk.phase, abs=1e-12)
    assert math.isfinite(long_gap.joints.tilt.roll)
    with pytest.raises(ValueError, match="catch_up_cycles"):
        RuntimeParams(catch_up_cycles=0)


def test_robot_sim_applies_an_answer_that_came_between_cycles_before_the_next_message() -> None:
    """An answer that comes in after the server's wait for it ended (a late answer) acts
    before the next message goes out, and the answers after it act in their own cycles. (Taken
    for the next cycle's answer, it made every later answer act a cycle late, all counted in
    time: the server's wait took the previous answer, the current one came during the physics.)"""
    rs = _robot_sim("kinematic")
    applied: list[tuple[int, int]] = []  # (cycle when applied, cycle the answer was for)
    apply = rs.apply

    def recording(a: LolaActuators) -> None:
        applied.append((rs.stats.cycles, round(a.position[0] * 1000)))
        apply(a)

    rs.apply = recording  # type: ignore[method-assign]
    server = threading.Thread(target=rs.serve, kwargs={"duration_s": 30.0}, daemon=True)
    server.start()
    n, extra = 40, 5
    pause = threading.Event()  # never set: a wait is a sleep

    def answer(c: socket.socket, cycle: int) -> None:
        q = np.zeros(25)
        q[0] = cycle / 1000.0  # the answer names its cycle in HeadYaw
        c.sendall(encode_actuators(LolaActuators(tuple(q), (1.0,) * 25)))

    try:
        with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as c:
            c.settimeout(5.0)
            c.connect(rs.path)
            stream = LolaStream()
            got = 0  # sensor messages received; each answer names the newest
            while got < n:
                objs = stream.feed(c.recv(65536))
                if not objs:
                    continue
                got += len(objs)
                pause.wait(0.15 * CYCLE_S)  # a keeper's computation
                answer(c, got)
                if got == extra:  # half a cycle later, a second answer (as a late one comes)
                    pause.wait(0.5 * CYCLE_S)
                    answer(c, got)
    finally:
        rs.stop = True
        server.join(timeout=10.0)
        rs.close()
    after = [(at, i) for at, i in applied if i > extra]
    assert after and rs.stats.answers_between >= 1
    # the answers after it act in their own cycles (a loaded host may delay a few)
    assert sum(at == i for at, i in after) >= 0.8 * len(after)
