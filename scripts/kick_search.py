"""Design the kick by search: a seeded cross-entropy search over a right-foot kick, each
candidate played under physics on the dynamic NAO from the striker's approach
(`goalie.bench.motions.kick_from_approach`: the walk to the kick pose behind the ball, the walk
standing, then the kick) with the bench's seeded small disturbances; the best is written as the
motion file (joint keyframes).

    python scripts/kick_search.py --generations 20 --population 16 --elite 4 --runs 4 --seed 1000000

writes src/goalie/motion/data/joint/kick.toml (and the parameters beside `--out` as .json, which
`--init` starts a further search from). The kick: both legs to a stance with the weight on the
left leg (hip and ankle rolls), the right ankle lifted, drawn back, swung through a hit point to
a follow-through point (Cartesian points turned into joint angles by the leg's inverse
kinematics), back, stand. Fitness per run: the ball's rolling speed (capped at
`SPEED_CAP_MPS`) scaled down by its direction error (nothing at `DIRECTION_ZERO_RAD`), if the
body stays on its feet (else nothing). Tuning seeds 1000000+; `goalie bench motions --only kick
--runs 100 --seed 0` then measures it."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from goalie.bench.motions import MotionWorld, kick_from_approach
from goalie.config import Settings
from goalie.geometry.nao_model import joint_limits
from goalie.motion.joint_motion import joint_motion_toml, parse_joint_motion
from goalie.motion.walk import leg_ik

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "src" / "goalie" / "motion" / "data" / "joint" / "kick.toml"

# name, start, sigma, low, high (degrees, metres or seconds)
PARAMS = (
    ("shift_roll", 9.5, 2.0, 4.0, 16.0),
    ("t_shift", 0.34, 0.05, 0.2, 0.6),
    ("lift_h", 0.03, 0.01, 0.01, 0.06),
    ("t_lift", 0.12, 0.04, 0.06, 0.3),
    ("back_x", -0.08, 0.02, -0.14, -0.02),
    ("back_h", 0.04, 0.015, 0.01, 0.08),
    ("t_back", 0.15, 0.04, 0.08, 0.4),
    ("hit_x", 0.03, 0.015, -0.02, 0.07),
    ("hit_h", 0.02, 0.008, 0.005, 0.045),
    ("t_hit", 0.12, 0.03, 0.05, 0.3),
    ("thr_x", 0.11, 0.02, 0.05, 0.16),
    ("thr_h", 0.04, 0.015, 0.01, 0.08),
    ("t_thr", 0.08, 0.03, 0.04, 0.2),
    ("support_hip", 0.0, 4.0, -15.0, 15.0),
    ("support_ankle", 0.0, 4.0, -15.0, 15.0),
    ("t_recover", 0.3, 0.06, 0.15, 0.6),
)
STAND = {"HipPitch": -20.05, "KneePitch": 48.03, "AnklePitch": -27.98}
LEG_M = 0.185
"""The stand's hip joint to ankle, metres (thigh 0.1 m, tibia 0.103 m at the knee's 48 deg)."""
SPEED_CAP_MPS = 2.0
"""Faster than the fastest NAO kick (B-Human's 1.8 m/s, FACTS §3) counts no more."""
DIRECTION_ZERO_RAD = math.radians(20.0)
"""A run's speed counts less the more its direction errs, nothing at this error."""


def _swing(roll_deg: float, x: float, h: float) -> dict[str, float]:
    """The right leg's joints (degrees) that put its ankle `x` ahead of the hip and `h` above
    its standing height, under the hip's shifted place (the stance rolls the hips left by
    LEG_M sin(roll)), the sole flat."""
    r = math.radians(roll_deg)
    z = -(LEG_M * math.cos(r) - h)
    y = -LEG_M * math.sin(r)
    hr, hp, kn, ap, ar = leg_ik(x, y, z)
    names = ("RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch", "RAnkleRoll")
    lim = joint_limits()
    # a point out of the leg's reach: the nearest pose inside the joints' limits
    return {
        n: math.degrees(min(max(v, lim[n][0] + 1e-3), lim[n][1] - 1e-3))
        for n, v in zip(names, (hr, hp, kn, ap, ar), strict=True)
    }


def motion_data(p: dict[str, float]) -> dict[str, object]:
    """The kick's keyframes: the stance (both legs set, so it starts alike from the walk's
    stand or the stand), the right foot lifted, drawn back, swung through the hit point to the
    follow-through point (a Cartesian path of the ankle, as B-Human's kicks are, FACTS-NAO §5.5,
    written as joint keyframes by the leg's inverse kinematics), back, stand."""
    r = p["shift_roll"]
    shift = {"LHipRoll": -r, "RHipRoll": -r, "LAnkleRoll": r, "RAnkleRoll": r}
    legs = {f"{s}{j}": v for s in "LR" for j, v in STAND.items()}
    support = {"LHipPitch": STAND["HipPitch"] + p["support_hip"]}
    times = np.cumsum([p[k] for k in ("t_shift", "t_lift", "t_back", "t_hit", "t_thr")])
    t1, t2, t3, t4, t5 = (float(t) for t in times)
    t6 = t5 + p["t_recover"]
    kfs = [
        {"t_s": t1, "stiffness": {"all": 1.0, "arms": 0.6}, "deg": {**legs, **shift}},
        {"t_s": t2, "deg": {**support, **_swing(r, 0.0, p["lift_h"])}},
        {"t_s": t3, "deg": _swing(r, p["back_x"], p["back_h"])},
        {
            "t_s": t4,
            "interpolation": "ease_in",
            "deg": {
                **_swing(r, p["hit_x"], p["hit_h"]),
                "LAnklePitch": STAND["AnklePitch"] + p["support_ankle"],
            },
        },
        {"t_s": t5, "interpolation": "ease_out", "deg": _swing(r, p["thr_x"], p["thr_h"])},
        {
            "t_s": t6,
            "deg": {
                **_swing(r, 0.0, p["lift_h"]),
                "LHipPitch": STAND["HipPitch"],
                "LAnklePitch": STAND["AnklePitch"],
            },
        },
        {"t_s": t6 + 0.4, "deg": {**legs, **{k: 0.0 for k in shift}}},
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
    """Mean fitness less half its spread, success rate (on its feet), median ball speed over
    `runs` seeded runs from the approach."""
    m = parse_joint_motion(motion_data(_params(v)), "kick candidate")
    rng = np.random.default_rng(seed)
    res = [kick_from_approach(world, rng, m) for _ in range(runs)]
    fit = []
    for r in res:
        err = abs(r.direction_error_rad) if math.isfinite(r.direction_error_rad) else math.inf
        aim = max(0.0, 1.0 - err / DIRECTION_ZERO_RAD)
        fit.append(0.0 if r.fell else 0.3 + min(r.ball_speed_mps, SPEED_CAP_MPS) * aim)
    ok = [not r.fell for r in res]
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
    ap.add_argument("--seed", type=int, default=1_000_000, help="tuning seeds: 1000000+")
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--init", type=Path, help="start from these parameters (--out's .json)")
    ap.add_argument("--sigma-scale", type=float, default=1.0, help="the start spread's scale")
    args = ap.parse_args(argv)
    world = MotionWorld(Settings())
    lo = np.array([p[3] for p in PARAMS])
    hi = np.array([p[4] for p in PARAMS])
    mean = np.array([p[1] for p in PARAMS])
    sigma = np.array([p[2] for p in PARAMS]) * args.sigma_scale
    if args.init is not None:
        start = json.loads(args.init.read_text())
        mean = np.array([float(start.get(p[0], p[1])) for p in PARAMS])
    rng = np.random.default_rng(args.seed)
    tops: list[tuple[float, NDArray[np.float64]]] = []
    for g in range(args.generations):
        cands = [mean] + [
            np.clip(mean + sigma * rng.standard_normal(mean.size), lo, hi)
            for _ in range(args.population - 1)
        ]
        scored = [(score(world, c, args.runs, args.seed + 1000 * g), c) for c in cands]
        scored.sort(key=lambda x: -x[0][0])
        elite = np.array([c for _, c in scored[: args.elite]])
        mean = elite.mean(axis=0)
        sigma = np.maximum(
            0.7 * sigma + 0.3 * elite.std(axis=0), 0.1 * np.array([p[2] for p in PARAMS])
        )
        top = scored[0][0]
        tops.append((top[0], scored[0][1]))
        print(
            f"gen {g}: fitness {top[0]:.2f} success {top[1]:.0%} ball {top[2]:.2f} m/s",
            json.dumps({k: round(v, 4) for k, v in _params(mean).items()}),
            flush=True,
        )
    # a generation's winner won on few runs: the three best winners and the final mean again
    # on fresh runs, the best of those kept
    tops.sort(key=lambda x: -x[0])
    finalists = [c for _, c in tops[:3]] + [mean]
    again = [score(world, c, 12, args.seed + 500_000) for c in finalists]
    best_v = finalists[int(np.argmax([a[0] for a in again]))]
    check = score(world, best_v, 20, args.seed + 600_000)
    print(f"best on 20 fresh runs: success {check[1]:.0%}, median ball speed {check[2]:.2f} m/s")
    note = (
        "Kick with the right foot (the striker's shot; the keeper's clearing kick, thesis §5.2):\n"
        "the legs to a stance with the weight on the left leg, the right leg drawn back, swung\n"
        "through the ball, back, stand. Found by scripts/kick_search.py"
        f" --generations {args.generations} --population {args.population}"
        f" --elite {args.elite} --runs {args.runs} --seed {args.seed}"
        + (f" --init {args.init.name} --sigma-scale {args.sigma_scale}" if args.init else "")
        + "\n"
        "(a cross-entropy search under physics from the striker's approach;\n"
        f"on 20 fresh runs {check[1]:.0%} on its feet, median ball speed {check[2]:.2f} m/s).\n"
        "Measured by goalie bench motions (ball_speed_mps, direction_error_deg, success_rate)."
    )
    write_toml(args.out, motion_data(_params(best_v)), note)
    args.out.with_suffix(".json").write_text(json.dumps(_params(best_v), indent=1) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
