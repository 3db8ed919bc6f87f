"""Design the blocks (the plant and the squat) by search: a seeded cross-entropy search over
their joint keyframes, each candidate played under physics on the dynamic NAO (the motion
bench's world, `goalie.bench.motions.MotionWorld`) from the stand (`--mix-walk`: every other
run from a walk, as the bench's `--from-walk`) with the bench's seeded small disturbances,
scored by the probe balls the bench rolls at the body (`goalie.bench.blocking`: what it blocks
per ball-centre offset and crossing time, on both sides); the best is written as the motion
file.

    nice -n 19 python scripts/block_search.py plant --generations 12 --population 10 --runs 3
    nice -n 19 python scripts/block_search.py squat --generations 10 --population 10 --runs 3
    python scripts/block_search.py plant --generations 0      # the start design, measured

writes src/goalie/motion/data/joint/plant.toml (or squat.toml; and the parameters beside
`--out` as .json, which `--init` starts a further search from). Both motions are symmetric (the
right side mirrors the left), since the policies use them for a ball on either side and the
reach table keeps the shorter side: the genuflect of B-Human, which kneels onto one side, slid
the body 0.17 m and turned it 18 deg towards its long side and blocked 0.43 m there, 0.10 m on
the other. The plant: two keyframes of the legs (HipYawPitch, hip roll and pitch, knee, ankle
pitch and roll) and one of the arms, their times and the legs' stiffness; it ends low and
`get_up_plant` follows, whose first keyframe is set to the plant's end pose. The squat (it stays
on its feet, then `stand`): one keyframe of legs and arms, its time and stiffness.

Fitness over `--runs` runs (every candidate of a generation on the same disturbances): the
reach table's block (`block_reach`: per crossing time the outer edge of the ball-centre offsets
blocked in every run, both sides, both probe speeds, ball radius excluded), averaged over the
crossing times 0.3-1.0 s and over all of them; less a penalty per run that tips over (torso z
up < 0.6), that puts the torso behind the goal line (`GOAL_LINE_M` behind the start;
less already from `BACK_FREE_M`), or (the squat) that is not upright again `STAND_BY_S` after
the stand. The best candidate is then
measured on fresh seeds: its block, and for the plant the get-up after it (`get_up_once`, the
joint layer's whole get-up on the noisy sensors). Tuning seeds 1000000+; `goalie bench motions
--only plant squat --runs 20 --seed 0` and `--only get_up` then measure it."""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from goalie.bench.blocking import PROBE_HORIZON_S, PROBE_TC_S, BlockProbes, block_reach
from goalie.bench.motions import (
    GET_UP_LIMIT_S,
    MotionWorld,
    draw_disturbance,
    get_up_once,
)
from goalie.config import Settings
from goalie.geometry.nao_model import joint_limits
from goalie.motion.joint_motion import JointMotion, joint_motion_toml, parse_joint_motion
from goalie.motion.walk import Walk, WalkParams

ROOT = Path(__file__).resolve().parent.parent
OUT_DIR = ROOT / "src" / "goalie" / "motion" / "data" / "joint"

FLIP = ("ShoulderRoll", "ElbowYaw", "ElbowRoll", "WristYaw", "HipRoll", "AnkleRoll")
LEG = ("HipYawPitch", "HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")
ARM = ("ShoulderPitch", "ShoulderRoll", "ElbowYaw", "ElbowRoll")

