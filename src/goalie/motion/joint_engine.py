"""The motion layer of a body driven in joint space (the simulator's dynamic NAO, a real NAO):
turns the motion engine's `BodyCommand` (its motion name, walk motion and head angles) and the
body's sensors into 25 joint targets and stiffnesses, as LoLA takes them.

- A joint-space motion (`motion/data/joint/`) of the command's motion name starts when the name
  changes to it, from the measured joints, and plays to its end. A kick (`STAND_FIRST`) asked
  of a walking body waits until the walk has finished its steps and stands with its feet side
  by side, as the NAO teams' kick engines take over from a standing walk; it starts then even
  if the command has moved on (stand, walk), unless another motion was asked meanwhile.
- 'get_up' (FACTS-NAO §4, §5.3, as B-Human's; also 'stand' or 'walk' asked of a body that lies
  after its motion): the body lies limp until the gyro is calm, then plays get_up_front or
  get_up_back as the IMU says it lies (on a side: by which way gravity leans along the torso's
  x axis), or get_up_X after a motion X that leaves the torso up but the body low (the plant's
  genuflect: get_up_plant), and again while the IMU does not say upright at its end, at most
  `GetUpParams.max_tries` times; no other motion starts meanwhile. Phases marked `balance`
  feed the IMU's torso pitch back to the ankles and hips (`balance`).
- Standing and walking: the walk (`motion/walk.py`) at the speed the command's base motion gives.
- A fall detected from the IMU outside a motion that falls: `fall_protect`.
- The head follows the command's head angles unless the playing motion moves it.

What the layer does is reported back to the keeper (`status`: the motion the body really plays,
from the layer's own state) with its odometry (`odometry_step`: what the walk commanded, nothing
during a motion that keeps the feet where they stand, as the kick), so the keeper's view follows
the body, not the motion engine's keyframe timing and steps."""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray

from goalie.geometry.frames import Pose2D
from goalie.geometry.nao_joints import LOLA_JOINT_INDEX, LOLA_JOINTS
from goalie.geometry.nao_model import NaoModel
from goalie.modeling.body_state import TiltEstimator, body_state
from goalie.motion.joint_motion import JointMotion, JointMotionPlayer, load_joint_motions
from goalie.motion.walk import Walk, WalkParams
from goalie.representations.motion import BodyCommand, MotionStatus
from goalie.representations.sensor import FootPressure, ImuReading

_HEAD = MappingProxyType({"head_yaw": "HeadYaw", "head_pitch": "HeadPitch"})


@dataclass(frozen=True)
class GetUpParams:
    """When and how often the body tries to get up (B-Human's fall engine, FACTS-NAO §4, §5.3)."""

    calm_gyro_radps: float = math.radians(10.0)
    """The gyro counts as calm below this on every axis (B-Human: 10 deg/s), rad/s."""
    calm_s: float = 0.3
    """A get-up starts when the gyro has been calm this long, s."""
    max_tries: int = 6
    """Get-up attempts before the body gives up and lies (B-Human's maxTryCounter)."""


@dataclass(frozen=True)
class BalanceParams:
    """The IMU feedback of a motion's balancing phases (B-Human's get-ups balance on the
    feet; the walk feeds the gyro back to the ankles the same way, FACTS-NAO §5.3, §6)."""

    ankle_per_rad: float = 3.0
    """Ankle pitch added per rad of torso pitch (forward: toes down), rad/rad."""
    ankle_per_radps: float = 0.3
    """Ankle pitch added per rad/s of pitch rate, rad s/rad."""
    hip_per_rad: float = 1.0
    """Hip pitch added per rad of torso pitch (leaning back: the torso forward), rad/rad."""
    min_upright: float = 0.8
    """Only while the torso is this upright (cos roll cos pitch): on the feet, not lying."""
    max_rad: float = 0.5
    """Each joint's correction is clipped to this, rad (a torso leaning on its hands far
    forward gets a steady push back, not a kick)."""


