"""Why a policy concedes: per-episode traces of the ball model, the shot prediction and the
policy's decisions after the kick, against the simulator's truth (issue 20,
docs/keeper-analysis.md).

    PYTHONPATH=src python scripts/keeper_analysis.py --suite penalty --n 60 --seed 7 \
        --policy ours,hulks,oracle --out runs/analysis

Writes `<out>/<suite>.json` (per policy: failure classes, reaction and lag figures) and
`<out>/<suite>_*.png` (velocity lag after the kick, decision times against the time the ball
needs, the crossing-point estimate over time). Evaluation only: it reads the truth, the keeper
does not."""

from __future__ import annotations

import argparse
import json
import math
import pickle
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from goalie.agent import CycleRecord
from goalie.behavior.defence_policy import DefenceInputs, DefencePolicy
from goalie.bench.runner import SettingsSpec
from goalie.bench.suites import make_suite
from goalie.modeling.prediction import line_crossing
from goalie.motion.reach import load_motion_reaches
from goalie.representations.behavior import DefenceDecision
from goalie.representations.sensor import SensorFrame
from goalie.sim.episode import run_episode
from goalie.sim.session import KeeperSession, load_world
from goalie.sim.simulator import Simulator

BLOCKS = ("dive_left", "dive_right", "plant", "squat")


class _Recorder:
    """Wraps a policy and keeps its last decision (the keeper asks at most once a cycle)."""

    def __init__(self, inner: DefencePolicy) -> None:
        self.inner = inner
        self.name = inner.name
        self.last: DefenceDecision | None = None

    def reset(self) -> None:
        self.inner.reset()

    def decide(self, inputs: DefenceInputs) -> DefenceDecision:
        self.last = self.inner.decide(inputs)
        return self.last


@dataclass
class Cycle:
    t: float
    """Seconds after the kick."""
    true_speed: float
    model_speed: float
    true_yk: float
    """Where the ball truly passes the keeper's y axis (robot frame), m."""
    true_tk: float
    est_yk: float
    est_yk_std: float
    est_tk: float
    est_tk_std: float
    p_goal: float
    decision: str
    reason: str


@dataclass
class Episode:
    index: int
    outcome: str
    cycles: list[Cycle] = field(default_factory=list)
    motions: list[tuple[float, str]] = field(default_factory=list)


def _trace(session: KeeperSession, shot: Any, index: int) -> Episode:
    rec = _Recorder(session.agent.behavior.policy)
    session.agent.behavior.policy = rec
    ep = Episode(index, "")
    kick = shot.rest_s
    decel = session.world.sim_params.ball_deceleration_m_s2

    def hook(frame: SensorFrame, r: CycleRecord) -> None:
        tr = frame.truth
        dt = frame.time_s - kick
        if tr is None or dt < -0.05:
            rec.last = None
            return
        me = tr.robot_pose
        rel = me.to_robot(tr.ball_position)
        c, s = math.cos(me.theta), math.sin(me.theta)
        fvx, fvy = tr.ball_velocity
        yk, tk = line_crossing(rel.x, rel.y, c * fvx + s * fvy, -s * fvx + c * fvy, 0.0, decel)
        sh = r.shot
        d = rec.last
        ep.cycles.append(
            Cycle(
                dt,
                math.hypot(*tr.ball_velocity),
                math.hypot(*r.ball.velocity) if r.ball.valid else math.nan,
                yk,
                tk,
                sh.keeper_crossing_y_m,
                sh.keeper_crossing_std_m,
                sh.time_to_keeper_s,
                sh.time_to_keeper_std_s,
                sh.goal_probability,
                d.action if d else "-",
                d.reason if d else "",
            )
        )
        rec.last = None

    r = session.run(shot, render=False, on_cycle=hook)
    session.agent.behavior.policy = rec.inner
    ep.outcome = r.outcome
    ep.motions = [(t - kick, n) for t, n in r.motions]
    return ep


def _first_block(ep: Episode) -> tuple[float, str] | None:
    for t, n in ep.motions:
        if t >= -0.5 and n in BLOCKS:
            return t, n
    return None


def _arrival(ep: Episode) -> tuple[float, float]:
    """(true y at the keeper's axis, seconds after the kick it gets there), from the first
    cycle after the kick whose truth has the ball moving."""
    for c in ep.cycles:
        if c.t > 0.0 and c.true_speed > 0.1 and math.isfinite(c.true_tk):
            return c.true_yk, c.t + c.true_tk
    return math.nan, math.nan


