"""Keyframe motions as data (DESIGN.md, convention 5): one TOML file per motion in
`motion/data/`, one engine (`KeyframePlayer`), no per-motion code.

A motion file::

    name = "dive_left"
    defence = true          # offered to the defence decision, with its reach
    side = "left"           # 'left', 'right' or 'both' (where it blocks)
    falls = true            # ends on the ground (get_up follows)
    rebase = false          # at the start, move the robot frame under the torso (get-up)
    mirror = ""             # or the name of a motion this one mirrors left <-> right

    [[keyframes]]
    duration_s = 0.1                      # time to move from the previous keyframe here
    interpolation = "smooth"              # linear | smooth | ease_in | ease_out | step
    torso_offset_m = [0.0, 0.05, 0.30]    # robot frame (feet), metres
    torso_roll_rad = -0.2                 # positive leans right
    torso_pitch_rad = 0.0                 # positive leans forward
    base_delta = [0.0, 0.0, 0.0]          # robot frame motion over this keyframe (m, m, rad)
    stand = false                         # true: the standing posture (other body keys ignored)
    on_ground = true                      # the body lies / sits on the ground from here on
    [keyframes.joints]
    l_shoulder_roll = 1.5                 # radians, names as geometry/kinematics.py KEEPER_JOINTS

Keys left out of a keyframe keep the previous keyframe's value; the first keyframe moves from
wherever the body is when the motion starts. Head joints are left to head control unless a
keyframe names them.

Each defence motion publishes its reach over time (`MotionReach`, `motion/reach.py`), derived by
forward kinematics of the keyframed body (`motion/body.py`) from the standing posture."""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Literal, cast

from goalie.geometry.kinematics import KEEPER_JOINTS, NaoDimensions

DATA_DIR = Path(__file__).resolve().parent / "data"

Interpolation = Literal["linear", "smooth", "ease_in", "ease_out", "step"]
_INTERP: tuple[Interpolation, ...] = ("linear", "smooth", "ease_in", "ease_out", "step")

JOINTS = KEEPER_JOINTS
HEAD_JOINTS = ("head_yaw", "head_pitch")


class MotionDataError(ValueError):
    """A motion file is malformed; the message names the file and the key."""


@dataclass(frozen=True)
class BodyPose:
    """A full body posture in the robot frame (metres, radians)."""

    torso_offset_m: tuple[float, float, float]
    torso_roll_rad: float
    torso_pitch_rad: float
    joints: tuple[tuple[str, float], ...]

    def joint_map(self) -> dict[str, float]:
        return dict(self.joints)


@dataclass(frozen=True)
class Keyframe:
    """One keyframe; None means 'as the previous keyframe'."""

    duration_s: float
    interpolation: Interpolation
    torso_offset_m: tuple[float, float, float] | None = None
    torso_roll_rad: float | None = None
    torso_pitch_rad: float | None = None
    joints: tuple[tuple[str, float], ...] = ()
    base_delta: tuple[float, float, float] = (0.0, 0.0, 0.0)
    stand: bool = False
    on_ground: bool | None = None


@dataclass(frozen=True)
class MotionData:
    """A keyframe motion read from its data file."""

    name: str
    defence: bool
    side: str
    falls: bool
    rebase: bool
    keyframes: tuple[Keyframe, ...]
    source: str = ""

    @property
    def duration_s(self) -> float:
        return sum(k.duration_s for k in self.keyframes)

    @property
    def head_controlled(self) -> bool:
        """True when no keyframe moves the head (head control keeps it)."""
        return not any(n in HEAD_JOINTS for k in self.keyframes for n, _ in k.joints)


# --- parsing -------------------------------------------------------------------------------


