"""The simulated robot's decision latency: a cycle's request reaches the motion that much later,
and the port tells the keeper so."""

import pytest

from goalie.config import Settings
from goalie.geometry.frames import FieldXY, Pose2D
from goalie.sim.session import KeeperSession, load_world
from goalie.sim.shots import ShotSpec

SHOT = ShotSpec(FieldXY(-2.2, 0.0), FieldXY(-4.5, 0.6), 2.6, 0.5, 11, Pose2D(-4.25, 0.0, 0.0))
BLOCKS = ("dive_left", "dive_right", "plant", "squat")


def _first_block(latency_s: float) -> tuple[float, float, float]:
    """(time of the first cycle asking for a block, time the motion started it, the latency
    the frames told the keeper)."""
    s = Settings()
    s.add_override(f"sim.decision_latency_s={latency_s}")
    session = KeeperSession(load_world(s))
    asked: list[float] = []
    told: list[float] = []

    def hook(frame, rec):
        told.append(frame.decision_latency_s)
        if rec.behavior.motion.kind in BLOCKS and not asked:
            asked.append(frame.time_s)

    r = session.run(SHOT, render=False, on_cycle=hook)
    session.close()
    started = [t for t, name in r.motions if name in BLOCKS]
    assert asked and started, (r.outcome, r.motions)
    return asked[0], started[0], max(told)


@pytest.mark.parametrize("latency_s", [0.0, 0.15])
def test_a_request_acts_after_the_robots_latency(latency_s):
    asked, started, told = _first_block(latency_s)
    motion_dt = 2 / 300  # sim.motion_steps physics steps
    assert told == pytest.approx(latency_s)
    assert latency_s - 1e-9 <= started - asked <= latency_s + 2 * motion_dt


def test_latency_out_of_range_is_rejected():
    from goalie.config import ConfigError

    s = Settings()
    s.add_override("sim.decision_latency_s=1.5")
    with pytest.raises(ConfigError, match="decision_latency_s"):
        load_world(s)
