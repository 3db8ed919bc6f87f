"""Why a keeper did (not) start a defence motion: the same shots on either body, every cycle of
each episode recorded (issue 15: why `ours` saves fewer shots on the dynamic NAO than the
oracle there).

    PYTHONPATH=src python scripts/decision_trace.py --body dynamic --policy ours \\
        --shots 4,7,14 [--set policy_ours.ground_cost_per_s=0.0169] --json out/trace_dyn.json

Per cycle after the kick: the time since the kick, the keeper's activation trace (option ->
state -> skill), the motion that runs, the decision's action and reason, the policy's
candidates (`ours`: each allowed motion's value now and the best value after waiting), the
shot prediction the decision saw (goal probability, crossing y and its std, time to the keeper
and its std), the keeper's estimated and true pose and whether it was inside its penalty
area. Per episode: the outcome, the first defence motion and when it started, and a one-word
`why` for an episode without one (see `classify`)."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from goalie.agent import CycleRecord
from goalie.bench.suites import make_suite
from goalie.config import Settings
from goalie.modeling.prediction import line_crossing
from goalie.representations.sensor import SensorFrame
from goalie.sim.session import KeeperSession, load_world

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
                "gyro_z": _r(gz, 4),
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


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--body", choices=("kinematic", "dynamic"), required=True)
    ap.add_argument("--policy", default="ours")
    ap.add_argument("--suite", default="standard")
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--shots", required=True, help="comma-separated shot indices")
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument(
        "--pre", type=float, default=0.1, help="record from this long before the kick, s"
    )
    ap.add_argument("--json")
    a = ap.parse_args()
    s = Settings()
    for o in (f'sim.body="{a.body}"', f'agent.policy="{a.policy}"', *a.set):
        s.add_override(o)
    world = load_world(s)
    shots = make_suite(a.suite, world.field, a.n, a.seed, world.sim_params.ball_deceleration_m_s2)
    session = KeeperSession(world)
    out = {}
    for i in (int(x) for x in a.shots.split(",")):
        r = trace_episode(session, shots[i], a.pre)
        out[i] = r
        print(i, r["outcome"], r["motion"], r["start_after_kick_s"], r["why"])
    session.close()
    if a.json:
        Path(a.json).parent.mkdir(parents=True, exist_ok=True)
        Path(a.json).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