# name, start, sigma, low, high (degrees, seconds, stiffness 0..1); the left side's angles.
# The plant starts from B-Human's genuflect (FACTS-NAO §5.2) made symmetric: each leg angle the
# mean of its left and its mirrored right value, the arms as they were.
PLANT = (
    ("t1", 0.3, 0.04, 0.15, 0.5),  # B-Human: 0.152 s; a slower drop slides the body less
    ("t2", 0.2, 0.04, 0.08, 0.4),
    ("stiff", 0.8, 0.1, 0.2, 1.0),  # B-Human: 0.5
    ("HipYawPitch1", -64.0, 6.0, -65.6, 0.0),
    ("HipRoll1", 22.0, 6.0, -21.0, 45.0),
    ("HipPitch1", -35.0, 8.0, -88.0, 27.0),
    ("KneePitch1", 87.0, 8.0, -5.0, 121.0),
    ("AnklePitch1", -16.5, 8.0, -68.0, 52.8),
    ("AnkleRoll1", -5.0, 5.0, -22.0, 22.0),
    ("HipYawPitch2", -65.0, 4.0, -65.6, 0.0),
    ("HipRoll2", 37.5, 6.0, -21.0, 45.0),
    ("HipPitch2", -83.0, 6.0, -88.0, 27.0),
    ("KneePitch2", 79.0, 8.0, -5.0, 121.0),
    ("AnklePitch2", 49.5, 8.0, -68.0, 52.8),
    ("AnkleRoll2", -4.0, 5.0, -22.0, 22.0),
    ("ShoulderPitch2", 119.0, 10.0, -119.0, 119.0),
    ("ShoulderRoll2", -3.0, 10.0, -18.0, 76.0),
    ("ElbowYaw2", 86.0, 15.0, -119.0, 119.0),
    ("ElbowRoll2", -21.0, 10.0, -88.0, -2.0),
    # left minus right (mirrored) halves: the body, played symmetric, slid to its right
    ("dHipRoll1", 0.0, 4.0, -15.0, 15.0),
    ("dHipPitch1", 0.0, 4.0, -15.0, 15.0),
    ("dKneePitch1", 0.0, 4.0, -15.0, 15.0),
    ("dAnkleRoll1", 0.0, 3.0, -10.0, 10.0),
    ("dHipRoll2", 0.0, 4.0, -15.0, 15.0),
    ("dAnkleRoll2", 0.0, 3.0, -10.0, 10.0),
)
# The squat starts from B-Human's keeper squat (sitKeeperJump, FACTS-NAO §5.1) deeper, the knees
# out (HipYawPitch) and the arms down and out beside the legs.
SQUAT = (
    ("t1", 0.15, 0.03, 0.08, 0.4),
    ("stiff", 1.0, 0.1, 0.3, 1.0),
    ("HipYawPitch1", -30.0, 8.0, -65.6, 0.0),
    ("HipRoll1", 10.0, 5.0, -21.0, 45.0),
    ("HipPitch1", -40.0, 6.0, -88.0, 27.0),
    ("KneePitch1", 110.0, 8.0, -5.0, 121.0),
    ("AnklePitch1", -60.0, 5.0, -68.0, 52.8),
    ("AnkleRoll1", -8.0, 5.0, -22.0, 22.0),
    ("ShoulderPitch1", 100.0, 10.0, -119.0, 119.0),
    ("ShoulderRoll1", 45.0, 10.0, -18.0, 76.0),
    ("ElbowYaw1", 0.0, 15.0, -119.0, 119.0),
    ("ElbowRoll1", -5.0, 5.0, -88.0, -2.0),
)
SPECS = {"plant": PLANT, "squat": SQUAT}
HOLD_S = {"plant": 1.5, "squat": 1.0}
"""The motion's end (it holds its last pose until then), seconds: as the files before."""
GOAL_LINE_M = 0.25
"""The keeper starts this far in front of its goal line (`KeeperSession`; it stands at least
`keeper.min_from_goal_line_m`, 0.2 m): a torso centre farther back is in the goal."""
BACK_FREE_M = 0.2
"""Torso centres up to this far behind the start cost nothing (the genuflect: 0.15 m);
beyond, the fitness falls (`BACK_COST_PER_M`) before the goal line's penalty."""
BACK_COST_PER_M = 3.0
STAND_BY_S = 1.2
"""After the squat the joint layer's walk stands (its standing targets at once, as
`JointController` does when a motion ends): the body must be upright (torso z up > 0.9, origin
over 0.26 m) this long after the squat's end."""
EARLY_TC_S = (0.3, 1.0)


def _limits_deg() -> dict[str, tuple[float, float]]:
    """The left joints' limits that also hold for the mirrored right joint, degrees."""
    lim = joint_limits()
    out: dict[str, tuple[float, float]] = {}
    for j in LEG + ARM:
        lo, hi = lim[f"L{j}"]
        r = f"R{j}"
        if r in lim:
            rlo, rhi = lim[r]
            if j in FLIP:
                rlo, rhi = -rhi, -rlo
            lo, hi = max(lo, rlo), min(hi, rhi)
        out[j] = (math.degrees(lo) + 0.05, math.degrees(hi) - 0.05)
    return out


def _pose(p: dict[str, float], joints: tuple[str, ...], k: int) -> dict[str, float]:
    """Both sides' angles of keyframe `k` (the right mirrors the left, less twice the
    parameter `d<joint><k>` where there is one), degrees, in limits."""
    lim = _limits_deg()
    out: dict[str, float] = {}
    for j in joints:
        v, dv = p[f"{j}{k}"], p.get(f"d{j}{k}", 0.0)
        left = min(max(v + dv, lim[j][0]), lim[j][1])
        out[f"L{j}"] = round(left, 2)
        if j != "HipYawPitch":  # one joint for both legs (the right one follows the left)
            right = min(max(v - dv, lim[j][0]), lim[j][1])
            out[f"R{j}"] = round(-right if j in FLIP else right, 2)
    return out


