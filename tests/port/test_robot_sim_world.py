"""`goalie robot-sim` in the realistic world: the LoLA process and the camera process draw the
same world from each shot's seed, and the served images went through the NAO camera model."""

from __future__ import annotations

import multiprocessing as mp
import os
import tempfile
import threading
import time

import numpy as np
import pytest

from goalie.config import Settings
from goalie.geometry.frames import FieldXY
from goalie.port.camera import SocketCameras
from goalie.port.camera_wire import camera_socket_path
from goalie.port.robot_sim import _render_worker
from goalie.sim.bodies import make_simulator
from goalie.sim.episode import begin_scene_episode
from goalie.sim.session import load_world
from goalie.sim.shots import ShotSpec

SHOT = ShotSpec(FieldXY(-2.0, 0.4), FieldXY(-4.5, 0.1), 2.0, 1.0, 31)


def _realistic_world():  # type: ignore[no-untyped-def]
    s = Settings()
    s.add_override('sim.world="realistic"')
    s.add_override("sim.robots=3")
    return load_world(s)


def test_two_processes_draw_the_same_world_from_a_shot() -> None:
    world = _realistic_world()
    sims = [
        make_simulator(world.field, world.robot, world.sim_params, realism=world.world_params)
        for _ in range(2)
    ]
    worlds = [begin_scene_episode(sim, SHOT, True) for sim in sims]
    assert worlds[0] is not None and worlds[0] == worlds[1]
    assert len(worlds[0].robots) == 3
    for sim in sims:
        assert sim.scene is not None
        sim.scene.update(sim.data, 0.8)  # the shooter walks up to the ball
    a, b = sims
    assert np.array_equal(a.data.mocap_pos, b.data.mocap_pos)
    assert np.array_equal(a.model.light_diffuse, b.model.light_diffuse)
    other = begin_scene_episode(b, ShotSpec(SHOT.origin, SHOT.target, 2.0, 1.0, 32), True)
    assert other != worlds[0]
    for sim in sims:
        sim.close()


def test_moving_robots_are_placed_at_the_motion_rate_however_fine_the_physics() -> None:
    world = _realistic_world()
    sim = make_simulator(world.field, world.robot, world.sim_params, realism=world.world_params)
    sim.reset(SHOT.origin, SHOT.keeper_start, None)
    begin_scene_episode(sim, SHOT, True)
    sc = sim.scene
    assert sc is not None
    period = world.sim_params.motion_steps * sim.model.opt.timestep
    assert sc.update_period_s == period
    t0 = sim.time
    sim.step(1)  # robot-sim steps one physics step at a time
    assert not sc.due(sim.time)
    sim.step(1)
    assert sc.due(sim.time)
    sim.step(1)  # this step placed them (the shooter walks in)
    assert not sc.due(sim.time) and sc.due(t0 + 10 * period) and sc.due(t0 - 1.0)
    sim.close()


@pytest.mark.slow
def test_camera_process_serves_noisy_nao_frames_of_the_realistic_world() -> None:
    world = _realistic_world()
    sim = make_simulator(world.field, world.robot, world.sim_params, realism=world.world_params)
    sim.reset(SHOT.origin, SHOT.keeper_start, None)
    qpos = np.array(sim.data.qpos)
    sim.close()
    with tempfile.TemporaryDirectory() as d:
        lola = os.path.join(d, "robocup")
        ours, theirs = mp.Pipe()
        th = threading.Thread(
            target=_render_worker, args=(world, camera_socket_path(lola), 1, theirs), daemon=True
        )
        th.start()
        assert ours.poll(60.0) and ours.recv()[0] == "ready"
        cams = SocketCameras(lola, connect_timeout_s=5.0)
        frames = []
        for k in range(3):  # the same pose and instant, three times
            ours.send((qpos, 100.0 + k, 0, (-4.25, 0.0, 0.0), (0, 0, 0), SHOT, 0.5))
            assert ours.poll(60.0) and ours.recv()[0] == "done"
            t = time.monotonic() + 10.0
            f = None
            while time.monotonic() < t and (f is None or f.sequence < k):
                f = cams.upper.read(1.0)
            assert f is not None and f.sequence == k
            frames.append(f.image.astype(np.int16))
        lower = cams.lower.latest()
        ours.send(None)
        th.join(10.0)
        cams.close()
    assert frames[0].shape == (480, 640, 2)
    assert lower is not None and lower.image.shape == (240, 320, 2)
    # Once the auto exposure has settled (after the first frame), the same scene twice differs
    # by the sensor's noise and the white balance's drift only (a clean render is identical).
    diff = np.abs(frames[1][:, :, 0] - frames[2][:, :, 0])
    assert 0.5 < float(diff.mean()) < 12.0
