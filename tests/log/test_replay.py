"""Replay: a log of the keeper's cycles, fed through the keeper again, reproduces every decision;
a changed parameter does not. The log here comes from the in-process simulator (oracle percepts,
written through the same channels as `run --backend lola`), so the test needs no sockets."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from goalie.config import Settings
from goalie.log.keeper_log import declare_keeper_channels, log_cycle, log_reset
from goalie.log.mcap_log import McapLog
from goalie.log.replay import replay, replay_html
from goalie.sim.session import KeeperSession, load_world
from goalie.sim.shots import random_shots


@pytest.fixture(scope="module")
def sim_log(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, int]:
    d = tmp_path_factory.mktemp("log")
    meta = McapLog(d, prefix="meta")
    meta.put("/meta", 0, {"robot": None, "scenario": None, "set": [], "seed": 0})
    meta.close()
    log = McapLog(d, prefix="cognition")
    declare_keeper_channels(log)
    world = load_world(Settings())
    session = KeeperSession(world)
    if session.link is not None:
        session.link.close()
        session.link = None
    agent = session.agent
    n = 0

    def hook(frame, rec) -> None:  # type: ignore[no-untyped-def]
        nonlocal n
        log_cycle(log, frame, agent.motion.status(), ep, rec, agent.localization.particles[:10])
        n += 1

    # Each episode's clock starts at 0 (the simulator's); the reset between them separates.
    for ep, shot in enumerate(random_shots(world.field, 2, seed=5)):
        log_reset(log, 0.0, ep, shot.keeper_start, [shot.seed, 2])
        session.run(shot, render=False, on_cycle=hook)
    session.close()
    log.close()
    assert log.error is None
    return d, n


def test_replay_reproduces_every_decision(sim_log: tuple[Path, int], tmp_path: Path) -> None:
    path, n = sim_log
    res = replay(path)
    assert res.cycles == n and res.compared == n and n > 100
    assert res.differences == [] and not res.skipped and not res.log_problems
    assert len(res.episodes) == 2
    out = tmp_path / "replay.html"
    replay_html(res, path, out, [])
    html = out.read_text()
    assert "replay-data" in html and "placement 1" in html
    data = html.split('id="replay-data">')[1].split("</script>")[0]
    assert len(json.loads(data)["episodes"]) == 2


def test_window_and_changed_parameter(sim_log: tuple[Path, int]) -> None:
    path, n = sim_log
    res = replay(path, t_from=1.0, t_to=2.0)
    assert res.cycles == n and 0 < res.compared < n and res.differences == []
    changed = replay(path, set_items=['agent.policy="thesis"'])
    assert changed.cycles == n and len(changed.differences) > 0


def test_damaged_log_is_counted(sim_log: tuple[Path, int], tmp_path: Path) -> None:
    path, _ = sim_log
    for p in path.glob("*.mcap"):
        data = p.read_bytes()
        (tmp_path / p.name).write_bytes(
            data if p.name.startswith("meta") else data[: len(data) // 3]
        )
    res = replay(tmp_path)
    assert sum(res.log_problems.values()) >= 1 and res.differences == []