def motion_data(name: str, p: dict[str, float]) -> dict[str, object]:
    """The motion file's content (a TOML table) of the parameters `p`."""
    st = round(p["stiff"], 3)
    if name == "plant":
        t1 = p["t1"]
        t2 = t1 + p["t2"]
        arms = {**_pose(p, ARM, 2), "LWristYaw": -90.0, "RWristYaw": 90.0}
        kfs: list[dict[str, object]] = [
            {
                "t_s": round(t1, 3),
                "interpolation": "smooth",
                "stiffness": {"all": st, "arms": 0.5},
                "deg": _pose(p, LEG, 1),
            },
            {
                "t_s": round(t2, 3),
                "interpolation": "smooth",
                "stiffness": {"all": st, "arms": 0.5},
                "deg": {**_pose(p, LEG, 2), **arms, "HeadPitch": 23.0},
            },
            {"t_s": HOLD_S["plant"], "interpolation": "linear"},  # hold the block
        ]
        return {"name": "plant", "side": "both", "falls": True, "keyframes": kfs}
    kfs = [
        {
            "t_s": round(p["t1"], 3),
            "interpolation": "smooth",
            "stiffness": {"all": st, "head": 0.6},
            "deg": {**_pose(p, LEG, 1), **_pose(p, ARM, 1)},
        },
        {"t_s": HOLD_S["squat"], "interpolation": "linear"},  # hold
    ]
    return {"name": "squat", "side": "both", "falls": False, "keyframes": kfs}


@dataclass(frozen=True)
class Score:
    fitness: float
    reach_m: list[float]
    """The block per crossing time (`PROBE_TC_S`), ball radius excluded."""
    inner_m: float
    tipped: float
    """Share of the runs that tipped over (or, the squat, were not up again after it)."""
    in_goal: float
    """Share of the runs with a body part behind the goal line."""


def block_runs(
    world: MotionWorld,
    name: str,
    motion: JointMotion,
    runs: int,
    seed: int,
    mix_walk: bool = False,
) -> tuple[list[NDArray[np.bool_]], list[bool], list[float]]:
    """`runs` seeded runs of `motion` with probe balls from the stand (`mix_walk`: every other
    one from a walk, `MotionWorld.walk_first`, as the bench's `--from-walk`): the probes' grids,
    whether each tipped over (or, a squat, did not stand again), and how far behind the start
    the torso's centre went (metres, >= 0)."""
    rng = np.random.default_rng(seed)
    grids: list[NDArray[np.bool_]] = []
    tipped: list[bool] = []
    back: list[float] = []
    stand = Walk(world.nao, WalkParams()).tick(0.0, None, None, world.stand)[0]
    for k in range(runs):
        world.reset(draw_disturbance(rng))
        if mix_walk and k % 2 == 1:  # from a walk, as the keeper's blocks often start
            world.walk_first(rng)
        run = _BlockRun(world, world.robot_frame())
        world.play(motion, max(motion.duration_s, PROBE_HORIZON_S), run.tick)
        up_again = True
        if name == "squat":  # then the joint layer's walk stands (its targets at once)
            world.run_still(stand, STAND_BY_S)
            up_again = world.upright()
        grids.append(run.probes.grid())
        tipped.append(run.tipped or not up_again)
        back.append(run.back_m)
    return grids, tipped, back


class _BlockRun:
    """One run's probe balls, whether it tipped over and how far back the torso went."""

    def __init__(self, world: MotionWorld, frame: tuple[float, float, float]) -> None:
        self.world = world
        self.frame = frame
        self.probes = BlockProbes("both", frame, world.ball_d / 2)
        self.tipped = False
        self.back_m = 0.0
        # the torso: the body in the goal, not an arm or the head leaning over the line
        self._torso = world.m.geom("torso_geom").id

    def tick(self, t: float) -> None:
        w = self.world
        self.probes.update(t, w.m, w.d, w._geoms)
        if w.torso_up_height()[0] < 0.6:
            self.tipped = True
        fx, fy, yaw = self.frame
        p = w.d.geom_xpos[self._torso]
        x = math.cos(yaw) * (p[0] - fx) + math.sin(yaw) * (p[1] - fy)
        self.back_m = max(self.back_m, -float(x))


