"""The keeper behind LoLA against robot-sim in lockstep (`goalie.port.lockstep`: the keeper's
own motion-thread and cognition code on a simulated clock) against the in-process simulator on
the same shots at the same timing: the same outcomes and dives, and the same every run."""

from __future__ import annotations

import math

import pytest

from goalie.config import Settings
from goalie.port.lockstep import ShotTrace, run_lockstep
from goalie.sim.episode import EpisodeResult
from goalie.sim.session import KeeperSession, load_world
from goalie.sim.shots import random_shots

SHOTS = 6
FRAME_CYCLES = 5
"""A frame every 5 LoLA cycles: 60 ms, the in-process `sim.cycle_steps = 18` at 300 Hz."""
LATENCY_S = 0.083
DIVES = ("dive_left", "dive_right")


def _world() -> Settings:
    s = Settings()
    s.add_override('sim.world="realistic"')  # robot-sim's world; the camera pose from the joints
    s.add_override("sim.cycle_steps=18")
    s.add_override(f"sim.decision_latency_s={LATENCY_S}")
    return s


def _first_dive(motions: list[tuple[float, str]], kick_s: float) -> tuple[str, float] | None:
    for t, name in motions:
        if name in DIVES:
            return name, t - kick_s
    return None


def _in_process(n: int) -> list[tuple[EpisodeResult, tuple[str, float] | None]]:
    world = load_world(_world())
    session = KeeperSession(world)
    out = []
    try:
        for shot in random_shots(world.field, n, 0):
            played: list[tuple[float, str]] = []

            def hook(frame: object, rec: object, played: list[tuple[float, str]] = played) -> None:
                name = session.sim.joint_layer().playing
                if not played or played[-1][1] != name:
                    played.append((session.sim.time, name))

            r = session.run(shot, False, hook)
            out.append((r, _first_dive(played, r.kick_time_s)))
    finally:
        session.close()
    return out


@pytest.mark.slow
def test_lockstep_keeper_behind_lola_saves_as_in_process_on_the_same_shots() -> None:
    """Oracle percepts on both sides (the features tier): the same outcome on each shot, and
    the same first dive (side, and its start from the kick within two frames)."""
    lola = run_lockstep(load_world(_world()), SHOTS, 0, FRAME_CYCLES, LATENCY_S)
    ref = _in_process(SHOTS)
    assert [t.seed for t in lola] == [r.shot.seed for r, _ in ref]
    assert [t.outcome for t in lola] == [r.outcome for r, _ in ref]
    assert sum(t.outcome == "save" for t in lola) >= 3  # the shots test something
    for t, (_, dive) in zip(lola, ref, strict=True):
        mine = _first_dive(t.motions, t.kick_s)
        assert (mine is None) == (dive is None), (t.seed, mine, dive)
        if mine is not None and dive is not None:
            assert mine[0] == dive[0] and abs(mine[1] - dive[1]) < 0.121, (t.seed, mine, dive)
    # the keeper's estimates follow the truth as in process (here: its own pose within 0.1 m
    # while it stands and walks before the kick)
    for t in lola:
        before = [c for c in t.cycles if c.t_s < t.kick_s and c.active in ("stand", "walk")]
        assert before
        err = max(math.dist(c.pose[:2], c.true_pose[:2]) for c in before)
        assert err < 0.1, (t.seed, err)
    # robot-sim's truth follows the body the keeper walks (it stayed at the placement)
    moved = max(
        math.dist(c.true_pose[:2], t.cycles[0].true_pose[:2]) for t in lola for c in t.cycles
    )
    assert moved > 0.1


@pytest.mark.slow
def test_lockstep_runs_are_deterministic() -> None:
    def run() -> list[ShotTrace]:
        return run_lockstep(load_world(_world()), 2, 0, FRAME_CYCLES, LATENCY_S)

    a, b = run(), run()
    assert a == b
    assert all(len(t.cycles) > 20 for t in a)
