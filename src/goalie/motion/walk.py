"""An omnidirectional walk for the dynamic NAO body, Walk2014-style (FACTS-NAO §6): steps of
about 0.25 s, the support foot switched by the foot sensors, gyro feedback to the ankles, a
lateral sway over the support foot, feet planned in the hip frame and turned into joint angles by
the leg's inverse kinematics. Turning uses the one HipYawPitch motor, opened on one step and
closed on the next as the NAO teams do.

Keeper side: it reads `FootPressure` and `ImuReading` only and gives 25 joint targets (LoLA
order; head and arms left as given) and its own odometry (what it commanded)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from goalie.geometry.nao_joints import LOLA_JOINT_INDEX as J
from goalie.geometry.nao_model import NaoModel
from goalie.representations.sensor import FootPressure, ImuReading

THIGH_M = 0.1
TIBIA_M = 0.1029


@dataclass(frozen=True)
class WalkParams:
    """The walk's shape (metres, seconds, radians)."""

    step_s: float = 0.25
    """Nominal step duration (B-Human 0.25 s, HULKs 0.26 s)."""
    hip_height_m: float = 0.225
    """Hip joints above the soles while walking (B-Human 230-240 mm)."""
    foot_lift_m: float = 0.025
    """Swing foot apex (B-Human 13 mm, HULKs 8 mm on the robot's carpet; this body's sole box
    drags at 18 mm and side steps came out at 0.08-0.09 m/s: goalie bench motions)."""
    sway_m: float = 0.012
    """Lateral shift of the hips towards the support foot at mid-step."""
    max_forward_mps: float = 0.18
    """Requested top speed (the body measures faster: about 0.24 m/s, goalie bench motions)."""
    max_sideways_mps: float = 0.12
    """Requested top sideways speed (measured about 0.16 m/s: the steps overshoot a little)."""
    max_turn_radps: float = 0.9
    accel_mps2: float = 0.3
    turn_accel_radps2: float = 1.5
    gyro_pitch_gain: float = 0.05
    """Ankle pitch correction per rad/s of torso pitch rate (B-Human and HULKs: 0.05)."""
    gyro_roll_gain: float = 0.05
    switch_pressure: float = 0.4
    """The swing foot takes over when it carries this share of the weight after mid-step."""
    torso_lean_rad: float = 0.06
    """Forward lean of the torso while walking."""


def walk_speed(p: WalkParams, vx: float, vy: float, vtheta: float) -> tuple[float, float, float]:
    """The speeds the walk takes from a request (m/s, m/s, rad/s): the translation scaled as a
    whole into its top speeds (backwards 0.6 of forward), so it keeps its direction, the turn
    clipped to its top speed, then all three scaled into the ellipsoid of the top speeds (each
    alone can reach its own). Clipping vx and vy each on its own turned a request 0.2 m to the
    side per metre ahead into 0.66 m: a keeper walking to its goal from the touchline met the
    goal line early and walked into the post (game-defence seed 1)."""
    fwd = p.max_forward_mps if vx >= 0.0 else 0.6 * p.max_forward_mps
    k = min(1.0, fwd / abs(vx) if vx else 1.0, p.max_sideways_mps / abs(vy) if vy else 1.0)
    vx, vy = vx * k, vy * k
    vtheta = max(-p.max_turn_radps, min(p.max_turn_radps, vtheta))
    r = math.sqrt(
        (vx / p.max_forward_mps) ** 2
        + (vy / p.max_sideways_mps) ** 2
        + (vtheta / p.max_turn_radps) ** 2
    )
    e = 1.0 / r if r > 1.0 else 1.0
    return vx * e, vy * e, vtheta * e


def leg_ik(
    x: float, y: float, z: float, lean_rad: float = 0.0
) -> tuple[float, float, float, float, float]:
    """Hip roll, hip pitch, knee, ankle pitch, ankle roll (rad) that put the ankle at (x, y, z)
    from the hip joint (torso frame, metres) with the sole parallel to the torso's xy plane,
    tilted back by `lean_rad` (so the sole stays flat when the torso leans forward by it)."""
    roll = math.atan2(y, -z)
    d = math.hypot(y, z)
    length = min(math.hypot(x, d), THIGH_M + TIBIA_M - 1e-4)
    a, b = THIGH_M, TIBIA_M
    knee = math.pi - math.acos(max(-1.0, min(1.0, (a * a + b * b - length * length) / (2 * a * b))))
    alpha = math.acos(max(-1.0, min(1.0, (a * a + length * length - b * b) / (2 * a * length))))
    hip_pitch = -(math.atan2(x, d) + alpha) - lean_rad
    ankle_pitch = -(hip_pitch + knee) - lean_rad
    return roll, hip_pitch, knee, ankle_pitch, -roll