def score(
    world: MotionWorld,
    name: str,
    p: dict[str, float],
    runs: int,
    seed: int,
    mix_walk: bool = False,
) -> tuple[Score, JointMotion]:
    m = parse_joint_motion(motion_data(name, p), f"{name} candidate")
    grids, tipped, back = block_runs(world, name, m, runs, seed, mix_walk)
    in_goal = [b > GOAL_LINE_M for b in back]
    reach, inner = block_reach(grids, world.ball_d / 2)
    r = np.array(reach)
    early = (EARLY_TC_S[0] - 1e-9 <= PROBE_TC_S) & (EARLY_TC_S[1] + 1e-9 >= PROBE_TC_S)
    fit = float(r[early].mean() + r.mean()) - 0.5 * inner
    fit -= float(np.mean(tipped)) + float(np.mean(in_goal))
    fit -= BACK_COST_PER_M * float(np.mean([max(0.0, b - BACK_FREE_M) for b in back]))
    return Score(fit, reach, inner, float(np.mean(tipped)), float(np.mean(in_goal))), m


def plant_get_ups(
    world: MotionWorld, plant: JointMotion, runs: int, seed: int
) -> tuple[float, float, float]:
    """`runs` get-ups after `plant` (`get_up_once`: the plant, then 'get_up' asked of the joint
    layer on the noisy sensors), with get_up_plant's first keyframe set to the plant's end pose:
    share up, share up within `GET_UP_LIMIT_S` of the request, median time up."""
    saved = dict(world.motions)
    world.motions["plant"] = plant
    world.motions["get_up_plant"] = get_up_from(plant, saved["get_up_plant"])
    try:
        rng = np.random.default_rng(seed)
        times = [get_up_once(world, "plant", rng).time_up_s for _ in range(runs)]
    finally:
        world.motions.clear()
        world.motions.update(saved)
    return (
        float(np.mean([math.isfinite(t) for t in times])),
        float(np.mean([t <= GET_UP_LIMIT_S for t in times])),
        float(np.median(times)),
    )


def get_up_from(plant: JointMotion, get_up: JointMotion) -> JointMotion:
    """`get_up` with its first keyframe's legs and arms at the plant's last pose (the get-up
    holds the block's hip flexion first: leaning back from it tipped the body over)."""
    from dataclasses import replace

    end: dict[str, float] = {}
    for k in plant.keyframes:
        end.update(dict(k.angles))
    first = get_up.keyframes[0]
    angles = dict(first.angles)
    angles.update({j: v for j, v in end.items() if j in angles})
    kfs = (replace(first, angles=tuple(angles.items())), *get_up.keyframes[1:])
    return replace(get_up, keyframes=kfs)


def get_up_toml(get_up: JointMotion, note_from: Path) -> str:
    """get_up_plant's file with the first keyframe's angles of `get_up` (the rest as it is)."""
    text = note_from.read_text()
    head, _, rest = text.partition("[keyframes.deg]")
    _, sep, tail = rest.partition("\n[[keyframes]]")
    lines = [f"{j} = {round(math.degrees(v), 2)}" for j, v in get_up.keyframes[0].angles]
    return head + "[keyframes.deg]\n" + "\n".join(lines) + "\n" + sep + tail


def search(
    world: MotionWorld,
    name: str,
    args: argparse.Namespace,
    log: Callable[[str], None],
) -> dict[str, float]:
    spec = SPECS[name]
    keys = [s[0] for s in spec]
    lo = np.array([s[3] for s in spec])
    hi = np.array([s[4] for s in spec])
    mean = np.array([s[1] for s in spec])
    sigma0 = np.array([s[2] for s in spec]) * args.sigma_scale
    if args.init is not None:
        start = json.loads(args.init.read_text())
        mean = np.array([float(start.get(k, s[1])) for k, s in zip(keys, spec, strict=True)])
    sigma = sigma0.copy()
    rng = np.random.default_rng(args.seed)
    tops: list[tuple[float, NDArray[np.float64]]] = []

    def params(v: NDArray[np.float64]) -> dict[str, float]:
        return {k: float(x) for k, x in zip(keys, v, strict=True)}

    for g in range(args.generations):
        cands = [mean] + [
            np.clip(mean + sigma * rng.standard_normal(mean.size), lo, hi)
            for _ in range(args.population - 1)
        ]
        scored = [
            (score(world, name, params(c), args.runs, args.seed + 1000 * g, args.mix_walk)[0], c)
            for c in cands
        ]
        scored.sort(key=lambda x: -x[0].fitness)
        elite = np.array([c for _, c in scored[: args.elite]])
        mean = elite.mean(axis=0)
        sigma = np.maximum(0.7 * sigma + 0.3 * elite.std(axis=0), 0.1 * sigma0)
        top = scored[0][0]
        tops.append((top.fitness, scored[0][1]))
        log(
            f"gen {g}: fitness {top.fitness:.3f} block at 0.3/0.5/1.0 s "
            f"{_at(top.reach_m, 0.3):.3f}/{_at(top.reach_m, 0.5):.3f}/{_at(top.reach_m, 1.0):.3f}"
            f" m, inner {top.inner_m:.3f}, tipped {top.tipped:.0%}, in goal {top.in_goal:.0%} "
            + json.dumps({k: round(v, 3) for k, v in params(scored[0][1]).items()})
        )
    if not tops:
        return params(mean)
    # a generation's winner won on few runs: the three best and the final mean on fresh runs
    tops.sort(key=lambda x: -x[0])
    finalists = [c for _, c in tops[:3]] + [mean]
    again = [
        score(world, name, params(c), 2 * args.runs, args.seed + 500_000, args.mix_walk)[0]
        for c in finalists
    ]
    return params(finalists[int(np.argmax([a.fitness for a in again]))])