def balance(
    q: NDArray[np.float64], imu: ImuReading, p: BalanceParams = BalanceParams()
) -> NDArray[np.float64]:
    """The targets `q` (LoLA order) with the torso's pitch fed back to the ankles and hips:
    a torso tipping forward pushes the toes down, one tipping back bends the hips (moves the
    body's centre of mass forward), so a body balancing on its feet stays over them."""
    roll, pitch = imu.angles_rad
    if math.cos(roll) * math.cos(pitch) < p.min_upright:
        return q
    m = p.max_rad
    d_ankle = min(max(p.ankle_per_rad * pitch + p.ankle_per_radps * imu.gyro_radps[1], -m), m)
    d_hip = min(max(p.hip_per_rad * pitch, -m), m)
    out = q.copy()
    for j in _ANKLES:
        out[j] += d_ankle
    for j in _HIPS:
        out[j] += d_hip
    return out


STAND_FIRST = frozenset({"kick"})
"""Motions that start from the walk's stand (feet together), not mid-step."""

_KEEPER_KIND = MappingProxyType(
    {"get_up_front": "get_up", "get_up_back": "get_up", "get_up_plant": "get_up"}
)
"""The keeper's motion names of joint-space motions named otherwise (the rest are the same)."""
_STILL = Pose2D(0.0, 0.0, 0.0)
STEPLESS = frozenset({"kick", "squat", "stand"})
"""Joint-space motions that keep the feet where they stand: their odometry is nothing. The others
(a dive's fall, the plant, a get-up) move the robot frame as no joint layer knows; the motion
engine's keyframes model it (a get-up's move under the torso), so their odometry is the
command's."""

_ANKLES = (LOLA_JOINT_INDEX["LAnklePitch"], LOLA_JOINT_INDEX["RAnklePitch"])
_HIPS = (LOLA_JOINT_INDEX["LHipPitch"], LOLA_JOINT_INDEX["RHipPitch"])


