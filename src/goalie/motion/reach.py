"""The reach over time of the defence motions (`MotionReach`): by forward kinematics of their
keyframes from the standing posture, or measured under physics (a reach table), and of
stepping sideways with the walk."""

from __future__ import annotations

import itertools
import math
from typing import Any

from goalie.geometry.kinematics import NaoDimensions
from goalie.motion.body import body_points, lateral_cover
from goalie.motion.keyframes import (
    DATA_DIR,
    BodyPose,
    MotionData,
    MotionDataError,
    ground_from_s,
    load_motions,
    pose_at,
    resolve,
    standing_pose,
)
from goalie.motion.params import MotionParams
from goalie.representations.motion import MotionReach


def motion_reach(
    m: MotionData,
    dims: NaoDimensions,
    stand: BodyPose,
    block_height_m: float,
    get_up: MotionData | None,
    step_s: float = 0.05,
) -> MotionReach:
    """The reach over time of motion `m` started from the standing posture, by forward
    kinematics: at each sample, how far out on its side the body parts low enough to stop a
    rolling ball (below `block_height_m`) extend (ball radius not included)."""
    poses = resolve(m, stand, stand)
    dur = m.duration_s
    n = max(1, math.ceil(dur / step_s - 1e-9))
    times = [min(dur, i * step_s) for i in range(n + 1)]
    reach = []
    for t in times:
        p = pose_at(m, poses, stand, t)
        pts = body_points(
            dims, p.torso_offset_m, p.torso_roll_rad, p.torso_pitch_rad, p.joint_map()
        )
        reach.append(lateral_cover(pts, block_height_m, m.side)[1])
    final = poses[-1]
    pts = body_points(
        dims, final.torso_offset_m, final.torso_roll_rad, final.torso_pitch_rad, final.joint_map()
    )
    inner = lateral_cover(pts, block_height_m, m.side)[0]
    total = dur
    ground = 0.0
    if m.falls:
        ground = dur - min(dur, ground_from_s(m))
        if get_up is not None:
            total += get_up.duration_s
            t_up = 0.0
            for k in get_up.keyframes:
                t_up += k.duration_s
                if k.on_ground is False:
                    break
            ground += t_up
    return MotionReach(
        name=m.name,
        side=m.side,
        times_s=tuple(times),
        lateral_reach_m=tuple(reach),
        min_lateral_m=inner,
        duration_s=total,
        ground_time_s=ground,
        falls=m.falls,
    )


def walk_reach(
    name: str,
    stand_reach_m: float,
    max_vy_m_s: float,
    accel_m_s2: float,
    horizon_s: float = 3.0,
    step_s: float = 0.1,
    from_stand: tuple[tuple[float, float], ...] = (),
) -> MotionReach:
    """Reach over time of stepping sideways with the walk (from standing still): the standing
    reach plus the distance walked with acceleration `accel_m_s2` up to `max_vy_m_s`; or, where
    the body's start was measured (`from_stand`: (t s, m sideways) from the stand, the dynamic
    NAO's walk), that distance, then `max_vy_m_s` on from its last sample."""
    t_acc = max_vy_m_s / accel_m_s2
    times, reach = [], []
    for i in range(round(horizon_s / step_s) + 1):
        t = i * step_s
        if from_stand:
            t_end, d_end = from_stand[-1]
            d = _interp(from_stand, t) if t <= t_end else d_end + max_vy_m_s * (t - t_end)
        elif t <= t_acc:
            d = 0.5 * accel_m_s2 * t * t
        else:
            d = 0.5 * accel_m_s2 * t_acc * t_acc + max_vy_m_s * (t - t_acc)
        times.append(t)
        reach.append(stand_reach_m + d)
    return MotionReach(name, "both", tuple(times), tuple(reach), 0.0, horizon_s, 0.0, False)


def _interp(pairs: tuple[tuple[float, float], ...], t: float) -> float:
    """Linear between the samples (t ascending), held at the ends."""
    if t <= pairs[0][0]:
        return pairs[0][1]
    for (t0, v0), (t1, v1) in itertools.pairwise(pairs):
        if t <= t1:
            return v0 + (v1 - v0) * (t - t0) / (t1 - t0)
    return pairs[-1][1]


