"""Design the get-up motions by search: a seeded cross-entropy search over the keyframes of a
joint-space get-up, each candidate played under physics on the dynamic NAO (the motion bench's
world, `goalie.bench.motions.MotionWorld`) from lying on the front or the back with the bench's
seeded small disturbances; the best is written as a motion data file.

    nice -n 10 python scripts/get_up_search.py front --generations 30 --seed 0
    nice -n 10 python scripts/get_up_search.py back --generations 30 --seed 0

writes src/goalie/motion/data/joint/get_up_front.toml (or _back; the shipped front and back
get-ups are not from this search, which found none that stands: get_up_front is B-Human's,
get_up_back is made by scripts/get_up_roll_search.py; pass --out to keep them). The motion is
symmetric (left and right arm and leg mirror each other); a candidate is K keyframes of 10
angles (arm: shoulder pitch and roll, elbow yaw and roll; leg: HipYawPitch, hip roll, hip pitch,
knee, ankle pitch and roll, in degrees, the left side) and a phase duration each, ending in the
stand pose. Fitness per run: upright early and staying up (torso z up > 0.9, height > 0.26 m)
scores most; short of that, how high and upright the torso is over the last second. `goalie
bench motions --only get_up_front get_up_back --runs 100` then measures the result."""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray

from goalie.bench.motions import GET_UP_LIMIT_S, MotionWorld, draw_disturbance
from goalie.config import Settings
from goalie.geometry.nao_model import joint_limits
from goalie.motion.joint_motion import JointMotion, joint_motion_toml, parse_joint_motion

ROOT = Path(__file__).resolve().parent.parent
OUT_DIR = ROOT / "src" / "goalie" / "motion" / "data" / "joint"

ARM = ("LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll")
LEG = ("LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll")
ANGLES = ARM + LEG
FLIP = {"ShoulderRoll", "ElbowYaw", "ElbowRoll", "HipRoll", "AnkleRoll"}
STAND = {  # the stand motion's pose (motion/data/joint/stand.toml), left side
    "LShoulderPitch": 90.0,
    "LShoulderRoll": 8.0,
    "LElbowYaw": 0.0,
    "LElbowRoll": -23.0,
    "LHipYawPitch": 0.0,
    "LHipRoll": 0.0,
    "LHipPitch": -20.05,
    "LKneePitch": 48.03,
    "LAnklePitch": -27.98,
    "LAnkleRoll": 0.0,
}

# Starting designs (degrees; phase seconds), from the Nao Devils' fast get-ups' first poses
# (FACTS-NAO: their keyFrameEngine files): front, the arms out to the side and turned
# (shoulder roll 72, elbow yaw -119: their -122 clipped), pulled in for a push-up while the
# legs fold under the body, then a deep squat and the stand; back, the hips pushed up on bent
# knees to get the arms (elbows fully bent) under the body, a sit, the legs folded, the squat.
START = {
    # Front, designed by hand under the motor model (renders of each phase): the arms sweep out
    # along the carpet (shoulder roll 76) and forward over the head, the elbows bend (elbow yaw
    # 90, roll -88) so the forearms stand on the carpet and lift the chest; the knees tuck under
    # the hips (HipYawPitch -40 spreads them); the arms straighten to hands and knees; the
    # shoulders rotate until the body sits back on its flat feet, hands on the carpet. From
    # there (the search's part): the torso up over the feet into the upright deep squat (hip
    # -65, knee 121, ankle -62: it stands up from there), the rise, the stand.
    "front": [
        ([90, 76, 90, -2, 0, 0, 0, 0, 0, 0], 0.3),
        ([-90, 76, 90, -2, 0, 0, 0, 0, 0, 0], 0.3),
        ([-90, 76, 90, -88, 0, 0, 0, 0, 0, 0], 0.35),
        ([-90, 76, 90, -88, -40, 0, -88, 121, -60, 0], 0.45),
        ([-60, 40, 90, -2, -40, 0, -88, 121, -60, 0], 0.35),
        ([30, 10, 0, -2, -40, 0, -88, 121, -67, 0], 0.45),
        ([60, 10, 0, -2, -20, 0, -75, 121, -64, 0], 0.4),
        ([90, 8, 0, -10, 0, 0, -65, 121, -62, 0], 0.4),
        ([20, 8, 0, -10, 0, 0, -55, 100, -50, 0], 0.6),
    ],
    "back": [
        ([119, 8, 17, -88, 0, 0, 27, 90, 0, 0], 0.4),
        ([119, 8, 17, -2, 0, 0, -30, 100, -40, 0], 0.4),
        ([119, 10, 0, -2, -40, 25, -85, 120, -65, 0], 0.5),
        ([60, 10, 0, -2, -30, 10, -85, 120, -65, 0], 0.5),
        ([90, 10, 0, -10, 0, 0, -60, 120, -65, 0], 0.5),
    ],
}
START["plant"] = [  # from the genuflect (the plant's end): lean far forward, the feet drawn
    # in under the body, the upright deep squat (it stands up from there), the rise
    ([-40, 8, 0, -5, -65, 35, -88, 121, 0, -5], 0.4),
    ([-40, 8, 0, -5, -50, 25, -88, 121, -40, -5], 0.4),
    ([0, 8, 0, -5, -20, 10, -75, 121, -60, 0], 0.4),
    ([30, 8, 0, -5, 0, 0, -65, 121, -62, 0], 0.4),
    ([20, 8, 0, -10, 0, 0, -55, 100, -50, 0], 0.6),
]
FIXED = {"front": 6, "back": 0, "plant": 0}
"""Keyframes of the start design the search keeps nearly as they are (a tenth of the spread:
the hand-designed part that works), the rest it searches."""
STAND_PHASE_S = 0.6
SIGMA_DEG = 20.0
SIGMA_S = 0.08