def _num(v: Any, src: str, key: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise MotionDataError(f"{src}: '{key}' must be a finite number, got {v!r}")
    return float(v)


def _vec3(v: Any, src: str, key: str) -> tuple[float, float, float]:
    if not isinstance(v, list) or len(v) != 3:
        raise MotionDataError(f"{src}: '{key}' must be an array of 3 numbers, got {v!r}")
    return (_num(v[0], src, key), _num(v[1], src, key), _num(v[2], src, key))


_TOP_KEYS = frozenset({"name", "defence", "side", "falls", "rebase", "mirror", "keyframes"})
_KF_KEYS = frozenset(
    {
        "duration_s",
        "interpolation",
        "torso_offset_m",
        "torso_roll_rad",
        "torso_pitch_rad",
        "base_delta",
        "stand",
        "on_ground",
        "joints",
    }
)


def _keyframe(d: Mapping[str, Any], src: str, i: int) -> Keyframe:
    where = f"keyframes[{i}]"
    for k in d:
        if k not in _KF_KEYS:
            raise MotionDataError(f"{src}: unknown key '{where}.{k}'")
    if "duration_s" not in d:
        raise MotionDataError(f"{src}: missing key '{where}.duration_s'")
    dur = _num(d["duration_s"], src, f"{where}.duration_s")
    if dur < 0:
        raise MotionDataError(f"{src}: '{where}.duration_s' must be >= 0")
    interp = d.get("interpolation", "smooth")
    if interp not in _INTERP:
        raise MotionDataError(f"{src}: '{where}.interpolation' must be one of {list(_INTERP)}")
    joints = d.get("joints", {})
    if not isinstance(joints, Mapping):
        raise MotionDataError(f"{src}: '{where}.joints' must be a table")
    for n in joints:
        if n not in JOINTS:
            raise MotionDataError(f"{src}: unknown joint '{where}.joints.{n}'")
    for b in ("stand", "on_ground"):
        if b in d and not isinstance(d[b], bool):
            raise MotionDataError(f"{src}: '{where}.{b}' must be true or false")
    return Keyframe(
        duration_s=dur,
        interpolation=cast(Interpolation, interp),
        torso_offset_m=_vec3(d["torso_offset_m"], src, f"{where}.torso_offset_m")
        if "torso_offset_m" in d
        else None,
        torso_roll_rad=_num(d["torso_roll_rad"], src, f"{where}.torso_roll_rad")
        if "torso_roll_rad" in d
        else None,
        torso_pitch_rad=_num(d["torso_pitch_rad"], src, f"{where}.torso_pitch_rad")
        if "torso_pitch_rad" in d
        else None,
        joints=tuple((n, _num(v, src, f"{where}.joints.{n}")) for n, v in joints.items()),
        base_delta=_vec3(d["base_delta"], src, f"{where}.base_delta")
        if "base_delta" in d
        else (0.0, 0.0, 0.0),
        stand=bool(d.get("stand", False)),
        on_ground=d.get("on_ground"),
    )


def _mirror_joint(name: str, value: float) -> tuple[str, float]:
    if name.startswith("l_"):
        other = "r_" + name[2:]
    elif name.startswith("r_"):
        other = "l_" + name[2:]
    else:
        other = name
    flip = name.endswith("_roll") or name == "head_yaw"
    return other, -value if flip else value


def mirror(m: MotionData, name: str) -> MotionData:
    """The left-right mirror image of a motion."""
    side = {"left": "right", "right": "left"}.get(m.side, m.side)
    kfs = []
    for k in m.keyframes:
        kfs.append(
            replace(
                k,
                torso_offset_m=None
                if k.torso_offset_m is None
                else (k.torso_offset_m[0], -k.torso_offset_m[1], k.torso_offset_m[2]),
                torso_roll_rad=None if k.torso_roll_rad is None else -k.torso_roll_rad,
                joints=tuple(_mirror_joint(n, v) for n, v in k.joints),
                base_delta=(k.base_delta[0], -k.base_delta[1], -k.base_delta[2]),
            )
        )
    return replace(m, name=name, side=side, keyframes=tuple(kfs))


def parse_motion(
    data: Mapping[str, Any], src: str, others: Mapping[str, Mapping[str, Any]] | None = None
) -> MotionData:
    """A motion from parsed TOML; `others` (name -> data) resolves `mirror`."""
    for k in data:
        if k not in _TOP_KEYS:
            raise MotionDataError(f"{src}: unknown key '{k}'")
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise MotionDataError(f"{src}: 'name' must be a non-empty string")
    mirror_of = data.get("mirror", "")
    if mirror_of:
        if others is None or mirror_of not in others:
            raise MotionDataError(f"{src}: 'mirror' names unknown motion {mirror_of!r}")
        if set(data) - {"name", "mirror"}:
            raise MotionDataError(f"{src}: a mirrored motion has only 'name' and 'mirror'")
        base = parse_motion(others[mirror_of], f"{src} (mirror of {mirror_of})", None)
        return replace(mirror(base, name), source=src)
    side = data.get("side", "both")
    if side not in ("left", "right", "both"):
        raise MotionDataError(f"{src}: 'side' must be left, right or both")
    flags = {}
    for b in ("defence", "falls", "rebase"):
        v = data.get(b, False)
        if not isinstance(v, bool):
            raise MotionDataError(f"{src}: '{b}' must be true or false")
        flags[b] = v
    kfs = data.get("keyframes")
    if not isinstance(kfs, list) or not kfs:
        raise MotionDataError(f"{src}: 'keyframes' must be a non-empty array of tables")
    keyframes = tuple(_keyframe(k, src, i) for i, k in enumerate(kfs))
    return MotionData(
        name, flags["defence"], side, flags["falls"], flags["rebase"], keyframes, source=src
    )


def read_motion_files(data_dir: Path) -> dict[str, tuple[str, dict[str, Any]]]:
    """Every motion file (`*.toml`) in `data_dir` as parsed TOML, by its `name`, with the file's
    path; a TOML error, a missing name or a name used twice is a `MotionDataError`."""
    raw: dict[str, tuple[str, dict[str, Any]]] = {}
    for p in sorted(data_dir.glob("*.toml")):
        try:
            d = tomllib.loads(p.read_text())
        except tomllib.TOMLDecodeError as e:
            raise MotionDataError(f"{p}: {e}") from None
        name = d.get("name")
        if not isinstance(name, str):
            raise MotionDataError(f"{p}: 'name' must be a string")
        if name in raw:
            raise MotionDataError(f"{p}: motion {name!r} also defined in {raw[name][0]}")
        raw[name] = (str(p), d)
    return raw


def load_motions(data_dir: Path = DATA_DIR) -> dict[str, MotionData]:
    """Every motion file in `data_dir`, by motion name."""
    raw = read_motion_files(data_dir)
    others = {n: d for n, (_, d) in raw.items()}
    return {n: parse_motion(d, src, others) for n, (src, d) in raw.items()}


# --- playing -------------------------------------------------------------------------------


def ease(kind: Interpolation, s: float) -> float:
    """Interpolation weight for progress s in [0, 1]."""
    s = min(1.0, max(0.0, s))
    if kind == "linear":
        return s
    if kind == "smooth":
        return s * s * (3.0 - 2.0 * s)
    if kind == "ease_in":
        return s * s
    if kind == "ease_out":
        return 1.0 - (1.0 - s) * (1.0 - s)
    return 1.0  # step


def resolve(m: MotionData, start: BodyPose, stand: BodyPose) -> list[BodyPose]:
    """Absolute postures of the keyframes, given the posture at the start of the motion."""
    out = []
    cur = start
    for k in m.keyframes:
        if k.stand:
            joints = dict(cur.joints)
            joints.update(stand.joints)
            cur = replace(stand, joints=tuple(joints.items()))
        else:
            joints = dict(cur.joints)
            joints.update(k.joints)
            cur = BodyPose(
                k.torso_offset_m if k.torso_offset_m is not None else cur.torso_offset_m,
                k.torso_roll_rad if k.torso_roll_rad is not None else cur.torso_roll_rad,
                k.torso_pitch_rad if k.torso_pitch_rad is not None else cur.torso_pitch_rad,
                tuple(joints.items()),
            )
        out.append(cur)
    return out


def blend(a: BodyPose, b: BodyPose, w: float) -> BodyPose:
    """a + w (b - a) for every coordinate (joints missing in one side keep the other's)."""
    ja, jb = a.joint_map(), b.joint_map()
    joints = {n: ja.get(n, jb.get(n, 0.0)) for n in (*ja, *jb)}
    for n in joints:
        va, vb = ja.get(n, jb.get(n, 0.0)), jb.get(n, ja.get(n, 0.0))
        joints[n] = va + w * (vb - va)
    off = tuple(x + w * (y - x) for x, y in zip(a.torso_offset_m, b.torso_offset_m, strict=True))
    return BodyPose(
        (off[0], off[1], off[2]),
        a.torso_roll_rad + w * (b.torso_roll_rad - a.torso_roll_rad),
        a.torso_pitch_rad + w * (b.torso_pitch_rad - a.torso_pitch_rad),
        tuple(joints.items()),
    )


def pose_at(m: MotionData, poses: list[BodyPose], start: BodyPose, t_s: float) -> BodyPose:
    """The posture t_s after the motion started (poses from `resolve`)."""
    prev = start
    t = t_s
    for k, p in zip(m.keyframes, poses, strict=True):
        if t < k.duration_s:
            return blend(prev, p, ease(k.interpolation, t / k.duration_s))
        t -= k.duration_s
        prev = p
    return poses[-1]


def on_ground_at(m: MotionData, start_on_ground: bool, t_s: float) -> bool:
    """Whether the body is on the ground t_s after the start (flag of the last keyframe reached)."""
    flag = start_on_ground
    t = 0.0
    for k in m.keyframes:
        t += k.duration_s
        if t > t_s + 1e-9:
            break
        if k.on_ground is not None:
            flag = k.on_ground
    return flag


def ground_from_s(m: MotionData) -> float:
    """Seconds after the start when the motion first reaches an on_ground keyframe; inf if never."""
    t = 0.0
    for k in m.keyframes:
        t += k.duration_s
        if k.on_ground:
            return t
    return math.inf


def standing_pose(dims: NaoDimensions, knee_rad: float, arm_pitch_rad: float) -> BodyPose:
    """The standing / walking posture (no head joints)."""
    k = knee_rad
    joints = (
        ("l_shoulder_pitch", arm_pitch_rad),
        ("r_shoulder_pitch", arm_pitch_rad),
        ("l_shoulder_roll", 0.1),
        ("r_shoulder_roll", -0.1),
        ("l_hip_roll", 0.0),
        ("r_hip_roll", 0.0),
        ("l_hip_pitch", -k / 2),
        ("r_hip_pitch", -k / 2),
        ("l_knee", k),
        ("r_knee", k),
        ("l_ankle_pitch", -k / 2),
        ("r_ankle_pitch", -k / 2),
    )
    return BodyPose((0.0, 0.0, dims.torso_height(k)), 0.0, 0.0, joints)