def classify(ep: Episode, reaches: dict[str, Any], ball_r: float) -> str:
    """Why a goal went in: no block / wrong side / late (the chosen motion did not reach far
    enough by the time the ball arrived) / too short (would never reach) / in time (the motion
    covered the crossing but the ball still went in)."""
    y, t_arr = _arrival(ep)
    fb = _first_block(ep)
    if fb is None:
        return "no block"
    t0, name = fb
    m = reaches[name]
    if (name == "dive_left" and y < -0.05) or (name == "dive_right" and y > 0.05):
        return "wrong side"
    need = abs(y) - ball_r
    if m.lateral_reach_m[-1] < need:
        return "too short"
    if m.reach_at(t_arr - t0) < need:
        return "late"
    return "in time"


def lag_frames(ep: Episode, frac: float = 0.8) -> float:
    """Seconds after the kick until the model's speed reaches `frac` of the true speed."""
    for c in ep.cycles:
        if c.t > 0.0 and c.true_speed > 0.1 and c.model_speed >= frac * c.true_speed:
            return c.t
    return math.nan


def per_cycle(
    eps: dict[str, list[Episode]], on_target: list[bool], cycles: int = 6
) -> dict[str, Any]:
    """Medians over the on-target shots, per cycle after the kick: model/true speed, |crossing
    error| and its predicted std, time error (estimate - truth) and its predicted std."""
    first = next(iter(eps.values()))
    rows = []
    for k in range(1, cycles + 1):
        lo, hi = (k - 0.5) / 30.0, (k + 0.5) / 30.0
        cs = [
            c
            for ep in first
            if on_target[ep.index]
            for c in ep.cycles
            if lo <= c.t < hi and c.true_speed > 0.1
        ]
        fin = [c for c in cs if math.isfinite(c.est_yk) and math.isfinite(c.est_tk)]

        def med(v: list[float]) -> float | None:
            return round(float(np.median(v)), 3) if v else None

        rows.append(
            {
                "t_s": round(k / 30.0, 3),
                "frac_with_estimate": round(len(fin) / len(cs), 3) if cs else None,
                "speed_ratio": med(
                    [c.model_speed / c.true_speed for c in cs if math.isfinite(c.model_speed)]
                ),
                "crossing_abs_err_m": med([abs(c.est_yk - c.true_yk) for c in fin]),
                "crossing_std_m": med([c.est_yk_std for c in fin]),
                "time_err_s": med([c.est_tk - c.true_tk for c in fin]),
                "time_abs_err_s": med([abs(c.est_tk - c.true_tk) for c in fin]),
                "time_std_s": med([c.est_tk_std for c in fin]),
            }
        )
    return {"policy": next(iter(eps)), "cycles": rows}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--suite", default="penalty")
    ap.add_argument("--n", type=int, default=60)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--policy", default="ours,hulks,oracle")
    ap.add_argument("--out", default="runs/analysis")
    ap.add_argument("--set", action="append", default=[], help="config override")
    ap.add_argument("--replot", metavar="PKL", help="only redraw and tabulate a saved run")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    if a.replot:
        with Path(a.replot).open("rb") as fh:
            saved = pickle.load(fh)
        _plots(a.suite, saved["eps"], saved["on_target"], out)
        print(json.dumps(per_cycle(saved["eps"], saved["on_target"]), indent=1))
        return
    world0 = load_world(SettingsSpec(overrides=tuple(a.set)).build())
    shots = make_suite(a.suite, world0.field, a.n, a.seed, world0.sim_params.ball_deceleration_m_s2)
    bare = Simulator(world0.field, world0.robot, world0.sim_params, False)
    on_target = [run_episode(bare, None, s, render=False).outcome == "goal" for s in shots]
    reaches = {m.name: m for m in load_motion_reaches()}
    ball_r = world0.field.ball_radius
    eps: dict[str, list[Episode]] = {}
    summary: dict[str, Any] = {"suite": a.suite, "n": a.n, "seed": a.seed, "policies": {}}
    for pol in a.policy.split(","):
        spec = SettingsSpec(overrides=(*a.set, f'agent.policy="{pol}"'))
        session = KeeperSession(load_world(spec.build()))
        eps[pol] = [_trace(session, s, i) for i, s in enumerate(shots)]
        session.close()
        classes: dict[str, int] = {}
        goals: list[dict[str, Any]] = []
        reac, slack = [], []
        for ep in eps[pol]:
            if not on_target[ep.index]:
                continue
            fb = _first_block(ep)
            _, t_arr = _arrival(ep)
            if fb is not None:
                reac.append(fb[0])
                slack.append(t_arr - fb[0])
            if ep.outcome == "goal":
                k = classify(ep, reaches, ball_r)
                classes[k] = classes.get(k, 0) + 1
                y, t_arr = _arrival(ep)
                goals.append(
                    {
                        "index": ep.index,
                        "cause": k,
                        "motion": fb[1] if fb else None,
                        "start_s": round(fb[0], 3) if fb else None,
                        "true_y_m": round(y, 3),
                        "arrival_s": round(t_arr, 3),
                    }
                )
        lags = [lag_frames(ep) for ep in eps[pol] if on_target[ep.index]]
        summary["policies"][pol] = {
            "on_target": sum(on_target),
            "saves": sum(1 for ep in eps[pol] if on_target[ep.index] and ep.outcome != "goal"),
            "goal_causes": classes,
            "block_start_median_s": float(np.median(reac)) if reac else None,
            "block_lead_median_s": float(np.median(slack)) if slack else None,
            "velocity_80pct_median_s": float(np.nanmedian(lags)) if lags else None,
            "goals": goals,
        }
    (out / f"{a.suite}.json").write_text(json.dumps(summary, indent=2))
    with (out / f"{a.suite}_episodes.pkl").open("wb") as fh:
        pickle.dump({"eps": eps, "on_target": on_target}, fh)
    print(json.dumps(summary, indent=2))
    _plots(a.suite, eps, on_target, out)


