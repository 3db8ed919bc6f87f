"""The shared-trunk runner: every policy of a benchmark on one shot in one episode until their
decisions part.

Every policy plays the same seeded shot, and the keeper around the policy (perception,
modeling, behaviour, motion) is the same for every built-in policy: only the defence policy's
decision differs. So the episodes of all policies are identical until the first cycle where
one policy decides otherwise than another. One episode (the trunk) runs with a `PolicyBundle`
in the keeper's policy seat: every cycle the keeper asks for a decision, each member policy
decides on the same inputs (the oracle gets the same truth). While all decisions agree (the
action and its targets; the free-text reason is not read by the keeper) the keeper goes on with
it. When they part, the members are grouped by their decision and the episode forks
(`sim.fork`): each group goes on with a copy of the whole episode (MuJoCo's state, the agent's
modules, its policies with their memory, the random generators, the referee), from within the
cycle where they parted, with its own decision; recursively. Each finished branch is the
episode of each of its members.

That is exact, not an approximation: a member policy is asked exactly when and with exactly
what it would be asked running alone, and the keeper's state in a branch is what it would be
(tests/bench/test_shared.py compares every policy's episode, shot by shot, with the unshared
runner's). Policies outside the built-in set (plug-ins, a peer's `@own-body` profile, which
changes the motions, `hindsight`) run alone as before."""

from __future__ import annotations

import copy
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from goalie.behavior.defence_policy import DefenceInputs, DefencePolicy
from goalie.behavior.framework import Engine, Option
from goalie.behavior.keeper import Keeper
from goalie.behavior.policies import POLICY_NAMES, truth_channel
from goalie.representations.behavior import DefenceDecision
from goalie.sim.episode import Episode, EpisodeResult
from goalie.sim.fork import Fork, fork
from goalie.sim.shots import ShotSpec

SHAREABLE = frozenset(POLICY_NAMES)
"""The policies the trunk can carry: the built-in ones (same keeper shell, same motions)."""


def decision_key(d: DefenceDecision) -> tuple[str, str, str]:
    """What of a decision the keeper acts on: the action and its targets, floats by their
    representation (NaN equal to NaN, -0.0 apart from 0.0)."""
    return (d.action, repr(float(d.target_y_m)), repr(float(d.target_x_m)))


class Diverged(Exception):
    """The bundle's members decided differently: `groups` of member indices with their
    decision, in the members' order of first appearance."""

    def __init__(self, groups: list[tuple[list[int], DefenceDecision]]) -> None:
        super().__init__(f"{len(groups)} groups")
        self.groups = groups


class _TruthFanOut:
    """The oracle's truth channel as the agent sees it: passes each cycle's truth to every
    member that has one."""

    def __init__(self, bundle: PolicyBundle) -> None:
        self.bundle = bundle

    def put(self, truth: Any) -> None:
        for _, p in self.bundle.members:
            ch = truth_channel(p)
            if ch is not None:
                ch.put(truth)


class PolicyBundle:
    """Several policies in one policy's seat (`DefencePolicy`): each decides on the same
    inputs; one decision if they agree, else `Diverged`. `replay`: the decision to return, once,
    without asking the members (the branch of a group re-running the cycle they parted in)."""

    name = "shared"

    def __init__(self, members: Sequence[tuple[str, DefencePolicy]]) -> None:
        self.members = list(members)
        self.replay: DefenceDecision | None = None
        self.truth = _TruthFanOut(self)

    def reset(self) -> None:
        for _, p in self.members:
            p.reset()

    def decide(self, inputs: DefenceInputs) -> DefenceDecision:
        if self.replay is not None:
            d, self.replay = self.replay, None
            return d
        groups: dict[tuple[str, str, str], tuple[list[int], DefenceDecision]] = {}
        for i, (_, p) in enumerate(self.members):
            d = p.decide(inputs)
            groups.setdefault(decision_key(d), ([], d))[0].append(i)
        if len(groups) > 1:
            raise Diverged(list(groups.values()))
        return next(iter(groups.values()))[1]


def _keeper_objects(keeper: Keeper) -> list[object]:
    """The keeper and every object of its state machines that changes from cycle to cycle:
    its engine and options (also those reached only through an action's closure)."""
    out: list[object] = [keeper]
    seen: set[int] = {id(keeper)}
    stack: list[object] = list(vars(keeper).values())
    while stack:
        o = stack.pop()
        if id(o) in seen:
            continue
        seen.add(id(o))
        if isinstance(o, Option | Engine):
            out.append(o)
            stack.extend(vars(o).values())
        elif isinstance(o, dict):
            stack.extend(o.values())
        elif isinstance(o, list | tuple):
            stack.extend(o)
        elif hasattr(o, "action") and hasattr(o, "transitions"):  # a State
            stack.append(o.action)
            stack.extend(t.when for t in o.transitions)
        elif callable(o) and getattr(o, "__closure__", None):
            stack.extend(c.cell_contents for c in o.__closure__)  # type: ignore[attr-defined]
    return out


