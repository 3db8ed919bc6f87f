"""The NAO V6's links, joints, motors and feet as data (`geometry/data/nao_v6.toml`, FACTS-NAO
§1), read into frozen dataclasses in SI units. Shared by the simulator's dynamic body (which
generates its MJCF from it), the keeper's motion files (checked against its limits) and the
keeper's forward kinematics of measured joints (`forward_kinematics`).

Inertias in the data are about the joint origin (B-Human's convention); `LinkSpec.inertia_com`
gives them about the CoM (parallel-axis shift), as MuJoCo expects."""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from goalie.geometry.nao_joints import LOLA_JOINTS

DATA_FILE = Path(__file__).resolve().parent / "data" / "nao_v6.toml"


class NaoModelError(ValueError):
    """The body data file is malformed; the message names the file and the key."""


@dataclass(frozen=True)
class MotorSpec:
    """A motor class's servo at stiffness 1."""

    kp_nm_per_rad: float
    """Position gain, N m / rad."""
    damping_nms_per_rad: float
    """Joint viscous damping, N m s / rad."""
    armature_kgm2: float
    """Rotor inertia seen at the joint, kg m^2."""


@dataclass(frozen=True)
class LinkSpec:
    """One link and the hinge that moves it (the torso: no hinge)."""

    name: str
    parent: str
    """Parent link name ("" for the torso)."""
    pos_m: tuple[float, float, float]
    """Joint origin in the parent link's frame, metres."""
    joint: str
    """Hinge name ("" for the torso)."""
    axis: tuple[float, float, float]
    """Hinge axis in the link frame (unit)."""
    lower_rad: float
    upper_rad: float
    velocity_radps: float
    """Motor's no-load speed, rad/s."""
    effort_nm: float
    """The URDF's effort limit, N m (documentation only: the servo's torque is `stall_nm`'s
    torque-speed line)."""
    motor: str
    mass_kg: float
    com_m: tuple[float, float, float]
    """Centre of mass in the link frame, metres."""
    inertia_origin_kgm2: tuple[float, float, float, float, float, float]
    """xx, yy, zz, xy, xz, yz about the link origin (the joint), kg m^2."""
    stall_nm: float = 0.0
    """The joint's DC motor and gear: torque at stall (full stiffness), N m."""
    no_load_radps: float = 0.0
    """The joint's DC motor and gear: speed at no load (full stiffness), rad/s."""

    def inertia_com(self) -> tuple[float, float, float, float, float, float]:
        """xx, yy, zz, xy, xz, yz about the CoM, kg m^2: I_c = I_o - m (|c|^2 E - c c^T),
        with the diagonal kept positive and inside the triangle inequality (some origin
        values are too small for their CoM offset after rounding)."""
        xx, yy, zz, xy, xz, yz = self.inertia_origin_kgm2
        m = self.mass_kg
        cx, cy, cz = self.com_m
        ixx = xx - m * (cy * cy + cz * cz)
        iyy = yy - m * (cx * cx + cz * cz)
        izz = zz - m * (cx * cx + cy * cy)
        ixy = xy + m * cx * cy
        ixz = xz + m * cx * cz
        iyz = yz + m * cy * cz
        floor = 1e-7 + 1e-3 * max(xx, yy, zz)
        d = [max(v, floor) for v in (ixx, iyy, izz)]
        for i in range(3):
            others = d[(i + 1) % 3] + d[(i + 2) % 3]
            if d[i] > others:
                d[i] = 0.99 * others
        if not _positive_definite(d, (ixy, ixz, iyz)):
            ixy = ixz = iyz = 0.0
        return (d[0], d[1], d[2], ixy, ixz, iyz)


def _positive_definite(d: list[float], off: tuple[float, float, float]) -> bool:
    m = np.array([[d[0], off[0], off[1]], [off[0], d[1], off[2]], [off[1], off[2], d[2]]])
    return bool(np.all(np.linalg.eigvalsh(m) > 0))


