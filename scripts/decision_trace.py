"""Why a keeper did (not) start a defence motion: the same shots on either body, every cycle of
each episode recorded (issue 15: why `ours` saves fewer shots on the dynamic NAO than the
oracle there).

    PYTHONPATH=src python scripts/decision_trace.py --body dynamic --policy ours \\
        --shots 4,7,14 [--set policy_ours.ground_cost_per_s=0.0169] --json out/trace_dyn.json
    PYTHONPATH=src python scripts/decision_trace.py plot out/trace_kin.json:kinematic \\
        out/trace_dyn.json:dynamic --shot 4 --out docs/dynamic-keeper-trace.png

Per cycle after the kick: the time since the kick, the keeper's activation trace (option ->
state -> skill), the motion that runs, the decision's action and reason, the policy's
candidates (`ours`: each allowed motion's value now and the best value after waiting), the
shot prediction the decision saw (goal probability, crossing y and its std, time to the keeper
and its std), the frame's ball percepts (`seen`) and head angles, the keeper's estimated and
true pose and whether it was inside its penalty area. Per episode: the outcome, the first
defence motion and when it started, and a one-word `why` for an episode without one (see
`classify`)."""

from __future__ import annotations

import argparse
import itertools
import json
import math
from pathlib import Path
from typing import Any

from goalie.agent import CycleRecord
from goalie.bench.shot_selection import add_shot_arguments, open_shots
from goalie.modeling.prediction import line_crossing
from goalie.representations.sensor import SensorFrame
from goalie.sim.session import KeeperSession

DEFENCE = ("dive_left", "dive_right", "plant", "squat")


def _r(v: float, n: int = 3) -> float | None:
    return round(v, n) if math.isfinite(v) else None


def trace_episode(session: KeeperSession, shot: Any, pre_s: float = 0.1) -> dict[str, Any]:
    agent = session.agent
    kick = shot.rest_s
    decel = session.world.sim_params.ball_deceleration_m_s2
    rows: list[dict[str, Any]] = []

    def hook(frame: SensorFrame, rec: CycleRecord) -> None:
        t = frame.time_s - kick
        if t < -pre_s:
            return
        s = rec.shot
        last = agent.behavior.last_decision
        tr = frame.truth
        me = rec.pose.pose
        mu_true, tk_true = math.nan, math.nan
        if tr is not None:  # where and when the ball really crosses the keeper's y axis
            rp = tr.robot_pose
            rel = rp.to_robot(tr.ball_position)
            c, sn = math.cos(rp.theta), math.sin(rp.theta)
            vx, vy = tr.ball_velocity
            mu_true, tk_true = line_crossing(
                rel.x, rel.y, c * vx + sn * vy, -sn * vx + c * vy, 0.0, decel
            )
        odo = frame.odometry
        used = agent.representations.get("odometry", odo)  # the keeper's (gyro-fused) odometry
        w = rec.behavior.motion.walk
        cand: dict[str, float] = getattr(agent.policy, "candidates", {})
        gz = frame.imu.gyro_radps[2] if frame.imu is not None else math.nan
        rows.append(
            {
                "t": round(t, 3),
                "trace": "/".join(x.split(" ")[0] for x in rec.behavior.trace),
                "motion": agent.motion.active,
                "request": rec.behavior.motion.kind,
                "walk": [round(v, 3) for v in (w.vx, w.vy, w.vtheta)],
                "action": last.action,
                "reason": last.reason,
                "cand": {k: round(v, 3) for k, v in cand.items()},
                "g": _r(s.goal_probability, 2),
                "mu": _r(s.keeper_crossing_y_m),
                "sigma": _r(s.keeper_crossing_std_m),
                "t_k": _r(s.time_to_keeper_s),
                "t_std": _r(s.time_to_keeper_std_s),
                "pose": [round(me.x, 3), round(me.y, 3), round(me.theta, 3)],
                "true": [
                    round(tr.robot_pose.x, 3),
                    round(tr.robot_pose.y, 3),
                    round(tr.robot_pose.theta, 3),
                ]
                if tr is not None
                else None,
                "fallen": frame.fallen,
                "mu_true": _r(mu_true),
                "t_k_true": _r(tk_true),
                "odo": [round(odo.x, 3), round(odo.y, 3), round(odo.theta, 4)],
                "odo_used": [round(used.x, 3), round(used.y, 3), round(used.theta, 4)],
                "gyro_z": _r(gz, 4),
                "seen": len(rec.percepts.balls),
                "head": [round(frame.joints.head_yaw, 3), round(frame.joints.head_pitch, 3)],
            }
        )

    r = session.run(shot, render=False, on_cycle=hook)
    first = next(((t, m) for t, m in r.motions if m in DEFENCE), None)
    out: dict[str, Any] = {
        "outcome": r.outcome,
        "motion": first[1] if first else "none",
        "start_after_kick_s": round(first[0] - kick, 3) if first else None,
        "speed_m_s": round(shot.speed_m_s, 2),
        "cycles": rows,
    }
    out["why"] = classify(out)
    return out


