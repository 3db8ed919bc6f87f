"""Design get_up_back by search: a roll from the back onto the front, then get_up_front's
keyframes (read from its data file). The roll is three keyframes (left arm: shoulder pitch and
roll, elbow yaw and roll; left leg: HipYawPitch, hip roll and pitch, knee; right arm the same
four; right leg: hip roll and pitch, knee; head yaw; the phase's duration), then the front-lying
pose (arms along the body, legs straight), held briefly. A seeded (1 + 6) evolution search
plays every candidate under physics (the motion bench's world, `goalie.bench.motions.
MotionWorld`) from the bench's lying-on-the-back pose with its seeded disturbances; the
objective is the torso's x axis pointing down at the roll's end (world z of torso x: +1 on the
back, -1 on the front), mean plus half the spread over the seeds.

    python scripts/get_up_roll_search.py --seed 0          # search, then write the file
    python scripts/get_up_roll_search.py --check 20        # the written file, 20 fresh runs

writes src/goalie/motion/data/joint/get_up_back.toml. `goalie bench motions --only get_up_back
get_up --runs N` measures the result."""

from __future__ import annotations

import argparse
import math
import sys
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from goalie.bench.motions import MotionWorld, draw_disturbance
from goalie.config import Settings
from goalie.geometry.nao_model import joint_limits
from goalie.motion.joint_motion import JointMotion, joint_motion_toml, parse_joint_motion

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "src" / "goalie" / "motion" / "data" / "joint"

PHASES = 3
LOW = np.array(
    [-119, -18, -119, -88, -65, -21, -88, -5, -119, -76, -119, 2, -45, -88, -5, -90, 0.15]
)
HIGH = np.array([119, 76, 119, -2, 42, 45, 27, 121, 119, 18, 119, 88, 21, 27, 121, 90, 0.6])
"""Search bounds per phase (degrees, the last: seconds), in the order of `roll_keyframes`."""
START = np.array(
    [
        # the left forearm stands up, the left leg lifts over, the right arm above the head
        *(119.5, 10, -90, -88, 0, -20, -60, 40, -119.5, -10, 0, 2, 0, 0, 0, 0, 0.4),
        # the left forearm turns down into the carpet (it props the left side up)
        *(119.5, 10, 90, -88, 0, -20, -60, 40, -119.5, -10, 0, 2, 0, 0, 0, 0, 0.5),
        *(119.5, 10, 90, -2, 0, -20, -30, 40, -119.5, -10, 0, 2, 0, 0, 0, 0, 0.4),
    ],
    float,
)
"""A hand-made start (it does not roll the body: the search's first step does)."""
SIGMA = np.tile(np.r_[np.full(16, 30.0), 0.1], PHASES)
FRONT_POSE = {"arms": (90.0, 10.0, 0.0, -2.0, 0.0), "legs": (0.0,) * 6}
HOLD_S = 0.05
"""How long the front-lying pose is approached before get_up_front's first keyframe (0.6 s
and 0.05 s both got up 20 of 20 times; shorter phases of the roll did not)."""
STIFFNESS = {"all": 1.0, "head": 0.6}

_ARM = ("ShoulderPitch", "ShoulderRoll", "ElbowYaw", "ElbowRoll", "WristYaw")
_LEG = ("HipYawPitch", "HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")
_FLIP = ("ShoulderRoll", "ElbowYaw", "ElbowRoll", "WristYaw", "HipRoll", "AnkleRoll")


def _limits_deg() -> dict[str, tuple[float, float]]:
    return {
        j: (math.degrees(lo) + 0.05, math.degrees(hi) - 0.05)
        for j, (lo, hi) in joint_limits().items()
    }


LIMITS = _limits_deg()


def pose(
    larm: tuple[float, ...] | list[float],
    lleg: tuple[float, ...] | list[float],
    rarm: tuple[float, ...] | list[float] | None = None,
    rleg: tuple[float, ...] | list[float] | None = None,
    head_yaw: float = 0.0,
) -> dict[str, float]:
    """Joint angles (degrees, clipped inside the limits) from B-Human's limb order (arm:
    shoulder pitch, roll, elbow yaw, roll, wrist yaw; leg: HipYawPitch, hip roll, pitch, knee,
    ankle pitch, roll); the right side mirrors the left where it is not given."""
    out: dict[str, float] = {}

    def put(vals: tuple[float, ...] | list[float], names: tuple[str, ...], side: str) -> None:
        for n, v in zip(names, vals, strict=True):
            j = side + n
            if j != "RHipYawPitch":
                lo, hi = LIMITS[j]
                r = round(min(max(float(v), lo), hi), 2)
                out[j] = r if r != 0 else 0.0  # no -0.0 in the file

    def mirror(vals: tuple[float, ...] | list[float], names: tuple[str, ...]) -> list[float]:
        return [-v if n in _FLIP else v for n, v in zip(names, vals, strict=True)]

    put(larm, _ARM, "L")
    put(rarm if rarm is not None else mirror(larm, _ARM), _ARM, "R")
    put(lleg, _LEG, "L")
    put(rleg if rleg is not None else mirror(lleg, _LEG), _LEG, "R")
    out["HeadYaw"], out["HeadPitch"] = float(head_yaw), 0.0
    return out