def _left_limits_deg() -> dict[str, tuple[float, float]]:
    lim = joint_limits()
    out = {}
    for j in ANGLES:
        lo, hi = lim[j]
        r = "R" + j[1:]
        if r in lim and j != "LHipYawPitch":
            rlo, rhi = lim[r]
            if any(f in j for f in FLIP):  # the right one mirrors: its range flipped
                rlo, rhi = -rhi, -rlo
            lo, hi = max(lo, rlo), min(hi, rhi)
        out[j] = (math.degrees(lo) + 0.05, math.degrees(hi) - 0.05)
    return out


@dataclass
class Design:
    """A candidate: keyframe angles (K x 10, degrees, left side) and phase durations (K + 1)."""

    angles: NDArray[np.float64]
    phases: NDArray[np.float64]

    def vector(self) -> NDArray[np.float64]:
        return np.concatenate([self.angles.ravel(), self.phases])

    @staticmethod
    def from_vector(v: NDArray[np.float64], k: int) -> Design:
        return Design(v[: k * len(ANGLES)].reshape(k, len(ANGLES)), v[k * len(ANGLES) :])


def clip_design(d: Design) -> Design:
    lim = _left_limits_deg()
    lo = np.array([lim[j][0] for j in ANGLES])
    hi = np.array([lim[j][1] for j in ANGLES])
    return Design(np.clip(d.angles, lo, hi), np.clip(d.phases, 0.15, 1.2))


def _pose(row: NDArray[np.float64] | dict[str, float]) -> dict[str, float]:
    vals = dict(zip(ANGLES, row, strict=True)) if not isinstance(row, dict) else row
    out: dict[str, float] = {}
    for j, v in vals.items():
        out[j] = round(float(v), 2)
        if j != "LHipYawPitch":
            flip = any(f in j for f in FLIP)
            out["R" + j[1:]] = round(-float(v) if flip else float(v), 2)
    return out


def motion_data(name: str, d: Design) -> dict[str, object]:
    """The motion file's content (a TOML table) of a design."""
    kfs: list[dict[str, object]] = []
    t = 0.0
    rows = [*list(d.angles), STAND]
    for i, row in enumerate(rows):
        t += float(d.phases[i])
        kfs.append(
            {
                "t_s": round(t, 3),
                "interpolation": "smooth",
                "stiffness": {"all": 1.0, "head": 0.6},
                "deg": {**_pose(row), "HeadYaw": 0.0, "HeadPitch": 0.0},
            }
        )
    kfs.append({"t_s": round(t + 0.3, 3), "interpolation": "linear", "stiffness": {"all": 1.0}})
    return {"name": name, "side": "both", "falls": False, "keyframes": kfs}


def evaluate(
    world: MotionWorld, motion: JointMotion, lying: str, rng: np.random.Generator
) -> tuple[float, float]:
    """(fitness, time upright or inf) of one run from lying on `lying`."""
    if lying in world.motions:  # after a motion that ends low (the plant: a genuflect)
        world.reset(draw_disturbance(rng))
        world.play(world.motions[lying], world.motions[lying].duration_s)
    else:
        world.reset(draw_disturbance(rng), lying)
    ups: list[tuple[float, float, float]] = []
    since = [math.inf]

    def tick(t: float) -> None:
        up, h = world.torso_up_height()
        ups.append((t, up, h))
        if up > 0.9 and h > 0.26:
            since[0] = min(since[0], t)
        else:
            since[0] = math.inf

    world.play(motion, GET_UP_LIMIT_S, tick)
    last = [(u, h) for t, u, h in ups if t > GET_UP_LIMIT_S - 1.0]
    shaped = float(np.mean([0.5 * u + min(h, 0.32) / 0.32 for u, h in last]))
    mid = max(min(h, 0.32) / 0.32 + 0.5 * u for _, u, h in ups)
    ok = since[0] <= GET_UP_LIMIT_S - 0.5
    return shaped + 0.5 * mid + (3.0 + (GET_UP_LIMIT_S - since[0]) if ok else 0.0), since[0]


