"""How late a dive started from a walk blocks, run by run (issue 15): the bench's `--from-walk`
runs (a seeded walk request and duration, `MotionWorld.walk_first`, then the dive from whatever
the legs do), each with the torso's sideways velocity and the weight on the dive side's foot
when the dive starts, and how far out the probe balls were blocked (ball radius excluded) for
balls crossing 0.35-0.5 s after the start.

    nice -n 19 python scripts/dive_from_walk.py dive_left --runs 24 --seed 1000000

From the stand the dive blocks 0.6 m from 0.4 s on in every run (docs/simulated-world.md).
Transitions to try on the same runs (the same seed: the same walks): `--first-s` (the first
keyframe reached sooner or later, the rest shifted), `--roll-per-mps` (both ankle rolls of the
first keyframe changed by so much per m/s of the torso moving away from the dive's side, rad;
positive: more negative for a dive left, mirrored for the right; the simulator's velocity, more
than a joint layer could estimate), `--pre-s`
(the legs to the walk's standing pose first, feet down, then the dive)."""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys

import numpy as np

from goalie.bench.blocking import PROBE_HORIZON_S, BlockProbes, run_block_extent
from goalie.bench.motions import MotionWorld, SensorNoise, draw_disturbance
from goalie.config import Settings
from goalie.geometry.nao_joints import LOLA_JOINTS
from goalie.motion.joint_motion import JointKeyframe, JointMotion
from goalie.motion.walk import Walk, WalkParams

TIMES_S = (0.35, 0.4, 0.45, 0.5)
TARGET_M = 0.6
_LEGS = ("Hip", "Knee", "Ankle")


def variant(
    m: JointMotion,
    first_s: float | None,
    roll_rad: float,
    pre_s: float,
    legs_rad: tuple[tuple[str, float], ...],
) -> JointMotion:
    """`m` with its first keyframe at `first_s` (None: as it is; the rest shifted), both ankle
    rolls of it changed by `roll_rad` (positive: more negative for a dive left, mirrored), and
    `pre_s` > 0 seconds of the legs going to `legs_rad` first (every keyframe later by that)."""
    ks = list(m.keyframes)
    k0 = ks[0]
    if first_s is not None:
        shift = first_s - k0.t_s
        ks = [
            dataclasses.replace(k, t_s=first_s if i == 0 else k.t_s + shift)
            for i, k in enumerate(ks)
        ]
    if roll_rad:
        d = roll_rad if m.side == "right" else -roll_rad
        angles = tuple((j, a + d if j in ("LAnkleRoll", "RAnkleRoll") else a) for j, a in k0.angles)
        ks[0] = dataclasses.replace(ks[0], angles=angles)
    if pre_s > 0:
        pre = JointKeyframe(pre_s, "linear", legs_rad, ())
        ks = [pre] + [dataclasses.replace(k, t_s=k.t_s + pre_s) for k in ks]
    return dataclasses.replace(m, keyframes=tuple(ks))


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dive", choices=("dive_left", "dive_right"))
    ap.add_argument("--runs", type=int, default=24)
    ap.add_argument("--seed", type=int, default=1_000_000, help="tuning seeds: 1000000+")
    ap.add_argument("--first-s", type=float, default=None, help="the first keyframe's time, s")
    ap.add_argument("--roll-per-mps", type=float, default=0.0, help="ankle roll, rad per m/s")
    ap.add_argument("--pre-s", type=float, default=0.0, help="feet down first for so long, s")
    args = ap.parse_args(argv)
    w = MotionWorld(Settings())
    rng = np.random.default_rng(args.seed)
    m = w.motions[args.dive]
    stand = Walk(w.nao, WalkParams()).tick(0.0, None, None, w.stand)[0]
    legs = tuple(
        (j, float(stand[i])) for i, j in enumerate(LOLA_JOINTS) if any(x in j for x in _LEGS)
    )
    toward = 1.0 if args.dive == "dive_left" else -1.0
    late = np.zeros(len(TIMES_S), dtype=int)
    for i in range(args.runs):
        w.reset(draw_disturbance(rng))
        w.walk_first(rng)
        frame = w.robot_frame()
        c, s = math.cos(frame[2]), math.sin(frame[2])
        v = w.d.qvel[w.body.root_vadr : w.body.root_vadr + 2]
        vy = toward * (-s * v[0] + c * v[1])  # + towards the dive's side
        fsr = w.body.fsr(None, SensorNoise())
        left, right = sum(fsr.left_kg), sum(fsr.right_kg)
        load = (left if toward > 0 else right) / max(left + right, 1e-9)
        probes = BlockProbes(m.side, frame, w.ball_d / 2)
        roll = args.roll_per_mps * max(0.0, -vy)
        played = variant(m, args.first_s, roll, args.pre_s, legs)
        w.play(played, PROBE_HORIZON_S, lambda t, p=probes: p.update(t, w.m, w.d, w._geoms))
        ext = [run_block_extent(probes.grid(), t, w.ball_d / 2) for t in TIMES_S]
        late += np.array([e < TARGET_M - 1e-9 for e in ext])
        print(
            f"{i}: torso {vy:+.3f} m/s towards the dive, {load:.0%} of the weight on its"
            " side's foot; blocked at " + " / ".join(f"{e:.3f}" for e in ext) + " m",
            flush=True,
        )
    print(
        f"short of {TARGET_M} m at "
        + ", ".join(f"{t} s: {n} of {args.runs}" for t, n in zip(TIMES_S, late, strict=True))
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