def roll_keyframes(v: NDArray[np.float64], hold_s: float = HOLD_S) -> list[dict[str, Any]]:
    """The roll's keyframes (motion-file tables, times from 0) of a search vector."""
    kfs: list[dict[str, Any]] = []
    t = 0.0
    for ph in v.reshape(PHASES, -1):
        la, ll, ra, rl, hy, dur = ph[0:4], ph[4:8], ph[8:12], ph[12:15], ph[15], ph[16]
        t += float(dur)
        deg = pose(
            [*la, 0.0],
            [ll[0], ll[1], ll[2], ll[3], 0.0, 0.0],
            [*ra, 0.0],
            [0.0, rl[0], rl[1], rl[2], 0.0, 0.0],
            float(hy),
        )
        kfs.append(
            {"t_s": round(t, 3), "interpolation": "linear", "stiffness": STIFFNESS, "deg": deg}
        )
    t += hold_s
    deg = pose(FRONT_POSE["arms"], FRONT_POSE["legs"])
    kfs.append(
        {"t_s": round(t, 3), "interpolation": "linear", "stiffness": {"all": 1.0}, "deg": deg}
    )
    return kfs


def front_keyframes() -> list[dict[str, Any]]:
    """get_up_front's keyframes as its data file has them."""
    with open(DATA / "get_up_front.toml", "rb") as f:
        return list(tomllib.load(f)["keyframes"])


def get_up_back_keyframes(v: NDArray[np.float64], hold_s: float = HOLD_S) -> list[dict[str, Any]]:
    roll = roll_keyframes(v, hold_s)
    t0 = roll[-1]["t_s"]
    front = [{**k, "t_s": round(t0 + float(k["t_s"]), 3)} for k in front_keyframes()]
    return roll + front


def _motion(name: str, kfs: list[dict[str, Any]]) -> JointMotion:
    return parse_joint_motion(
        {"name": name, "side": "both", "falls": False, "keyframes": kfs}, name
    )


def roll_score(
    world: MotionWorld, v: NDArray[np.float64], seeds: list[int]
) -> tuple[float, list[float]]:
    """Mean + half the spread of the torso x axis' world z at the roll's end (low: on the front)."""
    m = _motion("roll", roll_keyframes(v, 0.6))
    xs = []
    for s in seeds:
        world.reset(draw_disturbance(np.random.default_rng(s)), "back")
        world.play(m, m.duration_s)
        rot, _ = world.body.torso_pose()
        xs.append(float(rot[2, 0]))
    return float(np.mean(xs) + 0.5 * np.std(xs)), xs


def search(world: MotionWorld, seed: int, iterations: int) -> NDArray[np.float64]:
    lo, hi = np.tile(LOW, PHASES), np.tile(HIGH, PHASES)
    sigma = SIGMA.copy()
    rng = np.random.default_rng(seed)
    seeds = [0, 1, 2]
    best = np.clip(START, lo, hi)
    f_best, _ = roll_score(world, best, seeds)
    for it in range(iterations):
        cands = [np.clip(best + sigma * rng.standard_normal(best.size), lo, hi) for _ in range(6)]
        scored = [roll_score(world, c, seeds) for c in cands]
        i = int(np.argmin([s[0] for s in scored]))
        if scored[i][0] < f_best:
            f_best, best = scored[i][0], cands[i]
            sigma *= 1.1
        else:
            sigma *= 0.93
        print(f"iteration {it}: best {f_best:+.3f} (this one {scored[i][1]})", flush=True)
        if f_best < -0.9:  # on the front in every seeded run
            break
    return best


def check(world: MotionWorld, motion: JointMotion, runs: int) -> tuple[int, float]:
    """Runs (fresh seeds, from the bench's back-lying pose) up by 4.5 s, and the median time up."""
    ups = []
    for s in range(runs):
        world.reset(draw_disturbance(np.random.default_rng(100 + s)), "back")
        since = [math.inf]

        def tick(t: float, since: list[float] = since) -> None:
            since[0] = min(since[0], t) if world.upright() else math.inf

        world.play(motion, 5.5, tick)
        ups.append(since[0])
    return sum(u <= 4.5 for u in ups), float(np.median(ups))


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--iterations", type=int, default=60)
    ap.add_argument("--check", type=int, default=0, help="only check the written file: N runs")
    ap.add_argument("--out", type=Path, default=DATA / "get_up_back.toml")
    args = ap.parse_args(argv)
    world = MotionWorld(Settings())
    if args.check:
        ok, med = check(world, world.motions["get_up_back"], args.check)
        print(f"get_up_back: {ok} of {args.check} up by 4.5 s, median {med:.2f} s")
        return 0
    v = search(world, args.seed, args.iterations)
    kfs = get_up_back_keyframes(v)
    ok, med = check(world, _motion("get_up_back", kfs), 20)
    note = (
        "Get up from lying on the back: roll over onto the front, then get_up_front's keyframes\n"
        "(B-Human's front and frontUpright blocks, see get_up_front.toml). The roll (three\n"
        "keyframes and the front-lying pose) was found by scripts/get_up_roll_search.py\n"
        f"--seed {args.seed} --iterations {args.iterations}: a seeded (1 + 6) evolution search\n"
        "under physics, objective the torso's x axis pointing down at the roll's end over 3\n"
        "seeded starts from the bench's lying pose; on 20 fresh runs of the whole motion\n"
        f"{ok} up by 4.5 s, median {med:.2f} s. B-Human's own back get-up (a bridge, the forearms\n"
        "under the back, a leg swing that tips the body into a split) does not sit this body\n"
        "up: its shoulders stay on the carpet, and the elbows, at the shoulder pitch limit, prop\n"
        "the middle of the back, not the shoulders.\n"
        "Measured by goalie bench motions --only get_up_back and --only get_up."
    )
    args.out.write_text(joint_motion_toml("get_up_back", kfs, note))
    print(f"on 20 fresh runs {ok} up by 4.5 s, median {med:.2f} s; wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