@dataclass
class KeeperState:
    """The keeper behaviour's state before a cycle (its attributes, its engine's and options'),
    to take back if the cycle is interrupted where the policies part."""

    saved: list[tuple[object, dict[str, Any]]]

    @classmethod
    def take(cls, objects: Sequence[object]) -> KeeperState:
        return cls([(o, _shallow(vars(o))) for o in objects])

    def restore(self) -> None:
        for o, d in self.saved:
            vars(o).clear()
            vars(o).update(_shallow(d))


def _shallow(d: dict[str, Any]) -> dict[str, Any]:
    # The lists an engine appends to are copied too; everything else is replaced, not changed.
    return {k: list(v) if isinstance(v, list) else v for k, v in d.items()}


@dataclass
class SharedStats:
    """Counts of a shared run: forks and cycles run (trunk and branches)."""

    forks: int = 0
    cycles: int = 0
    branches: int = 1


@dataclass
class _Branch:
    episode: Episode
    bundle: PolicyBundle
    keeper_objects: list[object]
    resume: bool = False
    """The branch starts inside an interrupted cycle (`Episode.resume_cycle`)."""
    fork: Fork | None = None


def run_shared(
    session: Any,
    policies: Sequence[tuple[str, DefencePolicy]],
    shot: ShotSpec,
    stats: SharedStats | None = None,
) -> dict[str, EpisodeResult]:
    """Each policy's episode of `shot` (features tier) through one `KeeperSession` whose
    keeper carries the policies as a bundle; keys: the policies' names."""
    stats = stats if stats is not None else SharedStats()
    agent = session.agent
    bundle = PolicyBundle(policies)
    saved = (agent.policy, agent.behavior.policy, agent._truth)
    agent.policy = agent.behavior.policy = bundle
    agent._truth = bundle.truth
    try:
        session.prepare(shot)
        ep = Episode(session.sim, agent, shot, False, None, session.link)
        todo = [_Branch(ep, bundle, _keeper_objects(agent.behavior))]
        out: dict[str, EpisodeResult] = {}
        while todo:
            b = todo.pop()
            if b.fork is not None:
                b.fork.activate()
            _run_branch(b, todo, session, stats)
            res = b.episode.finish()
            for name, _ in b.bundle.members:
                out[name] = _result_copy(res)
        return {name: out[name] for name, _ in policies}
    finally:
        agent.policy, agent.behavior.policy, agent._truth = saved


def _run_branch(b: _Branch, todo: list[_Branch], session: Any, stats: SharedStats) -> None:
    ep = b.episode
    while True:
        state = KeeperState.take(b.keeper_objects)
        try:
            going = ep.resume_cycle() if b.resume else ep.cycle()
        except Diverged as d:
            stats.forks += 1
            stats.branches += len(d.groups) - 1
            members = b.bundle.members
            for idx, decision in d.groups[1:]:
                f = fork((ep, b.bundle, b.keeper_objects, state), session.sim.model, ep.sim.data)
                f_ep, f_bundle, f_objs, f_state = f.root
                f_state.restore()
                f_bundle.members = [f_bundle.members[i] for i in idx]
                f_bundle.replay = decision
                todo.append(_Branch(f_ep, f_bundle, f_objs, True, f))
            idx, decision = d.groups[0]
            state.restore()
            b.bundle.members = [members[i] for i in idx]
            b.bundle.replay = decision
            b.resume = True
            continue
        # The cycle re-run in a branch asks for its decision exactly once, as it did before.
        assert b.bundle.replay is None, "a branch's replayed decision was not asked for"
        b.resume = False
        if not going:
            return
        stats.cycles += 1


def _result_copy(r: EpisodeResult) -> EpisodeResult:
    """A result of its own for each member of a finished branch."""
    out = copy.copy(r)
    out.ball_track = list(r.ball_track)
    out.keeper_track = list(r.keeper_track)
    out.predicted_crossing = list(r.predicted_crossing)
    out.motions = list(r.motions)
    out.rejected = dict(r.rejected)
    out.game_states = list(r.game_states)
    return out


@dataclass
class SharedPlan:
    """Which of a run's policies share a trunk (`shared`) and which run alone."""

    shared: tuple[str, ...] = ()
    alone: tuple[str, ...] = field(default_factory=tuple)


def plan(policies: Sequence[str], tier: str, world: str, enabled: bool = True) -> SharedPlan:
    """The shared-trunk plan of a run: the built-in policies together when there are at least
    two of them, the features tier and the clean world; everything else alone."""
    share = tuple(p for p in policies if p in SHAREABLE)
    if not enabled or tier != "features" or world != "clean" or len(share) < 2:
        return SharedPlan((), tuple(policies))
    return SharedPlan(share, tuple(p for p in policies if p not in SHAREABLE))


__all__ = [
    "SHAREABLE",
    "Diverged",
    "KeeperState",
    "PolicyBundle",
    "SharedPlan",
    "SharedStats",
    "decision_key",
    "plan",
    "run_shared",
]
