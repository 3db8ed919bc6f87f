"""The simulator's truth reaches the oracle policy only, by construction: no field of what the
other policies get can hold it, and an episode's inputs carry none."""

from __future__ import annotations

import dataclasses
import typing
from typing import Any

from goalie.behavior.defence_policy import DefenceInputs
from goalie.behavior.keeper import KeeperInputs
from goalie.behavior.policies import POLICY_NAMES, make_policy, truth_channel
from goalie.behavior.policies.oracle import OraclePolicy
from goalie.representations.behavior import DefenceDecision
from goalie.representations.sensor import GroundTruth


def test_inputs_have_no_truth_field():
    for cls in (DefenceInputs, KeeperInputs):
        hints = typing.get_type_hints(cls)
        assert "truth" not in hints
        assert all("GroundTruth" not in str(h) for h in hints.values()), cls


def test_only_the_oracle_has_a_truth_channel(settings, field):
    for name in POLICY_NAMES:
        chan = truth_channel(make_policy(name, settings, field))
        assert (chan is not None) == (name == "oracle"), name

    class Subclass(OraclePolicy):
        pass

    assert truth_channel(Subclass(make_policy("oracle", settings, field).params, field)) is None


def _holds_truth(obj: Any, depth: int = 0) -> bool:
    if isinstance(obj, GroundTruth):
        return True
    if depth > 6 or obj is None or isinstance(obj, (str, int, float, bool)):
        return False
    if dataclasses.is_dataclass(obj):
        return any(_holds_truth(getattr(obj, f.name), depth + 1) for f in dataclasses.fields(obj))
    if isinstance(obj, (tuple, list)):
        return any(_holds_truth(x, depth + 1) for x in obj)
    if isinstance(obj, dict):
        return any(_holds_truth(x, depth + 1) for x in obj.values())
    return False


class Spy:
    """`ours` with every input it was given recorded."""

    name = "spy"

    def __init__(self, inner: Any) -> None:
        self.inner = inner
        self.seen: list[DefenceInputs] = []

    def reset(self) -> None:
        self.inner.reset()

    def decide(self, inputs: DefenceInputs) -> DefenceDecision:
        self.seen.append(inputs)
        return self.inner.decide(inputs)


def test_an_episode_gives_a_policy_no_truth_and_the_oracle_all(settings):
    from goalie.agent import Agent
    from goalie.geometry.frames import FieldXY, Pose2D
    from goalie.sim.episode import run_episode
    from goalie.sim.session import KeeperSession, load_world
    from goalie.sim.shots import ShotSpec

    world = load_world(settings)
    session = KeeperSession(world)
    spy = Spy(make_policy("ours", settings, world.field))
    start = Pose2D(world.field.own_goal_line_x + 0.25, 0.0, 0.0)
    agent = Agent(settings, world.field, world.robot, session.oracle, start, policy=spy)
    shot = ShotSpec(FieldXY(-2.5, 0.3), FieldXY(-4.5, 0.5), 2.2, 1.0, 7)
    run_episode(session.sim, agent, shot, render=False)
    assert spy.seen and not any(_holds_truth(i) for i in spy.seen)
    assert agent._truth is None

    oracle = make_policy("oracle", settings, world.field)
    got: list[GroundTruth | None] = []
    orig = oracle.decide

    def decide(inputs: DefenceInputs) -> DefenceDecision:
        got.append(oracle.truth.latest)  # type: ignore[attr-defined]
        return orig(inputs)

    oracle.decide = decide  # type: ignore[method-assign]
    agent = Agent(settings, world.field, world.robot, session.oracle, start, policy=oracle)
    run_episode(session.sim, agent, shot, render=False)
    session.close()
    assert got and all(isinstance(t, GroundTruth) for t in got)