def score(
    world: MotionWorld, name: str, d: Design, lying: str, runs: int, seed: int
) -> tuple[float, float, float]:
    """Mean fitness, success rate and median time up over `runs` seeded runs."""
    m = parse_joint_motion(motion_data(name, d), name)
    rng = np.random.default_rng(seed)
    res = [evaluate(world, m, lying, rng) for _ in range(runs)]
    f = [r[0] for r in res]
    ups = [r[1] for r in res]
    ok = [u <= GET_UP_LIMIT_S - 0.5 for u in ups]
    # the mean less a spread term: a design that works only sometimes is worth less
    return (
        float(np.mean(f) - 0.5 * np.std(f)),
        float(np.mean(ok)),
        float(np.median(ups)),
    )


def write_toml(path: Path, name: str, d: Design, note: str) -> None:
    data = motion_data(name, d)
    path.write_text(joint_motion_toml(name, data["keyframes"], note))  # type: ignore[arg-type]


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("side", choices=("front", "back", "plant"))
    ap.add_argument("--generations", type=int, default=30)
    ap.add_argument("--population", type=int, default=16)
    ap.add_argument("--elite", type=int, default=4)
    ap.add_argument("--runs", type=int, default=4, help="seeded runs per candidate")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    world = MotionWorld(Settings())
    mujoco.mj_forward(world.m, world.d)
    name = f"get_up_{args.side}"
    k = len(START[args.side])
    start = Design(
        np.array([r for r, _ in START[args.side]], float),
        np.array([p for _, p in START[args.side]] + [STAND_PHASE_S]),
    )
    mean = clip_design(start).vector()
    per_kf = np.array([0.1 if i < FIXED[args.side] else 1.0 for i in range(k)])
    sigma = np.concatenate(
        [np.repeat(per_kf * SIGMA_DEG, len(ANGLES)), np.append(per_kf, 1.0) * SIGMA_S]
    )
    rng = np.random.default_rng(args.seed)
    best = (-math.inf, 0.0, math.inf)
    best_v = mean.copy()
    for g in range(args.generations):
        cands = [mean] + [
            mean + sigma * rng.standard_normal(mean.size) for _ in range(args.population - 1)
        ]
        cands = [clip_design(Design.from_vector(c, k)).vector() for c in cands]
        # every candidate of a generation on the same disturbances (a fair comparison)
        scored = [
            (
                score(
                    world,
                    name,
                    Design.from_vector(c, k),
                    args.side,
                    args.runs,
                    args.seed * 1000 + g,
                ),
                c,
            )
            for c in cands
        ]
        scored.sort(key=lambda x: -x[0][0])
        elite = np.array([c for _, c in scored[: args.elite]])
        mean = elite.mean(axis=0)
        sigma = np.maximum(
            0.7 * sigma + 0.3 * elite.std(axis=0),
            np.concatenate([np.full(k * len(ANGLES), 2.0), np.full(k + 1, 0.02)]),
        )
        top = scored[0][0]
        if top[0] > best[0]:
            best, best_v = top, scored[0][1]
        print(
            f"gen {g}: best fitness {top[0]:.2f} success {top[1]:.0%} up at {top[2]:.2f} s"
            f" (overall {best[0]:.2f}, {best[1]:.0%})",
            flush=True,
        )
    d = Design.from_vector(best_v, k)
    check = score(world, name, d, args.side, 20, 10_000 + args.seed)
    print(f"best on 20 fresh runs: success {check[1]:.0%}, median time up {check[2]:.2f} s")
    out = args.out or OUT_DIR / f"{name}.toml"
    note = (
        f"Get up from lying on the {args.side}: found by scripts/get_up_search.py {args.side}\n"
        f"--generations {args.generations} --population {args.population} --runs {args.runs}"
        f" --seed {args.seed}\n(a cross-entropy search over the keyframes under physics; "
        f"on 20 fresh runs {check[1]:.0%} up, median {check[2]:.2f} s).\n"
        "Measured by goalie bench motions (success_rate, duration_s)."
    )
    write_toml(out, name, d, note)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