def _plots(suite: str, eps: dict[str, list[Episode]], on_target: list[bool], out: Path) -> None:
    first = next(iter(eps.values()))
    # 1. Ball-model speed as a fraction of the true speed after the kick.
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for ep in first:
        if not on_target[ep.index]:
            continue
        ts = [c.t for c in ep.cycles if c.t > 0 and c.true_speed > 0.1 and c.t < 0.35]
        fr = [
            c.model_speed / c.true_speed
            for c in ep.cycles
            if c.t > 0 and c.true_speed > 0.1 and c.t < 0.35
        ]
        ax.plot(ts, fr, color="#1f77b4", alpha=0.25, lw=0.8)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_ylim(0.0, 2.0)  # after the keeper's touch the ratio means nothing
    ax.set_xlabel("time after the kick [s]")
    ax.set_ylabel("model speed / true speed")
    ax.set_title(f"{suite}: ball-model velocity lag")
    fig.tight_layout()
    fig.savefig(out / f"{suite}_velocity_lag.png", dpi=100)
    plt.close(fig)
    # 2. When the block started against when the ball arrived, by outcome.
    fig, axes = plt.subplots(1, len(eps), figsize=(4 * len(eps), 3.8), sharey=True)
    for ax, (pol, es) in zip(np.atleast_1d(axes), eps.items(), strict=True):
        for ep in es:
            if not on_target[ep.index]:
                continue
            _, t_arr = _arrival(ep)
            fb = _first_block(ep)
            col = "#d62728" if ep.outcome == "goal" else "#2ca02c"
            if fb is None:
                ax.plot(t_arr, -0.05, "x", color=col, ms=4)
            else:
                ax.plot(t_arr, fb[0], "o", color=col, ms=3, alpha=0.8)
        lim = [0, 1.2]
        ax.plot(lim, lim, color="k", lw=0.8)
        ax.plot(lim, [v - 0.4 for v in lim], color="k", lw=0.8, ls="--")
        ax.set_title(f"{pol}")
        ax.set_xlabel("ball reaches keeper axis [s after kick]")
    np.atleast_1d(axes)[0].set_ylabel("block motion starts [s after kick] (x: none)")
    fig.suptitle(f"{suite}: red goal, green save; dashed: 0.4 s before arrival (dive full reach)")
    fig.tight_layout()
    fig.savefig(out / f"{suite}_decision_times.png", dpi=100)
    plt.close(fig)
    # 3. Crossing-point estimate error and its std over time.
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for ep in first:
        if not on_target[ep.index]:
            continue
        ts = [c.t for c in ep.cycles if 0 < c.t < 0.6 and math.isfinite(c.est_yk)]
        err = [
            abs(c.est_yk - c.true_yk)
            for c in ep.cycles
            if 0 < c.t < 0.6 and math.isfinite(c.est_yk)
        ]
        ax.plot(ts, err, color="#d62728", alpha=0.2, lw=0.8)
        sd = [c.est_yk_std for c in ep.cycles if 0 < c.t < 0.6 and math.isfinite(c.est_yk)]
        ax.plot(ts, sd, color="#1f77b4", alpha=0.2, lw=0.8)
    ax.set_ylim(0, 0.6)
    ax.set_xlabel("time after the kick [s]")
    ax.set_ylabel("metres")
    ax.set_title(f"{suite}: |crossing error| (red) and predicted std (blue)")
    fig.tight_layout()
    fig.savefig(out / f"{suite}_crossing_error.png", dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    main()
