"""An open-loop comparison of the defence policies on identical synthetic shots (no physics):
a keeper standing at its home position, a perfect head, percepts of the oracle's noise model
(position noise, misses, false positives, latency), our ball filter and shot prediction feeding
every policy, and the motions' reach tables (the stand-in of `default_reaches` unless the
motion data files provide them).

A policy's first blocking decision (dive, plant, squat) commits the keeper: the shot is saved if
that motion, started then, covers the true ball where it passes the keeper's y axis at the time
it gets there. A walking decision (sidestep, walk_intercept) commits the walking motion, unless a
blocking decision follows; it saves if the walk's reach covers the true crossing in time and its
target is within the body of it. Without a decision the keeper stands (covering ±60 mm).
This is an approximation of the closed loop (`goalie bench shots` runs the real thing); it is
meant for tuning and for a first look at the decision rules side by side."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from goalie.behavior.defence_policy import DefenceInputs
from goalie.behavior.policies import make_policy, truth_channel
from goalie.behavior.policies.common import covers, find
from goalie.behavior.policies.default_reaches import default_reaches
from goalie.config import Settings
from goalie.geometry.field import FieldDimensions, FieldGeometry
from goalie.geometry.frames import FieldXY, Pose2D, RobotXY
from goalie.modeling.ball_filter import BallFilter, BallFilterInputs, BallFilterParams
from goalie.modeling.prediction import line_crossing
from goalie.modeling.shot_prediction import ShotPredictionParams, ShotPredictor
from goalie.representations.modeling import RobotPoseEstimate
from goalie.representations.motion import MotionReach
from goalie.representations.perception import BallPercept, Percepts, diag_cov
from goalie.representations.sensor import GroundTruth

DT = 1.0 / 30.0
BLOCKING = frozenset({"dive_left", "dive_right", "plant", "squat"})
WALKS = {"sidestep": "sidestep", "walk_intercept": "walk"}
FALLS = frozenset({"dive_left", "dive_right", "plant"})


@dataclass(frozen=True)
class NoiseModel:
    """The oracle's ball noise (config/oracle.toml)."""

    sigma_m: float
    sigma_per_m: float
    miss_rate: float
    false_positive_rate: float
    latency_frames: int


def _ball_state(
    origin: FieldXY, vel: tuple[float, float], t_kick: float, t: float, decel: float
) -> tuple[float, float, float, float]:
    if t <= t_kick:
        return origin.x, origin.y, 0.0, 0.0
    v = math.hypot(*vel)
    ux, uy = vel[0] / v, vel[1] / v
    tau = min(t - t_kick, v / decel)
    s = v * tau - 0.5 * decel * tau * tau
    sp = v - decel * tau
    return origin.x + ux * s, origin.y + uy * s, ux * sp, uy * sp


def motion_reaches() -> tuple[MotionReach, ...]:
    """The motion data files' reaches if the motion package provides them, else the stand-in."""
    try:
        from goalie.motion.reach import load_motion_reaches

        r = load_motion_reaches()
        return tuple(r)
    except Exception:
        return default_reaches()