def classify(ep: dict[str, Any]) -> str:
    """For an episode with no defence motion, the first reason that held on the last cycles
    before the ball passed: 'state' (the keeper's option was not one that may save: seeking the
    ball or the goal, getting up), 'threat' (the policy saw no threat), 'stand' (standing was
    worth as much), 'wait' (it waited to the end), 'other'."""
    if ep["motion"] != "none":
        return "moved"
    rows = [c for c in ep["cycles"] if c["t"] >= 0.0 and c["t_k"] is not None and c["t_k"] > 0.0]
    if not rows:
        return "no-track"
    kinds = []
    for c in rows:
        state = c["trace"]
        if not any(x in state for x in ("Defending", "Positioning")):
            kinds.append("state")
        elif "no threat" in c["reason"] or "no ball" in c["reason"]:
            kinds.append("threat")
        elif "standing covers" in c["reason"]:
            kinds.append("stand")
        elif "wait" in c["reason"]:
            kinds.append("wait")
        else:
            kinds.append("other")
    return kinds[-1]


def plot(runs: list[str], shot: str, out: str) -> None:
    """Four panels from traces of the same shots (`FILE:LABEL` each): (a) the crossing point's
    error (estimate - truth, robot frame) against the true time to the keeper, median over the
    shots per 0.1 s; (b) shot `shot`: the estimated crossing point of each run and the truth
    over time; (c) the same shot, while the keeper walks or stands: the heading change per
    cycle of the odometry the keeper used minus the torso's true one; (d) how far out (|y|) the
    ball really passed the keeper when it was 0.45 s away."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    data = [(f.split(":")[1], json.loads(Path(f.split(":")[0]).read_text())) for f in runs]
    fig, ax = plt.subplots(2, 2, figsize=(12, 8.5))
    bins = np.arange(0.0, 1.6, 0.1)
    for label, d in data:
        xs, ys = [], []
        for e in d.values():
            for c in e["cycles"]:
                ok = c["mu"] is not None and c["mu_true"] is not None and c["t_k_true"] is not None
                if ok and "Saving" not in c["trace"] and "Holding" not in c["trace"]:
                    xs.append(c["t_k_true"])
                    ys.append(abs(c["mu"] - c["mu_true"]))
        xa, ya = np.array(xs), np.array(ys)
        med = [
            np.median(ya[(xa >= b) & (xa < b + 0.1)])
            if np.any((xa >= b) & (xa < b + 0.1))
            else np.nan
            for b in bins
        ]
        ax[0, 0].plot(bins + 0.05, med, marker="o", label=label)
    ax[0, 0].set(
        xlabel="true time until the ball crosses the keeper's y axis, s",
        ylabel="|estimated - true crossing y|, m (median)",
        yscale="log",
        title="(a) crossing-point error, the same shots",
    )
    ax[0, 0].legend(fontsize=8)
    ax[0, 0].invert_xaxis()
    for k, (label, d) in enumerate(data):
        e = d.get(shot)
        if e is None:
            continue
        cs = [c for c in e["cycles"] if c["t"] >= 0.0]
        t = [c["t"] for c in cs]
        ax[0, 1].plot(t, [c["mu"] if c["mu"] is not None else np.nan for c in cs], label=label)
        ax[0, 1].plot(
            t,
            [c["mu_true"] if c["mu_true"] is not None else np.nan for c in cs],
            ls=":",
            color=f"C{k}",
        )
        # the odometry the keeper used (the fused one where recorded), per cycle, before the
        # defence motion: the torso's heading swings with the steps
        key = "odo_used" if "odo_used" in cs[0] else "odo"
        walk = [c for c in cs if c["motion"] in ("walk", "stand")]
        tw = [c["t"] for c in walk[1:]]
        err = [
            math.remainder((b[key][2] - a[key][2]) - (b["true"][2] - a["true"][2]), 2 * math.pi)
            for a, b in itertools.pairwise(walk)
        ]
        ax[1, 0].plot(tw, err, color=f"C{k}", label=label, lw=1.0)
        start = e["start_after_kick_s"]
        if start is not None:
            ax[0, 1].axvline(start, color=f"C{k}", lw=0.8)
    ax[0, 1].set(
        xlabel="s after the kick",
        ylabel="crossing y (robot frame), m",
        title=f"(b) shot {shot}: estimate (solid), truth (dotted), dive start (line)",
        ylim=(-1.5, 1.5),
    )
    ax[0, 1].legend(fontsize=8)
    ax[1, 0].set(
        xlabel="s after the kick",
        ylabel="odometry minus true heading change, rad per cycle",
        title=f"(c) shot {shot}: heading error of the odometry used, per cycle",
    )
    ax[1, 0].legend(fontsize=8)
    outs = []
    for label, d in data:
        vals = []
        for e in d.values():
            c = next(
                (
                    c
                    for c in e["cycles"]
                    if c["t_k_true"] is not None and c["t"] >= 0.0 and c["t_k_true"] <= 0.45
                ),
                None,
            )
            if c is not None and c["mu_true"] is not None:
                vals.append(abs(c["mu_true"]))
        outs.append((label, vals))
    ax[1, 1].boxplot([v for _, v in outs], tick_labels=[lbl for lbl, _ in outs])
    ax[1, 1].axhline(0.625 + 0.05, color="k", lw=0.8, ls="--")
    ax[1, 1].text(0.55, 0.68, "dynamic dive's block + ball radius", fontsize=8)
    ax[1, 1].set(
        ylabel="|true crossing y| 0.45 s before, m",
        title="(d) how far out the ball passed the keeper",
    )
    ax[1, 1].tick_params(axis="x", labelsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def main() -> None:
    import sys

    if len(sys.argv) > 1 and sys.argv[1] == "plot":
        pp = argparse.ArgumentParser(prog="decision_trace.py plot")
        pp.add_argument("runs", nargs="+", help="FILE.json:LABEL")
        pp.add_argument("--shot", default="4")
        pp.add_argument("--out", required=True)
        b = pp.parse_args(sys.argv[2:])
        plot(b.runs, b.shot, b.out)
        return
    ap = argparse.ArgumentParser()
    add_shot_arguments(ap, "ours")
    ap.add_argument(
        "--pre", type=float, default=0.1, help="record from this long before the kick, s"
    )
    ap.add_argument("--json")
    a = ap.parse_args()
    session, picked = open_shots(a)
    out = {}
    for i, shot in picked:
        r = trace_episode(session, shot, a.pre)
        out[i] = r
        print(i, r["outcome"], r["motion"], r["start_after_kick_s"], r["why"])
    session.close()
    if a.json:
        Path(a.json).parent.mkdir(parents=True, exist_ok=True)
        Path(a.json).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
