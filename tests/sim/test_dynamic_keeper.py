"""`sim.body = "dynamic"`: the simulator's keeper is the NAO under physics."""

from __future__ import annotations

import numpy as np

from goalie.config import Settings
from goalie.geometry.frames import FieldXY, Pose2D
from goalie.sim.bodies import make_simulator
from goalie.sim.dynamic_keeper import DynamicSimulator
from goalie.sim.episode import SimPort
from goalie.sim.params import SimParams
from goalie.sim.session import KeeperSession, World, load_world
from goalie.sim.simulator import Simulator


def _dynamic_keeper_on_its_line() -> tuple[World, KeeperSession, DynamicSimulator, SimPort]:
    """A keeper session on the dynamic body, standing on its line, and a port to drive it."""
    s = Settings()
    s.add_override('sim.body="dynamic"')
    w = load_world(s)
    ks = KeeperSession(w)
    sim = ks.sim
    assert isinstance(sim, DynamicSimulator)
    start = Pose2D(w.field.own_goal_line_x + 0.25, 0.0, 0.0)
    ks.agent.reset(start)
    sim.reset(FieldXY(0.0, 0.0), start, ks.agent.initial_posture())
    return w, ks, sim, SimPort(sim, np.random.default_rng(0))


def test_default_body_is_dynamic_and_the_puppet_stays(
    settings: Settings, kinematic_settings: Settings
) -> None:
    assert settings.load(SimParams, "sim").body == "dynamic"
    w = load_world(settings)
    assert type(make_simulator(w.field, w.robot, w.sim_params)) is DynamicSimulator
    k = load_world(kinematic_settings)
    assert type(make_simulator(k.field, k.robot, k.sim_params)) is Simulator


def test_dynamic_keeper_stands_walks_and_reports_its_sensors() -> None:
    w, ks, sim, port = _dynamic_keeper_on_its_line()
    dt = w.sim_params.motion_steps * w.sim_params.physics_dt_s
    stand = ks.agent.motion.standing_posture()
    for _ in range(round(1.0 / dt)):
        port.apply(stand)
        sim.step(w.sim_params.motion_steps)
    up, h = sim.torso_up_and_height()
    assert up > 0.98 and h > 0.28
    assert abs(sim.base_pose.x - (w.field.own_goal_line_x + 0.25)) < 0.03  # the feet
    frame = port.sensor_frame(render=False)
    assert frame.joint_positions_rad is not None and len(frame.joint_positions_rad) == 25
    assert frame.imu is not None and abs(frame.imu.accel_mps2[2] - 9.81) < 1.5
    assert frame.fsr is not None and sum(frame.fsr.left_kg) + sum(frame.fsr.right_kg) > 4.0
    assert not frame.fallen
    ks.close()


def test_dynamic_keeper_starts_its_get_up_after_a_plant() -> None:
    """The whole keeper on the dynamic body: it plants (the genuflect, torso up, body low), then
    the keeper's own cycle runs and asks to stand or walk; the joint layer waits for a calm
    gyro holding the block and starts get_up_plant, ignoring the keeper's walk meanwhile (how
    often it then stands is `goalie bench motions --only get_up`'s figure)."""
    from goalie.bench.motions import _controller_cmd

    w, ks, sim, port = _dynamic_keeper_on_its_line()
    p = w.sim_params
    dt = p.motion_steps * p.physics_dt_s
    for _ in range(round(1.6 / dt)):  # the plant, commanded directly
        port.apply(_controller_cmd("plant"))
        sim.step(p.motion_steps)
    up, h = sim.torso_up_and_height()
    assert up > 0.9 and h < 0.2  # kneeling low, torso up
    ticks = p.cycle_steps // p.motion_steps
    playing: list[str] = []
    asked: set[str] = set()
    for _ in range(round(1.5 / (ticks * dt))):
        ks.agent.cycle(port.sensor_frame(render=False))
        for _ in range(ticks):
            cmd = ks.agent.motion_tick(dt)
            asked.add(cmd.motion)
            port.apply(cmd)
            sim.step(p.motion_steps)
            playing.append(sim.controller.playing)
    assert asked & {"stand", "walk"}  # the keeper, not knowing it is low, asks to stand or walk
    first = playing.index("get_up_plant")
    assert set(playing[:first]) == {"plant"}  # held the block while the gyro calmed
    assert 0.3 <= first * dt <= 0.6
    assert sim.controller.get_up_tries == 1
    ks.close()


def test_dynamic_keepers_kick_status_and_odometry_follow_the_joint_kick() -> None:
    """Under physics, walking then asked to kick: the keeper's motion status says 'kick' while
    the joint layer waits for its walk to stand and then plays its kick (not the keyframe
    kick's 0.84 s), and the odometry the keeper integrates follows where the feet really went
    (no keyframe step of 8 cm forward)."""
    from goalie.representations.behavior import HeadRequest, MotionRequest, WalkRequest

    w, ks, sim, port = _dynamic_keeper_on_its_line()
    p = w.sim_params
    dt = p.motion_steps * p.physics_dt_s
    eng = ks.agent.motion
    head = HeadRequest(0.0, 0.3)

    def tick() -> None:
        port.apply(eng.tick(dt), eng)
        sim.step(p.motion_steps)

    eng.set_request(MotionRequest("walk", WalkRequest(0.12, 0.0, 0.0)), head)
    for _ in range(round(1.0 / dt)):
        tick()
    ctl = sim.controller
    assert ctl.walk.active
    start = sim.base_pose
    odo0 = port.odometry
    eng.set_request(MotionRequest("kick"), head)
    kick_ticks = 0
    for _ in range(round(4.0 / dt)):
        tick()
        st = eng.status()
        body_kicks = ctl.pending == "kick" or ctl.playing == "kick"
        assert (st.active == "kick" and not st.done) == body_kicks
        kick_ticks += int(st.active == "kick")
        if kick_ticks and not body_kicks:
            break
    assert kick_ticks * dt > ctl.motions["kick"].duration_s + 0.05
    up, _ = sim.torso_up_and_height()
    assert up > 0.9  # on its feet after the kick
    true = start.inverse().compose(sim.base_pose)
    odo = odo0.inverse().compose(port.odometry)
    # forward: the walk's last steps, within 3 cm of where the feet went (the keyframe kick's
    # 8 cm step would put it past); the kick turns the body on its support foot (measured
    # 0.2-0.4 rad, seeds alike), which no odometry of commanded motion sees
    assert abs(odo.x - true.x) < 0.03 and odo.y == 0.0 and odo.theta == 0.0
    assert eng.odometry == port.odometry  # no drift in this world: the same sum
    ks.close()