def load_motion_reaches(settings: Any = None) -> tuple[MotionReach, ...]:
    """The reach over time of every defence motion (the motion files with `defence = true`),
    and of stepping sideways with the walk ('sidestep' and 'walk', the same walk here), from
    the default configuration or `settings` (a `goalie.config.Settings`)."""
    from goalie.config import Settings
    from goalie.geometry.field import FieldDimensions

    s = settings if settings is not None else Settings()
    dims = s.load(NaoDimensions, "robot")
    mp = s.load(MotionParams, "motion")
    ball_d = s.load(FieldDimensions, "field").ball_diameter_m
    motions = load_motions()
    stand = standing_pose(dims, mp.stand_knee_rad, mp.arm_pitch_rad)
    out = [
        motion_reach(m, dims, stand, ball_d, motions.get("get_up"))
        for m in motions.values()
        if m.defence
    ]
    vy = mp.max_vy_m_s
    table = resolve_reach_table(mp.reach_table, s)
    start: tuple[tuple[float, float], ...] = ()
    if table:
        measured, vy_measured = load_reach_table(table)
        out = [measured.get(r.name, r) for r in out]
        vy = min(vy, vy_measured)
        start = load_walk_start(table)
    stand_reach = next((r.lateral_reach_m[0] for r in out if r.name == "stand"), 0.0)
    out += [
        walk_reach(n, stand_reach, vy, mp.accel_m_s2, from_stand=start)
        for n in ("sidestep", "walk")
    ]
    return tuple(out)


REACH_DIR = DATA_DIR / "reach"


def resolve_reach_table(name: str, settings: Any) -> str:
    """The reach table `motion.reach_table` names: 'auto' is the table of the body the keeper
    drives, 'dynamic' (measured under physics) on the dynamic body (`sim.body`, read as a
    setting: the keeper does not import the simulator), '' (forward kinematics of the
    keyframes) on the kinematic one."""
    if name != "auto":
        return name
    return "dynamic" if settings.keeper_body() == "dynamic" else ""


def load_reach_table(name: str) -> tuple[dict[str, MotionReach], float]:
    """A reach table measured under physics (written by scripts/reach_tables.py from
    `goalie bench motions`): the motions' reaches by name, and the walk's sideways speed (m/s)."""
    import json

    path = REACH_DIR / f"{name}.json"
    try:
        d = json.loads(path.read_text())
        motions = {
            n: MotionReach(
                name=n,
                side=str(m["side"]),
                times_s=tuple(float(t) for t in m["times_s"]),
                lateral_reach_m=tuple(float(r) for r in m["lateral_reach_m"]),
                min_lateral_m=float(m["min_lateral_m"]),
                duration_s=float(m["duration_s"]),
                ground_time_s=float(m["ground_time_s"]),
                falls=bool(m["falls"]),
            )
            for n, m in d["motions"].items()
        }
        vy = float(d["walk"]["sideways_mps"])
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise MotionDataError(f"{path}: not a reach table ({e})") from None
    for r in motions.values():
        ok = len(r.times_s) == len(r.lateral_reach_m) > 0 and all(
            math.isfinite(v) for v in (*r.times_s, *r.lateral_reach_m)
        )
        if not ok or any(b <= a for a, b in zip(r.times_s, r.times_s[1:], strict=False)):
            raise MotionDataError(f"{path}: motion {r.name!r}: bad times or reaches")
    return motions, vy


def load_walk_start(name: str) -> tuple[tuple[float, float], ...]:
    """The reach table's measured start of the walk sideways from the stand ((t s, m), from
    `goalie bench motions --only walk_start`), or () where it has none."""
    import json

    path = REACH_DIR / f"{name}.json"
    try:
        raw = json.loads(path.read_text())["walk"].get("from_stand_m", [])
        pairs = tuple((float(t), float(v)) for t, v in raw)
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as e:
        raise MotionDataError(f"{path}: not a reach table ({e})") from None
    ok = all(math.isfinite(t) and math.isfinite(v) for t, v in pairs)
    if not ok or any(b[0] <= a[0] for a, b in itertools.pairwise(pairs)):
        raise MotionDataError(f"{path}: walk.from_stand_m: bad times or distances")
    return pairs
