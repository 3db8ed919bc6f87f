"""`hindsight`: a true upper bound of the save rate for our body and motions.

Per shot: the episode runs once with the keeper standing (its own positioning, policy
`stand`), saving the whole simulator state at every cognition cycle (1/30 s) from
`LEAD_S` before the kick. If that run concedes, every defence motion (`MOTIONS`) is tried at
every saved start time by re-simulating only the body and the ball from the saved MuJoCo state
(mj_getState / mj_setState) with the motion engine: no perception, no agent cycles. A branch
stops as soon as the referee decides, or once the untouched ball is past the keeper's reach.
The first branch that keeps the ball out wins; candidates are tried nearest first to each
motion's ideal start (the ball's arrival minus the motion's time to full reach), so saveable
shots stop early and only unsaveable ones pay for the whole grid. A shot the standing keeper
does not concede needs nothing (hindsight never dives needlessly).

`sidestep` walks at the walk's top speed towards the true crossing point. Everything derives
from the shot's seed (determinism); `HindsightStats` counts branches and simulated time."""

from __future__ import annotations

import copy
import itertools
import math
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from goalie.behavior.policies.own_body import time_to_full_reach
from goalie.bench.metrics import KEPT_OUT
from goalie.representations.behavior import HeadRequest, MotionRequest, WalkRequest
from goalie.sim.episode import EpisodeResult
from goalie.sim.referee import Referee
from goalie.sim.shots import ShotSpec
from goalie.sim.simulator import SlipNoise

MOTIONS = ("squat", "plant", "dive_left", "dive_right", "sidestep")
LEAD_S = 0.3
"""Start times from this long before the kick (a dive may start as the striker kicks), s;
from the kick itself on a penalty kick, where the rules hold the keeper's feet still until the
ball is touched."""
PENALTY_SPOT_M = 0.05
"""A ball resting this close to the own penalty mark is a penalty kick, metres (HSL: 5 cm)."""
MAX_BRANCH_S = 4.0
"""A branch gives up (counts as not kept out) this long after its start, seconds."""
PAST_KEEPER_M = 0.4
"""An untouched ball this far behind the keeper's base can no longer be reached, metres."""
_STATE = mujoco.mjtState.mjSTATE_INTEGRATION


@dataclass
class HindsightStats:
    branches: int = 0
    simulated_s: float = 0.0
    searched_shots: int = 0


@dataclass
class _Snapshot:
    time_s: float
    state: np.ndarray
    sim_attrs: tuple[Any, ...]
    engine: Any


def _save(sim: Any, engine: Any) -> _Snapshot:
    m, d = sim.model, sim.data
    st = np.empty(mujoco.mj_stateSize(m, _STATE))
    mujoco.mj_getState(m, d, st, _STATE)
    return _Snapshot(sim.time, st, sim.body_state(), copy.copy(engine))


def _restore(sim: Any, snap: _Snapshot) -> Any:
    mujoco.mj_setState(sim.model, sim.data, snap.state, _STATE)
    mujoco.mj_forward(sim.model, sim.data)
    sim.restore_body_state(snap.sim_attrs)
    return copy.copy(snap.engine)


