"""Where the keeper's body is when the ball passes it: the same shots on either body, one
episode at a time, with the keeper's geoms and the ball followed at every motion tick (issue 15:
why the dynamic body's dives and squats block less than the kinematic one's).

    PYTHONPATH=src python scripts/block_diagnosis.py --body dynamic --policy oracle \\
        --shots 4,7,14 [--set motion.reach_table='"dynamic"'] --json out/diag_dynamic.json

Per episode: the outcome, the first defence motion and when it started (s after the kick), when
the ball's centre crossed the keeper's line (the x of the robot frame when the motion started,
robot axes) or first touched the keeper, how far out on the motion's side the ball then was
(`ball_lat_m`, centre), the farthest body point low enough to stop it then (`reach_m`, the
bench's measure, ball radius not included), how long the motion had run (`motion_age_s`), the
closest the ball came to any keeper geom over the whole episode (`min_gap_m`, MuJoCo's geom
distance; <= 0 touched) and the keeper geom it came closest to, and the torso height at the
crossing."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from goalie.bench.motions import low_reach
from goalie.bench.shot_selection import add_shot_arguments, open_shots
from goalie.sim.session import KeeperSession

DEFENCE = ("dive_left", "dive_right", "plant", "squat", "kick")
BALL_HEIGHT_M = 0.10
"""Body parts lower than this (the ball's diameter) can stop a rolling ball."""


def diagnose(session: KeeperSession, shot: Any) -> dict[str, Any]:
    sim = session.sim
    m, d = sim.model, sim.data
    geoms = sorted(sim._keeper_geoms)
    bg = sim._ball_geom
    rec: dict[str, Any] = {"min_gap_m": math.inf, "closest_geom": ""}
    state: dict[str, Any] = {"motion": "", "t0": math.nan, "frame": None, "crossed": False}
    step0 = sim.step
    agent = session.agent
    kick_t = shot.rest_s
    fromto = np.zeros(6)

    def step(n: int) -> Any:
        ev = step0(n)
        name = agent.motion.active
        if not state["motion"] and name in DEFENCE:
            state["motion"] = name
            state["t0"] = float(d.time)
            b = sim.base_pose
            state["frame"] = (b.x, b.y, b.theta)
        bx, by = float(d.xpos[sim._ball_body][0]), float(d.xpos[sim._ball_body][1])
        tb = d.xpos[sim._torso_body]
        if (bx - tb[0]) ** 2 + (by - tb[1]) ** 2 < 1.0:
            for g in geoms:
                dist = mujoco.mj_geomDistance(m, d, bg, g, 0.5, fromto)
                if dist < rec["min_gap_m"]:
                    rec["min_gap_m"] = float(dist)
                    rec["closest_geom"] = m.geom(g).name or f"{m.body(m.geom_bodyid[g]).name}"
                    rec["closest_geom_z_m"] = float(d.geom_xpos[g][2])
        frame = state["frame"]
        if frame is not None and not state["crossed"]:
            fx, fy, yaw = frame
            c, s = math.cos(yaw), math.sin(yaw)
            xr = c * (bx - fx) + s * (by - fy)
            if xr <= 0.0 or ev.keeper_touched_ball:
                state["crossed"] = True
                rec["at"] = "cross" if xr <= 0.0 else "touch"
                rec["frame"] = [round(v, 3) for v in frame]
                yr = -s * (bx - fx) + c * (by - fy)
                side = {"dive_left": "left", "dive_right": "right"}.get(state["motion"], "both")
                rec["ball_lat_m"] = round({"left": yr, "right": -yr}.get(side, abs(yr)), 3)
                rec["reach_m"] = round(low_reach(m, d, geoms, frame, side, BALL_HEIGHT_M), 3)
                rec["motion_age_s"] = round(float(d.time) - state["t0"], 3)
                rec["cross_after_kick_s"] = round(float(d.time) - kick_t, 3)
                rec["torso_z_m"] = round(float(tb[2]), 3)
        return ev

    sim.step = step  # type: ignore[method-assign]
    try:
        r = session.run(shot, render=False)
    finally:
        del sim.step
    rec["outcome"] = r.outcome
    rec["touched"] = r.touched
    rec["motion"] = state["motion"] or "none"
    rec["start_after_kick_s"] = round(state["t0"] - kick_t, 3) if state["motion"] else None
    rec["min_gap_m"] = round(rec["min_gap_m"], 3) if math.isfinite(rec["min_gap_m"]) else None
    rec["speed_m_s"] = round(shot.speed_m_s, 2)
    return rec


def main() -> None:
    ap = argparse.ArgumentParser()
    add_shot_arguments(ap, "oracle")
    ap.add_argument("--json")
    a = ap.parse_args()
    session, picked = open_shots(a)
    out = {}
    for i, shot in picked:
        r = diagnose(session, shot)
        out[i] = r
        print(i, json.dumps(r))
    session.close()
    if a.json:
        Path(a.json).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