class JointController:
    """One body's joint-space motion layer."""

    def __init__(
        self,
        model: NaoModel,
        motions: dict[str, JointMotion] | None = None,
        walk: WalkParams | None = None,
        get_up: GetUpParams = GetUpParams(),
        balance: BalanceParams = BalanceParams(),
    ) -> None:
        self.get_up_params = get_up
        self.balance_params = balance
        self.model = model
        self.motions = motions if motions is not None else load_joint_motions()
        self._head_moving: dict[str, bool] = {}
        self._head_of: object = None
        self._head: tuple[tuple[int, float], ...] = ()
        self.walk_params = walk if walk is not None else WalkParams()
        stand = JointMotionPlayer(self.motions["stand"], np.zeros(len(LOLA_JOINTS))).at(1e9)[0]
        self.stand = stand
        self.reset()
        # the walk's standing pose (legs as the walk holds them, arms as the stand's)
        self.stand = self.walk.tick(0.0, None, None, stand)[0]
        self._limp = np.zeros(len(LOLA_JOINTS))
        # walking and standing: legs and head stiff, arms at 0.6 (one constant array)
        arms = ("Shoulder", "Elbow", "Wrist", "Hand")
        self._walk_stiffness = np.array(
            [0.6 if any(a in j for a in arms) else 1.0 for j in LOLA_JOINTS]
        )

    def copy(self) -> JointController:
        """An independent copy of the state (walk, player, fall and get-up state), sharing the
        read-only model, motions and parameters."""
        shared: tuple[object, ...] = (self.model, self.motions, self.walk_params)
        shared += (self.get_up_params, self.balance_params)
        return copy.deepcopy(self, {id(x): x for x in shared})

    def reset(self) -> None:
        self.walk = Walk(self.model, self.walk_params)
        self.tilt = TiltEstimator()
        self.player: JointMotionPlayer | None = None
        self.playing = ""
        self.t = 0.0
        self.last_name = ""
        self.down = False
        """A motion that falls has been played (the body lies until a get-up)."""
        self.state = "upright"
        self._falling_ticks = 0
        self.protections = 0
        """How many times fall protection started."""
        self.getting_up = False
        """'get_up' was asked and the body is not up yet (nor has it given up)."""
        self.get_up_tries = 0
        """Get-up motions started since 'get_up' was asked."""
        self._calm_s = 0.0
        self.gave_up = False
        """`GetUpParams.max_tries` get-ups failed: the body lies (until `reset`)."""
        self._down_from = ""
        """The last motion that brought the body down."""
        self.pending = ""
        """A `STAND_FIRST` motion asked while walking: it starts when the walk stands."""
        self.asked_s = 0.0
        """Seconds since the pending motion or the get-up was asked."""
        self.odometry_step: Pose2D | None = _STILL
        """The odometry of the last tick (robot frame): the walk's step, nothing during a
        `STEPLESS` motion; None during another motion or lying (then the command's)."""

    def _start(self, name: str, measured: NDArray[np.float64]) -> None:
        m = self.motions[name]
        self.player = JointMotionPlayer(m, measured)
        self.playing, self.t = name, 0.0
        self.down = m.falls
        if m.falls:
            self._down_from = name
        self.walk = Walk(self.model, self.walk_params)

    def tick(
        self,
        cmd: BodyCommand,
        dt_s: float,
        measured: NDArray[np.float64],
        imu: ImuReading | None,
        fsr: FootPressure | None,
        imu_dt_s: float | None = None,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Targets (rad) and stiffness (0..1) for the next `dt_s`, LoLA order. `imu_dt_s`: the
        time since the IMU's previous reading (default `dt_s`; shorter when the readings in
        between went to `observe`)."""
        self.odometry_step = None
        self.asked_s += dt_s
        if imu is not None:
            self._sense(imu, dt_s if imu_dt_s is None else imu_dt_s)
        name = cmd.motion
        if name != self.last_name:
            self.last_name = name
            if name == "get_up":
                if not self.getting_up and not self.gave_up and self._can_get_up():
                    self.getting_up, self.get_up_tries, self._calm_s = True, 0, 0.0
                    self.asked_s = 0.0
            elif self.getting_up:
                pass  # nothing else starts from the ground
            elif name in self.motions and name not in ("stand", "walk"):
                self.pending = ""
                if name in STAND_FIRST and self.player is None and self.walk.active:
                    self.pending, self.asked_s = name, 0.0
                    self.walk.request(0.0, 0.0, 0.0)
                else:
                    self._start(name, measured)
        if self.pending and (self.getting_up or self.down or self.player is not None):
            self.pending = ""  # a fall or another motion came first
        if self.pending and not self.walk.active:
            name, self.pending = self.pending, ""
            self._start(name, measured)
        # a body down (a dive, fall protection) that is asked to stand or walk gets up first,
        # once the motion that brought it down has played out
        if (
            self.down
            and not self.getting_up
            and not self.gave_up
            and name in ("stand", "walk")
            and self._can_get_up()
            and (self.player is None or self.t >= self.player.duration_s)
        ):
            self.getting_up, self.get_up_tries, self._calm_s = True, 0, 0.0
            self.asked_s = 0.0
        # between tries the body lies limp, or holds the end of the motion that brought it
        # down (a dive's low stiffness, the plant's block) until the gyro is calm
        if self.getting_up and (self.player is None or self.down):
            waiting = self._get_up(dt_s, imu, measured)
            if waiting and self.player is None:
                return measured, self._limp
        self._count_falling()
        if (
            self._falling_ticks >= 3
            and self.player is None
            and not self.down
            and not self.getting_up
            and "fall_protect" in self.motions
        ):
            self.protections += 1
            self._start("fall_protect", measured)
        head = self._head_targets(cmd)
        if self.player is not None:
            if self.playing in STEPLESS:
                self.odometry_step = _STILL
            q, s = self.player.at(self.t)
            if imu is not None and self.player.balancing(self.t):
                q = balance(q, imu, self.balance_params)
            self.t += dt_s
            if self.t >= self.player.duration_s and not self.down:
                self.player, self.playing = None, ""
            q = q.copy()
            if not self._moves_head(self.playing):
                for j, v in head:
                    q[j] = v
            return q, s
        if self.down:
            return measured, self._limp
        d = cmd.base_delta
        if dt_s > 0 and not self.pending:
            self.walk.request(d.x / dt_s, d.y / dt_s, d.theta / dt_s)
        q, (dx, dy, dth) = self.walk.tick(dt_s, fsr, imu, self.stand)
        self.odometry_step = Pose2D(dx, dy, dth) if dx or dy or dth else _STILL
        for j, v in head:
            q[j] = v
        return q, self._walk_stiffness

    def observe(self, imu: ImuReading, dt_s: float) -> None:
        """An IMU reading the layer gives no targets for (a LoLA cycle a late motion thread did
        not answer): the tilt estimate and the fall state follow every reading, so that a fall
        is seen however few cycles are answered (the gyro integrated over all of them)."""
        self._sense(imu, dt_s)
        self._count_falling()

    def _sense(self, imu: ImuReading, dt_s: float) -> None:
        roll, pitch = self.tilt.update(imu, dt_s)
        self.state = body_state(self.tilt.accel_lp, roll, pitch, self.tilt.p)

    def _count_falling(self) -> None:
        falling = self.state == "falling" or self.state.startswith("fallen")
        # a fall is a fall when the IMU says so a few readings in a row (not one bad reading)
        self._falling_ticks = self._falling_ticks + 1 if falling else 0

    def status(self) -> MotionStatus | None:
        """The motion the body plays as the keeper names it (a get-up of any side: 'get_up'),
        seconds since it started (a pending kick, a get-up: since asked), whether it is done
        and whether the body lies; None while it stands or walks as commanded."""
        if self.pending:
            return MotionStatus(self.pending, self.asked_s, False, False)
        p = self.player
        if self.getting_up:
            return MotionStatus("get_up", self.asked_s, False, True)
        if p is not None:
            kind = _KEEPER_KIND.get(self.playing, self.playing)
            done = self.t >= p.duration_s
            return MotionStatus(kind, self.t, done, self.down and done)
        if self.gave_up:  # the get-up is over, the body lies (not the dive that brought it down)
            return MotionStatus("get_up", self.asked_s, True, True)
        if self.down:  # lying after the motion that brought it down
            return MotionStatus(self._down_from or "fall_protect", self.t, True, True)
        return None

    def _head_targets(self, cmd: BodyCommand) -> tuple[tuple[int, float], ...]:
        """The command's head angles as (LoLA index, rad), the last joint given per head joint
        wins; cached per joints tuple (the motion engine hands the same one on for ticks)."""
        joints = cmd.joints
        if joints is not self._head_of:
            head = {_HEAD[n]: v for n, v in joints if n in _HEAD}
            self._head = tuple((LOLA_JOINT_INDEX[j], v) for j, v in head.items())
            self._head_of = joints
        return self._head

    def _get_up(self, dt_s: float, imu: ImuReading | None, measured: NDArray[np.float64]) -> bool:
        """Between get-up attempts: done when upright, else wait for a calm gyro and start the
        get-up for the side the body lies on. True while the body lies (limp) waiting."""
        p = self.get_up_params
        on_feet = self.state in ("upright", "tilted")  # tilted: not yet straight
        # low but upright after a motion with its own way up (the plant's genuflect)
        own = f"get_up_{self._down_from}"
        if on_feet and not (self.down and own in self.motions):
            self.getting_up, self.down = False, False
            return False
        if self.get_up_tries >= p.max_tries:
            self.getting_up, self.down, self.gave_up = False, True, True  # it lies
            return True
        calm = imu is not None and max(abs(g) for g in imu.gyro_radps) < p.calm_gyro_radps
        self._calm_s = self._calm_s + dt_s if calm else 0.0
        if self._calm_s < p.calm_s:
            return True
        # lying on the back, gravity pushes along the torso's +x (the IMU's accel x > 0)
        back = self.state == "fallen_back" or (
            self.state != "fallen_front" and self.tilt.accel_lp[0] > 0.0
        )
        name = "get_up_back" if back else "get_up_front"
        if on_feet:
            name = own
        elif name not in self.motions:
            self.getting_up, self.down, self.gave_up = False, True, True  # no way up
            return True
        self.get_up_tries += 1
        self._calm_s = 0.0
        self._start(name, measured)
        return False

    def _can_get_up(self) -> bool:
        return any(n.startswith("get_up_") for n in self.motions)

    def _moves_head(self, name: str) -> bool:
        """Whether the motion `name` sets a head joint (then the command's head waits)."""
        v = self._head_moving.get(name)
        if v is None:
            keyframes = self.motions[name].keyframes if name else ()
            v = any(j in ("HeadYaw", "HeadPitch") for k in keyframes for j, _ in k.angles)
            self._head_moving[name] = v
        return v

    def player_keyframes(self) -> list[tuple[tuple[str, float], ...]]:
        if not self.playing:
            return []
        return [k.angles for k in self.motions[self.playing].keyframes]