@dataclass
class HindsightSearch:
    """The re-simulation of one shot from its saved states."""

    session: Any
    shot: ShotSpec
    snapshots: list[_Snapshot] = field(default_factory=list)
    stats: HindsightStats = field(default_factory=HindsightStats)

    def branch(self, snap: _Snapshot, motion: str, cross_y: float) -> tuple[str, bool]:
        """Run `motion` from `snap` to the referee's decision: (outcome, touched)."""
        sim = self.session.sim
        p = sim.params
        eng = _restore(sim, snap)
        dt = p.physics_dt_s
        ms = p.motion_steps
        mdt = ms * dt
        kick_step = round(self.shot.rest_s / dt)
        step = round(snap.time_s / dt)
        end = min(kick_step + round(p.time_after_kick_s / dt), step + round(MAX_BRANCH_S / dt))
        ref = Referee(sim.field, p.ball_deceleration_m_s2, p.rest_speed_m_s, p.rest_time_s)
        ref.kicked = step > kick_step
        slip = SlipNoise(np.random.default_rng([self.shot.seed, 3]))
        head = HeadRequest(eng.head_yaw, eng.head_pitch)
        walking = motion == "sidestep"
        if not walking:
            eng.set_request(MotionRequest(motion), head)  # type: ignore[arg-type]
        t0 = sim.time
        kx = sim.base_pose.x
        while step < end and ref.outcome is None:
            if walking:
                b = sim.base_pose
                err = cross_y - b.y
                vy = max(-1.0, min(1.0, 8.0 * err))  # the engine clips to its top speed
                eng.set_request(MotionRequest("sidestep", WalkRequest(0.0, vy, 0.0)), head)
            if step <= kick_step < step + ms:
                if self.shot.pushes:
                    sim.kick(*self.shot.velocity_from(*sim.ball_position()[:2].tolist()))
                else:
                    sim.kick(*self.shot.velocity)
                ref.kicked = True
            sim.apply(eng.tick(mdt), slip)
            touched = sim.step(ms).keeper_touched_ball
            step += ms
            pos, vel = sim.ball_state()
            ref.update(sim.time, pos, vel, touched)
            if not ref.touched and ref.kicked and pos[0] < kx - PAST_KEEPER_M and vel[0] < 0:
                ref.outcome = None
                break  # out of reach: the ball does what it did with the keeper standing
        self.stats.branches += 1
        self.stats.simulated_s += sim.time - t0
        return (ref.outcome or "unreached"), ref.touched


def run_hindsight(
    session: Any, shot: ShotSpec, stats: HindsightStats | None = None
) -> tuple[EpisodeResult, str]:
    """The shot's hindsight episode: (result, the motion that kept it out or '')."""
    search = HindsightSearch(session, shot, stats=stats or HindsightStats())
    agent = session.agent
    penalty_kick = shot.origin.dist(session.world.field.penalty_mark(own=True)) <= PENALTY_SPOT_M
    lead_from = shot.rest_s if penalty_kick or shot.penalty_shootout else shot.rest_s - LEAD_S

    def grab(frame: Any, rec: Any) -> None:
        if frame.time_s >= lead_from - 1e-9:
            search.snapshots.append(_save(session.sim, agent.motion))

    base = session.run(shot, render=False, on_cycle=grab)
    on_goal = base.outcome not in KEPT_OUT
    if not on_goal:
        return base, ""
    search.stats.searched_shots += 1
    kx = base.keeper_track[-1][1] if base.keeper_track else shot.keeper_start.x
    t_arr, cross_y = _arrival(base.ball_track, kx)
    reaches = {r.name: time_to_full_reach(r) for r in agent.reaches}
    cands = []
    for snap in search.snapshots:
        if snap.time_s > min(t_arr, base.decided_time_s):
            continue
        for m in MOTIONS:
            ideal = t_arr - reaches.get(m, 0.5)
            cands.append((abs(snap.time_s - ideal), snap.time_s, m, snap))
    cands.sort(key=lambda c: (c[0], c[1], c[2]))
    for _, ts, m, snap in cands:
        outcome, touched = search.branch(snap, m, cross_y)
        if outcome in KEPT_OUT:
            res = copy.copy(base)
            res.outcome = outcome
            res.touched = touched
            res.motions = [*(x for x in base.motions if x[0] < ts), (ts, m)]
            return res, m
    return base, ""


def _arrival(track: list[tuple[float, float, float]], x_m: float) -> tuple[float, float]:
    """(time, y) where the (t, x, y) ball track passes x = x_m; the last point if never."""
    for (t0, x0, y0), (t1, x1, y1) in itertools.pairwise(track):
        if x0 >= x_m > x1:
            f = (x0 - x_m) / (x0 - x1)
            return t0 + f * (t1 - t0), y0 + f * (y1 - y0)
    if not track:
        return math.inf, 0.0
    return track[-1][0], track[-1][2]


def hindsight_episode(shot: ShotSpec, session: Any) -> EpisodeResult:
    """`run_hindsight` without the extras (the runner's entry)."""
    return run_hindsight(session, shot)[0]


__all__ = ["MOTIONS", "HindsightStats", "hindsight_episode", "run_hindsight"]