def run_decision_bench(
    settings: Settings,
    n: int,
    seed: int,
    policies: Sequence[str],
    progress: Callable[[int], None] | None = None,
) -> dict[str, object]:
    from goalie.sim.oracle import OracleParams
    from goalie.sim.params import SimParams
    from goalie.sim.shots import random_shots

    field = FieldGeometry(settings.load(FieldDimensions, "field"))
    op = settings.load(OracleParams, "oracle")
    noise = NoiseModel(
        op.ball_sigma_m,
        op.ball_sigma_per_m,
        op.miss_rate,
        op.false_positive_rate,
        op.latency_frames,
    )
    decel = settings.load(SimParams, "sim").ball_deceleration_m_s2
    fparams = settings.load(BallFilterParams, BallFilter.NAME)
    sparams = settings.load(ShotPredictionParams, ShotPredictor.NAME)
    motions = motion_reaches()
    r_ball = field.ball_radius
    keeper = Pose2D(field.own_goal_line_x + 0.25, 0.0, 0.0)
    est = RobotPoseEstimate(keeper, ((1e-4, 0, 0), (0, 1e-4, 0), (0, 0, 1e-4)), True)
    pols = {name: make_policy(name, settings, field) for name in policies}
    tallies = {name: {"save": 0, "goal": 0, "miss": 0, "false_fall": 0} for name in policies}
    lead: dict[str, list[float]] = {name: [] for name in policies}
    goals_possible = 0
    for i, shot in enumerate(random_shots(field, n, seed)):
        rng = np.random.default_rng([seed, i, 7])
        vel = shot.velocity
        t_end = shot.rest_s + 6.0
        frames = []
        queue: list[Percepts] = []
        t = 0.0
        while t < t_end:
            x, y, vx, vy = _ball_state(shot.origin, vel, shot.rest_s, t, decel)
            rel = keeper.to_robot(FieldXY(x, y))
            balls: list[BallPercept] = []
            if rng.random() >= noise.miss_rate:
                sg = noise.sigma_m + noise.sigma_per_m * rel.distance
                z = RobotXY(rel.x + sg * rng.standard_normal(), rel.y + sg * rng.standard_normal())
                balls.append(BallPercept(z, diag_cov(sg, sg), 0.95))
            if rng.random() < noise.false_positive_rate:
                fp = RobotXY(rng.uniform(0.3, 4.0), rng.uniform(-2.0, 2.0))
                balls.append(BallPercept(fp, diag_cov(0.3, 0.3), 0.4))
            queue.append(Percepts(t, tuple(balls)))
            perc = queue.pop(0) if len(queue) > noise.latency_frames else Percepts(t)
            frames.append((t, (x, y, vx, vy), rel, perc))
            if t > shot.rest_s and (x < keeper.x - 0.3 or math.hypot(vx, vy) < 1e-6):
                break
            t += DT
        # The truth if the keeper does nothing.
        yc, tc = line_crossing(shot.origin.x, shot.origin.y, *vel, field.own_goal_line_x, decel)
        goal = math.isfinite(tc) and abs(yc) < field.dims.goal_inner_width_m / 2.0
        goals_possible += int(goal)
        for name, pol in pols.items():
            pol.reset()
            filt = BallFilter(fparams)
            pred = ShotPredictor(sparams, field)
            commit: tuple[str, float, float] | None = None  # action, time, target
            for t, (x, y, vx, vy), _rel, perc in frames:
                ball = filt.step(BallFilterInputs(perc, Pose2D(0.0, 0.0, 0.0), est, t))
                sp = pred.step(ball, est)
                chan = truth_channel(pol)
                if chan is not None:  # the oracle only
                    chan.put(GroundTruth(keeper, FieldXY(x, y), (vx, vy), r_ball))
                d = pol.decide(DefenceInputs(t, ball, sp, est, perc, motions, True, False))
                if d.action in BLOCKING and (commit is None or commit[0] in WALKS):
                    commit = (d.action, t, d.target_y_m)
                    break
                if d.action in WALKS and commit is None:
                    commit = (d.action, t, d.target_y_m)
            outcome = "goal" if goal else "miss"
            if commit is None:
                t0, mname = shot.rest_s + DT, "stand"
            else:
                t0 = commit[1]
                mname = WALKS.get(commit[0], commit[0])
            x, y, vx, vy = _ball_state(shot.origin, vel, shot.rest_s, t0, decel)
            rel = keeper.to_robot(FieldXY(x, y))
            yk, tk = line_crossing(rel.x, rel.y, vx, vy, 0.0, decel)
            m = find(motions, mname)
            if goal and m is not None and math.isfinite(tk):
                ok = covers(m, yk, tk if commit is not None else 0.0, r_ball)
                if commit is not None and commit[0] in WALKS:
                    ok = ok and abs(commit[2] - yk) <= 0.06 + r_ball
                if ok:
                    outcome = "save"
                    lead[name].append(tk)
            tallies[name][outcome] += 1
            if not goal and commit is not None and commit[0] in FALLS:
                tallies[name]["false_fall"] += 1
        if progress is not None:
            progress(i)
    out: dict[str, object] = {"shots": n, "goal_bound": goals_possible}
    for name in policies:
        t_ = tallies[name]
        threats = t_["save"] + t_["goal"]
        nongoal = n - goals_possible
        out[name] = {
            **t_,
            "save_rate": t_["save"] / threats if threats else 0.0,
            "false_fall_rate": t_["false_fall"] / nongoal if nongoal else 0.0,
            "decision_lead_s_median": float(np.median(lead[name])) if lead[name] else math.nan,
        }
    return out