_LEG_JOINTS = tuple(
    tuple(J[f"{side}{j}"] for j in ("HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll"))
    for side in "LR"
)
"""Each leg's joints (left, right) in the order `leg_ik` gives them, LoLA indices."""
_LHYP = J["LHipYawPitch"]
_LSP, _RSP, _LSR, _RSR = (
    J[n] for n in ("LShoulderPitch", "RShoulderPitch", "LShoulderRoll", "RShoulderRoll")
)
_ARM_PITCH = math.radians(90.0)


def _standing_targets(p: WalkParams, foot_h: float) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """The joints `Walk.tick` writes while the walk stands and their values: what its general
    path gives with both feet at the hips, no lift, sway, turn, arm swing or gyro feedback."""
    zh = -(p.hip_height_m - foot_h)
    idx: list[int] = []
    vals: list[float] = []
    for joints in _LEG_JOINTS:
        idx += joints
        vals += leg_ik(0.0, 0.0, zh, p.torso_lean_rad)
    idx += [_LHYP, _LSP, _RSP, _LSR, _RSR]
    vals += [0.0, _ARM_PITCH, _ARM_PITCH, 0.15, -0.15]
    return np.array(idx, dtype=np.intp), np.array(vals)


def _smooth(s: float) -> float:
    s = min(1.0, max(0.0, s))
    return s * s * (3.0 - 2.0 * s)


