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
from the shot's seed (determinism); `HindsightStats` counts branches and simulated time.

Two bounds (`run_hindsight(..., causal=...)`):
- `hindsight` (plain): a motion may start at any cycle from `LEAD_S` before the kick; it
  knows the shot before the ball moves, so no keeper that reacts can reach it.
- `hindsight_causal`: the same search, but no motion starts before `ReactionLimits.earliest`
  of the shot: the exposure of the first camera frame after the kick in which the ball has
  moved measurably (`shot_seen_time`), plus the percepts' age and the decision latency the
  simulator models. Starts are then `decision_latency_s` after a cycle, as a keeper's
  requests reach its motion. This is the bound a keeper that only reacts can reach (it still
  knows, in hindsight, which motion and start keep the ball out)."""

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
from goalie.sim.oracle import OracleParams
from goalie.sim.params import SimParams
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
MEASURABLE_SIGMAS = 2.0
"""The ball has moved measurably in a frame once its displacement from where it would lie
without the kick exceeds this many standard deviations of one ball percept's position noise
at its distance from the keeper (per axis; one frame against a rest position the keeper has
averaged over many frames). 2: a still ball passes it in about 1 frame of 7 (Rayleigh), so
the causal bound is generous rather than late."""
_STATE = mujoco.mjtState.mjSTATE_INTEGRATION


@dataclass(frozen=True)
class ReactionLimits:
    """When a keeper that only reacts can first act on a shot; every figure from config."""

    frame_period_s: float
    """Camera frames and cognition cycles: `sim.cycle_steps` x `sim.physics_dt_s`, s."""
    percept_age_s: float
    """A frame's percepts reach the keeper this much later: `oracle.latency_frames` frames
    (the features tier; hindsight runs there), s."""
    decision_latency_s: float
    """A cycle's request reaches the motion this much later: `sim.decision_latency_s`, s."""
    ball_sigma_m: float
    """One ball percept's position noise at 0 m: `oracle.ball_sigma_m`, m."""
    ball_sigma_per_m: float
    """Its growth per metre of distance: `oracle.ball_sigma_per_m`."""

    @classmethod
    def from_params(cls, sim: SimParams, oracle: OracleParams) -> ReactionLimits:
        period = sim.cycle_steps * sim.physics_dt_s
        return cls(
            period,
            oracle.latency_frames * period,
            sim.decision_latency_s,
            oracle.ball_sigma_m,
            oracle.ball_sigma_per_m,
        )

    def earliest(self, seen_s: float) -> float:
        """The earliest time a motion can start on a shot first seen moving at `seen_s`."""
        return seen_s + self.percept_age_s + self.decision_latency_s


def shot_seen_time(
    ball_track: list[tuple[float, float, float]],
    keeper_track: list[tuple[float, float, float]],
    kick_s: float,
    limits: ReactionLimits,
) -> float:
    """The exposure time of the first camera frame after the kick in which the ball has moved
    measurably; inf if none. Tracks: (t, x, y) at every frame's exposure (the episode's
    `ball_track` and `keeper_track`). Displacement is measured from where the ball would lie
    without the kick: its position at the last frame at or before the kick, moved on at its
    velocity between the two frames before (zero for a resting ball; a dribbled ball rolls);
    measurable = more than `MEASURABLE_SIGMAS` x (ball_sigma_m + ball_sigma_per_m x the
    ball's distance to the keeper's base)."""
    before = [k for k, (t, _, _) in enumerate(ball_track) if t <= kick_s + 1e-6]
    if not before:
        return math.inf
    k0 = before[-1]
    t0, x0, y0 = ball_track[k0]
    vx = vy = 0.0
    if k0 >= 1:
        tp, xp, yp = ball_track[k0 - 1]
        vx, vy = (x0 - xp) / (t0 - tp), (y0 - yp) / (t0 - tp)
    for (t, x, y), (_, kx, ky) in zip(ball_track[k0 + 1 :], keeper_track[k0 + 1 :], strict=False):
        moved = math.hypot(x - x0 - vx * (t - t0), y - y0 - vy * (t - t0))
        sigma = limits.ball_sigma_m + limits.ball_sigma_per_m * math.hypot(x - kx, y - ky)
        if moved > MEASURABLE_SIGMAS * sigma:
            return t
    return math.inf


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

    def branch(
        self, snap: _Snapshot, motion: str, cross_y: float, delay_s: float = 0.0
    ) -> tuple[str, bool]:
        """Run `motion`, requested `delay_s` after `snap` (the body carrying on with what it
        did until then), to the referee's decision: (outcome, touched)."""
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
        start_s = snap.time_s + delay_s
        started = False
        t0 = sim.time
        kx = sim.base_pose.x
        while step < end and ref.outcome is None:
            # the request reaches the motion at a tick as in the episode (sim/episode.py)
            if not started and start_s <= sim.time + 0.5 * dt:
                started = True
                if not walking:
                    eng.set_request(MotionRequest(motion), head)  # type: ignore[arg-type]
            if walking and started:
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
    session: Any, shot: ShotSpec, stats: HindsightStats | None = None, causal: bool = False
) -> tuple[EpisodeResult, str]:
    """The shot's hindsight episode: (result, the motion that kept it out or ''). `causal`:
    no motion starts before a keeper that reacts could act (`ReactionLimits.earliest`)."""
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
    delay, earliest = 0.0, -math.inf
    if causal:
        lim = ReactionLimits.from_params(session.sim.params, session.oracle.params)
        delay = lim.decision_latency_s
        seen = shot_seen_time(base.ball_track, base.keeper_track, base.kick_time_s, lim)
        earliest = lim.earliest(seen)
    # Times are whole physics steps of MuJoCo's own (rounded) timestep: compare within half of one.
    tol = 0.5 * session.sim.params.physics_dt_s
    cands = []
    for snap in search.snapshots:
        ts = snap.time_s + delay
        if ts > min(t_arr, base.decided_time_s) or ts < earliest - tol:
            continue
        for m in MOTIONS:
            ideal = t_arr - reaches.get(m, 0.5)
            cands.append((abs(ts - ideal), ts, m, snap))
    cands.sort(key=lambda c: (c[0], c[1], c[2]))
    for _, ts, m, snap in cands:
        outcome, touched = search.branch(snap, m, cross_y, delay)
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


def hindsight_episode(shot: ShotSpec, session: Any, causal: bool = False) -> EpisodeResult:
    """`run_hindsight` without the extras (the runner's entry)."""
    return run_hindsight(session, shot, causal=causal)[0]


__all__ = [
    "MEASURABLE_SIGMAS",
    "MOTIONS",
    "HindsightStats",
    "ReactionLimits",
    "hindsight_episode",
    "run_hindsight",
    "shot_seen_time",
]
