"""Design the clearing kick by search: a seeded cross-entropy search over the keyframes of a
right-foot kick in joint space, each candidate played under physics on the dynamic NAO with the
ball where the keeper kicks it (`goalie.bench.motions.KICK_BALL_M`, drawn inside the keeper's
tolerances) and the bench's seeded small disturbances; the best is written as the motion file.

    nice -n 10 python scripts/kick_search.py --generations 15 --seed 0

writes src/goalie/motion/data/joint/kick.toml. The kick: shift the weight onto the left leg
(hip and ankle rolls), draw the right leg back, swing it through the ball, bring it back, stand.
Fitness per run: the ball's forward speed, if the keeper stays on its feet (else nothing).
`goalie bench motions --only kick --runs 100` then measures it (ball speed, success)."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from goalie.bench.motions import MotionWorld
from goalie.config import Settings
from goalie.motion.joint_motion import joint_motion_toml, parse_joint_motion

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "src" / "goalie" / "motion" / "data" / "joint" / "kick.toml"

# name, start, sigma, low, high (degrees or seconds)
PARAMS = (
    ("shift_roll", 8.0, 3.0, 4.0, 20.0),
    ("t_shift", 0.30, 0.05, 0.15, 0.6),
    ("back_hip", 5.0, 8.0, -20.0, 27.0),
    ("back_knee", 40.0, 12.0, 20.0, 120.0),
    ("back_ankle", -35.0, 10.0, -67.0, 20.0),
    ("t_back", 0.25, 0.05, 0.1, 0.5),
    ("swing_hip", -65.0, 10.0, -88.0, 0.0),
    ("swing_knee", 30.0, 10.0, -5.0, 80.0),
    ("swing_ankle", 0.0, 10.0, -60.0, 50.0),
    ("t_swing", 0.2, 0.04, 0.06, 0.4),
    ("swing_roll", 0.0, 4.0, -15.0, 15.0),
)
STAND = {"HipPitch": -20.05, "KneePitch": 48.03, "AnklePitch": -27.98}


def motion_data(p: dict[str, float]) -> dict[str, object]:
    r = p["shift_roll"]
    shift = {"LHipRoll": -r, "RHipRoll": -r, "LAnkleRoll": r, "RAnkleRoll": r}
    t1 = p["t_shift"]
    t2 = t1 + p["t_back"]
    t3 = t2 + p["t_swing"]
    rr = -r + p["swing_roll"]
    kfs = [
        {"t_s": t1, "stiffness": {"all": 1.0, "arms": 0.6}, "deg": shift},
        {
            "t_s": t2,
            "deg": {
                **shift,
                "RHipRoll": rr,
                "RHipPitch": p["back_hip"],
                "RKneePitch": p["back_knee"],
                "RAnklePitch": p["back_ankle"],
            },
        },
        {
            "t_s": t3,
            "interpolation": "ease_in",
            "deg": {
                "RHipPitch": p["swing_hip"],
                "RKneePitch": p["swing_knee"],
                "RAnklePitch": p["swing_ankle"],
            },
        },
        {
            "t_s": t3 + 0.25,
            "deg": {"RHipPitch": -30.0, "RKneePitch": 70.0, "RAnklePitch": -35.0, **shift},
        },
        {
            "t_s": t3 + 0.65,
            "deg": {
                **{f"{s}{j}": v for s in "LR" for j, v in STAND.items()},
                **{k: 0.0 for k in shift},
            },
        },
    ]
    for k in kfs:
        k["t_s"] = round(float(k["t_s"]), 3)  # type: ignore[arg-type]
        k["deg"] = {j: round(float(v), 2) for j, v in k["deg"].items()}  # type: ignore[attr-defined]
    return {"name": "kick", "side": "both", "falls": False, "keyframes": kfs}


def _params(v: NDArray[np.float64]) -> dict[str, float]:
    return {name: float(x) for (name, *_), x in zip(PARAMS, v, strict=True)}


def score(
    world: MotionWorld, v: NDArray[np.float64], runs: int, seed: int
) -> tuple[float, float, float]:
    """Mean fitness, success rate, median ball speed over `runs` seeded runs."""
    m = parse_joint_motion(motion_data(_params(v)), "kick candidate")
    rng = np.random.default_rng(seed)
    res = [world.run("kick", rng, m) for _ in range(runs)]
    # the ball's speed counts when the keeper stays on its feet (a fall spoils the kick)
    fell = [math.isfinite(r.time_to_ground_s) for r in res]
    fit = [
        max(0.0, r.ball_speed_mps) * (0.1 if f else 1.0) + (0.0 if f else 0.3)
        for r, f in zip(res, fell, strict=True)
    ]
    ok = [r.success for r in res]
    speed = float(np.median([r.ball_speed_mps for r in res]))
    return float(np.mean(fit) - 0.5 * np.std(fit)), float(np.mean(ok)), speed


def write_toml(path: Path, data: dict[str, object], note: str) -> None:
    path.write_text(joint_motion_toml("kick", data["keyframes"], note))  # type: ignore[arg-type]


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--generations", type=int, default=15)
    ap.add_argument("--population", type=int, default=12)
    ap.add_argument("--elite", type=int, default=3)
    ap.add_argument("--runs", type=int, default=4)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args(argv)
    world = MotionWorld(Settings())
    lo = np.array([p[3] for p in PARAMS])
    hi = np.array([p[4] for p in PARAMS])
    mean = np.array([p[1] for p in PARAMS])
    sigma = np.array([p[2] for p in PARAMS])
    rng = np.random.default_rng(args.seed)
    best = (-math.inf, 0.0, 0.0)
    best_v = mean.copy()
    for g in range(args.generations):
        cands = [mean] + [
            np.clip(mean + sigma * rng.standard_normal(mean.size), lo, hi)
            for _ in range(args.population - 1)
        ]
        scored = [(score(world, c, args.runs, args.seed * 1000 + g), c) for c in cands]
        scored.sort(key=lambda x: -x[0][0])
        elite = np.array([c for _, c in scored[: args.elite]])
        mean = elite.mean(axis=0)
        sigma = np.maximum(
            0.7 * sigma + 0.3 * elite.std(axis=0), 0.1 * np.array([p[2] for p in PARAMS])
        )
        top = scored[0][0]
        if top[0] > best[0]:
            best, best_v = top, scored[0][1]
        print(
            f"gen {g}: fitness {top[0]:.2f} success {top[1]:.0%} ball {top[2]:.2f} m/s"
            f" (best {best[0]:.2f})",
            flush=True,
        )
    check = score(world, best_v, 20, 10_000 + args.seed)
    print(f"best on 20 fresh runs: success {check[1]:.0%}, median ball speed {check[2]:.2f} m/s")
    note = (
        "Clearing kick with the right foot (thesis §5.2: after a save the keeper clears the\n"
        "ball): "
        "the weight onto the left leg, the right leg drawn back, swung through the ball, back,\n"
        "stand. Found by scripts/kick_search.py"
        f" --generations {args.generations} --population {args.population}"
        f" --runs {args.runs} --seed {args.seed}\n"
        "(a cross-entropy search under physics, the ball where the keeper kicks it;\n"
        f"on 20 fresh runs {check[1]:.0%} success, median ball speed {check[2]:.2f} m/s).\n"
        "Measured by goalie bench motions (ball_speed_mps, success_rate)."
    )
    write_toml(args.out, motion_data(_params(best_v)), note)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
