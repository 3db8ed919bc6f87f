"""`goalie robot-sim` and `goalie run --backend lola` as a pair, in-process threads and their
child processes, for a few seconds: LoLA cycles answered, camera frames through the socket,
cognition running, placements followed, and the log replayed without a differing decision."""

from __future__ import annotations

import itertools
import os
import tempfile
import threading
from pathlib import Path

import pytest

from goalie.config import Settings
from goalie.log.mcap_log import LogLimits, McapLog
from goalie.log.replay import replay
from goalie.port.client import KeeperRuntime, RuntimeParams, summary
from goalie.port.lola import encode_sensors
from goalie.port.robot_sim import RobotSim
from goalie.sim.session import load_world

BLOCKS = ("dive_left", "dive_right", "plant", "get_up")
"""What the joint layer reports of a block the keeper asked for and the get-up after it."""


@pytest.mark.slow
def test_pair_runs_and_replays() -> None:
    with tempfile.TemporaryDirectory() as d:
        sock = os.path.join(d, "robocup")
        realistic = Settings()
        realistic.add_override('sim.world="realistic"')  # robot-sim's default world
        rs = RobotSim(load_world(realistic), sock, seed=0, lower_camera_hz=5.0)
        rs.trace = []
        server = threading.Thread(target=rs.serve, kwargs={"duration_s": 60.0}, daemon=True)
        server.start()
        log_dir = Path(d) / "log"
        meta = McapLog(log_dir, prefix="meta")
        meta.put("/meta", 0, {"robot": None, "scenario": None, "set": [], "seed": 0})
        meta.close()
        rt = KeeperRuntime(
            Settings(), sock, "auto", RuntimeParams(image_every=5), str(log_dir), LogLimits()
        )
        stats = rt.run(10.0)
        rs.stop = True
        server.join(timeout=10.0)
        rs.close()
        out = summary(stats, rt.cognition_stats)
        assert out["lola_cycles"] > 50 and rs.stats.answered > 50
        assert out["cognition_hz"] > 0.0 and out["cognition_cycles"] >= 1
        assert rs.stats.frames["upper"] > 0
        assert int(rt.cognition_stats.get("cognition_cycles", 0)) >= 1
        assert rt.cognition_stats.get("placements", 0) >= 1
        assert rs.stats.ack_delay_s, "the keeper acknowledged the first shot"
        assert rs.stats.unacknowledged_kicks == 0  # nothing kicked before the keeper saw it
        assert not stats.rejected  # the simulated NAO sends only valid messages
        assert len(encode_sensors(rs.sensors())) == 896
        res = replay(log_dir)
        assert res.cycles == rt.cognition_stats["cognition_cycles"]
        assert res.differences == [] and not res.log_problems
        # the truth trace: one row a cycle, the simulator's clock running within a shot
        assert len(rs.trace) >= rs.stats.cycles - 1
        first = [r for r in rs.trace if r[0] == rs.trace[0][0]]
        assert all(b[1] > a[1] and b[2] > a[2] for a, b in itertools.pairwise(first))
        # every frame told the keeper how late its decision would act: delivery and thinking
        lat = [f["decision_latency_s"] for f in _logged_frames(log_dir)]
        assert lat and min(lat) > 0.0 and max(lat) < 2.0


def _logged_frames(log_dir: Path) -> list[dict[str, object]]:
    import json

    from mcap.reader import make_reader

    out = []
    for f in sorted(log_dir.glob("cognition-*.mcap")):
        with f.open("rb") as fh:
            for _s, _c, m in make_reader(fh).iter_messages(topics=["/keeper/frame"]):
                out.append(json.loads(m.data))
    return out


@pytest.mark.slow
def test_the_dynamic_nao_is_driven_through_lola_by_its_joints_and_stays_up() -> None:
    """robot-sim's dynamic NAO and the keeper's joint-space layer at LoLA's 12 ms: the keeper
    sees each placement (the answers name it), its stand and walk hold the body up."""
    with tempfile.TemporaryDirectory() as d:
        sock = os.path.join(d, "robocup")
        dyn = Settings()
        dyn.add_override('sim.body="dynamic"')
        rs = RobotSim(load_world(dyn), sock, seed=0, lower_camera_hz=5.0)
        server = threading.Thread(target=rs.serve, kwargs={"duration_s": 60.0}, daemon=True)
        server.start()
        rt = KeeperRuntime(Settings(), sock, "auto", RuntimeParams())
        stats = rt.run(8.0)
        rs.stop = True
        server.join(timeout=10.0)
        up, height = rs.sim.torso_up_and_height()
        # the keeper's joint layer drives the body (robot-sim's own one runs only in process)
        joints = rt.motion.joints
        body = joints.status()
        rs.close()
        assert rs.robot_config[0].startswith("GOALIE-SIM-DYNAMIC")
        out = summary(stats, rt.cognition_stats)
        assert out["lola_cycles"] > 50 and rs.stats.answered > 50 and out["cognition_hz"] > 0.0
        assert rs.stats.ack_delay_s, "the keeper named the placement in its answers"
        assert set(rs.stats.rejected) <= {"stale_episode", "camera_client_dropped"}
        # standing or walking: the torso upright at its height; or down in a block the keeper
        # asked for (robot-sim shoots within the 8 s, and a dive lies 1.2 s, then gets up for
        # 3-5 s): never down otherwise, and no fall the fall detector saw
        blocked = body is not None and body.active in BLOCKS
        assert (up > 0.9 and height > 0.25) or blocked, (up, height, body, joints.state)
        assert joints.protections == 0 and out["fall_protections"] == 0, (up, height, body)