def _at(reach: list[float], t: float) -> float:
    return float(reach[int(np.argmin(np.abs(PROBE_TC_S - t)))])


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("motion", choices=sorted(SPECS))
    ap.add_argument("--generations", type=int, default=8)
    ap.add_argument("--population", type=int, default=10)
    ap.add_argument("--elite", type=int, default=3)
    ap.add_argument("--runs", type=int, default=3, help="seeded runs per candidate")
    ap.add_argument("--seed", type=int, default=1_000_000, help="tuning seeds: 1000000+")
    ap.add_argument("--check-runs", type=int, default=20, help="fresh runs of the best")
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--init", type=Path, help="start from these parameters (--out's .json)")
    ap.add_argument("--sigma-scale", type=float, default=1.0)
    ap.add_argument("--dry", action="store_true", help="measure, write nothing")
    ap.add_argument("--mix-walk", action="store_true", help="every other run starts from a walk")
    args = ap.parse_args(argv)
    name = args.motion
    world = MotionWorld(Settings())

    def log(s: str) -> None:
        print(s, flush=True)

    best = search(world, name, args, log)
    check, motion = score(world, name, best, args.check_runs, args.seed + 600_000, args.mix_walk)
    summary = (
        f"on {args.check_runs} fresh runs: blocked at 0.3 / 0.5 / 1.0 / 1.5 s "
        + " / ".join(f"{_at(check.reach_m, t):.3f}" for t in (0.3, 0.5, 1.0, 1.5))
        + f" m (both sides, every run), inner edge {check.inner_m:.3f} m, "
        f"tipped {check.tipped:.0%}, in goal {check.in_goal:.0%}"
    )
    if name == "plant":
        up, up5, med = plant_get_ups(world, motion, args.check_runs, args.seed + 700_000)
        summary += f"; get-up after it {up:.0%} up, {up5:.0%} within 5 s, median {med:.2f} s"
    log("best " + summary)
    log(json.dumps({k: round(v, 3) for k, v in best.items()}))
    if args.dry:
        return 0
    out = args.out or OUT_DIR / f"{name}.toml"
    cmd = (
        f"scripts/block_search.py {name} --generations {args.generations} --population"
        f" {args.population} --elite {args.elite} --runs {args.runs} --seed {args.seed}"
        + (f" --init {args.init.name} --sigma-scale {args.sigma_scale}" if args.init else "")
        + (" --mix-walk" if args.mix_walk else "")
    )
    what = {
        "plant": "Plant: a symmetric wide knee-down block (B-Human's genuflect, FACTS-NAO §5.2,\n"
        "with both legs alike), arms out low; it ends low (falls = true) and holds the block\n"
        "until a get-up (get_up_plant).",
        "squat": "Squat: a deep symmetric squat with the knees and arms out low, on the feet;\n"
        "then the walk stands.",
    }[name]
    note = (
        f"{what}\nFound by {cmd}\n(a cross-entropy search under physics scored by the bench's "
        f"probe balls;\n{summary}).\nMeasured by goalie bench motions (block_reach_m)."
    )
    data = motion_data(name, best)
    out.write_text(
        joint_motion_toml(name, data["keyframes"], note, falls=bool(data["falls"]))  # type: ignore[arg-type]
    )
    out.with_suffix(".json").write_text(json.dumps(best, indent=1) + "\n")
    log(f"wrote {out}")
    if name == "plant" and args.out is None:
        gu = OUT_DIR / "get_up_plant.toml"
        gu.write_text(get_up_toml(get_up_from(motion, world.motions["get_up_plant"]), gu))
        log(f"wrote {gu} (its first keyframe)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