@dataclass(frozen=True)
class FootSpec:
    """The sole (from the ankle's projection on it) and the four FSRs, metres."""

    height_m: float
    """Ankle to sole."""
    front_m: float
    back_m: float
    inner_m: float
    outer_m: float
    sole_thickness_m: float
    fsr_left_m: tuple[tuple[float, float], ...]
    """FL, FR, RL, RR (x forward, y left) under the left ankle."""
    fsr_right_m: tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class NaoModel:
    """The whole body."""

    links: tuple[LinkSpec, ...]
    """The torso first, then every other link after its parent."""
    motors: dict[str, MotorSpec]
    foot: FootSpec
    imu_pos_m: tuple[float, float, float]
    """Accelerometer position in the torso frame, metres."""

    @property
    def total_mass_kg(self) -> float:
        return sum(link.mass_kg for link in self.links)

    def joint(self, name: str) -> LinkSpec:
        for link in self.links:
            if link.joint == name:
                return link
        raise KeyError(name)

    def limits(self) -> dict[str, tuple[float, float]]:
        """Joint name -> (lower, upper), rad (every hinge, RHipYawPitch too)."""
        return {k.joint: (k.lower_rad, k.upper_rad) for k in self.links if k.joint}


def _f(v: Any, src: str, key: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise NaoModelError(f"{src}: '{key}' must be a finite number, got {v!r}")
    return float(v)


def _vec(v: Any, n: int, src: str, key: str, scale: float = 1.0) -> tuple[float, ...]:
    if not isinstance(v, list) or len(v) != n:
        raise NaoModelError(f"{src}: '{key}' must be an array of {n} numbers")
    return tuple(_f(x, src, key) * scale for x in v)


_LINK_KEYS = {
    "name",
    "parent",
    "pos_mm",
    "joint",
    "axis",
    "range_rad",
    "velocity_radps",
    "effort_nm",
    "motor",
    "gear",
    "mass_g",
    "com_mm",
    "inertia_gmm2",
}


def _inertia(v: Any, src: str, key: str) -> tuple[float, float, float, float, float, float]:
    if isinstance(v, list) and len(v) == 3:
        xx, yy, zz = _vec(v, 3, src, key, 1e-9)
        return (xx, yy, zz, 0.0, 0.0, 0.0)
    a = _vec(v, 6, src, key, 1e-9)
    return (a[0], a[1], a[2], a[3], a[4], a[5])


def parse_model(d: dict[str, Any], src: str) -> NaoModel:
    """The body from parsed TOML (unknown keys, bad numbers, a missing joint: NaoModelError)."""
    for k in d:
        if k not in ("motor", "gear", "torso", "link", "foot", "imu"):
            raise NaoModelError(f"{src}: unknown key '{k}'")
    motors = {}
    for name, m in d.get("motor", {}).items():
        for k in m:
            if k not in ("kp", "damping", "armature"):
                raise NaoModelError(f"{src}: unknown key 'motor.{name}.{k}'")
        motors[name] = MotorSpec(
            _f(m.get("kp"), src, f"motor.{name}.kp"),
            _f(m.get("damping"), src, f"motor.{name}.damping"),
            _f(m.get("armature"), src, f"motor.{name}.armature"),
        )
    gears: dict[str, tuple[float, float]] = {}
    for name, g in d.get("gear", {}).items():
        for k in g:
            if k not in ("stall_nm", "no_load_radps"):
                raise NaoModelError(f"{src}: unknown key 'gear.{name}.{k}'")
        stall = _f(g.get("stall_nm"), src, f"gear.{name}.stall_nm")
        speed = _f(g.get("no_load_radps"), src, f"gear.{name}.no_load_radps")
        if stall <= 0 or speed <= 0:
            raise NaoModelError(f"{src}: 'gear.{name}' needs a positive stall torque and speed")
        gears[name] = (stall, speed)
    t = d["torso"]
    com = _vec(t["com_mm"], 3, src, "torso.com_mm", 1e-3)
    links = [
        LinkSpec(
            "torso",
            "",
            (0.0, 0.0, 0.0),
            "",
            (0.0, 0.0, 1.0),
            0.0,
            0.0,
            0.0,
            0.0,
            "",
            _f(t["mass_g"], src, "torso.mass_g") * 1e-3,
            (com[0], com[1], com[2]),
            _inertia(t["inertia_gmm2"], src, "torso.inertia_gmm2"),
        )
    ]
    names = {"torso"}
    for i, raw in enumerate(d.get("link", [])):
        where = f"link[{i}]"
        for k in raw:
            if k not in _LINK_KEYS:
                raise NaoModelError(f"{src}: unknown key '{where}.{k}'")
        missing = _LINK_KEYS - set(raw)
        if missing:
            raise NaoModelError(f"{src}: '{where}' lacks {sorted(missing)}")
        if raw["parent"] not in names:
            raise NaoModelError(f"{src}: '{where}.parent' {raw['parent']!r} not defined before")
        if raw["motor"] not in motors:
            raise NaoModelError(f"{src}: '{where}.motor' {raw['motor']!r} is not a motor class")
        if raw["gear"] not in gears:
            raise NaoModelError(f"{src}: '{where}.gear' {raw['gear']!r} is not a gear")
        lo, hi = _vec(raw["range_rad"], 2, src, f"{where}.range_rad")
        if not lo < hi:
            raise NaoModelError(f"{src}: '{where}.range_rad' must be increasing")
        ax = np.array(_vec(raw["axis"], 3, src, f"{where}.axis"))
        ax = ax / np.linalg.norm(ax)
        pos = _vec(raw["pos_mm"], 3, src, f"{where}.pos_mm", 1e-3)
        c = _vec(raw["com_mm"], 3, src, f"{where}.com_mm", 1e-3)
        links.append(
            LinkSpec(
                str(raw["name"]),
                str(raw["parent"]),
                (pos[0], pos[1], pos[2]),
                str(raw["joint"]),
                (float(ax[0]), float(ax[1]), float(ax[2])),
                lo,
                hi,
                _f(raw["velocity_radps"], src, f"{where}.velocity_radps"),
                _f(raw["effort_nm"], src, f"{where}.effort_nm"),
                str(raw["motor"]),
                _f(raw["mass_g"], src, f"{where}.mass_g") * 1e-3,
                (c[0], c[1], c[2]),
                _inertia(raw["inertia_gmm2"], src, f"{where}.inertia_gmm2"),
                *gears[raw["gear"]],
            )
        )
        names.add(str(raw["name"]))
    joints = {k.joint for k in links}
    for j in (*LOLA_JOINTS, "RHipYawPitch"):
        if j not in joints:
            raise NaoModelError(f"{src}: joint {j!r} missing")
    f = d["foot"]
    foot = FootSpec(
        _f(f["height_mm"], src, "foot.height_mm") * 1e-3,
        _f(f["front_mm"], src, "foot.front_mm") * 1e-3,
        _f(f["back_mm"], src, "foot.back_mm") * 1e-3,
        _f(f["inner_mm"], src, "foot.inner_mm") * 1e-3,
        _f(f["outer_mm"], src, "foot.outer_mm") * 1e-3,
        _f(f["sole_thickness_mm"], src, "foot.sole_thickness_mm") * 1e-3,
        tuple(
            (p[0], p[1])
            for p in (_vec(x, 2, src, "foot.fsr_left_mm", 1e-3) for x in f["fsr_left_mm"])
        ),
        tuple(
            (p[0], p[1])
            for p in (_vec(x, 2, src, "foot.fsr_right_mm", 1e-3) for x in f["fsr_right_mm"])
        ),
    )
    imu = _vec(d["imu"]["pos_mm"], 3, src, "imu.pos_mm", 1e-3)
    return NaoModel(tuple(links), motors, foot, (imu[0], imu[1], imu[2]))


@cache
def load_nao_model(path: Path = DATA_FILE) -> NaoModel:
    """The body data (cached: it is immutable)."""
    try:
        d = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise NaoModelError(f"{path}: {e}") from None
    try:
        return parse_model(d, str(path))
    except KeyError as e:
        raise NaoModelError(f"{path}: missing key {e}") from None


def joint_limits() -> dict[str, tuple[float, float]]:
    """The 25 LoLA joints' (lower, upper) limits, rad."""
    lim = load_nao_model().limits()
    return {j: lim[j] for j in LOLA_JOINTS}


# --- forward kinematics -------------------------------------------------------------------


def _axis_rot(axis: tuple[float, float, float], a: float) -> NDArray[np.float64]:
    x, y, z = axis
    c, s = math.cos(a), math.sin(a)
    t = 1.0 - c
    return np.array(
        [
            [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
        ]
    )


def forward_kinematics(
    model: NaoModel, angles: dict[str, float]
) -> dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """Each link's (rotation, position) in the torso frame for the given joint angles (rad;
    missing joints 0; RHipYawPitch follows LHipYawPitch as on the robot)."""
    out: dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]] = {
        "torso": (np.eye(3), np.zeros(3))
    }
    for link in model.links[1:]:
        rp, pp = out[link.parent]
        j = "LHipYawPitch" if link.joint == "RHipYawPitch" else link.joint
        r = rp @ _axis_rot(link.axis, float(angles.get(j, 0.0)))
        out[link.name] = (r, pp + rp @ np.array(link.pos_m))
    return out