class Walk:
    """The walking engine. `request` sets the target speeds; `tick` advances one motion tick."""

    def __init__(self, model: NaoModel, params: WalkParams = WalkParams()) -> None:
        self.p = params
        self.foot_h = model.foot.height_m
        self.target = (0.0, 0.0, 0.0)
        self.speed = [0.0, 0.0, 0.0]
        self.phase = 0.0
        self.left_support = True
        """Which foot carries the body during the current step."""
        self.active = False
        self._x = [0.0, 0.0]  # left, right foot x from the hip at the step start
        self._y = [0.0, 0.0]  # lateral offsets beyond the nominal
        self._yaw = 0.0  # HipYawPitch opening at the step start
        self._step_from = ([0.0, 0.0], [0.0, 0.0], 0.0)
        self._step_to = ([0.0, 0.0], [0.0, 0.0], 0.0)
        self._gyro = [0.0, 0.0]
        self.steps = 0
        self._standing: tuple[NDArray[np.intp], NDArray[np.float64]] | None = None
        """`_standing_targets` once (the standing keeper ticks the walk 150 times a second)."""

    def request(self, vx: float, vy: float, vtheta: float) -> None:
        """Walk at (vx, vy) m/s and vtheta rad/s (limited by `walk_speed`); all zero: stop after
        the step."""
        if not (math.isfinite(vx) and math.isfinite(vy) and math.isfinite(vtheta)):
            vx = vy = vtheta = 0.0  # bad input: stop
        self.target = walk_speed(self.p, vx, vy, vtheta)
        if any(self.target):
            self.active = True

    def _plan_step(self) -> None:
        """Where the feet go during the step that starts now (left support: the right swings)."""
        p = self.p
        vx, vy, vt = self.speed
        dx, dy = vx * p.step_s, vy * p.step_s
        sw = 1 if self.left_support else 0  # index of the swinging foot (0 left, 1 right)
        st = 1 - sw
        x0, y0 = list(self._x), list(self._y)
        x1, y1 = [0.0, 0.0], [0.0, 0.0]
        # forward: the swing foot goes ahead by half the step, the support foot back by half
        x1[sw], x1[st] = dx / 2, -dx / 2
        # sideways: the foot on the side of motion opens on its swing, closes on the next
        moving_left = dy > 0
        lead = 0 if moving_left else 1
        if sw == lead:
            y1[sw] = abs(dy) * (1 if lead == 0 else -1)
            y1[st] = -y1[sw]
        # turning: open HipYawPitch on the step of the foot on the turning side
        turning_left = vt > 0
        lead_t = 0 if turning_left else 1
        yaw1 = -abs(vt) * p.step_s * math.sqrt(2) if sw == lead_t else 0.0
        self._step_from = (x0, y0, self._yaw)
        self._step_to = (x1, y1, yaw1)

    def tick(
        self,
        dt_s: float,
        fsr: FootPressure | None,
        imu: ImuReading | None,
        q: NDArray[np.float64],
    ) -> tuple[NDArray[np.float64], tuple[float, float, float]]:
        """One tick: the leg joints written into a copy of `q` (LoLA order, rad), and the
        odometry (dx, dy, dtheta) the walk commanded in this tick (robot frame)."""
        p = self.p
        for i in range(3):
            a = (p.accel_mps2 if i < 2 else p.turn_accel_radps2) * dt_s
            self.speed[i] += max(-a, min(a, self.target[i] - self.speed[i]))
        if self.active and self.phase == 0.0:
            self._plan_step()
        if self.active:
            self.phase += dt_s / p.step_s
            swing_load = 0.0
            if fsr is not None:
                left, right = sum(fsr.left_kg), sum(fsr.right_kg)
                total = left + right
                if total > 0.5:
                    swing_load = (right if self.left_support else left) / total
            if self.phase >= 1.0 or (self.phase > 0.6 and swing_load > p.switch_pressure):
                self._finish_step()
        x, y, yaw, lift_l, lift_r, sway = self._feet()
        out = np.array(q, float)
        if imu is not None:
            self._gyro[0] = 0.6 * self._gyro[0] + 0.4 * imu.gyro_radps[0]
            self._gyro[1] = 0.6 * self._gyro[1] + 0.4 * imu.gyro_radps[1]
        if not self.active and math.isfinite(self._gyro[0]) and math.isfinite(self._gyro[1]):
            # standing: the targets below do not change (no feedback, the feet at the hips)
            if self._standing is None:
                self._standing = _standing_targets(self.p, self.foot_h)
            idx, vals = self._standing
            out[idx] = vals
            return out, (0.0 * dt_s, 0.0 * dt_s, 0.0 * dt_s)
        # feedback while stepping only: standing, the stiff ankles hold better without it
        # (with it the standing body rocks, measured)
        on = 1.0 if self.active else 0.0
        ap = on * p.gyro_pitch_gain * self._gyro[1]
        ar = on * p.gyro_roll_gain * self._gyro[0]
        lean = p.torso_lean_rad
        zh = -(p.hip_height_m - self.foot_h)
        # HipYawPitch pitches the legs too (axis (0, 1, -1)/sqrt2): take it out of the hip pitch
        hyp_pitch = yaw / math.sqrt(2)
        for k, (i_hr, i_hp, i_kn, i_ap, i_ar) in enumerate(_LEG_JOINTS):
            lift = lift_l if k == 0 else lift_r
            hr, hp, kn, apt, arl = leg_ik(x[k], y[k] - sway, zh + lift, lean)
            out[i_hr] = hr
            out[i_hp] = hp - hyp_pitch
            out[i_kn] = kn
            out[i_ap] = apt + ap
            out[i_ar] = arl + ar
        out[_LHYP] = yaw
        # arms: a little out, swinging against the legs
        swing = 0.0 if not self.active else 0.25 * (x[1] - x[0]) / 0.05
        out[_LSP] = _ARM_PITCH + swing
        out[_RSP] = _ARM_PITCH - swing
        out[_LSR] = 0.15
        out[_RSR] = -0.15
        vx, vy, vt = self.speed if self.active else (0.0, 0.0, 0.0)
        return out, (vx * dt_s, vy * dt_s, vt * dt_s)

    def _finish_step(self) -> None:
        x1, y1, yaw1 = self._step_to
        self._x, self._y, self._yaw = list(x1), list(y1), yaw1
        self.phase = 0.0
        self.left_support = not self.left_support
        self.steps += 1
        still = not any(self.target) and max(abs(v) for v in self.speed) < 1e-3
        if still and not any(self._x) and not any(self._y) and self._yaw == 0.0:
            self.active = False

    def _feet(self) -> tuple[list[float], list[float], float, float, float, float]:
        """Ankle x and y offsets from the hips (left, right), the HipYawPitch angle, the lift of
        each foot and the sway of the hips (+: towards the left foot)."""
        p = self.p
        nominal = [0.0, 0.0]
        if not self.active:
            return [0.0, 0.0], nominal, 0.0, 0.0, 0.0, 0.0
        (x0, y0, yaw0), (x1, y1, yaw1) = self._step_from, self._step_to
        s = _smooth(self.phase)
        x = [x0[i] + s * (x1[i] - x0[i]) for i in range(2)]
        y = [nominal[i] + y0[i] + s * (y1[i] - y0[i]) for i in range(2)]
        yaw = yaw0 + s * (yaw1 - yaw0)
        lift = p.foot_lift_m * math.sin(math.pi * min(1.0, self.phase))
        lift_l = lift if not self.left_support else 0.0
        lift_r = lift if self.left_support else 0.0
        sway = (
            p.sway_m * math.sin(math.pi * min(1.0, self.phase)) * (1 if self.left_support else -1)
        )
        return x, y, yaw, lift_l, lift_r, sway
