"""The shared-trunk runner (bench/shared.py, sim/fork.py): every policy's episode the same,
shot by shot and field by field, as run apart; forks restore MuJoCo's model and data."""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np
import pytest

from goalie.bench.runner import SettingsSpec
from goalie.bench.shared import Diverged, PolicyBundle, decision_key, plan
from goalie.bench.shots import ALL_POLICIES, run_benchmark
from goalie.representations.behavior import DefenceDecision
from goalie.sim.episode import Episode
from goalie.sim.fork import fork
from goalie.sim.session import KeeperSession, load_world


def _records(run: Any) -> dict[str, list[tuple[Any, ...]]]:
    """Every field of every policy's records (the JSON comes from these)."""
    return {
        p: [
            (r.summary, r.ball_track, r.keeper_track, r.predicted_crossing, r.sim_time_s)
            for r in rs
        ]
        for p, rs in run.by_policy.items()
    }


@pytest.mark.parametrize(("suite", "n"), [("standard", 3), ("penalty", 2), ("hard", 2)])
def test_shared_trunk_gives_the_episodes_run_apart(suite: str, n: int) -> None:
    spec = SettingsSpec()
    apart = run_benchmark(spec, suite, n, 0, "features", ALL_POLICIES, shared=False)
    shared = run_benchmark(spec, suite, n, 0, "features", ALL_POLICIES, shared=True)
    assert _records(shared) == _records(apart)
    assert shared.result == apart.result
    assert [r.summary for r in shared.baseline] == [r.summary for r in apart.baseline]


def test_shared_trunk_is_deterministic_and_mixes_with_policies_run_alone() -> None:
    spec = SettingsSpec()
    pols = ["ours", "stand", "hindsight", "oracle"]
    a = run_benchmark(spec, "standard", 2, 5, "features", pols)
    b = run_benchmark(spec, "standard", 2, 5, "features", pols)
    assert _records(a) == _records(b)
    assert list(a.by_policy) == pols
    alone = run_benchmark(spec, "standard", 2, 5, "features", ["hindsight"])
    assert _records(alone)["hindsight"] == _records(a)["hindsight"]


def test_plan_shares_the_built_in_policies_only() -> None:
    p = plan(["ours", "hindsight", "bhuman", "bhuman@own-body"], "features", "clean")
    assert p.shared == ("ours", "bhuman")
    assert p.alone == ("hindsight", "bhuman@own-body")
    assert plan(["ours", "bhuman"], "pixels", "clean").shared == ()
    assert plan(["ours", "bhuman"], "features", "realistic").shared == ()
    assert plan(["ours", "bhuman"], "features", "clean", enabled=False).shared == ()
    assert plan(["ours"], "features", "clean").shared == ()


class _Fixed:
    def __init__(self, d: DefenceDecision) -> None:
        self.name = "fixed"
        self.d = d
        self.calls = 0

    def reset(self) -> None:
        self.calls = 0

    def decide(self, inputs: Any) -> DefenceDecision:
        self.calls += 1
        return self.d


def test_bundle_groups_by_what_the_keeper_acts_on() -> None:
    nan_a = DefenceDecision("sidestep", 0.2, "one reason", math.nan)
    nan_b = DefenceDecision("sidestep", 0.2, "another reason", math.nan)
    assert decision_key(nan_a) == decision_key(nan_b)
    assert decision_key(DefenceDecision("none", 0.0)) != decision_key(DefenceDecision("none", -0.0))
    a, b, c = _Fixed(nan_a), _Fixed(nan_b), _Fixed(DefenceDecision("dive_left", 0.3))
    bundle = PolicyBundle([("a", a), ("b", b), ("c", c)])  # type: ignore[list-item]
    with pytest.raises(Diverged) as e:
        bundle.decide(None)  # type: ignore[arg-type]
    assert [g for g, _ in e.value.groups] == [[0, 1], [2]]
    assert (a.calls, b.calls, c.calls) == (1, 1, 1)
    bundle.members = bundle.members[:2]
    bundle.replay = nan_a
    assert bundle.decide(None) is nan_a  # type: ignore[arg-type]
    assert (a.calls, b.calls) == (1, 1)  # the replay asked no one
    assert bundle.decide(None) is nan_a  # type: ignore[arg-type]
    assert (a.calls, b.calls) == (2, 2)


def test_a_fork_goes_on_as_the_episode_would_have() -> None:
    """Fork an episode, scribble on the live MuJoCo model and data (and the episode), then go
    on with the fork: the episode run straight through."""
    world = load_world(SettingsSpec().build(['agent.policy="ours"']))
    from goalie.bench.suites import make_suite

    shot = make_suite("standard", world.field, 1, 3, world.sim_params.ball_deceleration_m_s2)[0]
    s = KeeperSession(world)
    try:
        straight = s.run(shot, render=False)
        s.prepare(shot)
        ep = Episode(s.sim, s.agent, shot, False, None, s.link)
        for _ in range(40):
            ep.cycle()
        f = fork(ep, s.sim.model, s.sim.data)
        assert f.root is not ep and f.root.agent is not ep.agent
        assert f.root.sim.data is ep.sim.data  # shared, restored on activate
        damping = s.sim.model.dof_damping.copy()
        for _ in range(30):
            ep.cycle()
        s.sim.model.dof_damping[:] = 123.0
        s.sim.data.qvel[:] = 9.0
        forked = f.activate()
        np.testing.assert_array_equal(s.sim.model.dof_damping, damping)
        while forked.cycle():
            pass
        r = forked.finish()
    finally:
        s.close()
    assert (r.outcome, r.touched, r.decided_time_s) == (
        straight.outcome,
        straight.touched,
        straight.decided_time_s,
    )
    assert r.ball_track == straight.ball_track
    assert r.keeper_track == straight.keeper_track
    assert r.motions == straight.motions


def test_a_fork_copies_closures_over_mutable_state() -> None:
    """A behaviour option reached only through an action's closure is the fork's own."""
    box = {"n": 0}

    def bump() -> int:
        box["n"] += 1
        return box["n"]

    model = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><freejoint/><geom size="0.1"/></body></worldbody></mujoco>'
    )
    data = mujoco.MjData(model)
    f = fork({"bump": bump}, model, data)
    bump()
    assert f.activate()["bump"]() == 1
    assert box["n"] == 1
