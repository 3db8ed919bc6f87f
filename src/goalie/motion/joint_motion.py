"""Keyframe motions in joint space for the dynamic NAO body: one TOML file per motion in
`motion/data/joint/`, checked against the NAO's joint limits (`geometry/data/nao_v6.toml`) when
it loads, played by one player (`JointMotionPlayer`).

A motion file::

    name = "dive_left"
    side = "left"          # left | right | both (where it blocks)
    falls = true           # it ends on the ground
    mirror = ""            # or the name of the motion this one mirrors left <-> right

    [[keyframes]]
    t_s = 0.13                 # time of this keyframe from the start, strictly increasing
    interpolation = "smooth"   # from the previous keyframe: linear|smooth|ease_in|ease_out|step
    stiffness = { legs = 1.0, arms = 0.6 }   # for the phase that ends here: all, head, arms,
                                       # larm, rarm, legs, lleg, rleg or a joint name; 0..1
    balance = false                    # the phase balances on the feet (IMU feedback)
    [keyframes.deg]                    # degrees, LoLA joint names (B-Human's keyframe unit)
    LHipPitch = -48.0

Joints a keyframe leaves out keep the previous keyframe's angle (the first: the angle at the
start); stiffness left out keeps the previous phase's (the first: 1). Angles past a joint's
limit, unknown joints or keys, NaN, times not increasing: `MotionDataError` naming the file."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from goalie.geometry.nao_joints import LOLA_JOINT_INDEX, LOLA_JOINTS
from goalie.geometry.nao_model import joint_limits
from goalie.motion.keyframes import MotionDataError, ease, read_motion_files

DATA_DIR = Path(__file__).resolve().parent / "data" / "joint"

_INTERP = ("linear", "smooth", "ease_in", "ease_out", "step")
_ARM_PARTS = ("Shoulder", "Elbow", "Wrist")
_LEG_PARTS = ("Hip", "Knee", "Ankle")
_LARM = tuple(
    j for j in LOLA_JOINTS if j[0] == "L" and (any(p in j for p in _ARM_PARTS) or j == "LHand")
)
_RARM = tuple(
    j for j in LOLA_JOINTS if j[0] == "R" and (any(p in j for p in _ARM_PARTS) or j == "RHand")
)
_LLEG = tuple(j for j in LOLA_JOINTS if j[0] == "L" and any(p in j for p in _LEG_PARTS))
_RLEG = tuple(j for j in LOLA_JOINTS if j[0] == "R" and any(p in j for p in _LEG_PARTS))
_GROUPS: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {
        "all": LOLA_JOINTS,
        "head": ("HeadYaw", "HeadPitch"),
        "larm": _LARM,
        "rarm": _RARM,
        "lleg": _LLEG,
        "rleg": _RLEG,
        "arms": _LARM + _RARM,
        "legs": _LLEG + _RLEG,
    }
)
_ORDER = ("all", "head", "arms", "legs", "larm", "rarm", "lleg", "rleg")  # general -> specific

# Mirroring left <-> right: these joints change sign (rotations about x or z).
_FLIP = ("HeadYaw", "ShoulderRoll", "ElbowYaw", "ElbowRoll", "WristYaw", "HipRoll", "AnkleRoll")


@dataclass(frozen=True)
class JointKeyframe:
    """One keyframe: absolute time, interpolation from the previous one, the joints it sets
    (rad) and the stiffness of the phase that ends here (by joint)."""

    t_s: float
    interpolation: str
    angles: tuple[tuple[str, float], ...]
    stiffness: tuple[tuple[str, float], ...]
    balance: bool = False
    """The phase that ends here balances on the feet: the torso's pitch from the IMU feeds
    back to the ankle and hip pitches (`goalie.motion.joint_engine.balance`)."""


@dataclass(frozen=True)
class JointMotion:
    """A joint-space motion read from its data file."""

    name: str
    side: str
    falls: bool
    keyframes: tuple[JointKeyframe, ...]
    source: str = ""

    @property
    def duration_s(self) -> float:
        return self.keyframes[-1].t_s


def _num(v: Any, src: str, key: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise MotionDataError(f"{src}: '{key}' must be a finite number, got {v!r}")
    return float(v)


def _stiffness(d: Any, src: str, where: str) -> tuple[tuple[str, float], ...]:
    if isinstance(d, int | float) and not isinstance(d, bool):
        d = {"all": d}
    if not isinstance(d, Mapping):
        raise MotionDataError(f"{src}: '{where}.stiffness' must be a number or a table")
    out: dict[str, float] = {}
    keys = sorted(d, key=lambda k: _ORDER.index(k) if k in _ORDER else len(_ORDER))
    for k in keys:
        v = _num(d[k], src, f"{where}.stiffness.{k}")
        if not 0.0 <= v <= 1.0:
            raise MotionDataError(f"{src}: '{where}.stiffness.{k}' must be in 0..1, got {v}")
        if k in _GROUPS:
            out.update({j: v for j in _GROUPS[k]})
        elif k in LOLA_JOINT_INDEX:
            out[k] = v
        else:
            raise MotionDataError(f"{src}: unknown joint or group '{where}.stiffness.{k}'")
    return tuple(out.items())


_KF_KEYS = frozenset({"t_s", "interpolation", "stiffness", "deg", "balance"})


def _check_limits(
    angles: tuple[tuple[str, float], ...], src: str, where: str
) -> tuple[tuple[str, float], ...]:
    lim = joint_limits()
    for n, a in angles:
        lo, hi = lim[n]
        if not lo - 1e-6 <= a <= hi + 1e-6:
            raise MotionDataError(
                f"{src}: '{where}.deg.{n}' = {math.degrees(a):.2f} deg is past the joint's limits"
                f" [{math.degrees(lo):.2f}, {math.degrees(hi):.2f}] deg"
            )
    return angles


def parse_joint_motion(
    data: Mapping[str, Any], src: str, others: Mapping[str, Mapping[str, Any]] | None = None
) -> JointMotion:
    """A motion from parsed TOML; `others` (name -> data) resolves `mirror`."""
    for k in data:
        if k not in ("name", "side", "falls", "mirror", "keyframes"):
            raise MotionDataError(f"{src}: unknown key '{k}'")
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise MotionDataError(f"{src}: 'name' must be a non-empty string")
    if data.get("mirror"):
        of = data["mirror"]
        if others is None or of not in others:
            raise MotionDataError(f"{src}: 'mirror' names unknown motion {of!r}")
        if set(data) - {"name", "mirror"}:
            raise MotionDataError(f"{src}: a mirrored motion has only 'name' and 'mirror'")
        base = parse_joint_motion(others[of], f"{src} (mirror of {of})", None)
        m = mirror_motion(base, name)
        for i, kf in enumerate(m.keyframes):
            _check_limits(kf.angles, src, f"keyframes[{i}] (mirrored)")
        return replace(m, source=src)
    side = data.get("side", "both")
    if side not in ("left", "right", "both"):
        raise MotionDataError(f"{src}: 'side' must be left, right or both")
    falls = data.get("falls", False)
    if not isinstance(falls, bool):
        raise MotionDataError(f"{src}: 'falls' must be true or false")
    raw = data.get("keyframes")
    if not isinstance(raw, list) or not raw:
        raise MotionDataError(f"{src}: 'keyframes' must be a non-empty array of tables")
    kfs = []
    last_t = 0.0
    for i, d in enumerate(raw):
        where = f"keyframes[{i}]"
        if not isinstance(d, Mapping):
            raise MotionDataError(f"{src}: '{where}' must be a table")
        for k in d:
            if k not in _KF_KEYS:
                raise MotionDataError(f"{src}: unknown key '{where}.{k}'")
        if "t_s" not in d:
            raise MotionDataError(f"{src}: missing key '{where}.t_s'")
        t = _num(d["t_s"], src, f"{where}.t_s")
        if not t > last_t:
            raise MotionDataError(
                f"{src}: '{where}.t_s' = {t} must be greater than the previous keyframe's"
                f" ({last_t}; times are from the start and strictly increasing)"
            )
        last_t = t
        interp = d.get("interpolation", "smooth")
        if interp not in _INTERP:
            raise MotionDataError(f"{src}: '{where}.interpolation' must be one of {list(_INTERP)}")
        deg = d.get("deg", {})
        if not isinstance(deg, Mapping):
            raise MotionDataError(f"{src}: '{where}.deg' must be a table")
        angles = []
        for n, v in deg.items():
            if n not in LOLA_JOINT_INDEX:
                raise MotionDataError(f"{src}: unknown joint '{where}.deg.{n}'")
            angles.append((n, math.radians(_num(v, src, f"{where}.deg.{n}"))))
        balance = d.get("balance", False)
        if not isinstance(balance, bool):
            raise MotionDataError(f"{src}: '{where}.balance' must be true or false")
        kfs.append(
            JointKeyframe(
                t,
                interp,
                _check_limits(tuple(angles), src, where),
                _stiffness(d["stiffness"], src, where) if "stiffness" in d else (),
                balance,
            )
        )
    return JointMotion(name, side, falls, tuple(kfs), src)


def _mirror_name(n: str) -> str:
    if n[0] == "L" and n != "LHipYawPitch":
        return "R" + n[1:]
    if n[0] == "R":
        return "L" + n[1:]
    return n


def _mirror_value(n: str, v: float) -> float:
    return -v if any(n.endswith(f) for f in _FLIP) else v


def mirror_motion(m: JointMotion, name: str) -> JointMotion:
    """The left-right mirror image (HipYawPitch, one motor for both legs, stays)."""
    side = {"left": "right", "right": "left"}.get(m.side, m.side)
    kfs = tuple(
        replace(
            k,
            angles=tuple((_mirror_name(n), _mirror_value(n, v)) for n, v in k.angles),
            stiffness=tuple((_mirror_name(n), v) for n, v in k.stiffness),
        )
        for k in m.keyframes
    )
    return replace(m, name=name, side=side, keyframes=kfs)


def joint_motion_toml(
    name: str, keyframes: Sequence[Mapping[str, Any]], note: str = "", falls: bool = False
) -> str:
    """A motion data file's text (the format `parse_joint_motion` reads): `keyframes` are
    mappings with `t_s` and optionally `interpolation`, `stiffness` (joint -> 0..1) and `deg`
    (joint -> degrees); `note` becomes the leading comment; a symmetric motion (side "both")
    that ends on the ground if `falls`. The search scripts write with it."""
    lines = [f"# {line}".rstrip() for line in note.splitlines()]
    lines += [f'name = "{name}"', 'side = "both"', f"falls = {str(falls).lower()}", ""]
    for kf in keyframes:
        lines += ["[[keyframes]]", f"t_s = {kf['t_s']}"]
        if "interpolation" in kf:
            lines.append(f'interpolation = "{kf["interpolation"]}"')
        if kf.get("balance"):
            lines.append("balance = true")
        if "stiffness" in kf:
            st = ", ".join(f"{k} = {v}" for k, v in kf["stiffness"].items())
            lines.append(f"stiffness = {{ {st} }}")
        if "deg" in kf:
            lines.append("[keyframes.deg]")
            lines += [f"{j} = {v}" for j, v in kf["deg"].items()]
        lines.append("")
    return "\n".join(lines)


def load_joint_motions(data_dir: Path = DATA_DIR) -> dict[str, JointMotion]:
    """Every joint motion file in `data_dir`, by name."""
    raw = read_motion_files(data_dir)
    others = {n: d for n, (_, d) in raw.items()}
    return {n: parse_joint_motion(d, src, others) for n, (src, d) in raw.items()}


class JointMotionPlayer:
    """Plays a motion from the joint angles at its start: `at(t)` gives the 25 targets (rad,
    LoLA order) and stiffnesses t seconds after the start."""

    def __init__(self, motion: JointMotion, start_rad: NDArray[np.float64]) -> None:
        self.motion = motion
        n = len(LOLA_JOINTS)
        lim = joint_limits()
        # measured angles can read a hair past a limit: start from inside them
        q = np.clip(
            np.asarray(start_rad, float),
            [lim[j][0] for j in LOLA_JOINTS],
            [lim[j][1] for j in LOLA_JOINTS],
        )
        s = np.ones(n)
        self._times = [0.0]
        self._poses = [q.copy()]
        self._stiff = [s.copy()]
        self._interp = ["step"]
        self._balance = [False]
        for k in motion.keyframes:
            for j, a in k.angles:
                q[LOLA_JOINT_INDEX[j]] = a
            for j, v in k.stiffness:
                s[LOLA_JOINT_INDEX[j]] = v
            self._times.append(k.t_s)
            self._poses.append(q.copy())
            self._stiff.append(s.copy())
            self._interp.append(k.interpolation)
            self._balance.append(k.balance)

    @property
    def duration_s(self) -> float:
        return self.motion.duration_s

    def balancing(self, t_s: float) -> bool:
        """Whether the phase playing at `t_s` balances (past the end: the last one's)."""
        ts = self._times
        if t_s >= ts[-1]:
            return self._balance[-1]
        i = 1
        while ts[i] <= t_s:
            i += 1
        return self._balance[i]

    def at(self, t_s: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        ts = self._times
        if t_s >= ts[-1]:
            return self._poses[-1], self._stiff[-1]
        i = 1
        while ts[i] <= t_s:
            i += 1
        w = ease(self._interp[i], (t_s - ts[i - 1]) / (ts[i] - ts[i - 1]))  # type: ignore[arg-type]
        a, b = self._poses[i - 1], self._poses[i]
        return a + w * (b - a), self._stiff[i]
